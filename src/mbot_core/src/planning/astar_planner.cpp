#include "mbot_core/planning/astar_planner.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace mbot::planning {
namespace {

constexpr double kSqrt2 = 1.41421356237309504880;

// Moves: 0..3 cardinal (E, N, W, S), 4..7 diagonal (NE, NW, SW, SE). Diagonal 4 + a needs the
// cardinal cells a and (a + 1) % 4 beside it (no corner cutting).
constexpr int kDc[8] = {1, 0, -1, 0, 1, -1, -1, 1};
constexpr int kDr[8] = {0, 1, 0, -1, 1, 1, -1, -1};

// Octile distance in cells.
double octile(int dc, int dr) {
  const int a = std::abs(dc);
  const int b = std::abs(dr);
  const int lo = std::min(a, b);
  const int hi = std::max(a, b);
  return (hi - lo) + kSqrt2 * lo;
}

std::string cellText(const Cell& c) {
  return "(" + std::to_string(c.col) + ", " + std::to_string(c.row) + ")";
}

std::string numText(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3f", v);
  return buf;
}

}  // namespace

const char* toString(PlanStatus status) {
  switch (status) {
    case PlanStatus::kOk:
      return "ok";
    case PlanStatus::kStartInObstacle:
      return "start_in_obstacle";
    case PlanStatus::kGoalInObstacle:
      return "goal_in_obstacle";
    case PlanStatus::kStartOffMap:
      return "start_off_map";
    case PlanStatus::kGoalOffMap:
      return "goal_off_map";
    case PlanStatus::kUnreachable:
      return "unreachable";
    case PlanStatus::kTimedOut:
      return "timed_out";
  }
  return "unknown";
}

AStarOptions AStarOptions::pureGrid() {
  AStarOptions o;
  o.min_clearance_m = 0.0;
  o.cost_band_m = 0.0;
  o.cost_weight = 0.0;
  return o;
}

std::string AStarOptions::validate(const std::string& prefix) const {
  if (!std::isfinite(min_clearance_m) || min_clearance_m < 0.0) {
    return prefix + "min_clearance_m must be finite and >= 0";
  }
  if (!std::isfinite(cost_band_m) || cost_band_m < 0.0) {
    return prefix + "cost_band_m must be finite and >= 0";
  }
  if (!std::isfinite(cost_weight) || cost_weight < 0.0) {
    return prefix + "cost_weight must be finite and >= 0";
  }
  if (!std::isfinite(cost_exponent) || cost_exponent <= 0.0) {
    return prefix + "cost_exponent must be finite and > 0";
  }
  if (max_expansions < 0) return prefix + "max_expansions must be >= 0 (0 = no limit)";
  return "";
}

AStarPlanner::AStarPlanner(const AStarOptions& options) : options_(options) {
  const std::string error = options_.validate("AStarOptions.");
  if (!error.empty()) throw std::invalid_argument(error);
}

