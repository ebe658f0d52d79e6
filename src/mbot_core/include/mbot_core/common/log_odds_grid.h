// A 2D log-odds occupancy grid (the mapper's working state), convertible to an OccupancyMap.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mbot_core/common/occupancy_map.h"

namespace mbot::common {

struct LogOddsGridOptions {
  int width_cells = 200;
  int height_cells = 200;
  double resolution_m = 0.05;  // edge of one square cell
  double origin_x_m = -5.0;    // world position of the outer corner of cell (0, 0); no rotation
  double origin_y_m = -5.0;
  float min_log_odds = -10.0f;  // every cell is clamped to [min_log_odds, max_log_odds]
  float max_log_odds = 10.0f;
  // Observed cells with log odds > threshold are occupied, the others free (seed report: 0).
  float occupied_threshold = 0.0f;

  // Empty when valid, else a message naming the first bad field (prefix + field name).
  std::string validate(const std::string& prefix = "") const;
};

// An inclusive rectangle of cells, [min_col, max_col] x [min_row, max_row]; empty when a min
// exceeds its max (the default).
struct CellBox {
  int min_col = 0;
  int min_row = 0;
  int max_col = -1;
  int max_row = -1;

  bool empty() const { return min_col > max_col || min_row > max_row; }
  bool contains(int col, int row) const {
    return col >= min_col && col <= max_col && row >= min_row && row <= max_row;
  }
  // Grows the box to contain the cell / the other box.
  void add(int col, int row);
  void add(const CellBox& other);
  // The box grown by `cells` on every side (empty stays empty).
  CellBox dilated(int cells) const;
  // The part of the box inside a width x height grid [0, width) x [0, height).
  CellBox clipped(int width, int height) const;
};

// How a LogOddsGrid may grow (growToInclude). The grid is never larger than max_width_cells x
// max_height_cells; each growth adds, on each side that needs it, what is needed plus
// max(margin_cells, a quarter of the current size along that axis), so a robot driving on
// copies each cell O(1) times on average.
struct GridGrowthOptions {
  int max_width_cells = 0;   // >= the grid's width
  int max_height_cells = 0;  // >= the grid's height
  int margin_cells = 0;      // >= 0
};

struct GridGrowth {
  bool grew = false;
  // The cells the grid moved by: old cell (c, r) is new cell (c + shift_cols, r + shift_rows).
  int shift_cols = 0;
  int shift_rows = 0;
  // The requested box did not fit within the maximum size: it is partly outside the grid.
  bool limited = false;
};

// Cells are addressed (col, row) as in OccupancyMap: row-major, row 0 at the origin (bottom),
// col along world x, row along world y. Every cell starts at log odds 0 and unobserved; a cell
// becomes observed on its first update(), so a cell whose updates cancel back to exactly 0 is
// still reported as known (free) by toOccupancyMap().
class LogOddsGrid {
 public:
  // `options` must be valid; throws std::invalid_argument with validate()'s message otherwise.
  explicit LogOddsGrid(const LogOddsGridOptions& options);

  int width() const { return options_.width_cells; }
  int height() const { return options_.height_cells; }
  double resolutionM() const { return options_.resolution_m; }
  double originXM() const { return options_.origin_x_m; }
  double originYM() const { return options_.origin_y_m; }
  const LogOddsGridOptions& options() const { return options_; }

  bool inBounds(int col, int row) const {
    return col >= 0 && row >= 0 && col < width() && row < height();
  }

  // The cell containing world point (x_m, y_m) (floor of the offset from the origin). Always
  // writes *col and *row (saturated to about +-2^30 for far or non-finite points, so they can be
  // used to clip lines); returns whether that cell is inside the grid. Points exactly on a
  // cell's lower/left edge belong to that cell.
  bool worldToCell(double x_m, double y_m, int* col, int* row) const;
  // World position (m) of the centre of cell (col, row); any col/row, in bounds or not.
  void cellToWorld(int col, int row, double* x_m, double* y_m) const;

  // Log odds of the cell; 0 outside the grid.
  float at(int col, int row) const { return inBounds(col, row) ? log_odds_[index(col, row)] : 0; }
  // Whether the cell has ever been updated; false outside the grid.
  bool observed(int col, int row) const { return inBounds(col, row) && observed_[index(col, row)]; }
  // Adds delta_log_odds to the cell, clamps it to [min_log_odds, max_log_odds] and marks it
  // observed. Returns false (and changes nothing) outside the grid or for a non-finite delta.
  bool update(int col, int row, float delta_log_odds);

  // The cells changed (by update() or assign()) since the last clearChangedCells(), as one
  // bounding box: consumers of the grid (the likelihood field) refresh only that region.
  // Growth shifts it with the cells.
  const CellBox& changedCells() const { return changed_; }
  void clearChangedCells() { changed_ = CellBox{}; }

  // Extends the grid so that it contains the cells of `box` (current cell coordinates, any
  // values, e.g. from worldToCell of far points) and as margin; limited by growth's maximum
  // size, in which case the grid grows as far as allowed towards the box and
  // GridGrowth::limited is set. Existing cells keep their world position and state: the
  // origin moves by whole cells. New cells are unobserved at log odds 0. Nothing happens when
  // the box is empty or already inside.
  GridGrowth growToInclude(const CellBox& box, const GridGrowthOptions& growth);

  // kUnknownCell for never-observed cells, kOccupiedCell for observed cells above
  // occupied_threshold, kFreeCell for the other observed cells. Same geometry, yaw 0.
  OccupancyMap toOccupancyMap() const;

  // The raw state, row-major (for persisting the map across a restart).
  const std::vector<float>& logOdds() const { return log_odds_; }
  const std::vector<uint8_t>& observedMask() const { return observed_; }
  // Replaces the whole state. False with *error (and nothing changed) when a size differs from
  // width * height, a log odds is not finite or outside [min_log_odds, max_log_odds], or a mask
  // value is not 0/1.
  bool assign(const std::vector<float>& log_odds, const std::vector<uint8_t>& observed,
              std::string* error);

 private:
  size_t index(int col, int row) const { return static_cast<size_t>(row) * width() + col; }

  LogOddsGridOptions options_;  // width, height and origin change when the grid grows
  CellBox changed_;
  std::vector<float> log_odds_;
  std::vector<uint8_t> observed_;  // 0/1 per cell; a separate array because 0 log odds is valid
};

}  // namespace mbot::common
