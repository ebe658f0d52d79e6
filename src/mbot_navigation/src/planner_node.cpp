#include "mbot_navigation/planner_node.h"

#include <tf2/exceptions.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>

#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "mbot_core/planning/nearest_passable.h"
#include "mbot_navigation/ros_conversions.h"
#include "mbot_navigation/safety.h"
#include "mbot_ros_common/param_reader.h"

namespace mbot_navigation {

namespace planning = mbot::planning;

bool loadPlannerOptions(const ros::NodeHandle& pnh, PlannerNodeOptions* o, std::string* error) {
  mbot_ros_common::ParamReader p(pnh);
  p.readNonEmpty("global_frame", &o->global_frame);
  p.readNonEmpty("robot_frame", &o->robot_frame);
  p.readInRange("min_clearance_m", &o->astar.min_clearance_m, 0.0, 2.0);
  p.readInRange("cost_band_m", &o->astar.cost_band_m, 0.0, 5.0);
  p.readInRange("cost_weight", &o->astar.cost_weight, 0.0, 1000.0);
  p.readInRange("cost_exponent", &o->astar.cost_exponent, 0.01, 10.0);
  p.readInRange("max_expansions", &o->astar.max_expansions, 0, 1e9);
  p.readInRange("occupied_threshold", &o->distance.occupied_threshold, 1, 100);
  p.read("unknown_is_obstacle", &o->distance.unknown_is_obstacle);
  p.readInRange("max_distance_m", &o->distance.max_distance_m, 0.01, 100.0);
  p.readInRange("max_segment_length_m", &o->simplifier.max_segment_length_m, 0.0, 100.0);
  p.readInRange("start_escape_radius_m", &o->start_escape_radius_m, 0.0, 2.0);
  p.readInRange("health_rate_hz", &o->health_rate_hz, 1.0, 100.0);
  readLocalizationHealthOptions(pnh, &p, &o->localization);
  readTfMaxFuture(&p, &o->tf_max_future_s);
  o->simplifier.min_clearance_m = o->astar.min_clearance_m + 0.07;
  p.readInRange("simplify_clearance_m", &o->simplifier.min_clearance_m, 0.0, 2.0);
  if (o->simplifier.min_clearance_m < o->astar.min_clearance_m) {
    p.fail("parameter '" + pnh.resolveName("simplify_clearance_m") +
           "' must be >= min_clearance_m");
  }
  if (o->distance.max_distance_m < o->astar.min_clearance_m + o->astar.cost_band_m) {
    p.fail("parameter '" + pnh.resolveName("max_distance_m") +
           "' must be >= min_clearance_m + cost_band_m (distances are capped there)");
  }
  for (const std::string& e :
       {o->astar.validate(pnh.getNamespace() + "/"), o->distance.validate(pnh.getNamespace() + "/"),
        o->simplifier.validate(pnh.getNamespace() + "/")}) {
    if (!e.empty()) p.fail(e);
  }
  if (!p.finish()) {
    *error = p.error();
    return false;
  }
  return true;
}

PlannerNode::PlannerNode(ros::NodeHandle nh, ros::NodeHandle pnh, const PlannerNodeOptions& options)
    : nh_(nh),
      pnh_(pnh),
      options_(options),
      tf_listener_(tf_, options.tf_max_future_s, "astar_planner"),
      grid_(options.distance),
      planner_(options.astar),
      health_(options.localization) {
  plan_pub_ = nh_.advertise<nav_msgs::Path>("plan", 1, true);
  status_pub_ = pnh_.advertise<mbot_msgs::NavStatus>("status", 5, true);
  publishStatus("idle", "waiting for a goal", 0.0, nullptr);
  // A (re)started planner knows no goal: withdraw whatever plan a previous instance left with
  // the controller (latched), so a respawn after a crash stops the robot instead of letting it
  // follow a plan nobody replans any more.
  publishStop();
  map_sub_ = nh_.subscribe("map", 1, &PlannerNode::onMap, this);
  goal_sub_ = nh_.subscribe("move_base_simple/goal", 5, &PlannerNode::onGoal, this);
  make_plan_srv_ = pnh_.advertiseService("make_plan", &PlannerNode::onMakePlan, this);
  cancel_srv_ = pnh_.advertiseService("cancel", &PlannerNode::onCancel, this);
  slam_pose_sub_ = nh_.subscribe("slam/pose", 5, &PlannerNode::onSlamPose, this);
  health_timer_ = nh_.createTimer(ros::Duration(1.0 / options_.health_rate_hz),
                                  &PlannerNode::onHealthTimer, this);
}

void PlannerNode::onSlamPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg) {
  health_.setCovariance(msg->pose.covariance.data(), msg->pose.covariance.size());
}

