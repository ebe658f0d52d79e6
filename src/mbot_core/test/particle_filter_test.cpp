#include "mbot_core/slam/particle_filter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "mbot_core/common/random.h"
#include "mbot_core/geometry/angles.h"
#include "mbot_core/geometry/pose2d.h"
#include "mbot_core/sim/world.h"
#include "mbot_core/slam/sensor_model.h"
#include "mcl_test_worlds.h"

namespace mbot::slam {
namespace {

using geometry::Pose2D;

double posError(const Pose2D& a, const Pose2D& b) { return std::hypot(a.x - b.x, a.y - b.y); }
double headingError(const Pose2D& a, const Pose2D& b) {
  return std::abs(geometry::angleDiff(a.theta, b.theta));
}

// ----------------------------------------------------------------------------------------------
// Low-variance resampling

TEST(ParticleFilterResample, CopiesAreProportionalToWeightsWithinOne) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    const size_t n = 1 + rng() % 40;
    const size_t count = 1 + rng() % 200;
    std::vector<double> w(n);
    double total = 0.0;
    for (double& x : w) {
      x = (rng() % 4 == 0) ? 0.0 : common::uniform01(rng);
      total += x;
    }
    if (total == 0.0) w[0] = total = 1.0;
    for (double& x : w) x /= total;
    std::vector<int> idx;
    lowVarianceResampleIndices(w, count, common::uniform01(rng), &idx);
    ASSERT_EQ(idx.size(), count);
    std::vector<int> copies(n, 0);
    for (size_t m = 0; m < count; ++m) {
      ASSERT_GE(idx[m], 0);
      ASSERT_LT(idx[m], static_cast<int>(n));
      if (m > 0) {
        EXPECT_GE(idx[m], idx[m - 1]);  // systematic: in order
      }
      ++copies[idx[m]];
    }
    for (size_t i = 0; i < n; ++i) {
      const double expected = w[i] * count;
      EXPECT_GE(copies[i], std::floor(expected - 1e-9)) << trial << " " << i;
      EXPECT_LE(copies[i], std::ceil(expected + 1e-9)) << trial << " " << i;
      if (w[i] == 0.0) {
        EXPECT_EQ(copies[i], 0);
      }
    }
  }
}

TEST(ParticleFilterResample, UniformWeightsKeepEveryParticleOnce) {
  for (size_t n : {1u, 7u, 100u, 1000u}) {
    for (double offset : {0.01, 0.5, 0.99}) {
      std::vector<int> idx;
      lowVarianceResampleIndices(std::vector<double>(n, 1.0 / n), n, offset, &idx);
      for (size_t i = 0; i < n; ++i) ASSERT_EQ(idx[i], static_cast<int>(i)) << n << " " << offset;
    }
  }
}

TEST(ParticleFilterResample, UnusableWeightsResampleUniformly) {
  std::vector<int> idx;
  lowVarianceResampleIndices({0.0, NAN, -1.0, 0.0}, 8, 0.3, &idx);
  EXPECT_EQ(idx, (std::vector<int>{0, 0, 1, 1, 2, 2, 3, 3}));
  lowVarianceResampleIndices({0.0, 1.0, 0.0}, 3, 0.3, &idx);
  EXPECT_EQ(idx, (std::vector<int>{1, 1, 1}));
}

// ----------------------------------------------------------------------------------------------
// Options, initialization, bookkeeping

TEST(ParticleFilterOptions, ValidateNamesTheBadField) {
  ParticleFilterOptions o;
  EXPECT_EQ(o.validate(), "");
  o.num_particles = 0;
  EXPECT_EQ(o.validate("f."), "f.num_particles must be in [1, 1000000]");
  o = ParticleFilterOptions{};
  o.alpha_slow = 0.2;
  o.alpha_fast = 0.1;
  EXPECT_NE(o.validate().find("alpha_slow"), std::string::npos);
  o = ParticleFilterOptions{};
  o.action.k1 = -1;
  EXPECT_NE(o.validate("f.").find("f.action.k1"), std::string::npos);
  try {
    ParticleFilter pf(o, 1);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ParticleFilterOptions.action.k1"), std::string::npos);
  }
  o = ParticleFilterOptions{};
  o.alpha_slow = 0.0;  // plain MCL
  o.alpha_fast = 0.0;
  EXPECT_EQ(o.validate(), "");
}

