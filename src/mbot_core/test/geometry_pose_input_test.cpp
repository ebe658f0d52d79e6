#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>

#include "mbot_core/geometry/pose_input.h"

namespace mbot::geometry {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

PoseInput yawPose(double x, double y, double yaw) {
  PoseInput p;
  p.x = x;
  p.y = y;
  p.qz = std::sin(0.5 * yaw);
  p.qw = std::cos(0.5 * yaw);
  return p;
}

// Rotation by `angle` about the x axis (roll), then yaw: q = q_yaw * q_roll.
PoseInput rolled(double roll, double yaw = 0.0) {
  const double cr = std::cos(0.5 * roll), sr = std::sin(0.5 * roll);
  const double cy = std::cos(0.5 * yaw), sy = std::sin(0.5 * yaw);
  PoseInput p;
  p.qw = cy * cr;
  p.qx = cy * sr;
  p.qy = sy * sr;
  p.qz = sy * cr;
  return p;
}

PoseInput pitched(double pitch) {
  PoseInput p;
  p.qw = std::cos(0.5 * pitch);
  p.qy = std::sin(0.5 * pitch);
  return p;
}

TEST(PoseInput, AcceptsAPlanarPoseAndReturnsItsYaw) {
  const PlanarPoseResult r = checkPlanarPose(yawPose(1.5, -2.0, 0.7));
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_TRUE(r.reason.empty());
  EXPECT_DOUBLE_EQ(r.x_m, 1.5);
  EXPECT_DOUBLE_EQ(r.y_m, -2.0);
  EXPECT_NEAR(r.yaw_rad, 0.7, 1e-12);
}

TEST(PoseInput, YawIsInHalfOpenInterval) {
  // q = (0, 0, 0, -1) and (0, 0, 1, 0) are yaw 0 and yaw pi; -pi comes back as pi.
  PoseInput p;
  p.qw = -1.0;
  EXPECT_NEAR(checkPlanarPose(p).yaw_rad, 0.0, 1e-12);
  p.qw = 0.0;
  p.qz = -1.0;
  const PlanarPoseResult r = checkPlanarPose(p);
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_NEAR(r.yaw_rad, M_PI, 1e-12);
}

TEST(PoseInput, RefusesEachNonFiniteFieldNamingIt) {
  const char* names[] = {"position.x",    "position.y",    "position.z",   "orientation.x",
                         "orientation.y", "orientation.z", "orientation.w"};
  for (int i = 0; i < 7; ++i) {
    for (double bad : {kNaN, kInf, -kInf}) {
      PoseInput p = yawPose(1.0, 1.0, 0.0);
      double* fields[] = {&p.x, &p.y, &p.z, &p.qx, &p.qy, &p.qz, &p.qw};
      *fields[i] = bad;
      const PlanarPoseResult r = checkPlanarPose(p);
      EXPECT_FALSE(r.ok) << names[i];
      EXPECT_NE(r.reason.find(names[i]), std::string::npos) << r.reason;
      EXPECT_NE(r.reason.find("not finite"), std::string::npos) << r.reason;
    }
  }
}

TEST(PoseInput, HugeFiniteValuesAreNotRefusedForFiniteness) {
  // 1e148 is finite: it is the map check's job to refuse it. The quaternion norm must not
  // overflow for huge finite components.
  PoseInput p = yawPose(-1.6e148, 2.0, 0.0);
  p.qw = 1e200;
  const PlanarPoseResult r = checkPlanarPose(p);
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_NEAR(r.yaw_rad, 0.0, 1e-12);
}

TEST(PoseInput, RefusesAZeroQuaternionAsZeroLengthNotNonFinite) {
  PoseInput p;
  p.qw = 0.0;
  const PlanarPoseResult r = checkPlanarPose(p);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("zero-length quaternion"), std::string::npos) << r.reason;
  EXPECT_EQ(r.reason.find("finite"), std::string::npos) << r.reason;
}

TEST(PoseInput, QuaternionNormBoundary) {
  PlanarPoseOptions o;
  o.min_quaternion_norm = 1e-6;
  PoseInput p;
  p.qw = 1e-6;  // at the limit: refused (norm must be > the limit)
  EXPECT_FALSE(checkPlanarPose(p, o).ok);
  p.qw = 1.01e-6;
  EXPECT_TRUE(checkPlanarPose(p, o).ok);
}

TEST(PoseInput, NormalisesANonUnitQuaternionBeforeUse) {
  PoseInput p = yawPose(0.0, 0.0, 1.0);
  p.qz *= 7.0;
  p.qw *= 7.0;
  const PlanarPoseResult r = checkPlanarPose(p);
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_NEAR(r.yaw_rad, 1.0, 1e-12);
  // A tilt test on the raw components would see a huge x^2 + y^2; normalised it is level.
  PoseInput q;
  q.qw = 1e-3;
  q.qz = 1e-3;
  EXPECT_NEAR(checkPlanarPose(q).yaw_rad, M_PI / 2.0, 1e-12);
}

