#include "mbot_core/navigation/motion_controller.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "mbot_core/geometry/angles.h"

namespace mbot::navigation {
namespace {

bool finite(double x) { return std::isfinite(x); }

// Pursuit's lateral integral runs only while the robot is this close to the line (m).
constexpr double kIntegralBandM = 0.01;
// Pursuit's speed for the last part before a stop (m/s).
constexpr double kCreepSpeedMS = 0.03;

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
  if (mode != ControllerMode::kPolar && mode != ControllerMode::kPursuit) {
    out << prefix << "mode: unknown controller mode " << static_cast<int>(mode) << "\n";
  }
  positive("lookahead_m", lookahead_m);
  if (!(finite(lateral_integral_gain) && lateral_integral_gain >= 0.0)) {
    out << prefix << "lateral_integral_gain: must be >= 0, got " << lateral_integral_gain << "\n";
  } else if (finite(lookahead_m) && lookahead_m > 0.0 &&
             !(lateral_integral_gain < 4.0 / (lookahead_m * lookahead_m * lookahead_m))) {
    out << prefix << "lateral_integral_gain: must be < 4 / lookahead_m^3 = "
        << 4.0 / (lookahead_m * lookahead_m * lookahead_m) << " (stability), got "
        << lateral_integral_gain << "\n";
  }
  if (!(finite(max_integral_curvature) && max_integral_curvature >= 0.0)) {
    out << prefix << "max_integral_curvature: must be >= 0, got " << max_integral_curvature << "\n";
  }
  positive("corner_tolerance_m", corner_tolerance_m);
  if (!(finite(corner_stop_rad) && corner_stop_rad > 0.0 && corner_stop_rad <= M_PI)) {
    out << prefix << "corner_stop_rad: must be in (0, pi], got " << corner_stop_rad << "\n";
  }
  if (!(finite(align_tolerance_rad) && align_tolerance_rad > 0.0 &&
        align_tolerance_rad < turn_in_place_enter_rad)) {
    out << prefix << "align_tolerance_rad: must be in (0, turn_in_place_enter_rad), got "
        << align_tolerance_rad << "\n";
  }
  return out.str();
}

const char* toString(ControllerMode mode) {
  switch (mode) {
    case ControllerMode::kPolar:
      return "polar";
    case ControllerMode::kPursuit:
      return "pursuit";
  }
  return "unknown";
}

bool parseControllerMode(const std::string& text, ControllerMode* mode) {
  if (text == "polar") {
    *mode = ControllerMode::kPolar;
  } else if (text == "pursuit") {
    *mode = ControllerMode::kPursuit;
  } else {
    return false;
  }
  return true;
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

  // Pursuit: drop repeated points, mark where the robot stops (sharp corners, the goal).
  pts_.clear();
  pts_index_.clear();
  for (size_t i = 0; i < n; ++i) {
    const Waypoint& w = path_.waypoints[i];
    if (!pts_.empty() && std::hypot(w.x - pts_.back().x, w.y - pts_.back().y) < 1e-6) {
      pts_index_.back() = static_cast<int>(i);
      continue;
    }
    pts_.push_back(w);
    pts_index_.push_back(static_cast<int>(i));
  }
  const size_t m = pts_.size();
  stop_at_.assign(m, false);
  stop_at_[m - 1] = true;
  for (size_t j = 1; j + 1 < m; ++j) {
    const double in = std::atan2(pts_[j].y - pts_[j - 1].y, pts_[j].x - pts_[j - 1].x);
    const double out = std::atan2(pts_[j + 1].y - pts_[j].y, pts_[j + 1].x - pts_[j].x);
    stop_at_[j] = std::abs(geometry::angleDiff(out, in)) > options_.corner_stop_rad;
  }
  pts_suffix_m_.assign(m, 0.0);
  for (size_t j = m - 1; j-- > 0;) {
    pts_suffix_m_[j] =
        pts_suffix_m_[j + 1] + std::hypot(pts_[j + 1].x - pts_[j].x, pts_[j + 1].y - pts_[j].y);
  }
  seg_ = 0;
  approach_ = m < 2;  // a lone goal point: the polar law
  // A robot standing still aligns with the path first (cheap, and it does not start with a
  // lateral swing); one already driving (a replan) drives on.
  if (options_.mode == ControllerMode::kPursuit && !approach_) turning_in_place_ = last_v_ < 0.01;
  return true;
}

void MotionController::clear() {
  path_ = Path{};
  suffix_m_.clear();
  pts_.clear();
  pts_index_.clear();
  stop_at_.clear();
  pts_suffix_m_.clear();
  seg_ = 0;
  approach_ = false;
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
  lateral_integral_ = 0.0;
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

PolarGains MotionController::scaledGains(double dt_s) const {
  // Discretisation guard (see the options): one factor for all three gains keeps Eq. 5.
  const PolarGains& g = options_.gains;
  const double scale = std::min(1.0, options_.max_gain_dt / (g.k_alpha * dt_s));
  return PolarGains{g.k_rho * scale, g.k_alpha * scale, g.k_beta * scale};
}

namespace {
// Turning in place: proportional on the heading error, capped so the robot can brake in time.
double turnCommand(double error, double k_alpha, double accel, double dt_s) {
  const double brake = brakingSpeed(std::abs(error), accel, dt_s);
  return std::copysign(std::min(k_alpha * std::abs(error), brake), error);
}

struct SegmentFrame {
  double len = 0.0;
  double ux = 1.0;
  double uy = 0.0;
  double along = 0.0;    // projection of the robot, unclamped (m from the segment start)
  double lateral = 0.0;  // left of the segment positive
};

SegmentFrame segmentFrame(const Waypoint& a, const Waypoint& b, const geometry::Pose2D& pose) {
  SegmentFrame f;
  f.len = std::hypot(b.x - a.x, b.y - a.y);
  if (f.len > 0.0) {
    f.ux = (b.x - a.x) / f.len;
    f.uy = (b.y - a.y) / f.len;
  }
  const double rx = pose.x - a.x;
  const double ry = pose.y - a.y;
  f.along = rx * f.ux + ry * f.uy;
  f.lateral = f.ux * ry - f.uy * rx;
  return f;
}
}  // namespace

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
  const bool moving = phase_ == Phase::kDriving || phase_ == Phase::kTurning;
  const bool pursuit = options_.mode == ControllerMode::kPursuit;

  if (moving && pursuit && !approach_) {
    // Move on along the path: past a shallow corner once the projection has left the segment,
    // at a sharp corner once within corner_tolerance_m of it (then turn in place), and hand the
    // goal's last part to the polar law.
    const int n_seg = static_cast<int>(pts_.size()) - 1;
    while (true) {
      const SegmentFrame f = segmentFrame(pts_[seg_], pts_[seg_ + 1], pose);
      const double to_end = f.len - f.along;
      if (seg_ + 1 == n_seg) {
        // At (or past) the goal along the path but not within its tolerance (a lateral error):
        // the polar law finishes, turning in place if need be.
        if (to_end <= 1e-3) approach_ = true;
        break;
      }
      if (stop_at_[seg_ + 1]) {
        if (to_end > options_.corner_tolerance_m) break;
        turning_in_place_ = true;
      } else if (to_end > 0.0) {
        break;
      }
      ++seg_;
    }
    target_index_ = approach_ ? last : pts_index_[seg_ + 1];
  } else if (moving && !pursuit) {
    // Pass intermediate waypoints without stopping.
    while (target_index_ < last && distTo(target_index_) < options_.waypoint_tolerance_m) {
      ++target_index_;
      turning_in_place_ = false;
    }
  }
  if (moving && pursuit && approach_) target_index_ = last;
  if (!length_from_robot_) {
    path_length_m_ = distTo(0) + suffix_m_[0];
    length_from_robot_ = true;
  }
  cmd.target_index = target_index_;
  double remaining = distTo(target_index_) + suffix_m_[target_index_];
  if (pursuit && !approach_ && pts_.size() >= 2) {
    const SegmentFrame f = segmentFrame(pts_[seg_], pts_[seg_ + 1], pose);
    remaining =
        std::max(0.0, f.len - std::min(std::max(f.along, 0.0), f.len)) + pts_suffix_m_[seg_ + 1];
  }
  cmd.distance_to_goal_m = moving ? remaining : 0.0;
  cmd.progress = path_length_m_ > 0.0 ? clampTo(1.0 - remaining / path_length_m_, 0.0, 1.0) : 0.0;

  const PolarGains g = scaledGains(dt_s);
  bool at_goal =
      moving && target_index_ == last && distTo(last) < options_.goal_position_tolerance_m;
  if (at_goal && pursuit && !approach_) {
    // Pursuit creeps on to half the tolerance along the path (it stops nearer the point).
    const SegmentFrame f = segmentFrame(pts_[seg_], pts_[seg_ + 1], pose);
    at_goal = f.len - f.along <= 0.5 * options_.goal_position_tolerance_m;
  }
  if (at_goal) phase_ = Phase::kFinalHeading;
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
        limitAndStore(dt_s, 0.0,
                      turnCommand(error, g.k_alpha, options_.max_angular_accel_rad_s2, dt_s), &cmd);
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
  if (pursuit && !approach_) {
    updatePursuit(pose, dt_s, &cmd);
  } else {
    updatePolar(pose, dt_s, remaining, &cmd);
  }
  return cmd;
}

void MotionController::updatePolar(const geometry::Pose2D& pose, double dt_s, double remaining,
                                   ControlCommand* cmd) {
  const auto& wps = path_.waypoints;
  const int last = static_cast<int>(wps.size()) - 1;
  const PolarGains g = scaledGains(dt_s);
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
  cmd->polar = s;

  if (std::abs(s.alpha) > options_.turn_in_place_enter_rad) turning_in_place_ = true;
  if (turning_in_place_ && std::abs(s.alpha) < options_.turn_in_place_exit_rad) {
    turning_in_place_ = false;
  }
  if (turning_in_place_) {
    phase_ = Phase::kTurning;
    cmd->status = ControllerStatus::kTurningInPlace;
    limitAndStore(dt_s, 0.0,
                  turnCommand(s.alpha, g.k_alpha, options_.max_angular_accel_rad_s2, dt_s), cmd);
    return;
  }
  phase_ = Phase::kDriving;
  cmd->status = ControllerStatus::kDriving;
  // Eq. 4, with rho measured along the remaining path so intermediate waypoints do not slow the
  // robot down, and capped by the braking distance to the next stop.
  double v = g.k_rho * remaining;
  v = std::min(v, brakingSpeed(stopDistance(pose), options_.max_linear_accel_m_s2, dt_s));
  const double w = g.k_alpha * s.alpha + g.k_beta * s.beta;
  limitAndStore(dt_s, v, w, cmd);
}

void MotionController::updatePursuit(const geometry::Pose2D& pose, double dt_s,
                                     ControlCommand* cmd) {
  const PolarGains g = scaledGains(dt_s);
  const SegmentFrame f = segmentFrame(pts_[seg_], pts_[seg_ + 1], pose);

  // The look-ahead point: lookahead_m along the path from the robot's projection, past shallow
  // corners; at a sharp corner or the goal it stays on the line of the segment arriving there.
  const double at0 = std::min(std::max(f.along, 0.0), f.len);
  int j = seg_;
  double at = at0;
  double left = options_.lookahead_m;
  SegmentFrame fj = f;
  while (!stop_at_[j + 1] && left > fj.len - at) {
    left -= fj.len - at;
    ++j;
    at = 0.0;
    fj = segmentFrame(pts_[j], pts_[j + 1], pose);
  }
  const double cx = pts_[j].x + fj.ux * (at + left);
  const double cy = pts_[j].y + fj.uy * (at + left);
  // In the robot frame.
  const double dx = cx - pose.x;
  const double dy = cy - pose.y;
  const double c = std::cos(pose.theta);
  const double s = std::sin(pose.theta);
  const double xr = c * dx + s * dy;
  const double yr = -s * dx + c * dy;
  const double alpha = std::atan2(yr, xr);
  cmd->polar = toPolar(pose, cx, cy, std::atan2(f.uy, f.ux));

  if (std::abs(alpha) > options_.turn_in_place_enter_rad) turning_in_place_ = true;
  if (turning_in_place_ && std::abs(alpha) < options_.align_tolerance_rad) {
    turning_in_place_ = false;
  }
  if (turning_in_place_) {
    phase_ = Phase::kTurning;
    cmd->status = ControllerStatus::kTurningInPlace;
    limitAndStore(dt_s, 0.0, turnCommand(alpha, g.k_alpha, options_.max_angular_accel_rad_s2, dt_s),
                  cmd);
    return;
  }
  phase_ = Phase::kDriving;
  cmd->status = ControllerStatus::kDriving;

  // Speed: the limit, the braking distance to the next stop (a sharp corner or the goal), and
  // the curvature (w = v kappa within the turn rate limit). Braking aims at the corner's
  // tolerance or half the goal's, the last part is crept at kCreepSpeed: the wheels' lag then adds
  // millimetres of coasting once v = 0 is asked for, not centimetres.
  int k = seg_ + 1;
  while (!stop_at_[k]) ++k;
  const double to_stop = f.len - at0 + pts_suffix_m_[seg_ + 1] - pts_suffix_m_[k];
  const double d2 = xr * xr + yr * yr;
  // Integral action (see the options): the distance driven since the last step is about
  // last_v_ * dt, and only near the line: a bias leaves millimetres, a transient (a start
  // off the line) is pure pursuit's to correct and would wind the integral up.
  if (last_v_ > 0.05 && std::abs(f.lateral) < kIntegralBandM) {
    lateral_integral_ += f.lateral * last_v_ * dt_s;
  }
  const double i_max = options_.lateral_integral_gain > 0.0
                           ? options_.max_integral_curvature / options_.lateral_integral_gain
                           : 0.0;
  lateral_integral_ = clampTo(lateral_integral_, -i_max, i_max);
  const double kappa =
      (d2 > 1e-12 ? 2.0 * yr / d2 : 0.0) - options_.lateral_integral_gain * lateral_integral_;
  const double tolerance = k + 1 == static_cast<int>(pts_.size())
                               ? 0.5 * options_.goal_position_tolerance_m
                               : options_.corner_tolerance_m;
  double v =
      std::min(options_.max_linear_speed_m_s,
               std::max(brakingSpeed(to_stop - tolerance, options_.max_linear_accel_m_s2, dt_s),
                        kCreepSpeedMS));
  if (std::abs(kappa) > 1e-9) v = std::min(v, options_.max_angular_speed_rad_s / std::abs(kappa));
  // The acceleration limit first, so that w = v kappa keeps the curvature.
  const double dv = options_.max_linear_accel_m_s2 * dt_s;
  v = std::max(0.0, clampTo(v, last_v_ - dv, last_v_ + dv));
  limitAndStore(dt_s, v, v * kappa, cmd);
}

}  // namespace mbot::navigation
