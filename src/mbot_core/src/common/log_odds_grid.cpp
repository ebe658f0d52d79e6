#include "mbot_core/common/log_odds_grid.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mbot::common {
namespace {

// Cell indices are saturated here so that int conversion is defined and line lengths between
// saturated ends still fit the 64-bit Bresenham arithmetic.
constexpr double kMaxCellIndex = 1 << 30;

int toCellIndex(double offset_cells) {
  if (std::isnan(offset_cells)) return static_cast<int>(-kMaxCellIndex);
  const double f = std::floor(offset_cells);
  return static_cast<int>(std::clamp(f, -kMaxCellIndex, kMaxCellIndex));
}

// One axis of growToInclude: the cells to add below / above [0, size) so that [lo, hi] fits,
// with a margin, within max_size cells.
void growAxis(int size, int lo, int hi, int margin, int max_size, int* add_lo, int* add_hi,
              bool* limited) {
  const int64_t need_lo = std::max<int64_t>(0, -static_cast<int64_t>(lo));
  const int64_t need_hi = std::max<int64_t>(0, static_cast<int64_t>(hi) - (size - 1));
  const int64_t budget = std::max(0, max_size - size);
  int64_t a = need_lo > 0 ? need_lo + margin : 0;
  int64_t b = need_hi > 0 ? need_hi + margin : 0;
  if (a + b > budget) {  // first drop the margins, then share what is left by need
    a = need_lo;
    b = need_hi;
    if (a + b > budget) {
      *limited = true;
      const int64_t share = need_lo + need_hi;
      a = budget * need_lo / share;
      b = budget - a;
    } else {
      const int64_t spare = budget - a - b;  // as much margin as fits, split evenly
      if (need_lo > 0 && need_hi > 0) {
        a += spare / 2;
        b += spare - spare / 2;
      } else if (need_lo > 0) {
        a += std::min<int64_t>(spare, margin);
      } else {
        b += std::min<int64_t>(spare, margin);
      }
    }
  }
  *add_lo = static_cast<int>(a);
  *add_hi = static_cast<int>(b);
}

}  // namespace

void CellBox::add(int col, int row) {
  if (empty()) {
    min_col = max_col = col;
    min_row = max_row = row;
    return;
  }
  min_col = std::min(min_col, col);
  max_col = std::max(max_col, col);
  min_row = std::min(min_row, row);
  max_row = std::max(max_row, row);
}

void CellBox::add(const CellBox& other) {
  if (other.empty()) return;
  add(other.min_col, other.min_row);
  add(other.max_col, other.max_row);
}

CellBox CellBox::dilated(int cells) const {
  if (empty()) return *this;
  auto sat = [](int64_t v) {
    return static_cast<int>(std::clamp<int64_t>(v, -(int64_t{1} << 30), int64_t{1} << 30));
  };
  return CellBox{sat(int64_t{min_col} - cells), sat(int64_t{min_row} - cells),
                 sat(int64_t{max_col} + cells), sat(int64_t{max_row} + cells)};
}

CellBox CellBox::clipped(int width, int height) const {
  CellBox b{std::max(min_col, 0), std::max(min_row, 0), std::min(max_col, width - 1),
            std::min(max_row, height - 1)};
  return b.empty() ? CellBox{} : b;
}

std::string LogOddsGridOptions::validate(const std::string& prefix) const {
  if (width_cells <= 0) return prefix + "width_cells must be > 0";
  if (height_cells <= 0) return prefix + "height_cells must be > 0";
  if (static_cast<int64_t>(width_cells) * height_cells > (int64_t{1} << 28)) {
    return prefix + "width_cells * height_cells must be <= 2^28";
  }
  if (!std::isfinite(resolution_m) || resolution_m <= 0.0) {
    return prefix + "resolution_m must be finite and > 0";
  }
  if (!std::isfinite(origin_x_m)) return prefix + "origin_x_m must be finite";
  if (!std::isfinite(origin_y_m)) return prefix + "origin_y_m must be finite";
  if (!std::isfinite(min_log_odds) || !std::isfinite(max_log_odds) ||
      !(min_log_odds < 0.0f && max_log_odds > 0.0f)) {
    return prefix + "min_log_odds/max_log_odds must be finite with min_log_odds < 0 < max_log_odds";
  }
  if (!(occupied_threshold >= min_log_odds && occupied_threshold < max_log_odds)) {
    return prefix + "occupied_threshold must be in [min_log_odds, max_log_odds)";
  }
  return "";
}

LogOddsGrid::LogOddsGrid(const LogOddsGridOptions& options) : options_(options) {
  const std::string error = options_.validate("LogOddsGridOptions.");
  if (!error.empty()) throw std::invalid_argument(error);
  const size_t n = static_cast<size_t>(options_.width_cells) * options_.height_cells;
  log_odds_.assign(n, 0.0f);
  observed_.assign(n, 0);
}

