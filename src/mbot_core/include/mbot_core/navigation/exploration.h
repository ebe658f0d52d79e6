// Frontier exploration decision logic (seed report section II-C, Algorithm 4 and the "nearest
// frontier first" strategy), with no ROS in it: a ROS node (frontier_explorer) feeds it maps,
// poses, goal feedback and its clock, and sends the goals it returns to the planner/controller.
//
// State machine:
//   kWaitingForMap --(first valid map + finite pose)--> kExploring
//   kExploring: each update detects frontiers from the robot (FrontierDetector). The current goal
//     is kept until one of:
//       - feedback kReached: the goal is "visited" and added to the blacklist (so a frontier that
//         is still there after standing at its target, i.e. one the sensor cannot resolve from
//         there, is not chosen again and again);
//       - feedback kFailed, or goal_timeout_s elapsed since it was given: blacklisted;
//       - progress_timeout_s > 0 and the robot has not moved kProgressStepM for that long:
//         blacklisted (whatever holds the robot, the mission goes on);
//       - goal_tolerance_m > 0 and the robot is within it of the goal: reached, as with kReached
//         (blacklisted);
//       - goal_reached_radius_m > 0, the robot is within it of the goal and the goal was given
//         from farther: dropped, not blacklisted (the next goal is chosen while the robot still
//         drives; a frontier still there is tried again, after the others);
//       - goal_frontier_seen_fraction > 0 and at least that fraction of the cells the goal's
//         frontier had when chosen are no longer frontier cells: dropped (not blacklisted);
//       - its frontier vanished: no cell of any detected frontier lies within
//         target_radius_m + blacklist_radius_m of the goal (not blacklisted). A frontier that
//         merely shrinks or moves a little keeps the goal, so the explorer does not switch goals
//         on every map update (no thrashing), even when a nearer frontier appears meanwhile.
//     Without a goal, goal candidates are tried nearest frontier centroid first (or, with
//     FrontierOrder::kShortestPath, shortest detector path to the frontier's target first; with
//     kTour, in the order of the shortest open tour from the robot through them), at most
//     max_plan_attempts plan() calls per update. A frontier's candidate is its detector target
//     (the navigable cell nearest the robot within target_radius_m of it), or, when that one is
//     unusable, a fallback: the navigable cell nearest the frontier's middle (its cell nearest
//     the centroid) within target_radius_m (with middle_first the other way round: the middle
//     first, the detector target when no middle is usable). A point is unusable when it lies within
//     blacklist_radius_m of a blacklisted point, or within 1.5 cells of the robot (the robot
//     already stands there and has scanned from there; the detector's target sits at the
//     robot whenever it is within target_radius_m of a frontier, e.g. on the near side of the
//     end of a wall the frontier lies behind). So each frontier gets at most two attempts from
//     a given robot region, and the fallback takes the robot to where the frontier can be seen.
//     The first candidate whose plan() succeeds becomes the goal (new_goal). A candidate whose
//     plan fails is blacklisted (unless the failure is marked transient: then the round ends
//     and is retried on the next update, nothing blacklisted). If every candidate failed, or
//     there was none, and that has held for finish_confirm_s (the robot stops meanwhile),
//     exploration is over:
//       return_home: plan() home; ok -> kReturningHome with new_goal = home (with its heading);
//                    non-transient failure -> kFailed (stop); transient -> retried next update.
//       else:        kDone (stop).
//   kReturningHome: kReached -> kDone (stop). kFailed feedback -> home is planned again (up to
//     max_plan_attempts home goals in all), plan failure -> kFailed. Timeout -> kFailed.
//     If resume_on_new_frontier and a usable candidate appeared meanwhile (the robot saw new
//     space on its way), exploration resumes with it.
//   kDone, kFailed: final until reset(); update() only reports the state.
//
// Inputs are never trusted at update time: a non-finite pose or time, or an inconsistent map,
// yields a step with a message and the state unchanged (nothing is thrown).
//
// Frames and units: map frame (the OccupancyMap's world frame), metres, radians; now_s is the
// caller's clock in seconds (sim time in simulation), only differences are used.
//
// Feedback contract: `feedback` describes the goal this explorer returned last with
// new_goal = true. After receiving new_goal the caller must stop reporting the previous goal's
// kReached/kFailed (report kActive, or kNone until the new goal is accepted).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "mbot_core/common/occupancy_map.h"
#include "mbot_core/geometry/pose2d.h"
#include "mbot_core/navigation/frontiers.h"