TEST(ParticleFilter, InitializeAroundPoseHasTheRequestedSpread) {
  ParticleFilterOptions o;
  o.num_particles = 20000;
  ParticleFilter pf(o, 3);
  pf.initializeAroundPose({1.0, -2.0, 3.0}, 0.2, 0.1, 0.05);
  double sx = 0, sy = 0, sx2 = 0, sy2 = 0, st2 = 0, sw = 0;
  for (const Particle& p : pf.particles()) {
    sx += p.pose.x;
    sy += p.pose.y;
    sx2 += (p.pose.x - 1.0) * (p.pose.x - 1.0);
    sy2 += (p.pose.y + 2.0) * (p.pose.y + 2.0);
    const double dt = geometry::angleDiff(p.pose.theta, 3.0);
    st2 += dt * dt;
    sw += p.weight;
  }
  const double n = o.num_particles;
  EXPECT_NEAR(sx / n, 1.0, 0.01);
  EXPECT_NEAR(sy / n, -2.0, 0.005);
  EXPECT_NEAR(std::sqrt(sx2 / n), 0.2, 0.006);
  EXPECT_NEAR(std::sqrt(sy2 / n), 0.1, 0.003);
  EXPECT_NEAR(std::sqrt(st2 / n), 0.05, 0.0015);
  EXPECT_NEAR(sw, 1.0, 1e-9);
  // Circular mean across the +-pi seam.
  EXPECT_NEAR(geometry::angleDiff(pf.estimate().theta, 3.0), 0.0, 0.005);
}

TEST(ParticleFilter, UniformInitializationCoversOnlyFreeCells) {
  ParticleFilterOptions o;
  o.num_particles = 5000;
  ParticleFilter pf(o, 4);
  EXPECT_FALSE(pf.initializeUniform());  // no free space yet
  common::OccupancyMap map = mcl_test::asymmetricRoom();
  map.origin_x_m = -3.0;
  map.origin_y_m = 1.0;
  map.cells[map.width * 10 + 10] = common::kUnknownCell;
  const sim::World world(map);
  const size_t free = pf.setFreeSpace(map);
  size_t expected_free = 0;
  for (int8_t c : map.cells) expected_free += (c >= 0 && c < 50);
  EXPECT_EQ(free, expected_free);
  ASSERT_TRUE(pf.initializeUniform());
  double min_x = 1e9, max_x = -1e9, sum_c = 0, sum_s = 0;
  for (const Particle& p : pf.particles()) {
    EXPECT_FALSE(world.occupied(p.pose.x, p.pose.y)) << p.pose.x << " " << p.pose.y;
    min_x = std::min(min_x, p.pose.x);
    max_x = std::max(max_x, p.pose.x);
    sum_c += std::cos(p.pose.theta);
    sum_s += std::sin(p.pose.theta);
  }
  EXPECT_LT(min_x, -3.0 + 0.05 + 0.1);
  EXPECT_GT(max_x, -3.0 + 4.05 - 0.1);
  EXPECT_LT(std::hypot(sum_c, sum_s) / o.num_particles, 0.05);  // headings uniform
}

TEST(ParticleFilter, SkipsUpdatesWithoutMotionExceptTheFirst) {
  const common::OccupancyMap map = mcl_test::asymmetricRoom();
  const sim::World world(map);
  GaussianLikelihoodField model{GaussianLikelihoodFieldOptions{}};
  model.setMap(map);
  ParticleFilterOptions o;
  o.num_particles = 200;
  ParticleFilter pf(o, 5);
  const Pose2D truth{1.0, 1.0, 0.0};
  pf.initializeAroundPose(truth, 0.1, 0.1, 0.1);
  const common::LaserRays scan = mcl_test::simulateScan(world, truth);
  UpdateResult r = pf.update({0, 0, 0}, scan, model);  // first: forced
  EXPECT_TRUE(r.updated);
  EXPECT_FALSE(r.moved);
  EXPECT_TRUE(r.resampled);
  EXPECT_GT(r.rays_used, 300);
  EXPECT_GT(r.ess, 0.0);
  EXPECT_LE(r.ess, 200.0 + 1e-9);
  EXPECT_GT(r.w_avg, 0.0);
  EXPECT_EQ(r.w_slow, r.w_avg);  // first average initializes both
  EXPECT_EQ(r.w_fast, r.w_avg);
  const ParticleVector before = pf.particles();
  r = pf.update({0.0001, 0, 0}, scan, model);  // below the gates
  EXPECT_FALSE(r.updated);
  EXPECT_EQ(pf.particles()[7].pose.x, before[7].pose.x);
  r = pf.update({0.01, 0, 0}, scan, model);
  EXPECT_TRUE(r.updated);
  EXPECT_TRUE(r.moved);
  EXPECT_EQ(pf.lastUpdate().ess, r.ess);

  // Without force_first_update the first update waits for motion.
  o.force_first_update = false;
  ParticleFilter lazy(o, 5);
  lazy.initializeAroundPose(truth, 0.1, 0.1, 0.1);
  EXPECT_FALSE(lazy.update({0, 0, 0}, scan, model).updated);
}

