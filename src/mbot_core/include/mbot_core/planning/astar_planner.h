// A* on an obstacle distance grid (seed report II-C, Algorithm 3), 8-connected.
//
// Moves: the 4 cardinal moves (length 1 cell) and the 4 diagonal moves (sqrt 2 cells); a
// diagonal move needs both cardinal cells beside it passable (no corner cutting), as in the
// Moving AI benchmarks. A cell is passable when it is on the map, not an obstacle, and its
// obstacle distance d (m, between cell centres, see ObstacleDistanceGrid) is >= min_clearance_m.
//
// Cost of a move from cell a to cell b, in metres:
//   step_m * (1 + (penalty(a) + penalty(b)) / 2),      step_m = 1 or sqrt 2 times the resolution
//   penalty(d) = cost_weight * ((min_clearance_m + cost_band_m - d) / cost_band_m)^cost_exponent
//                for min_clearance_m <= d < min_clearance_m + cost_band_m, else 0
// i.e. travelling one metre at the edge of the clearance costs (1 + cost_weight) m, falling to
// 1 m at the far edge of the band (BotLab's distance cost, normalised to the band so the weight
// has no units). The heuristic is the octile distance times the resolution times (1 + the
// smallest penalty of any passable cell): every move costs at least that, so it is admissible
// and consistent and the returned path has minimum cost.
// With cost_weight = 0 (or cost_band_m = 0) and min_clearance_m = 0 (pureGrid()) the cost is
// the octile path length and the path is a shortest 8-connected path.
//
// How it is fast (README "Navigation and exploration" has the numbers): the search runs on
// integer costs (2^24 units per straight move, so the path found is optimal within ~1e-7
// relative of the double formula above, and PlanResult::cost is recomputed in double from it);
// the open list is a circular bucket queue over the window of keys a consistent heuristic
// allows (O(1) push and pop, ties to the newest entry; an entry carries its node's parent move
// and the moves it will try, so a pop reads no other cell first); the per-cell state is 8 bytes (a
// search stamp and g in one word, nothing cleared between plans) beside a static byte of
// allowed moves; and a node does not retry the neighbours its parent reached more cheaply
// (uniform costs: all of them; cost band: those one straight move from the parent, which never
// cost more). A plan allocates only its result.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "mbot_core/planning/obstacle_distance_grid.h"

namespace mbot::planning {

struct Cell {
  int col = 0;
  int row = 0;
  bool operator==(const Cell& o) const { return col == o.col && row == o.row; }
  bool operator!=(const Cell& o) const { return !(*this == o); }
};

struct WorldPoint {
  double x_m = 0.0;  // map frame
  double y_m = 0.0;
};

enum class PlanStatus {
  kOk,
  kStartInObstacle,  // start cell is an obstacle or closer than min_clearance_m to one
  kGoalInObstacle,   // same for the goal
  kStartOffMap,
  kGoalOffMap,
  kUnreachable,  // the whole component of the start was searched without reaching the goal
  kTimedOut,     // max_expansions nodes were expanded without reaching the goal
};
// "ok", "start_in_obstacle", "goal_in_obstacle", "start_off_map", "goal_off_map",
// "unreachable", "timed_out".
const char* toString(PlanStatus status);

struct AStarOptions {
  // Robot radius plus margin: cells closer than this to an obstacle are impassable (>= 0).
  double min_clearance_m = 0.1;
  // Width of the band beyond the clearance where moving costs extra (>= 0; 0 = no band).
  double cost_band_m = 0.15;
  // Extra cost per metre at the clearance edge (>= 0; 0 = no obstacle cost).
  double cost_weight = 3.0;
  // Shape of the extra cost across the band (> 0; 1 = linear, 2 = quadratic).
  double cost_exponent = 2.0;
  // Plan budget: after this many node expansions without reaching the goal the plan returns
  // kTimedOut (0 = no limit). A time budget converts to this outside the planner (no clocks).
  int max_expansions = 0;

  // No obstacle cost, no clearance: only obstacle cells are impassable; cost = octile length.
  static AStarOptions pureGrid();

  // Empty when valid, else a message naming the first bad field (prefix + field name).
  std::string validate(const std::string& prefix = "") const;
};

struct PlanResult {
  PlanStatus status = PlanStatus::kUnreachable;
  std::string message;  // empty on kOk, else why (with the cells involved)
  // Start to goal inclusive, every consecutive pair one 8-connected move; empty unless kOk.
  std::vector<Cell> cells;
  std::vector<WorldPoint> points;  // the cells' centres in the map frame (m)
  double cost = 0.0;               // the path cost (m, see the header comment); 0 unless kOk
  double length_m = 0.0;           // geometric length of the cell path (m)
  int nodes_expanded = 0;          // nodes taken off the open list and expanded
  bool ok() const { return status == PlanStatus::kOk; }
};

// Whether cell (col, row) is passable with the given clearance (the rule in the header comment;
// a 1e-6 m tolerance absorbs float rounding of the distances).
inline bool isPassable(const ObstacleDistanceGrid& grid, int col, int row, double min_clearance_m) {
  return !grid.isObstacle(col, row) &&
         static_cast<double>(grid.distanceM(col, row)) + 1e-6 >= min_clearance_m;
}

class AStarPlanner {
 public:
  // `options` must be valid; throws std::invalid_argument with validate()'s message otherwise.
  explicit AStarPlanner(const AStarOptions& options = {});

  const AStarOptions& options() const { return options_; }

