#include "mbot_core/slam/scan_preparation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace mbot::slam {
namespace {

using geometry::Pose2D;

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr double kTol = 1e-5;  // rays are stored as float

void expectRay(const common::LaserRay& r, double ox, double oy, double ex, double ey, bool hit) {
  EXPECT_NEAR(r.origin_x, ox, kTol);
  EXPECT_NEAR(r.origin_y, oy, kTol);
  EXPECT_NEAR(r.end_x, ex, kTol);
  EXPECT_NEAR(r.end_y, ey, kTol);
  EXPECT_EQ(r.hit, hit);
}

LaserScan scanOf(std::vector<float> ranges, double angle_min, double angle_increment) {
  LaserScan s;
  s.stamp_s = 10.0;
  s.angle_min = angle_min;
  s.angle_increment = angle_increment;
  s.time_increment = 0.001;
  s.range_min = 0.1;
  s.range_max = 12.0;
  s.ranges = std::move(ranges);
  return s;
}

TEST(SlamScanPreparation, OptionsValidate) {
  const ScanPreparationOptions o;
  EXPECT_EQ(o.validate(), "");
  EXPECT_EQ(o.max_range_m, 5.0);
  EXPECT_TRUE(o.deskew);
  EXPECT_EQ(o.out_of_history, OutOfHistoryPolicy::kFallBackToNoDeskew);
  ScanPreparationOptions bad;
  bad.max_range_m = 0.0;
  EXPECT_EQ(bad.validate("p."), "p.max_range_m must be finite and > 0");
  EXPECT_THROW(ScanPreparer{bad}, std::invalid_argument);
  bad = ScanPreparationOptions{};
  bad.min_range_m = 6.0;
  EXPECT_NE(bad.validate().find("min_range_m"), std::string::npos);
}

TEST(SlamScanPreparation, LatestRayTime) {
  LaserScan s = scanOf({1, 1, 1, 1, 1}, 0.0, 0.1);
  EXPECT_DOUBLE_EQ(latestRayTime(s), 10.004);
  s.time_increment = -0.001;  // rays listed newest first
  EXPECT_DOUBLE_EQ(latestRayTime(s), 10.0);
  s.ranges.clear();
  EXPECT_DOUBLE_EQ(latestRayTime(s), 10.0);
}

// The mapper's range rules, ray by ray, with the laser at the body origin.
TEST(SlamScanPreparation, RangeRulesMatchTheMapper) {
  ScanPreparationOptions o;
  o.max_range_m = 3.0;
  o.min_range_m = 0.5;  // stricter than the scan's 0.1
  const ScanPreparer prep(o);
  // All rays along +x (increment 0).
  const LaserScan s = scanOf({2.0f, kInf, 12.0f, 4.5f, 3.0f, kNaN, -kInf, 0.3f, 0.05f}, 0.0, 0.0);
  common::LaserRays out;
  out.rays.resize(50);  // replaced, not appended to
  const ScanPreparationStats st = prep.prepare(s, {}, 10.0, nullptr, &out);
  EXPECT_EQ(st.deskew, DeskewStatus::kOff);
  EXPECT_FALSE(st.deskewApplied());
  EXPECT_EQ(out.stamp_s, 10.0);
  ASSERT_EQ(out.rays.size(), 5u);
  EXPECT_EQ(out.rays_skipped, 4);  // NaN, -inf, 0.3 < 0.5, 0.05 < 0.1
  EXPECT_EQ(st.rays_hit, 2);
  EXPECT_EQ(st.rays_no_return, 3);
  expectRay(out.rays[0], 0, 0, 2.0, 0, true);
  expectRay(out.rays[1], 0, 0, 3.0, 0, false);  // +inf: no return, cleared to 3 m
  expectRay(out.rays[2], 0, 0, 3.0, 0, false);  // = range_max
  expectRay(out.rays[3], 0, 0, 3.0, 0, false);  // beyond max_range_m
  expectRay(out.rays[4], 0, 0, 3.0, 0, true);   // exactly max_range_m is still a hit
  // The one-shot form gives the same.
  common::LaserRays again;
  EXPECT_EQ(prepareScan(s, {}, 10.0, nullptr, o, &again).rays_hit, 2);
  ASSERT_EQ(again.rays.size(), 5u);
  EXPECT_EQ(again.rays[3].end_x, out.rays[3].end_x);
  ScanPreparationOptions bad = o;
  bad.max_range_m = -1.0;
  EXPECT_THROW(prepareScan(s, {}, 10.0, nullptr, bad, &again), std::invalid_argument);
  // An infinite range_max defers to max_range_m; a smaller one narrows it.
  LaserScan s2 = scanOf({kInf}, 0.0, 0.0);
  s2.range_max = 2.0;
  prep.prepare(s2, {}, 10.0, nullptr, &out);
  ASSERT_EQ(out.rays.size(), 1u);
  expectRay(out.rays[0], 0, 0, 2.0, 0, false);
}

// The MBot's laser is mounted backwards (yaw pi) and the ROS RPLidar driver lists its rays
// clockwise (negative increment): bearing pi in the laser frame is straight ahead.
TEST(SlamScanPreparation, MountAndClockwiseIncrement) {
  const ScanPreparer prep(ScanPreparationOptions{});
  const Pose2D mount{0.1, 0.02, M_PI};
  const LaserScan s = scanOf({1.0f, 2.0f, 0.5f}, M_PI, -M_PI / 2.0);
  common::LaserRays out;
  prep.prepare(s, mount, 10.0, nullptr, &out);
  ASSERT_EQ(out.rays.size(), 3u);
  expectRay(out.rays[0], 0.1, 0.02, 1.1, 0.02, true);        // ahead
  expectRay(out.rays[1], 0.1, 0.02, 0.1, -1.98, true);       // laser +y = body -y: right
  expectRay(out.rays[2], 0.1, 0.02, 0.1 - 0.5, 0.02, true);  // laser 0 = body behind
}

TEST(SlamScanPreparation, BadScansAreRejectedWhole) {
  const ScanPreparer prep(ScanPreparationOptions{});
  common::LaserRays out;
  LaserScan s = scanOf({1.0f, 2.0f}, 0.0, 0.1);
  s.angle_increment = std::nan("");
  ScanPreparationStats st = prep.prepare(s, {}, 10.0, nullptr, &out);
  EXPECT_EQ(st.deskew, DeskewStatus::kScanRejected);
  EXPECT_TRUE(out.rays.empty());
  EXPECT_EQ(out.rays_skipped, 2);
  s = scanOf({1.0f, 2.0f}, 0.0, 0.1);
  st = prep.prepare(s, {0.0, std::nan(""), 0.0}, 10.0, nullptr, &out);
  EXPECT_EQ(out.rays_skipped, 2);
  st = prep.prepare(s, {}, std::numeric_limits<double>::infinity(), nullptr, &out);
  EXPECT_EQ(st.deskew, DeskewStatus::kScanRejected);
  EXPECT_EQ(out.rays_skipped, 2);
}

// Hand-checked de-skew with rotation and translation. Odometry: at t = 0 the body is at
// (0, 0) facing +x, at t = 1 at (1, 0) facing +y (interpolated: (0.5, 0, pi/4) at t = 0.5).
// Laser mounted at (0.1, 0) yawed pi; two clockwise rays at t = 0 (bearing pi, 1 m) and t = 0.5
// (bearing pi/2, 2 m); reference time 1 (the body frame at (1, 0) facing +y: body x = world y,
// body y = -world x).
TEST(SlamScanPreparation, DeskewHandChecked) {
  OdomHistory odom;
  odom.push(0.0, {0.0, 0.0, 0.0});
  odom.push(1.0, {1.0, 0.0, M_PI / 2.0});
  LaserScan s = scanOf({1.0f, 2.0f}, M_PI, -M_PI / 2.0);
  s.stamp_s = 0.0;
  s.time_increment = 0.5;
  const Pose2D mount{0.1, 0.0, M_PI};
  const ScanPreparer prep(ScanPreparationOptions{});
  common::LaserRays out;
  ScanPreparationStats st = prep.prepare(s, mount, 1.0, &odom, &out);
  EXPECT_EQ(st.deskew, DeskewStatus::kApplied);
  EXPECT_EQ(st.rays_outside_history, 0);
  ASSERT_EQ(out.rays.size(), 2u);
  // Ray 0: laser at world (0.1, 0) looking -x, bearing pi -> along world +x to (1.1, 0).
  // Relative to the reference body at (1, 0): origin (-0.9, 0) -> body (0, 0.9), end (0.1, 0)
  // -> body (0, -0.1).
  expectRay(out.rays[0], 0.0, 0.9, 0.0, -0.1, true);
  // Ray 1: body (0.5, 0, pi/4), laser at world (0.5 + 0.1 c, 0.1 c) (c = cos 45 deg) with yaw
  // 5pi/4, bearing pi/2 -> world direction -pi/4, 2 m. Relative to (1, 0): origin
  // (-0.5 + 0.1 c, 0.1 c) -> body (0.1 c, 0.5 - 0.1 c); end (-0.5 + 2.1 c, -1.9 c) -> body
  // (-1.9 c, 0.5 - 2.1 c).
  const double c = std::sqrt(0.5);
  expectRay(out.rays[1], 0.1 * c, 0.5 - 0.1 * c, -1.9 * c, 0.5 - 2.1 * c, true);

  // Without odometry (or with de-skew off) both rays come from the mount.
  st = prep.prepare(s, mount, 1.0, nullptr, &out);
  EXPECT_EQ(st.deskew, DeskewStatus::kOff);
  ASSERT_EQ(out.rays.size(), 2u);
  expectRay(out.rays[0], 0.1, 0.0, 1.1, 0.0, true);
  expectRay(out.rays[1], 0.1, 0.0, 0.1, -2.0, true);
  ScanPreparationOptions off;
  off.deskew = false;
  EXPECT_EQ(ScanPreparer(off).prepare(s, mount, 1.0, &odom, &out).deskew, DeskewStatus::kOff);
  // No ray timing: the same, reported as such.
  s.time_increment = 0.0;
  EXPECT_EQ(prep.prepare(s, mount, 1.0, &odom, &out).deskew, DeskewStatus::kNoRayTiming);
  expectRay(out.rays[1], 0.1, 0.0, 0.1, -2.0, true);
}

// A robot turning in place at pi/2 rad/s, two rays along the laser's +x fired 1 s apart:
// the reference time decides which one is "unchanged".
TEST(SlamScanPreparation, DeskewRotationAndReferenceTime) {
  OdomHistory odom;
  for (int i = 0; i <= 10; ++i) odom.push(0.1 * i, {0.0, 0.0, M_PI / 2.0 * 0.1 * i});
  LaserScan s = scanOf({1.0f, 1.0f}, 0.0, 0.0);
  s.stamp_s = 0.0;
  s.time_increment = 1.0;
  const ScanPreparer prep(ScanPreparationOptions{});
  common::LaserRays out;
  // Reference = last ray (the node's convention): ray 0 was fired a quarter turn earlier,
  // i.e. to the body's right now.
  ASSERT_TRUE(prep.prepare(s, {}, latestRayTime(s), &odom, &out).deskewApplied());
  EXPECT_EQ(out.stamp_s, 1.0);
  ASSERT_EQ(out.rays.size(), 2u);
  expectRay(out.rays[0], 0, 0, 0, -1, true);
  expectRay(out.rays[1], 0, 0, 1, 0, true);
  // Reference = scan stamp: ray 1 points to the left of the body at t = 0.
  ASSERT_TRUE(prep.prepare(s, {}, s.stamp_s, &odom, &out).deskewApplied());
  expectRay(out.rays[0], 0, 0, 1, 0, true);
  expectRay(out.rays[1], 0, 0, 0, 1, true);
  // A negative time increment: ray 1 is the older one.
  s.stamp_s = 1.0;
  s.time_increment = -1.0;
  ASSERT_TRUE(prep.prepare(s, {}, latestRayTime(s), &odom, &out).deskewApplied());
  expectRay(out.rays[0], 0, 0, 1, 0, true);
  expectRay(out.rays[1], 0, 0, 0, -1, true);
}

TEST(SlamScanPreparation, RaysOutsideTheHistory) {
  OdomHistory odom;
  odom.push(0.0, {0.0, 0.0, 0.0});
  odom.push(1.0, {0.0, 0.0, 1.0});
  // Rays at t = 0.5, 1.0, 1.5 (NaN, skipped, at 2.0 is not counted as outside).
  LaserScan s = scanOf({1.0f, 1.0f, 1.0f, kNaN}, 0.0, 0.0);
  s.stamp_s = 0.5;
  s.time_increment = 0.5;
  common::LaserRays out;
  // Default: fall back to no de-skew for the whole scan.
  ScanPreparationStats st = ScanPreparer(ScanPreparationOptions{}).prepare(s, {}, 1.0, &odom, &out);
  EXPECT_EQ(st.deskew, DeskewStatus::kOutsideHistory);
  EXPECT_EQ(st.rays_outside_history, 1);
  ASSERT_EQ(out.rays.size(), 3u);
  EXPECT_EQ(out.rays_skipped, 1);
  for (const common::LaserRay& r : out.rays) expectRay(r, 0, 0, 1, 0, true);
  // kSkipRays: the covered rays are de-skewed, the other one dropped.
  ScanPreparationOptions o;
  o.out_of_history = OutOfHistoryPolicy::kSkipRays;
  const ScanPreparer skip(o);
  st = skip.prepare(s, {}, 1.0, &odom, &out);
  EXPECT_EQ(st.deskew, DeskewStatus::kApplied);
  EXPECT_EQ(st.rays_outside_history, 1);
  EXPECT_EQ(out.rays_skipped, 2);
  ASSERT_EQ(out.rays.size(), 2u);
  expectRay(out.rays[0], 0, 0, std::cos(-0.5), std::sin(-0.5), true);
  expectRay(out.rays[1], 0, 0, 1, 0, true);
  // A reference time the history does not cover: nothing can be de-skewed.
  st = ScanPreparer(ScanPreparationOptions{}).prepare(s, {}, 1.5, &odom, &out);
  EXPECT_EQ(st.deskew, DeskewStatus::kOutsideHistory);
  EXPECT_EQ(st.rays_outside_history, 3);
  EXPECT_EQ(out.rays.size(), 3u);
  st = skip.prepare(s, {}, 1.5, &odom, &out);
  EXPECT_EQ(st.deskew, DeskewStatus::kOutsideHistory);
  EXPECT_TRUE(out.rays.empty());
  EXPECT_EQ(out.rays_skipped, 4);
  // The tolerance lets the history answer slightly past its newest sample.
  OdomHistoryOptions ho;
  ho.extrapolation_tolerance_s = 0.5;
  OdomHistory lenient(ho);
  lenient.push(0.0, {0.0, 0.0, 0.0});
  lenient.push(1.0, {0.0, 0.0, 1.0});
  st = ScanPreparer(ScanPreparationOptions{}).prepare(s, {}, 1.0, &lenient, &out);
  EXPECT_EQ(st.deskew, DeskewStatus::kApplied);
  expectRay(out.rays[2], 0, 0, std::cos(0.5), std::sin(0.5), true);
}

}  // namespace
}  // namespace mbot::slam
