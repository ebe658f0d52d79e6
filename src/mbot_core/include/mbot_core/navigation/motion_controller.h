// The seed report's "smart" motion controller (BotLab team 2, section II-A-2): a polar-coordinate
// unicycle controller (Fig. 2, Eq. 3-4) with gains checked against the strong stability
// condition of Eq. 5, wrapped in a waypoint follower with turning in place, velocity and
// acceleration limits and goal tolerances.
//
// Frames and units: poses and waypoints are in one world frame (e.g. `map`), metres and radians
// (CCW positive). Commands are body-frame linear velocity v (m/s, +x forward) and angular velocity
// w (rad/s, CCW positive), i.e. a geometry_msgs/Twist's linear.x and angular.z.
//
// The controller is deterministic: the caller passes the pose and the time step; it never reads a
// clock. It keeps only the path, the index of the waypoint it is driving to, its phase and the
// last command (needed for the acceleration limits).
//
// Forward only: v >= 0 always. A target behind the robot is handled by turning in place first.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "mbot_core/geometry/pose2d.h"

namespace mbot::navigation {

// Gains of the polar law (Eq. 4): v = k_rho * rho, w = k_alpha * alpha + k_beta * beta.
// The report calls k_rho "k_d". Defaults: seed Table V ("Smart": k_d 3.0, k_alpha 50, k_beta -10).
struct PolarGains {
  double k_rho = 3.0;
  double k_alpha = 50.0;
  double k_beta = -10.0;
};

// Strong stability condition, Eq. 5 of the seed report (after Siegwart & Nourbakhsh):
//   [ 1     0  0   ] [k_rho  ]
//   [ 0     0  -1  ] [k_alpha] > 0,  i.e.  (1) k_rho > 0,  (2) -k_beta > 0,
//   [-2/pi  1  5/3 ] [k_beta ]             (3) k_alpha + 5/3 k_beta - 2/pi k_rho > 0.
// Returns "" when all three hold, else one line per violated inequality naming it and its numbers,
// e.g. "Eq. 5 (2) k_beta < 0 violated: k_beta = 1". Non-finite gains are reported too.
std::string checkStrongStability(const PolarGains& gains);

// Polar state of a robot relative to a target (Fig. 2, Eq. 3):
//   rho   = |target - robot|
//   alpha = wrap(atan2(dy, dx) - theta)            heading error to the target direction
//   beta  = wrap(target_theta - atan2(dy, dx))     (= target_theta - theta - alpha): the final
//                                                  heading term; with k_beta < 0 it turns the
//                                                  approach so the robot arrives at target_theta.
// At rho == 0 the direction is taken as the robot heading (alpha = 0).
struct PolarState {
  double rho = 0.0;
  double alpha = 0.0;
  double beta = 0.0;
};
PolarState toPolar(const geometry::Pose2D& robot, double target_x, double target_y,
                   double target_theta);

// One world point of a path.
struct Waypoint {
  double x = 0.0;
  double y = 0.0;
};

// A path to follow. Waypoints are driven to in order; the first one may be the robot's own start
// (it is passed at once). Without final_heading the robot stops at the last point facing wherever
// it arrived.
struct Path {
  std::vector<Waypoint> waypoints;
  std::optional<double> final_heading_rad;
};

struct MotionControllerOptions {
  PolarGains gains;  // must satisfy checkStrongStability()

  double max_linear_speed_m_s = 0.25;
  double max_angular_speed_rad_s = 2.0;
  double max_linear_accel_m_s2 = 0.5;
  double max_angular_accel_rad_s2 = 4.0;

  // Discretisation guard: the Table V gains are tuned for the continuous law; at a control period
  // dt with k_alpha * dt > max_gain_dt the heading loop would overshoot every step. Then all three
  // gains are scaled by the same factor max_gain_dt / (k_alpha * dt), which keeps Eq. 5 satisfied
  // (it is homogeneous). (0, 1].
  double max_gain_dt = 0.5;