void PlannerNode::onHealthTimer(const ros::TimerEvent&) {
  mbot::geometry::Pose2D pose;
  ros::Time stamp;
  std::string error;
  if (!lookupPose(tf_, options_.global_frame, options_.robot_frame, &pose, &stamp, &error)) return;
  const mbot::navigation::HealthVerdict v = health_.updatePose(pose, stamp.toSec());
  ROS_DEBUG_THROTTLE(10.0,
                     "astar_planner: largest pose change beyond max speed so far %.4f m, %.4f rad",
                     health_.maxJumpExcessM(), health_.maxJumpExcessRad());
  if (v.became_lost) {
    ROS_WARN("astar_planner: localization lost: %s%s", v.reason.c_str(),
             active_goal_ ? "; holding the active goal" : "");
    if (active_goal_) {
      publishStatus("localization_lost", v.reason + "; goal held until localization is healthy",
                    0.0, &*active_goal_);
    }
  } else if (v.recovered) {
    ROS_INFO("astar_planner: localization healthy again%s",
             active_goal_ ? ": replanning the active goal from the new pose" : "");
    if (active_goal_) {
      const geometry_msgs::PoseStamped goal = *active_goal_;
      execute(goal, "replan", true);
    }
  }
}

void PlannerNode::publishStatus(const std::string& state, const std::string& message,
                                double length_m, const geometry_msgs::PoseStamped* goal) {
  mbot_msgs::NavStatus s = makeStatus(ros::Time::now(), state, message);
  if (goal) s.goal = *goal;
  s.distance_m = length_m;
  status_pub_.publish(s);
}

void PlannerNode::publishStop() {
  nav_msgs::Path empty;
  empty.header.stamp = ros::Time::now();
  empty.header.frame_id = options_.global_frame;
  plan_pub_.publish(empty);
}

void PlannerNode::onMap(const nav_msgs::OccupancyGrid::ConstPtr& msg) {
  mbot::common::OccupancyMap map;
  std::string error;
  if (!toOccupancyMap(*msg, &map, &error)) {
    ROS_ERROR_THROTTLE(5.0, "astar_planner: map ignored: %s", error.c_str());
    return;
  }
  if (!msg->header.frame_id.empty() && msg->header.frame_id != options_.global_frame) {
    ROS_ERROR_THROTTLE(5.0, "astar_planner: map ignored: its frame '%s' is not global_frame '%s'",
                       msg->header.frame_id.c_str(), options_.global_frame.c_str());
    return;
  }
  // The active path's cells, by world position: a growing SLAM map changes its size and
  // origin, so the same cell indices would point elsewhere on the new grid.
  std::vector<std::pair<double, double>> path_points;
  if (have_map_) {
    for (const planning::Cell& c : active_cells_) {
      double x = 0.0, y = 0.0;
      grid_.cellToWorld(c.col, c.row, &x, &y);
      path_points.emplace_back(x, y);
    }
  }
  try {
    grid_.setMap(map);
  } catch (const std::invalid_argument& e) {
    ROS_ERROR_THROTTLE(5.0, "astar_planner: map ignored: %s", e.what());
    return;
  }
  if (have_map_) {
    for (size_t i = 0; i < active_cells_.size(); ++i) {  // off the grid: blocked, replanned
      grid_.worldToCell(path_points[i].first, path_points[i].second, &active_cells_[i].col,
                        &active_cells_[i].row);
    }
  }
  planner_.setGrid(grid_);
  health_.setMap(map);
  map_ = std::move(map);
  have_map_ = true;
  // While lost the goal is held; the recovery replans it anyway.
  if (active_goal_ && health_.healthy() && pathBlocked()) {
    const geometry_msgs::PoseStamped goal = *active_goal_;
    const PlanOutcome out = execute(goal, "replan", true);
    if (out.ok) {
      ROS_INFO("astar_planner: the map blocked the path; replanned (%.2f m)", out.length_m);
    }
  }
}

bool PlannerNode::pathBlocked() const {
  for (const planning::Cell& c : active_cells_) {
    if (!planning::isPassable(grid_, c.col, c.row, options_.astar.min_clearance_m)) return true;
  }
  return false;
}

