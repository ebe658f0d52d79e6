#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <queue>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "mbot_core/common/occupancy_map.h"
#include "mbot_core/planning/astar_planner.h"
#include "mbot_core/planning/obstacle_distance_grid.h"
#include "mbot_core/planning/path_simplifier.h"

namespace mbot::planning {
namespace {

using common::OccupancyMap;

constexpr double kSqrt2 = 1.4142135623730951;

// A map drawn as a picture: the first string is the TOP row (row height - 1). '#' occupied,
// '.' free, '?' unknown, digits 1..9 are cell values 10..90.
OccupancyMap drawMap(const std::vector<std::string>& rows, double resolution_m = 1.0) {
  OccupancyMap m;
  m.height = static_cast<int>(rows.size());
  m.width = static_cast<int>(rows.front().size());
  m.resolution_m = resolution_m;
  m.cells.assign(static_cast<size_t>(m.width) * m.height, common::kFreeCell);
  for (int line = 0; line < m.height; ++line) {
    const int row = m.height - 1 - line;
    for (int col = 0; col < m.width; ++col) {
      const char ch = rows[line][col];
      int8_t v = common::kFreeCell;
      if (ch == '#') v = common::kOccupiedCell;
      if (ch == '?') v = common::kUnknownCell;
      if (ch >= '1' && ch <= '9') v = static_cast<int8_t>((ch - '0') * 10);
      m.cells[static_cast<size_t>(row) * m.width + col] = v;
    }
  }
  return m;
}

OccupancyMap randomMap(std::mt19937* rng, int w, int h, double density, double res) {
  OccupancyMap m;
  m.width = w;
  m.height = h;
  m.resolution_m = res;
  m.cells.assign(static_cast<size_t>(w) * h, common::kFreeCell);
  std::bernoulli_distribution occ(density);
  for (auto& c : m.cells) c = occ(*rng) ? common::kOccupiedCell : common::kFreeCell;
  return m;
}

ObstacleDistanceGrid grid(const OccupancyMap& m, double max_distance_m = 2.0) {
  ObstacleDistanceOptions o;
  o.max_distance_m = max_distance_m;
  return ObstacleDistanceGrid(m, o);
}

// ---------------------------------------------------------------- obstacle distance grid

TEST(PlanningDistanceGrid, HandCheckedTableAroundOneObstacle) {
  const OccupancyMap m = drawMap({
      ".....",
      ".....",
      "..#..",
      ".....",
  });
  const ObstacleDistanceGrid g = grid(m, 10.0);
  // Squared distances in cells, drawn like the map (top row first).
  const int expected_sq[4][5] = {
      {8, 5, 4, 5, 8},
      {5, 2, 1, 2, 5},
      {4, 1, 0, 1, 4},
      {5, 2, 1, 2, 5},
  };
  for (int line = 0; line < 4; ++line) {
    for (int col = 0; col < 5; ++col) {
      const int row = 3 - line;
      EXPECT_NEAR(g.distanceM(col, row), std::sqrt(expected_sq[line][col]), 1e-6)
          << "col " << col << " row " << row;
    }
  }
  EXPECT_TRUE(g.isObstacle(2, 1));
  EXPECT_FALSE(g.isObstacle(0, 0));
  EXPECT_TRUE(g.isObstacle(-1, 0));  // off the map
  EXPECT_EQ(g.distanceM(5, 0), 0.0f);
}

TEST(PlanningDistanceGrid, NearestOfSeveralObstaclesScaledByResolution) {
  const OccupancyMap m = drawMap(
      {
          "#......",
          ".......",
          "......#",
      },
      0.05);
  const ObstacleDistanceGrid g = grid(m);
  // Obstacles at (0, 2) and (6, 0).
  EXPECT_NEAR(g.distanceM(0, 0), 0.10, 1e-6);                    // 2 cells below (0, 2)
  EXPECT_NEAR(g.distanceM(3, 1), 0.05 * std::sqrt(10.0), 1e-6);  // both at sqrt(9 + 1)
  EXPECT_NEAR(g.distanceM(5, 2), 0.05 * std::sqrt(5.0), 1e-6);   // to (6, 0)
  EXPECT_NEAR(g.distanceM(2, 2), 0.10, 1e-6);
}

TEST(PlanningDistanceGrid, UnknownCellsAreConfigurable) {
  const OccupancyMap m = drawMap({
      "?....",
      ".....",
      "....#",
  });
  ObstacleDistanceOptions o;
  o.max_distance_m = 100.0;
  o.unknown_is_obstacle = true;
  const ObstacleDistanceGrid as_obstacle(m, o);
  EXPECT_EQ(as_obstacle.distanceM(0, 2), 0.0f);
  EXPECT_TRUE(as_obstacle.isObstacle(0, 2));
  EXPECT_NEAR(as_obstacle.distanceM(1, 2), 1.0, 1e-6);
  o.unknown_is_obstacle = false;
  const ObstacleDistanceGrid as_free(m, o);
  EXPECT_FALSE(as_free.isObstacle(0, 2));
  EXPECT_NEAR(as_free.distanceM(0, 2), std::sqrt(16.0 + 4.0), 1e-5);  // to (4, 0)
}

TEST(PlanningDistanceGrid, OccupiedThreshold) {
  const OccupancyMap m = drawMap({"4.5.9"});  // values 40, 0, 50, 0, 90
  ObstacleDistanceOptions o;
  const ObstacleDistanceGrid def(m, o);  // threshold 50
  EXPECT_FALSE(def.isObstacle(0, 0));
  EXPECT_TRUE(def.isObstacle(2, 0));
  EXPECT_TRUE(def.isObstacle(4, 0));
  o.occupied_threshold = 80;
  o.max_distance_m = 10.0;
  const ObstacleDistanceGrid high(m, o);
  EXPECT_FALSE(high.isObstacle(2, 0));
  EXPECT_TRUE(high.isObstacle(4, 0));
  EXPECT_NEAR(high.distanceM(0, 0), 4.0, 1e-6);
}

TEST(PlanningDistanceGrid, CappedAtMaxDistanceAlsoWithoutObstacles) {
  OccupancyMap m = drawMap({"..........", "..........", ".........."}, 0.1);
  const ObstacleDistanceGrid empty = grid(m, 0.35);
  for (float d : empty.distancesM()) EXPECT_FLOAT_EQ(d, 0.35f);
  m.cells[0] = common::kOccupiedCell;  // (0, 0)
  const ObstacleDistanceGrid one = grid(m, 0.35);
  EXPECT_NEAR(one.distanceM(3, 0), 0.3, 1e-6);  // exact below the cap
  EXPECT_FLOAT_EQ(one.distanceM(4, 0), 0.35f);  // 0.4 capped
  EXPECT_FLOAT_EQ(one.distanceM(9, 2), 0.35f);
}

TEST(PlanningDistanceGrid, RejectsBadOptionsAndMaps) {
  ObstacleDistanceOptions o;
  o.occupied_threshold = 0;
  EXPECT_NE(o.validate("x.").find("x.occupied_threshold"), std::string::npos);
  EXPECT_THROW(ObstacleDistanceGrid{o}, std::invalid_argument);
  o = ObstacleDistanceOptions();
  o.max_distance_m = 0.0;
  EXPECT_THROW(ObstacleDistanceGrid{o}, std::invalid_argument);
  EXPECT_EQ(ObstacleDistanceOptions().validate(), "");

  ObstacleDistanceGrid g;
  OccupancyMap m = drawMap({"..."});
  m.cells.pop_back();
  EXPECT_THROW(g.setMap(m), std::invalid_argument);
  m = drawMap({"..."});
  m.resolution_m = 0.0;
  EXPECT_THROW(g.setMap(m), std::invalid_argument);
  m.resolution_m = 0.05;
  m.origin_x_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(g.setMap(m), std::invalid_argument);
}

TEST(PlanningDistanceGrid, WorldCellConversionMatchesOccupancyMapConvention) {
  OccupancyMap m = drawMap({"....", "....", "...."}, 0.5);
  m.origin_x_m = -1.0;
  m.origin_y_m = 2.0;
  ObstacleDistanceGrid g = grid(m);
  int col = 0;
  int row = 0;
  EXPECT_TRUE(g.worldToCell(-1.0 + 1e-9, 2.0 + 1e-9, &col, &row));  // cell (0, 0)'s corner
  EXPECT_EQ(col, 0);
  EXPECT_EQ(row, 0);
  EXPECT_TRUE(g.worldToCell(0.74, 3.26, &col, &row));
  EXPECT_EQ(col, 3);
  EXPECT_EQ(row, 2);
  EXPECT_FALSE(g.worldToCell(-1.01, 2.1, &col, &row));
  EXPECT_FALSE(g.worldToCell(1.01, 2.1, &col, &row));
  double x = 0.0;
  double y = 0.0;
  g.cellToWorld(3, 2, &x, &y);
  EXPECT_DOUBLE_EQ(x, 0.75);
  EXPECT_DOUBLE_EQ(y, 3.25);

  // A yawed origin: the grid's x axis points along world +y.
  m.origin_yaw_rad = M_PI / 2;
  g.setMap(m);
  g.cellToWorld(3, 2, &x, &y);
  EXPECT_NEAR(x, -1.0 - 1.25, 1e-12);
  EXPECT_NEAR(y, 2.0 + 1.75, 1e-12);
  EXPECT_TRUE(g.worldToCell(x, y, &col, &row));
  EXPECT_EQ(col, 3);
  EXPECT_EQ(row, 2);
}

// ---------------------------------------------------------------- A*

struct PlannerFixture {
  explicit PlannerFixture(const OccupancyMap& m, const AStarOptions& o = AStarOptions::pureGrid())
      : g(grid(m, 5.0)), planner(o) {
    planner.setGrid(g);
  }
  ObstacleDistanceGrid g;
  AStarPlanner planner;
};

// Checks the path is a chain of legal moves and returns its recomputed pure-grid length.
double checkLegalPath(const ObstacleDistanceGrid& g, const PlanResult& r, double clearance_m) {
  double len = 0.0;
  for (size_t k = 0; k < r.cells.size(); ++k) {
    const Cell c = r.cells[k];
    EXPECT_TRUE(isPassable(g, c.col, c.row, clearance_m)) << c.col << "," << c.row;
    EXPECT_GE(g.distanceM(c.col, c.row) + 1e-6, clearance_m);
    if (k == 0) continue;
    const Cell p = r.cells[k - 1];
    const int dc = c.col - p.col;
    const int dr = c.row - p.row;
    EXPECT_TRUE(std::abs(dc) <= 1 && std::abs(dr) <= 1 && (dc != 0 || dr != 0));
    if (dc != 0 && dr != 0) {
      EXPECT_TRUE(isPassable(g, p.col + dc, p.row, clearance_m)) << "corner cut";
      EXPECT_TRUE(isPassable(g, p.col, p.row + dr, clearance_m)) << "corner cut";
      len += kSqrt2;
    } else {
      len += 1.0;
    }
  }
  return len * g.resolutionM();
}

TEST(PlanningAStar, StraightLine) {
  PlannerFixture f(drawMap({".........."}, 0.1));
  const PlanResult r = f.planner.plan(Cell{0, 0}, Cell{9, 0});
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
  EXPECT_NEAR(r.cost, 0.9, 1e-12);
  EXPECT_NEAR(r.length_m, 0.9, 1e-12);
  ASSERT_EQ(r.cells.size(), 10u);
  ASSERT_EQ(r.points.size(), 10u);
  EXPECT_EQ(r.cells.front(), (Cell{0, 0}));
  EXPECT_EQ(r.cells.back(), (Cell{9, 0}));
  EXPECT_NEAR(r.points.back().x_m, 0.95, 1e-12);
  EXPECT_NEAR(r.points.back().y_m, 0.05, 1e-12);
  EXPECT_TRUE(r.message.empty());
  EXPECT_GT(r.nodes_expanded, 0);
}

TEST(PlanningAStar, DiagonalAndOctileMix) {
  PlannerFixture f(drawMap({".....", ".....", ".....", ".....", "....."}));
  PlanResult r = f.planner.plan(Cell{0, 0}, Cell{4, 4});
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r.cost, 4 * kSqrt2, 1e-12);
  EXPECT_EQ(r.cells.size(), 5u);
  r = f.planner.plan(Cell{0, 0}, Cell{4, 2});
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r.cost, 2 + 2 * kSqrt2, 1e-12);
  EXPECT_NEAR(checkLegalPath(f.g, r, 0.0), r.cost, 1e-12);
  // start == goal
  r = f.planner.plan(Cell{2, 3}, Cell{2, 3});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.cells.size(), 1u);
  EXPECT_EQ(r.cost, 0.0);
}

