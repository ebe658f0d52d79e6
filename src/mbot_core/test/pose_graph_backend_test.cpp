#include "mbot_core/slam/pose_graph_backend.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "mbot_core/geometry/angles.h"
#include "mbot_core/geometry/pose2d.h"
#include "scan_match_world.h"

namespace mbot::slam {
namespace {

using geometry::between;
using geometry::compose;
using geometry::Pose2D;

double maxError(const std::vector<Pose2D>& a, const std::vector<Pose2D>& truth) {
  double worst = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    worst = std::max(worst, std::hypot(a[i].x - truth[i].x, a[i].y - truth[i].y));
  }
  return worst;
}

// Occupied cells of a map that are more than 0.15 m from any wall of the world: misplaced
// (doubled) walls.
int misplacedWallCells(const common::LogOddsGrid& grid, const sim::World& world) {
  int bad = 0;
  for (int r = 0; r < grid.height(); ++r) {
    for (int c = 0; c < grid.width(); ++c) {
      if (!(grid.observed(c, r) && grid.at(c, r) > 0.0f)) continue;
      double x, y;
      grid.cellToWorld(c, r, &x, &y);
      bool near_wall = false;
      for (double dx = -0.15; dx <= 0.151 && !near_wall; dx += 0.05) {
        for (double dy = -0.15; dy <= 0.151 && !near_wall; dy += 0.05) {
          near_wall = world.occupied(x + dx, y + dy);
        }
      }
      if (!near_wall) ++bad;
    }
  }
  return bad;
}

TEST(PoseGraphBackend, OptionsAreValidated) {
  PoseGraphBackendOptions o;
  EXPECT_EQ(o.validate(), "");
  o.loop_min_score = 0.0;
  EXPECT_NE(o.validate("graph.").find("graph.loop_min_score"), std::string::npos);
  EXPECT_THROW(PoseGraphBackend{o}, std::invalid_argument);
  o = {};
  o.matcher.sigma_m = -1;
  EXPECT_NE(o.validate().find("matcher.sigma_m"), std::string::npos);
}

TEST(PoseGraphBackend, KeyframesFollowTheMotionThresholds) {
  PoseGraphBackendOptions o;
  o.keyframe_min_dist_m = 0.5;
  o.keyframe_min_angle_rad = 1.0;
  PoseGraphBackend b(o);
  common::LaserRays none;
  EXPECT_TRUE(b.addScan(0.0, {0, 0, 0}, none).keyframe);
  EXPECT_FALSE(b.addScan(0.1, {0.3, 0, 0}, none).keyframe);
  EXPECT_TRUE(b.addScan(0.2, {0.6, 0, 0}, none).keyframe);
  EXPECT_TRUE(b.addScan(0.3, {0.6, 0, 1.2}, none).keyframe);
  EXPECT_FALSE(b.addScan(0.4, {NAN, 0, 0}, none).keyframe);  // ignored
  EXPECT_EQ(b.keyframes().size(), 3u);
  EXPECT_EQ(b.trajectory().size(), 4u);
  // Without closures the trajectory is the front end's.
  EXPECT_NEAR(b.trajectory()[1].pose.x, 0.3, 1e-12);
}

TEST(PoseGraphBackend, ClosingTheLoopCorrectsTheDriftAndTheMap) {
  const test_worlds::LoopRun run = test_worlds::driveLoop(0.0005, 7);
  // The loop closure alone: the local match would take most of this front end's heading bias
  // out before the loop closes.
  PoseGraphBackendOptions o;
  o.local_match = false;
  PoseGraphBackend backend(o);
  int closures = 0;
  for (size_t i = 0; i < run.truth.size(); ++i) {
    closures += backend.addScan(0.1 * i, run.frontend[i], run.scans[i]).closures_added;
  }
  backend.finish();
  std::vector<Pose2D> corrected;
  for (const StampedPose& p : backend.trajectory()) corrected.push_back(p.pose);
  ASSERT_EQ(corrected.size(), run.truth.size());
  const double drift = maxError(run.frontend, run.truth);
  const double after = maxError(corrected, run.truth);
  ASSERT_GT(drift, 1.0) << "the front end should drift";
  EXPECT_GT(closures, 0);
  EXPECT_GT(backend.stats().closures_accepted, 0);
  // One loop closes at the start: the drift is spread along the loop, not removed (the bias
  // that bent the loop's middle is not observable from its ends), so the middle keeps a part.
  EXPECT_LT(after, 0.25 * drift) << "front-end drift " << drift << " m, "
                                 << backend.stats().loop_tries << " tries, "
                                 << backend.stats().closures_accepted << " closures";
  // The closing pass: the last 40 scans retrace the first 4 m.
  const size_t n = run.truth.size();
  EXPECT_LT(
      std::hypot(corrected[n - 1].x - run.truth[n - 1].x, corrected[n - 1].y - run.truth[n - 1].y),
      0.15);  // closures agreeing to within loop_agree_xy_m (0.08 m) are not added

  // The rebuilt map has far fewer walls where the world has none; the front end's poses draw
  // the closing corridor's walls twice.
  common::LogOddsGridOptions grid;
  grid.width_cells = grid.height_cells = 480;
  grid.origin_x_m = grid.origin_y_m = -2.0;
  slam::MapperOptions mapper;
  mapper.max_range_m = 10.0;
  const auto rebuilt = backend.rebuildMap(grid, mapper);
  common::LogOddsGrid frontend_map(grid);
  slam::Mapper m(mapper);
  for (size_t i = 0; i < backend.keyframes().size(); ++i) {
    m.integrateRays(backend.keyframes()[i].frontend_pose, backend.keyframes()[i].rays,
                    &frontend_map);
  }
  const sim::World world = test_worlds::loopHall();
  const int bad_rebuilt = misplacedWallCells(*rebuilt, world);
  const int bad_frontend = misplacedWallCells(frontend_map, world);
  EXPECT_LT(bad_rebuilt, bad_frontend / 2) << bad_rebuilt << " vs " << bad_frontend;
}

TEST(PoseGraphBackend, WithoutLoopClosureAndLocalMatchTheTrajectoryIsTheFrontEnds) {
  const test_worlds::LoopRun run = test_worlds::driveLoop(0.0005, 8);
  PoseGraphBackendOptions o;
  o.loop_closure = false;
  o.local_match = false;
  PoseGraphBackend backend(o);
  for (size_t i = 0; i < run.truth.size(); ++i) {
    backend.addScan(0.1 * i, run.frontend[i], run.scans[i]);
  }
  backend.finish();
  const auto traj = backend.trajectory();
  for (size_t i = 0; i < traj.size(); ++i) {
    ASSERT_NEAR(traj[i].pose.x, run.frontend[i].x, 1e-9);
    ASSERT_NEAR(traj[i].pose.y, run.frontend[i].y, 1e-9);
  }
  EXPECT_EQ(backend.stats().loop_tries, 0);
}

}  // namespace
}  // namespace mbot::slam