bool PlannerNode::toGlobal(const geometry_msgs::PoseStamped& in, geometry_msgs::PoseStamped* out,
                           std::string* error) const {
  const std::string& frame = in.header.frame_id;  // checked non-empty by checkGoalPose
  if (frame == options_.global_frame) {
    *out = in;
    out->header.frame_id = frame;
    return true;
  }
  try {
    const geometry_msgs::TransformStamped t =
        tf_.lookupTransform(options_.global_frame, frame, ros::Time(0));
    tf2::doTransform(in, *out, t);
    out->header.frame_id = options_.global_frame;
    return true;
  } catch (const tf2::TransformException& e) {
    *error = "cannot transform the goal from '" + frame + "' to '" + options_.global_frame +
             "': " + e.what();
    return false;
  }
}

PlanOutcome PlannerNode::plan(const geometry_msgs::PoseStamped& goal_raw,
                              const std::optional<geometry_msgs::PoseStamped>& start_raw,
                              bool allow_no_heading) {
  PlanOutcome out;
  out.path.header.frame_id = options_.global_frame;
  out.path.header.stamp = ros::Time::now();
  auto fail = [&out](const std::string& status, const std::string& message) {
    out.ok = false;
    out.status = status;
    out.message = message;
    return out;
  };
  // The goal's own validity first: a bad message is refused for what it is.
  geometry_msgs::PoseStamped goal_in;
  std::string error;
  if (!checkGoalPose(goal_raw, "goal", allow_no_heading, &goal_in, &error)) {
    return fail("bad_goal", error);
  }
  std::optional<geometry_msgs::PoseStamped> start_in;
  if (start_raw) {
    start_in.emplace();
    if (!checkGoalPose(*start_raw, "start", true, &*start_in, &error)) {
      return fail("bad_goal", error);
    }
  }
  if (!have_map_) return fail("no_map", "no map received on /map yet");
  // A plan from the robot's pose needs a pose the robot can trust.
  if (!start_in && !health_.healthy()) return fail("localization_lost", health_.reason());

  geometry_msgs::PoseStamped goal;
  if (!toGlobal(goal_in, &goal, &error)) return fail("bad_goal", error);

  planning::WorldPoint start_w;
  if (start_in) {
    geometry_msgs::PoseStamped s;
    if (!toGlobal(*start_in, &s, &error)) return fail("no_pose", error);
    start_w = {s.pose.position.x, s.pose.position.y};
  } else {
    mbot::geometry::Pose2D pose;
    ros::Time stamp;
    if (!lookupPose(tf_, options_.global_frame, options_.robot_frame, &pose, &stamp, &error)) {
      return fail("no_pose", error);
    }
    start_w = {pose.x, pose.y};
  }
  const planning::WorldPoint goal_w{goal.pose.position.x, goal.pose.position.y};

  // A robot inside the clearance band (not in a wall) starts from the nearest passable cell.
  planning::Cell start_cell;
  planning::Cell goal_cell;
  const bool start_on = planner_.worldToCell(start_w, &start_cell);
  const bool goal_on = planner_.worldToCell(goal_w, &goal_cell);
  planning::Cell from = start_cell;
  if (start_on && goal_on && !grid_.isObstacle(start_cell.col, start_cell.row)) {
    planning::Cell escape;
    if (planning::nearestPassableCell(grid_, start_cell, options_.start_escape_radius_m,
                                      options_.astar.min_clearance_m, &escape)) {
      from = escape;
    }
  }

  const auto t0 = std::chrono::steady_clock::now();
  // Off the map: the world-point overload reports which end and where.
  const planning::PlanResult r =
      start_on && goal_on ? planner_.plan(from, goal_cell) : planner_.plan(start_w, goal_w);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!r.ok()) {
    std::ostringstream m;
    m << r.message << " (goal " << goal_w.x_m << ", " << goal_w.y_m << ")";
    if (r.status == planning::PlanStatus::kGoalInObstacle) {
      const int value = map_.at(goal_cell.col, goal_cell.row);
      if (value < 0) {
        m << "; the goal cell is unknown (not mapped yet; unknown_is_obstacle is "
          << (options_.distance.unknown_is_obstacle ? "true" : "false") << ")";
      } else {
        m << "; obstacle distance there " << grid_.distanceM(goal_cell.col, goal_cell.row)
          << " m, clearance " << options_.astar.min_clearance_m << " m";
      }
    }
    return fail(planning::toString(r.status), m.str());
  }

  std::vector<planning::WorldPoint> pts =
      planning::simplifyPath(r.cells, grid_, options_.simplifier);
  // Exact ends: the robot's own position first, the goal point last (the cells' centres are up
  // to half a cell away from them).
  if (pts.empty()) pts.push_back(goal_w);
  if (from != start_cell || pts.size() == 1) {
    pts.insert(pts.begin(), start_w);
  } else {
    pts.front() = start_w;
  }
  pts.back() = goal_w;

  const bool heading = isUnitQuaternion(goal.pose.orientation);
  for (size_t i = 0; i < pts.size(); ++i) {
    geometry_msgs::PoseStamped p;
    p.header = out.path.header;
    p.pose.position.x = pts[i].x_m;
    p.pose.position.y = pts[i].y_m;
    if (i + 1 == pts.size() && heading) {
      p.pose.orientation = goal.pose.orientation;  // the clicked arrow
    } else {
      // Along the path; the last pose of a goal without a heading keeps the final segment's
      // direction (the robot arrives facing it and needs no turn; rviz needs a unit quaternion).
      const size_t a = i + 1 < pts.size() ? i : i - 1;
      p.pose.orientation =
          quaternionFromYaw(std::atan2(pts[a + 1].y_m - pts[a].y_m, pts[a + 1].x_m - pts[a].x_m));
    }
    out.path.poses.push_back(p);
  }
  for (size_t i = 1; i < pts.size(); ++i) {
    out.length_m += std::hypot(pts[i].x_m - pts[i - 1].x_m, pts[i].y_m - pts[i - 1].y_m);
  }
  out.cells = std::move(r.cells);
  out.goal = goal;
  out.ok = true;
  out.status = "ok";
  std::ostringstream m;
  m.precision(3);
  m << "path of " << out.length_m << " m, " << out.path.poses.size() << " waypoints, "
    << r.nodes_expanded << " nodes expanded in " << ms << " ms";
  out.message = m.str();
  return out;
}