void AStarPlanner::setGrid(const ObstacleDistanceGrid& grid) {
  width_ = grid.width();
  height_ = grid.height();
  resolution_m_ = grid.resolutionM();
  origin_x_m_ = grid.originXM();
  origin_y_m_ = grid.originYM();
  cos_yaw_ = std::cos(grid.originYawRad());
  sin_yaw_ = std::sin(grid.originYawRad());

  const size_t n = static_cast<size_t>(width_) * static_cast<size_t>(height_);
  penalty_.resize(n);
  const double clear = options_.min_clearance_m;
  const double band = options_.cost_band_m;
  const bool use_band = band > 0.0 && options_.cost_weight > 0.0;
  float min_penalty = 1e31f;
  for (int row = 0; row < height_; ++row) {
    for (int col = 0; col < width_; ++col) {
      const size_t i = static_cast<size_t>(row) * width_ + col;
      if (!isPassable(grid, col, row, clear)) {
        penalty_[i] = -1.0f;
        continue;
      }
      const double excess = grid.distanceM(col, row) - clear;  // >= -1e-6
      double p = 0.0;
      if (use_band && excess < band) {
        const double x = std::min(1.0, (band - std::max(0.0, excess)) / band);
        p = options_.cost_weight * std::pow(x, options_.cost_exponent);
      }
      penalty_[i] = static_cast<float>(p);
      min_penalty = std::min(min_penalty, penalty_[i]);
    }
  }
  // Every move costs at least its length times (1 + the smallest penalty of the map): scaling
  // the octile heuristic by it keeps it admissible and consistent, and much tighter where all
  // corridors lie inside the cost band (a maze of narrow corridors).
  heuristic_per_cell_m_ = resolution_m_ * (1.0 + (min_penalty < 1e30f ? min_penalty : 0.0f));
  if (nodes_.size() != n) {  // a new size invalidates every stamp
    nodes_.assign(n, Node{0.0, -1, 0, 0.0f, 0});
    search_id_ = 0;
  }
  auto passable = [this](int col, int row) {
    return col >= 0 && row >= 0 && col < width_ && row < height_ &&
           penalty_[static_cast<size_t>(row) * width_ + col] >= 0.0f;
  };
  for (int row = 0; row < height_; ++row) {
    for (int col = 0; col < width_; ++col) {
      Node& node = nodes_[static_cast<size_t>(row) * width_ + col];
      node.moves = 0;
      node.half_penalty = 0.5f * penalty_[static_cast<size_t>(row) * width_ + col];
      if (!passable(col, row)) continue;
      uint8_t m = 0;
      for (int k = 0; k < 4; ++k) {
        if (passable(col + kDc[k], row + kDr[k])) m |= static_cast<uint8_t>(1u << k);
      }
      for (int a = 0; a < 4; ++a) {
        const int k = 4 + a;
        const bool sides = (m >> a & 1u) && (m >> ((a + 1) % 4) & 1u);
        if (sides && passable(col + kDc[k], row + kDr[k])) m |= static_cast<uint8_t>(1u << k);
      }
      node.moves = m;
    }
  }
}

bool AStarPlanner::worldToCell(const WorldPoint& p, Cell* cell) const {
  const double dx = p.x_m - origin_x_m_;
  const double dy = p.y_m - origin_y_m_;
  const double gx = (cos_yaw_ * dx + sin_yaw_ * dy) / resolution_m_;
  const double gy = (-sin_yaw_ * dx + cos_yaw_ * dy) / resolution_m_;
  if (!std::isfinite(gx) || !std::isfinite(gy) || std::abs(gx) > 1e9 || std::abs(gy) > 1e9) {
    cell->col = cell->row = -1;
    return false;
  }
  cell->col = static_cast<int>(std::floor(gx));
  cell->row = static_cast<int>(std::floor(gy));
  return cell->col >= 0 && cell->row >= 0 && cell->col < width_ && cell->row < height_;
}

WorldPoint AStarPlanner::cellToWorld(const Cell& cell) const {
  const double gx = (cell.col + 0.5) * resolution_m_;
  const double gy = (cell.row + 0.5) * resolution_m_;
  return {origin_x_m_ + cos_yaw_ * gx - sin_yaw_ * gy, origin_y_m_ + sin_yaw_ * gx + cos_yaw_ * gy};
}

PlanResult AStarPlanner::fail(PlanStatus status, const std::string& message) const {
  PlanResult r;
  r.status = status;
  r.message = message;
  return r;
}

PlanResult AStarPlanner::plan(const WorldPoint& start, const WorldPoint& goal) {
  Cell s;
  Cell g;
  const bool s_in = worldToCell(start, &s);
  const bool g_in = worldToCell(goal, &g);
  if (!s_in) {
    return fail(PlanStatus::kStartOffMap,
                "start (" + numText(start.x_m) + ", " + numText(start.y_m) + ") m is off the map");
  }
  if (!g_in) {
    return fail(PlanStatus::kGoalOffMap,
                "goal (" + numText(goal.x_m) + ", " + numText(goal.y_m) + ") m is off the map");
  }
  return plan(s, g);
}