TEST(PlanningAStar, AroundAWall) {
  // Wall in column 3, rows 0..3; the gap is row 4. From (1, 0) to (5, 0): (1,0)-(2,1) diagonal,
  // up to (2,3) [2], (2,4) [1], (3,4) [1], (4,4) [1] (the diagonal (3,4)-(4,3) would cut the
  // wall's corner), (4,4)-(5,3) diagonal, down to (5,0) [3]: 8 + 2 sqrt 2.
  const OccupancyMap m = drawMap({
      ".......",
      "...#...",
      "...#...",
      "...#...",
      "...#...",
  });
  PlannerFixture f(m);
  const PlanResult r = f.planner.plan(Cell{1, 0}, Cell{5, 0});
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_NEAR(r.cost, 8 + 2 * kSqrt2, 1e-12);
  EXPECT_NEAR(checkLegalPath(f.g, r, 0.0), r.cost, 1e-12);
}

TEST(PlanningAStar, NoCornerCutting) {
  // One blocked cardinal cell: the diagonal is forbidden, the path goes round (cost 2).
  PlannerFixture one(drawMap({"..", ".#"}));
  PlanResult r = one.planner.plan(Cell{0, 0}, Cell{1, 1});
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r.cost, 2.0, 1e-12);
  EXPECT_EQ(r.cells.size(), 3u);
  // Both blocked: a diagonal "gap" is no passage at all.
  PlannerFixture two(drawMap({"#.", ".#"}));
  r = two.planner.plan(Cell{0, 0}, Cell{1, 1});
  EXPECT_EQ(r.status, PlanStatus::kUnreachable);
  EXPECT_FALSE(r.message.empty());
  EXPECT_TRUE(r.cells.empty());
}