TEST(ParticleFilter, EssRatioControlsResampling) {
  const common::OccupancyMap map = mcl_test::asymmetricRoom();
  const sim::World world(map);
  GaussianLikelihoodField model{GaussianLikelihoodFieldOptions{}};
  model.setMap(map);
  ParticleFilterOptions o;
  o.num_particles = 300;
  o.resample_ess_ratio = 0.01;  // ESS is never that low with this tight cloud
  ParticleFilter pf(o, 6);
  const Pose2D truth{1.0, 1.0, 0.0};
  pf.initializeAroundPose(truth, 0.01, 0.01, 0.01);
  const UpdateResult r = pf.update({0, 0, 0}, mcl_test::simulateScan(world, truth), model);
  EXPECT_TRUE(r.updated);
  EXPECT_GT(r.ess, 3.0);
  EXPECT_FALSE(r.resampled);
  double sum = 0, max_w = 0;
  for (const Particle& p : pf.particles()) {
    sum += p.weight;
    max_w = std::max(max_w, p.weight);
  }
  EXPECT_NEAR(sum, 1.0, 1e-9);
  EXPECT_GT(max_w, 1.0 / 300);  // the weights were kept, not reset by resampling
}

TEST(ParticleFilter, SetParticlesAndParticleCount) {
  ParticleFilterOptions o;
  o.num_particles = 4;
  ParticleFilter pf(o, 7);
  pf.setParticles({{{0, 0, 0}, 1.0}, {{1, 0, 0}, 3.0}, {{2, 0, 0}, 0.0}, {{3, 0, 0}, NAN}});
  EXPECT_NEAR(pf.particles()[1].weight, 0.75, 1e-12);
  EXPECT_EQ(pf.particles()[3].weight, 0.0);
  EXPECT_NEAR(pf.estimate().x, 0.75, 1e-12);
  pf.setNumParticles(8);  // low variance: 2 copies of particle 0, 6 of particle 1
  ASSERT_EQ(pf.numParticles(), 8);
  int ones = 0;
  for (const Particle& p : pf.particles()) {
    EXPECT_EQ(p.weight, 1.0 / 8);
    ones += p.pose.x == 1.0;
  }
  EXPECT_EQ(ones, 6);
  EXPECT_EQ(pf.options().num_particles, 8);
  EXPECT_THROW(pf.setNumParticles(0), std::invalid_argument);
  pf.setParticles({{{0, 0, 0}, NAN}, {{2, 0, 0}, 0.0}});  // unusable: uniform
  EXPECT_EQ(pf.particles()[0].weight, 0.5);
  EXPECT_NEAR(pf.estimate().x, 1.0, 1e-12);

  // Top-fraction estimate: the two heaviest of four.
  o.estimate_top_fraction = 0.5;
  ParticleFilter top(o, 7);
  top.setParticles({{{0, 0, 0}, 0.1}, {{10, 0, 0}, 0.4}, {{20, 0, 0}, 0.4}, {{30, 0, 0}, 0.1}});
  EXPECT_NEAR(top.estimate().x, 15.0, 1e-12);
  // setOptions keeps the particles and the odometry reference.
  top.actionModel().updateOdometry({1, 2, 3});
  ParticleFilterOptions o2 = o;
  o2.estimate_top_fraction = 1.0;
  o2.action.k1 = 0.0;
  top.setOptions(o2);
  EXPECT_NEAR(top.estimate().x, 15.0, 1e-12);
  EXPECT_EQ(top.actionModel().options().k1, 0.0);
  EXPECT_TRUE(top.actionModel().initialized());
  EXPECT_EQ(top.actionModel().lastAppliedOdometry().theta, 3.0);
  o2.num_particles = 0;
  EXPECT_THROW(top.setOptions(o2), std::invalid_argument);
}