PlanResult AStarPlanner::plan(const Cell& start, const Cell& goal) {
  auto inside = [this](const Cell& c) {
    return c.col >= 0 && c.row >= 0 && c.col < width_ && c.row < height_;
  };
  const std::string size_text = std::to_string(width_) + " x " + std::to_string(height_);
  if (!inside(start)) {
    return fail(PlanStatus::kStartOffMap,
                "start cell " + cellText(start) + " is off the " + size_text + " map");
  }
  if (!inside(goal)) {
    return fail(PlanStatus::kGoalOffMap,
                "goal cell " + cellText(goal) + " is off the " + size_text + " map");
  }
  const int32_t start_i = start.row * width_ + start.col;
  const int32_t goal_i = goal.row * width_ + goal.col;
  const std::string clear_text =
      " (an obstacle or closer than min_clearance_m " + numText(options_.min_clearance_m) + ")";
  if (penalty_[start_i] < 0.0f) {
    return fail(PlanStatus::kStartInObstacle,
                "start cell " + cellText(start) + " is impassable" + clear_text);
  }
  if (penalty_[goal_i] < 0.0f) {
    return fail(PlanStatus::kGoalInObstacle,
                "goal cell " + cellText(goal) + " is impassable" + clear_text);
  }

  // New search: bump the stamp; on wrap-around clear them once.
  if (++search_id_ >= 0x7fffffffu) {
    for (Node& n : nodes_) n.stamp = 0;
    search_id_ = 1;
  }
  const uint32_t open_stamp = 2 * search_id_;
  const uint32_t closed_stamp = open_stamp + 1;
  const double res = resolution_m_;
  // Heap order: lowest f first, ties to the larger g (deeper nodes, fewer expansions).
  auto worse = [](const OpenEntry& a, const OpenEntry& b) {
    return a.f > b.f || (a.f == b.f && a.g < b.g);
  };
  open_.clear();
  nodes_[start_i].g = 0.0;
  nodes_[start_i].parent = -1;
  nodes_[start_i].stamp = open_stamp;
  const double hs = heuristic_per_cell_m_;
  open_.push_back({octile(start.col - goal.col, start.row - goal.row) * hs, 0.0f, start_i});

  int32_t offset[8];
  for (int k = 0; k < 8; ++k) offset[k] = kDr[k] * width_ + kDc[k];
  const double step[2] = {res, kSqrt2 * res};

  int expanded = 0;
  bool found = false;
  bool timed_out = false;
  while (!open_.empty()) {
    std::pop_heap(open_.begin(), open_.end(), worse);
    const OpenEntry e = open_.back();
    open_.pop_back();
    const int32_t i = e.index;
    Node& node = nodes_[i];
    if (node.stamp == closed_stamp) continue;  // stale entry (see OpenEntry)
    if (i == goal_i) {
      found = true;
      break;
    }
    if (options_.max_expansions > 0 && expanded >= options_.max_expansions) {
      timed_out = true;
      break;
    }
    node.stamp = closed_stamp;
    ++expanded;
    const int col = i % width_;
    const int row = i / width_;
    const double g_i = node.g;
    const double half_pen_i = node.half_penalty;
    for (unsigned m = node.moves; m != 0; m &= m - 1) {
      const int k = __builtin_ctz(m);
      const int32_t j = i + offset[k];
      Node& next = nodes_[j];
      if (next.stamp == closed_stamp) continue;
      const bool fresh = next.stamp != open_stamp;
      const double ng = g_i + step[k >= 4] * (1.0 + half_pen_i + next.half_penalty);
      if (fresh || ng < next.g) {
        next.g = ng;
        next.parent = i;
        next.stamp = open_stamp;
        const double h = octile(col + kDc[k] - goal.col, row + kDr[k] - goal.row) * hs;
        open_.push_back({ng + h, static_cast<float>(ng), j});
        std::push_heap(open_.begin(), open_.end(), worse);
      }
    }
  }

  PlanResult r;
  r.nodes_expanded = expanded;
  if (!found) {
    r.status = timed_out ? PlanStatus::kTimedOut : PlanStatus::kUnreachable;
    r.message = timed_out
                    ? "no path from " + cellText(start) + " to " + cellText(goal) +
                          " within max_expansions " + std::to_string(options_.max_expansions)
                    : "goal cell " + cellText(goal) + " is not reachable from start cell " +
                          cellText(start) + " (" + std::to_string(expanded) + " cells searched)";
    return r;
  }
  r.status = PlanStatus::kOk;
  r.cost = nodes_[goal_i].g;
  for (int32_t i = goal_i; i >= 0; i = nodes_[i].parent) {
    r.cells.push_back({i % width_, i / width_});
  }
  std::reverse(r.cells.begin(), r.cells.end());
  r.points.reserve(r.cells.size());
  for (size_t k = 0; k < r.cells.size(); ++k) {
    r.points.push_back(cellToWorld(r.cells[k]));
    if (k > 0) {
      const bool diag =
          r.cells[k].col != r.cells[k - 1].col && r.cells[k].row != r.cells[k - 1].row;
      r.length_m += step[diag];
    }
  }
  return r;
}

}  // namespace mbot::planning
