// astar_planner: A* on the SLAM map (seed report II-C) for rviz goals and other nodes.
//
// Subscribes  /map (nav_msgs/OccupancyGrid), /move_base_simple/goal (rviz "2D Nav Goal")
// tf          <global_frame> -> <robot_frame> (map -> base_link): where the robot is
// Publishes   /plan (nav_msgs/Path; an empty path = stop), ~status (mbot_msgs/NavStatus, latched)
// Services    ~make_plan (mbot_msgs/PlanPath), ~cancel (std_srvs/Trigger)
// Parameters  mbot_bringup/config/astar_planner.yaml
//
// The active goal (from the topic, or a make_plan request with execute) is replanned from the
// robot's pose whenever a new map makes a cell of the current path impassable; a goal that can
// no longer be reached is dropped with an empty /plan and a status saying why.
//
// Incoming goals are checked before anything else (safety.h checkGoalPose): an empty frame_id,
// a non-finite position or quaternion, a tilted quaternion, and on the topic a zero quaternion
// are refused with status bad_goal and a reason naming the field (make_plan keeps PlanPath's
// "zero quaternion = any heading").
//
// Localization health (mbot::navigation::LocalizationHealth, on tf map -> base_link at
// health_rate_hz, /slam/pose's covariance and the map's bounds): while lost, plans from the
// robot's pose are refused with status localization_lost and the active goal is held (not
// dropped, no new /plan: motion_controller stops by itself); once healthy again the active goal
// is replanned from the new pose (status replanned). tf: GuardedTfListener (tf_guard.h).
#pragma once

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <mbot_msgs/NavStatus.h>
#include <mbot_msgs/PlanPath.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mbot_core/common/occupancy_map.h"
#include "mbot_core/navigation/localization_health.h"
#include "mbot_core/planning/astar_planner.h"
#include "mbot_core/planning/obstacle_distance_grid.h"
#include "mbot_core/planning/path_simplifier.h"
#include "mbot_ros_common/tf_guard.h"

namespace mbot_navigation {

struct PlannerNodeOptions {
  std::string global_frame = "map";
  std::string robot_frame = "base_link";
  mbot::planning::AStarOptions astar;
  mbot::planning::ObstacleDistanceOptions distance;
  mbot::planning::PathSimplifierOptions simplifier;
  // A robot standing inside the clearance band plans from the nearest passable cell within
  // this radius (its own position stays the first pose of the path).
  double start_escape_radius_m = 0.25;
  mbot::navigation::LocalizationHealthOptions localization;
  double health_rate_hz = 10.0;  // tf pose checks for the localization health
  double tf_max_future_s = 1.0;  // GuardedTfListener
};

// Reads and validates ~parameters; false with a message naming the key.
bool loadPlannerOptions(const ros::NodeHandle& pnh, PlannerNodeOptions* options,
                        std::string* error);

// One planning request's outcome, in ROS terms.
struct PlanOutcome {
  bool ok = false;
  std::string status;   // mbot_msgs/NavStatus state word
  std::string message;  // why, for a failure; a summary for a success
  nav_msgs::Path path;
  double length_m = 0.0;
  std::vector<mbot::planning::Cell> cells;  // the A* cell path (for the blocked check)
  geometry_msgs::PoseStamped goal;          // the checked goal in the global frame (when ok)
};

class PlannerNode {
 public:
  PlannerNode(ros::NodeHandle nh, ros::NodeHandle pnh, const PlannerNodeOptions& options);

 private:
  void onMap(const nav_msgs::OccupancyGrid::ConstPtr& msg);
  void onGoal(const geometry_msgs::PoseStamped::ConstPtr& msg);
  bool onMakePlan(mbot_msgs::PlanPath::Request& req, mbot_msgs::PlanPath::Response& res);
  bool onCancel(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  void onSlamPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg);
  void onHealthTimer(const ros::TimerEvent& event);

  // Plans from `start` (or the robot's tf pose when empty) to `goal`. allow_no_heading: a zero
  // goal quaternion means "any heading" (make_plan) instead of being refused (the topic).
  PlanOutcome plan(const geometry_msgs::PoseStamped& goal,
                   const std::optional<geometry_msgs::PoseStamped>& start, bool allow_no_heading);
  // Makes `goal` the active goal: plans, publishes /plan (empty on failure) and the status.
  PlanOutcome execute(const geometry_msgs::PoseStamped& goal, const std::string& source,
                      bool allow_no_heading);
  bool pathBlocked() const;
  // `goal`: the goal the status is about (the requested one, also when refused), or none.
  void publishStatus(const std::string& state, const std::string& message, double length_m,
                     const geometry_msgs::PoseStamped* goal);
  void publishStop();
  bool toGlobal(const geometry_msgs::PoseStamped& in, geometry_msgs::PoseStamped* out,
                std::string* error) const;

  ros::NodeHandle nh_;
  ros::NodeHandle pnh_;
  const PlannerNodeOptions options_;
  tf2_ros::Buffer tf_;
  mbot_ros_common::GuardedTfListener tf_listener_;
  ros::Subscriber map_sub_;
  ros::Subscriber goal_sub_;
  ros::Subscriber slam_pose_sub_;
  ros::Timer health_timer_;
  ros::Publisher plan_pub_;
  ros::Publisher status_pub_;
  ros::ServiceServer make_plan_srv_;
  ros::ServiceServer cancel_srv_;

  mbot::common::OccupancyMap map_;  // the last map taken (for messages)
  mbot::planning::ObstacleDistanceGrid grid_;
  mbot::planning::AStarPlanner planner_;
  bool have_map_ = false;
  mbot::navigation::LocalizationHealth health_;

  std::optional<geometry_msgs::PoseStamped> active_goal_;  // in the global frame
  std::vector<mbot::planning::Cell> active_cells_;
};

}  // namespace mbot_navigation
