// Moving AI .map / .scen loading on hand-written text and temporary files.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "mbot_core/planning/astar_planner.h"
#include "mbot_core/planning/movingai.h"
#include "mbot_core/planning/obstacle_distance_grid.h"

namespace mbot::planning {
namespace {

namespace fs = std::filesystem;
using common::kFreeCell;
using common::kOccupiedCell;
using common::OccupancyMap;

// 4 x 3: row 0 ".@G.", row 1 "S..T", row 2 "O.W.".
const char kMap[] =
    "type octile\n"
    "height 3\n"
    "width 4\n"
    "map\n"
    ".@G.\n"
    "S..T\n"
    "O.W.\n";

const char kScen[] =
    "version 1\n"
    "0\tmaps/tiny.map\t4\t3\t0\t0\t3\t0\t3\n"
    "1\tmaps/tiny.map\t4\t3\t0\t1\t3\t2\t3.41421\n";

std::string parseMapError(const std::string& text) {
  OccupancyMap map;
  std::string error;
  EXPECT_FALSE(parseMovingAiMap(text, "bad.map", &map, &error)) << text;
  EXPECT_EQ(map.width, 0) << "output must stay untouched";
  return error;
}

std::string parseScenError(const std::string& text) {
  std::vector<MovingAiScenario> scen;
  std::string error;
  EXPECT_FALSE(parseMovingAiScenarios(text, "bad.scen", &scen, &error)) << text;
  EXPECT_TRUE(scen.empty()) << "output must stay untouched";
  return error;
}

TEST(PlanningMovingAiIo, MapCellsColumnIsXRowIsY) {
  OccupancyMap map;
  std::string error;
  ASSERT_TRUE(parseMovingAiMap(kMap, "tiny.map", &map, &error)) << error;
  EXPECT_EQ(map.width, 4);
  EXPECT_EQ(map.height, 3);
  EXPECT_DOUBLE_EQ(map.resolution_m, 1.0);
  EXPECT_DOUBLE_EQ(map.origin_x_m, 0.0);
  EXPECT_DOUBLE_EQ(map.origin_y_m, 0.0);
  EXPECT_DOUBLE_EQ(map.origin_yaw_rad, 0.0);
  const char* rows[] = {".@G.", "S..T", "O.W."};
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 4; ++x) {
      const char c = rows[y][x];
      const bool free = c == '.' || c == 'G' || c == 'S';
      EXPECT_EQ(map.at(x, y), free ? kFreeCell : kOccupiedCell) << "x " << x << " y " << y;
    }
  }
}

TEST(PlanningMovingAiIo, MapHeaderInAnyOrderCrlfAndTrailingBlankLines) {
  OccupancyMap map;
  std::string error;
  ASSERT_TRUE(
      parseMovingAiMap("width 2\r\nheight 1\r\nmap\r\n.@\r\n\r\n\n", "crlf.map", &map, &error))
      << error;
  EXPECT_EQ(map.width, 2);
  EXPECT_EQ(map.height, 1);
  EXPECT_EQ(map.at(0, 0), kFreeCell);
  EXPECT_EQ(map.at(1, 0), kOccupiedCell);
  // No final newline, no type line.
  ASSERT_TRUE(parseMovingAiMap("height 1\nwidth 1\nmap\nT", "t.map", &map, &error)) << error;
  EXPECT_EQ(map.at(0, 0), kOccupiedCell);
}