  // Takes the grid geometry and precomputes the per-cell move costs (O(cells)); call again
  // whenever the map changes. The planner keeps no reference to `grid`.
  void setGrid(const ObstacleDistanceGrid& grid);
  bool hasGrid() const { return width_ > 0 && height_ > 0; }

  // Minimum-cost path between two cells. Checks, in this order: start off the map, goal off
  // the map, start impassable, goal impassable; start == goal gives kOk with a one-cell path.
  // Without a grid every cell is off the map. The node arrays are kept between calls: after
  // the first plan on a grid a plan allocates only its result (and the open list if it grows).
  // Among equal-cost paths the one returned may differ from other planners' (ties go to the
  // node pushed last).
  PlanResult plan(const Cell& start, const Cell& goal);
  // The same between world points (map frame, m), each taken to the cell containing it.
  PlanResult plan(const WorldPoint& start, const WorldPoint& goal);

  // Grid geometry of the last setGrid() (for world <-> cell conversion).
  bool worldToCell(const WorldPoint& p, Cell* cell) const;
  WorldPoint cellToWorld(const Cell& cell) const;

 private:
  // The search in fixed point: every cost is an integer number of "units", 2^unit_shift_ per
  // straight move without penalty (unit_shift_ = 24 unless the map or the penalties are huge,
  // see setGrid(): every path cost must fit 47 bits). A straight move costs straight_units_ +
  // q(a) + q(b), a diagonal diag_units_ + ((q(a) + q(b)) * diag_units_ >> unit_shift_), with
  // q = round(half penalty * 2^unit_shift_): each move within 1.5 units of its exact cost, so
  // the path found is optimal within ~1e-7 relative, and the octile heuristic in the same
  // integers (over the map's cheapest straight and diagonal moves) is exactly consistent,
  // which the bucket queue below needs. PlanResult::cost is the returned path's cost
  // recomputed in double from the header formula.
  template <bool kBand>
  void search(int32_t start_i, int32_t goal_i, int goal_col, int goal_row, int* expanded,
              bool* found, bool* timed_out);

  PlanResult fail(PlanStatus status, const std::string& message) const;

  const AStarOptions options_;
  int width_ = 0;
  int height_ = 0;
  double resolution_m_ = 1.0;
  double origin_x_m_ = 0.0;
  double origin_y_m_ = 0.0;
  double cos_yaw_ = 1.0;
  double sin_yaw_ = 0.0;
  bool use_band_ = false;
  // row = (index * row_magic_) >> row_shift_ for every cell index (no division per expansion).
  uint64_t row_magic_ = 1;
  int row_shift_ = 0;  // some passable cell has a penalty > 0
  int unit_shift_ = 24;
  uint64_t straight_units_ = 0;  // one straight move without penalty
  uint64_t diag_units_ = 0;      // round(sqrt 2 * straight_units_)
  // Heuristic per cell of octile distance: the cheapest straight and diagonal move of the map.
  uint64_t h_straight_ = 0;
  uint64_t h_diag_ = 0;
  // Per cell: the obstacle penalty (>= 0), or a negative value when impassable.
  std::vector<float> penalty_;
  // Per cell: bit k set when move k leads to a passable in-map cell without cutting a corner
  // (0 for impassable cells, so the search needs no bounds checks).
  std::vector<uint8_t> moves_;
  // Per cell: the move that reached it in the last search (parent = cell - offset of it).
  std::vector<uint8_t> parent_move_;
  // Per cell: q (see above; read only in the cost-band search).
  std::vector<uint32_t> q_;
  // Per cell search state, 8 bytes: stamp << 48 | g. Valid only when the stamp is
  // 2 * search_id_ (open) or 2 * search_id_ + 1 (closed), so nothing is cleared per plan (all
  // stamps are reset once every 32767 plans); older stamps are smaller, so "closed" is
  // state >= the closed tag and "not yet reached in this search" state < the open tag.
  std::vector<uint64_t> state_;
  uint32_t search_id_ = 0;

  // Open list: a circular bucket queue over the keys f = g + h. With a consistent heuristic a
  // pushed key lies in [last popped, last popped + window_units_) (the child of the node just
  // popped costs at most one move more in g and one heuristic move more in h), so
  // buckets_.size() buckets of 2^bucket_shift_ units each (together wider than the window) hold
  // every open key without two ranges sharing a bucket. The bucket of the last popped key
  // (the current one) is kept sorted (key descending, push order kept among equal keys) and
  // popped from the back: exact minimum first, ties to the newest entry (the deeper node); an entry
  // for a later bucket is only appended, and its bucket is sorted when it becomes the current one.
  // Stale entries (a node reached again more cheaply) are dropped when popped: their node is
  // closed by then.
  // Beside the key and the cell, what the node does when popped for this entry (the entry of
  // its final g, the others being stale): its parent move and the moves it tries (its allowed
  // moves less those pruned for that parent), fixed at the push so that a pop reads no other
  // cell before the neighbours.
  struct OpenEntry {
    uint64_t key;
    int32_t index;
    uint8_t todo;
    uint8_t move;  // 8 = none (the start)
  };
  std::vector<std::vector<OpenEntry>> buckets_;
  std::vector<OpenEntry> scratch_;     // for sorting a bucket
  std::vector<uint64_t> bucket_bits_;  // bit b set: bucket b (not the current one) not empty
  int bucket_shift_ = 0;
  uint64_t window_units_ = 0;
};

}  // namespace mbot::planning
