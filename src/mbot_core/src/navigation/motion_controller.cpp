#include "mbot_core/navigation/motion_controller.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "mbot_core/geometry/angles.h"

namespace mbot::navigation {
namespace {

bool finite(double x) { return std::isfinite(x); }

double clampTo(double x, double lo, double hi) { return std::min(std::max(x, lo), hi); }

// Largest speed from which braking at `accel` in steps of dt still stops within `distance`:
// the steps cover about w^2 / (2 a) + w dt / 2, solved for w.
double brakingSpeed(double distance, double accel, double dt) {
  distance = std::max(0.0, distance);
  return accel * (-0.5 * dt + std::sqrt(0.25 * dt * dt + 2.0 * distance / accel));
}

}  // namespace

std::string checkStrongStability(const PolarGains& g) {
  std::ostringstream out;
  if (!finite(g.k_rho) || !finite(g.k_alpha) || !finite(g.k_beta)) {
    out << "Eq. 5: gains must be finite: k_rho = " << g.k_rho << ", k_alpha = " << g.k_alpha
        << ", k_beta = " << g.k_beta << "\n";
    return out.str();
  }
  if (!(g.k_rho > 0.0)) out << "Eq. 5 (1) k_rho > 0 violated: k_rho = " << g.k_rho << "\n";
  if (!(-g.k_beta > 0.0)) out << "Eq. 5 (2) k_beta < 0 violated: k_beta = " << g.k_beta << "\n";
  const double third = g.k_alpha + 5.0 / 3.0 * g.k_beta - 2.0 / M_PI * g.k_rho;
  if (!(third > 0.0)) {
    out << "Eq. 5 (3) k_alpha + 5/3 k_beta - 2/pi k_rho > 0 violated: " << g.k_alpha << " + 5/3 * ("
        << g.k_beta << ") - 2/pi * " << g.k_rho << " = " << third << "\n";
  }
  return out.str();
}

PolarState toPolar(const geometry::Pose2D& robot, double target_x, double target_y,
                   double target_theta) {
  PolarState s;
  const double dx = target_x - robot.x;
  const double dy = target_y - robot.y;
  s.rho = std::hypot(dx, dy);
  const double direction = s.rho > 0.0 ? std::atan2(dy, dx) : robot.theta;
  s.alpha = geometry::angleDiff(direction, robot.theta);
  s.beta = geometry::angleDiff(target_theta, direction);
  return s;
}

std::string MotionControllerOptions::validate(const std::string& prefix) const {
  std::ostringstream out;
  const std::string stability = checkStrongStability(gains);
  if (!stability.empty()) {
    std::istringstream lines(stability);
    std::string line;
    while (std::getline(lines, line)) out << prefix << "gains: " << line << "\n";
  }
  auto positive = [&](const char* name, double value) {
    if (!(finite(value) && value > 0.0))
      out << prefix << name << ": must be > 0, got " << value << "\n";
  };
  positive("max_linear_speed_m_s", max_linear_speed_m_s);
  positive("max_angular_speed_rad_s", max_angular_speed_rad_s);
  positive("max_linear_accel_m_s2", max_linear_accel_m_s2);
  positive("max_angular_accel_rad_s2", max_angular_accel_rad_s2);
  positive("waypoint_tolerance_m", waypoint_tolerance_m);
  positive("goal_position_tolerance_m", goal_position_tolerance_m);
  positive("goal_heading_tolerance_rad", goal_heading_tolerance_rad);
  if (!(finite(max_gain_dt) && max_gain_dt > 0.0 && max_gain_dt <= 1.0)) {
    out << prefix << "max_gain_dt: must be in (0, 1], got " << max_gain_dt << "\n";
  }
  if (!(finite(turn_in_place_enter_rad) && turn_in_place_enter_rad > 0.0 &&
        turn_in_place_enter_rad < M_PI)) {
    out << prefix << "turn_in_place_enter_rad: must be in (0, pi), got " << turn_in_place_enter_rad
        << "\n";
  }
  if (!(finite(turn_in_place_exit_rad) && turn_in_place_exit_rad > 0.0 &&
        turn_in_place_exit_rad < turn_in_place_enter_rad)) {
    out << prefix << "turn_in_place_exit_rad: must be in (0, turn_in_place_enter_rad), got "
        << turn_in_place_exit_rad << "\n";
  }
  return out.str();
}

const char* toString(ControllerStatus status) {
  switch (status) {
    case ControllerStatus::kIdle:
      return "idle";
    case ControllerStatus::kDriving:
      return "driving";
    case ControllerStatus::kTurningInPlace:
      return "turning_in_place";
    case ControllerStatus::kTurningToFinalHeading:
      return "turning_to_final_heading";
    case ControllerStatus::kGoalReached:
      return "goal_reached";
    case ControllerStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

namespace {
MotionControllerOptions validated(const MotionControllerOptions& options) {
  const std::string error = options.validate("");
  if (!error.empty()) throw std::invalid_argument(error);
  return options;
}
}  // namespace

MotionController::MotionController(const MotionControllerOptions& options)
    : options_(validated(options)) {}

bool MotionController::setPath(const Path& path) {
  for (const Waypoint& w : path.waypoints) {
    if (!finite(w.x) || !finite(w.y)) return false;
  }
  if (path.final_heading_rad && !finite(*path.final_heading_rad)) return false;
  if (path.waypoints.empty()) {
    clear();
    return true;
  }
  path_ = path;
  const size_t n = path_.waypoints.size();
  suffix_m_.assign(n, 0.0);
  for (size_t i = n - 1; i-- > 0;) {
    suffix_m_[i] = suffix_m_[i + 1] + std::hypot(path_.waypoints[i + 1].x - path_.waypoints[i].x,
                                                 path_.waypoints[i + 1].y - path_.waypoints[i].y);
  }
  path_length_m_ = suffix_m_[0];
  length_from_robot_ = false;
  target_index_ = 0;
  phase_ = Phase::kDriving;
  turning_in_place_ = false;
  return true;
}

void MotionController::clear() {
  path_ = Path{};
  suffix_m_.clear();
  path_length_m_ = 0.0;
  target_index_ = -1;
  phase_ = Phase::kIdle;
  turning_in_place_ = false;
}

void MotionController::reset() {
  clear();
  resetCommand();
}

void MotionController::resetCommand() {
  last_v_ = 0.0;
  last_w_ = 0.0;
}

double MotionController::stopDistance(const geometry::Pose2D& pose) const {
  const auto& wps = path_.waypoints;
  const int last = static_cast<int>(wps.size()) - 1;
  double d = std::hypot(wps[target_index_].x - pose.x, wps[target_index_].y - pose.y);
  // Heading of the leg arriving at waypoint j: from the robot for the target, else the segment.
  double arrive = std::atan2(wps[target_index_].y - pose.y, wps[target_index_].x - pose.x);
  for (int j = target_index_; j < last; ++j) {
    const double leave = std::atan2(wps[j + 1].y - wps[j].y, wps[j + 1].x - wps[j].x);
    if (std::abs(geometry::angleDiff(leave, arrive)) > options_.turn_in_place_enter_rad) {
      // The robot will turn in place once it has passed j (within waypoint_tolerance_m); aim to
      // have stopped half-way into the tolerance circle so it does get inside it.
      return std::max(0.0, d - 0.5 * options_.waypoint_tolerance_m);
    }
    d += std::hypot(wps[j + 1].x - wps[j].x, wps[j + 1].y - wps[j].y);
    arrive = leave;
  }
  return d;
}

void MotionController::limitAndStore(double dt_s, double v, double w, ControlCommand* cmd) {
  v = clampTo(v, 0.0, options_.max_linear_speed_m_s);
  w = clampTo(w, -options_.max_angular_speed_rad_s, options_.max_angular_speed_rad_s);
  const double dv = options_.max_linear_accel_m_s2 * dt_s;
  const double dw = options_.max_angular_accel_rad_s2 * dt_s;
  v = std::max(0.0, clampTo(v, last_v_ - dv, last_v_ + dv));
  w = clampTo(w, last_w_ - dw, last_w_ + dw);
  last_v_ = v;
  last_w_ = w;
  cmd->v_m_s = v;
  cmd->w_rad_s = w;
}

ControlCommand MotionController::update(const geometry::Pose2D& pose, double dt_s) {
  ControlCommand cmd;
  if (!finite(pose.x) || !finite(pose.y) || !finite(pose.theta) || !finite(dt_s) || !(dt_s > 0.0)) {
    cmd.status = ControllerStatus::kInvalidInput;
    cmd.target_index = target_index_;
    return cmd;
  }
  if (phase_ == Phase::kIdle) {
    cmd.status = ControllerStatus::kIdle;
    limitAndStore(dt_s, 0.0, 0.0, &cmd);
    return cmd;
  }

  const auto& wps = path_.waypoints;
  const int last = static_cast<int>(wps.size()) - 1;
  auto distTo = [&](int i) { return std::hypot(wps[i].x - pose.x, wps[i].y - pose.y); };

  // Pass intermediate waypoints without stopping.
  if (phase_ == Phase::kDriving || phase_ == Phase::kTurning) {
    while (target_index_ < last && distTo(target_index_) < options_.waypoint_tolerance_m) {
      ++target_index_;
      turning_in_place_ = false;
    }
  }
  if (!length_from_robot_) {
    path_length_m_ = distTo(0) + suffix_m_[0];
    length_from_robot_ = true;
  }
  cmd.target_index = target_index_;
  const double remaining = distTo(target_index_) + suffix_m_[target_index_];
  cmd.distance_to_goal_m = phase_ == Phase::kDriving || phase_ == Phase::kTurning ? remaining : 0.0;
  cmd.progress = path_length_m_ > 0.0 ? clampTo(1.0 - remaining / path_length_m_, 0.0, 1.0) : 0.0;

  // Discretisation guard (see the options): one factor for all three gains keeps Eq. 5.
  const PolarGains& g = options_.gains;
  const double scale = std::min(1.0, options_.max_gain_dt / (g.k_alpha * dt_s));
  const double k_rho = g.k_rho * scale;
  const double k_alpha = g.k_alpha * scale;
  const double k_beta = g.k_beta * scale;
  // Turning in place: proportional on the heading error, capped so the robot can brake in time.
  auto turnCommand = [&](double error) {
    const double brake = brakingSpeed(std::abs(error), options_.max_angular_accel_rad_s2, dt_s);
    return std::copysign(std::min(k_alpha * std::abs(error), brake), error);
  };

  if ((phase_ == Phase::kDriving || phase_ == Phase::kTurning) && target_index_ == last &&
      distTo(last) < options_.goal_position_tolerance_m) {
    phase_ = Phase::kFinalHeading;
  }
  if (phase_ == Phase::kFinalHeading) {
    if (!path_.final_heading_rad) {
      phase_ = Phase::kDone;
    } else {
      const double error = geometry::angleDiff(*path_.final_heading_rad, pose.theta);
      cmd.polar = PolarState{distTo(last), 0.0, error};
      if (std::abs(error) < options_.goal_heading_tolerance_rad) {
        phase_ = Phase::kDone;
      } else {
        cmd.status = ControllerStatus::kTurningToFinalHeading;
        limitAndStore(dt_s, 0.0, turnCommand(error), &cmd);
        return cmd;
      }
    }
  }
  if (phase_ == Phase::kDone) {
    cmd.status = ControllerStatus::kGoalReached;
    cmd.progress = 1.0;
    cmd.distance_to_goal_m = 0.0;
    limitAndStore(dt_s, 0.0, 0.0, &cmd);
    return cmd;
  }

  // Target heading at the current waypoint: along the segment arriving there (so beta pulls the
  // robot onto the segment line); for a lone goal pose the final heading (the seed's polar law);
  // otherwise none (beta = 0).
  const Waypoint& t = wps[target_index_];
  double target_theta = 0.0;
  bool has_heading = false;
  if (target_index_ > 0) {
    const Waypoint& p = wps[target_index_ - 1];
    if (std::hypot(t.x - p.x, t.y - p.y) > 1e-9) {
      target_theta = std::atan2(t.y - p.y, t.x - p.x);
      has_heading = true;
    }
  } else if (last == 0 && path_.final_heading_rad) {
    target_theta = *path_.final_heading_rad;
    has_heading = true;
  }
  PolarState s = toPolar(pose, t.x, t.y, target_theta);
  if (!has_heading) s.beta = 0.0;
  cmd.polar = s;

  if (std::abs(s.alpha) > options_.turn_in_place_enter_rad) turning_in_place_ = true;
  if (turning_in_place_ && std::abs(s.alpha) < options_.turn_in_place_exit_rad) {
    turning_in_place_ = false;
  }
  if (turning_in_place_) {
    phase_ = Phase::kTurning;
    cmd.status = ControllerStatus::kTurningInPlace;
    limitAndStore(dt_s, 0.0, turnCommand(s.alpha), &cmd);
    return cmd;
  }
  phase_ = Phase::kDriving;
  cmd.status = ControllerStatus::kDriving;
  // Eq. 4, with rho measured along the remaining path so intermediate waypoints do not slow the
  // robot down, and capped by the braking distance to the next stop.
  double v = k_rho * remaining;
  v = std::min(v, brakingSpeed(stopDistance(pose), options_.max_linear_accel_m_s2, dt_s));
  const double w = k_alpha * s.alpha + k_beta * s.beta;
  limitAndStore(dt_s, v, w, &cmd);
  return cmd;
}

}  // namespace mbot::navigation
