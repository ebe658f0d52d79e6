// Moving AI grid pathfinding benchmark files (Sturtevant 2012, "Benchmarks for Grid-Based
// Pathfinding"; formats at movingai.com/benchmarks/formats.html).
//
// .map: a header of `key value` lines, `type octile`, `height H`, `width W` (any order, each at
// most once; height and width required, type must be octile when present), then the line
// `map`, then exactly H rows of exactly W characters (a trailing '\r' is ignored; blank lines
// after the last row are allowed). Passable: '.' 'G' 'S'; blocked: '@' 'O' 'T' 'W'; any other
// character is an error.
// -> OccupancyMap with 1 m cells at the origin (yaw 0): file column x = col, file row y = row,
// kFreeCell / kOccupiedCell. The file's first row becomes row 0, i.e. the map is flipped
// vertically against the picture; that changes no path length, and the .scen coordinates
// (x = column, y = row, 0-based) index the map directly.
//
// .scen: an optional first line `version V` (V a number), then one scenario per line:
// `bucket map mapW mapH startX startY goalX goalY optimalLength` (tab-separated in the files;
// any whitespace is accepted when the line has no tab, otherwise fields are split on tabs so a
// map name may hold spaces). Blank lines are skipped. Start and goal must lie inside mapW x
// mapH, the length must be finite and >= 0.
//
// Errors are return values: false with *error = "<file>:<line>: <problem>" (or "<file>: ..."
// for problems without a line), *out is then left untouched.
#pragma once

#include <string>
#include <vector>

#include "mbot_core/common/occupancy_map.h"
#include "mbot_core/planning/astar_planner.h"

namespace mbot::planning {

struct MovingAiScenario {
  int bucket = 0;
  std::string map_name;  // as written in the file (usually the .map's file name)
  int map_width = 0;     // the map size the scenario was made for (cells)
  int map_height = 0;
  Cell start;  // col = x, row = y
  Cell goal;
  double optimal_length = 0.0;  // octile length (straight 1, diagonal sqrt 2), in cells
};

// `source` names the text in error messages (a file path, or e.g. "<string>").
bool parseMovingAiMap(const std::string& text, const std::string& source, common::OccupancyMap* out,
                      std::string* error);
bool loadMovingAiMap(const std::string& path, common::OccupancyMap* out, std::string* error);

bool parseMovingAiScenarios(const std::string& text, const std::string& source,
                            std::vector<MovingAiScenario>* out, std::string* error);
bool loadMovingAiScenarios(const std::string& path, std::vector<MovingAiScenario>* out,
                           std::string* error);

// Empty when every scenario was made for a map of `map`'s size, else a message naming the
// first one that was not (its index in `scenarios`, 0-based).
std::string checkScenariosFitMap(const std::vector<MovingAiScenario>& scenarios,
                                 const common::OccupancyMap& map);

// A scenario whose optimal length is 0 although start != goal: the files' way of writing an
// unreachable pair (the dao set has 173 of them). Such a scenario is answered correctly by
// PlanStatus::kUnreachable, not by a path.
bool isUnreachableScenario(const MovingAiScenario& scenario);

// Empty when `result` answers `scenario` correctly, else why (status, cost, expected): an
// unreachable scenario (above) must give kUnreachable; any other must give kOk with a cost
// within relative_tolerance * max(1, optimal_length) of the optimal length (1e-5: the files
// print ~6 significant digits).
std::string checkMovingAiResult(const MovingAiScenario& scenario, const PlanResult& result,
                                double relative_tolerance = 1e-5);

// The Moving AI folder: $MBOT_DATASETS/movingai when MBOT_DATASETS is set, else
// <repository>/../shared/datasets/movingai, with `repository_root` the repository's root.
std::string movingAiDatasetDir(const std::string& repository_root);

}  // namespace mbot::planning
