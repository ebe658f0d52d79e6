#include "mbot_core/slam/action_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "mbot_core/geometry/angles.h"
#include "mbot_core/geometry/pose2d.h"

namespace mbot::slam {
namespace {

using geometry::Pose2D;

ActionModelOptions noiseless() {
  ActionModelOptions o;
  o.k1 = 0.0;
  o.k2 = 0.0;
  o.min_std_xy_m = 0.0;
  o.min_std_theta_rad = 0.0;
  return o;
}

void expectPoseNear(const Pose2D& a, const Pose2D& b, double tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(geometry::angleDiff(a.theta, b.theta), 0.0, tol);
}

TEST(ActionModelOptions, DefaultsAreSeedTableVI) {
  const ActionModelOptions o;
  EXPECT_EQ(o.k1, 0.005);
  EXPECT_EQ(o.k2, 0.001);
  EXPECT_EQ(o.min_dist_m, 0.00025);
  EXPECT_EQ(o.min_theta_rad, 0.002);
  EXPECT_EQ(o.min_std_xy_m, 0.003);  // ours, not the seed's (see action_model.h)
  EXPECT_EQ(o.min_std_theta_rad, 0.003);
  EXPECT_EQ(o.validate(), "");
}

TEST(ActionModelOptions, ValidateNamesTheBadField) {
  ActionModelOptions o;
  o.k2 = -1.0;
  EXPECT_EQ(o.validate("p."), "p.k2 must be finite and >= 0");
  o = ActionModelOptions{};
  o.min_theta_rad = NAN;
  EXPECT_NE(o.validate().find("min_theta_rad"), std::string::npos);
  try {
    ActionModel model(o);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ActionModelOptions.min_theta_rad"), std::string::npos);
  }
}

TEST(ActionModel, DecomposeForwardBackwardAndTurnOnTheSpot) {
  // Forward, 45 degrees to the left of the heading.
  MotionIncrement inc = ActionModel::decompose(
      {1, 1, 0.5}, {1 + 0.1 * std::cos(0.5 + M_PI / 4), 1 + 0.1 * std::sin(0.5 + M_PI / 4), 0.7});
  EXPECT_NEAR(inc.alpha_rad, M_PI / 4, 1e-12);
  EXPECT_NEAR(inc.ds_m, 0.1, 1e-12);
  EXPECT_NEAR(inc.dtheta_rad, 0.2, 1e-12);
  // Straight back: ds < 0, alpha 0 (not a 180 degree turn).
  inc = ActionModel::decompose({0, 0, 0.3}, {-0.1 * std::cos(0.3), -0.1 * std::sin(0.3), 0.3});
  EXPECT_NEAR(inc.alpha_rad, 0.0, 1e-12);
  EXPECT_NEAR(inc.ds_m, -0.1, 1e-12);
  EXPECT_NEAR(inc.dtheta_rad, 0.0, 1e-12);
  // Back and to the right: direction 180 + 30 degrees from the heading -> alpha 30 degrees.
  inc = ActionModel::decompose({0, 0, 0},
                               {0.1 * std::cos(M_PI + 0.5), 0.1 * std::sin(M_PI + 0.5), -0.1});
  EXPECT_NEAR(inc.alpha_rad, 0.5, 1e-12);
  EXPECT_NEAR(inc.ds_m, -0.1, 1e-12);
  // Across the +-pi seam.
  inc = ActionModel::decompose({0, 0, 3.1}, {0, 0, -3.1});
  EXPECT_NEAR(inc.dtheta_rad, 2 * M_PI - 6.2, 1e-12);
  EXPECT_EQ(inc.alpha_rad, 0.0);
  // A tiny translation during a turn on the spot has no meaningful direction: alpha = 0.
  inc = ActionModel::decompose({0, 0, 0}, {0, 1e-5, 0.5}, 0.00025);
  EXPECT_EQ(inc.alpha_rad, 0.0);
  EXPECT_NEAR(inc.ds_m, 1e-5, 1e-15);
}

TEST(ActionModel, FirstOdometryOnlyInitializes) {
  ActionModel model{ActionModelOptions{}};
  EXPECT_FALSE(model.initialized());
  EXPECT_FALSE(model.updateOdometry({1, 2, 0}));
  EXPECT_TRUE(model.initialized());
  EXPECT_TRUE(model.updateOdometry({1.1, 2, 0}));
  EXPECT_NEAR(model.increment().ds_m, 0.1, 1e-12);
  model.reset();
  EXPECT_FALSE(model.updateOdometry({5, 5, 0}));
  EXPECT_EQ(model.increment().ds_m, 0.0);
  EXPECT_FALSE(model.updateOdometry({NAN, 5, 0}));
}

TEST(ActionModel, SmallIncrementsAccumulateUntilAGatePasses) {
  ActionModel model{ActionModelOptions{}};  // min_dist 0.00025 m, min_theta 0.002 rad
  ASSERT_FALSE(model.updateOdometry({0, 0, 0}));
  EXPECT_FALSE(model.updateOdometry({0.0001, 0, 0}));
  EXPECT_EQ(model.increment().ds_m, 0.0);  // nothing to apply
  EXPECT_FALSE(model.updateOdometry({0.0002, 0, 0}));
  EXPECT_TRUE(model.updateOdometry({0.0003, 0, 0}));  // 0.3 mm since the last applied pose
  EXPECT_NEAR(model.increment().ds_m, 0.0003, 1e-12);
  EXPECT_EQ(model.lastAppliedOdometry().x, 0.0003);
  // Rotation gate.
  EXPECT_FALSE(model.updateOdometry({0.0003, 0, 0.001}));
  EXPECT_TRUE(model.updateOdometry({0.0003, 0, 0.0021}));
  EXPECT_NEAR(model.increment().dtheta_rad, 0.0021, 1e-12);
  EXPECT_EQ(model.increment().ds_m, 0.0);
  // Backwards creeping accumulates too.
  EXPECT_FALSE(model.updateOdometry({0.0002, 0, 0.0021}));
  EXPECT_TRUE(model.updateOdometry({0.0000, 0, 0.0021}));
  EXPECT_NEAR(model.increment().ds_m, -0.0003, 1e-12);
}

TEST(ActionModel, ZeroNoiseMovesExactlyByTheOdometryIncrement) {
  ActionModel model(noiseless());
  std::mt19937_64 rng(1);
  const std::vector<Pose2D> odom = {{0, 0, 0},         {0.1, 0.02, 0.1},  {0.15, 0.1, 0.8},
                                    {0.1, 0.05, 0.8},  {0.1, 0.05, -0.5}, {0.3, -0.2, 3.0},
                                    {0.25, -0.3, -3.0}};
  Pose2D particle{2.0, -1.0, 1.2};
  Pose2D expected = particle;
  ASSERT_FALSE(model.updateOdometry(odom[0]));
  for (size_t i = 1; i < odom.size(); ++i) {
    ASSERT_TRUE(model.updateOdometry(odom[i])) << i;
    particle = model.sample(particle, rng);
    expected = geometry::compose(expected, geometry::between(odom[i - 1], odom[i]));
    expectPoseNear(particle, expected, 1e-9);
  }
}

TEST(ActionModel, BackingUpMovesBackwardsWithoutTurning) {
  ActionModel model(noiseless());
  std::mt19937_64 rng(1);
  ASSERT_FALSE(model.updateOdometry({0, 0, 0}));
  ASSERT_TRUE(model.updateOdometry({-0.2, 0, 0}));
  EXPECT_NEAR(model.increment().ds_m, -0.2, 1e-12);
  EXPECT_NEAR(model.increment().alpha_rad, 0.0, 1e-12);
  expectPoseNear(model.sample({1, 1, M_PI / 2}, rng), {1, 0.8, M_PI / 2}, 1e-12);

  // With noise, backing up keeps the rotation noise small (alpha = 0, not pi): the heading
  // spread of many samples is tiny.
  ActionModelOptions seed_noise = ActionModelOptions{};
  seed_noise.min_std_xy_m = seed_noise.min_std_theta_rad = 0.0;
  ActionModel noisy(seed_noise);
  ASSERT_FALSE(noisy.updateOdometry({0, 0, 0}));
  ASSERT_TRUE(noisy.updateOdometry({-0.2, 0, 0}));
  double sum2 = 0.0;
  for (int i = 0; i < 1000; ++i) {
    const Pose2D p = noisy.sample({0, 0, 0}, rng);
    sum2 += p.theta * p.theta;
    EXPECT_LT(p.x, -0.1);
  }
  EXPECT_LT(std::sqrt(sum2 / 1000), 0.01);
}

// The noise terms recovered from many samples have the means and variances of Eq. 7 (variance
// k|x|) within statistical tolerance.
TEST(ActionModel, SampleNoiseMatchesEquation7) {
  ActionModelOptions o = noiseless();
  o.k1 = 0.005;
  o.k2 = 0.01;  // larger than Table VI: a bigger spread, same formula
  ActionModel model(o);
  const Pose2D from{0.3, -0.2, 0.4};
  const double alpha = 0.35, ds = 0.25, dtheta = 0.9;
  const Pose2D to{from.x + ds * std::cos(from.theta + alpha),
                  from.y + ds * std::sin(from.theta + alpha), from.theta + dtheta};
  ASSERT_FALSE(model.updateOdometry(from));
  ASSERT_TRUE(model.updateOdometry(to));
  EXPECT_NEAR(model.increment().alpha_rad, alpha, 1e-12);

  const Pose2D particle{1.0, 2.0, -2.5};
  std::mt19937_64 rng(42);
  const int n = 20000;
  double s[3] = {0, 0, 0}, s2[3] = {0, 0, 0};
  for (int i = 0; i < n; ++i) {
    const Pose2D p = model.sample(particle, rng);
    const double dx = p.x - particle.x, dy = p.y - particle.y;
    const double e1 = geometry::angleDiff(std::atan2(dy, dx), particle.theta + alpha);
    const double e2 = std::hypot(dx, dy) - ds;
    const double e13 = geometry::angleDiff(p.theta, particle.theta + dtheta);
    const double e[3] = {e1, e2, e13 - e1};
    for (int k = 0; k < 3; ++k) {
      s[k] += e[k];
      s2[k] += e[k] * e[k];
    }
  }
  const double expected_var[3] = {o.k1 * alpha, o.k2 * ds, o.k1 * (dtheta - alpha)};
  for (int k = 0; k < 3; ++k) {
    const double mean = s[k] / n;
    const double var = s2[k] / n - mean * mean;
    // Mean: 5 standard errors. Variance: relative standard error sqrt(2 / n) = 1 %, allow 5 %.
    EXPECT_NEAR(mean, 0.0, 5.0 * std::sqrt(expected_var[k] / n)) << "term " << k;
    EXPECT_NEAR(var / expected_var[k], 1.0, 0.05) << "term " << k;
  }
}

TEST(ActionModel, MinimumNoiseAddsInQuadrature) {
  ActionModelOptions o = noiseless();
  o.min_std_xy_m = 0.02;
  o.min_std_theta_rad = 0.01;
  ActionModel model(o);
  ASSERT_FALSE(model.updateOdometry({0, 0, 0}));
  ASSERT_TRUE(model.updateOdometry({0.1, 0, 0}));
  std::mt19937_64 rng(3);
  const int n = 20000;
  double sx = 0, sx2 = 0, st2 = 0;
  for (int i = 0; i < n; ++i) {
    const Pose2D p = model.sample({0, 0, 0}, rng);
    sx += p.x;
    sx2 += p.x * p.x;
    st2 += p.theta * p.theta;
  }
  const double mean = sx / n;
  EXPECT_NEAR(mean, 0.1, 0.001);
  EXPECT_NEAR(std::sqrt(sx2 / n - mean * mean), 0.02, 0.001);
  // e1 + e3: two independent 0.01 rad terms.
  EXPECT_NEAR(std::sqrt(st2 / n), 0.01 * std::sqrt(2.0), 0.0007);
}

TEST(ActionModel, ApplyIsDeterministicPerSeed) {
  ActionModel model{ActionModelOptions{}};
  ASSERT_FALSE(model.updateOdometry({0, 0, 0}));
  ASSERT_TRUE(model.updateOdometry({0.05, 0.01, 0.1}));
  ParticleVector a(50), b(50);
  std::mt19937_64 r1(7), r2(7);
  model.apply(&a, r1);
  model.apply(&b, r2);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].pose.x, b[i].pose.x);
    EXPECT_EQ(a[i].pose.theta, b[i].pose.theta);
  }
  EXPECT_NE(a[0].pose.x, a[1].pose.x);
}

}  // namespace
}  // namespace mbot::slam