// ----------------------------------------------------------------------------------------------
// Convergence on a known map, with scans ray-cast in it.

struct Drive {
  Drive(const sim::World& w, const LikelihoodField& m, ParticleFilter& f, const Pose2D& start)
      : world(w), model(m), pf(f), truth(start), odom(geometry::compose(kOdomOffset, start)) {}

  // The odometry frame is an arbitrary rigid transform of the world: only increments matter.
  static constexpr Pose2D kOdomOffset{5.0, -3.0, 1.0};

  const sim::World& world;
  const LikelihoodField& model;
  ParticleFilter& pf;
  Pose2D truth;
  Pose2D odom;  // exact odometry increments; does not see teleports of `truth`
  std::mt19937_64 scan_rng{123};

  UpdateResult step(double ds, double dtheta) {
    truth = geometry::compose(truth, Pose2D{ds, 0.0, dtheta});
    odom = geometry::compose(odom, Pose2D{ds, 0.0, dtheta});
    return start();
  }
  // Updates without moving (the first, forced update).
  UpdateResult start() {
    return pf.update(odom, mcl_test::simulateScan(world, truth, &scan_rng, 0.01), model);
  }
};

// Back and forth along a short loop inside the 4 m room (free of the boxes): 1 m out, turn,
// 1 m back, turn.
void driveLoop(Drive* d, int steps, double* worst_after = nullptr, int settle = 0) {
  for (int i = 0; i < steps; ++i) {
    const int phase = (i / 20) % 4;
    if (phase == 0 || phase == 2) {
      d->step(0.05, 0.0);
    } else {
      d->step(0.0, M_PI / 20);
    }
    if (worst_after != nullptr && i >= settle) {
      *worst_after = std::max(*worst_after, posError(d->pf.estimate(), d->truth));
    }
  }
}

void trackingConverges(const LikelihoodField& model, const char* name) {
  const common::OccupancyMap map = mcl_test::asymmetricRoom();
  const sim::World world(map);
  ParticleFilterOptions o;
  o.num_particles = 1000;
  ParticleFilter pf(o, 21);
  pf.setFreeSpace(map);
  Drive d{world, model, pf, {1.2, 1.3, 0.2}};
  // The cloud is centred 0.3 m and 0.3 rad away from the truth.
  pf.initializeAroundPose({d.truth.x + 0.3, d.truth.y, d.truth.theta + 0.3}, 0.25, 0.25, 0.25);
  d.start();
  double worst = 0.0;
  driveLoop(&d, 80, &worst, 20);
  EXPECT_LT(posError(pf.estimate(), d.truth), 0.05) << name;
  EXPECT_LT(headingError(pf.estimate(), d.truth), 0.05) << name;
  EXPECT_LT(worst, 0.08) << name << ": worst error after settling";
}

TEST(ParticleFilterConvergence, TrackingFromAWrongPoseGaussian) {
  GaussianLikelihoodField model{GaussianLikelihoodFieldOptions{}};
  model.setMap(mcl_test::asymmetricRoom());
  trackingConverges(model, "common::gaussian");
}

TEST(ParticleFilterConvergence, TrackingFromAWrongPoseSimplified) {
  SimplifiedLikelihoodField model{SimplifiedLikelihoodFieldOptions{}};
  model.setMap(mcl_test::toLogOdds(mcl_test::asymmetricRoom()));
  trackingConverges(model, "simplified");
}

TEST(ParticleFilterConvergence, GlobalLocalizationFromUniform) {
  const common::OccupancyMap map = mcl_test::asymmetricRoom();
  const sim::World world(map);
  GaussianLikelihoodFieldOptions mo;
  mo.rays.ray_stride = 4;
  GaussianLikelihoodField model(mo);
  model.setMap(map);
  ParticleFilterOptions o;
  // Over 20 seeds this ends within 5 cm / 0.05 rad in 17 runs; the others lock onto the
  // room's near-symmetric pose (the likelihood field model prefers the truth by ~55 nats, but the
  // first updates collapse the cloud before it is found).
  o.num_particles = 10000;
  ParticleFilter pf(o, 31);
  ASSERT_GT(pf.setFreeSpace(map), 5000u);
  ASSERT_TRUE(pf.initializeUniform());
  Drive d{world, model, pf, {1.2, 1.3, 0.2}};
  d.start();
  driveLoop(&d, 100);
  EXPECT_LT(posError(pf.estimate(), d.truth), 0.05);
  EXPECT_LT(headingError(pf.estimate(), d.truth), 0.05);
}