namespace mbot::slam {
namespace {

// The local match: a front end that jumps by 0.3 rad and 0.2 m once (a particle filter
// locking onto a doubled wall) while the odometry does not; the back end's consecutive edges
// come from matching each keyframe against the ones before it, so the jump stays out of the
// corrected trajectory.
TEST(PoseGraphBackend, LocalMatchKeepsAFrontEndJumpOutOfTheTrajectory) {
  const test_worlds::LoopRun run = test_worlds::driveLoop(0.0, 9);
  const size_t n = 120;  // along the first corridor and round the first corner
  PoseGraphBackendOptions o;
  o.loop_closure = false;
  PoseGraphBackend backend(o);
  for (size_t i = 0; i < n; ++i) {
    Pose2D fe = run.truth[i];
    if (i >= 60) fe = compose(fe, {0.2, 0.0, 0.3});  // the jump, kept from scan 60 on
    backend.addScan(0.1 * i, fe, run.scans[i], &run.truth[i]);
  }
  const auto traj = backend.trajectory();
  double worst = 0.0;
  for (size_t i = 0; i < n; ++i) {
    worst = std::max(worst,
                     std::hypot(traj[i].pose.x - run.truth[i].x, traj[i].pose.y - run.truth[i].y));
  }
  EXPECT_LT(worst, 0.1);  // the jump alone is 0.2 m, and 0.3 rad swings the rest further
  EXPECT_NEAR(geometry::angleDiff(traj[n - 1].pose.theta, run.truth[n - 1].theta), 0.0, 0.01);
  EXPECT_GT(backend.stats().local_matches, 0);
}

}  // namespace
}  // namespace mbot::slam

