// A* plan time (default options: clearance 0.1 m, cost band 0.15 m) on generated 10 m x 10 m
// grids at 0.05 m (200 x 200 cells), corner to corner, and in pure-grid mode on the Moving AI
// maps (when $MBOT_DATASETS/movingai or ../shared/datasets/movingai is present): one query of
// maze512-4-0 at 10 %, 50 % and 99.9 % of its (length-sorted) file, and BM_MovingAiSet, every
// 20th scenario of a map per iteration. Counters: `expanded` (per query), `per_exp` (CPU time
// per expansion) and `per_query` (CPU time per query) so the numbers compare with other
// planners' per-expansion costs. Also the obstacle distance grid build.
//
//   planning_bench --benchmark_min_time=0.5
//   planning_bench --benchmark_filter=MovingAiSet
#include <benchmark/benchmark.h>

#include <algorithm>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "mbot_core/common/occupancy_map.h"
#include "mbot_core/planning/astar_planner.h"
#include "mbot_core/planning/movingai.h"
#include "mbot_core/planning/obstacle_distance_grid.h"
#include "mbot_core/planning/path_simplifier.h"

namespace {

using mbot::common::OccupancyMap;
using mbot::planning::AStarOptions;
using mbot::planning::AStarPlanner;
using mbot::planning::Cell;
using mbot::planning::ObstacleDistanceGrid;
using mbot::planning::PlanResult;

constexpr int kN = 200;  // 10 m at 0.05 m

OccupancyMap emptyGrid() {
  OccupancyMap m;
  m.width = m.height = kN;
  m.resolution_m = 0.05;
  m.cells.assign(kN * kN, mbot::common::kFreeCell);
  return m;
}

void set(OccupancyMap* m, int col, int row) {
  if (m->inBounds(col, row)) m->cells[row * m->width + col] = mbot::common::kOccupiedCell;
}

// 10 x 10 cm blocks on 6% of a 0.1 m lattice, none within 0.5 m of the start and goal corners.
OccupancyMap randomGrid() {
  OccupancyMap m = emptyGrid();
  std::mt19937 rng(3);
  std::bernoulli_distribution occ(0.06);
  for (int r = 0; r < kN; r += 2) {
    for (int c = 0; c < kN; c += 2) {
      const bool near_ends = (r < 10 && c < 10) || (r >= kN - 10 && c >= kN - 10);
      if (near_ends || !occ(rng)) continue;
      for (int dr = 0; dr < 2; ++dr) {
        for (int dc = 0; dc < 2; ++dc) set(&m, c + dc, r + dr);
      }
    }
  }
  return m;
}

// A serpentine: walls across the map every 1 m with a 0.4 m gap at alternating ends.
OccupancyMap narrowGrid() {
  OccupancyMap m = emptyGrid();
  for (int k = 1; k < 10; ++k) {
    const int row = k * 20;
    for (int c = 0; c < kN; ++c) {
      const bool gap = (k % 2 == 1) ? c >= kN - 8 : c < 8;
      if (!gap) set(&m, c, row);
    }
  }
  return m;
}

// A perfect maze of 20 x 20 cells of 0.5 m (one-cell walls), recursive backtracker.
OccupancyMap mazeGrid() {
  OccupancyMap m = emptyGrid();
  constexpr int kCells = 20;
  constexpr int kSize = kN / kCells;  // 10 grid cells
  for (int i = 0; i < kN; ++i) {
    for (int k = 0; k < kN; k += kSize) {
      set(&m, k, i);
      set(&m, i, k);
    }
    set(&m, kN - 1, i);
    set(&m, i, kN - 1);
  }
  std::mt19937 rng(1);
  std::vector<char> seen(kCells * kCells, 0);
  std::vector<std::pair<int, int>> stack{{0, 0}};
  seen[0] = 1;
  while (!stack.empty()) {
    const auto [cx, cy] = stack.back();
    std::vector<std::pair<int, int>> next;
    const int d[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    for (const auto& v : d) {
      const int nx = cx + v[0];
      const int ny = cy + v[1];
      if (nx >= 0 && ny >= 0 && nx < kCells && ny < kCells && !seen[ny * kCells + nx]) {
        next.push_back({nx, ny});
      }
    }
    if (next.empty()) {
      stack.pop_back();
      continue;
    }
    const auto [nx, ny] = next[std::uniform_int_distribution<int>(0, next.size() - 1)(rng)];
    seen[ny * kCells + nx] = 1;
    // Knock down the wall between (cx, cy) and (nx, ny).
    if (nx != cx) {
      const int wall_col = std::max(cx, nx) * kSize;
      for (int r = cy * kSize + 1; r < (cy + 1) * kSize; ++r) {
        m.cells[r * kN + wall_col] = mbot::common::kFreeCell;
      }
    } else {
      const int wall_row = std::max(cy, ny) * kSize;
      for (int c = cx * kSize + 1; c < (cx + 1) * kSize; ++c) {
        m.cells[wall_row * kN + c] = mbot::common::kFreeCell;
      }
    }
    stack.push_back({nx, ny});
  }
  return m;
}

OccupancyMap makeGrid(int which) {
  switch (which) {
    case 0:
      return emptyGrid();
    case 1:
      return randomGrid();
    case 2:
      return narrowGrid();
    default:
      return mazeGrid();
  }
}
const char* kNames[] = {"empty", "random", "narrow", "maze"};

void BM_PlanGrid(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const OccupancyMap m = makeGrid(which);
  const ObstacleDistanceGrid grid(m, mbot::planning::ObstacleDistanceOptions());
  AStarPlanner planner{AStarOptions()};
  planner.setGrid(grid);
  const Cell start{5, 5};
  const Cell goal{kN - 6, kN - 6};
  PlanResult r = planner.plan(start, goal);
  if (!r.ok()) {
    state.SkipWithError(r.message.c_str());
    return;
  }
  for (auto _ : state) {
    r = planner.plan(start, goal);
    benchmark::DoNotOptimize(r.cells.data());
  }
  state.SetLabel(kNames[which]);
  state.counters["expanded"] = r.nodes_expanded;
  state.counters["per_exp"] =
      benchmark::Counter(r.nodes_expanded, benchmark::Counter::kIsIterationInvariantRate |
                                               benchmark::Counter::kInvert);
  state.counters["path_m"] = r.length_m;
  mbot::planning::PathSimplifierOptions so;
  state.counters["waypoints"] = mbot::planning::simplifyPath(r.cells, grid, so).size();
}
BENCHMARK(BM_PlanGrid)->DenseRange(0, 3)->Unit(benchmark::kMicrosecond);

// setGrid() (the per-cell move and pruning tables) with the default options on the maze.
void BM_SetGrid(benchmark::State& state) {
  const ObstacleDistanceGrid grid(mazeGrid(), mbot::planning::ObstacleDistanceOptions());
  AStarPlanner planner{AStarOptions()};
  for (auto _ : state) {
    planner.setGrid(grid);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_SetGrid)->Unit(benchmark::kMicrosecond);

void BM_DistanceGrid(benchmark::State& state) {
  const OccupancyMap m = mazeGrid();
  ObstacleDistanceGrid grid;
  for (auto _ : state) {
    grid.setMap(m);
    benchmark::DoNotOptimize(grid.distancesM().data());
  }
}
BENCHMARK(BM_DistanceGrid)->Unit(benchmark::kMicrosecond);

// Moving AI map `rel` (e.g. "mazes/maze512-4-0.map") from $MBOT_DATASETS/movingai, else
// ../shared/datasets/movingai beside the project root.
bool loadMovingAi(const std::string& rel, OccupancyMap* map,
                  std::vector<std::pair<Cell, Cell>>* scen, std::string* error) {
  std::string path = __FILE__;
  for (int up = 0; up < 4; ++up) path = path.substr(0, path.find_last_of('/'));
  const std::string file = mbot::planning::movingAiDatasetDir(path) + "/" + rel;
  std::vector<mbot::planning::MovingAiScenario> all;
  if (!mbot::planning::loadMovingAiMap(file, map, error) ||
      !mbot::planning::loadMovingAiScenarios(file + ".scen", &all, error)) {
    return false;
  }
  for (const auto& s : all) {
    if (!mbot::planning::isUnreachableScenario(s)) scen->push_back({s.start, s.goal});
  }
  if (scen->empty()) *error = file + ".scen: no scenarios";
  return !scen->empty();
}

void BM_MovingAiMaze(benchmark::State& state) {
  OccupancyMap m;
  std::vector<std::pair<Cell, Cell>> scen;
  std::string error;
  if (!loadMovingAi("mazes/maze512-4-0.map", &m, &scen, &error)) {
    state.SkipWithError(error.c_str());
    return;
  }
  mbot::planning::ObstacleDistanceOptions dopt;
  dopt.max_distance_m = 1.0;
  const ObstacleDistanceGrid grid(m, dopt);
  AStarPlanner planner(AStarOptions::pureGrid());
  planner.setGrid(grid);
  // range(0) = fraction of the file in per mille (scenarios are sorted by length).
  const size_t i = std::min(scen.size() - 1, scen.size() * state.range(0) / 1000);
  PlanResult r;
  for (auto _ : state) {
    r = planner.plan(scen[i].first, scen[i].second);
    benchmark::DoNotOptimize(r.cells.data());
  }
  state.counters["scenario"] = i;
  state.counters["expanded"] = r.nodes_expanded;
  state.counters["cost"] = r.cost;
  state.counters["per_exp"] =
      benchmark::Counter(r.nodes_expanded, benchmark::Counter::kIsIterationInvariantRate |
                                               benchmark::Counter::kInvert);
}
BENCHMARK(BM_MovingAiMaze)->Arg(100)->Arg(500)->Arg(999)->Unit(benchmark::kMillisecond);

const char* kMovingAiMaps[] = {"mazes/maze512-1-0.map",     "mazes/maze512-4-0.map",
                               "mazes/maze512-32-0.map",    "random/random512-10-0.map",
                               "random/random512-25-0.map", "random/random512-40-0.map",
                               "rooms/8room_000.map",       "rooms/16room_000.map",
                               "rooms/32room_000.map",      "rooms/64room_000.map"};

// Every 20th scenario of one Moving AI map per iteration (pure-grid mode).
void BM_MovingAiSet(benchmark::State& state) {
  const char* rel = kMovingAiMaps[state.range(0)];
  OccupancyMap m;
  std::vector<std::pair<Cell, Cell>> all;
  std::string error;
  if (!loadMovingAi(rel, &m, &all, &error)) {
    state.SkipWithError(error.c_str());
    return;
  }
  std::vector<std::pair<Cell, Cell>> scen;
  for (size_t i = 0; i < all.size(); i += 20) scen.push_back(all[i]);
  mbot::planning::ObstacleDistanceOptions dopt;
  dopt.max_distance_m = 1.0;
  const ObstacleDistanceGrid grid(m, dopt);
  AStarPlanner planner(AStarOptions::pureGrid());
  planner.setGrid(grid);
  double expanded = 0.0;
  for (const auto& q : scen) expanded += planner.plan(q.first, q.second).nodes_expanded;
  for (auto _ : state) {
    for (const auto& q : scen) {
      PlanResult r = planner.plan(q.first, q.second);
      benchmark::DoNotOptimize(r.cells.data());
    }
  }
  state.SetLabel(rel);
  state.counters["queries"] = scen.size();
  state.counters["per_exp"] = benchmark::Counter(
      expanded, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["per_query"] = benchmark::Counter(
      static_cast<double>(scen.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_MovingAiSet)->DenseRange(0, 9)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