TEST(PlanningAStar, TypedFailures) {
  const OccupancyMap m = drawMap({
      "..#..",
      "..#..",
      "..#..",
  });
  PlannerFixture f(m);
  PlanResult r = f.planner.plan(Cell{0, 0}, Cell{4, 0});
  EXPECT_EQ(r.status, PlanStatus::kUnreachable);
  EXPECT_GT(r.nodes_expanded, 0);
  r = f.planner.plan(Cell{2, 1}, Cell{0, 0});
  EXPECT_EQ(r.status, PlanStatus::kStartInObstacle);
  EXPECT_NE(r.message.find("(2, 1)"), std::string::npos) << r.message;
  r = f.planner.plan(Cell{0, 0}, Cell{2, 2});
  EXPECT_EQ(r.status, PlanStatus::kGoalInObstacle);
  r = f.planner.plan(Cell{-1, 0}, Cell{0, 0});
  EXPECT_EQ(r.status, PlanStatus::kStartOffMap);
  r = f.planner.plan(Cell{0, 0}, Cell{5, 0});
  EXPECT_EQ(r.status, PlanStatus::kGoalOffMap);
  r = f.planner.plan(Cell{0, 3}, Cell{2, 2});  // off map wins over the obstacle
  EXPECT_EQ(r.status, PlanStatus::kStartOffMap);
  r = f.planner.plan(WorldPoint{0.5, 0.5}, WorldPoint{4.5, -0.1});
  EXPECT_EQ(r.status, PlanStatus::kGoalOffMap);
  r = f.planner.plan(WorldPoint{0.5, 0.5}, WorldPoint{1.5, 2.9});
  ASSERT_EQ(r.status, PlanStatus::kOk);
  EXPECT_EQ(r.cells.back(), (Cell{1, 2}));
  EXPECT_STREQ(toString(PlanStatus::kTimedOut), "timed_out");
  EXPECT_STREQ(toString(PlanStatus::kGoalInObstacle), "goal_in_obstacle");

  AStarPlanner no_grid;
  EXPECT_EQ(no_grid.plan(Cell{0, 0}, Cell{0, 0}).status, PlanStatus::kStartOffMap);
}