TEST(PlanningMovingAiIo, MalformedMapsNameTheFileAndLine) {
  struct Case {
    std::string text;
    std::string expected;  // substring of the error
  };
  const std::vector<Case> cases = {
      {"", "bad.map: no `map` line"},
      {"type octile\nheight 3\nwidth 4\n", "bad.map: no `map` line"},
      {"type octile\nwidth 4\nmap\n....\n", "bad.map: header has no `height`"},
      {"type octile\nheight 1\nmap\n....\n", "bad.map: header has no `width`"},
      {"type octile\nheight 0\nwidth 4\nmap\n", "bad.map:2: `height` must be an integer"},
      {"type octile\nheight 3\nwidth four\nmap\n", "bad.map:3: `width` must be an integer"},
      {"type octile\nheight 1\nheight 1\nwidth 1\nmap\n.\n", "bad.map:3: duplicate `height`"},
      {"type hex\nheight 1\nwidth 1\nmap\n.\n", "bad.map:1: map type `hex`"},
      {"type octile\ndepth 1\nheight 1\nwidth 1\nmap\n.\n", "bad.map:2: unknown header key"},
      {"type octile height 1\nwidth 1\nmap\n.\n", "bad.map:1: expected `type octile`"},
      {"height 2\nwidth 4\nmap\n....\n", "bad.map: 1 map rows, header says 2"},
      {"height 2\nwidth 4\nmap\n....\n...\n", "bad.map:5: row 1 has 3 characters, width is 4"},
      {"height 2\nwidth 4\nmap\n....\n.....\n", "bad.map:5: row 1 has 5 characters"},
      {"height 1\nwidth 4\nmap\n..x.\n", "bad.map:4: column 2: unknown terrain character `x`"},
      {"height 1\nwidth 4\nmap\n....\n....\n", "bad.map:5: text after the 1 map rows"},
      {"height 70000\nwidth 1\nmap\n", "bad.map:1: `height` must be an integer in 1..65536"},
      {"height 60000\nwidth 60000\nmap\n", "bad.map: map of 60000 x 60000 cells is too large"},
  };
  for (const Case& c : cases) {
    const std::string error = parseMapError(c.text);
    EXPECT_NE(error.find(c.expected), std::string::npos)
        << "text:\n"
        << c.text << "\nerror: " << error << "\nexpected: " << c.expected;
  }
}

TEST(PlanningMovingAiIo, Scenarios) {
  std::vector<MovingAiScenario> scen;
  std::string error;
  ASSERT_TRUE(parseMovingAiScenarios(kScen, "tiny.scen", &scen, &error)) << error;
  ASSERT_EQ(scen.size(), 2u);
  EXPECT_EQ(scen[0].bucket, 0);
  EXPECT_EQ(scen[0].map_name, "maps/tiny.map");
  EXPECT_EQ(scen[0].map_width, 4);
  EXPECT_EQ(scen[0].map_height, 3);
  EXPECT_EQ(scen[0].start, (Cell{0, 0}));
  EXPECT_EQ(scen[0].goal, (Cell{3, 0}));
  EXPECT_DOUBLE_EQ(scen[0].optimal_length, 3.0);
  EXPECT_EQ(scen[1].bucket, 1);
  EXPECT_EQ(scen[1].start, (Cell{0, 1}));
  EXPECT_EQ(scen[1].goal, (Cell{3, 2}));
  EXPECT_DOUBLE_EQ(scen[1].optimal_length, 3.41421);

  OccupancyMap map;
  ASSERT_TRUE(parseMovingAiMap(kMap, "tiny.map", &map, &error)) << error;
  EXPECT_EQ(checkScenariosFitMap(scen, map), "");
  map.width = 5;
  EXPECT_EQ(checkScenariosFitMap(scen, map), "scenario 0 is for a 4 x 3 map, the map is 5 x 3");
}

