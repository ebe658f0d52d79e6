// What lets mbot_slam survive a restart: the snapshot file (slam_state.h), SlamSystem::restore
// (a respawned SLAM node beside a running odometry) and SlamSystem::rebaseOdometry (a restarted
// odometry node beside a running SLAM).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "mbot_core/geometry/angles.h"
#include "mbot_core/geometry/pose2d.h"
#include "mbot_core/slam/sensor_model.h"
#include "mbot_core/slam/slam_state.h"
#include "mbot_core/slam/slam_system.h"
#include "mcl_test_worlds.h"
#include "slam_room_drive.h"

namespace {

using mbot::geometry::between;
using mbot::geometry::compose;
using mbot::geometry::Pose2D;
using mbot::slam::SlamMode;
using mbot::slam::SlamSnapshot;
using mbot::slam::SlamSystem;
using mbot::slam::SlamSystemOptions;
namespace mcl_test = mbot::slam::mcl_test;

using mcl_test::drive;
using mcl_test::Drive;
using mcl_test::roomOptions;

// Steps [begin, end) of the drive; `odom_frame` re-expresses the odometry (a restarted
// odometry node starts its frame where the robot was). Returns the last position error.
double runSteps(SlamSystem* slam, const Drive& d, size_t begin, size_t end, std::mt19937_64* rng,
                const Pose2D& odom_origin = {0, 0, 0}) {
  const mbot::sim::World world(mcl_test::asymmetricRoom());
  double err = 0.0;
  for (size_t i = begin; i < end; ++i) {
    const mbot::common::LaserRays scan = mcl_test::simulateScan(world, d.truth[i], rng, 0.01);
    const mbot::slam::SlamUpdate u = slam->update(between(odom_origin, d.odom[i]), scan);
    err = std::hypot(u.pose.x - d.truth[i].x, u.pose.y - d.truth[i].y);
  }
  return err;
}

TEST(SlamSnapshot, EncodeDecodeRoundTripAndCorruption) {
  SlamSnapshot s;
  s.mode = "slam";
  s.run_id = "d6c1e2a0-run";
  s.stamp_s = 123.25;
  s.pose = {1.0, -2.0, 0.5};
  s.map_to_odom = {0.1, 0.2, -0.3};
  s.has_grid = true;
  s.grid.width_cells = 3;
  s.grid.height_cells = 2;
  s.log_odds = {0.0f, 1.5f, -2.0f, 10.0f, -10.0f, 0.25f};
  s.observed = {0, 1, 1, 1, 1, 1};
  const std::string bytes = mbot::slam::encodeSlamSnapshot(s);
  SlamSnapshot back;
  std::string error;
  ASSERT_TRUE(mbot::slam::decodeSlamSnapshot(bytes, &back, &error)) << error;
  EXPECT_EQ(back.mode, "slam");
  EXPECT_EQ(back.run_id, s.run_id);
  EXPECT_EQ(back.stamp_s, 123.25);
  EXPECT_EQ(back.pose.theta, 0.5);
  EXPECT_EQ(back.map_to_odom.y, 0.2);
  EXPECT_EQ(back.grid.width_cells, 3);
  EXPECT_EQ(back.log_odds, s.log_odds);
  EXPECT_EQ(back.observed, s.observed);

  // Every single flipped byte and every truncation is refused.
  for (size_t i = 0; i < bytes.size(); ++i) {
    std::string bad = bytes;
    bad[i] = static_cast<char>(bad[i] ^ 0x40);
    EXPECT_FALSE(mbot::slam::decodeSlamSnapshot(bad, &back, &error)) << "byte " << i;
  }
  for (size_t n = 0; n < bytes.size(); n += 7) {
    EXPECT_FALSE(mbot::slam::decodeSlamSnapshot(bytes.substr(0, n), &back, &error)) << n;
  }
  EXPECT_FALSE(mbot::slam::decodeSlamSnapshot("MBOTSLAX" + bytes.substr(8), &back, &error));
  EXPECT_NE(error.find("magic"), std::string::npos) << error;

  // Through a file, and a missing file names the path.
  const std::string path =
      (std::filesystem::temp_directory_path() / ("slam_state_test_" + std::to_string(getpid())))
          .string();
  ASSERT_TRUE(mbot::slam::saveSlamSnapshot(path, s, &error)) << error;
  ASSERT_TRUE(mbot::slam::loadSlamSnapshot(path, &back, &error)) << error;
  EXPECT_EQ(back.log_odds, s.log_odds);
  std::filesystem::remove(path);
  EXPECT_FALSE(mbot::slam::loadSlamSnapshot(path, &back, &error));
  EXPECT_NE(error.find(path), std::string::npos) << error;
}

TEST(SlamRestart, ARespawnedSlamResumesTheMapAndThePose) {
  const Drive d = drive();
  const size_t half = d.truth.size() / 2;
  std::mt19937_64 rng(1);
  SlamSystem first(roomOptions(SlamMode::kSlam), 7);
  runSteps(&first, d, 0, half, &rng);
  SlamSnapshot snap = first.snapshot();
  ASSERT_TRUE(snap.has_grid);
  const mbot::common::OccupancyMap map_before = first.map();

  // The robot drives on 3 steps while the node is down; the new process resumes from the file.
  SlamSystem second(roomOptions(SlamMode::kSlam), 99);
  std::string error;
  ASSERT_TRUE(second.restore(snap, 0.05, 0.05, &error)) << error;
  EXPECT_TRUE(second.hasMap());
  EXPECT_EQ(second.map().cells, map_before.cells);
  const double err = runSteps(&second, d, half + 3, d.truth.size(), &rng);
  EXPECT_LT(err, 0.05);
  // The map grew on top of the restored one.
  EXPECT_NE(second.map().cells, map_before.cells);
}

TEST(SlamRestart, LocalizationResumesThePoseOnTheKnownMap) {
  const Drive d = drive();
  const size_t half = d.truth.size() / 2;
  std::mt19937_64 rng(2);
  const mbot::common::OccupancyMap room = mcl_test::asymmetricRoom();
  std::string error;
  SlamSystem first(roomOptions(SlamMode::kLocalization), 7);
  ASSERT_TRUE(first.setKnownMap(room, &error)) << error;
  runSteps(&first, d, 0, half, &rng);
  const SlamSnapshot snap = first.snapshot();
  EXPECT_FALSE(snap.has_grid);

  SlamSystemOptions o = roomOptions(SlamMode::kLocalization);
  o.initial_pose = {0.3, 0.3, 3.0};  // the launch file's start pose: far from the robot now
  SlamSystem second(o, 5);
  ASSERT_TRUE(second.setKnownMap(room, &error)) << error;
  ASSERT_TRUE(second.restore(snap, 0.05, 0.05, &error)) << error;
  EXPECT_LT(runSteps(&second, d, half + 2, d.truth.size(), &rng), 0.05);
}

TEST(SlamRestart, RestoreRefusesASnapshotThatDoesNotFit) {
  std::string error;
  SlamSystem slam(roomOptions(SlamMode::kSlam), 7);
  SlamSnapshot s = slam.snapshot();
  ASSERT_TRUE(s.has_grid);

  SlamSnapshot other_mode = s;
  other_mode.mode = "mapping";
  EXPECT_FALSE(slam.restore(other_mode, 0.05, 0.05, &error));
  EXPECT_NE(error.find("mode mapping"), std::string::npos) << error;

  SlamSnapshot other_grid = s;
  other_grid.grid.width_cells = 60;
  EXPECT_FALSE(slam.restore(other_grid, 0.05, 0.05, &error));
  EXPECT_NE(error.find("not the configured one"), std::string::npos) << error;

  SlamSnapshot bad_cell = s;
  bad_cell.log_odds[5] = NAN;
  EXPECT_FALSE(slam.restore(bad_cell, 0.05, 0.05, &error));
  EXPECT_NE(error.find("cell 5"), std::string::npos) << error;

  SlamSnapshot no_grid = s;
  no_grid.has_grid = false;
  EXPECT_FALSE(slam.restore(no_grid, 0.05, 0.05, &error));

  SlamSnapshot bad_pose = s;
  bad_pose.map_to_odom.x = INFINITY;
  EXPECT_FALSE(slam.restore(bad_pose, 0.05, 0.05, &error));
  EXPECT_FALSE(slam.restore(s, -1.0, 0.05, &error));
  EXPECT_FALSE(slam.hasMap());  // nothing changed
}

TEST(SlamRestart, ARestartedOdometryIsAbsorbedInMapToOdom) {
  const Drive d = drive();
  const size_t half = d.truth.size() / 2;
  std::mt19937_64 rng(3);
  SlamSystem slam(roomOptions(SlamMode::kSlam), 7);
  runSteps(&slam, d, 0, half, &rng);
  const Pose2D before = slam.pose();
  // The odometry node restarts: from the next step on its frame starts at the robot's pose.
  const Pose2D origin = d.odom[half];
  slam.rebaseOdometry();
  const mbot::sim::World world(mcl_test::asymmetricRoom());
  const mbot::slam::SlamUpdate u = slam.update(between(origin, d.odom[half]),
                                               mcl_test::simulateScan(world, d.truth[half], &rng));
  // The rebased scan does not move the estimate: the jump of the odometry went into map -> odom.
  EXPECT_NEAR(u.pose.x, before.x, 1e-9);
  EXPECT_NEAR(u.pose.y, before.y, 1e-9);
  EXPECT_LT(runSteps(&slam, d, half + 1, d.truth.size(), &rng, origin), 0.05);

  // Without the rebase the same restart throws the estimate off by the odometry's offset.
  SlamSystem naive(roomOptions(SlamMode::kSlam), 7);
  std::mt19937_64 rng2(3);
  runSteps(&naive, d, 0, half, &rng2);
  const mbot::slam::SlamUpdate jumped = naive.update(
      between(origin, d.odom[half]), mcl_test::simulateScan(world, d.truth[half], &rng2));
  EXPECT_GT(std::hypot(jumped.pose.x - d.truth[half].x, jumped.pose.y - d.truth[half].y), 0.1);
}

TEST(SlamRestart, MappingModeRebaseKeepsThePose) {
  const Drive d = drive();
  std::mt19937_64 rng(4);
  SlamSystem slam(roomOptions(SlamMode::kMapping), 7);
  runSteps(&slam, d, 0, 10, &rng);
  const Pose2D before = slam.pose();
  slam.rebaseOdometry();
  const mbot::sim::World world(mcl_test::asymmetricRoom());
  slam.update({0, 0, 0}, mcl_test::simulateScan(world, d.truth[9], &rng));
  EXPECT_NEAR(slam.pose().x, before.x, 1e-9);
  EXPECT_NEAR(slam.pose().y, before.y, 1e-9);
  slam.update({0.1, 0, 0}, mcl_test::simulateScan(world, d.truth[9], &rng));
  const Pose2D moved = compose(before, {0.1, 0, 0});
  EXPECT_NEAR(slam.pose().x, moved.x, 1e-9);
  EXPECT_NEAR(slam.pose().y, moved.y, 1e-9);
}

}  // namespace

