#include "mbot_navigation/controller_node.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "mbot_navigation/ros_conversions.h"
#include "mbot_navigation/safety.h"
#include "mbot_ros_common/param_reader.h"

namespace mbot_navigation {

namespace nav = mbot::navigation;

bool loadControllerOptions(const ros::NodeHandle& pnh, ControllerNodeOptions* o,
                           std::string* error) {
  mbot_ros_common::ParamReader p(pnh);
  nav::MotionControllerOptions& c = o->controller;
  p.readNonEmpty("global_frame", &o->global_frame);
  p.readNonEmpty("robot_frame", &o->robot_frame);
  p.readInRange("control_rate_hz", &o->control_rate_hz, 1.0, 200.0);
  p.readInRange("pose_timeout_s", &o->pose_timeout_s, 0.01, 10.0);
  p.readInRange("stop_hold_s", &o->stop_hold_s, 0.0, 10.0);
  p.read("use_goal_heading", &o->use_goal_heading);
  std::string mode = nav::toString(c.mode);
  p.readNonEmpty("controller", &mode);
  if (!nav::parseControllerMode(mode, &c.mode)) {
    p.fail("parameter '" + pnh.resolveName("controller") + "' = '" + mode +
           "' is not a controller: polar (the seed's law) or pursuit");
  }
  // Gains: any finite value is read; Eq. 5 decides below.
  p.readInRange("k_rho", &c.gains.k_rho, -1e6, 1e6);
  p.readInRange("k_alpha", &c.gains.k_alpha, -1e6, 1e6);
  p.readInRange("k_beta", &c.gains.k_beta, -1e6, 1e6);
  p.readInRange("max_linear_speed_m_s", &c.max_linear_speed_m_s, 0.01, 2.0);
  p.readInRange("max_angular_speed_rad_s", &c.max_angular_speed_rad_s, 0.01, 10.0);
  p.readInRange("max_linear_accel_m_s2", &c.max_linear_accel_m_s2, 0.01, 10.0);
  p.readInRange("max_angular_accel_rad_s2", &c.max_angular_accel_rad_s2, 0.01, 50.0);
  p.readInRange("max_gain_dt", &c.max_gain_dt, 0.01, 1.0);
  p.readInRange("waypoint_tolerance_m", &c.waypoint_tolerance_m, 0.001, 2.0);
  p.readInRange("goal_position_tolerance_m", &c.goal_position_tolerance_m, 0.001, 1.0);
  p.readInRange("goal_heading_tolerance_rad", &c.goal_heading_tolerance_rad, 0.001, 3.2);
  p.readInRange("turn_in_place_enter_rad", &c.turn_in_place_enter_rad, 0.0, 3.2);
  p.readInRange("turn_in_place_exit_rad", &c.turn_in_place_exit_rad, 0.0, 3.2);
  p.readInRange("lookahead_m", &c.lookahead_m, 0.01, 5.0);
  p.readInRange("lateral_integral_gain", &c.lateral_integral_gain, 0.0, 1e6);
  p.readInRange("max_integral_curvature", &c.max_integral_curvature, 0.0, 10.0);
  p.readInRange("corner_tolerance_m", &c.corner_tolerance_m, 0.001, 0.5);
  p.readInRange("align_tolerance_rad", &c.align_tolerance_rad, 0.001, 3.2);
  p.readInRange("corner_stop_rad", &c.corner_stop_rad, 0.001, 3.2);
  readLocalizationHealthOptions(pnh, &p, &o->localization);
  readTfMaxFuture(&p, &o->tf_max_future_s);
  const std::string stability = nav::checkStrongStability(c.gains);
  if (!stability.empty()) {
    p.fail("unstable gains " + pnh.resolveName("k_rho") + "/k_alpha/k_beta: " + stability);
  }
  const std::string invalid = c.validate(pnh.getNamespace() + "/");
  if (!invalid.empty()) p.fail(invalid);
  if (!p.finish()) {
    *error = p.error();
    return false;
  }
  return true;
}

ControllerNode::ControllerNode(ros::NodeHandle nh, ros::NodeHandle pnh,
                               const ControllerNodeOptions& options)
    : nh_(nh),
      pnh_(pnh),
      options_(options),
      tf_listener_(tf_, options.tf_max_future_s, "motion_controller"),
      controller_(options.controller),
      health_(options.localization) {
  const nav::MotionControllerOptions& c = options_.controller;
  if (c.mode == nav::ControllerMode::kPursuit) {
    ROS_INFO(
        "motion_controller: controller pursuit, lookahead %.2f m, up to %.2f m/s (polar gains "
        "%.1f / %.1f / %.1f for the goal's last part)",
        c.lookahead_m, c.max_linear_speed_m_s, c.gains.k_rho, c.gains.k_alpha, c.gains.k_beta);
  } else {
    ROS_INFO(
        "motion_controller: controller polar (the seed's), gains k_rho %.1f, k_alpha %.1f, "
        "k_beta %.1f, up to %.2f m/s",
        c.gains.k_rho, c.gains.k_alpha, c.gains.k_beta, c.max_linear_speed_m_s);
  }
  cmd_pub_ = nh_.advertise<geometry_msgs::Twist>("cmd_vel", 5);
  status_pub_ = pnh_.advertise<mbot_msgs::NavStatus>("status", 5, true);
  setState("idle", "waiting for a plan on /plan", 0.0, true);
  plan_sub_ = nh_.subscribe("plan", 2, &ControllerNode::onPlan, this);
  slam_pose_sub_ = nh_.subscribe("slam/pose", 5, &ControllerNode::onSlamPose, this);
  map_sub_ = nh_.subscribe("map", 1, &ControllerNode::onMap, this);
  timer_ = nh_.createTimer(ros::Duration(1.0 / options_.control_rate_hz), &ControllerNode::onTimer,
                           this);
}

void ControllerNode::setState(const std::string& state, const std::string& message,
                              double distance_m, bool force) {
  const ros::Time now = ros::Time::now();
  // On every change, and once a second while driving (distance left).
  if (!force && state == state_ && (now - last_status_).toSec() < 1.0) return;
  state_ = state;
  last_status_ = now;
  mbot_msgs::NavStatus s = makeStatus(now, state, message);
  s.goal = goal_;
  s.distance_m = distance_m;
  status_pub_.publish(s);
}

void ControllerNode::publishZero(const ros::Time& now) {
  if (moving_) {
    moving_ = false;
    holding_stop_ = true;
    stopped_at_ = now;
  }
  if (holding_stop_) {
    cmd_pub_.publish(geometry_msgs::Twist());
    if ((now - stopped_at_).toSec() >= options_.stop_hold_s) holding_stop_ = false;
  }
}

void ControllerNode::onSlamPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg) {
  health_.setCovariance(msg->pose.covariance.data(), msg->pose.covariance.size());
}

