#include "mbot_core/navigation/frontier_tour.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <queue>
#include <stdexcept>
#include <string>
#include <utility>

namespace mbot::navigation {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Stands in for "no way" inside the solvers, so that every order has a finite length and an
// unreachable point is put where it costs least: last.
constexpr double kNoWay = 1e9;

double finiteCost(double c) { return std::isfinite(c) ? c : kNoWay; }

std::vector<int> exactTour(const std::vector<double>& start_cost,
                           const std::vector<std::vector<double>>& cost) {
  const int n = static_cast<int>(start_cost.size());
  const size_t subsets = size_t{1} << n;
  // best[s * n + j]: shortest path from the robot through the set s, ending at j (in s).
  std::vector<double> best(subsets * n, kInf);
  std::vector<int8_t> prev(subsets * n, -1);
  for (int j = 0; j < n; ++j) best[(size_t{1} << j) * n + j] = finiteCost(start_cost[j]);
  for (size_t s = 1; s < subsets; ++s) {
    for (int j = 0; j < n; ++j) {
      if (!(s & (size_t{1} << j))) continue;
      const double here = best[s * n + j];
      if (!std::isfinite(here)) continue;
      for (int k = 0; k < n; ++k) {
        if (s & (size_t{1} << k)) continue;
        const size_t t = s | (size_t{1} << k);
        const double c = here + finiteCost(cost[j][k]);
        if (c < best[t * n + k]) {
          best[t * n + k] = c;
          prev[t * n + k] = static_cast<int8_t>(j);
        }
      }
    }
  }
  const size_t all = subsets - 1;
  int end = 0;
  for (int j = 1; j < n; ++j) {
    if (best[all * n + j] < best[all * n + end]) end = j;
  }
  std::vector<int> order;
  size_t s = all;
  for (int j = end; j >= 0;) {
    order.push_back(j);
    const int p = prev[s * n + j];
    s &= ~(size_t{1} << j);
    j = p;
  }
  std::reverse(order.begin(), order.end());
  return order;
}

}  // namespace

std::vector<double> freePathDistances(const common::OccupancyMap& map, int max_free_value,
                                      GridCell start, const std::vector<GridCell>& targets) {
  const int w = map.width;
  const int h = map.height;
  auto isFree = [&](int col, int row) {
    if (!map.inBounds(col, row)) return false;
    const int v = map.at(col, row);
    return v >= 0 && v <= max_free_value;
  };
  if (w <= 0 || h <= 0 || !isFree(start.col, start.row)) return {};
  const double res = map.resolution_m;
  std::vector<double> dist(static_cast<size_t>(w) * h, kInf);
  using Item = std::pair<double, int>;  // (distance, cell index)
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  const int start_index = start.row * w + start.col;
  dist[start_index] = 0.0;
  queue.push({0.0, start_index});
  constexpr int kDc[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  constexpr int kDr[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  const double diagonal = std::sqrt(2.0) * res;
  // Targets not settled yet (off-map ones never are: the search then runs to the end).
  std::vector<int> pending;
  for (const GridCell& t : targets)
    pending.push_back(map.inBounds(t.col, t.row) ? t.row * w + t.col : -1);
  size_t left = pending.size();
  while (!queue.empty()) {
    const auto [d, i] = queue.top();
    queue.pop();
    if (d > dist[i]) continue;
    if (!targets.empty()) {
      for (int& p : pending) {
        if (p == i) {
          p = -2;  // settled
          --left;
        }
      }
      if (left == 0) break;
    }
    const int col = i % w;
    const int row = i / w;
    for (int k = 0; k < 8; ++k) {
      const int nc = col + kDc[k];
      const int nr = row + kDr[k];
      if (!isFree(nc, nr)) continue;
      // A diagonal step needs both cells beside it free: no squeezing between two walls' corners.
      if (k >= 4 && !(isFree(nc, row) && isFree(col, nr))) continue;
      const double nd = d + (k >= 4 ? diagonal : res);
      const int ni = nr * w + nc;
      if (nd < dist[ni]) {
        dist[ni] = nd;
        queue.push({nd, ni});
      }
    }
  }
  return dist;
}

std::vector<int> shortestOpenTour(const std::vector<double>& start_cost,
                                  const std::vector<std::vector<double>>& cost) {
  const int n = static_cast<int>(start_cost.size());
  if (n == 0) return {};
  if (n == 1) return {0};
  const bool square = cost.size() == start_cost.size() &&
                      std::all_of(cost.begin(), cost.end(), [&](const std::vector<double>& row) {
                        return row.size() == cost.size();
                      });
  if (n > kExactTourMax || !square) {
    throw std::invalid_argument("shortestOpenTour: " + std::to_string(n) + " points (at most " +
                                std::to_string(kExactTourMax) + "), " +
                                std::to_string(cost.size()) + " cost rows, not all of " +
                                std::to_string(n));
  }
  return exactTour(start_cost, cost);
}

double openTourLength(const std::vector<double>& start_cost,
                      const std::vector<std::vector<double>>& cost, const std::vector<int>& order) {
  if (order.empty()) return 0.0;
  double total = start_cost[order[0]];
  for (size_t k = 1; k < order.size(); ++k) total += cost[order[k - 1]][order[k]];
  return total;
}

}  // namespace mbot::navigation
