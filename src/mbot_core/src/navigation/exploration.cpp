#include "mbot_core/navigation/exploration.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "mbot_core/geometry/angles.h"
#include "mbot_core/navigation/frontier_tour.h"

namespace mbot::navigation {
namespace {

ExplorerOptions validated(const ExplorerOptions& options) {
  const std::string error = options.validate("");
  if (!error.empty()) throw std::invalid_argument(error);
  return options;
}

std::string mapProblem(const common::OccupancyMap& map) {
  std::ostringstream out;
  if (map.width <= 0 || map.height <= 0) {
    out << "map size " << map.width << "x" << map.height << " is empty";
  } else if (map.cells.size() != static_cast<size_t>(map.width) * static_cast<size_t>(map.height)) {
    out << "map is " << map.width << "x" << map.height << " but has " << map.cells.size()
        << " cells";
  } else if (!(std::isfinite(map.resolution_m) && map.resolution_m > 0.0)) {
    out << "map resolution " << map.resolution_m << " is not > 0";
  } else if (!std::isfinite(map.origin_x_m) || !std::isfinite(map.origin_y_m) ||
             !std::isfinite(map.origin_yaw_rad)) {
    out << "map origin is not finite";
  }
  return out.str();
}

std::string point(double x, double y) {
  std::ostringstream out;
  out.precision(3);
  out << std::fixed << "(" << x << ", " << y << ")";
  return out.str();
}

}  // namespace

std::string ExplorerOptions::validate(const std::string& prefix) const {
  std::ostringstream out;
  out << frontier.validate(prefix + "frontier.");
  if (!(std::isfinite(blacklist_radius_m) && blacklist_radius_m >= 0.0)) {
    out << prefix << "blacklist_radius_m: must be >= 0, got " << blacklist_radius_m << "\n";
  }
  if (plan_candidates < 1) {
    out << prefix << "plan_candidates: must be >= 1, got " << plan_candidates << "\n";
  }
  if (max_plan_attempts < 1) {
    out << prefix << "max_plan_attempts: must be >= 1, got " << max_plan_attempts << "\n";
  }
  if (!(std::isfinite(goal_timeout_s) && goal_timeout_s > 0.0)) {
    out << prefix << "goal_timeout_s: must be > 0, got " << goal_timeout_s << "\n";
  }
  if (!(std::isfinite(goal_timeout_per_m_s) && goal_timeout_per_m_s >= 0.0)) {
    out << prefix << "goal_timeout_per_m_s: must be >= 0, got " << goal_timeout_per_m_s << "\n";
  }
  if (!(std::isfinite(progress_timeout_s) && progress_timeout_s >= 0.0)) {
    out << prefix << "progress_timeout_s: must be >= 0, got " << progress_timeout_s << "\n";
  }
  if (!(std::isfinite(home_tolerance_m) && home_tolerance_m >= 0.0)) {
    out << prefix << "home_tolerance_m: must be >= 0, got " << home_tolerance_m << "\n";
  }
  if (order != FrontierOrder::kNearestCentroid && order != FrontierOrder::kShortestPath &&
      order != FrontierOrder::kTour) {
    out << prefix << "order: unknown frontier order " << static_cast<int>(order) << "\n";
  }
  if (!(std::isfinite(turn_cost_m_per_rad) && turn_cost_m_per_rad >= 0.0)) {
    out << prefix << "turn_cost_m_per_rad: must be >= 0, got " << turn_cost_m_per_rad << "\n";
  }
  if (!(std::isfinite(tour_later_weight) && tour_later_weight >= 0.0 && tour_later_weight <= 1.0)) {
    out << prefix << "tour_later_weight: must be in [0, 1], got " << tour_later_weight << "\n";
  }
  if (!(std::isfinite(finish_confirm_s) && finish_confirm_s >= 0.0)) {
    out << prefix << "finish_confirm_s: must be >= 0, got " << finish_confirm_s << "\n";
  }
  if (!(std::isfinite(goal_tolerance_m) && goal_tolerance_m >= 0.0)) {
    out << prefix << "goal_tolerance_m: must be >= 0, got " << goal_tolerance_m << "\n";
  }
  if (!(std::isfinite(goal_reached_radius_m) && goal_reached_radius_m >= 0.0)) {
    out << prefix << "goal_reached_radius_m: must be >= 0, got " << goal_reached_radius_m << "\n";
  }
  if (!(std::isfinite(goal_frontier_seen_fraction) && goal_frontier_seen_fraction >= 0.0 &&
        goal_frontier_seen_fraction <= 1.0)) {
    out << prefix << "goal_frontier_seen_fraction: must be in [0, 1], got "
        << goal_frontier_seen_fraction << "\n";
  }
  return out.str();
}

const char* toString(ExplorerState state) {
  switch (state) {
    case ExplorerState::kWaitingForMap:
      return "waiting_for_map";
    case ExplorerState::kExploring:
      return "exploring";
    case ExplorerState::kReturningHome:
      return "returning_home";
    case ExplorerState::kDone:
      return "done";
    case ExplorerState::kFailed:
      return "failed";
  }
  return "unknown";
}

const char* toString(FrontierOrder order) {
  switch (order) {
    case FrontierOrder::kNearestCentroid:
      return "nearest_centroid";
    case FrontierOrder::kShortestPath:
      return "shortest_path";
    case FrontierOrder::kTour:
      return "tour";
  }
  return "unknown";
}

bool parseFrontierOrder(const std::string& text, FrontierOrder* order) {
  for (const FrontierOrder o :
       {FrontierOrder::kNearestCentroid, FrontierOrder::kShortestPath, FrontierOrder::kTour}) {
    if (text == toString(o)) {
      *order = o;
      return true;
    }
  }
  return false;
}

const char* toString(GoalFeedback feedback) {
  switch (feedback) {
    case GoalFeedback::kNone:
      return "none";
    case GoalFeedback::kActive:
      return "active";
    case GoalFeedback::kReached:
      return "reached";
    case GoalFeedback::kFailed:
      return "failed";
  }
  return "unknown";
}

FrontierExplorer::FrontierExplorer(const ExplorerOptions& options)
    : options_(validated(options)), detector_(options_.frontier) {}

void FrontierExplorer::setHome(const geometry::Pose2D& home) {
  home_ = home;
  home_explicit_ = true;
}

void FrontierExplorer::reset() {
  state_ = ExplorerState::kWaitingForMap;
  goal_.reset();
  home_goals_ = 0;
  no_frontier_since_s_.reset();
  near_reached_.clear();
  blacklist_.clear();
  if (!home_explicit_) home_.reset();
}

double FrontierExplorer::goalTimeout(const Goal& goal) const {
  return options_.goal_timeout_s + options_.goal_timeout_per_m_s * goal.plan_length_m;
}

bool FrontierExplorer::isBlacklisted(double x_m, double y_m) const {
  const double r = options_.blacklist_radius_m;
  return std::any_of(blacklist_.begin(), blacklist_.end(), [&](const BlacklistedGoal& b) {
    return std::hypot(b.x_m - x_m, b.y_m - y_m) <= r;
  });
}

bool FrontierExplorer::nearNearReached(double x_m, double y_m) const {
  const double r = options_.blacklist_radius_m;
  return std::any_of(near_reached_.begin(), near_reached_.end(),
                     [&](const WorldPoint& p) { return std::hypot(p.x - x_m, p.y - y_m) <= r; });
}

void FrontierExplorer::addToBlacklist(const Goal& goal, const std::string& reason) {
  blacklist_.push_back(BlacklistedGoal{goal.x_m, goal.y_m, reason});
}

bool FrontierExplorer::goalServesFrontier(const common::OccupancyMap& map,
                                          const FrontierResult& result) const {
  // Compare squared distances in metres; frontiers are few and small, a scan is cheap.
  const double r = options_.frontier.target_radius_m + options_.blacklist_radius_m;
  const double r_sq = r * r;
  for (const Frontier& f : result.frontiers) {
    for (const GridCell& c : f.cells) {
      const WorldPoint p = cellCenter(map, c);
      const double dx = p.x - goal_->x_m;
      const double dy = p.y - goal_->y_m;
      if (dx * dx + dy * dy <= r_sq) return true;
    }
  }
  return false;
}

double FrontierExplorer::goalFrontierSeenFraction(const common::OccupancyMap& map) const {
  if (!goal_ || goal_->frontier_cells.empty()) return 0.0;
  const int max_free = options_.frontier.max_free_value;
  auto isFree = [&](int col, int row) {
    const int v = map.at(col, row);
    return v >= 0 && v <= max_free;
  };
  // Stored as world points: the map may have grown or moved since.
  int seen = 0;
  for (const WorldPoint& p : goal_->frontier_cells) {
    const GridCell c = worldToCell(map, p.x, p.y);
    // Unknown (again, or off the map) is not seen; known and not a frontier cell is.
    if (map.at(c.col, c.row) == common::kUnknownCell) continue;
    bool frontier = false;
    if (isFree(c.col, c.row)) {
      const int dc[4] = {1, -1, 0, 0};
      const int dr[4] = {0, 0, 1, -1};
      for (int k = 0; k < 4 && !frontier; ++k) {
        const int nc = c.col + dc[k];
        const int nr = c.row + dr[k];
        frontier = map.inBounds(nc, nr) && map.at(nc, nr) == common::kUnknownCell;
      }
    }
    if (!frontier) ++seen;
  }
  return static_cast<double>(seen) / static_cast<double>(goal_->frontier_cells.size());
}

void FrontierExplorer::fillGoal(ExplorerStep* step) const {
  step->has_goal = goal_.has_value();
  step->goal_x_m = 0.0;
  step->goal_y_m = 0.0;
  step->goal_plan_length_m = 0.0;
  step->goal_yaw_rad.reset();
  if (!goal_) return;
  step->goal_x_m = goal_->x_m;
  step->goal_y_m = goal_->y_m;
  step->goal_plan_length_m = goal_->plan_length_m;
  if (goal_->home && home_) step->goal_yaw_rad = home_->theta;
}

bool FrontierExplorer::usable(double x_m, double y_m, const common::OccupancyMap& map,
                              const geometry::Pose2D& robot) const {
  // A target in the robot's own cell (or next to it) is where the robot already stands and has
  // scanned from: driving there would reveal nothing (the detector's target follows the robot
  // whenever it is within target_radius_m of a frontier).
  if (std::hypot(x_m - robot.x, y_m - robot.y) <= 1.5 * map.resolution_m) return false;
  return !isBlacklisted(x_m, y_m);
}

std::vector<FrontierExplorer::Candidate> FrontierExplorer::candidates(
    const common::OccupancyMap& map, const geometry::Pose2D& robot,
    const NavigablePredicate& navigable, const FrontierResult& result, bool ordered) const {
  const int max_free = options_.frontier.max_free_value;
  auto isFree = [&](int col, int row) {
    const int v = map.at(col, row);
    return v >= 0 && v <= max_free;
  };
  // FrontierDetector's default rule when no predicate is given.
  const double res = map.resolution_m;
  const int clearance_cells =
      static_cast<int>(std::ceil(options_.frontier.default_clearance_m / res));
  const double clearance_sq = std::pow(options_.frontier.default_clearance_m / res, 2);
  auto isNavigable = [&](int col, int row) {
    if (!isFree(col, row)) return false;
    if (navigable) return navigable(col, row);
    for (int dr = -clearance_cells; dr <= clearance_cells; ++dr) {
      for (int dc = -clearance_cells; dc <= clearance_cells; ++dc) {
        if (dc * dc + dr * dr > clearance_sq + 1e-9) continue;
        if (!map.inBounds(col + dc, row + dr) || !isFree(col + dc, row + dr)) return false;
      }
    }
    return true;
  };

  std::vector<Candidate> out;
  const int tr = static_cast<int>(std::ceil(options_.frontier.target_radius_m / res));
  const double tr_sq = std::pow(options_.frontier.target_radius_m / res, 2);
  for (const Frontier& f : result.frontiers) {
    if (!f.has_target) continue;
    if (!options_.middle_first && usable(f.target.x, f.target.y, map, robot)) {
      out.push_back(Candidate{f.target.x, f.target.y, &f, false});
      continue;
    }
    // Fallback: the navigable cell nearest the frontier's middle (its cell nearest the
    // centroid). The detector's target is the one nearest the robot and may lie where the
    // frontier cannot be seen from (e.g. on the near side of a wall's end).
    if (f.cells.empty()) continue;
    GridCell mid = f.cells.front();
    double best_mid = std::numeric_limits<double>::infinity();
    for (const GridCell& c : f.cells) {
      const WorldPoint p = cellCenter(map, c);
      const double d = std::hypot(p.x - f.centroid.x, p.y - f.centroid.y);
      if (d < best_mid) {
        best_mid = d;
        mid = c;
      }
    }
    double best = std::numeric_limits<double>::infinity();
    WorldPoint target{};
    for (int dr = -tr; dr <= tr; ++dr) {
      for (int dc = -tr; dc <= tr; ++dc) {
        const double d_sq = dc * dc + dr * dr;
        if (d_sq > tr_sq + 1e-9 || d_sq >= best) continue;
        const int col = mid.col + dc;
        const int row = mid.row + dr;
        if (!map.inBounds(col, row) || !isNavigable(col, row)) continue;
        const WorldPoint p = cellCenter(map, GridCell{col, row});
        if (!usable(p.x, p.y, map, robot)) continue;
        best = d_sq;
        target = p;
      }
    }
    if (std::isfinite(best)) {
      out.push_back(Candidate{target.x, target.y, &f, true});
    } else if (options_.middle_first && usable(f.target.x, f.target.y, map, robot)) {
      out.push_back(Candidate{f.target.x, f.target.y, &f, false});
    }
  }
  if (!ordered) return out;
  if (options_.order == FrontierOrder::kTour && out.size() > 1) {
    orderAsTour(map, robot, result, &out);
  } else if (options_.order == FrontierOrder::kShortestPath || options_.turn_cost_m_per_rad > 0.0) {
    // The order's distance: the detector's path distance to the frontier's target (the
    // fallback's frontier too), or the straight line to its centroid; plus the turn.
    auto cost = [&](const Candidate& c) {
      const double d = options_.order == FrontierOrder::kShortestPath
                           ? c.frontier->target_path_distance_m
                           : c.frontier->centroid_distance_m;
      const double bearing = std::atan2(c.y_m - robot.y, c.x_m - robot.x);
      return d + options_.turn_cost_m_per_rad * std::abs(geometry::angleDiff(bearing, robot.theta));
    };
    std::vector<std::pair<double, Candidate>> keyed;
    keyed.reserve(out.size());
    for (const Candidate& c : out) keyed.emplace_back(cost(c), c);
    std::stable_sort(keyed.begin(), keyed.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    for (size_t i = 0; i < out.size(); ++i) out[i] = keyed[i].second;
  }
  if (options_.goal_reached_radius_m > 0.0) {
    // Candidates within goal_reached_radius_m of the robot last: the robot has scanned from
    // about there already, and such a goal is only reached by the controller's full stop.
    // Still tried (no frontier is given up while it has a usable candidate).
    // So are those near a goal dropped by the radius before: skipped while there is anything
    // else (as if blacklisted), never given up.
    const double r = options_.goal_reached_radius_m;
    std::stable_partition(out.begin(), out.end(), [&](const Candidate& c) {
      return std::hypot(c.x_m - robot.x, c.y_m - robot.y) > r && !nearNearReached(c.x_m, c.y_m);
    });
  }
  return out;
}

void FrontierExplorer::orderAsTour(const common::OccupancyMap& map, const geometry::Pose2D& robot,
                                   const FrontierResult& result,
                                   std::vector<Candidate>* candidates) const {
  std::vector<Candidate>& out = *candidates;
  const int max_free = options_.frontier.max_free_value;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  auto at = [&](const std::vector<double>& field, GridCell cell) {
    if (field.empty() || !map.inBounds(cell.col, cell.row)) return kInf;
    return field[static_cast<size_t>(cell.row) * map.width + cell.col];
  };
  // Each search stops once the cells it is asked about are settled.
  std::vector<GridCell> cells;
  for (const Candidate& c : out) cells.push_back(worldToCell(map, c.x_m, c.y_m));
  const std::vector<double> from_robot = freePathDistances(map, max_free, result.start_cell, cells);
  if (from_robot.empty()) return;
  std::vector<double> robot_cost;
  for (size_t i = 0; i < out.size(); ++i) {
    const Candidate& c = out[i];
    const double bearing = std::atan2(c.y_m - robot.y, c.x_m - robot.x);
    robot_cost.push_back(at(from_robot, cells[i]) +
                         options_.turn_cost_m_per_rad *
                             std::abs(geometry::angleDiff(bearing, robot.theta)));
  }
  // The tour runs over the kExactTourMax nearest (by path); farther ones follow, nearest first.
  // They would only change where the tour ends, rarely its first stop.
  std::vector<size_t> by_cost(out.size());
  for (size_t i = 0; i < by_cost.size(); ++i) by_cost[i] = i;
  std::stable_sort(by_cost.begin(), by_cost.end(),
                   [&](size_t a, size_t b) { return robot_cost[a] < robot_cost[b]; });
  const size_t n = std::min(out.size(), static_cast<size_t>(kExactTourMax));
  std::vector<GridCell> near;
  for (size_t k = 0; k < n; ++k) near.push_back(cells[by_cost[k]]);
  std::vector<double> start_cost(n);
  std::vector<std::vector<double>> cost(n, std::vector<double>(n, 0.0));
  for (size_t i = 0; i < n; ++i) {
    start_cost[i] = robot_cost[by_cost[i]];
    const std::vector<double> from_i = freePathDistances(map, max_free, near[i], near);
    for (size_t j = 0; j < n; ++j) {
      if (i != j) cost[i][j] = options_.tour_later_weight * at(from_i, near[j]);
    }
  }
  std::vector<Candidate> toured;
  toured.reserve(out.size());
  for (const int k : shortestOpenTour(start_cost, cost)) toured.push_back(out[by_cost[k]]);
  for (size_t k = n; k < out.size(); ++k) toured.push_back(out[by_cost[k]]);
  out = std::move(toured);
}

bool FrontierExplorer::chooseFrontier(const common::OccupancyMap& map,
                                      const geometry::Pose2D& robot,
                                      const NavigablePredicate& navigable,
                                      const FrontierResult& result, double now_s,
                                      const PlanFunction& plan, ExplorerStep* step) {
  step->message.clear();
  int tried = 0;
  std::ostringstream failures;
  // Plannable candidates so far (the first plan_candidates of them are compared by plan length).
  struct Planned {
    Candidate c;
    PlanCheck check;
  };
  std::vector<Planned> planned;
  auto wasPlanned = [&](const Candidate& c) {
    return std::any_of(planned.begin(), planned.end(), [&](const Planned& p) {
      return std::hypot(p.c.x_m - c.x_m, p.c.y_m - c.y_m) < 1e-9;
    });
  };
  auto commit = [&](const Planned& p) {
    const Candidate& c = p.c;
    Goal g;
    g.x_m = c.x_m;
    g.y_m = c.y_m;
    g.start_s = now_s;
    g.plan_length_m = p.check.length_m;
    g.start_distance_m = std::hypot(c.x_m - robot.x, c.y_m - robot.y);
    g.moved_from = WorldPoint{robot.x, robot.y};
    g.moved_s = now_s;
    goal_ = std::move(g);
    goal_->frontier_cells.reserve(c.frontier->cells.size());
    for (const GridCell& cell : c.frontier->cells) {
      goal_->frontier_cells.push_back(cellCenter(map, cell));
    }
    step->new_goal = true;
    std::ostringstream msg;
    msg << "new frontier goal " << point(c.x_m, c.y_m)
        << (c.middle ? " (middle of frontier of " : " (frontier of ") << c.frontier->length_m
        << " m, centroid " << c.frontier->centroid_distance_m << " m away, plan "
        << p.check.length_m << " m)";
    if (planned.size() > 1) msg << ", shortest plan of " << planned.size();
    const int unplannable = tried - static_cast<int>(planned.size());
    if (unplannable > 0) msg << " after " << unplannable << " unplannable: " << failures.str();
    step->message = msg.str();
  };
  auto best = [&]() -> const Planned& {
    return *std::min_element(
        planned.begin(), planned.end(),
        [](const Planned& a, const Planned& b) { return a.check.length_m < b.check.length_m; });
  };
  while (static_cast<int>(planned.size()) < options_.plan_candidates) {
    // Recomputed after every failure: a blacklisted target may uncover its frontier's fallback.
    const std::vector<Candidate> todo = candidates(map, robot, navigable, result);
    const auto next =
        std::find_if(todo.begin(), todo.end(), [&](const Candidate& c) { return !wasPlanned(c); });
    if (next == todo.end()) break;
    if (tried >= options_.max_plan_attempts) {
      if (!planned.empty()) break;
      std::ostringstream msg;
      msg << "no frontier planned this round (" << tried
          << " tried and blacklisted: " << failures.str() << ")";
      step->message = msg.str();
      return true;
    }
    const Candidate c = *next;
    ++tried;
    ++step->plan_attempts;
    const PlanCheck check =
        plan ? plan(c.x_m, c.y_m) : PlanCheck{false, 0.0, "no plan function", true};
    if (check.ok) {
      planned.push_back(Planned{c, check});
      continue;
    }
    if (check.transient) {
      if (!planned.empty()) break;
      step->message = "plan to frontier target " + point(c.x_m, c.y_m) +
                      " failed (transient, retried next update): " + check.message;
      return true;
    }
    blacklist_.push_back(BlacklistedGoal{c.x_m, c.y_m, "plan failed: " + check.message});
    failures << (tried > 1 ? "; " : "") << point(c.x_m, c.y_m) << " " << check.message;
  }
  if (!planned.empty()) {
    commit(best());
    return true;
  }
  if (tried > 0) {
    step->message = "all " + std::to_string(tried) +
                    " remaining frontier targets failed to plan: " + failures.str() + "; ";
  }
  return false;
}

void FrontierExplorer::finishExploring(double now_s, const PlanFunction& plan, ExplorerStep* step) {
  const std::string prefix = step->message;
  if (!options_.return_home || !home_) {
    state_ = ExplorerState::kDone;
    goal_.reset();
    step->stop = true;
    step->message = prefix + "no frontier left: exploration done" +
                    (options_.return_home ? " (no home pose known)" : "");
    return;
  }
  ++step->plan_attempts;
  const PlanCheck check =
      plan ? plan(home_->x, home_->y) : PlanCheck{false, 0.0, "no plan function", true};
  if (check.ok) {
    state_ = ExplorerState::kReturningHome;
    Goal g;
    g.x_m = home_->x;
    g.y_m = home_->y;
    g.start_s = now_s;
    g.plan_length_m = check.length_m;
    g.home = true;
    g.moved_s = now_s;
    goal_ = std::move(g);
    ++home_goals_;
    step->new_goal = true;
    std::ostringstream msg;
    msg << prefix << "no frontier left: returning home " << point(home_->x, home_->y) << " (plan "
        << check.length_m << " m)";
    step->message = msg.str();
    return;
  }
  if (check.transient) {
    if (goal_) step->stop = true;
    goal_.reset();
    step->message =
        prefix + "no frontier left, plan home failed (transient, retried): " + check.message;
    return;
  }
  state_ = ExplorerState::kFailed;
  goal_.reset();
  step->stop = true;
  step->message = prefix + "no frontier left and home " + point(home_->x, home_->y) +
                  " cannot be planned: " + check.message;
}

void FrontierExplorer::stepExploring(const common::OccupancyMap& map, const geometry::Pose2D& robot,
                                     GoalFeedback feedback, double now_s, const PlanFunction& plan,
                                     const NavigablePredicate& navigable, ExplorerStep* step) {
  step->frontiers = detector_.find(map, robot.x, robot.y, navigable);
  if (step->frontiers.status != FrontierStatus::kOk) {
    step->message = std::string("frontier detection failed (") + toString(step->frontiers.status) +
                    "): " + step->frontiers.message;
    return;  // keep the current goal, if any
  }

  std::string why;
  bool dropped = false;
  if (goal_ && now_s < goal_->start_s) goal_->start_s = now_s;  // the clock jumped back
  if (goal_) {
    const std::string at = point(goal_->x_m, goal_->y_m);
    const double distance = std::hypot(robot.x - goal_->x_m, robot.y - goal_->y_m);
    if (std::hypot(robot.x - goal_->moved_from.x, robot.y - goal_->moved_from.y) >=
            kProgressStepM ||
        now_s < goal_->moved_s) {
      goal_->moved_from = WorldPoint{robot.x, robot.y};
      goal_->moved_s = now_s;
    }
    if (feedback == GoalFeedback::kReached) {
      addToBlacklist(*goal_, "reached");
      why = "goal " + at + " reached; ";
      dropped = true;
    } else if (options_.goal_tolerance_m > 0.0 && distance <= options_.goal_tolerance_m) {
      addToBlacklist(*goal_, "reached");
      why = "goal " + at + " reached (within goal_tolerance_m); ";
      dropped = true;
    } else if (feedback == GoalFeedback::kFailed) {
      addToBlacklist(*goal_, "goal failed");
      why = "goal " + at + " failed, blacklisted; ";
      dropped = true;
    } else if (now_s - goal_->start_s > goalTimeout(*goal_)) {
      addToBlacklist(*goal_, "timed out");
      std::ostringstream msg;
      msg << "goal " << at << " not reached within " << goalTimeout(*goal_) << " s, blacklisted; ";
      why = msg.str();
      dropped = true;
    } else if (options_.progress_timeout_s > 0.0 &&
               now_s - goal_->moved_s > options_.progress_timeout_s) {
      addToBlacklist(*goal_, "no progress");
      std::ostringstream msg;
      msg.precision(3);
      msg << "goal " << at << ": the robot has not moved " << kProgressStepM << " m in "
          << options_.progress_timeout_s << " s (progress_timeout_s; " << distance
          << " m away), blacklisted; ";
      why = msg.str();
      dropped = true;
      step->no_progress = true;
    } else if (options_.goal_reached_radius_m > 0.0 &&
               goal_->start_distance_m > options_.goal_reached_radius_m &&
               !nearNearReached(goal_->x_m, goal_->y_m) &&
               distance <= options_.goal_reached_radius_m) {
      // Not blacklisted: the robot stopped short of the point, so a frontier still there may
      // not have been seen yet. It is tried again after the others (candidates()); given from
      // within the radius, it takes the controller's full stop, as a goal without the option.
      near_reached_.push_back(WorldPoint{goal_->x_m, goal_->y_m});
      why = "goal " + at + " reached (within goal_reached_radius_m); ";
      dropped = true;
    } else if (options_.goal_frontier_seen_fraction > 0.0 &&
               goalFrontierSeenFraction(map) >= options_.goal_frontier_seen_fraction) {
      why = "frontier of goal " + at + " seen; ";
      dropped = true;
    } else if (!goalServesFrontier(map, step->frontiers)) {
      why = "frontier at goal " + at + " explored; ";
      dropped = true;
    } else {
      step->message = "driving to frontier goal " + at;
      return;
    }
    goal_.reset();
  }

  if (chooseFrontier(map, robot, navigable, step->frontiers, now_s, plan, step)) {
    no_frontier_since_s_.reset();
  } else {
    if (!no_frontier_since_s_ || now_s < *no_frontier_since_s_) no_frontier_since_s_ = now_s;
    const double waited = now_s - *no_frontier_since_s_;
    if (waited >= options_.finish_confirm_s) {
      no_frontier_since_s_.reset();
      finishExploring(now_s, plan, step);
    } else {
      std::ostringstream msg;
      msg.precision(2);
      msg << step->message << "no frontier left for " << waited << " s, confirming for "
          << options_.finish_confirm_s << " s";
      step->message = msg.str();
      if (goal_) step->stop = true;
      goal_.reset();
    }
  }
  if (dropped && !step->new_goal) step->stop = true;
  step->message = why + step->message;
}

void FrontierExplorer::stepReturningHome(const common::OccupancyMap& map,
                                         const geometry::Pose2D& robot, GoalFeedback feedback,
                                         double now_s, const PlanFunction& plan,
                                         const NavigablePredicate& navigable, ExplorerStep* step) {
  step->frontiers = detector_.find(map, robot.x, robot.y, navigable);
  if (goal_ && now_s < goal_->start_s) goal_->start_s = now_s;  // the clock jumped back
  if (feedback == GoalFeedback::kReached) {
    state_ = ExplorerState::kDone;
    goal_.reset();
    step->stop = true;
    std::ostringstream msg;
    msg.precision(3);
    msg << "home reached, exploration done; robot " << step->home_distance_m << " m from home";
    if (step->home_distance_m > options_.home_tolerance_m) {
      msg << " (more than home_tolerance_m " << options_.home_tolerance_m << ")";
    }
    step->message = msg.str();
    return;
  }
  if (goal_ && now_s - goal_->start_s > goalTimeout(*goal_)) {
    state_ = ExplorerState::kFailed;
    std::ostringstream msg;
    msg << "home not reached within " << goalTimeout(*goal_) << " s";
    goal_.reset();
    step->stop = true;
    step->message = msg.str();
    return;
  }
  if (options_.resume_on_new_frontier && step->frontiers.status == FrontierStatus::kOk) {
    if (!candidates(map, robot, navigable, step->frontiers, /*ordered=*/false).empty()) {
      const std::optional<Goal> home_goal = goal_;
      goal_.reset();
      chooseFrontier(map, robot, navigable, step->frontiers, now_s, plan, step);
      if (step->new_goal) {
        state_ = ExplorerState::kExploring;
        home_goals_ = 0;
        step->message = "new frontier seen while returning home: " + step->message;
        return;
      }
      goal_ = home_goal;  // nothing planned: keep driving home
    }
  }
  if (feedback == GoalFeedback::kFailed || !goal_) {
    if (home_goals_ >= options_.max_plan_attempts) {
      state_ = ExplorerState::kFailed;
      goal_.reset();
      step->stop = true;
      step->message = "home goal failed " + std::to_string(home_goals_) + " times";
      return;
    }
    const std::string prefix =
        step->message.empty() ? std::string("home goal failed, replanning; ") : step->message;
    step->message = prefix;
    goal_.reset();
    finishExploring(now_s, plan, step);
    return;
  }
  if (step->message.empty()) step->message = "returning home";
}

ExplorerStep FrontierExplorer::update(const common::OccupancyMap& map,
                                      const geometry::Pose2D& robot, GoalFeedback feedback,
                                      double now_s, const PlanFunction& plan,
                                      const NavigablePredicate& navigable) {
  ExplorerStep step;
  step.state = state_;
  step.blacklisted = static_cast<int>(blacklist_.size());
  fillGoal(&step);
  if (state_ == ExplorerState::kDone || state_ == ExplorerState::kFailed) {
    step.message = std::string("exploration ") + toString(state_);
    return step;
  }
  if (!std::isfinite(robot.x) || !std::isfinite(robot.y) || !std::isfinite(robot.theta)) {
    step.message = "robot pose " + point(robot.x, robot.y) + " is not finite: ignored";
    return step;
  }
  if (!std::isfinite(now_s)) {
    step.message = "time is not finite: ignored";
    return step;
  }
  const std::string problem = mapProblem(map);
  if (!problem.empty()) {
    step.message = problem + ": ignored";
    return step;
  }
  if (!home_) home_ = robot;
  step.home_distance_m = std::hypot(robot.x - home_->x, robot.y - home_->y);

  if (state_ == ExplorerState::kWaitingForMap) state_ = ExplorerState::kExploring;
  if (state_ == ExplorerState::kExploring) {
    stepExploring(map, robot, feedback, now_s, plan, navigable, &step);
  } else {
    stepReturningHome(map, robot, feedback, now_s, plan, navigable, &step);
  }
  step.state = state_;
  step.blacklisted = static_cast<int>(blacklist_.size());
  const bool new_goal = step.new_goal;
  fillGoal(&step);
  step.new_goal = new_goal;
  if (step.new_goal) step.stop = false;
  return step;
}

}  // namespace mbot::navigation