TEST(ParticleFilterConvergence, KidnappedRobotRecoversWithAugmentedMcl) {
  const common::OccupancyMap map = mcl_test::asymmetricRoom();
  const sim::World world(map);
  GaussianLikelihoodFieldOptions mo;
  mo.rays.ray_stride = 4;
  GaussianLikelihoodField model(mo);
  model.setMap(map);
  ParticleFilterOptions o;
  o.num_particles = 1000;          // default alpha_slow / alpha_fast / max_random_fraction
  o.global_search_candidates = 0;  // augmented MCL's injection alone (the search: below)
  ParticleFilter pf(o, 41);
  pf.setFreeSpace(map);
  Drive d{world, model, pf, {1.2, 1.3, 0.2}};
  pf.initializeAroundPose(d.truth, 0.05, 0.05, 0.05);
  d.start();
  driveLoop(&d, 40);
  ASSERT_LT(posError(pf.estimate(), d.truth), 0.05);
  const double w_slow_before = pf.wSlow();

  // Teleport: odometry does not notice.
  d.truth = {2.3, 2.0, -2.0};
  int recovered_at = -1;
  int injected = 0;
  for (int i = 0; i < 150 && recovered_at < 0; ++i) {
    const UpdateResult r = d.step(i % 40 < 20 ? 0.02 : 0.0, i % 40 < 20 ? 0.0 : 0.05);
    injected += r.random_particles;
    if (posError(pf.estimate(), d.truth) < 0.05 && headingError(pf.estimate(), d.truth) < 0.05) {
      recovered_at = i;
    }
  }
  EXPECT_GT(injected, 0);
  EXPECT_GE(recovered_at, 0) << "estimate " << pf.estimate().x << " " << pf.estimate().y << " "
                             << pf.estimate().theta;
  EXPECT_GT(w_slow_before, 0.0);
}

// The lost-robot search (ParticleFilter file comment, step 7).
TEST(ParticleFilterSearch, FitIsHighWhileTrackingAndTheSearchFindsAKidnappedRobot) {
  const common::OccupancyMap map = mcl_test::asymmetricRoom();
  const sim::World world(map);
  SimplifiedLikelihoodFieldOptions mo;
  mo.rays.interpolate = true;
  SimplifiedLikelihoodField model(mo);
  model.setMap(map);
  ParticleFilterOptions o;
  o.num_particles = 500;
  o.max_random_fraction = 0.0;  // no augmented-MCL injection: only the search can recover
  ParticleFilter pf(o, 43);
  pf.setFreeSpace(map);
  Drive d{world, model, pf, {1.2, 1.3, 0.2}};
  pf.initializeAroundPose(d.truth, 0.02, 0.02, 0.02);
  d.start();
  for (int i = 0; i < 30; ++i) {
    const UpdateResult r = d.step(0.0, 0.1);
    EXPECT_GT(r.fit, o.lost_fit) << i;
    EXPECT_LE(r.fit, 1.0);
    EXPECT_FALSE(r.lost) << i;
    EXPECT_EQ(r.search_particles, 0) << i;
  }
  ASSERT_LT(posError(pf.estimate(), d.truth), 0.05);

  d.truth = {2.3, 2.0, -2.0};  // teleport: odometry does not notice
  const UpdateResult kidnapped = d.step(0.0, 0.1);
  EXPECT_TRUE(kidnapped.lost);
  EXPECT_LT(kidnapped.fit, 0.5);
  EXPECT_GT(kidnapped.best_search_fit, kidnapped.fit);
  EXPECT_GE(kidnapped.search_particles, o.global_search_particles);
  int recovered_at = -1;
  for (int i = 0; i < 20 && recovered_at < 0; ++i) {
    d.step(0.0, 0.1);
    if (posError(pf.estimate(), d.truth) < 0.05 && headingError(pf.estimate(), d.truth) < 0.05) {
      recovered_at = i;
    }
  }
  EXPECT_GE(recovered_at, 0) << "estimate " << pf.estimate().x << " " << pf.estimate().y << " "
                             << pf.estimate().theta;
  EXPECT_FALSE(pf.lastUpdate().lost);
}

