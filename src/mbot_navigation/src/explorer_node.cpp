#include "mbot_navigation/explorer_node.h"

#include <geometry_msgs/PoseStamped.h>
#include <mbot_msgs/PlanPath.h>

#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

#include "mbot_core/planning/astar_planner.h"
#include "mbot_navigation/ros_conversions.h"
#include "mbot_navigation/safety.h"
#include "mbot_ros_common/param_reader.h"

namespace mbot_navigation {

namespace nav = mbot::navigation;

bool loadExplorerOptions(const ros::NodeHandle& pnh, ExplorerNodeOptions* o, std::string* error) {
  mbot_ros_common::ParamReader p(pnh);
  nav::ExplorerOptions& e = o->explorer;
  p.readNonEmpty("global_frame", &o->global_frame);
  p.readNonEmpty("robot_frame", &o->robot_frame);
  p.readNonEmpty("planner_ns", &o->planner_ns);
  p.readNonEmpty("controller_ns", &o->controller_ns);
  p.readInRange("update_rate_hz", &o->update_rate_hz, 0.1, 50.0);
  p.readInRange("min_clearance_m", &o->min_clearance_m, 0.0, 2.0);
  p.readInRange("occupied_threshold", &o->occupied_threshold, 1, 100);
  p.readInRange("max_free_value", &e.frontier.max_free_value, 0, 99);
  p.readInRange("min_frontier_length_m", &e.frontier.min_frontier_length_m, 0.0, 100.0);
  p.readInRange("start_search_radius_m", &e.frontier.start_search_radius_m, 0.0, 10.0);
  p.readInRange("target_radius_m", &e.frontier.target_radius_m, 0.001, 10.0);
  p.readInRange("wall_gap_cells", &e.frontier.wall_gap_cells, 0, 100);
  p.readInRange("blacklist_radius_m", &e.blacklist_radius_m, 0.0, 10.0);
  p.readInRange("max_plan_attempts", &e.max_plan_attempts, 1, 1000);
  p.readInRange("goal_timeout_s", &e.goal_timeout_s, 0.1, 3600.0);
  p.readInRange("goal_timeout_per_m_s", &e.goal_timeout_per_m_s, 0.0, 1000.0);
  p.read("return_home", &e.return_home);
  p.readInRange("home_tolerance_m", &e.home_tolerance_m, 0.0, 10.0);
  p.read("resume_on_new_frontier", &e.resume_on_new_frontier);
  p.readInRange("goal_reached_radius_m", &e.goal_reached_radius_m, 0.0, 10.0);
  p.readInRange("goal_tolerance_m", &e.goal_tolerance_m, 0.0, 1.0);
  p.readInRange("progress_timeout_s", &e.progress_timeout_s, 0.0, 3600.0);
  p.read("middle_first", &e.middle_first);
  p.readInRange("goal_frontier_seen_fraction", &e.goal_frontier_seen_fraction, 0.0, 1.0);
  p.readInRange("finish_confirm_s", &e.finish_confirm_s, 0.0, 60.0);
  p.readInRange("plan_candidates", &e.plan_candidates, 1, 100);
  p.readInRange("turn_cost_m_per_rad", &e.turn_cost_m_per_rad, 0.0, 100.0);
  p.readInRange("tour_later_weight", &e.tour_later_weight, 0.0, 1.0);
  std::string order = nav::toString(e.order);
  p.readNonEmpty("frontier_order", &order);
  if (!nav::parseFrontierOrder(order, &e.order)) {
    p.fail("parameter '" + pnh.resolveName("frontier_order") + "' = '" + order +
           "' is not a frontier order: nearest_centroid, shortest_path or tour");
  }
  readTfMaxFuture(&p, &o->tf_max_future_s);
  const std::string invalid = e.validate(pnh.getNamespace() + "/");
  if (!invalid.empty()) p.fail(invalid);
  if (!p.finish()) {
    *error = p.error();
    return false;
  }
  return true;
}

namespace {
mbot::planning::ObstacleDistanceOptions distanceOptions(const ExplorerNodeOptions& o) {
  mbot::planning::ObstacleDistanceOptions d;
  d.occupied_threshold = o.occupied_threshold;
  d.unknown_is_obstacle = true;
  d.max_distance_m = std::max(0.5, 2.0 * o.min_clearance_m);
  return d;
}
}  // namespace

ExplorerNode::ExplorerNode(ros::NodeHandle nh, ros::NodeHandle pnh,
                           const ExplorerNodeOptions& options)
    : nh_(nh),
      pnh_(pnh),
      options_(options),
      tf_listener_(tf_, options.tf_max_future_s, "frontier_explorer"),
      explorer_(options.explorer),
      grid_(distanceOptions(options)) {
  markers_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("explore/frontiers", 1, true);
  status_pub_ = pnh_.advertise<mbot_msgs::NavStatus>("status", 5, true);
  make_plan_ = nh_.serviceClient<mbot_msgs::PlanPath>(options_.planner_ns + "/make_plan");
  cancel_ = nh_.serviceClient<std_srvs::Trigger>(options_.planner_ns + "/cancel");
  map_sub_ = nh_.subscribe("map", 1, &ExplorerNode::onMap, this);
  planner_status_sub_ =
      nh_.subscribe(options_.planner_ns + "/status", 10, &ExplorerNode::onPlannerStatus, this);
  controller_status_sub_ = nh_.subscribe(options_.controller_ns + "/status", 10,
                                         &ExplorerNode::onControllerStatus, this);
  restart_srv_ = pnh_.advertiseService("restart", &ExplorerNode::onRestart, this);
  timer_ =
      nh_.createTimer(ros::Duration(1.0 / options_.update_rate_hz), &ExplorerNode::onTimer, this);
  nav::ExplorerStep first;
  first.message =
      "waiting for /map and tf " + options_.global_frame + " -> " + options_.robot_frame;
  publishStatus(first);
}

void ExplorerNode::onMap(const nav_msgs::OccupancyGrid::ConstPtr& msg) {
  mbot::common::OccupancyMap map;
  std::string error;
  if (!toOccupancyMap(*msg, &map, &error)) {
    ROS_ERROR_THROTTLE(5.0, "frontier_explorer: map ignored: %s", error.c_str());
    return;
  }
  if (!msg->header.frame_id.empty() && msg->header.frame_id != options_.global_frame) {
    ROS_ERROR_THROTTLE(5.0,
                       "frontier_explorer: map ignored: its frame '%s' is not global_frame '%s'",
                       msg->header.frame_id.c_str(), options_.global_frame.c_str());
    return;
  }
  try {
    grid_.setMap(map);
  } catch (const std::invalid_argument& e) {
    ROS_ERROR_THROTTLE(5.0, "frontier_explorer: map ignored: %s", e.what());
    return;
  }
  map_ = std::move(map);
  have_map_ = true;
}

bool ExplorerNode::isOurGoal(const mbot_msgs::NavStatus& s) const {
  if (!goal_sent_ || s.header.stamp < goal_sent_at_) return false;
  return std::hypot(s.goal.pose.position.x - goal_x_, s.goal.pose.position.y - goal_y_) < 0.01;
}

void ExplorerNode::onPlannerStatus(const mbot_msgs::NavStatus::ConstPtr& msg) {
  // localization_lost: the planner holds the goal and replans it once healthy again.
  static const std::set<std::string> kOk = {"idle", "ok", "replanned", "cancelled",
                                            "localization_lost"};
  if (!isOurGoal(*msg)) return;
  planner_said_ = msg->state + ": " + msg->message;
  if (kOk.count(msg->state) == 0) {
    // The planner dropped the active goal (the map blocked it and no new path exists).
    feedback_ = nav::GoalFeedback::kFailed;
    ROS_WARN("frontier_explorer: planner dropped the goal (%.2f, %.2f): %s: %s", goal_x_, goal_y_,
             msg->state.c_str(), msg->message.c_str());
  }
}

void ExplorerNode::onControllerStatus(const mbot_msgs::NavStatus::ConstPtr& msg) {
  if (!isOurGoal(*msg)) return;
  controller_said_ = msg->state + ": " + msg->message;
  if (feedback_ != nav::GoalFeedback::kActive) return;
  // A frontier goal takes any heading, but the planner's /plan still ends in the last segment's
  // direction (rviz needs a unit quaternion there), so the controller would turn to it on the
  // spot once there: the position is what was asked for, and the lidar sees all round anyway.
  const bool reached = msg->state == "goal_reached" ||
                       (!goal_has_heading_ && msg->state == "turning_to_final_heading");
  if (!reached) return;
  feedback_ = nav::GoalFeedback::kReached;
  // The next goal now, not at the next timer tick: the robot would stand waiting for it.
  update();
}

bool ExplorerNode::onRestart(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  explorer_.reset();
  goal_sent_ = false;
  feedback_ = nav::GoalFeedback::kNone;
  res.success = true;
  res.message = "exploration restarted (blacklist cleared)";
  ROS_INFO("frontier_explorer: %s", res.message.c_str());
  return true;
}

void ExplorerNode::onTimer(const ros::TimerEvent&) { update(); }

void ExplorerNode::update() {
  if (!have_map_) {
    ROS_INFO_THROTTLE(10.0, "frontier_explorer: waiting for /map");
    return;
  }
  mbot::geometry::Pose2D pose;
  ros::Time stamp;
  std::string error;
  if (!lookupPose(tf_, options_.global_frame, options_.robot_frame, &pose, &stamp, &error)) {
    ROS_WARN_THROTTLE(5.0, "frontier_explorer: %s", error.c_str());
    return;
  }
  const ros::Time now = ros::Time::now();
  const double clearance = options_.min_clearance_m;
  const mbot::planning::ObstacleDistanceGrid& grid = grid_;
  const nav::NavigablePredicate navigable = [&grid, clearance](int col, int row) {
    return mbot::planning::isPassable(grid, col, row, clearance);
  };
  const nav::PlanFunction plan = [this](double x, double y) {
    nav::PlanCheck check;
    mbot_msgs::PlanPath srv;
    srv.request.goal.header.frame_id = options_.global_frame;
    srv.request.goal.header.stamp = ros::Time::now();
    srv.request.goal.pose.position.x = x;
    srv.request.goal.pose.position.y = y;
    srv.request.goal.pose.orientation.w = 0.0;  // any heading
    srv.request.execute = false;
    if (!make_plan_.call(srv)) {
      check.transient = true;
      check.message = "planner service " + make_plan_.getService() + " unavailable";
      return check;
    }
    check.ok = srv.response.success;
    check.length_m = srv.response.length_m;
    check.message = srv.response.status + ": " + srv.response.message;
    const std::string& s = srv.response.status;
    check.transient = s == "no_map" || s == "no_pose" || s == "start_in_obstacle" ||
                      s == "start_off_map" || s == "timed_out" || s == "localization_lost";
    return check;
  };
  const nav::GoalFeedback feedback = feedback_;
  const nav::ExplorerStep step =
      explorer_.update(map_, pose, feedback, now.toSec(), plan, navigable);
  if (step.no_progress) {
    ROS_WARN(
        "frontier_explorer: goal (%.2f, %.2f) made no progress; the planner's last word on "
        "it: '%s', the controller's: '%s'",
        goal_x_, goal_y_, planner_said_.empty() ? "none" : planner_said_.c_str(),
        controller_said_.empty() ? "none" : controller_said_.c_str());
  }
  carryOut(step);
  publishMarkers(step.frontiers, step);
  publishStatus(step);
}

void ExplorerNode::carryOut(const nav::ExplorerStep& step) {
  if (step.stop) {
    std_srvs::Trigger t;
    if (!cancel_.call(t)) {
      ROS_WARN("frontier_explorer: %s unavailable: could not cancel", cancel_.getService().c_str());
    }
    goal_sent_ = false;
    feedback_ = nav::GoalFeedback::kNone;
  }
  if (!step.new_goal) return;
  mbot_msgs::PlanPath srv;
  srv.request.goal.header.frame_id = options_.global_frame;
  srv.request.goal.header.stamp = ros::Time::now();
  srv.request.goal.pose.position.x = step.goal_x_m;
  srv.request.goal.pose.position.y = step.goal_y_m;
  goal_has_heading_ = step.goal_yaw_rad.has_value();
  if (step.goal_yaw_rad) {
    srv.request.goal.pose.orientation = quaternionFromYaw(*step.goal_yaw_rad);
  } else {
    srv.request.goal.pose.orientation.w = 0.0;  // any heading
  }
  srv.request.execute = true;
  goal_sent_ = true;
  goal_x_ = step.goal_x_m;
  goal_y_ = step.goal_y_m;
  goal_sent_at_ = ros::Time::now();
  feedback_ = nav::GoalFeedback::kActive;
  planner_said_.clear();
  controller_said_.clear();
  if (!make_plan_.call(srv) || !srv.response.success) {
    feedback_ = nav::GoalFeedback::kFailed;
    ROS_WARN("frontier_explorer: goal (%.2f, %.2f) not accepted: %s", step.goal_x_m, step.goal_y_m,
             srv.response.message.c_str());
    return;
  }
  ROS_INFO("frontier_explorer: %s: goal (%.2f, %.2f), path %.2f m (%s)", nav::toString(step.state),
           step.goal_x_m, step.goal_y_m, srv.response.length_m, step.message.c_str());
}

void ExplorerNode::publishMarkers(const nav::FrontierResult& frontiers,
                                  const nav::ExplorerStep& step) {
  visualization_msgs::MarkerArray out;
  visualization_msgs::Marker clear;
  clear.action = visualization_msgs::Marker::DELETEALL;
  out.markers.push_back(clear);
  const ros::Time now = ros::Time::now();
  int id = 0;
  for (const nav::Frontier& f : frontiers.frontiers) {
    visualization_msgs::Marker cells;
    cells.header.frame_id = options_.global_frame;
    cells.header.stamp = now;
    cells.ns = "frontier_cells";
    cells.id = id;
    cells.type = visualization_msgs::Marker::CUBE_LIST;
    cells.action = visualization_msgs::Marker::ADD;
    cells.pose.orientation.w = 1.0;
    cells.scale.x = cells.scale.y = map_.resolution_m;
    cells.scale.z = 0.01;
    cells.color.r = 0.1f;
    cells.color.g = 0.5f;
    cells.color.b = 1.0f;
    cells.color.a = 0.9f;
    for (const nav::GridCell& c : f.cells) {
      const nav::WorldPoint w = nav::cellCenter(map_, c);
      geometry_msgs::Point p;
      p.x = w.x;
      p.y = w.y;
      cells.points.push_back(p);
    }
    out.markers.push_back(cells);
    visualization_msgs::Marker centroid = cells;
    centroid.ns = "frontier_centroids";
    centroid.type = visualization_msgs::Marker::SPHERE;
    centroid.points.clear();
    centroid.pose.position.x = f.centroid.x;
    centroid.pose.position.y = f.centroid.y;
    centroid.scale.x = centroid.scale.y = centroid.scale.z = 0.08;
    centroid.color.r = 1.0f;
    centroid.color.g = 0.9f;
    centroid.color.b = 0.0f;
    out.markers.push_back(centroid);
    ++id;
  }
  if (step.has_goal) {
    visualization_msgs::Marker goal;
    goal.header.frame_id = options_.global_frame;
    goal.header.stamp = now;
    goal.ns = "explore_goal";
    goal.id = 0;
    goal.type = visualization_msgs::Marker::CYLINDER;
    goal.action = visualization_msgs::Marker::ADD;
    goal.pose.position.x = step.goal_x_m;
    goal.pose.position.y = step.goal_y_m;
    goal.pose.orientation.w = 1.0;
    goal.scale.x = goal.scale.y = 0.12;
    goal.scale.z = 0.02;
    goal.color.r = 1.0f;
    goal.color.g = 0.2f;
    goal.color.b = 0.2f;
    goal.color.a = 0.9f;
    out.markers.push_back(goal);
  }
  markers_pub_.publish(out);
}

void ExplorerNode::publishStatus(const nav::ExplorerStep& step) {
  const std::string state = nav::toString(step.state);
  const ros::Time now = ros::Time::now();
  const bool changed = state != last_state_;
  if (!changed && (step.message.empty() || step.message == last_message_) &&
      (now - last_status_).toSec() < 5.0) {
    return;
  }
  if (changed) {
    ROS_INFO("frontier_explorer: %s%s%s", state.c_str(), step.message.empty() ? "" : ": ",
             step.message.c_str());
  }
  last_state_ = state;
  if (!step.message.empty()) last_message_ = step.message;
  last_status_ = now;
  mbot_msgs::NavStatus s =
      makeStatus(now, state, step.message.empty() ? last_message_ : step.message);
  if (step.has_goal) {
    s.goal.header.frame_id = options_.global_frame;
    s.goal.pose.position.x = step.goal_x_m;
    s.goal.pose.position.y = step.goal_y_m;
    s.goal.pose.orientation.w = 1.0;
  }
  s.distance_m = step.goal_plan_length_m;
  status_pub_.publish(s);
}

}  // namespace mbot_navigation
