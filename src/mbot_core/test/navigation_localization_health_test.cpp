#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "mbot_core/navigation/localization_health.h"

namespace mbot::navigation {
namespace {

using geometry::Pose2D;

LocalizationHealthOptions options() {
  LocalizationHealthOptions o;
  o.max_speed_m_s = 1.0;
  o.max_angular_speed_rad_s = 2.0;
  o.jump_margin_m = 0.1;
  o.jump_margin_rad = 0.2;
  o.max_std_xy_m = 0.2;
  o.max_std_yaw_rad = 0.4;
  o.map_margin_m = 0.5;
  o.recovery_hold_s = 0.5;
  return o;
}

std::array<double, 36> cov(double std_x, double std_y, double std_yaw) {
  std::array<double, 36> c{};
  c[0] = std_x * std_x;
  c[7] = std_y * std_y;
  c[35] = std_yaw * std_yaw;
  return c;
}

common::OccupancyMap map4x4() {  // x, y in [0, 4]
  common::OccupancyMap m;
  m.width = m.height = 80;
  m.resolution_m = 0.05;
  m.cells.assign(80 * 80, common::kFreeCell);
  return m;
}

TEST(LocalizationHealth, ValidatesOptionsNamingTheField) {
  LocalizationHealthOptions o = options();
  EXPECT_EQ(o.validate("/n/"), "");
  o.jump_margin_m = 0.0;
  EXPECT_NE(o.validate("/n/").find("/n/jump_margin_m"), std::string::npos);
  o = options();
  o.max_std_yaw_rad = 4.0;
  EXPECT_NE(o.validate().find("max_std_yaw_rad"), std::string::npos);
  o = options();
  o.recovery_hold_s = -1.0;
  EXPECT_NE(o.validate().find("recovery_hold_s"), std::string::npos);
  o.recovery_hold_s = std::nan("");
  EXPECT_THROW(LocalizationHealth h(o), std::invalid_argument);
}

TEST(LocalizationHealth, SmoothMotionWithSmallCorrectionsStaysHealthy) {
  LocalizationHealth h(options());
  h.setMap(map4x4());
  const std::array<double, 36> c = cov(0.03, 0.03, 0.05);
  h.setCovariance(c.data(), c.size());
  // 1 m/s (the maximum) for 2 s at 20 Hz, plus a 0.09 m correction every 8th update.
  double x = 1.0;
  for (int i = 0; i <= 40; ++i) {
    x += 0.05 + (i % 8 == 7 ? 0.09 : 0.0);
    const HealthVerdict v = h.updatePose({std::min(x, 3.9), 2.0, 0.0}, 0.05 * i);
    ASSERT_TRUE(v.healthy) << i << ": " << v.reason;
    EXPECT_FALSE(v.became_lost);
  }
  EXPECT_NEAR(h.maxJumpExcessM(), 0.09, 1e-9);
}

TEST(LocalizationHealth, JumpBoundary) {
  // dt 0.1 s at 1 m/s: 0.1 m plus the 0.1 m margin = 0.2 m allowed.
  {
    LocalizationHealth h(options());
    h.updatePose({1.0, 1.0, 0.0}, 10.0);
    EXPECT_TRUE(h.updatePose({1.0, 1.2 - 1e-9, 0.0}, 10.1).healthy);
  }
  {
    LocalizationHealth h(options());
    h.updatePose({1.0, 1.0, 0.0}, 10.0);
    const HealthVerdict v = h.updatePose({1.0, 1.2 + 1e-6, 0.0}, 10.1);
    EXPECT_FALSE(v.healthy);
    EXPECT_TRUE(v.became_lost);
    EXPECT_NE(v.reason.find("pose jumped"), std::string::npos) << v.reason;
    EXPECT_NE(v.reason.find("jump_margin_m"), std::string::npos) << v.reason;
  }
  {
    // Same stamp: only the margin.
    LocalizationHealth h(options());
    h.updatePose({1.0, 1.0, 0.0}, 10.0);
    EXPECT_TRUE(h.updatePose({1.0 + 0.1 - 1e-9, 1.0, 0.0}, 10.0).healthy);
    EXPECT_FALSE(h.updatePose({1.0 + 0.2 + 1e-6, 1.0, 0.0}, 10.0).healthy);
  }
}

TEST(LocalizationHealth, HeadingJumpBoundaryAcrossPi) {
  // dt 0.1 s at 2 rad/s: 0.2 rad plus the 0.2 rad margin = 0.4 rad allowed, the short way round.
  {
    LocalizationHealth h(options());
    h.updatePose({1.0, 1.0, 3.0}, 0.0);
    EXPECT_TRUE(h.updatePose({1.0, 1.0, 3.0 + 0.4 - 1e-9 - 2.0 * M_PI}, 0.1).healthy);
  }
  {
    LocalizationHealth h(options());
    h.updatePose({1.0, 1.0, 3.0}, 0.0);
    const HealthVerdict v = h.updatePose({1.0, 1.0, 3.0 + 0.4 + 1e-6 - 2.0 * M_PI}, 0.1);
    EXPECT_FALSE(v.healthy);
    EXPECT_NE(v.reason.find("heading jumped"), std::string::npos) << v.reason;
  }
}

TEST(LocalizationHealth, RecoversOnlyAfterTheHoldTime) {
  LocalizationHealth h(options());
  h.updatePose({1.0, 1.0, 0.0}, 0.0);
  ASSERT_FALSE(h.updatePose({3.0, 3.0, 0.0}, 0.05).healthy);  // relocalised 2.8 m away
  // Healthy inputs from the next update (0.10 s) on: held lost until 0.10 + 0.5 s.
  for (int i = 2; i < 12; ++i) {
    const HealthVerdict v = h.updatePose({3.0, 3.0, 0.0}, 0.05 * i);
    EXPECT_FALSE(v.healthy) << i;
    EXPECT_FALSE(v.recovered);
    EXPECT_NE(v.reason.find("recovering"), std::string::npos) << v.reason;
    EXPECT_NE(v.reason.find("pose jumped"), std::string::npos) << v.reason;
  }
  const HealthVerdict v = h.updatePose({3.0, 3.0, 0.0}, 0.60 + 1e-9);
  EXPECT_TRUE(v.healthy) << v.reason;
  EXPECT_TRUE(v.recovered);
  EXPECT_TRUE(v.reason.empty());
  EXPECT_FALSE(h.updatePose({3.0, 3.0, 0.0}, 0.65).recovered);  // only once
}

TEST(LocalizationHealth, ABadInputDuringTheHoldRestartsIt) {
  LocalizationHealth h(options());
  h.updatePose({1.0, 1.0, 0.0}, 0.0);
  h.updatePose({3.0, 3.0, 0.0}, 0.1);                        // lost
  h.updatePose({3.0, 3.0, 0.0}, 0.2);                        // healthy since 0.2
  h.updatePose({1.0, 1.0, 0.0}, 0.5);                        // jumps again: lost
  EXPECT_FALSE(h.updatePose({1.0, 1.0, 0.0}, 0.8).healthy);  // healthy since 0.8
  EXPECT_FALSE(h.updatePose({1.0, 1.0, 0.0}, 1.2).healthy);
  EXPECT_TRUE(h.updatePose({1.0, 1.0, 0.0}, 1.3).healthy);
}

TEST(LocalizationHealth, SpreadBoundaryAndRecovery) {
  LocalizationHealth h(options());
  std::array<double, 36> c = cov(0.2, 0.2, 0.4);  // exactly at the maxima: healthy
  h.setCovariance(c.data(), c.size());
  EXPECT_TRUE(h.updatePose({1.0, 1.0, 0.0}, 0.0).healthy);
  c = cov(0.2, 0.2001, 0.1);
  h.setCovariance(c.data(), c.size());
  HealthVerdict v = h.updatePose({1.0, 1.0, 0.0}, 0.1);
  EXPECT_FALSE(v.healthy);
  EXPECT_NE(v.reason.find("particle spread"), std::string::npos) << v.reason;
  EXPECT_NE(v.reason.find("covariance[7]"), std::string::npos) << v.reason;
  c = cov(0.1, 0.1, 0.4001);
  h.setCovariance(c.data(), c.size());
  v = h.updatePose({1.0, 1.0, 0.0}, 0.2);
  EXPECT_NE(v.reason.find("covariance[35]"), std::string::npos) << v.reason;
  // It stays in force until a new covariance comes.
  EXPECT_FALSE(h.updatePose({1.0, 1.0, 0.0}, 5.0).healthy);
  c = cov(0.05, 0.05, 0.05);
  h.setCovariance(c.data(), c.size());
  EXPECT_FALSE(h.updatePose({1.0, 1.0, 0.0}, 5.1).healthy);  // hold starts
  EXPECT_TRUE(h.updatePose({1.0, 1.0, 0.0}, 5.6).recovered);
}

TEST(LocalizationHealth, Huge1e300CovarianceAndNonFiniteVarianceAreLost) {
  LocalizationHealth h(options());
  std::array<double, 36> c = cov(0.1, 0.1, 0.1);
  c[0] = 1e300;
  h.setCovariance(c.data(), c.size());
  EXPECT_FALSE(h.updatePose({1.0, 1.0, 0.0}, 0.0).healthy);
  c[0] = std::numeric_limits<double>::quiet_NaN();
  h.setCovariance(c.data(), c.size());
  EXPECT_NE(h.updatePose({1.0, 1.0, 0.0}, 0.1).reason.find("not finite"), std::string::npos);
  c[0] = -0.01;
  h.setCovariance(c.data(), c.size());
  EXPECT_NE(h.updatePose({1.0, 1.0, 0.0}, 0.2).reason.find("negative"), std::string::npos);
}

TEST(LocalizationHealth, OffTheMapBoundary) {
  LocalizationHealth h(options());
  // Without a map there is no bounds check.
  EXPECT_TRUE(h.updatePose({100.0, 100.0, 0.0}, 0.0).healthy);
  h.reset();
  h.setMap(map4x4());
  EXPECT_TRUE(h.updatePose({4.5, 2.0, 0.0}, 0.0).healthy);  // edge plus the 0.5 m margin
  LocalizationHealth g(options());
  g.setMap(map4x4());
  const HealthVerdict v = g.updatePose({4.5 + 1e-6, 2.0, 0.0}, 0.0);
  EXPECT_FALSE(v.healthy);
  EXPECT_NE(v.reason.find("off the map"), std::string::npos) << v.reason;
  // The 1e148 pose of the 1e300 /initialpose, and (1e9, 1e9).
  LocalizationHealth k(options());
  k.setMap(map4x4());
  EXPECT_FALSE(k.updatePose({-1.6e148, 1.0, 0.0}, 0.0).healthy);
  EXPECT_FALSE(k.updatePose({1e9, 1e9, 0.0}, 10.0).healthy);
}

TEST(LocalizationHealth, NonFinitePoseAndTimeGoingBack) {
  LocalizationHealth h(options());
  h.updatePose({1.0, 1.0, 0.0}, 1.0);
  HealthVerdict v = h.updatePose({std::nan(""), 1.0, 0.0}, 1.1);
  EXPECT_FALSE(v.healthy);
  EXPECT_NE(v.reason.find("not finite"), std::string::npos) << v.reason;
  LocalizationHealth g(options());
  g.updatePose({1.0, 1.0, 0.0}, 1.0);
  v = g.updatePose({1.0, 1.0, 0.0}, 0.9);
  EXPECT_FALSE(v.healthy);
  EXPECT_NE(v.reason.find("back in time"), std::string::npos) << v.reason;
  // The new stamp is the reference from then on.
  EXPECT_FALSE(g.updatePose({1.0, 1.0, 0.0}, 1.0).healthy);
  EXPECT_TRUE(g.updatePose({1.0, 1.0, 0.0}, 1.5).healthy);
}

TEST(LocalizationHealth, ResetForgetsTheReferencePose) {
  LocalizationHealth h(options());
  h.updatePose({1.0, 1.0, 0.0}, 0.0);
  h.reset();
  EXPECT_TRUE(h.updatePose({3.0, 3.0, 0.0}, 0.05).healthy);
}

}  // namespace
}  // namespace mbot::navigation
