#include "mbot_core/slam/sensor_model.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "mbot_core/common/distance_transform.h"

namespace mbot::slam {
namespace {

bool finitePositive(double v) { return std::isfinite(v) && v > 0.0; }

// Whether the table of `field` was built for exactly this grid's geometry.
bool sameGeometry(const LikelihoodField& field, const common::LogOddsGrid& grid) {
  return field.hasMap() && field.width() == grid.width() && field.height() == grid.height() &&
         field.resolutionM() == grid.resolutionM() && field.origin().x == grid.originXM() &&
         field.origin().y == grid.originYM() && field.origin().theta == 0.0;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

std::string SimplifiedLikelihoodFieldOptions::validate(const std::string& prefix) const {
  if (!(std::isfinite(zeta) && zeta >= 0.0 && zeta <= 1.0)) {
    return prefix + "zeta must be in [0, 1]";
  }
  if (!finitePositive(temperature)) return prefix + "temperature must be finite and > 0";
  if (!finitePositive(known_map_occupied_log_odds)) {
    return prefix + "known_map_occupied_log_odds must be finite and > 0";
  }
  return rays.validate(prefix + "rays.");
}

SimplifiedLikelihoodField::SimplifiedLikelihoodField(
    const SimplifiedLikelihoodFieldOptions& options)
    : options_(options) {
  const std::string error = options_.validate("SimplifiedLikelihoodFieldOptions.");
  if (!error.empty()) throw std::invalid_argument(error);
  setRayOptions(options_.rays);
}

template <typename LogOddsAt>
void SimplifiedLikelihoodField::buildTable(int width, int height, double resolution_m,
                                           const geometry::Pose2D& origin,
                                           const LogOddsAt& log_odds_at) {
  resetGeometry(width, height, resolution_m, origin, 0.0f);
  fillTable(common::CellBox{0, 0, width - 1, height - 1}, log_odds_at);
}

template <typename LogOddsAt>
void SimplifiedLikelihoodField::fillTable(const common::CellBox& cells,
                                          const LogOddsAt& log_odds_at) {
  const float zeta = static_cast<float>(options_.zeta);
  const float inv_t = static_cast<float>(1.0 / options_.temperature);
  for (int row = cells.min_row; row <= cells.max_row; ++row) {
    for (int col = cells.min_col; col <= cells.max_col; ++col) {
      // Algorithm 2: the cell itself, else its (+1, +1) neighbour, else its (-1, -1) one.
      float q = 0.0f;
      const float h = log_odds_at(col, row);
      if (h > 0.0f) {
        q = h;
      } else {
        const float up = log_odds_at(col + 1, row + 1);
        if (up > 0.0f) {
          q = zeta * up;
        } else {
          const float down = log_odds_at(col - 1, row - 1);
          if (down > 0.0f) q = zeta * down;
        }
      }
      setCell(col, row, q * inv_t);
    }
  }
}

void SimplifiedLikelihoodField::setMap(const common::LogOddsGrid& grid) {
  // LogOddsGrid::at() is 0 outside the grid: a missing neighbour contributes nothing.
  buildTable(grid.width(), grid.height(), grid.resolutionM(),
             geometry::Pose2D{grid.originXM(), grid.originYM(), 0.0},
             [&grid](int col, int row) { return grid.at(col, row); });
  from_grid_ = true;
}

void SimplifiedLikelihoodField::updateMap(const common::LogOddsGrid& grid,
                                          const common::CellBox& changed) {
  if (!from_grid_ || !sameGeometry(*this, grid)) {
    setMap(grid);
    return;
  }
  // A cell's entry reads the cell and its (+1, +1) and (-1, -1) neighbours.
  const common::CellBox cells = changed.dilated(1).clipped(grid.width(), grid.height());
  if (cells.empty()) return;
  fillTable(cells, [&grid](int col, int row) { return grid.at(col, row); });
}

void SimplifiedLikelihoodField::setMap(const common::OccupancyMap& map) {
  const float occupied = static_cast<float>(options_.known_map_occupied_log_odds);
  buildTable(
      map.width, map.height, map.resolution_m,
      geometry::Pose2D{map.origin_x_m, map.origin_y_m, map.origin_yaw_rad},
      [&map, occupied](int col, int row) { return map.at(col, row) >= 50 ? occupied : 0.0f; });
  from_grid_ = false;
}

// ---------------------------------------------------------------------------------------------

std::string GaussianLikelihoodFieldOptions::validate(const std::string& prefix) const {
  if (!finitePositive(sigma_hit_m)) return prefix + "sigma_hit_m must be finite and > 0";
  if (!finitePositive(z_hit)) return prefix + "z_hit must be finite and > 0";
  if (!finitePositive(z_rand)) return prefix + "z_rand must be finite and > 0";
  if (!finitePositive(range_max_m)) return prefix + "range_max_m must be finite and > 0";
  if (!finitePositive(max_dist_m)) return prefix + "max_dist_m must be finite and > 0";
  if (occupied_min_value < 1 || occupied_min_value > 100) {
    return prefix + "occupied_min_value must be in [1, 100]";
  }
  return rays.validate(prefix + "rays.");
}

GaussianLikelihoodField::GaussianLikelihoodField(const GaussianLikelihoodFieldOptions& options)
    : options_(options) {
  const std::string error = options_.validate("GaussianLikelihoodFieldOptions.");
  if (!error.empty()) throw std::invalid_argument(error);
  setRayOptions(options_.rays);
}

void GaussianLikelihoodField::setMap(const common::OccupancyMap& map) {
  const size_t n = static_cast<size_t>(std::max(map.width, 0)) * std::max(map.height, 0);
  occupied_scratch_.resize(n);
  for (size_t i = 0; i < n && i < map.cells.size(); ++i) {
    occupied_scratch_[i] = map.cells[i] >= options_.occupied_min_value ? 1 : 0;
  }
  buildTable(map.width, map.height, map.resolution_m,
             geometry::Pose2D{map.origin_x_m, map.origin_y_m, map.origin_yaw_rad});
  from_grid_ = false;
}

void GaussianLikelihoodField::setMap(const common::LogOddsGrid& grid) {
  const int w = grid.width();
  const int h = grid.height();
  const float threshold = grid.options().occupied_threshold;
  occupied_scratch_.resize(static_cast<size_t>(w) * h);
  for (int row = 0; row < h; ++row) {
    for (int col = 0; col < w; ++col) {
      occupied_scratch_[static_cast<size_t>(row) * w + col] =
          grid.observed(col, row) && grid.at(col, row) > threshold ? 1 : 0;
    }
  }
  buildTable(w, h, grid.resolutionM(), geometry::Pose2D{grid.originXM(), grid.originYM(), 0.0});
  from_grid_ = true;
}

void GaussianLikelihoodField::updateMap(const common::LogOddsGrid& grid,
                                        const common::CellBox& changed) {
  if (!from_grid_ || !sameGeometry(*this, grid) ||
      squared_distance_.size() != occupied_scratch_.size()) {
    setMap(grid);
    return;
  }
  const int w = grid.width();
  const int h = grid.height();
  const common::CellBox cells = changed.clipped(w, h);
  if (cells.empty()) return;
  const float threshold = grid.options().occupied_threshold;
  for (int row = cells.min_row; row <= cells.max_row; ++row) {
    for (int col = cells.min_col; col <= cells.max_col; ++col) {
      occupied_scratch_[static_cast<size_t>(row) * w + col] =
          grid.observed(col, row) && grid.at(col, row) > threshold ? 1 : 0;
    }
  }
  // A capped distance changes only within cap cells of a changed cell, and every occupied cell
  // within cap of those lies in the window: the window's transform is exact there.
  const int cap = cap_cells_;
  const common::CellBox out = cells.dilated(cap).clipped(w, h);
  const common::CellBox win = cells.dilated(2 * cap).clipped(w, h);
  const int ww = win.max_col - win.min_col + 1;
  const int wh = win.max_row - win.min_row + 1;
  window_occupied_.resize(static_cast<size_t>(ww) * wh);
  for (int row = 0; row < wh; ++row) {
    const unsigned char* from =
        &occupied_scratch_[static_cast<size_t>(row + win.min_row) * w + win.min_col];
    std::copy_n(from, ww, window_occupied_.begin() + static_cast<size_t>(row) * ww);
  }
  const std::vector<float> d2 = common::squaredDistanceTransform(window_occupied_, ww, wh, cap);
  for (int row = out.min_row; row <= out.max_row; ++row) {
    const float* src = d2.data() + static_cast<size_t>(row - win.min_row) * ww;
    float* dst = &squared_distance_[static_cast<size_t>(row) * w];
    for (int col = out.min_col; col <= out.max_col; ++col) {
      const float v = src[col - win.min_col];
      dst[col] = v;
      setCell(col, row, lut_[static_cast<size_t>(v)]);
    }
  }
}

int GaussianLikelihoodField::capCells(double resolution_m) const {
  const double max_dist_cells = options_.max_dist_m / resolution_m;
  const double edge = options_.distance_to_cell_edge ? 0.5 : 0.0;
  return static_cast<int>(std::min(std::ceil(max_dist_cells + edge), 1024.0));
}

void GaussianLikelihoodField::buildTable(int width, int height, double resolution_m,
                                         const geometry::Pose2D& origin) {
  // Cells beyond the cap are all scored at max_dist_m (cap at most 1024 cells, so the lookup
  // table below stays small).
  // (One cell more when distances are measured to the cell edge: the cap applies after the
  // half-cell subtraction.)
  const double edge = options_.distance_to_cell_edge ? 0.5 : 0.0;
  const int cap_cells = capCells(resolution_m);
  cap_cells_ = cap_cells;
  squared_distance_ = common::squaredDistanceTransform(occupied_scratch_, width, height, cap_cells);

  const double z_rand_term = options_.z_rand / options_.range_max_m;
  const double inv_two_sigma2 = 1.0 / (2.0 * options_.sigma_hit_m * options_.sigma_hit_m);
  auto value = [&](double d2_cells) {
    const double d =
        std::min(std::max(0.0, std::sqrt(d2_cells) - edge) * resolution_m, options_.max_dist_m);
    return static_cast<float>(
        std::log(options_.z_hit * std::exp(-d * d * inv_two_sigma2) + z_rand_term));
  };
  // The squared distances are integers <= cap^2: one log/exp per distinct value.
  const size_t lut_size = static_cast<size_t>(cap_cells) * cap_cells + 1;
  lut_.resize(lut_size);
  for (size_t i = 0; i < lut_size; ++i) lut_[i] = value(static_cast<double>(i));

  resetGeometry(width, height, resolution_m, origin, static_cast<float>(std::log(z_rand_term)));
  for (int row = 0; row < height; ++row) {
    const float* d2 = &squared_distance_[static_cast<size_t>(row) * width];
    for (int col = 0; col < width; ++col) {
      setCell(col, row, lut_[static_cast<size_t>(d2[col])]);
    }
  }
}

double GaussianLikelihoodField::distanceM(int col, int row) const {
  if (col < 0 || row < 0 || col >= width() || row >= height() || squared_distance_.empty()) {
    return options_.max_dist_m;
  }
  const double d2 = squared_distance_[static_cast<size_t>(row) * width() + col];
  return std::min(std::sqrt(d2) * resolutionM(), options_.max_dist_m);
}

}  // namespace mbot::slam
