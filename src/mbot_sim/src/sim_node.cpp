#include "mbot_sim/sim_node.h"

#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/UInt32.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "mbot_core/common/map_io.h"

namespace mbot_sim {
namespace {

geometry_msgs::Quaternion yawToQuaternion(double yaw) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(yaw / 2.0);
  q.w = std::cos(yaw / 2.0);
  return q;
}

uint64_t stepsPer(double period_s, double physics_rate_hz) {
  return std::max<uint64_t>(1, static_cast<uint64_t>(std::llround(period_s * physics_rate_hz)));
}

}  // namespace

std::unique_ptr<SimNode> SimNode::create(ros::NodeHandle nh, ros::NodeHandle pnh,
                                         const SimNodeOptions& options, std::string* error) {
  mbot::common::OccupancyMap map;
  if (!mbot::common::loadMap(options.world_file, &map, error)) return nullptr;
  const std::string map_error = mbot::sim::World::validateMap(map);
  if (!map_error.empty()) {
    *error = options.world_file + ": " + map_error;
    return nullptr;
  }
  auto sim = mbot::sim::Simulator::create(options.sim, mbot::sim::World(std::move(map)), error);
  if (!sim) return nullptr;
  std::unique_ptr<SimNode> node(new SimNode(nh, pnh, options, std::move(sim)));
  if (!node->link_.open(options.port, options.firmware_params, error)) return nullptr;
  node->firmware_period_steps_ =
      stepsPer(node->link_.controlPeriodS(), options.sim.physics_rate_hz);
  ROS_INFO("mbot_sim: world %s, firmware data port on %s (-> %s), rtf %.2f, seed %llu",
           options.world_file.c_str(), options.port.c_str(), node->link_.slavePath().c_str(),
           options.rtf, static_cast<unsigned long long>(options.sim.seed));
  return node;
}

SimNode::SimNode(ros::NodeHandle nh, ros::NodeHandle pnh, const SimNodeOptions& options,
                 std::unique_ptr<mbot::sim::Simulator> sim)
    : options_(options), nh_(nh), pnh_(pnh), sim_(std::move(sim)) {
  const double rate = options_.sim.physics_rate_hz;
  clock_period_steps_ = stepsPer(1.0 / options_.clock_rate_hz, rate);
  truth_period_steps_ = stepsPer(1.0 / options_.ground_truth_rate_hz, rate);
  clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("clock", 10);
  scan_pub_ = nh_.advertise<sensor_msgs::LaserScan>("scan", 10);
  truth_pub_ = nh_.advertise<nav_msgs::Odometry>("mbot_sim/ground_truth", 50);
  collisions_pub_ = nh_.advertise<std_msgs::UInt32>("mbot_sim/collisions", 10, true);
  world_pub_ = nh_.advertise<nav_msgs::OccupancyGrid>("mbot_sim/world", 1, true);
  teleport_srv_ = pnh_.advertiseService("teleport", &SimNode::onTeleport, this);
  usb_srv_ = pnh_.advertiseService("set_usb_connected", &SimNode::onSetUsb, this);

  const mbot::common::OccupancyMap& map = sim_->world().map();
  nav_msgs::OccupancyGrid grid;
  grid.header.frame_id = options_.map_frame;
  grid.info.resolution = static_cast<float>(map.resolution_m);
  grid.info.width = static_cast<uint32_t>(map.width);
  grid.info.height = static_cast<uint32_t>(map.height);
  grid.info.origin.position.x = map.origin_x_m;
  grid.info.origin.position.y = map.origin_y_m;
  grid.info.origin.orientation = yawToQuaternion(map.origin_yaw_rad);
  grid.data.assign(map.cells.begin(), map.cells.end());
  world_pub_.publish(grid);
  std_msgs::UInt32 zero;
  collisions_pub_.publish(zero);
}

void SimNode::run() {
  using Clock = std::chrono::steady_clock;
  const double dt = sim_->physicsStep();
  auto wall0 = Clock::now();
  double sim0 = sim_->time();
  publishClock();
  while (ros::ok()) {
    const double wall_elapsed = std::chrono::duration<double>(Clock::now() - wall0).count();
    const double target = sim0 + options_.rtf * wall_elapsed;
    // Run what is due, in batches so callbacks and publishing stay responsive.
    for (int i = 0; i < 200 && sim_->time() + 0.5 * dt < target; ++i) stepOnce();
    if (target - sim_->time() > 0.25) {
      // This machine cannot keep the requested real-time factor: slip instead of bursting.
      ROS_WARN_THROTTLE(10.0, "mbot_sim: cannot keep rtf %.2f; running as fast as possible",
                        options_.rtf);
      wall0 = Clock::now();
      sim0 = sim_->time();
    }
    ros::spinOnce();
    if (sim_->time() + 0.5 * dt >= target) {
      std::this_thread::sleep_for(std::chrono::duration<double>(std::max(dt / options_.rtf, 1e-4)));
    }
  }
  link_.unplug();
}

