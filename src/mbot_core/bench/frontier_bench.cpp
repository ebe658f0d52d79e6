// Frontier detection time per map update on a 400 x 400 map (20 m x 20 m at 0.05 m): a maze of
// 2 m rooms with 0.6 m doors, of which the part within 7 m of the robot has been explored. And
// what choosing a goal costs (FrontierExplorer::update from no goal: detection, candidates, one
// plan call) in each frontier order, the tour's path distances included.
//
//   frontier_bench --benchmark_min_time=0.5
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "mbot_core/common/occupancy_map.h"
#include "mbot_core/navigation/exploration.h"
#include "mbot_core/navigation/frontier_tour.h"
#include "mbot_core/navigation/frontiers.h"

namespace {

using mbot::common::OccupancyMap;

constexpr int kSize = 400;
constexpr double kRes = 0.05;
constexpr double kRobotX = 9.0;
constexpr double kRobotY = 9.0;

OccupancyMap partiallyExploredMaze(double explored_radius_m) {
  OccupancyMap m;
  m.width = m.height = kSize;
  m.resolution_m = kRes;
  m.cells.assign(kSize * kSize, mbot::common::kUnknownCell);
  const int room = 40;  // cells per 2 m room
  const int door = 12;  // 0.6 m doors in the middle of each wall
  for (int row = 0; row < kSize; ++row) {
    for (int col = 0; col < kSize; ++col) {
      const int rc = col % room;
      const int rr = row % room;
      const bool door_col = std::abs(rr - room / 2) < door / 2;
      const bool door_row = std::abs(rc - room / 2) < door / 2;
      bool wall = (rc == 0 && !door_col) || (rr == 0 && !door_row);
      if (col == 0 || row == 0 || col == kSize - 1 || row == kSize - 1) wall = true;
      const double x = (col + 0.5) * kRes;
      const double y = (row + 0.5) * kRes;
      if (std::hypot(x - kRobotX, y - kRobotY) <= explored_radius_m) {
        m.cells[row * kSize + col] = wall ? mbot::common::kOccupiedCell : mbot::common::kFreeCell;
      }
    }
  }
  return m;
}

void BM_FrontiersDefaultClearance(benchmark::State& state) {
  const OccupancyMap map = partiallyExploredMaze(static_cast<double>(state.range(0)));
  const mbot::navigation::FrontierDetector detector(mbot::navigation::FrontierOptions{});
  size_t frontiers = 0;
  int reachable = 0;
  for (auto _ : state) {
    const auto result = detector.find(map, kRobotX, kRobotY);
    frontiers = result.frontiers.size();
    reachable = result.reachable_cells;
    benchmark::DoNotOptimize(result);
  }
  state.counters["frontiers"] = static_cast<double>(frontiers);
  state.counters["reachable_cells"] = reachable;
}
BENCHMARK(BM_FrontiersDefaultClearance)->Arg(3)->Arg(7)->Arg(12)->Unit(benchmark::kMillisecond);

void BM_FrontiersPredicate(benchmark::State& state) {
  const OccupancyMap map = partiallyExploredMaze(7.0);
  const mbot::navigation::FrontierDetector detector(mbot::navigation::FrontierOptions{});
  const auto navigable = [](int col, int row) { return (col % 40) > 3 && (row % 40) > 3; };
  for (auto _ : state) {
    benchmark::DoNotOptimize(detector.find(map, kRobotX, kRobotY, navigable));
  }
}
BENCHMARK(BM_FrontiersPredicate)->Unit(benchmark::kMillisecond);

void BM_FreePathDistances(benchmark::State& state) {
  const OccupancyMap map = partiallyExploredMaze(static_cast<double>(state.range(0)));
  const mbot::navigation::GridCell start{static_cast<int>(kRobotX / kRes),
                                         static_cast<int>(kRobotY / kRes)};
  for (auto _ : state) {
    benchmark::DoNotOptimize(mbot::navigation::freePathDistances(map, 0, start));
  }
}
BENCHMARK(BM_FreePathDistances)->Arg(3)->Arg(7)->Unit(benchmark::kMillisecond);

// Arg: 0 nearest centroid, 1 tour.
void BM_ChooseGoal(benchmark::State& state) {
  const OccupancyMap map = partiallyExploredMaze(7.0);
  mbot::navigation::ExplorerOptions o;
  o.order = state.range(0) == 1 ? mbot::navigation::FrontierOrder::kTour
                                : mbot::navigation::FrontierOrder::kNearestCentroid;
  o.tour_later_weight = 0.3;
  const mbot::navigation::PlanFunction plan = [](double, double) {
    return mbot::navigation::PlanCheck{true, 1.0, "", false};
  };
  size_t frontiers = 0;
  for (auto _ : state) {
    mbot::navigation::FrontierExplorer explorer(o);
    const auto step = explorer.update(map, mbot::geometry::Pose2D{kRobotX, kRobotY, 0.0},
                                      mbot::navigation::GoalFeedback::kNone, 0.0, plan);
    frontiers = step.frontiers.frontiers.size();
    benchmark::DoNotOptimize(step);
  }
  state.counters["frontiers"] = static_cast<double>(frontiers);
}
BENCHMARK(BM_ChooseGoal)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