TEST(ParticleFilterSearch, OffWithLostFitZeroOrNoCandidates) {
  const common::OccupancyMap map = mcl_test::asymmetricRoom();
  const sim::World world(map);
  SimplifiedLikelihoodField model{SimplifiedLikelihoodFieldOptions{}};
  model.setMap(map);
  for (int variant = 0; variant < 2; ++variant) {
    ParticleFilterOptions o;
    o.num_particles = 300;
    o.max_random_fraction = 0.0;
    if (variant == 0) o.lost_fit = 0.0;
    if (variant == 1) o.global_search_candidates = 0;
    ParticleFilter pf(o, 44);
    pf.setFreeSpace(map);
    Drive d{world, model, pf, {1.2, 1.3, 0.2}};
    pf.initializeAroundPose(d.truth, 0.02, 0.02, 0.02);
    d.start();
    d.truth = {2.3, 2.0, -2.0};
    for (int i = 0; i < 10; ++i) {
      const UpdateResult r = d.step(0.0, 0.1);
      EXPECT_EQ(r.search_particles, 0) << variant;
      EXPECT_GT(posError(pf.estimate(), d.truth), 0.5) << variant;
      EXPECT_EQ(r.lost, variant == 1) << variant;  // lost, but nothing searched
    }
  }
}

TEST(ParticleFilterSearch, ValidateNamesTheBadField) {
  ParticleFilterOptions o;
  o.lost_fit = 1.5;
  EXPECT_NE(o.validate().find("lost_fit"), std::string::npos);
  o = ParticleFilterOptions{};
  o.fit_sigma_m = 0.0;
  EXPECT_NE(o.validate().find("fit_sigma_m"), std::string::npos);
  o = ParticleFilterOptions{};
  o.global_search_candidates = -1;
  EXPECT_NE(o.validate().find("global_search_candidates"), std::string::npos);
  o = ParticleFilterOptions{};
  o.global_search_beams = 0;
  EXPECT_NE(o.validate().find("global_search_beams"), std::string::npos);
  o = ParticleFilterOptions{};
  o.global_search_hypotheses = 0;
  EXPECT_NE(o.validate().find("global_search_hypotheses"), std::string::npos);
  o = ParticleFilterOptions{};
  o.global_search_particles = -1;
  EXPECT_NE(o.validate().find("global_search_particles"), std::string::npos);
  EXPECT_EQ(ParticleFilterOptions{}.validate(), "");
}

TEST(ParticleFilterConvergence, PlainMclInjectsNothing) {
  const common::OccupancyMap map = mcl_test::asymmetricRoom();
  const sim::World world(map);
  GaussianLikelihoodField model{GaussianLikelihoodFieldOptions{}};
  model.setMap(map);
  ParticleFilterOptions o;
  o.num_particles = 300;
  o.alpha_slow = 0.0;
  o.alpha_fast = 0.0;
  ParticleFilter pf(o, 51);
  pf.setFreeSpace(map);
  Drive d{world, model, pf, {1.2, 1.3, 0.2}};
  pf.initializeAroundPose(d.truth, 0.05, 0.05, 0.05);
  d.start();
  d.truth = {2.3, 2.0, -2.0};
  for (int i = 0; i < 10; ++i) {
    const UpdateResult r = d.step(0.02, 0.0);
    EXPECT_EQ(r.random_particles, 0);
    EXPECT_EQ(r.w_slow, 0.0);
  }
}

TEST(ParticleFilterConvergence, SameSeedSameResult) {
  const common::OccupancyMap map = mcl_test::asymmetricRoom();
  const sim::World world(map);
  GaussianLikelihoodField model{GaussianLikelihoodFieldOptions{}};
  model.setMap(map);
  ParticleFilterOptions o;
  o.num_particles = 200;
  Pose2D estimates[2];
  for (int k = 0; k < 2; ++k) {
    ParticleFilter pf(o, 61);
    pf.setFreeSpace(map);
    Drive d{world, model, pf, {1.2, 1.3, 0.2}};
    pf.initializeUniform();
    d.start();
    driveLoop(&d, 10);
    estimates[k] = pf.estimate();
  }
  EXPECT_EQ(estimates[0].x, estimates[1].x);
  EXPECT_EQ(estimates[0].y, estimates[1].y);
  EXPECT_EQ(estimates[0].theta, estimates[1].theta);
}

}  // namespace
}  // namespace mbot::slam