PlanOutcome PlannerNode::execute(const geometry_msgs::PoseStamped& goal, const std::string& source,
                                 bool allow_no_heading) {
  PlanOutcome out = plan(goal, std::nullopt, allow_no_heading);
  if (out.ok) {
    const geometry_msgs::PoseStamped& g = out.goal;
    active_goal_ = g;
    active_cells_ = out.cells;
    plan_pub_.publish(out.path);
    publishStatus(source == "replan" ? "replanned" : "ok", out.message, out.length_m, &g);
    ROS_INFO("astar_planner: %s goal (%.2f, %.2f): %s", source.c_str(), goal.pose.position.x,
             goal.pose.position.y, out.message.c_str());
  } else {
    // A refused goal also stops the robot: it must not carry on to an older goal.
    publishStatus(out.status, out.message, 0.0, &goal);
    active_goal_.reset();
    active_cells_.clear();
    publishStop();
    if (out.status == "bad_goal") {
      // Malformed messages can come in a flood (a broken publisher): throttled.
      ROS_WARN_THROTTLE(1.0, "astar_planner: %s goal refused: %s: %s", source.c_str(),
                        out.status.c_str(), out.message.c_str());
    } else {
      ROS_WARN("astar_planner: %s goal refused: %s: %s", source.c_str(), out.status.c_str(),
               out.message.c_str());
    }
  }
  return out;
}

void PlannerNode::onGoal(const geometry_msgs::PoseStamped::ConstPtr& msg) {
  // rviz always sends a unit quaternion: a zero one on the topic is a broken sender.
  execute(*msg, "rviz/topic", false);
}

bool PlannerNode::onMakePlan(mbot_msgs::PlanPath::Request& req,
                             mbot_msgs::PlanPath::Response& res) {
  PlanOutcome out = req.execute
                        ? execute(req.goal, "service", true)
                        : plan(req.goal,
                               req.use_start ? std::optional<geometry_msgs::PoseStamped>(req.start)
                                             : std::nullopt,
                               true);
  if (!req.execute && out.status == "bad_goal") {
    // execute() logs every refusal; plain checks (frontier_explorer asks often) throttled.
    ROS_WARN_THROTTLE(2.0, "astar_planner: make_plan refused: %s", out.message.c_str());
  }
  res.success = out.ok;
  res.status = out.status;
  res.message = out.message;
  res.path = out.path;
  res.length_m = out.length_m;
  return true;
}

bool PlannerNode::onCancel(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  const std::optional<geometry_msgs::PoseStamped> had = active_goal_;
  active_goal_.reset();
  active_cells_.clear();
  publishStop();
  res.success = true;
  res.message =
      had ? "goal cancelled, empty /plan published" : "no active goal; empty /plan published";
  publishStatus("cancelled", res.message, 0.0, had ? &*had : nullptr);
  ROS_INFO("astar_planner: %s", res.message.c_str());
  return true;
}

}  // namespace mbot_navigation
