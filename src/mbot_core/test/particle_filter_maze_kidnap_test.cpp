// The kidnapped robot of test/kidnapped.test, offline and over many seeds: SlamSystem in
// localization mode on the simulator's maze map (src/mbot_sim/worlds/maze.yaml), the robot
// turning on the spot at 1 rad/s, 8 scans a second ray-cast in the same map with range noise
// and dropouts, odometry with 2 % rotation error. After localizing at the start it is teleported
// to the test's three cells in turn, (0.6, 2.4) being the north corridor that has a look-alike
// pose; each time the error must be back under 0.1 m for 2 s within 15 s. Without the
// lost-robot search (global_search_candidates 0) 5 of these 36 kidnaps fail.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "mbot_core/common/map_io.h"
#include "mbot_core/common/random.h"
#include "mbot_core/geometry/angles.h"
#include "mbot_core/geometry/pose2d.h"
#include "mbot_core/sim/world.h"
#include "mbot_core/slam/slam_system.h"

namespace mbot::slam {
namespace {

namespace fs = std::filesystem;
using geometry::Pose2D;

// This file is <repo>/src/mbot_core/test/; the world is <repo>/src/mbot_sim/worlds/maze.yaml.
std::string mazeYaml() {
  std::error_code ec;
  fs::path file = fs::weakly_canonical(fs::path(__FILE__), ec);
  if (ec) file = fs::path(__FILE__);
  return (file.parent_path() / "../../mbot_sim/worlds/maze.yaml").lexically_normal().string();
}

common::LaserRays scanAt(const sim::World& world, const Pose2D& pose, std::mt19937_64& rng) {
  common::LaserRays scan;
  for (int i = 0; i < 360; ++i) {
    const double a = -M_PI + 2.0 * M_PI * i / 360.0;
    double r = world.castRay(pose.x, pose.y, pose.theta + a, 12.0);
    if (r < 0.15 || common::uniform01(rng) < 0.01) continue;  // too close / dropout
    r += (0.005 + 0.005 * r) * common::gaussian(rng);
    common::LaserRay ray;
    ray.hit = r < 5.0;  // the node's max_range_m
    if (!ray.hit) r = 5.0;
    ray.end_x = static_cast<float>(r * std::cos(a));
    ray.end_y = static_cast<float>(r * std::sin(a));
    scan.rays.push_back(ray);
  }
  return scan;
}

struct Trial {
  SlamSystem system;
  const sim::World& world;
  std::mt19937_64 rng;
  Pose2D truth{0.0, 0.0, 0.0};
  Pose2D odom{0.3, -0.2, 0.5};
  double t = 0.0;

  Trial(const SlamSystemOptions& o, const sim::World& w, uint64_t seed)
      : system(o, seed), world(w), rng(common::deriveSeed(seed, 99)) {}

  // Seconds until the error fell under 0.1 m to stay there for 2 s, or -1 after window_s.
  double run(double window_s) {
    const double start = t;
    const double dt = 0.125;
    double good_since = -1.0;
    while (t < start + window_s) {
      t += dt;
      truth.theta = geometry::wrapAngle(truth.theta + dt);
      odom = geometry::compose(odom,
                               Pose2D{0.001 * common::gaussian(rng), 0.001 * common::gaussian(rng),
                                      dt * (1.0 + 0.02 * common::gaussian(rng))});
      const SlamUpdate u = system.update(odom, scanAt(world, truth, rng));
      if (std::hypot(u.pose.x - truth.x, u.pose.y - truth.y) < 0.1) {
        if (good_since < 0.0) good_since = t;
        if (t - good_since >= 2.0) return good_since - start;
      } else {
        good_since = -1.0;
      }
    }
    return -1.0;
  }
};

TEST(ParticleFilterMazeKidnap, EveryKidnapOfTheRostestRecoversWithin15sOver12Seeds) {
  common::OccupancyMap map;
  std::string error;
  const std::string yaml = mazeYaml();
  if (!fs::exists(yaml)) GTEST_SKIP() << "maze world absent: " << yaml;
  ASSERT_TRUE(common::loadMap(yaml, &map, &error)) << error;
  const sim::World world(map);
  // mbot_slam.yaml's localization settings.
  SlamSystemOptions o;
  o.mode = SlamMode::kLocalization;
  o.filter.num_particles = 1000;
  o.filter.injection_candidates = 50;
  o.filter.estimate_top_fraction = 0.5;
  o.simplified.rays.interpolate = true;
  const std::vector<Pose2D> kidnaps = {{1.8, 1.2, 2.0}, {2.4, 1.8, -1.0}, {0.6, 2.4, -1.0}};
  int failures = 0;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    Trial trial(o, world, seed);
    ASSERT_TRUE(trial.system.setKnownMap(map, &error)) << error;
    ASSERT_GE(trial.run(20.0), 0.0) << "seed " << seed << ": never localized at the start";
    for (const Pose2D& k : kidnaps) {
      trial.truth = k;
      const double recovered = trial.run(17.0);
      const bool ok = recovered >= 0.0 && recovered <= 15.0;
      EXPECT_TRUE(ok) << "seed " << seed << ", kidnap to (" << k.x << ", " << k.y
                      << "): " << recovered << " s";
      failures += ok ? 0 : 1;
    }
  }
  EXPECT_EQ(failures, 0);
}

}  // namespace
}  // namespace mbot::slam