// The Moving AI sets write an unreachable pair as optimal length 0 with start != goal (173 in
// the dao set): the right answer is kUnreachable, and any path (or any other status) is wrong.
TEST(PlanningMovingAiIo, ZeroLengthScenarioWithDistinctEndsExpectsUnreachable) {
  // 5 x 1: ". . @ . ." : cells 0-1 and 3-4 are separate components.
  const char map_text[] = "type octile\nheight 1\nwidth 5\nmap\n..@..\n";
  const char scen_text[] =
      "version 1\n"
      "0\tt.map\t5\t1\t0\t0\t4\t0\t0\n"   // unreachable pair, length 0
      "0\tt.map\t5\t1\t1\t0\t1\t0\t0\n"   // start == goal, length 0: a real 0
      "0\tt.map\t5\t1\t3\t0\t4\t0\t1\n";  // ordinary, length 1
  OccupancyMap map;
  std::vector<MovingAiScenario> scen;
  std::string error;
  ASSERT_TRUE(parseMovingAiMap(map_text, "t.map", &map, &error)) << error;
  ASSERT_TRUE(parseMovingAiScenarios(scen_text, "t.scen", &scen, &error)) << error;
  ASSERT_EQ(scen.size(), 3u);
  EXPECT_TRUE(isUnreachableScenario(scen[0]));
  EXPECT_FALSE(isUnreachableScenario(scen[1]));
  EXPECT_FALSE(isUnreachableScenario(scen[2]));

  ObstacleDistanceOptions dopt;
  dopt.max_distance_m = 1.0;
  const ObstacleDistanceGrid grid(map, dopt);
  AStarPlanner planner(AStarOptions::pureGrid());
  planner.setGrid(grid);
  const PlanResult r0 = planner.plan(scen[0].start, scen[0].goal);
  EXPECT_EQ(r0.status, PlanStatus::kUnreachable);
  EXPECT_EQ(checkMovingAiResult(scen[0], r0), "");
  const PlanResult r1 = planner.plan(scen[1].start, scen[1].goal);
  EXPECT_EQ(checkMovingAiResult(scen[1], r1), "");
  const PlanResult r2 = planner.plan(scen[2].start, scen[2].goal);
  EXPECT_EQ(checkMovingAiResult(scen[2], r2), "");

  // Wrong answers are reported: a path for the unreachable pair, "unreachable" for the others,
  // a cost off the optimal length.
  EXPECT_NE(checkMovingAiResult(scen[0], r2).find("expected unreachable"), std::string::npos);
  PlanResult timed_out = r0;
  timed_out.status = PlanStatus::kTimedOut;
  EXPECT_NE(checkMovingAiResult(scen[0], timed_out).find("timed_out"), std::string::npos);
  EXPECT_NE(checkMovingAiResult(scen[1], r0).find("unreachable"), std::string::npos);
  EXPECT_NE(checkMovingAiResult(scen[2], r0).find("unreachable"), std::string::npos);
  PlanResult longer = r2;
  longer.cost = 1.0 + 2e-5;
  EXPECT_NE(checkMovingAiResult(scen[2], longer).find("optimal 1.000000"), std::string::npos);
  longer.cost = 1.0 + 0.5e-5;
  EXPECT_EQ(checkMovingAiResult(scen[2], longer), "");
}

TEST(PlanningMovingAiIo, ScenariosWithoutVersionSpaceSeparatedAndBlankLines) {
  std::vector<MovingAiScenario> scen;
  std::string error;
  ASSERT_TRUE(
      parseMovingAiScenarios("\n2 a.map 4 3 1 1 2 2 1.41421\r\n\n", "old.scen", &scen, &error))
      << error;
  ASSERT_EQ(scen.size(), 1u);
  EXPECT_EQ(scen[0].bucket, 2);
  EXPECT_EQ(scen[0].map_name, "a.map");
  EXPECT_EQ(scen[0].goal, (Cell{2, 2}));
  // A map name with a space in a tab-separated line.
  ASSERT_TRUE(parseMovingAiScenarios("version 1.0\n0\tmy map.map\t4\t3\t0\t0\t1\t0\t1\n",
                                     "space.scen", &scen, &error))
      << error;
  ASSERT_EQ(scen.size(), 1u);
  EXPECT_EQ(scen[0].map_name, "my map.map");
  // Only a version line: no scenarios, not an error.
  ASSERT_TRUE(parseMovingAiScenarios("version 1\n", "empty.scen", &scen, &error)) << error;
  EXPECT_TRUE(scen.empty());
}

