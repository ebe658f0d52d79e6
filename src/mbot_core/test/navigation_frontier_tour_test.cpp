#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "mbot_core/navigation/frontier_tour.h"

namespace mbot::navigation {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Points on a line: the robot at 0, start_cost and cost are |a - b|.
void lineCosts(const std::vector<double>& xs, std::vector<double>* start_cost,
               std::vector<std::vector<double>>* cost) {
  start_cost->clear();
  cost->assign(xs.size(), std::vector<double>(xs.size(), 0.0));
  for (size_t i = 0; i < xs.size(); ++i) {
    start_cost->push_back(std::abs(xs[i]));
    for (size_t j = 0; j < xs.size(); ++j) (*cost)[i][j] = std::abs(xs[i] - xs[j]);
  }
}

TEST(NavigationFrontierTour, GoesToTheFartherSideFirstWhenThatIsShorterOverall) {
  // Nearest first: -1 (1), then -3 (2), then 1.1 (4.1) = 7.1 m. The tour: 1.1 first, then the
  // left side in one sweep: 1.1 + 2.1 + 2 = 5.2 m.
  std::vector<double> start;
  std::vector<std::vector<double>> cost;
  lineCosts({-1.0, 1.1, -3.0}, &start, &cost);
  const std::vector<int> order = shortestOpenTour(start, cost);
  EXPECT_EQ(order, (std::vector<int>{1, 0, 2}));
  EXPECT_NEAR(openTourLength(start, cost, order), 5.2, 1e-12);
  EXPECT_NEAR(openTourLength(start, cost, {0, 2, 1}), 7.1, 1e-12);
}

TEST(NavigationFrontierTour, MatchesBruteForceOnRandomAsymmetricCosts) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.1, 10.0);
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 1 + trial % 7;
    std::vector<double> start(n);
    std::vector<std::vector<double>> cost(n, std::vector<double>(n, 0.0));
    for (int i = 0; i < n; ++i) {
      start[i] = u(rng);
      for (int j = 0; j < n; ++j) cost[i][j] = i == j ? 0.0 : u(rng);
    }
    std::vector<int> perm(n);
    std::iota(perm.begin(), perm.end(), 0);
    double best = kInf;
    do {
      best = std::min(best, openTourLength(start, cost, perm));
    } while (std::next_permutation(perm.begin(), perm.end()));
    const std::vector<int> order = shortestOpenTour(start, cost);
    ASSERT_EQ(static_cast<int>(order.size()), n);
    std::vector<int> sorted = order;
    std::sort(sorted.begin(), sorted.end());
    for (int i = 0; i < n; ++i) ASSERT_EQ(sorted[i], i) << "not a permutation";
    EXPECT_NEAR(openTourLength(start, cost, order), best, 1e-9) << "trial " << trial;
  }
}

TEST(NavigationFrontierTour, AnUnreachablePointGoesLastAndTheSizeIsChecked) {
  // Point 1 is cut off (no way to or from it); the other two are visited first.
  std::vector<double> start{2.0, kInf, 1.0};
  std::vector<std::vector<double>> cost{{0, kInf, 1}, {kInf, 0, kInf}, {1, kInf, 0}};
  const std::vector<int> order = shortestOpenTour(start, cost);
  EXPECT_EQ(order, (std::vector<int>{2, 0, 1}));
  EXPECT_TRUE(shortestOpenTour({}, {}).empty());

  std::vector<double> many(kExactTourMax + 1, 1.0);
  std::vector<std::vector<double>> many_cost(many.size(), std::vector<double>(many.size(), 1.0));
  EXPECT_THROW(shortestOpenTour(many, many_cost), std::invalid_argument);
  many.pop_back();
  many_cost.pop_back();
  for (auto& row : many_cost) row.pop_back();
  EXPECT_EQ(shortestOpenTour(many, many_cost).size(), many.size());
  many_cost[3].pop_back();  // a ragged matrix
  EXPECT_THROW(shortestOpenTour(many, many_cost), std::invalid_argument);
}

common::OccupancyMap grid(const std::vector<std::string>& rows_top_first) {
  common::OccupancyMap m;
  m.height = static_cast<int>(rows_top_first.size());
  m.width = static_cast<int>(rows_top_first[0].size());
  m.resolution_m = 0.1;
  for (int i = m.height - 1; i >= 0; --i) {
    for (const char ch : rows_top_first[i]) {
      m.cells.push_back(ch == '.'   ? common::kFreeCell
                        : ch == '#' ? common::kOccupiedCell
                                    : common::kUnknownCell);
    }
  }
  return m;
}

TEST(NavigationFrontierTour, PathDistancesGoDiagonallyButNotThroughCornersOrWalls) {
  const common::OccupancyMap m = grid({
      ".#..",  // row 3
      "#...",  // row 2
      "..#.",  // row 1
      "..??",  // row 0
  });
  const std::vector<double> d = freePathDistances(m, 0, GridCell{0, 0});
  ASSERT_EQ(d.size(), 16u);
  auto at = [&](int col, int row) { return d[static_cast<size_t>(row) * m.width + col]; };
  EXPECT_DOUBLE_EQ(at(0, 0), 0.0);
  EXPECT_NEAR(at(1, 1), 0.1 * std::sqrt(2.0), 1e-12);
  // (1, 2) from (1, 1): straight up, 0.1 m more.
  EXPECT_NEAR(at(1, 2), 0.1 * std::sqrt(2.0) + 0.1, 1e-12);
  // (0, 3) is walled in: (0, 2) and (1, 3) are walls, and the diagonal from (1, 2) squeezes
  // between them.
  EXPECT_TRUE(std::isinf(at(0, 3)));
  // (3, 1) lies behind the wall (2, 1): round it through (2, 2) and (3, 2), not diagonally past
  // the wall's corner.
  EXPECT_NEAR(at(2, 2), 0.1 * std::sqrt(2.0) + 0.2, 1e-12);
  EXPECT_NEAR(at(3, 1), at(2, 2) + 0.2, 1e-12);
  EXPECT_TRUE(std::isinf(at(2, 0)));  // unknown cells are not travelled
  // Asked about (1, 1) only, the search stops once it is settled: its distance is the same,
  // cells beyond are left unknown.
  const std::vector<double> early = freePathDistances(m, 0, GridCell{0, 0}, {GridCell{1, 1}});
  ASSERT_EQ(early.size(), 16u);
  EXPECT_DOUBLE_EQ(early[1 * m.width + 1], at(1, 1));
  EXPECT_TRUE(std::isinf(early[1 * m.width + 3]));
  // A target off the map is never settled: the search runs to the end.
  const std::vector<double> full = freePathDistances(m, 0, GridCell{0, 0}, {GridCell{-1, 0}});
  EXPECT_DOUBLE_EQ(full[1 * m.width + 3], at(3, 1));
  // A start that is not free gives nothing.
  EXPECT_TRUE(freePathDistances(m, 0, GridCell{1, 3}).empty());
  EXPECT_TRUE(freePathDistances(m, 0, GridCell{9, 0}).empty());
}

}  // namespace
}  // namespace mbot::navigation
