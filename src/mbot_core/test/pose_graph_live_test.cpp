#include "mbot_core/slam/pose_graph_live.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "mbot_core/geometry/pose2d.h"
#include "scan_match_world.h"

namespace mbot::slam {
namespace {

using geometry::between;
using geometry::compose;
using geometry::Pose2D;

// test_worlds::driveLoop (once around the synthetic hall's block with a drifting front end) as
// the scans of a live graph, 0.1 s apart.
std::vector<GraphScan> driveLoop(double heading_bias_per_step, uint64_t seed) {
  const test_worlds::LoopRun run = test_worlds::driveLoop(heading_bias_per_step, seed);
  std::vector<GraphScan> out;
  for (size_t i = 0; i < run.scans.size(); ++i) {
    GraphScan s;
    s.stamp_s = 0.1 * i;
    s.frontend_pose = run.frontend[i];
    s.rays = run.scans[i];
    out.push_back(std::move(s));
  }
  return out;
}

LiveGraphOptions loopOptions(double max_map_size_m) {
  LiveGraphOptions o;
  o.backend.local_match = false;  // the loop closure alone corrects the drift
  o.grid.width_cells = o.grid.height_cells = 240;
  o.grid.resolution_m = 0.1;
  o.grid.origin_x_m = o.grid.origin_y_m = -2.0;
  o.mapper.max_range_m = 10.0;
  o.max_map_size_m = max_map_size_m;
  o.queue_size = 10000;
  return o;
}

void expectSameGrid(const common::LogOddsGrid& a, const common::LogOddsGrid& b) {
  ASSERT_EQ(a.width(), b.width());
  ASSERT_EQ(a.height(), b.height());
  EXPECT_EQ(a.originXM(), b.originXM());
  EXPECT_EQ(a.originYM(), b.originYM());
  EXPECT_EQ(a.logOdds(), b.logOdds());
  EXPECT_EQ(a.observedMask(), b.observedMask());
}

TEST(LiveGraph, OptionsAreValidatedNamingTheField) {
  LiveGraphOptions o;
  EXPECT_EQ(o.validate(), "");
  o.backend.loop_min_score = 0.0;
  EXPECT_NE(o.validate("graph/").find("graph/loop_min_score"), std::string::npos);
  EXPECT_THROW(AsyncLiveGraph{o}, std::invalid_argument);
  o = {};
  o.queue_size = 0;
  EXPECT_NE(o.validate("graph/").find("graph/queue_size"), std::string::npos);
  o = {};
  o.output_period_s = NAN;
  EXPECT_NE(o.validate().find("output_period_s"), std::string::npos);
  o = {};
  o.grid.resolution_m = 0.0;
  EXPECT_NE(o.validate().find("grid."), std::string::npos);
}

TEST(LiveGraph, IncrementalMapIsTheRebuildFromTheOptimisedKeyframes) {
  const std::vector<GraphScan> scans = driveLoop(0.0005, 7);
  const LiveGraphOptions o = loopOptions(0.0);  // fixed grid: the same cells as rebuildMap's
  LiveGraphSession s(o, nullptr);
  EXPECT_EQ(s.map(), nullptr);
  const Pose2D c0 = s.correction();
  EXPECT_EQ(c0.x, 0.0);
  EXPECT_EQ(c0.theta, 0.0);
  int optimisations = 0;
  for (const GraphScan& scan : scans) optimisations += s.add(scan).optimized ? 1 : 0;
  s.finish();
  ASSERT_GT(s.backend().stats().closures_accepted, 0);
  ASSERT_GT(s.backend().stats().optimizations, 0);
  EXPECT_GT(s.redraws(), 0);  // the keyframes moved: drawn again from the base
  ASSERT_NE(s.map(), nullptr);
  const auto rebuilt = s.backend().rebuildMap(o.grid, o.mapper);
  expectSameGrid(*s.map(), *rebuilt);
  // The correction undoes the drift: the front end's last pose is off, the corrected one is not.
  const Pose2D fe = scans.back().frontend_pose;
  const Pose2D corrected = compose(s.correction(), fe);
  EXPECT_GT(std::hypot(fe.x - 6.9, fe.y - 3.0), 0.5);
  EXPECT_LT(std::hypot(corrected.x - 6.9, corrected.y - 3.0), 0.3);
  const GraphView v = s.view();
  EXPECT_EQ(v.keyframes.size(), s.backend().keyframes().size());
  EXPECT_EQ(v.closures.size(), static_cast<size_t>(s.backend().stats().closures_accepted));
}

TEST(LiveGraph, TheMapGrowsToHoldTheKeyframes) {
  const std::vector<GraphScan> scans = driveLoop(0.0, 3);
  LiveGraphOptions o = loopOptions(60.0);
  o.grid.width_cells = o.grid.height_cells = 40;  // 4 m: the hall is 20 m
  o.grid.origin_x_m = o.grid.origin_y_m = 0.0;
  LiveGraphSession s(o, nullptr);
  for (size_t i = 0; i < scans.size(); i += 5) s.add(scans[i]);
  ASSERT_NE(s.map(), nullptr);
  EXPECT_GT(s.map()->width() * s.map()->resolutionM(), 19.0);
  EXPECT_LE(s.map()->width() * s.map()->resolutionM(), 60.0 + 1e-9);
  EXPECT_FALSE(s.mapLimitReached());
  // A fixed 4 m grid clips, and says so.
  o.max_map_size_m = 0.0;
  LiveGraphSession fixed(o, nullptr);
  for (size_t i = 0; i < scans.size(); i += 5) fixed.add(scans[i]);
  EXPECT_EQ(fixed.map()->width(), 40);
  EXPECT_TRUE(fixed.mapLimitReached());
}

TEST(LiveGraph, TheBaseGridKeepsWhatTheKeyframesDoNotSee) {
  LiveGraphOptions o = loopOptions(0.0);
  auto base = std::make_unique<common::LogOddsGrid>(o.grid);
  int c, r;
  ASSERT_TRUE(base->worldToCell(-1.5, -1.5, &c, &r));  // outside the hall: no ray gets there
  base->update(c, r, 5.0f);
  LiveGraphSession s(o, std::move(base));
  ASSERT_NE(s.map(), nullptr);  // the base alone is a map
  EXPECT_FLOAT_EQ(s.map()->at(c, r), 5.0f);
  for (const GraphScan& scan : driveLoop(0.0005, 7)) s.add(scan);
  s.finish();
  EXPECT_GT(s.redraws(), 0);
  EXPECT_FLOAT_EQ(s.map()->at(c, r), 5.0f);
  // Another resolution is refused.
  auto other = o.grid;
  other.resolution_m = 0.05;
  EXPECT_THROW(LiveGraphSession(o, std::make_unique<common::LogOddsGrid>(other)),
               std::invalid_argument);
}

TEST(LiveGraph, AnOdometryBreakKeepsTheGraphGoing) {
  LiveGraphOptions o = loopOptions(0.0);
  o.backend.local_match = true;
  LiveGraphSession s(o, nullptr);
  std::vector<GraphScan> scans = driveLoop(0.0, 5);
  for (size_t i = 0; i < 60; ++i) {
    scans[i].has_odom = true;
    scans[i].odom = scans[i].frontend_pose;
    if (i >= 30) scans[i].odom.x += 100.0;  // the odometry restarted far away
    scans[i].odom_break = i == 30;
    s.add(scans[i]);
  }
  const std::vector<Pose2D> kf = s.view().keyframes;
  ASSERT_GT(kf.size(), 40u);
  // The keyframe spanning the break gets no odometry (its motion since the one before is the
  // restart's jump); the ones before and after do.
  const std::vector<Keyframe>& k = s.backend().keyframes();
  int without = 0;
  for (size_t i = 0; i < k.size(); ++i) {
    if (!k[i].has_odom) {
      ++without;
      EXPECT_NEAR(k[i].stamp_s, 0.1 * 30, 1e-9);
    }
  }
  EXPECT_EQ(without, 1);
  // The jump of the odometry reaches no keyframe.
  for (size_t i = 1; i < kf.size(); ++i) {
    EXPECT_LT(std::hypot(kf[i].x - kf[i - 1].x, kf[i].y - kf[i - 1].y), 0.5) << i;
  }
}

TEST(LiveGraph, TheWorkerGivesWhatTheSessionGives) {
  const std::vector<GraphScan> scans = driveLoop(0.0005, 7);
  const LiveGraphOptions o = loopOptions(0.0);
  LiveGraphSession sync(o, nullptr);
  for (const GraphScan& scan : scans) sync.add(scan);
  sync.finish();

  AsyncLiveGraph async(o);
  EXPECT_EQ(async.takeOutput(), nullptr);
  for (const GraphScan& scan : scans) EXPECT_TRUE(async.push(scan));
  const auto out = async.drain();
  ASSERT_NE(out, nullptr);
  EXPECT_EQ(async.queued(), 0u);
  EXPECT_EQ(async.dropped(), 0u);
  EXPECT_EQ(async.timing().scans, scans.size());
  EXPECT_GT(async.timing().optimized_scans, 0u);
  EXPECT_EQ(out->generation, 0u);
  EXPECT_GE(out->sequence, 1u);
  ASSERT_NE(out->grid, nullptr);
  expectSameGrid(*out->grid, *sync.map());
  EXPECT_EQ(out->map.width, out->grid->width());
  EXPECT_EQ(out->view.keyframes.size(), sync.view().keyframes.size());
  EXPECT_EQ(out->view.closures, sync.view().closures);
  EXPECT_EQ(out->correction.x, sync.correction().x);
  EXPECT_EQ(async.correction().theta, sync.correction().theta);
  EXPECT_EQ(async.takeOutput(), out);  // not taken yet
  EXPECT_EQ(async.takeOutput(), nullptr);
  EXPECT_EQ(async.latestOutput(), out);
}

TEST(LiveGraph, RestartForgetsTheGraphAtOnceAndStartsOnTheBase) {
  const std::vector<GraphScan> scans = driveLoop(0.0005, 7);
  const LiveGraphOptions o = loopOptions(0.0);
  AsyncLiveGraph async(o);
  for (const GraphScan& scan : scans) async.push(scan);
  auto base = std::make_unique<common::LogOddsGrid>(o.grid);
  base->update(3, 4, 2.0f);
  const common::LogOddsGrid copy = *base;
  async.restart(std::move(base));  // does not wait for the worker
  EXPECT_EQ(async.generation(), 1u);
  EXPECT_EQ(async.queued(), 0u);
  EXPECT_EQ(async.latestOutput(), nullptr);
  EXPECT_EQ(async.correction().x, 0.0);
  const auto out = async.drain();
  ASSERT_NE(out, nullptr);
  EXPECT_EQ(out->generation, 1u);
  EXPECT_TRUE(out->view.keyframes.empty());
  expectSameGrid(*out->grid, copy);
  // Without a base and a scan, there is no map.
  async.restart(nullptr);
  EXPECT_EQ(async.drain(), nullptr);
}

TEST(LiveGraph, EveryScanIsProcessedOrCountedDropped) {
  const std::vector<GraphScan> scans = driveLoop(0.0005, 7);
  LiveGraphOptions o = loopOptions(0.0);
  o.queue_size = 3;
  AsyncLiveGraph async(o);
  size_t refused = 0;
  for (const GraphScan& scan : scans) refused += async.push(scan) ? 0 : 1;
  async.drain();
  EXPECT_EQ(async.dropped(), refused);
  EXPECT_EQ(async.timing().scans + async.dropped(), scans.size());
  EXPECT_LE(async.queued(), 0u);
}

}  // namespace
}  // namespace mbot::slam