namespace {

TEST(SlamRestart, MotionLostDuringAnOdometryOutageIsRecoveredStandingStill) {
  // The robot drove on 0.15 m while the odometry node was dead; the new odometry starts at its
  // origin. Rebased with a spread and relocalizing, the filter finds the robot again from scans
  // taken standing still.
  const Drive d = drive();
  std::mt19937_64 rng(5);
  SlamSystem slam(roomOptions(SlamMode::kSlam), 7);
  runSteps(&slam, d, 0, 5, &rng);  // 0.2 m east
  const Pose2D truth = compose(d.truth[4], {0.15, 0.0, 0.0});
  slam.rebaseOdometry(0.1, 0.1, 8);
  const mbot::sim::World world(mcl_test::asymmetricRoom());
  double err = 1.0;
  for (int i = 0; i < 8; ++i) {
    const mbot::slam::SlamUpdate u =
        slam.update({0, 0, 0}, mcl_test::simulateScan(world, truth, &rng, 0.01));
    EXPECT_FALSE(u.mapped) << "scan " << i << " mapped while relocalizing";
    err = std::hypot(u.pose.x - truth.x, u.pose.y - truth.y);
  }
  EXPECT_LT(err, 0.04);
  const mbot::slam::SlamUpdate after =
      slam.update({0, 0, 0}, mcl_test::simulateScan(world, truth, &rng, 0.01));
  EXPECT_TRUE(after.mapped);
}

}  // namespace