namespace mbot::navigation {

// The order in which frontiers are tried as goals.
enum class FrontierOrder {
  kNearestCentroid,  // straight line robot -> frontier centroid (the seed's strategy)
  kShortestPath,     // FrontierDetector's path distance robot -> the frontier's target
  // The first stop of the shortest open tour from the robot through every candidate (path
  // distances over free cells; frontier_tour.h), then the rest in tour order.
  kTour,
};
// "nearest_centroid", "shortest_path", "tour".
const char* toString(FrontierOrder order);
// False (and *order unchanged) for an unknown name.
bool parseFrontierOrder(const std::string& text, FrontierOrder* order);

// How far the robot must move to count as progress towards a goal (progress_timeout_s).
constexpr double kProgressStepM = 0.05;

struct ExplorerOptions {
  FrontierOptions frontier;          // passed to FrontierDetector
  double blacklist_radius_m = 0.25;  // a frontier whose target lies within this of a blacklisted
                                     // goal is skipped (>= 0)
  int max_plan_attempts = 10;        // frontiers tried (nearest centroid first) per decision before
                                     // giving up this round (>= 1)
  double goal_timeout_s = 60.0;      // a goal not reached within this is blacklisted (> 0)
  // ... plus this many seconds per metre of the goal's planned path (>= 0): a long drive, e.g.
  // home across a large world, is not cut short (the same for the home goal, whose timeout
  // fails the mission).
  double goal_timeout_per_m_s = 0.0;
  bool return_home = true;         // when no frontier is left: drive to the home pose, then done
  double home_tolerance_m = 0.05;  // informational: robot distance to home reported when done
                                   // (>= 0); a larger final distance is mentioned in the message
  // While returning home, resume exploring when a usable frontier candidate appears.
  bool resume_on_new_frontier = true;
  // Re-targeting while driving (0 = off for each):
  // A frontier goal is dropped (not blacklisted) once the robot is within this of it, when it
  // was given from farther away: the next goal follows without a stop at the point. Candidates
  // within it of the robot are tried after all others; such a goal, and one near a goal dropped
  // this way before, needs the controller's kReached (and is then blacklisted as usual). >= 0.
  double goal_reached_radius_m = 0.0;
  // A frontier goal counts as reached (as with kReached: blacklisted) once the robot is within
  // this of it (m, >= 0; 0 = only the controller's kReached). The controller's own tolerance is
  // for the goals users give (1 cm in motion_controller.yaml); a frontier looks the same from a
  // few centimetres away, and the last centimetres of an approach with a lateral error can take
  // the controller seconds of turning and creeping.
  double goal_tolerance_m = 0.0;
  // A frontier goal during which the robot has not moved 5 cm (kProgressStepM) for this long (s,
  // from when it was given or last moved; >= 0; 0 = off) is blacklisted, as a timed-out one.
  // goal_timeout_s alone lets a robot that stands, for whatever reason, wait a minute. Moved, not
  // come closer: a path around a wall can lead away from the goal for a while.
  double progress_timeout_s = 0.0;
  // A frontier's first candidate is the navigable cell nearest its middle (else the detector's
  // target, nearest the robot): the near end of a long frontier, seen from there, often leaves
  // the rest of it a frontier, and the robot then goes to the middle after all.
  bool middle_first = false;
  // A frontier goal is dropped (not blacklisted, like a vanished frontier) once at least this
  // fraction of the cells its frontier had when the goal was chosen are known and no longer
  // frontier cells (occupied, or free without an unknown 4-neighbour): the sensor has seen that
  // frontier before the robot got there. In [0, 1].
  double goal_frontier_seen_fraction = 0.0;
  FrontierOrder order = FrontierOrder::kNearestCentroid;
  // FrontierOrder::kTour: the legs after the first count this much (in [0, 1]): 1 = the shortest
  // tour, 0 = the nearest candidate by path first. The map changes before the robot gets there:
  // new frontiers appear and the later legs are guesses.
  double tour_later_weight = 1.0;
  // "No frontier left" must hold this long (s, >= 0; 0 = at once) before exploration finishes:
  // a map update can briefly seal the explored space off from its frontiers (a scan marking a
  // doorway's cells occupied), and the next scans open it again. Meanwhile the robot stops.
  double finish_confirm_s = 0.0;
  // The first this many plannable candidates (in trial order) are planned and the one with the
  // shortest plan becomes the goal (1 = the first plannable one; >= 1). The straight-line order
  // does not see walls: a frontier behind one is near by centroid and far by path.
  int plan_candidates = 1;
  // Turning costs time as driving does: candidates are ordered by their distance (the order's
  // own: centroid or detector path) plus this many metres per radian between the robot's
  // heading and the straight line to the candidate's target (0 = heading ignored; >= 0). A goal
  // ahead keeps the robot going; one behind it costs a turn on the spot now and, often, the
  // way back later.
  double turn_cost_m_per_rad = 0.0;

