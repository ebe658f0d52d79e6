// A global order for frontier goals: the shortest open tour from the robot through every
// candidate (a travelling-salesman path with a fixed start), instead of the nearest one first.
// Greedy nearest-first leaves a frontier behind the robot for later and comes back for it; a
// tour visits it on the way out when that is shorter overall (Kulich et al., "On distance
// utility in the exploration task", ICRA 2011).
//
// Distances are path lengths over the map's free cells (8-connected, diagonal steps of sqrt(2)
// cells, no corner cut between two blocked cells), from each candidate in turn. No ROS in here.
#pragma once

#include <vector>

#include "mbot_core/common/occupancy_map.h"
#include "mbot_core/navigation/frontiers.h"

namespace mbot::navigation {

// Path length (m) from `start` to every cell over free cells (0 <= value <= max_free_value),
// +infinity where unreachable; row-major like the map. Empty when start is off the map or not
// free. With `targets` the search stops once all of them are settled (their distances are
// final; farther cells may be left at +infinity).
std::vector<double> freePathDistances(const common::OccupancyMap& map, int max_free_value,
                                      GridCell start, const std::vector<GridCell>& targets = {});

// The visiting order (indices into the points) of the shortest open path that starts at the
// robot and visits every point once: start_cost[i] is the cost robot -> i, cost[i][j] point i ->
// j (need not be symmetric; +infinity = no way). Exact (Held-Karp dynamic programming, 2^n n^2
// steps); more than kExactTourMax points, or a cost matrix not n x n, throw
// std::invalid_argument. Deterministic; an unreachable point goes last.
constexpr int kExactTourMax = 12;
std::vector<int> shortestOpenTour(const std::vector<double>& start_cost,
                                  const std::vector<std::vector<double>>& cost);

// Length of the open path robot -> order[0] -> order[1] ... (+infinity if a leg has no way).
double openTourLength(const std::vector<double>& start_cost,
                      const std::vector<std::vector<double>>& cost, const std::vector<int>& order);

}  // namespace mbot::navigation
