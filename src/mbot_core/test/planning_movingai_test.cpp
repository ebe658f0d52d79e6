// Moving AI grid benchmark (Sturtevant 2012): in pure-grid mode each scenario must be solved
// with the optimal length of its .scen file (relative 1e-5: the files print ~6 significant
// digits). The data lives outside the repository in ../shared/datasets (see its README); the
// tests skip when it is absent.
//
// Which scenarios: all 9730 of maze512-4-0 took minutes in a RelWithDebInfo build on the
// project's 2-core machine before the planner rework (this test with MBOT_MOVINGAI_ALL=1: 296 s
// wall, 220 s CPU; movingai_runner: 196-217 s of plan() time; after it 36 s of plan() time,
// the figures below shrank 4-7x likewise), still over half a minute. So:
//   - Random512_10_0: ALL 1670 scenarios of random/random512-10-0, the map among the 10 whose
//     full set is fastest (movingai_runner, two runs: 5.4-5.9 s of plan() time; the next
//     are random512-25-0 12 s, 16room_000 18-22 s, random512-40-0 and 8room_000 ~24 s; the
//     mazes 100-225 s each);
//   - Maze512_4_0: every 37th scenario of maze512-4-0 (263, spread over all length buckets);
//     MBOT_MOVINGAI_ALL=1 solves all of them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "mbot_core/common/occupancy_map.h"
#include "mbot_core/planning/astar_planner.h"
#include "mbot_core/planning/movingai.h"
#include "mbot_core/planning/obstacle_distance_grid.h"

namespace mbot::planning {
namespace {

// $MBOT_DATASETS/movingai, else .../src/mbot_core/test/this.cpp -> .../../shared/datasets/movingai
// (the project root's sibling `shared`).
std::string movingAiDir() {
  std::string path = __FILE__;
  for (int up = 0; up < 4; ++up) path = path.substr(0, path.find_last_of('/'));
  return movingAiDatasetDir(path);
}

// Solves scenarios 0, stride, 2 stride, ... of `map_rel` (relative to movingAiDir()) and
// expects each optimal. Skips the calling test when the map file is absent.
void expectOptimal(const std::string& map_rel, size_t stride) {
  const std::string map_file = movingAiDir() + "/" + map_rel;
  common::OccupancyMap map;
  std::string error;
  if (!loadMovingAiMap(map_file, &map, &error)) {
    GTEST_SKIP() << "Moving AI dataset not found (" << error
                 << "; ../shared/datasets is outside the repository)";
  }
  std::vector<MovingAiScenario> scen;
  ASSERT_TRUE(loadMovingAiScenarios(map_file + ".scen", &scen, &error)) << error;
  ASSERT_GT(scen.size(), 1000u) << map_file << ".scen";
  ASSERT_EQ(checkScenariosFitMap(scen, map), "") << map_file << ".scen";

  ObstacleDistanceOptions dopt;
  dopt.max_distance_m = 1.0;  // only "obstacle or not" matters in pure-grid mode
  const ObstacleDistanceGrid grid(map, dopt);
  AStarPlanner planner(AStarOptions::pureGrid());
  planner.setGrid(grid);

  double max_rel_error = 0.0;
  int failures = 0;
  int solved = 0;
  for (size_t i = 0; i < scen.size(); i += stride) {
    const MovingAiScenario& s = scen[i];
    const PlanResult r = planner.plan(s.start, s.goal);
    if (isUnreachableScenario(s)) {  // none in these two files; the dao set has 173
      const std::string problem = checkMovingAiResult(s, r);
      if (!problem.empty()) {
        ADD_FAILURE() << map_rel << " scenario " << i << ": " << problem;
        if (++failures > 10) break;
      } else {
        ++solved;
      }
      continue;
    }
    if (!r.ok()) {
      ADD_FAILURE() << map_rel << " scenario " << i << ": " << toString(r.status) << " "
                    << r.message;
      if (++failures > 10) break;
      continue;
    }
    const double rel = std::abs(r.cost - s.optimal_length) / std::max(1.0, s.optimal_length);
    max_rel_error = std::max(max_rel_error, rel);
    ++solved;
    if (rel > 1e-5) {
      ADD_FAILURE() << map_rel << " scenario " << i << ": cost " << r.cost << " != optimal "
                    << s.optimal_length;
      if (++failures > 10) break;
    }
  }
  ::testing::Test::RecordProperty("scenarios_solved", solved);
  std::printf("%s: %d of %zu scenarios solved optimally, max relative error %.3g\n",
              map_rel.c_str(), solved, scen.size(), max_rel_error);
  EXPECT_EQ(static_cast<size_t>(solved), (scen.size() + stride - 1) / stride);
  EXPECT_LE(max_rel_error, 1e-5);
}

TEST(PlanningMovingAi, Random512_10_0AllScenariosOptimalInPureGridMode) {
  expectOptimal("random/random512-10-0.map", 1);
}

TEST(PlanningMovingAi, Maze512_4_0EveryThirtySeventhScenarioOptimalInPureGridMode) {
  const char* all = std::getenv("MBOT_MOVINGAI_ALL");
  expectOptimal("mazes/maze512-4-0.map", all != nullptr && std::string(all) == "1" ? 1 : 37);
}

}  // namespace
}  // namespace mbot::planning