void ControllerNode::onMap(const nav_msgs::OccupancyGrid::ConstPtr& msg) {
  mbot::common::OccupancyMap map;
  std::string error;
  if (!toOccupancyMap(*msg, &map, &error)) {
    ROS_ERROR_THROTTLE(5.0, "motion_controller: map ignored for the bounds check: %s",
                       error.c_str());
    return;
  }
  health_.setMap(map);
}

void ControllerNode::onPlan(const nav_msgs::Path::ConstPtr& msg) {
  if (msg->poses.empty()) {
    controller_.clear();
    goal_ = geometry_msgs::PoseStamped();
    setState("cancelled", "empty plan: stopping", 0.0, true);
    publishZero(ros::Time::now());
    return;
  }
  if (!msg->header.frame_id.empty() && msg->header.frame_id != options_.global_frame) {
    ROS_ERROR("motion_controller: plan refused: frame '%s' is not global_frame '%s'",
              msg->header.frame_id.c_str(), options_.global_frame.c_str());
    controller_.clear();
    setState("idle", "plan refused: wrong frame '" + msg->header.frame_id + "'", 0.0, true);
    return;
  }
  nav::Path path;
  for (const auto& p : msg->poses) path.waypoints.push_back({p.pose.position.x, p.pose.position.y});
  const auto& q = msg->poses.back().pose.orientation;
  if (options_.use_goal_heading && isUnitQuaternion(q)) path.final_heading_rad = yawOf(q);
  if (!controller_.setPath(path)) {
    ROS_ERROR("motion_controller: plan refused: non-finite waypoint");
    controller_.clear();
    setState("idle", "plan refused: non-finite waypoint", 0.0, true);
    return;
  }
  goal_ = msg->poses.back();
  goal_.header = msg->header;
  const std::string plan = "new plan with " + std::to_string(msg->poses.size()) + " waypoints";
  if (!health_.healthy()) {
    setState("localization_lost", plan + " kept, not driven yet: " + health_.reason(), 0.0, true);
    return;
  }
  setState("driving", plan, 0.0, true);
}