TEST(PoseInput, TiltBoundaryForRollAndPitch) {
  PlanarPoseOptions o;
  o.max_tilt_rad = 0.1;
  EXPECT_TRUE(checkPlanarPose(rolled(0.1 - 1e-9), o).ok);
  EXPECT_TRUE(checkPlanarPose(rolled(-0.1 + 1e-9), o).ok);
  EXPECT_TRUE(checkPlanarPose(pitched(0.1 - 1e-9), o).ok);
  EXPECT_TRUE(checkPlanarPose(pitched(-0.1 + 1e-9), o).ok);
  const PlanarPoseResult roll = checkPlanarPose(rolled(0.1 + 1e-9), o);
  EXPECT_FALSE(roll.ok);
  EXPECT_NE(roll.reason.find("tilted"), std::string::npos) << roll.reason;
  EXPECT_NE(roll.reason.find("max_tilt_rad 0.1"), std::string::npos) << roll.reason;
  EXPECT_FALSE(checkPlanarPose(pitched(-0.1 - 1e-9), o).ok);
  // Upside down is the largest tilt there is.
  PoseInput flipped;
  flipped.qw = 0.0;
  flipped.qx = 1.0;
  EXPECT_FALSE(checkPlanarPose(flipped, o).ok);
}

TEST(PoseInput, TiltIsIndependentOfYaw) {
  PlanarPoseOptions o;
  o.max_tilt_rad = 0.1;
  for (double yaw : {0.0, 1.0, 2.5, -3.0}) {
    EXPECT_TRUE(checkPlanarPose(rolled(0.09, yaw), o).ok) << yaw;
    EXPECT_FALSE(checkPlanarPose(rolled(0.11, yaw), o).ok) << yaw;
    const PlanarPoseResult r = checkPlanarPose(rolled(0.05, yaw), o);
    EXPECT_NEAR(r.yaw_rad, yaw, 1e-9);
  }
}

std::array<double, 36> diagonal(double vx, double vy, double vyaw) {
  std::array<double, 36> c{};
  c[0] = vx;
  c[7] = vy;
  c[35] = vyaw;
  return c;
}

TEST(PoseCovariance, AcceptsRvizDefaultsAndReturnsTheVariances) {
  const std::array<double, 36> c = diagonal(0.25, 0.25, 0.0685);  // rviz 2D Pose Estimate
  const PlanarCovarianceResult r = checkPlanarCovariance(c.data(), c.size());
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_DOUBLE_EQ(r.var_x_m2, 0.25);
  EXPECT_DOUBLE_EQ(r.var_y_m2, 0.25);
  EXPECT_DOUBLE_EQ(r.var_yaw_rad2, 0.0685);
}

TEST(PoseCovariance, ZeroIsAcceptedNegativeRefused) {
  const std::array<double, 36> zero = diagonal(0.0, 0.0, 0.0);
  EXPECT_TRUE(checkPlanarCovariance(zero.data(), zero.size()).ok);
  for (int i : {0, 7, 35}) {
    std::array<double, 36> c = zero;
    c[i] = -1e-12;
    const PlanarCovarianceResult r = checkPlanarCovariance(c.data(), c.size());
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.reason.find("covariance[" + std::to_string(i) + "]"), std::string::npos)
        << r.reason;
    EXPECT_NE(r.reason.find("negative"), std::string::npos) << r.reason;
  }
}

TEST(PoseCovariance, RefusesNonFiniteEntriesNamingThem) {
  for (int i : {0, 7, 35}) {
    for (double bad : {kNaN, kInf}) {
      std::array<double, 36> c = diagonal(0.1, 0.1, 0.1);
      c[i] = bad;
      const PlanarCovarianceResult r = checkPlanarCovariance(c.data(), c.size());
      EXPECT_FALSE(r.ok);
      EXPECT_NE(r.reason.find("covariance[" + std::to_string(i) + "]"), std::string::npos);
      EXPECT_NE(r.reason.find("not finite"), std::string::npos) << r.reason;
    }
  }
}

