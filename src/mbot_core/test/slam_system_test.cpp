// SlamSystem: the three modes on a simulated drive through an asymmetric room, pose resets,
// map reset, live option changes and bad input.
#include "mbot_core/slam/slam_system.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mbot_core/geometry/pose2d.h"
#include "mcl_test_worlds.h"
#include "slam_room_drive.h"

namespace {

using mbot::geometry::compose;
using mbot::geometry::Pose2D;
using mbot::slam::SlamMode;
using mbot::slam::SlamSystem;
using mbot::slam::SlamSystemOptions;
namespace mcl_test = mbot::slam::mcl_test;

using mcl_test::drive;
using mcl_test::Drive;
using mcl_test::roomOptions;

double run(SlamSystem* slam, const Drive& d, const mbot::sim::World& world, uint64_t seed,
           double* max_error = nullptr) {
  std::mt19937_64 rng(seed);
  double err = 0.0, worst = 0.0;
  for (size_t i = 0; i < d.truth.size(); ++i) {
    const mbot::common::LaserRays scan = mcl_test::simulateScan(world, d.truth[i], &rng, 0.01);
    const mbot::slam::SlamUpdate u = slam->update(d.odom[i], scan);
    err = std::hypot(u.pose.x - d.truth[i].x, u.pose.y - d.truth[i].y);
    worst = std::max(worst, err);
  }
  if (max_error) *max_error = worst;
  return err;
}

TEST(SlamSystem, FullSlamTracksADriftingOdometryAndBuildsTheRoom) {
  const mbot::common::OccupancyMap room = mcl_test::asymmetricRoom();
  const mbot::sim::World world(room);
  SlamSystem slam(roomOptions(SlamMode::kSlam), 7);
  const Drive d = drive({1.0, 1.5, 0.0});
  double worst = 0.0;
  const double final_error = run(&slam, d, world, 1, &worst);
  // Odometry alone ends ~0.1 m and 0.16 rad off; SLAM stays within a few cm.
  const Pose2D odom_end = compose(d.truth.front(), d.odom.back());
  const double odom_error =
      std::hypot(odom_end.x - d.truth.back().x, odom_end.y - d.truth.back().y);
  EXPECT_GT(odom_error, 0.05);
  EXPECT_LT(final_error, 0.04);
  EXPECT_LT(worst, 0.06);
  // The map has the room's walls where the world has them.
  const mbot::common::OccupancyMap map = slam.map();
  int col = 0, row = 0;
  slam.grid()->worldToCell(0.02, 1.5, &col, &row);  // west wall (x in [0, 0.05])
  EXPECT_EQ(map.at(col, row), mbot::common::kOccupiedCell);
  slam.grid()->worldToCell(1.5, 1.5, &col, &row);
  EXPECT_EQ(map.at(col, row), mbot::common::kFreeCell);
  EXPECT_EQ(slam.scansProcessed(), static_cast<int>(d.truth.size()));
  // map -> odom composes the odometry into the estimate.
  const Pose2D via_tf = compose(slam.mapToOdom(), d.odom.back());
  EXPECT_NEAR(via_tf.x, slam.pose().x, 1e-9);
  EXPECT_NEAR(via_tf.y, slam.pose().y, 1e-9);
}

TEST(SlamSystem, MappingModeUsesTheOdometryPoses) {
  const mbot::sim::World world(mcl_test::asymmetricRoom());
  SlamSystem slam(roomOptions(SlamMode::kMapping), 7);
  const Drive d = drive({1.0, 1.5, 0.0});
  run(&slam, d, world, 1);
  const Pose2D expected = compose({1.0, 1.5, 0.0}, d.odom.back());
  EXPECT_NEAR(slam.pose().x, expected.x, 1e-9);
  EXPECT_NEAR(slam.pose().y, expected.y, 1e-9);
  EXPECT_NEAR(slam.pose().theta, expected.theta, 1e-9);
  // setPose moves the pose; the next scan adds only the odometry since the last one.
  slam.setPose({2.0, 2.0, 0.0}, 0.0, 0.0);
  std::mt19937_64 rng(2);
  Pose2D next_odom = compose(d.odom.back(), {0.05, 0.0, 0.0});
  slam.update(next_odom, mcl_test::simulateScan(world, {2.0, 2.0, 0.0}, &rng));
  const Pose2D moved = compose({2.0, 2.0, 0.0}, {0.05, 0.0, 0.0});
  EXPECT_NEAR(slam.pose().x, moved.x, 1e-9);
  EXPECT_NEAR(slam.pose().y, moved.y, 1e-9);
}

TEST(SlamSystem, LocalizationOnAKnownMapFromARoughStart) {
  const mbot::common::OccupancyMap room = mcl_test::asymmetricRoom();
  const mbot::sim::World world(room);
  SlamSystemOptions o = roomOptions(SlamMode::kLocalization);
  o.initial_pose = {1.15, 1.4, 0.1};  // 0.18 m and 0.1 rad off the truth
  o.initial_std_xy_m = 0.15;
  o.initial_std_theta_rad = 0.1;
  SlamSystem slam(o, 3);
  std::string error;
  ASSERT_TRUE(slam.setKnownMap(room, &error)) << error;
  EXPECT_TRUE(slam.hasMap());
  const Drive d = drive({1.0, 1.5, 0.0});
  EXPECT_LT(run(&slam, d, world, 4), 0.04);
  // The known map never changes.
  EXPECT_EQ(slam.map().cells, room.cells);

  mbot::common::OccupancyMap walls = room;
  std::fill(walls.cells.begin(), walls.cells.end(), mbot::common::kOccupiedCell);
  EXPECT_FALSE(slam.setKnownMap(walls, &error));
  EXPECT_NE(error.find("no free cell"), std::string::npos);
  EXPECT_FALSE(slam.setKnownMap(mbot::common::OccupancyMap{}, &error));
}

TEST(SlamSystem, ResetForgetsTheMapAndBadInputIsSkipped) {
  const mbot::sim::World world(mcl_test::asymmetricRoom());
  SlamSystem slam(roomOptions(SlamMode::kSlam), 7);
  EXPECT_FALSE(slam.hasMap());
  std::mt19937_64 rng(1);
  const mbot::common::LaserRays scan = mcl_test::simulateScan(world, {1.0, 1.5, 0.0}, &rng);
  slam.update({0, 0, 0}, scan);
  EXPECT_TRUE(slam.hasMap());
  const uint64_t version = slam.mapVersion();
  // A NaN odometry pose skips the scan: no map change, pose kept.
  const mbot::slam::SlamUpdate u = slam.update({NAN, 0, 0}, scan);
  EXPECT_FALSE(u.mapped);
  EXPECT_EQ(slam.mapVersion(), version);
  EXPECT_NEAR(slam.pose().x, 1.0, 1e-9);
  slam.reset();
  EXPECT_FALSE(slam.hasMap());
  EXPECT_EQ(slam.scansProcessed(), 0);
  EXPECT_NEAR(slam.pose().x, 1.0, 1e-12);
}

TEST(SlamSystem, TunableOptionsAreValidatedAndKeepTheState) {
  const mbot::sim::World world(mcl_test::asymmetricRoom());
  SlamSystem slam(roomOptions(SlamMode::kSlam), 7);
  const Drive d = drive({1.0, 1.5, 0.0});
  run(&slam, d, world, 1);
  const Pose2D before = slam.pose();
  SlamSystemOptions next = slam.options();
  next.filter.num_particles = 120;
  next.sensor_model = mbot::slam::SensorModelType::kGaussian;
  next.grid.width_cells = 7;  // start-up only: ignored
  std::string error;
  ASSERT_TRUE(slam.setTunableOptions(next, &error)) << error;
  EXPECT_EQ(slam.particles().size(), 120u);
  EXPECT_EQ(slam.options().grid.width_cells, 120);
  EXPECT_TRUE(slam.hasMap());
  EXPECT_NEAR(slam.pose().x, before.x, 1e-9);
  // Tracking continues with the Gaussian model on the same map.
  std::mt19937_64 rng(5);
  const Pose2D t = compose(d.truth.back(), {0.05, 0.0, 0.0});
  const mbot::slam::SlamUpdate u =
      slam.update(compose(d.odom.back(), {0.05, 0.0, 0.0}), mcl_test::simulateScan(world, t, &rng));
  EXPECT_TRUE(u.localized);
  EXPECT_LT(std::hypot(u.pose.x - t.x, u.pose.y - t.y), 0.05);

  next.filter.action.k1 = -1.0;
  EXPECT_FALSE(slam.setTunableOptions(next, &error));
  EXPECT_NE(error.find("k1"), std::string::npos) << error;
  EXPECT_EQ(slam.particles().size(), 120u);
}

}  // namespace