TEST(PlanningAStar, ExpansionLimitTimesOutAndUnlimitedSucceeds) {
  OccupancyMap m = drawMap(std::vector<std::string>(30, std::string(30, '.')));
  for (int row = 0; row < 28; ++row) m.cells[row * 30 + 15] = common::kOccupiedCell;
  AStarOptions o = AStarOptions::pureGrid();
  o.max_expansions = 20;
  PlannerFixture limited(m, o);
  PlanResult r = limited.planner.plan(Cell{0, 0}, Cell{29, 0});
  EXPECT_EQ(r.status, PlanStatus::kTimedOut);
  EXPECT_EQ(r.nodes_expanded, 20);
  EXPECT_NE(r.message.find("max_expansions 20"), std::string::npos) << r.message;
  PlannerFixture unlimited(m);
  r = unlimited.planner.plan(Cell{0, 0}, Cell{29, 0});
  ASSERT_TRUE(r.ok());
  EXPECT_GT(r.nodes_expanded, 20);
  // Reuse: the same query again gives the same answer.
  const PlanResult again = unlimited.planner.plan(Cell{0, 0}, Cell{29, 0});
  EXPECT_EQ(again.cost, r.cost);
  EXPECT_EQ(again.nodes_expanded, r.nodes_expanded);
  EXPECT_EQ(again.cells.size(), r.cells.size());
}

