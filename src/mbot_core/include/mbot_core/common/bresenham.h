// Integer (Bresenham) line rasterisation on a grid of cells.
#pragma once

#include <utility>
#include <vector>

namespace mbot::common {

// Replaces the contents of *cells with every cell (x, y) of the 8-connected Bresenham line from
// (x0, y0) to (x1, y1), both ends included, in order from the start: max(|dx|, |dy|) + 1 cells.
// Works in all octants; each cell is the one nearest the ideal line along the major axis (exact
// half-way ties are broken by the algorithm's error term, so a line and its reverse may differ
// there). The vector is cleared, not shrunk, so a caller that reuses it allocates only when a
// line is longer than any before. `cells` must not be null.
void bresenhamLine(int x0, int y0, int x1, int y1, std::vector<std::pair<int, int>>* cells);

}  // namespace mbot::common
