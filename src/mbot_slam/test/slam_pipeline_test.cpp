// SlamPipeline and the parameter table without a roscore: scans of any geometry (the simulator's
// counter-clockwise scan, the RPLidar driver's clockwise one, a 180 deg SICK, an upside-down
// mount) map the same wall to the same place; scans wait for odometry and are dropped with a
// reason; parameters parse, range-check and name the key.
#include "mbot_slam/slam_pipeline.h"

#include <gtest/gtest.h>
#include <tf2/LinearMath/Quaternion.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

#include "mbot_slam/slam_params.h"

namespace {

geometry_msgs::TransformStamped transform(const std::string& parent, const std::string& child,
                                          double t, double x, double y, double roll, double yaw) {
  geometry_msgs::TransformStamped ts;
  ts.header.frame_id = parent;
  ts.child_frame_id = child;
  ts.header.stamp.fromSec(t);
  ts.transform.translation.x = x;
  ts.transform.translation.y = y;
  tf2::Quaternion q;
  q.setRPY(roll, 0.0, yaw);
  ts.transform.rotation.x = q.x();
  ts.transform.rotation.y = q.y();
  ts.transform.rotation.z = q.z();
  ts.transform.rotation.w = q.w();
  return ts;
}

mbot_slam::SlamNodeOptions mappingOptions() {
  mbot_slam::SlamNodeOptions o;
  o.mode = "mapping";
  o.grid_width_m = 6.0;
  o.grid_height_m = 6.0;
  o.slam.grid.origin_x_m = -3.0;
  o.slam.grid.origin_y_m = -3.0;
  o.scan.max_range_m = 5.0;
  EXPECT_EQ(o.finalize(), "");
  return o;
}

// A scan of a wall along x = 1 (in base_link) as a laser with the given mount and ray order sees
// it: the laser at the body origin; n = 360 rays cover the full circle, n = 181 the laser's
// [-90, 90] deg (a SICK).
sensor_msgs::LaserScan wallScan(double mount_yaw, bool upside_down, bool clockwise, int n) {
  sensor_msgs::LaserScan s;
  s.header.frame_id = "laser";
  s.header.stamp.fromSec(10.0);
  s.range_min = 0.05f;
  s.range_max = 12.0f;
  s.time_increment = 0.0f;
  const bool full = n >= 360;
  const double inc = full ? 2.0 * M_PI / n : M_PI / (n - 1);
  const double first = full ? -M_PI : -M_PI / 2;
  s.angle_min = static_cast<float>(clockwise ? -first : first);
  s.angle_increment = static_cast<float>(clockwise ? -inc : inc);
  for (int k = 0; k < n; ++k) {
    const double laser_bearing = s.angle_min + k * s.angle_increment;
    const double body_bearing = mount_yaw + (upside_down ? -laser_bearing : laser_bearing);
    // The wall at x = 1 is 1 / cos(b) away along body bearing b.
    const double c = std::cos(body_bearing);
    s.ranges.push_back(c > 0.2 ? static_cast<float>(1.0 / c)
                               : std::numeric_limits<float>::infinity());
  }
  return s;
}

const double kNoClock = std::nan("");  // as offline: only the scan's own fields are checked

struct Rig {
  tf2::BufferCore tf{ros::Duration(30.0)};
  void odom(double t, double x = 0.0) {
    tf.setTransform(transform("odom", "base_link", t, x, 0.0, 0.0, 0.0), "test");
  }
  void mount(double yaw, bool upside_down) {
    tf.setTransform(transform("base_link", "laser", 0.0, 0.0, 0.0, upside_down ? M_PI : 0.0, yaw),
                    "test", true);
  }
};

// The hits of the first processed scan, in the map.
std::vector<mbot_slam::ScanOutcome> runScan(Rig* rig, const sensor_msgs::LaserScan& scan,
                                            mbot_slam::SlamPipeline* pipeline) {
  std::vector<mbot_slam::ScanOutcome> outcomes;
  EXPECT_TRUE(pipeline->addScan(scan, kNoClock).accepted());
  pipeline->process(scan.header.stamp.toSec() + 0.2, false,
                    [&](const mbot_slam::ScanOutcome& o) { outcomes.push_back(o); });
  (void)rig;
  return outcomes;
}

TEST(SlamPipeline, EveryScanGeometryMapsTheWallAtXEquals1) {
  struct Case {
    double yaw;
    bool upside_down, clockwise;
    int n;
  };
  for (const Case& c :
       {Case{0.0, false, false, 360}, Case{0.0, false, true, 360}, Case{M_PI, false, false, 360},
        Case{M_PI, false, true, 360}, Case{0.0, false, false, 181}, Case{0.0, true, false, 181},
        Case{M_PI / 4, true, true, 181}}) {
    SCOPED_TRACE(testing::Message() << "yaw " << c.yaw << " upside down " << c.upside_down
                                    << " clockwise " << c.clockwise << " n " << c.n);
    Rig rig;
    rig.mount(c.yaw, c.upside_down);
    rig.odom(9.9);
    rig.odom(10.1);
    mbot_slam::SlamPipeline pipeline(mappingOptions(), &rig.tf);
    const auto outcomes =
        runScan(&rig, wallScan(c.yaw, c.upside_down, c.clockwise, c.n), &pipeline);
    ASSERT_EQ(outcomes.size(), 1u);
    ASSERT_TRUE(outcomes[0].processed) << outcomes[0].dropped_reason;
    EXPECT_GT(outcomes[0].update.mapping.rays_hit, c.n / 4);
    const mbot::common::LogOddsGrid& grid = *pipeline.slam().grid();
    int col = 0, row = 0;
    // Occupied at x = 1.025 (the cell beyond the wall line), free at x = 0.5, on y = 0.
    grid.worldToCell(1.01, 0.01, &col, &row);
    EXPECT_GT(grid.at(col, row), 0.0f);
    grid.worldToCell(0.5, 0.01, &col, &row);
    EXPECT_LT(grid.at(col, row), 0.0f);
    // Mirror-image check: the wall is not at x = -1.
    grid.worldToCell(-1.01, 0.01, &col, &row);
    EXPECT_FALSE(grid.at(col, row) > 0.0f);
  }
}

TEST(SlamPipeline, PlanarMountOfAnUpsideDownLaser) {
  bool mirrored = true;
  mbot::geometry::Pose2D m = mbot_slam::planarMount(
      transform("base_link", "laser", 0, 0.1, -0.02, 0.0, M_PI).transform, &mirrored);
  EXPECT_FALSE(mirrored);
  EXPECT_NEAR(std::abs(m.theta), M_PI, 1e-9);
  EXPECT_NEAR(m.x, 0.1, 1e-12);
  EXPECT_NEAR(m.y, -0.02, 1e-12);
  m = mbot_slam::planarMount(transform("base_link", "laser", 0, 0, 0, M_PI, 0.5).transform,
                             &mirrored);
  EXPECT_TRUE(mirrored);
  EXPECT_NEAR(m.theta, 0.5, 1e-9);
}

TEST(SlamPipeline, ScansWaitForOdometryThenAreDroppedWithAReason) {
  Rig rig;
  rig.mount(0.0, false);
  rig.odom(9.0);
  rig.odom(9.5);
  mbot_slam::SlamPipeline pipeline(mappingOptions(), &rig.tf);
  std::vector<mbot_slam::ScanOutcome> outcomes;
  auto collect = [&](const mbot_slam::ScanOutcome& o) { outcomes.push_back(o); };
  pipeline.addScan(wallScan(0.0, false, false, 181), kNoClock);  // stamp 10: odometry ends at 9.5
  pipeline.process(10.1, false, collect);
  EXPECT_TRUE(outcomes.empty());  // waits
  EXPECT_EQ(pipeline.queued(), 1u);
  rig.odom(10.2);
  pipeline.process(10.2, false, collect);
  ASSERT_EQ(outcomes.size(), 1u);
  EXPECT_TRUE(outcomes[0].processed) << outcomes[0].dropped_reason;

  // No odometry for a later scan: dropped once scan_wait_s (0.5 s) has passed, naming tf.
  sensor_msgs::LaserScan late = wallScan(0.0, false, false, 181);
  late.header.stamp.fromSec(11.0);
  pipeline.addScan(late, kNoClock);
  pipeline.process(11.3, false, collect);
  EXPECT_EQ(outcomes.size(), 1u);
  pipeline.process(11.6, false, collect);
  ASSERT_EQ(outcomes.size(), 2u);
  EXPECT_FALSE(outcomes[1].processed);
  EXPECT_NE(outcomes[1].dropped_reason.find("odom -> base_link"), std::string::npos);

  // Unknown laser frame and an all-NaN scan: dropped with a reason, nothing thrown; an empty
  // one is refused before it is queued.
  rig.odom(12.5);
  sensor_msgs::LaserScan other = wallScan(0.0, false, false, 181);
  other.header.stamp.fromSec(12.0);
  other.header.frame_id = "front_laser";
  sensor_msgs::LaserScan empty = other;
  empty.header.frame_id = "laser";
  empty.header.stamp.fromSec(12.1);
  empty.ranges.clear();
  sensor_msgs::LaserScan nans = other;
  nans.header.frame_id = "laser";
  nans.header.stamp.fromSec(12.2);
  for (float& r : nans.ranges) r = std::numeric_limits<float>::quiet_NaN();
  EXPECT_TRUE(pipeline.addScan(other, kNoClock).accepted());
  const mbot::slam::ScanAdmission refused = pipeline.addScan(empty, kNoClock);
  EXPECT_EQ(refused.verdict, mbot::slam::ScanVerdict::kBadSize);
  EXPECT_NE(refused.reason.find("empty"), std::string::npos) << refused.reason;
  EXPECT_TRUE(pipeline.addScan(nans, kNoClock).accepted());
  pipeline.process(12.5, false, collect);
  ASSERT_EQ(outcomes.size(), 4u);
  EXPECT_NE(outcomes[2].dropped_reason.find("front_laser"), std::string::npos);
  EXPECT_NE(outcomes[3].dropped_reason.find("no usable ray"), std::string::npos);
}

TEST(SlamPipeline, ScansWaitForTheOdometryTheNodeHasWatched) {
  // tf holds odometry past the scan, but the node's watch has only seen it up to 9.9 s (the
  // sample that may follow a break is not vetted yet): the scan waits, is not dropped, and runs
  // once the watch has caught up; flush ignores the gate.
  Rig rig;
  rig.mount(0.0, false);
  rig.odom(9.5);
  rig.odom(10.5);
  mbot_slam::SlamPipeline pipeline(mappingOptions(), &rig.tf);
  std::vector<mbot_slam::ScanOutcome> outcomes;
  auto collect = [&](const mbot_slam::ScanOutcome& o) { outcomes.push_back(o); };
  pipeline.setOdometryVettedUntil(9.9);
  pipeline.addScan(wallScan(0.0, false, false, 181), kNoClock);  // stamp 10
  pipeline.process(11.0, false, collect);
  EXPECT_TRUE(outcomes.empty());
  pipeline.process(12.0, false, collect);  // past scan_wait_s: still waiting, not dropped
  EXPECT_TRUE(outcomes.empty());
  EXPECT_EQ(pipeline.queued(), 1u);
  pipeline.setOdometryVettedUntil(10.5);
  pipeline.process(12.0, false, collect);
  ASSERT_EQ(outcomes.size(), 1u);
  EXPECT_TRUE(outcomes[0].processed) << outcomes[0].dropped_reason;

  sensor_msgs::LaserScan next = wallScan(0.0, false, false, 181);
  next.header.stamp.fromSec(10.4);
  pipeline.addScan(next, kNoClock);
  pipeline.setOdometryVettedUntil(10.0);
  pipeline.process(12.0, true, collect);
  ASSERT_EQ(outcomes.size(), 2u);
  EXPECT_TRUE(outcomes[1].processed) << outcomes[1].dropped_reason;
}

TEST(SlamPipeline, UntrustedScanTimingNeverStallsTheQueue) {
  Rig rig;
  rig.mount(0.0, false);
  for (double t = 9.0; t <= 10.3; t += 0.01) rig.odom(t);
  mbot_slam::SlamNodeOptions options = mappingOptions();
  options.scan_queue_size = 3;
  mbot_slam::SlamPipeline pipeline(options, &rig.tf);
  std::vector<mbot_slam::ScanOutcome> outcomes;
  auto collect = [&](const mbot_slam::ScanOutcome& o) { outcomes.push_back(o); };
  const double now = 10.25;
  auto scanAt = [](double stamp) {
    sensor_msgs::LaserScan s = wallScan(0.0, false, false, 181);
    s.header.stamp.fromSec(stamp);
    return s;
  };
  // Stamp 0, an hour ahead, the last ray 1e6 s later, 100 000 rays: refused, never queued.
  sensor_msgs::LaserScan stalling = scanAt(10.0);
  stalling.time_increment = 1e6f;
  sensor_msgs::LaserScan huge = scanAt(10.0);
  huge.ranges.assign(100000, 1.0f);
  huge.time_increment = 1e-4f;
  EXPECT_EQ(pipeline.addScan(scanAt(0.0), now).verdict, mbot::slam::ScanVerdict::kBadStamp);
  EXPECT_EQ(pipeline.addScan(scanAt(now + 3600.0), now).verdict, mbot::slam::ScanVerdict::kFuture);
  EXPECT_EQ(pipeline.addScan(stalling, now).verdict, mbot::slam::ScanVerdict::kBadTiming);
  EXPECT_EQ(pipeline.addScan(huge, now).verdict, mbot::slam::ScanVerdict::kBadSize);
  EXPECT_EQ(pipeline.queued(), 0u);
  // A normal scan after them goes through.
  EXPECT_TRUE(pipeline.addScan(scanAt(10.0), now).accepted());
  pipeline.process(now, false, collect);
  ASSERT_EQ(outcomes.size(), 1u);
  EXPECT_TRUE(outcomes[0].processed) << outcomes[0].dropped_reason;
  // An older or repeated stamp after it is refused.
  EXPECT_EQ(pipeline.addScan(scanAt(10.0), now).verdict, mbot::slam::ScanVerdict::kNotMonotonic);
  // The queue is bounded: scans odometry does not cover yet, the oldest dropped beyond 3.
  for (double t : {10.31, 10.32, 10.33, 10.34, 10.35}) {
    EXPECT_TRUE(pipeline.addScan(scanAt(t), 10.36).accepted());
  }
  EXPECT_EQ(pipeline.queued(), 3u);
  EXPECT_EQ(pipeline.droppedFromQueue(), 2u);
  pipeline.clearQueue();
  EXPECT_EQ(pipeline.queued(), 0u);
}

TEST(SlamPipeline, ARestartedOdometryIsRebasedNotFollowed) {
  Rig rig;
  rig.mount(0.0, false);
  // The robot drives at 0.2 m/s along x; at t = 10.5 the odometry node restarts at 0.
  for (double t = 9.0; t < 10.5; t += 0.01) rig.odom(t, 0.2 * (t - 9.0));
  for (double t = 10.505; t < 11.5; t += 0.01) rig.odom(t, 0.2 * (t - 10.505));
  mbot_slam::SlamPipeline pipeline(mappingOptions(), &rig.tf);
  std::vector<mbot_slam::ScanOutcome> outcomes;
  auto collect = [&](const mbot_slam::ScanOutcome& o) { outcomes.push_back(o); };
  for (double t = 9.5; t < 11.2; t += 0.125) {
    sensor_msgs::LaserScan s = wallScan(0.0, false, false, 181);
    s.header.stamp.fromSec(t);
    ASSERT_TRUE(pipeline.addScan(s, t + 0.05).accepted());
    pipeline.process(t + 0.3, false, collect);
  }
  int jumps = 0;
  for (const auto& o : outcomes) {
    ASSERT_TRUE(o.processed) << o.dropped_reason;
    if (o.odometry_jump) {
      ++jumps;
      EXPECT_NE(o.odometry_jump_reason.find("odometry moved"), std::string::npos);
    }
  }
  EXPECT_EQ(jumps, 1);
  // Mapping mode follows the odometry; the restart did not move the pose back: it kept going.
  const double last_t = outcomes.back().stamp_s;
  EXPECT_NEAR(outcomes.back().update.pose.x, 0.2 * (last_t - 9.5), 0.03);
}

TEST(SlamPipeline, AfterASilenceAReachableOdometryStepIsFollowed) {
  // The robot drives at 0.2 m/s along a wall; the odometry falls silent at t = 10.5 for 1.3 s (the
  // node marks the break, as its watch does) and resumes having measured the motion (0.26 m: a step
  // the robot can make in 1.3 s at odom_rebase_speed_m_s 0.5), or 1.5 m further on (one it cannot).
  // SlamRestart's HalfTheRebasedCloudFollowsTheOdometryTheRestStaysOnFreeSpace (mbot_core) checks
  // the cloud.
  for (const double extra_m : {0.0, 1.5}) {
    Rig rig;
    rig.mount(0.0, false);
    auto odom_y = [&](double t) { return 0.2 * (t - 9.0) + (t > 11.0 ? extra_m : 0.0); };
    for (double t = 9.0; t < 10.5; t += 0.01) {
      rig.tf.setTransform(transform("odom", "base_link", t, 0.0, odom_y(t), 0.0, 0.0), "test");
    }
    mbot_slam::SlamNodeOptions o = mappingOptions();
    o.mode = "slam";
    ASSERT_EQ(o.finalize(), "");
    mbot_slam::SlamPipeline pipeline(o, &rig.tf);
    std::vector<mbot_slam::ScanOutcome> outcomes;
    auto collect = [&](const mbot_slam::ScanOutcome& out) { outcomes.push_back(out); };
    auto scanAt = [&](double t) {
      sensor_msgs::LaserScan s = wallScan(0.0, false, false, 181);
      s.header.stamp.fromSec(t);
      ASSERT_TRUE(pipeline.addScan(s, t + 0.05).accepted());
      pipeline.process(t + 0.3, false, collect);
    };
    for (double t = 9.5; t < 10.45; t += 0.125) scanAt(t);
    ASSERT_FALSE(outcomes.empty());
    for (double t = 11.8; t < 12.5; t += 0.01) {
      rig.tf.setTransform(transform("odom", "base_link", t, 0.0, odom_y(t), 0.0, 0.0), "test");
    }
    pipeline.markOdometryDiscontinuity(11.8, 1.3, "no odometry for 1.3 s");
    outcomes.clear();
    scanAt(11.9);
    ASSERT_EQ(outcomes.size(), 1u);
    ASSERT_TRUE(outcomes[0].processed) << outcomes[0].dropped_reason;
    EXPECT_TRUE(outcomes[0].odometry_jump);
    EXPECT_EQ(outcomes[0].odometry_step_followed, extra_m == 0.0) << "extra " << extra_m;
  }
}

TEST(SlamParams, TextValuesAreCheckedAndNamed) {
  mbot_slam::SlamNodeOptions o;
  std::string error;
  EXPECT_TRUE(mbot_slam::setParamsFromText(
      {{"k1", "0.02"}, {"num_particles", "300"}, {"deskew", "false"}, {"mode", "mapping"}}, false,
      &o, &error))
      << error;
  EXPECT_DOUBLE_EQ(o.slam.filter.action.k1, 0.02);
  EXPECT_EQ(o.slam.filter.num_particles, 300);
  EXPECT_FALSE(o.scan.deskew);
  EXPECT_EQ(o.finalize(), "");
  EXPECT_EQ(o.slam.mode, mbot::slam::SlamMode::kMapping);

  EXPECT_FALSE(mbot_slam::setParamsFromText({{"k1", "-1"}}, false, &o, &error));
  EXPECT_NE(error.find("'k1'"), std::string::npos) << error;
  EXPECT_FALSE(mbot_slam::setParamsFromText({{"num_particles", "1.5"}}, false, &o, &error));
  EXPECT_NE(error.find("'num_particles'"), std::string::npos) << error;
  EXPECT_FALSE(mbot_slam::setParamsFromText({{"kl", "1"}}, false, &o, &error));
  EXPECT_NE(error.find("unknown parameter 'kl'"), std::string::npos) << error;
  EXPECT_FALSE(mbot_slam::setParamsFromText({{"grid_width_m", "30"}}, true, &o, &error));
  EXPECT_NE(error.find("start-up"), std::string::npos) << error;

  mbot_slam::SlamNodeOptions bad;
  bad.mode = "slamm";
  EXPECT_NE(bad.finalize().find("'mode'"), std::string::npos);
  bad = mbot_slam::SlamNodeOptions();
  bad.mode = "localization";
  EXPECT_NE(bad.finalize().find("'map_file'"), std::string::npos);
  bad = mbot_slam::SlamNodeOptions();
  bad.localization_sensor_model = "gauss";
  EXPECT_NE(bad.finalize().find("'localization_sensor_model'"), std::string::npos);
}

TEST(SlamParams, EachModeUsesItsSensorModel) {
  mbot_slam::SlamNodeOptions o;  // defaults: simplified to build maps, gaussian to localize
  o.map_file = "map.yaml";
  for (const char* mode : {"slam", "mapping"}) {
    o.mode = mode;
    ASSERT_EQ(o.finalize(), "");
    EXPECT_EQ(o.activeSensorModel(), "simplified") << mode;
    EXPECT_EQ(o.slam.sensor_model, mbot::slam::SensorModelType::kSimplified) << mode;
  }
  o.mode = "localization";
  ASSERT_EQ(o.finalize(), "");
  EXPECT_EQ(o.activeSensorModel(), "gaussian");
  EXPECT_EQ(o.slam.sensor_model, mbot::slam::SensorModelType::kGaussian);
  o.localization_sensor_model = "simplified";
  o.sensor_model = "gaussian";
  ASSERT_EQ(o.finalize(), "");
  EXPECT_EQ(o.slam.sensor_model, mbot::slam::SensorModelType::kSimplified);
  o.mode = "slam";
  ASSERT_EQ(o.finalize(), "");
  EXPECT_EQ(o.slam.sensor_model, mbot::slam::SensorModelType::kGaussian);
}

TEST(SlamParams, FlatYamlFileAndTheShippedConfig) {
  const std::string path = testing::TempDir() + "/slam_params_test.yaml";
  {
    std::ofstream f(path);
    f << "# comment\nk1: 0.01   # trailing\n\nsensor_model: \"gaussian\"\nmap_file: 'a#b.yaml'\n";
  }
  std::map<std::string, std::string> values;
  std::string error;
  ASSERT_TRUE(mbot_slam::readFlatYaml(path, &values, &error)) << error;
  EXPECT_EQ(values["k1"], "0.01");
  EXPECT_EQ(values["sensor_model"], "gaussian");
  EXPECT_EQ(values["map_file"], "a#b.yaml");
  {
    std::ofstream f(path);
    f << "k1: 0.01\nnested:\n  k2: 3\n";
  }
  values.clear();
  EXPECT_FALSE(mbot_slam::readFlatYaml(path, &values, &error));
  EXPECT_NE(error.find(":3:"), std::string::npos) << error;
  std::remove(path.c_str());

  // The shipped config parses, every key is known, and it validates.
  values.clear();
  ASSERT_TRUE(mbot_slam::readFlatYaml(MBOT_SLAM_CONFIG, &values, &error)) << error;
  mbot_slam::SlamNodeOptions o;
  ASSERT_TRUE(mbot_slam::setParamsFromText(values, false, &o, &error)) << error;
  EXPECT_EQ(o.finalize(), "");
  // Every key is in the file, except the back end's graph/ options: the file names only those
  // that differ from PoseGraphBackendOptions' defaults (its header documents the rest).
  size_t non_graph_keys = 0, graph_keys_in_file = 0;
  for (const auto& kv : mbot_slam::paramsAsText(o)) {
    const bool graph_option = kv.first.rfind("graph/", 0) == 0 && kv.first != "graph/queue_size";
    if (!graph_option) {
      ++non_graph_keys;
      EXPECT_EQ(values.count(kv.first), 1u) << kv.first << " is not in the shipped config";
    } else if (values.count(kv.first)) {
      ++graph_keys_in_file;
    }
  }
  EXPECT_EQ(values.size(), non_graph_keys + graph_keys_in_file);
  EXPECT_GT(non_graph_keys, 50u);

  // The building overlay, loaded after it, is known and validates too.
  ASSERT_TRUE(mbot_slam::readFlatYaml(MBOT_SLAM_BUILDING_CONFIG, &values, &error)) << error;
  mbot_slam::SlamNodeOptions building;
  ASSERT_TRUE(mbot_slam::setParamsFromText(values, false, &building, &error)) << error;
  EXPECT_EQ(building.finalize(), "");
  EXPECT_EQ(building.backend, "graph");
}

}  // namespace