TEST(PoseCovariance, RefusesAStdBeyondTheMaximumBoundaryAccepted) {
  CovarianceOptions o;
  o.max_std_xy_m = 2.0;
  o.max_std_yaw_rad = 0.5;
  // Exactly at the maxima (std 2 m, 0.5 rad): accepted.
  std::array<double, 36> c = diagonal(4.0, 4.0, 0.25);
  EXPECT_TRUE(checkPlanarCovariance(c.data(), c.size(), o).ok);
  c = diagonal(4.0001, 4.0, 0.25);
  PlanarCovarianceResult r = checkPlanarCovariance(c.data(), c.size(), o);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("covariance[0]"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("max_std_xy_m"), std::string::npos) << r.reason;
  c = diagonal(4.0, 4.0001, 0.25);
  EXPECT_NE(checkPlanarCovariance(c.data(), c.size(), o).reason.find("covariance[7]"),
            std::string::npos);
  c = diagonal(4.0, 4.0, 0.2501);
  r = checkPlanarCovariance(c.data(), c.size(), o);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("max_std_yaw_rad"), std::string::npos) << r.reason;
}

TEST(PoseCovariance, The1e300InitialPoseIsRefusedNotClamped) {
  const std::array<double, 36> c = diagonal(1e300, 1e300, 1e300);
  const PlanarCovarianceResult r = checkPlanarCovariance(c.data(), c.size());
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("1e+300"), std::string::npos) << r.reason;
}

TEST(PoseCovariance, OtherEntriesAreIgnored) {
  std::array<double, 36> c = diagonal(0.1, 0.1, 0.1);
  c[1] = kNaN;
  c[14] = -5.0;
  EXPECT_TRUE(checkPlanarCovariance(c.data(), c.size()).ok);
}

TEST(PoseCovariance, RefusesAWrongSize) {
  const std::array<double, 36> c = diagonal(0.1, 0.1, 0.1);
  EXPECT_FALSE(checkPlanarCovariance(c.data(), 9).ok);
  EXPECT_FALSE(checkPlanarCovariance(nullptr, 36).ok);
}

common::OccupancyMap map4x2() {
  common::OccupancyMap m;
  m.width = 80;  // 4 m x 2 m at 0.05 m, origin (-1, -1)
  m.height = 40;
  m.resolution_m = 0.05;
  m.origin_x_m = -1.0;
  m.origin_y_m = -1.0;
  m.cells.assign(80 * 40, common::kUnknownCell);
  return m;
}

TEST(MapBounds, InsideEdgesAndMargin) {
  const common::OccupancyMap m = map4x2();
  EXPECT_TRUE(checkInsideMap(0.0, 0.0, m, 0.0).ok);
  // The edges themselves (x -1 and 3, y -1 and 1) are inside; the margin widens them.
  EXPECT_TRUE(checkInsideMap(-1.0, -1.0, m, 0.0).ok);
  EXPECT_TRUE(checkInsideMap(3.0, 1.0, m, 0.0).ok);
  EXPECT_FALSE(checkInsideMap(3.0 + 1e-9, 0.0, m, 0.0).ok);
  EXPECT_FALSE(checkInsideMap(0.0, -1.0 - 1e-9, m, 0.0).ok);
  EXPECT_TRUE(checkInsideMap(3.5, 1.5, m, 0.5).ok);
  EXPECT_TRUE(checkInsideMap(-1.5, -1.5, m, 0.5).ok);
  const MapBoundsResult r = checkInsideMap(3.5 + 1e-6, 0.0, m, 0.5);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("outside the map"), std::string::npos) << r.reason;
  // A negative margin counts as 0.
  EXPECT_TRUE(checkInsideMap(3.0, 1.0, m, -1.0).ok);
}

TEST(MapBounds, FarAwayNonFiniteAndEmptyMap) {
  const common::OccupancyMap m = map4x2();
  EXPECT_FALSE(checkInsideMap(1e9, 1e9, m, 0.5).ok);
  EXPECT_FALSE(checkInsideMap(-1.6e148, 0.0, m, 0.5).ok);
  const MapBoundsResult nan = checkInsideMap(kNaN, 0.0, m, 0.5);
  EXPECT_FALSE(nan.ok);
  EXPECT_NE(nan.reason.find("not finite"), std::string::npos) << nan.reason;
  EXPECT_FALSE(checkInsideMap(0.0, 0.0, common::OccupancyMap(), 0.5).ok);
}

TEST(MapBounds, RotatedOrigin) {
  // Rotated by +90 degrees: the map's x axis points along world +y, so it covers world
  // x in [-2, 0], y in [0, 4] from origin (0, 0).
  common::OccupancyMap m = map4x2();
  m.origin_x_m = 0.0;
  m.origin_y_m = 0.0;
  m.origin_yaw_rad = M_PI / 2.0;
  EXPECT_TRUE(checkInsideMap(-1.0, 3.5, m, 0.0).ok);
  EXPECT_FALSE(checkInsideMap(1.0, 1.0, m, 0.0).ok);
  EXPECT_FALSE(checkInsideMap(-1.0, 4.2, m, 0.0).ok);
}

}  // namespace
}  // namespace mbot::geometry
