// Hand-checkable worlds shared by the simulator tests.
#pragma once

#include <cmath>
#include <cstddef>

#include "mbot_core/common/occupancy_map.h"
#include "mbot_core/sim/world.h"

namespace mbot::sim::test_worlds {

// A square room with `interior_m` of free space inside a one-cell wall; origin at the outer
// corner, so the inner wall faces are at res and res + interior_m.
inline World room(double interior_m, double res) {
  common::OccupancyMap m;
  const int n = static_cast<int>(std::lround(interior_m / res)) + 2;
  m.width = n;
  m.height = n;
  m.resolution_m = res;
  m.cells.assign(static_cast<std::size_t>(n) * n, common::kFreeCell);
  for (int i = 0; i < n; ++i) {
    m.cells[i] = m.cells[static_cast<std::size_t>(n - 1) * n + i] = common::kOccupiedCell;
    m.cells[static_cast<std::size_t>(i) * n] = m.cells[static_cast<std::size_t>(i) * n + n - 1] =
        common::kOccupiedCell;
  }
  return World(m);
}

}  // namespace mbot::sim::test_worlds