TEST(PlanningAStar, RejectsBadOptions) {
  AStarOptions o;
  EXPECT_EQ(o.validate(), "");
  o.cost_exponent = 0.0;
  EXPECT_NE(o.validate("p.").find("p.cost_exponent"), std::string::npos);
  EXPECT_THROW(AStarPlanner{o}, std::invalid_argument);
  o = AStarOptions();
  o.min_clearance_m = -0.1;
  EXPECT_THROW(AStarPlanner{o}, std::invalid_argument);
  o = AStarOptions();
  o.max_expansions = -1;
  EXPECT_THROW(AStarPlanner{o}, std::invalid_argument);
}

// The per-cell search state is stamped per plan (16 bits, reset once every 32767 plans) and the
// open list is emptied by each plan: interleaved queries, timed-out ones among them, over more
// than two stamp wrap-arounds keep giving the first answers.
TEST(PlanningAStar, ManyInterleavedPlansKeepTheirAnswersAcrossStampWrapArounds) {
  OccupancyMap m = drawMap(std::vector<std::string>(12, std::string(12, '.')));
  for (int row = 0; row < 10; ++row) m.cells[row * 12 + 6] = common::kOccupiedCell;
  PlannerFixture f(m);
  AStarOptions o = AStarOptions::pureGrid();
  o.max_expansions = 5;
  PlannerFixture limited(m, o);
  const Cell queries[3][2] = {{{0, 0}, {11, 0}}, {{11, 11}, {0, 3}}, {{5, 5}, {7, 5}}};
  PlanResult first[3];
  for (int q = 0; q < 3; ++q) first[q] = f.planner.plan(queries[q][0], queries[q][1]);
  for (int q = 0; q < 3; ++q) ASSERT_TRUE(first[q].ok()) << q;
  int mismatches = 0;
  for (int k = 0; k < 70000; ++k) {
    const int q = k % 3;
    const PlanResult r = f.planner.plan(queries[q][0], queries[q][1]);
    if (r.status != first[q].status || r.cost != first[q].cost ||
        r.nodes_expanded != first[q].nodes_expanded || r.cells.size() != first[q].cells.size()) {
      ++mismatches;
    }
    if (k % 1000 == 0) {
      EXPECT_EQ(limited.planner.plan(queries[q][0], queries[q][1]).status, PlanStatus::kTimedOut);
      // What the timed-out search left in its open list must not leak into the next plan.
      const PlanResult near = limited.planner.plan(Cell{0, 0}, Cell{2, 0});
      EXPECT_TRUE(near.ok());
      EXPECT_EQ(near.cost, 2.0);
      EXPECT_EQ(near.nodes_expanded, 2);
    }
  }
  EXPECT_EQ(mismatches, 0);
  // Down to (5, 10), one straight step past the wall end each side (no corner cutting), back up.
  EXPECT_NEAR(first[0].cost, 13 + 9 * kSqrt2, 1e-9);
}

