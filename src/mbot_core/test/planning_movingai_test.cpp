// Moving AI grid benchmark (Sturtevant 2012): in pure-grid mode every scenario of
// maze512-4-0 must be solved with the optimal length of its .scen file (relative 1e-5: the
// file prints ~6 significant digits). The data lives outside the repository in
// ../shared/datasets (see its README); the test skips when it is absent.
//
// The full file (9730 scenarios, most of them long maze paths) takes minutes, so by default
// every 37th scenario is solved (263, spread over all length buckets); set
// MBOT_MOVINGAI_ALL=1 to solve all of them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "mbot_core/mapping/occupancy_map.h"
#include "mbot_core/planning/astar_planner.h"
#include "mbot_core/planning/obstacle_distance_grid.h"

namespace mbot::planning {
namespace {

// .../src/mbot_core/test/this.cpp -> .../../shared/datasets/movingai (the project root's
// sibling `shared`).
std::string movingAiDir() {
  std::string path = __FILE__;
  for (int up = 0; up < 4; ++up) path = path.substr(0, path.find_last_of('/'));
  return path + "/../shared/datasets/movingai";
}

// Moving AI .map -> OccupancyMap at 1 m per cell: column x = col, line y = row (the vertical
// flip does not change path lengths, and the .scen coordinates map directly). '.', 'G', 'S'
// are free, everything else ('@', 'O', 'T', 'W') occupied.
bool loadMap(const std::string& file, mapping::OccupancyMap* map) {
  std::ifstream in(file);
  if (!in) return false;
  std::string word;
  int w = -1;
  int h = -1;
  while (in >> word && word != "map") {
    if (word == "height") in >> h;
    if (word == "width") in >> w;
    if (word == "type") in >> word;
  }
  if (w <= 0 || h <= 0) return false;
  map->width = w;
  map->height = h;
  map->resolution_m = 1.0;
  map->cells.assign(static_cast<size_t>(w) * h, mapping::kOccupiedCell);
  std::string line;
  std::getline(in, line);
  for (int y = 0; y < h; ++y) {
    if (!std::getline(in, line) || static_cast<int>(line.size()) < w) return false;
    for (int x = 0; x < w; ++x) {
      const char c = line[x];
      const bool free = c == '.' || c == 'G' || c == 'S';
      map->cells[static_cast<size_t>(y) * w + x] =
          free ? mapping::kFreeCell : mapping::kOccupiedCell;
    }
  }
  return true;
}

struct Scenario {
  Cell start;
  Cell goal;
  double optimal = 0.0;
};

std::vector<Scenario> loadScenarios(const std::string& file) {
  std::vector<Scenario> out;
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);  // "version 1"
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    int bucket = 0;
    std::string map_name;
    int mw = 0;
    int mh = 0;
    Scenario s;
    if (ss >> bucket >> map_name >> mw >> mh >> s.start.col >> s.start.row >> s.goal.col >>
        s.goal.row >> s.optimal) {
      out.push_back(s);
    }
  }
  return out;
}

TEST(PlanningMovingAi, Maze512_4_0AllScenariosOptimalInPureGridMode) {
  const std::string map_file = movingAiDir() + "/mazes/maze512-4-0.map";
  mapping::OccupancyMap map;
  if (!loadMap(map_file, &map)) {
    GTEST_SKIP() << "Moving AI dataset not found at " << map_file
                 << " (../shared/datasets is outside the repository)";
  }
  const std::vector<Scenario> scen = loadScenarios(map_file + ".scen");
  ASSERT_GT(scen.size(), 1000u) << map_file << ".scen";

  ObstacleDistanceOptions dopt;
  dopt.max_distance_m = 1.0;  // only "obstacle or not" matters in pure-grid mode
  const ObstacleDistanceGrid grid(map, dopt);
  AStarPlanner planner(AStarOptions::pureGrid());
  planner.setGrid(grid);

  const char* all = std::getenv("MBOT_MOVINGAI_ALL");
  const size_t stride = all != nullptr && std::string(all) == "1" ? 1 : 37;
  double max_rel_error = 0.0;
  int failures = 0;
  int solved = 0;
  for (size_t i = 0; i < scen.size(); i += stride) {
    const Scenario& s = scen[i];
    const PlanResult r = planner.plan(s.start, s.goal);
    if (!r.ok()) {
      ADD_FAILURE() << "scenario " << i << ": " << toString(r.status) << " " << r.message;
      if (++failures > 10) break;
      continue;
    }
    const double rel = std::abs(r.cost - s.optimal) / std::max(1.0, s.optimal);
    max_rel_error = std::max(max_rel_error, rel);
    ++solved;
    if (rel > 1e-5) {
      ADD_FAILURE() << "scenario " << i << ": cost " << r.cost << " != optimal " << s.optimal;
      if (++failures > 10) break;
    }
  }
  RecordProperty("scenarios_solved", solved);
  std::printf("maze512-4-0: %d of %zu scenarios solved optimally, max relative error %.3g\n",
              solved, scen.size(), max_rel_error);
  EXPECT_EQ(static_cast<size_t>(solved), (scen.size() + stride - 1) / stride);
  EXPECT_LE(max_rel_error, 1e-5);
}

}  // namespace
}  // namespace mbot::planning