namespace {

// The cloud a rebase draws, as the next scan sees it: a scan of no-return rays weighs nothing,
// so the particles are where the rebase put them (and its relocalization roughened them).
mbot::slam::ParticleVector rebasedCloud(double followed_share, const Pose2D& start,
                                        const Pose2D& odom_after) {
  const mbot::common::OccupancyMap room = mcl_test::asymmetricRoom();
  const mbot::sim::World world(room);
  SlamSystemOptions o = roomOptions(SlamMode::kLocalization);
  o.initial_pose = start;
  o.filter.num_particles = 1000;
  SlamSystem slam(o, 3);
  std::string error;
  EXPECT_TRUE(slam.setKnownMap(room, &error)) << error;
  slam.update({0, 0, 0}, mcl_test::simulateScan(world, start));  // standing: the pose stays
  slam.rebaseOdometry(0.33, 1.95, 8, followed_share, 0.05, 0.05);
  slam.update(odom_after, mcl_test::simulateScan(world, start, nullptr, 0.0, 360, 0.01));
  return slam.particles();
}

TEST(SlamRestart, HalfTheRebasedCloudFollowsTheOdometryTheRestStaysOnFreeSpace) {
  // 0.25 m from the room's west wall (inner face at x = 0.05); the odometry measured 0.6 m east
  // and 0.5 rad left across the silence.
  const Pose2D start{0.3, 1.5, 0.0};
  const Pose2D followed = compose(start, {0.6, 0.0, 0.5});
  const mbot::common::OccupancyMap room = mcl_test::asymmetricRoom();
  auto free = [&](const Pose2D& p) {
    const int col = static_cast<int>(std::floor(p.x / room.resolution_m));
    const int row = static_cast<int>(std::floor(p.y / room.resolution_m));
    return col >= 0 && row >= 0 && col < room.width && row < room.height &&
           room.at(col, row) == mbot::common::kFreeCell;
  };
  for (const double share : {0.5, 0.0}) {
    const mbot::slam::ParticleVector cloud = rebasedCloud(share, start, {0.6, 0.0, 0.5});
    ASSERT_EQ(cloud.size(), 1000u);
    int near_followed = 0, on_free = 0;
    for (const auto& p : cloud) {
      const bool near = std::hypot(p.pose.x - followed.x, p.pose.y - followed.y) < 0.2 &&
                        std::abs(mbot::geometry::wrapAngle(p.pose.theta - followed.theta)) < 0.2;
      near_followed += near;
      on_free += free(p.pose);
    }
    if (share > 0.0) {
      EXPECT_GE(near_followed, 490);  // 500 drawn there (std 0.05, roughened by 0.05)
    } else {
      EXPECT_LE(near_followed, 40);  // only the wide cloud's tail reaches it
    }
    // Without the free-space draw, a fifth of the wide cloud would be west of the wall
    // (0.25 m at std 0.33 m); roughening may push a few of the others a cell into it.
    EXPECT_GE(on_free, 980) << "share " << share;
  }
}

}  // namespace