// Reference: Dijkstra over the same move rules, with the edge cost written out from the header's
// formula (independently of the planner's precomputed table).
double dijkstra(const ObstacleDistanceGrid& g, const AStarOptions& o, Cell s, Cell t) {
  const int w = g.width();
  const int h = g.height();
  auto pass = [&](int c, int r) { return isPassable(g, c, r, o.min_clearance_m); };
  auto penalty = [&](int c, int r) {
    const double d = g.distanceM(c, r);
    const double lo = o.min_clearance_m;
    const double hi = o.min_clearance_m + o.cost_band_m;
    if (o.cost_band_m <= 0.0 || d >= hi) return 0.0;
    return o.cost_weight * std::pow((hi - std::max(d, lo)) / o.cost_band_m, o.cost_exponent);
  };
  std::vector<double> dist(static_cast<size_t>(w) * h, std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> pq;
  dist[s.row * w + s.col] = 0.0;
  pq.push({0.0, s.row * w + s.col});
  while (!pq.empty()) {
    const auto [d, i] = pq.top();
    pq.pop();
    if (d > dist[i]) continue;
    const int c = i % w;
    const int r = i / w;
    for (int dc = -1; dc <= 1; ++dc) {
      for (int dr = -1; dr <= 1; ++dr) {
        if (dc == 0 && dr == 0) continue;
        const int nc = c + dc;
        const int nr = r + dr;
        if (!pass(nc, nr)) continue;
        if (dc != 0 && dr != 0 && (!pass(c + dc, r) || !pass(c, r + dr))) continue;
        const double step = (dc != 0 && dr != 0 ? kSqrt2 : 1.0) * g.resolutionM();
        const double nd = d + step * (1.0 + 0.5 * (penalty(c, r) + penalty(nc, nr)));
        if (nd < dist[nr * w + nc]) {
          dist[nr * w + nc] = nd;
          pq.push({nd, nr * w + nc});
        }
      }
    }
  }
  return dist[t.row * w + t.col];
}

void compareWithDijkstra(const AStarOptions& o, double res, int trials, double density,
                         unsigned seed) {
  std::mt19937 rng(seed);
  AStarPlanner planner(o);
  int solved = 0;
  int unreachable = 0;
  for (int t = 0; t < trials; ++t) {
    const OccupancyMap m = randomMap(&rng, 14, 11, density, res);
    const ObstacleDistanceGrid g = grid(m, 2.0);
    planner.setGrid(g);
    std::uniform_int_distribution<int> col(0, 13);
    std::uniform_int_distribution<int> row(0, 10);
    for (int q = 0; q < 5; ++q) {
      const Cell s{col(rng), row(rng)};
      const Cell e{col(rng), row(rng)};
      const PlanResult r = planner.plan(s, e);
      if (!isPassable(g, s.col, s.row, o.min_clearance_m)) {
        EXPECT_EQ(r.status, PlanStatus::kStartInObstacle);
        continue;
      }
      if (!isPassable(g, e.col, e.row, o.min_clearance_m)) {
        EXPECT_EQ(r.status, PlanStatus::kGoalInObstacle);
        continue;
      }
      const double ref = dijkstra(g, o, s, e);
      if (std::isinf(ref)) {
        EXPECT_EQ(r.status, PlanStatus::kUnreachable);
        ++unreachable;
        continue;
      }
      ASSERT_EQ(r.status, PlanStatus::kOk) << "trial " << t << ": " << r.message;
      // The planner stores the penalties as float: 1e-6 relative.
      EXPECT_NEAR(r.cost, ref, 1e-6 * std::max(1.0, ref)) << "trial " << t;
      EXPECT_EQ(r.cells.front(), s);
      EXPECT_EQ(r.cells.back(), e);
      const double len = checkLegalPath(g, r, o.min_clearance_m);
      EXPECT_NEAR(r.length_m, len, 1e-9);
      if (o.cost_weight == 0.0) {
        EXPECT_NEAR(r.cost, len, 1e-9);
      }
      ++solved;
    }
  }
  // The random maps must exercise both outcomes.
  EXPECT_GT(solved, trials);
  EXPECT_GT(unreachable, 0);
}

TEST(PlanningAStar, PureGridOptimalVersusDijkstraOnRandomGrids) {
  compareWithDijkstra(AStarOptions::pureGrid(), 1.0, 300, 0.3, 7);
}

TEST(PlanningAStar, ObstacleCostOptimalAndClearanceRespectedOnRandomGrids) {
  AStarOptions o;  // defaults: clearance 0.1 m, band 0.15 m, weight 3, exponent 2
  compareWithDijkstra(o, 0.05, 300, 0.06, 11);
  o.cost_exponent = 1.0;
  o.cost_weight = 10.0;
  compareWithDijkstra(o, 0.05, 100, 0.06, 12);
}

TEST(PlanningAStar, ClearanceMakesCellsNearWallsImpassable) {
  // 0.05 m cells, a wall along row 0; clearance 0.1 m = 2 cells: rows 0 (wall) and 1 are out.
  OccupancyMap m = drawMap(std::vector<std::string>(8, std::string(20, '.')), 0.05);
  for (int col = 0; col < 20; ++col) m.cells[col] = common::kOccupiedCell;
  AStarOptions o;
  PlannerFixture f(m, o);
  EXPECT_EQ(f.planner.plan(Cell{2, 1}, Cell{15, 5}).status, PlanStatus::kStartInObstacle);
  EXPECT_EQ(f.planner.plan(Cell{2, 5}, Cell{15, 1}).status, PlanStatus::kGoalInObstacle);
  PlanResult r = f.planner.plan(Cell{2, 2}, Cell{17, 2});
  ASSERT_TRUE(r.ok()) << r.message;
  checkLegalPath(f.g, r, o.min_clearance_m);
  // The obstacle cost pulls the path off the wall: from row 2 (0.1 m) the cheapest way rises
  // into rows beyond the band (distance >= 0.25 m = 5 cells) for most of the way.
  int far_cells = 0;
  for (const Cell& c : r.cells) far_cells += c.row >= 5;
  EXPECT_GT(far_cells, 5);
  EXPECT_GT(r.cost, r.length_m);
  // Without the cost the path stays on row 2.
  PlannerFixture pure(m, [] {
    AStarOptions p;
    p.cost_weight = 0.0;
    return p;
  }());
  r = pure.planner.plan(Cell{2, 2}, Cell{17, 2});
  ASSERT_TRUE(r.ok());
  for (const Cell& c : r.cells) EXPECT_EQ(c.row, 2);
  EXPECT_NEAR(r.cost, 15 * 0.05, 1e-12);
}

// ---------------------------------------------------------------- path simplification

TEST(PlanningSimplify, StraightAndOpenPathsBecomeOneSegment) {
  PlannerFixture f(drawMap(std::vector<std::string>(6, std::string(12, '.'))));
  PlanResult r = f.planner.plan(Cell{0, 0}, Cell{11, 0});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(simplifyCells(r.cells, f.g, 0.0), (std::vector<Cell>{{0, 0}, {11, 0}}));
  r = f.planner.plan(Cell{0, 0}, Cell{10, 3});  // diagonal run + straight run: 3 cells, then 2
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(simplifyCells(r.cells, f.g, 0.0), (std::vector<Cell>{{0, 0}, {10, 3}}));
  EXPECT_TRUE(simplifyCells({}, f.g, 0.0).empty());
  EXPECT_EQ(simplifyCells({Cell{1, 1}}, f.g, 0.0).size(), 1u);
}

TEST(PlanningSimplify, LineOfSightRules) {
  const OccupancyMap m = drawMap({
      ".....",
      "..#..",
      ".....",
  });
  const ObstacleDistanceGrid g = grid(m);
  EXPECT_TRUE(hasLineOfSight(g, Cell{0, 0}, Cell{4, 0}, 0.0));
  EXPECT_FALSE(hasLineOfSight(g, Cell{0, 1}, Cell{4, 1}, 0.0));
  EXPECT_FALSE(hasLineOfSight(g, Cell{0, 0}, Cell{4, 2}, 0.0));  // through (2, 1)
  // (1,1)->(2,2) passes through the corner shared with (2,1) (blocked) and (1,2).
  EXPECT_FALSE(hasLineOfSight(g, Cell{1, 1}, Cell{2, 2}, 0.0));
  EXPECT_TRUE(hasLineOfSight(g, Cell{0, 1}, Cell{1, 2}, 0.0));
  EXPECT_TRUE(hasLineOfSight(g, Cell{0, 0}, Cell{4, 0}, 0.99));
  EXPECT_FALSE(hasLineOfSight(g, Cell{0, 0}, Cell{4, 0}, 1.01));  // (2, 0) is 1 m away
  EXPECT_FALSE(hasLineOfSight(g, Cell{0, 0}, Cell{5, 0}, 0.0));   // off the map
}

// Every point of the segment p -> q (sampled finely) lies in a passable cell.
void expectSegmentClear(const ObstacleDistanceGrid& g, const WorldPoint& p, const WorldPoint& q,
                        double clearance_m) {
  const double len = std::hypot(q.x_m - p.x_m, q.y_m - p.y_m);
  const int n = std::max(1, static_cast<int>(len / (g.resolutionM() * 0.01)));
  for (int s = 0; s <= n; ++s) {
    const double t = static_cast<double>(s) / n;
    int col = 0;
    int row = 0;
    ASSERT_TRUE(
        g.worldToCell(p.x_m + t * (q.x_m - p.x_m), p.y_m + t * (q.y_m - p.y_m), &col, &row));
    ASSERT_TRUE(isPassable(g, col, row, clearance_m))
        << "segment (" << p.x_m << "," << p.y_m << ")->(" << q.x_m << "," << q.y_m
        << ") crosses cell " << col << "," << row;
  }
}

TEST(PlanningSimplify, KeepsClearanceAndEndpointsOnRandomMaps) {
  std::mt19937 rng(5);
  AStarOptions o;
  AStarPlanner planner(o);
  PathSimplifierOptions so;
  so.min_clearance_m = o.min_clearance_m;
  int checked = 0;
  int reduced = 0;
  for (int t = 0; t < 200; ++t) {
    const OccupancyMap m = randomMap(&rng, 40, 30, 0.02, 0.05);
    const ObstacleDistanceGrid g = grid(m);
    planner.setGrid(g);
    std::uniform_int_distribution<int> col(0, 39);
    std::uniform_int_distribution<int> row(0, 29);
    const PlanResult r = planner.plan(Cell{col(rng), row(rng)}, Cell{col(rng), row(rng)});
    if (!r.ok() || r.cells.size() < 2) continue;
    const std::vector<Cell> cells = simplifyCells(r.cells, g, so.min_clearance_m);
    ASSERT_GE(cells.size(), 2u);
    EXPECT_EQ(cells.front(), r.cells.front());
    EXPECT_EQ(cells.back(), r.cells.back());
    reduced += cells.size() < r.cells.size();
    const std::vector<WorldPoint> pts = simplifyPath(r.cells, g, so);
    ASSERT_EQ(pts.size(), cells.size());
    EXPECT_DOUBLE_EQ(pts.front().x_m, r.points.front().x_m);
    EXPECT_DOUBLE_EQ(pts.back().y_m, r.points.back().y_m);
    for (size_t k = 1; k < pts.size(); ++k) {
      EXPECT_TRUE(hasLineOfSight(g, cells[k - 1], cells[k], so.min_clearance_m));
      expectSegmentClear(g, pts[k - 1], pts[k], so.min_clearance_m);
    }
    ++checked;
  }
  EXPECT_GT(checked, 50);
  EXPECT_GT(reduced, 40);
}

TEST(PlanningSimplify, AroundACornerAndMaxSegmentLength) {
  // An L-shaped corridor: the shortcut cannot cut the inner corner.
  const OccupancyMap m = drawMap({
      "..........",
      "..........",
      "..######..",
      "..######..",
      "..######..",
      "..######..",
  });
  PlannerFixture f(m);
  const PlanResult r = f.planner.plan(Cell{0, 0}, Cell{9, 0});
  ASSERT_TRUE(r.ok());
  const std::vector<Cell> cells = simplifyCells(r.cells, f.g, 0.0);
  ASSERT_GE(cells.size(), 3u);
  EXPECT_EQ(cells.front(), (Cell{0, 0}));
  EXPECT_EQ(cells.back(), (Cell{9, 0}));
  for (size_t k = 1; k < cells.size(); ++k) {
    EXPECT_TRUE(hasLineOfSight(f.g, cells[k - 1], cells[k], 0.0));
  }
  PathSimplifierOptions so;
  so.min_clearance_m = 0.0;
  so.max_segment_length_m = 1.5;
  const std::vector<WorldPoint> pts = simplifyPath(r.cells, f.g, so);
  EXPECT_GT(pts.size(), cells.size());
  for (size_t k = 1; k < pts.size(); ++k) {
    EXPECT_LE(std::hypot(pts[k].x_m - pts[k - 1].x_m, pts[k].y_m - pts[k - 1].y_m), 1.5 + 1e-9);
    expectSegmentClear(f.g, pts[k - 1], pts[k], 0.0);
  }
  EXPECT_DOUBLE_EQ(pts.front().x_m, 0.5);
  EXPECT_DOUBLE_EQ(pts.back().x_m, 9.5);
  so.max_segment_length_m = -1.0;
  EXPECT_THROW(simplifyPath(r.cells, f.g, so), std::invalid_argument);
}

}  // namespace
}  // namespace mbot::planning
