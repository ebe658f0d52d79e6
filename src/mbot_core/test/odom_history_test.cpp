#include "mbot_core/slam/odom_history.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace mbot::slam {
namespace {

using geometry::Pose2D;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

void expectPose(const Pose2D& p, double x, double y, double theta) {
  EXPECT_NEAR(p.x, x, 1e-12);
  EXPECT_NEAR(p.y, y, 1e-12);
  EXPECT_NEAR(p.theta, theta, 1e-12);
}

TEST(SlamOdomHistory, DefaultOptionsValidateAndBadOnesThrow) {
  const OdomHistoryOptions o;
  EXPECT_EQ(o.validate(), "");
  EXPECT_EQ(o.capacity, 200);
  EXPECT_EQ(o.extrapolation_tolerance_s, 0.0);
  OdomHistoryOptions bad;
  bad.capacity = 1;
  EXPECT_EQ(bad.validate("h."), "h.capacity must be in [2, 1000000]");
  EXPECT_THROW(OdomHistory{bad}, std::invalid_argument);
  bad = OdomHistoryOptions{};
  bad.extrapolation_tolerance_s = -0.01;
  EXPECT_NE(bad.validate().find("extrapolation_tolerance_s"), std::string::npos);
  bad = OdomHistoryOptions{};
  bad.backwards_jump_reset_s = kNaN;
  EXPECT_NE(bad.validate().find("backwards_jump_reset_s"), std::string::npos);
}

TEST(SlamOdomHistory, EmptyAnswersNothing) {
  const OdomHistory h;
  Pose2D p{7, 8, 9};
  EXPECT_TRUE(h.empty());
  EXPECT_FALSE(h.at(0.0, &p));
  EXPECT_TRUE(std::isnan(h.oldest()));
  EXPECT_TRUE(std::isnan(h.newest()));
  expectPose(p, 7, 8, 9);  // untouched
}

TEST(SlamOdomHistory, InterpolatesLinearlyAndReturnsSamplesExactly) {
  OdomHistory h;
  EXPECT_EQ(h.push(1.0, {0.0, 0.0, 0.0}), OdomPushResult::kAdded);
  EXPECT_EQ(h.push(2.0, {1.0, -2.0, 0.5}), OdomPushResult::kAdded);
  EXPECT_EQ(h.push(4.0, {1.0, 2.0, 1.5}), OdomPushResult::kAdded);
  EXPECT_EQ(h.oldest(), 1.0);
  EXPECT_EQ(h.newest(), 4.0);
  Pose2D p;
  ASSERT_TRUE(h.at(1.25, &p));
  expectPose(p, 0.25, -0.5, 0.125);
  ASSERT_TRUE(h.at(3.0, &p));
  expectPose(p, 1.0, 0.0, 1.0);
  ASSERT_TRUE(h.at(2.0, &p));
  expectPose(p, 1.0, -2.0, 0.5);
  ASSERT_TRUE(h.at(1.0, &p));
  expectPose(p, 0.0, 0.0, 0.0);
  ASSERT_TRUE(h.at(4.0, &p));
  expectPose(p, 1.0, 2.0, 1.5);
  // Outside [oldest, newest] with the default 0 tolerance, or a bad time: no answer.
  EXPECT_FALSE(h.at(0.999, &p));
  EXPECT_FALSE(h.at(4.001, &p));
  EXPECT_FALSE(h.at(kNaN, &p));
  EXPECT_FALSE(h.covers(4.001));
  EXPECT_TRUE(h.covers(4.0));
}

TEST(SlamOdomHistory, ThetaTakesTheShortestArcAcrossPi) {
  OdomHistory h;
  h.push(0.0, {0.0, 0.0, 3.0});
  h.push(1.0, {0.0, 0.0, -3.0});  // 2 pi - 6 = 0.283 rad counter-clockwise, not 6 rad back
  Pose2D p;
  ASSERT_TRUE(h.at(0.5, &p));
  EXPECT_NEAR(std::fabs(p.theta), M_PI, 1e-12);
  ASSERT_TRUE(h.at(0.25, &p));
  EXPECT_NEAR(p.theta, 3.0 + 0.25 * (2.0 * M_PI - 6.0), 1e-12);
  ASSERT_TRUE(h.at(0.75, &p));
  EXPECT_NEAR(p.theta, -3.0 - 0.25 * (2.0 * M_PI - 6.0), 1e-12);
}

TEST(SlamOdomHistory, ExtrapolatesWithinTheToleranceOnly) {
  OdomHistoryOptions o;
  o.extrapolation_tolerance_s = 0.02;
  OdomHistory h(o);
  h.push(1.0, {5.0, 0.0, 0.0});
  Pose2D p;
  ASSERT_TRUE(h.at(1.01, &p));  // one sample: held
  expectPose(p, 5.0, 0.0, 0.0);
  h.push(1.1, {6.0, 1.0, 0.1});  // 10 m/s, 10 m/s, 1 rad/s
  ASSERT_TRUE(h.at(1.12, &p));
  expectPose(p, 6.2, 1.2, 0.12);
  ASSERT_TRUE(h.at(0.98, &p));
  expectPose(p, 4.8, -0.2, -0.02);
  EXPECT_FALSE(h.at(1.1201, &p));
  EXPECT_FALSE(h.at(0.9799, &p));
}

TEST(SlamOdomHistory, RejectsBadSamplesAndClearsOnClockJumps) {
  OdomHistory h;  // reset after a 1 s jump back
  EXPECT_EQ(h.push(kNaN, {}), OdomPushResult::kRejectedNonFinite);
  EXPECT_EQ(h.push(0.0, {kInf, 0.0, 0.0}), OdomPushResult::kRejectedNonFinite);
  EXPECT_EQ(h.push(0.0, {0.0, 0.0, kNaN}), OdomPushResult::kRejectedNonFinite);
  EXPECT_TRUE(h.empty());
  EXPECT_EQ(h.push(10.0, {1.0, 0.0, 0.0}), OdomPushResult::kAdded);
  EXPECT_EQ(h.push(10.1, {2.0, 0.0, 0.0}), OdomPushResult::kAdded);
  // Same time, or slightly older: out of order, ignored.
  EXPECT_EQ(h.push(10.1, {9.0, 0.0, 0.0}), OdomPushResult::kRejectedOutOfOrder);
  EXPECT_EQ(h.push(10.05, {9.0, 0.0, 0.0}), OdomPushResult::kRejectedOutOfOrder);
  EXPECT_EQ(h.size(), 2u);
  Pose2D p;
  ASSERT_TRUE(h.at(10.05, &p));
  expectPose(p, 1.5, 0.0, 0.0);
  // A bag loop: back to t = 3. The old samples are gone.
  EXPECT_EQ(h.push(3.0, {-1.0, 0.0, 0.0}), OdomPushResult::kRestarted);
  EXPECT_EQ(h.size(), 1u);
  EXPECT_EQ(h.oldest(), 3.0);
  EXPECT_FALSE(h.at(10.05, &p));
  // A theta outside (-pi, pi] is stored wrapped.
  EXPECT_EQ(h.push(3.1, {0.0, 0.0, 2.0 * M_PI + 0.5}), OdomPushResult::kAdded);
  ASSERT_TRUE(h.at(3.1, &p));
  EXPECT_NEAR(p.theta, 0.5, 1e-12);
}

TEST(SlamOdomHistory, FullBufferDropsTheOldest) {
  OdomHistoryOptions o;
  o.capacity = 3;
  OdomHistory h(o);
  for (int i = 0; i < 7; ++i) h.push(i * 0.01, {static_cast<double>(i), 0.0, 0.0});
  EXPECT_EQ(h.size(), 3u);
  EXPECT_EQ(h.capacity(), 3u);
  EXPECT_DOUBLE_EQ(h.oldest(), 0.04);
  EXPECT_DOUBLE_EQ(h.newest(), 0.06);
  EXPECT_EQ(h.sample(0).pose.x, 4.0);
  Pose2D p;
  EXPECT_FALSE(h.at(0.035, &p));
  ASSERT_TRUE(h.at(0.055, &p));
  EXPECT_NEAR(p.x, 5.5, 1e-9);
  h.clear();
  EXPECT_TRUE(h.empty());
}

// The binary search agrees with a linear scan on a long, wrapped-around history at
// irregular times.
TEST(SlamOdomHistory, LookupMatchesALinearScan) {
  OdomHistory h;  // 200 samples
  double t = 0.0;
  for (int i = 0; i < 450; ++i) {
    t += 0.005 + 0.01 * ((i * 7919) % 13) / 13.0;
    h.push(t, {std::sin(0.1 * i), 0.01 * i, 0.3 * i});
  }
  ASSERT_EQ(h.size(), 200u);
  for (int q = 0; q <= 1000; ++q) {
    const double tq = h.oldest() + (h.newest() - h.oldest()) * q / 1000.0;
    size_t k = 0;
    while (k + 2 < h.size() && h.sample(k + 1).t_s <= tq) ++k;
    const OdomSample& a = h.sample(k);
    const OdomSample& b = h.sample(k + 1);
    const double f = (tq - a.t_s) / (b.t_s - a.t_s);
    Pose2D p;
    ASSERT_TRUE(h.at(tq, &p));
    EXPECT_NEAR(p.x, a.pose.x + f * (b.pose.x - a.pose.x), 1e-9) << q;
    EXPECT_NEAR(p.y, a.pose.y + f * (b.pose.y - a.pose.y), 1e-9) << q;
  }
}

}  // namespace
}  // namespace mbot::slam