void ControllerNode::onTimer(const ros::TimerEvent&) {
  const ros::Time now = ros::Time::now();
  mbot::geometry::Pose2D pose;
  ros::Time stamp;
  std::string error;
  bool fresh = lookupPose(tf_, options_.global_frame, options_.robot_frame, &pose, &stamp, &error);
  // The health follows every pose, also without a path (the jump check needs the previous one).
  nav::HealthVerdict health;
  if (fresh) {
    health = health_.updatePose(pose, stamp.toSec());
    if (health.became_lost) {
      ROS_WARN("motion_controller: localization lost%s: %s",
               controller_.hasPath() ? ", stopping" : "", health.reason.c_str());
    } else if (health.recovered) {
      ROS_INFO("motion_controller: localization healthy again%s",
               controller_.hasPath() ? ": following the plan" : "");
    }
    ROS_DEBUG_THROTTLE(10.0,
                       "motion_controller: largest pose change beyond max speed so far %.4f m, "
                       "%.4f rad",
                       health_.maxJumpExcessM(), health_.maxJumpExcessRad());
  }
  if (!controller_.hasPath()) {
    publishZero(now);
    last_update_ = ros::Time();
    return;
  }
  if (fresh && (now - stamp).toSec() > options_.pose_timeout_s) {
    fresh = false;
    std::ostringstream m;
    m << "pose is " << (now - stamp).toSec() << " s old (pose_timeout_s " << options_.pose_timeout_s
      << ")";
    error = m.str();
  }
  if (!fresh) {
    ROS_WARN_THROTTLE(2.0, "motion_controller: stopped: %s", error.c_str());
    controller_.resetCommand();  // held still: drive on from standstill, path kept
    setState("stale_pose", error, 0.0);
    publishZero(now);
    last_update_ = ros::Time();
    return;
  }
  if (!health.healthy) {
    controller_.resetCommand();  // held still: drive on from standstill, path kept
    setState("localization_lost", health.reason, 0.0, health.became_lost);
    publishZero(now);
    last_update_ = ros::Time();
    return;
  }
  const double dt =
      last_update_.isZero() ? 1.0 / options_.control_rate_hz : (now - last_update_).toSec();
  last_update_ = now;
  if (dt <= 0.0) return;  // sim time jumped back (bag loop): wait for the next tick
  const nav::ControlCommand cmd = controller_.update(pose, std::min(dt, 0.5));
  switch (cmd.status) {
    case nav::ControllerStatus::kGoalReached:
      setState("goal_reached", "goal reached", 0.0);
      controller_.clear();
      publishZero(now);
      return;
    case nav::ControllerStatus::kInvalidInput:
      setState("idle", "invalid controller input", 0.0);
      publishZero(now);
      return;
    default:
      break;
  }
  setState(nav::toString(cmd.status), "following the plan", cmd.distance_to_goal_m);
  geometry_msgs::Twist twist;
  twist.linear.x = cmd.v_m_s;
  twist.angular.z = cmd.w_rad_s;
  cmd_pub_.publish(twist);
  moving_ = true;
  holding_stop_ = false;
}

}  // namespace mbot_navigation