void SimNode::stepOnce() {
  sim_->step();
  const uint64_t n = sim_->steps();
  if (n % firmware_period_steps_ == 0) {
    firmwareStep();
    publishScans();
  }
  if (n % clock_period_steps_ == 0) publishClock();
  if (n % truth_period_steps_ == 0) publishGroundTruth();
  if (sim_->collisions() != last_collisions_) {
    last_collisions_ = sim_->collisions();
    std_msgs::UInt32 msg;
    msg.data = last_collisions_;
    collisions_pub_.publish(msg);
    ROS_WARN_THROTTLE(1.0, "mbot_sim: collision %u at (%.2f, %.2f)", last_collisions_,
                      sim_->truePose().x, sim_->truePose().y);
  }
}

void SimNode::firmwareStep() {
  const bool was_connected = link_.hostConnected();
  link_.step(sim_.get());
  if (link_.hostConnected() != was_connected && link_.plugged()) {
    ROS_INFO("mbot_sim: %s", link_.hostConnected()
                                 ? "a host opened the data port"
                                 : "no process holds the data port any more: motors stopped");
  }
}

void SimNode::publishScans() {
  for (const mbot::sim::Scan& s : sim_->takeScans()) {
    sensor_msgs::LaserScan msg;
    msg.header.stamp = ros::Time(s.stamp_s);
    msg.header.frame_id = options_.laser_frame;
    msg.angle_min = static_cast<float>(s.angle_min);
    msg.angle_increment = static_cast<float>(s.angle_increment);
    msg.angle_max = static_cast<float>(s.angle_min + s.angle_increment * (s.ranges.size() - 1));
    msg.time_increment = static_cast<float>(s.time_increment);
    msg.scan_time = static_cast<float>(s.scan_time);
    msg.range_min = static_cast<float>(s.range_min);
    msg.range_max = static_cast<float>(s.range_max);
    msg.ranges = s.ranges;
    scan_pub_.publish(msg);
  }
}

void SimNode::publishGroundTruth() {
  nav_msgs::Odometry msg;
  msg.header.stamp = ros::Time(sim_->time());
  msg.header.frame_id = options_.map_frame;
  msg.child_frame_id = "base_link";
  const mbot::geometry::Pose2D p = sim_->truePose();
  msg.pose.pose.position.x = p.x;
  msg.pose.pose.position.y = p.y;
  msg.pose.pose.orientation = yawToQuaternion(p.theta);
  const mbot::sim::Twist2D t = sim_->trueTwist();
  msg.twist.twist.linear.x = t.vx_mps;
  msg.twist.twist.angular.z = t.wz_radps;
  truth_pub_.publish(msg);
}

void SimNode::publishClock() {
  rosgraph_msgs::Clock msg;
  msg.clock = ros::Time(sim_->time());
  clock_pub_.publish(msg);
}

bool SimNode::onTeleport(mbot_msgs::Teleport::Request& req, mbot_msgs::Teleport::Response& res) {
  const mbot::geometry::Pose2D pose{req.pose.x, req.pose.y, req.pose.theta};
  res.success = std::isfinite(pose.x) && std::isfinite(pose.y) && std::isfinite(pose.theta) &&
                sim_->teleport(pose);
  res.message = res.success ? "teleported" : "refused: pose is off the map or inside a wall";
  ROS_INFO("mbot_sim: teleport to (%.2f, %.2f, %.2f): %s", pose.x, pose.y, pose.theta,
           res.message.c_str());
  return true;
}

bool SimNode::onSetUsb(std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res) {
  if (req.data == link_.plugged()) {
    res.success = true;
    res.message = req.data ? "already connected" : "already disconnected";
    return true;
  }
  if (req.data) {
    std::string error;
    res.success = link_.plug(&error);
    res.message = res.success ? "USB connected at " + options_.port : error;
  } else {
    link_.unplug();  // the firmware sees no host at its next step, as a Pico on a pulled cable
    res.success = true;
    res.message = "USB disconnected";
  }
  ROS_INFO("mbot_sim: %s", res.message.c_str());
  return true;
}

}  // namespace mbot_sim