  // "" when valid, else one "<prefix><field>: reason" line per bad field.
  std::string validate(const std::string& prefix = "") const;
};

enum class ExplorerState { kWaitingForMap, kExploring, kReturningHome, kDone, kFailed };
// "waiting_for_map", "exploring", "returning_home", "done", "failed".
const char* toString(ExplorerState state);

// What the caller knows about the goal it was last given.
enum class GoalFeedback { kNone, kActive, kReached, kFailed };
const char* toString(GoalFeedback feedback);  // "none", "active", "reached", "failed"

struct PlanCheck {
  bool ok = false;
  double length_m = 0.0;
  std::string message;
  // Set on a failure that is not the target's fault (start cell blocked, planner service
  // unavailable...): the target is not blacklisted and the decision is retried next update.
  bool transient = false;
};

// Plans from the robot to a point (map frame); the node implements it with the planner node's
// service. May be called several times per update (at most max_plan_attempts + 1).
using PlanFunction = std::function<PlanCheck(double x_m, double y_m)>;

struct ExplorerStep {
  ExplorerState state = ExplorerState::kWaitingForMap;
  bool new_goal = false;  // caller must send `goal` to the planner/controller
  bool stop = false;      // caller must cancel the current goal (e.g. done/failed, goal dropped)
  // The current goal (valid when has_goal; new_goal says whether it changed this step).
  bool has_goal = false;
  double goal_x_m = 0.0;
  double goal_y_m = 0.0;
  std::optional<double> goal_yaw_rad;  // home goal carries the home heading
  double goal_plan_length_m = 0.0;     // PlanCheck::length_m of the current goal
  std::string message;           // human-readable reason for what happened this step (log/status)
  FrontierResult frontiers;      // last detection (for rviz markers); empty when none ran
  int blacklisted = 0;           // size of the blacklist (failed, timed-out and reached goals)
  int plan_attempts = 0;         // plan() calls made in this step
  double home_distance_m = 0.0;  // robot -> home (0 before a home is known)
  bool no_progress = false;      // the goal was dropped by progress_timeout_s this step
};

struct BlacklistedGoal {
  double x_m = 0.0;
  double y_m = 0.0;
  std::string reason;  // "plan failed: ...", "goal failed", "timed out", "reached"
};

class FrontierExplorer {
 public:
  // Throws std::invalid_argument(options.validate()) when the options are invalid.
  explicit FrontierExplorer(const ExplorerOptions& options);

  // Default: the first finite pose passed to update().
  void setHome(const geometry::Pose2D& home);

  // Call on every map update and periodically (e.g. 2 Hz). now_s = caller's clock (sim time).
  // `navigable` is passed to FrontierDetector (use the planner's clearance rule so that targets
  // are plannable); empty = FrontierOptions::default_clearance_m.
  ExplorerStep update(const common::OccupancyMap& map, const geometry::Pose2D& robot,
                      GoalFeedback feedback, double now_s, const PlanFunction& plan,
                      const NavigablePredicate& navigable = {});

  ExplorerState state() const { return state_; }
  // Back to waiting for map, blacklist and current goal cleared (the home set by setHome() is
  // kept; a default home is taken again from the next update()).
  void reset();

  const ExplorerOptions& options() const { return options_; }
  const std::vector<BlacklistedGoal>& blacklist() const { return blacklist_; }
  bool hasHome() const { return home_.has_value(); }