namespace mbot::slam {
namespace {

TEST(PoseGraphBackend, ValidateNamesTheRefinementFields) {
  PoseGraphBackendOptions o;
  o.refine_min_inliers = 1.5;
  EXPECT_NE(o.validate("g.").find("g.refine_min_inliers"), std::string::npos);
  o = {};
  o.fit_covariance_scale = -1;
  EXPECT_NE(o.validate().find("fit_covariance_scale"), std::string::npos);
  o = {};
  o.fit_sigma_min_xy_m = 0;
  EXPECT_NE(o.validate().find("fit_sigma_min_xy_m"), std::string::npos);
  o = {};
  o.local_fuse_gate = -1;
  EXPECT_NE(o.validate().find("local_fuse_gate"), std::string::npos);
  o = {};
  o.local_agree_xy_m = NAN;
  EXPECT_NE(o.validate().find("local_agree_xy_m"), std::string::npos);
  o = {};
  o.local_keep_rms_ratio = -0.1;
  EXPECT_NE(o.validate().find("local_keep_rms_ratio"), std::string::npos);
  o = {};
  o.refiner.max_iterations = 0;
  EXPECT_NE(o.validate("g.").find("g.refiner.max_iterations"), std::string::npos);
  o = {};
  o.matcher.normal_radius_m = 0;
  EXPECT_NE(o.validate().find("matcher.normal_radius_m"), std::string::npos);
  EXPECT_THROW(PoseGraphBackend{o}, std::invalid_argument);
}

// A front end with a sub-cell error on every step (2 mm sideways, 1 mrad, the grid's cell is
// 5 cm): the refined local matches take it out, the grid's alone cannot (they stay within a
// few millimetres of a cell-sized lattice and so do not beat the front end).
TEST(PoseGraphBackend, RefinedLocalMatchesRemoveASubCellDrift) {
  const test_worlds::LoopRun run = test_worlds::driveLoop(0.0, 12);
  const size_t n = 140;
  std::vector<Pose2D> fe(n);
  fe[0] = run.truth[0];
  for (size_t i = 1; i < n; ++i) {
    Pose2D d = between(run.truth[i - 1], run.truth[i]);
    d.y += 0.002;
    d.theta += 0.001;
    fe[i] = compose(fe[i - 1], d);
  }
  auto worst_error = [&](bool refine) {
    PoseGraphBackendOptions o;
    o.loop_closure = false;
    o.refine = refine;
    o.keyframe_min_dist_m = 0.1;
    PoseGraphBackend backend(o);
    for (size_t i = 0; i < n; ++i) backend.addScan(0.1 * i, fe[i], run.scans[i]);
    const auto traj = backend.trajectory();
    double worst = 0.0;
    for (size_t i = 0; i < n; ++i) {
      worst = std::max(
          worst, std::hypot(traj[i].pose.x - run.truth[i].x, traj[i].pose.y - run.truth[i].y));
    }
    if (refine) {
      EXPECT_GT(backend.stats().refinements, static_cast<int>(n) / 2);
    }
    return worst;
  };
  double drift = 0.0;
  for (size_t i = 0; i < n; ++i) {
    drift = std::max(drift, std::hypot(fe[i].x - run.truth[i].x, fe[i].y - run.truth[i].y));
  }
  const double refined = worst_error(true);
  ASSERT_GT(drift, 0.3);
  EXPECT_LT(refined, 0.1 * drift) << "front end " << drift;
  EXPECT_LT(refined, 0.03);
}

// With loop_add_agreeing, a closure the estimate already agrees with is added to the graph
// (counted as agreeing too); without, it is only counted.
TEST(PoseGraphBackend, AgreeingClosuresAreAddedWhenAsked) {
  const test_worlds::LoopRun run =
      test_worlds::driveLoop(0.0, 13);  // the truth as the front end: every closure agrees
  for (bool add : {false, true}) {
    PoseGraphBackendOptions o;
    o.loop_add_agreeing = add;
    PoseGraphBackend backend(o);
    for (size_t i = 0; i < run.truth.size(); ++i) {
      backend.addScan(0.1 * i, run.truth[i], run.scans[i]);
    }
    backend.finish();
    const BackendStats& st = backend.stats();
    EXPECT_GT(st.closures_agreeing, 0) << "add " << add;
    if (add) {
      EXPECT_EQ(st.closures_accepted, static_cast<int>(backend.closures().size()));
      EXPECT_GE(st.closures_accepted, st.closures_agreeing);
      EXPECT_GT(st.closures_accepted, 0);
    } else {
      EXPECT_EQ(st.closures_accepted, 0);
    }
    // Either way the trajectory stays on the truth.
    const auto traj = backend.trajectory();
    double worst = 0.0;
    for (size_t i = 0; i < traj.size(); ++i) {
      worst = std::max(
          worst, std::hypot(traj[i].pose.x - run.truth[i].x, traj[i].pose.y - run.truth[i].y));
    }
    EXPECT_LT(worst, 0.05) << "add " << add;
  }
}

}  // namespace
}  // namespace mbot::slam
