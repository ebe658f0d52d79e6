#include "mbot_core/sim/robot.h"

#include <algorithm>
#include <cmath>

#include "mbot_core/common/random.h"
#include "mbot_core/geometry/angles.h"

namespace mbot::sim {
namespace {

bool positiveFinite(double v) { return std::isfinite(v) && v > 0.0; }
bool fractionOk(double v) { return v >= 0.0 && v < 1.0; }  // false for NaN

double sanitizeDuty(double duty) { return std::isfinite(duty) ? std::clamp(duty, -1.0, 1.0) : 0.0; }

}  // namespace

std::string RobotParams::validate(const std::string& p) const {
  if (!positiveFinite(wheel_radius_left_m)) return p + "wheel_radius_left_m must be finite and > 0";
  if (!positiveFinite(wheel_radius_right_m))
    return p + "wheel_radius_right_m must be finite and > 0";
  if (!positiveFinite(base_radius_m)) return p + "base_radius_m must be finite and > 0";
  if (!positiveFinite(body_radius_m)) return p + "body_radius_m must be finite and > 0";
  if (!positiveFinite(gear_ratio)) return p + "gear_ratio must be finite and > 0";
  if (!positiveFinite(encoder_res)) return p + "encoder_res must be finite and > 0";
  for (int i = 0; i < 2; ++i) {
    const std::string side = i == 0 ? "[0] (left)" : "[1] (right)";
    if (motor_polarity[i] != 1 && motor_polarity[i] != -1) {
      return p + "motor_polarity" + side + " must be +1 or -1";
    }
    if (encoder_polarity[i] != 1 && encoder_polarity[i] != -1) {
      return p + "encoder_polarity" + side + " must be +1 or -1";
    }
  }
  if (!fractionOk(slip_mean)) return p + "slip_mean must be in [0, 1)";
  if (!(std::isfinite(slip_stddev) && slip_stddev >= 0.0)) {
    return p + "slip_stddev must be finite and >= 0";
  }
  if (!fractionOk(turn_scrub)) return p + "turn_scrub must be in [0, 1)";
  if (!(std::isfinite(contact_release_m) && contact_release_m >= 0.0)) {
    return p + "contact_release_m must be finite and >= 0";
  }
  return "";
}

Robot::Robot(const RobotParams& params, const MotorParams& left, const MotorParams& right,
             const geometry::Pose2D& pose)
    : params_(params),
      left_(left),
      right_(right),
      pose_(pose),
      ticks_per_rad_(params.gear_ratio * params.encoder_res / (2.0 * M_PI)) {}

void Robot::step(double duty_left, double duty_right, double dt_s, const World& world,
                 std::mt19937_64& rng) {
  if (!(dt_s > 0.0)) return;
  const std::array<double, 2> dphi = {
      left_.step(params_.motor_polarity[0] * sanitizeDuty(duty_left), dt_s),
      right_.step(params_.motor_polarity[1] * sanitizeDuty(duty_right), dt_s)};
  std::array<double, 2> traction{};
  for (int i = 0; i < 2; ++i) {
    wheel_angle_rad_[i] += dphi[i];
    double slip = params_.slip_mean;
    if (params_.slip_stddev > 0.0) slip += params_.slip_stddev * common::gaussian(rng);
    traction[i] = 1.0 - std::clamp(slip, 0.0, 1.0);
  }
  // Forward travel of each contact patch (the right wheel's outward axis points right).
  const double dl = params_.wheel_radius_left_m * dphi[0] * traction[0];
  const double dr = -params_.wheel_radius_right_m * dphi[1] * traction[1];
  const double ds = 0.5 * (dl + dr);
  const double dth = (dr - dl) / (2.0 * params_.base_radius_m) * (1.0 - params_.turn_scrub);

  geometry::Pose2D next = pose_;
  if (std::fabs(dth) > 1e-12) {
    const double k = ds / dth;
    next.x += k * (std::sin(pose_.theta + dth) - std::sin(pose_.theta));
    next.y -= k * (std::cos(pose_.theta + dth) - std::cos(pose_.theta));
  } else {
    next.x += ds * std::cos(pose_.theta + 0.5 * dth);
    next.y += ds * std::sin(pose_.theta + 0.5 * dth);
  }
  next.theta = geometry::wrapAngle(pose_.theta + dth);

  const bool blocked = world.discCollides(next, params_.body_radius_m);
  const double vx_before = vx_mps_;
  if (blocked) {
    pose_.theta = next.theta;
    vx_mps_ = 0.0;
    if (!in_contact_) {
      ++collisions_;
      in_contact_ = true;
    }
  } else {
    pose_ = next;
    vx_mps_ = ds / dt_s;
    if (in_contact_ &&
        !world.discCollides(pose_, params_.body_radius_m + params_.contact_release_m)) {
      in_contact_ = false;
    }
  }
  wz_radps_ = dth / dt_s;
  ax_mps2_ = (vx_mps_ - vx_before) / dt_s;
  ay_mps2_ = vx_mps_ * wz_radps_;  // centripetal
}

std::array<int64_t, 2> Robot::rawTicks() const {
  std::array<int64_t, 2> ticks{};
  for (int i = 0; i < 2; ++i) {
    ticks[i] = static_cast<int64_t>(
        std::floor(params_.encoder_polarity[i] * wheel_angle_rad_[i] * ticks_per_rad_));
  }
  return ticks;
}

bool Robot::teleport(const geometry::Pose2D& pose, const World& world) {
  if (!std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(pose.theta)) return false;
  if (world.discCollides(pose, params_.body_radius_m)) return false;
  pose_ = {pose.x, pose.y, geometry::wrapAngle(pose.theta)};
  in_contact_ = false;
  return true;
}

}  // namespace mbot::sim
