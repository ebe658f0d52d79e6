#include "mbot_core/common/bresenham.h"

#include <cstdint>
#include <cstdlib>

namespace mbot::common {

void bresenhamLine(int x0, int y0, int x1, int y1, std::vector<std::pair<int, int>>* cells) {
  cells->clear();
  // 64-bit arithmetic: the deltas and twice the error term overflow int for far-apart ends.
  const int64_t dx = std::llabs(static_cast<int64_t>(x1) - x0);
  const int64_t dy = -std::llabs(static_cast<int64_t>(y1) - y0);
  const int sx = x0 < x1 ? 1 : -1;
  const int sy = y0 < y1 ? 1 : -1;
  const int64_t n = (dx > -dy ? dx : -dy) + 1;
  if (static_cast<int64_t>(cells->capacity()) < n) cells->reserve(static_cast<size_t>(n));

  // The symmetric error form handles every octant without swapping axes.
  int64_t err = dx + dy;
  int x = x0;
  int y = y0;
  while (true) {
    cells->emplace_back(x, y);
    if (x == x1 && y == y1) break;
    const int64_t e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y += sy;
    }
  }
}

}  // namespace mbot::common