  // An intermediate waypoint counts as passed once the robot is within this distance (the robot
  // does not stop there).
  double waypoint_tolerance_m = 0.15;
  // The goal (last waypoint) is reached within this distance; then translation stops.
  double goal_position_tolerance_m = 0.03;
  // With a final heading, the robot then turns in place until within this heading error.
  double goal_heading_tolerance_rad = 0.05;

  // Turn in place (v = 0) when |alpha| to the current target exceeds turn_in_place_enter_rad;
  // drive again once |alpha| < turn_in_place_exit_rad (hysteresis, exit < enter).
  double turn_in_place_enter_rad = 0.87;  // ~50 deg
  double turn_in_place_exit_rad = 0.17;   // ~10 deg

  // Returns "" when valid, else "<prefix>field: reason" lines (including Eq. 5 failures).
  std::string validate(const std::string& prefix = "") const;
};

enum class ControllerStatus {
  kIdle,                   // no path set (or it was cleared): command is a ramp down to zero
  kDriving,                // driving towards waypoint `target_index` with the polar law
  kTurningInPlace,         // v = 0, turning towards the current target direction
  kTurningToFinalHeading,  // at the goal position, turning in place to the final heading
  kGoalReached,            // within goal tolerances; command ramps down to zero
  kInvalidInput,           // non-finite pose or dt <= 0 / non-finite: zero command, state unchanged
};

const char* toString(ControllerStatus status);

struct ControlCommand {
  double v_m_s = 0.0;
  double w_rad_s = 0.0;
  ControllerStatus status = ControllerStatus::kIdle;
  int target_index = -1;            // waypoint being driven to, -1 without a path
  double distance_to_goal_m = 0.0;  // robot -> current target, then along the remaining path
  double progress = 0.0;            // 0..1, fraction of the path length already covered
  PolarState polar;                 // relative to the current target (final heading for the goal)
};

class MotionController {
 public:
  // Throws std::invalid_argument with options.validate("") when the options are invalid,
  // in particular when the gains violate Eq. 5.
  explicit MotionController(const MotionControllerOptions& options);

  // Starts following `path` (replaces any previous path; the last command is kept so the
  // acceleration limits still hold). An empty path is the same as clear().
  // Non-finite coordinates: the path is refused (returns false, nothing changes).
  bool setPath(const Path& path);
  // Drops the path; update() then ramps down to zero with status kIdle.
  void clear();
  // Forgets the last command too (e.g. after the robot was stopped externally).
  void reset();
  // Forgets only the last command and keeps the path: the robot was held still (e.g. while its
  // pose was stale) and drives on from standstill, within the acceleration limits.
  void resetCommand();

  // One control step: robot pose in the path's frame, dt = time since the previous command (s).
  ControlCommand update(const geometry::Pose2D& pose, double dt_s);

  bool hasPath() const { return !path_.waypoints.empty(); }
  bool goalReached() const { return phase_ == Phase::kDone; }
  const MotionControllerOptions& options() const { return options_; }

 private:
  enum class Phase { kIdle, kDriving, kTurning, kFinalHeading, kDone };

  // Applies speed, braking-distance and acceleration limits to (v, w) and stores the result.
  void limitAndStore(double dt_s, double v, double w, ControlCommand* cmd);
  // Distance from the robot to the point where it must have stopped (the goal, or a waypoint
  // whose turn exceeds turn_in_place_enter_rad), used for the braking-distance limit.
  double stopDistance(const geometry::Pose2D& pose) const;

  const MotionControllerOptions options_;
  Path path_;
  double path_length_m_ = 0.0;      // robot pose at the first update -> waypoints -> goal
  bool length_from_robot_ = false;  // path_length_m_ includes the robot's first leg
  std::vector<double> suffix_m_;    // suffix_m_[i]: path length from waypoint i to the end
  int target_index_ = -1;
  Phase phase_ = Phase::kIdle;
  bool turning_in_place_ = false;
  double last_v_ = 0.0;
  double last_w_ = 0.0;
};

}  // namespace mbot::navigation
