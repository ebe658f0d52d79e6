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
//
// Two path-following laws (MotionControllerOptions::mode):
//  - kPolar, the seed's: the polar law of Eq. 4 towards the current waypoint, with beta measured
//    against the heading of the segment arriving there, waypoints passed within
//    waypoint_tolerance_m. Its cross-track correction is (k_alpha - k_beta) e / rho for a lateral
//    error e at a distance rho from the waypoint: weak far from it and ever stronger close to it,
//    and its heading loop runs at k_alpha (scaled: 10 /s at 20 Hz), fast enough for the pose's
//    latency and the wheel controller's lag to make it ring: the robot weaves.
//  - kPursuit (ours): pure pursuit of a point lookahead_m ahead of the robot's projection on the
//    path, curvature 2 y / d^2 of that point in the robot frame. Linearised about a straight
//    segment the lateral error obeys e'' + (2 / L) e' + (2 / L^2) e = 0 per metre driven (L the
//    lookahead): damping 0.71 at any speed, no overshoot to speak of, errors halve every ~0.35 L.
//    The look-ahead point stays on the current segment's line at a sharp corner (turn above
//    corner_stop_rad) and at the goal, so the robot drives straight into them, brakes to
//    stop at them (creeping the last millimetres), turns in place at a corner until aligned within
//    align_tolerance_rad with the next segment, and finishes the goal with the polar law (the last
//    centimetres, and the final heading) as the seed does. Shallow corners are rounded within the
//    lookahead.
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

enum class ControllerMode {
  kPolar,    // the seed's polar law from waypoint to waypoint
  kPursuit,  // pure pursuit along the path (see the top of this file)
};
const char* toString(ControllerMode mode);
// "polar" / "pursuit" -> mode; false for anything else.
bool parseControllerMode(const std::string& text, ControllerMode* mode);

struct MotionControllerOptions {
  // Default: the seed's law, so MotionControllerOptions{} is the seed controller; the shipped
  // motion_controller.yaml chooses pursuit.
  ControllerMode mode = ControllerMode::kPolar;

  PolarGains gains;  // must satisfy checkStrongStability() (also in pursuit mode: the goal's
                     // last centimetres and the turns in place use k_alpha)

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

  // Pursuit only. Look-ahead distance along the path (> 0).
  double lookahead_m = 0.2;
  // Integral action on the lateral error, per metre driven: curvature -= gain * integral(e ds),
  // (1/m^3, >= 0, 0 = none). A robot whose wheels do not quite obey the command (a calibration
  // that is not the motors', unequal wheels) drives a curvature bias b; pure pursuit alone
  // settles at e = b L^2 / 2 beside the line (6-7 mm in the simulator at L = 0.3 m, 3 mm at
  // 0.2 m). With the integral the loop is s^3 + (2/L) s^2 + (2/L^2) s + gain per metre: stable
  // for gain < 4 / L^3 (500 at 0.2 m; checked); 30 at 0.2 m keeps the oscillatory pair well
  // damped and removes the offset within ~0.3 m (drive_sim: lateral RMS 3 -> 1.7 mm). The
  // integral is kept across segments and paths (the bias is the robot's), frozen while turning
  // in place, below 0.05 m/s and while the robot is more than 1 cm off the line (a transient,
  // pure pursuit's to correct), bounded by max_integral_curvature, and cleared by reset() and
  // resetCommand() (the robot was held still).
  double lateral_integral_gain = 30.0;
  double max_integral_curvature = 0.5;  // rad/m, >= 0
  // A sharp corner (turn > corner_stop_rad) counts as reached once the robot's
  // projection on the segment is this close to its end (> 0). The robot brakes to reach the
  // edge of this tolerance and creeps the rest at 0.03 m/s, so it stops within millimetres of
  // it. At the goal the same with half of goal_position_tolerance_m along the path: pursuit's goal
  // is reached within goal_position_tolerance_m and at most half of it before the goal.
  double corner_tolerance_m = 0.01;
  // Turning in place (at the start, at a sharp corner) ends once the look-ahead point is within
  // this angle of the heading; in (0, turn_in_place_enter_rad). Smaller than the polar law's
  // exit: the lateral error a residual heading error leaves is ~ heading error * lookahead.
  double align_tolerance_rad = 0.05;
  // Pursuit only. A corner whose turn exceeds this is sharp: the robot stops there and turns in
  // place; shallower ones are rounded within the lookahead at the curvature's speed (w = v kappa
  // within max_angular_speed_rad_s). In (0, pi]; the default is turn_in_place_enter_rad's.
  double corner_stop_rad = 0.87;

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
  // The polar law towards waypoint target_index_ (turning in place when it is far off).
  void updatePolar(const geometry::Pose2D& pose, double dt_s, double remaining,
                   ControlCommand* cmd);
  // Pure pursuit; falls back to updatePolar() for the goal's last centimetres.
  void updatePursuit(const geometry::Pose2D& pose, double dt_s, ControlCommand* cmd);
  // The gains after the discretisation guard for this dt.
  PolarGains scaledGains(double dt_s) const;

  const MotionControllerOptions options_;
  Path path_;
  double path_length_m_ = 0.0;      // robot pose at the first update -> waypoints -> goal
  bool length_from_robot_ = false;  // path_length_m_ includes the robot's first leg
  std::vector<double> suffix_m_;    // suffix_m_[i]: path length from waypoint i to the end
  int target_index_ = -1;
  Phase phase_ = Phase::kIdle;
  bool turning_in_place_ = false;
  // Pursuit: the path without repeated points, the original index of each, whether the robot
  // must stop and turn at each (sharp corners; the goal), the current segment pts_[seg_] ->
  // pts_[seg_ + 1], and whether the goal's last part is left to the polar law.
  std::vector<Waypoint> pts_;
  std::vector<int> pts_index_;
  std::vector<bool> stop_at_;
  std::vector<double> pts_suffix_m_;
  int seg_ = 0;
  bool approach_ = false;
  double lateral_integral_ = 0.0;  // integral of the lateral error over distance (m^2)
  double last_v_ = 0.0;
  double last_w_ = 0.0;
};

}  // namespace mbot::navigation
