// The two MCL sensor models. Both are LikelihoodField lookup tables (likelihood_field.h), so a
// particle's scan log-likelihood is a sum of one table value per used hit ray; they differ only
// in how setMap() fills the table.
#pragma once

#include <string>
#include <vector>

#include "mbot_core/common/log_odds_grid.h"
#include "mbot_core/common/occupancy_map.h"
#include "mbot_core/slam/likelihood_field.h"

namespace mbot::slam {

// ---------------------------------------------------------------------------------------------
// Simplified likelihood field, seed report Algorithm 2, over a LogOddsGrid (log odds H):
//   q_ray = H(c)                 if H(c) > 0
//         = zeta * H(c + (1, 1)) else if H(c + (1, 1)) > 0    (one cell up-right, diagonal)
//         = zeta * H(c - (1, 1)) else if H(c - (1, 1)) > 0    (one cell down-left)
//         = 0                    otherwise
// and the seed's scan score is q = sum of q_ray. Weight choice (ours): the per-ray
// log-likelihood is q_ray / temperature, so a particle's likelihood is exp(q / temperature).
// The seed used q itself as the (linear) weight, which barely separates good from bad poses;
// exp(q) (temperature 1) over 360 rays would be so peaked that one particle takes all the
// weight. Unknown cells have log odds 0 and score 0, like free cells; so do points off the map.
struct SimplifiedLikelihoodFieldOptions {
  double zeta = 0.5;         // weight of a diagonal neighbour's log odds, in [0, 1]
  double temperature = 8.0;  // log odds per nat of log-likelihood, > 0
  // setMap(OccupancyMap): log odds given to occupied cells (value >= 50) of a known map, > 0.
  double known_map_occupied_log_odds = 3.5;
  RaySelectionOptions rays;

  std::string validate(const std::string& prefix = "") const;
};

class SimplifiedLikelihoodField : public LikelihoodField {
 public:
  // `options` must be valid; throws std::invalid_argument with validate()'s message otherwise.
  explicit SimplifiedLikelihoodField(const SimplifiedLikelihoodFieldOptions& options);

  const SimplifiedLikelihoodFieldOptions& options() const { return options_; }

  // Rebuilds the whole table from the grid (one pass, O(cells)).
  void setMap(const common::LogOddsGrid& grid);
  // After the grid's cells in `changed` (e.g. grid.changedCells()) changed: refreshes only the
  // table entries they affect (changed dilated by one cell), with the same result as
  // setMap(grid). A full setMap(grid) when the table was not built from a grid of this
  // geometry (first map, a known map, a grown grid).
  void updateMap(const common::LogOddsGrid& grid, const common::CellBox& changed);
  // A known map: cells with value >= 50 have log odds known_map_occupied_log_odds, others 0.
  void setMap(const common::OccupancyMap& map);

  // The seed's raw score q of Algorithm 2 (sum of q_ray), i.e. logLikelihood * temperature.
  double score(const PreparedScan& scan, const geometry::Pose2D& pose) const {
    return logLikelihood(scan, pose) * options_.temperature;
  }

 private:
  template <typename LogOddsAt>
  void buildTable(int width, int height, double resolution_m, const geometry::Pose2D& origin,
                  const LogOddsAt& log_odds_at);
  template <typename LogOddsAt>
  void fillTable(const common::CellBox& cells, const LogOddsAt& log_odds_at);

  const SimplifiedLikelihoodFieldOptions options_;
  bool from_grid_ = false;  // the table was built from a LogOddsGrid (not a known map)
};

// ---------------------------------------------------------------------------------------------
// Gaussian likelihood field (Thrun, Probabilistic Robotics Table 6.3
// likelihood_field_range_finder_model, as ROS amcl's "likelihood_field"): per end point
//   log(z_hit * exp(-d^2 / (2 sigma_hit^2)) + z_rand / range_max_m)
// with d = min(distance from the cell's centre to the nearest occupied cell's centre,
// max_dist_m) from an exact Euclidean distance transform. Like amcl the Gaussian is not
// normalized (its peak is z_hit). Points off the map get log(z_rand / range_max_m). Unknown
// cells are treated as free (scored by their distance to the nearest occupied cell).
struct GaussianLikelihoodFieldOptions {
  double sigma_hit_m = 0.1;   // > 0; typically 0.05 .. 0.2
  double z_hit = 0.9;         // > 0
  double z_rand = 0.1;        // > 0 (keeps every term finite)
  double range_max_m = 12.0;  // the laser's maximum range (RPLidar A1), > 0
  double max_dist_m = 1.0;    // distance cap, > 0
  // setMap(OccupancyMap): cells with value >= occupied_min_value are occupied, in [1, 100].
  int occupied_min_value = 50;
  // true: d is measured to the nearest occupied cell's edge (the centre distance minus half a
  // cell, at least 0) rather than its centre, so an end point on a wall face (where a laser
  // return lies) scores close to the peak instead of half a cell off it.
  bool distance_to_cell_edge = false;
  RaySelectionOptions rays;

  std::string validate(const std::string& prefix = "") const;
};

class GaussianLikelihoodField : public LikelihoodField {
 public:
  // `options` must be valid; throws std::invalid_argument with validate()'s message otherwise.
  explicit GaussianLikelihoodField(const GaussianLikelihoodFieldOptions& options);

  const GaussianLikelihoodFieldOptions& options() const { return options_; }

  // Occupied: value >= occupied_min_value (unknown -1 is not). Any origin yaw.
  void setMap(const common::OccupancyMap& map);
  // Occupied: observed cells with log odds > the grid's occupied_threshold (as toOccupancyMap).
  void setMap(const common::LogOddsGrid& grid);
  // After the grid's cells in `changed` changed: recomputes the distance transform and table
  // only where they can matter (changed dilated by the distance cap, from a window dilated by
  // twice the cap), exactly equal to setMap(grid). A full setMap(grid) when the table was not
  // built from a grid of this geometry. Cost O(window) instead of O(cells).
  void updateMap(const common::LogOddsGrid& grid, const common::CellBox& changed);

  // Distance (m, capped at max_dist_m) from cell (col, row) to the nearest occupied cell, from
  // the last setMap(); max_dist_m outside the map.
  double distanceM(int col, int row) const;

 private:
  void buildTable(int width, int height, double resolution_m, const geometry::Pose2D& origin);
  // The distance cap (cells) of buildTable and its per-distance table values.
  int capCells(double resolution_m) const;

  const GaussianLikelihoodFieldOptions options_;
  bool from_grid_ = false;  // the table was built from a LogOddsGrid (not a known map)
  int cap_cells_ = 0;
  std::vector<unsigned char> window_occupied_;  // updateMap scratch
  std::vector<unsigned char> occupied_scratch_;
  std::vector<float> squared_distance_;  // cells^2, from the last setMap()
  std::vector<float> lut_;               // table value per integer squared distance
};

}  // namespace mbot::slam