TEST(PlanningMovingAiIo, MalformedScenariosNameTheFileAndLine) {
  struct Case {
    std::string text;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {"version\n", "bad.scen:1: expected `version V`"},
      {"version one\n", "bad.scen:1: expected `version V`"},
      {"version 1\n0\tm\t4\t3\t0\t0\t3\t0\n", "bad.scen:2: expected 9 fields"},
      {"version 1\n0\tm\t4\t3\t0\t0\t3\t0\t3\t\n", "bad.scen:2: expected 9 fields"},
      {"version 1\n\n0 m 4 3 0 0 3 0 3 9\n", "bad.scen:3: expected 9 fields"},
      {"version 1\nx\tm\t4\t3\t0\t0\t3\t0\t3\n", "bad.scen:2: bucket must be an integer, got `x`"},
      {"version 1\n0\tm\t4\t3\t0\t0.5\t3\t0\t3\n", "bad.scen:2: startY must be an integer"},
      {"version 1\n0\tm\t4\t3\t0\t0\t3\t0\tlong\n", "bad.scen:2: optimalLength must be"},
      {"version 1\n0\tm\t4\t3\t0\t0\t3\t0\t-1\n", "bad.scen:2: optimalLength must be"},
      {"version 1\n0\tm\t4\t3\t0\t0\t3\t0\tnan\n", "bad.scen:2: optimalLength must be"},
      {"version 1\n0\tm\t0\t3\t0\t0\t3\t0\t3\n", "bad.scen:2: map size 0 x 3 must be positive"},
      {"version 1\n0\tm\t4\t3\t4\t0\t3\t0\t3\n", "bad.scen:2: start is outside the 4 x 3 map"},
      {"version 1\n0\tm\t4\t3\t0\t0\t3\t-1\t3\n", "bad.scen:2: goal is outside the 4 x 3 map"},
      {"version 1\n0\tm\t4\t3\t0\t0\t3\t0\t3\n1\tm\t4\t3\t0\t0\t3\t3\t3\n",
       "bad.scen:3: goal is outside"},
  };
  for (const Case& c : cases) {
    const std::string error = parseScenError(c.text);
    EXPECT_NE(error.find(c.expected), std::string::npos)
        << "text:\n"
        << c.text << "\nerror: " << error << "\nexpected: " << c.expected;
  }
}

// A fresh temporary folder per test, removed afterwards.
class PlanningMovingAiFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "mbot_movingai_io_XXXXXX").string();
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string write(const std::string& name, const std::string& data) const {
    const std::string path = (dir_ / name).string();
    std::ofstream out(path, std::ios::binary);
    out << data;
    return path;
  }
  fs::path dir_;
};

TEST_F(PlanningMovingAiFiles, LoadsFilesAndReportsTheirPaths) {
  const std::string map_path = write("tiny.map", kMap);
  const std::string scen_path = write("tiny.map.scen", kScen);
  OccupancyMap map;
  std::vector<MovingAiScenario> scen;
  std::string error;
  ASSERT_TRUE(loadMovingAiMap(map_path, &map, &error)) << error;
  ASSERT_TRUE(loadMovingAiScenarios(scen_path, &scen, &error)) << error;
  EXPECT_EQ(map.width, 4);
  EXPECT_EQ(scen.size(), 2u);

  const std::string bad_map = write("bad.map", "height 1\nwidth 2\nmap\n.\n");
  EXPECT_FALSE(loadMovingAiMap(bad_map, &map, &error));
  EXPECT_EQ(error, bad_map + ":4: row 0 has 1 characters, width is 2");
  EXPECT_EQ(map.width, 4) << "output must stay untouched";

  const std::string bad_scen = write("bad.scen", "version 1\n0\tm\t4\t3\t0\t0\t3\t0\n");
  EXPECT_FALSE(loadMovingAiScenarios(bad_scen, &scen, &error));
  EXPECT_EQ(error.rfind(bad_scen + ":2: expected 9 fields", 0), 0u) << error;
  EXPECT_EQ(scen.size(), 2u) << "output must stay untouched";

  const std::string missing = (dir_ / "missing.map").string();
  EXPECT_FALSE(loadMovingAiMap(missing, &map, &error));
  EXPECT_EQ(error.rfind(missing + ": cannot open", 0), 0u) << error;
  EXPECT_FALSE(loadMovingAiScenarios(missing + ".scen", &scen, &error));
  EXPECT_EQ(error.rfind(missing + ".scen: cannot open", 0), 0u) << error;
}

}  // namespace
}  // namespace mbot::planning
