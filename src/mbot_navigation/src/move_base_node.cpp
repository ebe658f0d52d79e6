#include "mbot_navigation/move_base_node.h"

#include <mbot_msgs/PlanPath.h>
#include <std_srvs/Trigger.h>
#include <tf2/exceptions.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>

#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

#include "mbot_core/planning/goal_tolerance.h"
#include "mbot_navigation/ros_conversions.h"
#include "mbot_navigation/safety.h"
#include "mbot_ros_common/param_reader.h"

namespace mbot_navigation {

namespace nav = mbot::navigation;

bool loadMoveBaseOptions(const ros::NodeHandle& nh, const ros::NodeHandle& pnh,
                         MoveBaseNodeOptions* o, std::string* error) {
  mbot_ros_common::ParamReader p(pnh);
  p.readNonEmpty("global_frame", &o->global_frame);
  p.readNonEmpty("robot_frame", &o->robot_frame);
  p.readNonEmpty("planner_ns", &o->planner_ns);
  p.readNonEmpty("controller_ns", &o->controller_ns);
  p.readInRange("goal_timeout_s", &o->tracker.goal_timeout_s, 0.0, 86400.0);
  p.readInRange("localization_timeout_s", &o->tracker.localization_timeout_s, 0.0, 86400.0);
  p.readInRange("feedback_rate_hz", &o->feedback_rate_hz, 0.5, 100.0);
  p.readInRange("service_wait_s", &o->service_wait_s, 0.0, 600.0);
  p.readInRange("max_tolerance_candidates", &o->max_tolerance_candidates, 1, 10000);
  readTfMaxFuture(&p, &o->tf_max_future_s);
  const std::string invalid = o->tracker.validate(pnh.getNamespace() + "/");
  if (!invalid.empty()) p.fail(invalid);
  if (!p.finish()) {
    *error = p.error();
    return false;
  }
  // The planner's own rules for passable cells (its node checks them fully; its other keys are
  // not ours to judge, so no finish() here).
  const ros::NodeHandle planner(nh, o->planner_ns);
  mbot_ros_common::ParamReader q(planner);
  q.readInRange("min_clearance_m", &o->min_clearance_m, 0.0, 2.0);
  q.readInRange("occupied_threshold", &o->distance.occupied_threshold, 1, 100);
  q.read("unknown_is_obstacle", &o->distance.unknown_is_obstacle);
  q.readInRange("max_distance_m", &o->distance.max_distance_m, 0.01, 100.0);
  const std::string d = o->distance.validate(planner.getNamespace() + "/");
  if (!d.empty()) q.fail(d);
  if (!q.error().empty()) {
    *error = q.error();
    return false;
  }
  return true;
}

namespace {
nav::StatusEvent toEvent(const mbot_msgs::NavStatus& s) {
  nav::StatusEvent e;
  e.state = s.state;
  e.message = s.message;
  e.has_goal = !s.goal.header.frame_id.empty();
  e.goal_x_m = s.goal.pose.position.x;
  e.goal_y_m = s.goal.pose.position.y;
  return e;
}
}  // namespace

MoveBaseNode::MoveBaseNode(ros::NodeHandle nh, ros::NodeHandle pnh,
                           const MoveBaseNodeOptions& options)
    : nh_(nh),
      pnh_(pnh),
      options_(options),
      tf_listener_(tf_, options.tf_max_future_s, "move_base"),
      tracker_(options.tracker),
      grid_(options.distance) {
  plan_client_ = nh_.serviceClient<mbot_msgs::PlanPath>(options_.planner_ns + "/make_plan");
  cancel_client_ = nh_.serviceClient<std_srvs::Trigger>(options_.planner_ns + "/cancel");
  planner_status_sub_ =
      nh_.subscribe(options_.planner_ns + "/status", 20, &MoveBaseNode::onPlannerStatus, this);
  controller_status_sub_ = nh_.subscribe(options_.controller_ns + "/status", 20,
                                         &MoveBaseNode::onControllerStatus, this);
  map_sub_ = nh_.subscribe("map", 1, &MoveBaseNode::onMap, this);
  make_plan_srv_ = pnh_.advertiseService("make_plan", &MoveBaseNode::onMakePlan, this);
  // The action lives at the node's own name (/move_base), like move_base's.
  server_ = std::make_unique<Server>(nh_, ros::this_node::getName(), false);
  server_->registerGoalCallback([this] { onGoal(); });
  server_->registerPreemptCallback([this] { onPreempt(); });
  server_->start();
  timer_ =
      nh_.createTimer(ros::Duration(1.0 / options_.feedback_rate_hz), &MoveBaseNode::onTimer, this);
  ROS_INFO("move_base: action %s and service %s ready (goals go to %s)",
           ros::this_node::getName().c_str(), make_plan_srv_.getService().c_str(),
           plan_client_.getService().c_str());
}

bool MoveBaseNode::waitForPlanner() {
  return plan_client_.waitForExistence(ros::Duration(options_.service_wait_s));
}

bool MoveBaseNode::toGlobal(const geometry_msgs::PoseStamped& in, geometry_msgs::PoseStamped* out,
                            std::string* error) const {
  if (in.header.frame_id == options_.global_frame) {
    *out = in;
    return true;
  }
  try {
    const geometry_msgs::TransformStamped t =
        tf_.lookupTransform(options_.global_frame, in.header.frame_id, ros::Time(0));
    tf2::doTransform(in, *out, t);
    out->header.frame_id = options_.global_frame;
    return true;
  } catch (const tf2::TransformException& e) {
    *error = "cannot transform the goal from '" + in.header.frame_id + "' to '" +
             options_.global_frame + "': " + e.what();
    return false;
  }
}

void MoveBaseNode::onGoal() {
  // Accepting preempts the goal before it (SimpleActionServer: PREEMPTED); the planner's active
  // goal is simply replaced by the new one below (no stop in between).
  const move_base_msgs::MoveBaseGoalConstPtr goal = server_->acceptNewGoal();
  if (!goal) return;
  const ros::Time now = ros::Time::now();
  move_base_msgs::MoveBaseResult result;
  geometry_msgs::PoseStamped checked;
  geometry_msgs::PoseStamped global;
  std::string error;
  // The checks the planner makes too, here first: the goal must be in the global frame before
  // statuses can be matched to it.
  if (!checkGoalPose(goal->target_pose, "target_pose", true, &checked, &error) ||
      !toGlobal(checked, &global, &error)) {
    ROS_WARN_THROTTLE(1.0, "move_base: goal aborted: bad_goal: %s", error.c_str());
    tracker_.start(0.0, 0.0, now.toSec());
    tracker_.onPlanResponse(false, "bad_goal", error, now.toSec());
    server_->setAborted(result, tracker_.text());
    return;
  }
  global.pose.position.z = 0.0;
  const double x = global.pose.position.x;
  const double y = global.pose.position.y;
  tracker_.start(x, y, now.toSec());
  if (!waitForPlanner()) {
    tracker_.onPlanResponse(false, "no_planner",
                            "service " + plan_client_.getService() + " is not available",
                            now.toSec());
    ROS_WARN("move_base: goal aborted: %s", tracker_.text().c_str());
    server_->setAborted(result, tracker_.text());
    return;
  }
  mbot_msgs::PlanPath srv;
  srv.request.goal = global;
  srv.request.execute = true;
  if (!plan_client_.call(srv)) {
    tracker_.onPlanResponse(false, "no_planner", "call to " + plan_client_.getService() + " failed",
                            ros::Time::now().toSec());
  } else {
    tracker_.onPlanResponse(srv.response.success, srv.response.status, srv.response.message,
                            ros::Time::now().toSec());
  }
  if (tracker_.active()) {
    ROS_INFO("move_base: goal (%.2f, %.2f) accepted: %s", x, y, srv.response.message.c_str());
  } else {
    ROS_WARN("move_base: goal (%.2f, %.2f) aborted: %s", x, y, tracker_.text().c_str());
  }
  settle();
}

void MoveBaseNode::onPreempt() {
  // A newer goal also raises a preempt request; onGoal() follows and replaces the goal.
  if (server_->isNewGoalAvailable()) return;
  tracker_.cancel("cancelled by the action client");
  settle();
}

void MoveBaseNode::cancelPlanner(const std::string& why) {
  std_srvs::Trigger t;
  if (!cancel_client_.call(t)) {
    ROS_ERROR("move_base: %s but %s is not available: the robot may still be driving", why.c_str(),
              cancel_client_.getService().c_str());
  }
}

void MoveBaseNode::settle() {
  if (!server_->isActive() || tracker_.active()) return;
  move_base_msgs::MoveBaseResult result;
  const std::string text = tracker_.text();
  if (tracker_.takeStopRequest()) cancelPlanner("goal ended (" + text + ")");
  switch (tracker_.outcome()) {
    case nav::GoalOutcome::kSucceeded:
      ROS_INFO("move_base: goal succeeded: %s", text.c_str());
      server_->setSucceeded(result, text);
      break;
    case nav::GoalOutcome::kPreempted:
      ROS_INFO("move_base: goal preempted: %s", text.c_str());
      server_->setPreempted(result, text);
      break;
    default:
      ROS_WARN("move_base: goal aborted: %s", text.c_str());
      server_->setAborted(result, text);
      break;
  }
}

void MoveBaseNode::onPlannerStatus(const mbot_msgs::NavStatus::ConstPtr& msg) {
  tracker_.onPlannerStatus(toEvent(*msg), ros::Time::now().toSec());
  settle();
}

void MoveBaseNode::onControllerStatus(const mbot_msgs::NavStatus::ConstPtr& msg) {
  tracker_.onControllerStatus(toEvent(*msg), ros::Time::now().toSec());
  settle();
}

void MoveBaseNode::onMap(const nav_msgs::OccupancyGrid::ConstPtr& msg) {
  map_ = msg;
  grid_fresh_ = false;
}

void MoveBaseNode::onTimer(const ros::TimerEvent&) {
  if (!server_->isActive()) return;
  tracker_.update(ros::Time::now().toSec());
  settle();
  if (!server_->isActive()) return;
  mbot::geometry::Pose2D pose;
  ros::Time stamp;
  std::string error;
  if (!lookupPose(tf_, options_.global_frame, options_.robot_frame, &pose, &stamp, &error)) {
    ROS_WARN_THROTTLE(5.0, "move_base: no feedback: %s", error.c_str());
    return;
  }
  move_base_msgs::MoveBaseFeedback feedback;
  feedback.base_position.header.frame_id = options_.global_frame;
  feedback.base_position.header.stamp = stamp;
  feedback.base_position.pose.position.x = pose.x;
  feedback.base_position.pose.position.y = pose.y;
  feedback.base_position.pose.orientation = quaternionFromYaw(pose.theta);
  server_->publishFeedback(feedback);
}

bool MoveBaseNode::onMakePlan(nav_msgs::GetPlan::Request& req, nav_msgs::GetPlan::Response& res) {
  res.plan.header.frame_id = options_.global_frame;
  res.plan.header.stamp = ros::Time::now();
  if (!waitForPlanner()) {
    ROS_WARN_THROTTLE(2.0, "move_base: make_plan: service %s is not available: empty plan",
                      plan_client_.getService().c_str());
    return true;
  }
  mbot_msgs::PlanPath srv;
  srv.request.goal = req.goal;
  // move_base: an empty start frame_id means "from the robot's pose".
  srv.request.use_start = !req.start.header.frame_id.empty();
  srv.request.start = req.start;
  srv.request.execute = false;
  if (!plan_client_.call(srv)) {
    ROS_WARN_THROTTLE(2.0, "move_base: make_plan: call to %s failed: empty plan",
                      plan_client_.getService().c_str());
    return true;
  }
  if (srv.response.success) {
    res.plan = srv.response.path;
    return true;
  }
  // Only a goal that cannot be reached is relaxed; a bad request or a missing map or pose is not.
  static const std::set<std::string> kRelaxable = {"goal_in_obstacle", "goal_off_map",
                                                   "unreachable"};
  const std::string first = srv.response.status + ": " + srv.response.message;
  if (!(req.tolerance > 0.0f) || kRelaxable.count(srv.response.status) == 0) {
    ROS_INFO_THROTTLE(1.0, "move_base: make_plan: no path: %s", first.c_str());
    return true;
  }
  geometry_msgs::PoseStamped goal;
  std::string error;
  if (!toGlobal(req.goal, &goal, &error)) {
    ROS_INFO_THROTTLE(1.0, "move_base: make_plan: no path: %s", error.c_str());
    return true;
  }
  if (!map_) {
    ROS_INFO_THROTTLE(1.0,
                      "move_base: make_plan: no path (%s), and no /map yet to search within "
                      "the tolerance",
                      first.c_str());
    return true;
  }
  if (!grid_fresh_) {
    mbot::common::OccupancyMap map;
    if (!toOccupancyMap(*map_, &map, &error)) {
      ROS_WARN_THROTTLE(2.0, "move_base: make_plan: map unusable for the tolerance search: %s",
                        error.c_str());
      return true;
    }
    try {
      grid_.setMap(map);
    } catch (const std::invalid_argument& e) {
      ROS_WARN_THROTTLE(2.0, "move_base: make_plan: map unusable for the tolerance search: %s",
                        e.what());
      return true;
    }
    grid_fresh_ = true;
  }
  const std::vector<mbot::planning::WorldPoint> candidates = mbot::planning::goalCandidates(
      grid_, {goal.pose.position.x, goal.pose.position.y}, req.tolerance, options_.min_clearance_m,
      static_cast<std::size_t>(options_.max_tolerance_candidates));
  for (const mbot::planning::WorldPoint& c : candidates) {
    mbot_msgs::PlanPath near = srv;
    near.request.goal = goal;
    near.request.goal.pose.position.x = c.x_m;
    near.request.goal.pose.position.y = c.y_m;
    if (plan_client_.call(near) && near.response.success) {
      res.plan = near.response.path;
      ROS_INFO_THROTTLE(1.0,
                        "move_base: make_plan: goal (%.2f, %.2f) not reachable (%s); path to "
                        "(%.2f, %.2f) within the tolerance %.2f m",
                        goal.pose.position.x, goal.pose.position.y, srv.response.status.c_str(),
                        c.x_m, c.y_m, req.tolerance);
      return true;
    }
  }
  ROS_INFO_THROTTLE(1.0,
                    "move_base: make_plan: no path (%s), none within the tolerance %.2f m "
                    "either (%zu candidates tried)",
                    first.c_str(), req.tolerance, candidates.size());
  return true;
}

}  // namespace mbot_navigation