bool LogOddsGrid::assign(const std::vector<float>& log_odds, const std::vector<uint8_t>& observed,
                         std::string* error) {
  const size_t n = log_odds_.size();
  std::string why;
  if (log_odds.size() != n || observed.size() != n) {
    why = "grid state has " + std::to_string(log_odds.size()) + " log odds and " +
          std::to_string(observed.size()) + " observed flags for " + std::to_string(n) + " cells";
  } else {
    for (size_t i = 0; i < n && why.empty(); ++i) {
      const float l = log_odds[i];
      if (!std::isfinite(l) || l < options_.min_log_odds || l > options_.max_log_odds) {
        why = "cell " + std::to_string(i) + " has log odds " + std::to_string(l) + " outside [" +
              std::to_string(options_.min_log_odds) + ", " + std::to_string(options_.max_log_odds) +
              "]";
      } else if (observed[i] > 1) {
        why = "cell " + std::to_string(i) + " has observed flag " + std::to_string(observed[i]);
      }
    }
  }
  if (!why.empty()) {
    if (error) *error = why;
    return false;
  }
  log_odds_ = log_odds;
  observed_ = observed;
  changed_ = CellBox{0, 0, width() - 1, height() - 1};
  return true;
}

bool LogOddsGrid::worldToCell(double x_m, double y_m, int* col, int* row) const {
  *col = toCellIndex((x_m - options_.origin_x_m) / options_.resolution_m);
  *row = toCellIndex((y_m - options_.origin_y_m) / options_.resolution_m);
  return std::isfinite(x_m) && std::isfinite(y_m) && inBounds(*col, *row);
}

void LogOddsGrid::cellToWorld(int col, int row, double* x_m, double* y_m) const {
  *x_m = options_.origin_x_m + (col + 0.5) * options_.resolution_m;
  *y_m = options_.origin_y_m + (row + 0.5) * options_.resolution_m;
}

bool LogOddsGrid::update(int col, int row, float delta_log_odds) {
  if (!inBounds(col, row) || !std::isfinite(delta_log_odds)) return false;
  const size_t i = index(col, row);
  log_odds_[i] =
      std::clamp(log_odds_[i] + delta_log_odds, options_.min_log_odds, options_.max_log_odds);
  observed_[i] = 1;
  changed_.add(col, row);
  return true;
}

GridGrowth LogOddsGrid::growToInclude(const CellBox& box, const GridGrowthOptions& growth) {
  GridGrowth out;
  if (box.empty() || (inBounds(box.min_col, box.min_row) && inBounds(box.max_col, box.max_row))) {
    return out;
  }
  const int margin = std::max(0, growth.margin_cells);
  int left = 0, right = 0, bottom = 0, top = 0;
  growAxis(width(), box.min_col, box.max_col, std::max(margin, width() / 4), growth.max_width_cells,
           &left, &right, &out.limited);
  growAxis(height(), box.min_row, box.max_row, std::max(margin, height() / 4),
           growth.max_height_cells, &bottom, &top, &out.limited);
  // Keep the grid under validate()'s cell limit even with a generous maximum.
  const int64_t new_w = int64_t{width()} + left + right;
  const int64_t new_h = int64_t{height()} + bottom + top;
  if (new_w * new_h > (int64_t{1} << 28) || (left | right | bottom | top) == 0) {
    out.limited = out.limited || new_w * new_h > (int64_t{1} << 28);
    return out;
  }
  std::vector<float> log_odds(static_cast<size_t>(new_w * new_h), 0.0f);
  std::vector<uint8_t> observed(static_cast<size_t>(new_w * new_h), 0);
  for (int row = 0; row < height(); ++row) {
    const size_t from = index(0, row);
    const size_t to = static_cast<size_t>(row + bottom) * new_w + left;
    std::copy_n(log_odds_.begin() + from, width(), log_odds.begin() + to);
    std::copy_n(observed_.begin() + from, width(), observed.begin() + to);
  }
  log_odds_.swap(log_odds);
  observed_.swap(observed);
  options_.width_cells = static_cast<int>(new_w);
  options_.height_cells = static_cast<int>(new_h);
  // Whole cells: the old cells' corners stay where they were (up to the sum's rounding).
  options_.origin_x_m -= left * options_.resolution_m;
  options_.origin_y_m -= bottom * options_.resolution_m;
  if (!changed_.empty()) {
    changed_ = CellBox{changed_.min_col + left, changed_.min_row + bottom, changed_.max_col + left,
                       changed_.max_row + bottom};
  }
  out.grew = true;
  out.shift_cols = left;
  out.shift_rows = bottom;
  return out;
}

OccupancyMap LogOddsGrid::toOccupancyMap() const {
  OccupancyMap map;
  map.width = options_.width_cells;
  map.height = options_.height_cells;
  map.resolution_m = options_.resolution_m;
  map.origin_x_m = options_.origin_x_m;
  map.origin_y_m = options_.origin_y_m;
  map.origin_yaw_rad = 0.0;
  map.cells.resize(log_odds_.size());
  for (size_t i = 0; i < log_odds_.size(); ++i) {
    if (!observed_[i]) {
      map.cells[i] = kUnknownCell;
    } else {
      map.cells[i] = log_odds_[i] > options_.occupied_threshold ? kOccupiedCell : kFreeCell;
    }
  }
  return map;
}

}  // namespace mbot::common
