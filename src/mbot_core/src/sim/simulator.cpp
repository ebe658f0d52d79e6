#include "mbot_core/sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "mbot_core/common/random.h"
#include "mbot_core/geometry/angles.h"

namespace mbot::sim {
namespace {

// Sub-stream numbers of the per-model generators (see deriveSeed).
constexpr uint64_t kRobotStream = 1;
constexpr uint64_t kImuStream = 2;
constexpr uint64_t kBatteryStream = 3;
constexpr uint64_t kLidarStream = 4;

std::string poseText(const geometry::Pose2D& p) {
  return "(" + std::to_string(p.x) + ", " + std::to_string(p.y) + ", " + std::to_string(p.theta) +
         ")";
}

}  // namespace

MotorParams bot108LeftMotor() {
  MotorParams m;
  m.slope_pos = dutyPerRpmToDutyPerRadps(0.0058);
  m.intercept_pos = 0.0840;
  m.slope_neg = dutyPerRpmToDutyPerRadps(0.0057);
  m.intercept_neg = -0.0989;
  m.time_constant_s = 0.1;
  return m;
}

MotorParams bot108RightMotor() {
  MotorParams m;
  m.slope_pos = dutyPerRpmToDutyPerRadps(0.0055);
  m.intercept_pos = 0.0923;
  m.slope_neg = dutyPerRpmToDutyPerRadps(0.0061);
  m.intercept_neg = -0.0969;
  m.time_constant_s = 0.1;
  return m;
}

std::string SimulatorOptions::validate() const {
  if (!(physics_rate_hz >= 200.0 && physics_rate_hz <= 100000.0)) {
    return "physics_rate_hz must be in [200, 100000]";
  }
  std::string e;
  if (!(e = robot.validate("robot.")).empty()) return e;
  if (!(e = left_motor.validate("left_motor.")).empty()) return e;
  if (!(e = right_motor.validate("right_motor.")).empty()) return e;
  if (!(e = imu.validate("imu.")).empty()) return e;
  if (!(e = lidar.validate("lidar.")).empty()) return e;
  if (!(e = battery.validate("battery.")).empty()) return e;
  if (!std::isfinite(initial_pose.x) || !std::isfinite(initial_pose.y) ||
      !std::isfinite(initial_pose.theta)) {
    return "initial_pose must be finite";
  }
  return "";
}

std::string Simulator::check(const SimulatorOptions& options, const World& world) {
  const std::string e = options.validate();
  if (!e.empty()) return e;
  if (world.discCollides(options.initial_pose, options.robot.body_radius_m)) {
    return "initial_pose " + poseText(options.initial_pose) + ": the robot's disc (radius " +
           std::to_string(options.robot.body_radius_m) + " m) overlaps a wall or leaves the map";
  }
  return "";
}

std::unique_ptr<Simulator> Simulator::create(const SimulatorOptions& options, World world,
                                             std::string* error) {
  const std::string e = check(options, world);
  if (!e.empty()) {
    if (error != nullptr) *error = e;
    return nullptr;
  }
  return std::unique_ptr<Simulator>(new Simulator(Unchecked{}, options, std::move(world)));
}

Simulator::Simulator(const SimulatorOptions& options, World world)
    : Simulator(Unchecked{}, options, std::move(world)) {
  const std::string e = check(options_, world_);
  if (!e.empty()) throw std::invalid_argument("Simulator: " + e);
}

Simulator::Simulator(Unchecked, const SimulatorOptions& options, World world)
    : options_(options),
      world_(std::move(world)),
      robot_(options.robot, options.left_motor, options.right_motor,
             {options.initial_pose.x, options.initial_pose.y,
              geometry::wrapAngle(options.initial_pose.theta)}),
      imu_(options.imu),
      battery_(options.battery),
      // The head is already spinning at t = 0; its first ray falls in the first step.
      lidar_(options.lidar, 1.0 / (options.lidar.rate_hz * options.lidar.rays_per_revolution)),
      robot_rng_(common::deriveSeed(options.seed, kRobotStream)),
      imu_rng_(common::deriveSeed(options.seed, kImuStream)),
      battery_rng_(common::deriveSeed(options.seed, kBatteryStream)),
      lidar_rng_(common::deriveSeed(options.seed, kLidarStream)) {}

void Simulator::setDuty(float left, float right) { duty_ = {left, right}; }

void Simulator::step() {
  const double dt = physicsStep();
  const double t0 = time();
  const geometry::Pose2D before = robot_.pose();
  robot_.step(duty_[0], duty_[1], dt, world_, robot_rng_);
  ++steps_;
  const double t1 = time();
  const geometry::Pose2D after = robot_.pose();

  imu_.update(dt, {0.0, 0.0, robot_.wz()}, {robot_.ax(), robot_.ay(), 0.0}, imu_rng_);
  auto load = [](float d) { return std::isfinite(d) ? std::min(1.0, std::fabs(double{d})) : 0.0; };
  battery_.step(dt, 0.5 * (load(duty_[0]) + load(duty_[1])), battery_rng_);

  // The body moves smoothly within a step: interpolate linearly (heading the short way).
  const double dtheta = geometry::angleDiff(after.theta, before.theta);
  auto pose_at = [&](double t) {
    const double f = (t - t0) / (t1 - t0);
    return geometry::Pose2D{before.x + f * (after.x - before.x),
                            before.y + f * (after.y - before.y),
                            geometry::wrapAngle(before.theta + f * dtheta)};
  };
  lidar_.advance(t0, t1, pose_at, world_, lidar_rng_);
}

void Simulator::runUntil(double t_s) {
  if (!std::isfinite(t_s)) return;
  while (time() < t_s) step();
}

bool Simulator::teleport(const geometry::Pose2D& pose) { return robot_.teleport(pose, world_); }

}  // namespace mbot::sim