 private:
  struct Goal {
    double x_m = 0.0;
    double y_m = 0.0;
    double start_s = 0.0;
    double plan_length_m = 0.0;
    bool home = false;
    double start_distance_m = 0.0;           // robot -> goal when it was given
    std::vector<WorldPoint> frontier_cells;  // centres of its frontier's cells then
    WorldPoint moved_from;  // where the robot was when it last moved kProgressStepM, and when
    double moved_s = 0.0;   // (progress_timeout_s)
  };

  // A frontier goal candidate: the detector's target, or the fallback near the frontier's middle.
  struct Candidate {
    double x_m = 0.0;
    double y_m = 0.0;
    const Frontier* frontier = nullptr;
    bool middle = false;
  };

  // goal_timeout_s + goal_timeout_per_m_s * the goal's planned length.
  double goalTimeout(const Goal& goal) const;
  bool isBlacklisted(double x_m, double y_m) const;
  // Within blacklist_radius_m of a goal dropped by goal_reached_radius_m before.
  bool nearNearReached(double x_m, double y_m) const;
  // Not blacklisted and not where the robot already is.
  bool usable(double x_m, double y_m, const common::OccupancyMap& map,
              const geometry::Pose2D& robot) const;
  // Goal candidates in trial order (frontiers nearest centroid first, one candidate each).
  // ordered = false: the same candidates unordered (enough to ask whether there are any; the
  // tour's path searches are skipped).
  std::vector<Candidate> candidates(const common::OccupancyMap& map, const geometry::Pose2D& robot,
                                    const NavigablePredicate& navigable,
                                    const FrontierResult& result, bool ordered = true) const;
  // FrontierOrder::kTour: reorders the candidates by the shortest open tour from the robot.
  void orderAsTour(const common::OccupancyMap& map, const geometry::Pose2D& robot,
                   const FrontierResult& result, std::vector<Candidate>* candidates) const;
  void addToBlacklist(const Goal& goal, const std::string& reason);
  // Whether the goal still lies near some frontier cell (see the header comment).
  bool goalServesFrontier(const common::OccupancyMap& map, const FrontierResult& result) const;
  // Fraction of the goal's frontier cells that are no longer frontier cells on `map`.
  double goalFrontierSeenFraction(const common::OccupancyMap& map) const;
  // Tries the candidate frontiers; sets a goal and fills step on success. Returns true when a
  // goal was set or the round must be retried later, false when no candidate is left.
  bool chooseFrontier(const common::OccupancyMap& map, const geometry::Pose2D& robot,
                      const NavigablePredicate& navigable, const FrontierResult& result,
                      double now_s, const PlanFunction& plan, ExplorerStep* step);
  // No frontier left: home (kReturningHome) or kDone; kFailed when home cannot be planned.
  void finishExploring(double now_s, const PlanFunction& plan, ExplorerStep* step);
  void stepExploring(const common::OccupancyMap& map, const geometry::Pose2D& robot,
                     GoalFeedback feedback, double now_s, const PlanFunction& plan,
                     const NavigablePredicate& navigable, ExplorerStep* step);
  void stepReturningHome(const common::OccupancyMap& map, const geometry::Pose2D& robot,
                         GoalFeedback feedback, double now_s, const PlanFunction& plan,
                         const NavigablePredicate& navigable, ExplorerStep* step);
  void fillGoal(ExplorerStep* step) const;

  const ExplorerOptions options_;
  const FrontierDetector detector_;
  ExplorerState state_ = ExplorerState::kWaitingForMap;
  std::optional<geometry::Pose2D> home_;
  bool home_explicit_ = false;
  std::optional<Goal> goal_;
  int home_goals_ = 0;                         // home goals given since exploration last finished
  std::optional<double> no_frontier_since_s_;  // first update without a candidate, while exploring
  // Goals dropped by goal_reached_radius_m. A goal within blacklist_radius_m of one of them is
  // not dropped that way again: it takes the controller's kReached (no endless back and forth
  // between two frontiers the robot never quite reaches).
  std::vector<WorldPoint> near_reached_;
  std::vector<BlacklistedGoal> blacklist_;
};

}  // namespace mbot::navigation
