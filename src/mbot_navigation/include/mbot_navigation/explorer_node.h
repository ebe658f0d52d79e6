// frontier_explorer: explores the map by driving to frontiers (seed report II-C, Algorithm 4),
// then returns to its start pose and reports done.
//
// Subscribes  /map, astar_planner/status, motion_controller/status (mbot_msgs/NavStatus)
// tf          <global_frame> -> <robot_frame> (map -> base_link)
// Calls       astar_planner/make_plan (mbot_msgs/PlanPath: checks, then executes a goal),
//             astar_planner/cancel (std_srvs/Trigger) when done or failed
// Publishes   /explore/frontiers (visualization_msgs/MarkerArray), ~status (mbot_msgs/NavStatus,
//             latched: waiting_for_map | exploring | returning_home | done | failed)
// Services    ~restart (std_srvs/Trigger): forget the blacklist and explore again
// Parameters  mbot_bringup/config/frontier_explorer.yaml
//
// The decisions (which frontier, blacklisting, timeouts, going home) are
// mbot::navigation::FrontierExplorer's; this node feeds it and carries its steps out.
// A planner answer localization_lost is transient (the frontier is not blacklisted) and a
// planner status localization_lost about the goal is not a failure (the planner holds the goal
// and replans it when the localization is healthy again). tf: GuardedTfListener (tf_guard.h).
#pragma once

#include <mbot_msgs/NavStatus.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <visualization_msgs/MarkerArray.h>

#include <memory>
#include <string>

#include "mbot_core/common/occupancy_map.h"
#include "mbot_core/navigation/exploration.h"
#include "mbot_core/planning/obstacle_distance_grid.h"
#include "mbot_ros_common/tf_guard.h"

namespace mbot_navigation {

struct ExplorerNodeOptions {
  std::string global_frame = "map";
  std::string robot_frame = "base_link";
  double update_rate_hz = 2.0;
  // Frontier targets must be cells the planner accepts as goals: same clearance and rules.
  double min_clearance_m = 0.15;
  int occupied_threshold = 50;
  std::string planner_ns = "astar_planner";
  std::string controller_ns = "motion_controller";
  mbot::navigation::ExplorerOptions explorer;
  double tf_max_future_s = 1.0;  // GuardedTfListener
};

bool loadExplorerOptions(const ros::NodeHandle& pnh, ExplorerNodeOptions* options,
                         std::string* error);

class ExplorerNode {
 public:
  ExplorerNode(ros::NodeHandle nh, ros::NodeHandle pnh, const ExplorerNodeOptions& options);

 private:
  void onMap(const nav_msgs::OccupancyGrid::ConstPtr& msg);
  void onPlannerStatus(const mbot_msgs::NavStatus::ConstPtr& msg);
  void onControllerStatus(const mbot_msgs::NavStatus::ConstPtr& msg);
  bool onRestart(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  void onTimer(const ros::TimerEvent& event);
  void update();
  void carryOut(const mbot::navigation::ExplorerStep& step);
  void publishMarkers(const mbot::navigation::FrontierResult& frontiers,
                      const mbot::navigation::ExplorerStep& step);
  void publishStatus(const mbot::navigation::ExplorerStep& step);
  bool isOurGoal(const mbot_msgs::NavStatus& status) const;

  ros::NodeHandle nh_;
  ros::NodeHandle pnh_;
  const ExplorerNodeOptions options_;
  tf2_ros::Buffer tf_;
  mbot_ros_common::GuardedTfListener tf_listener_;
  ros::Subscriber map_sub_;
  ros::Subscriber planner_status_sub_;
  ros::Subscriber controller_status_sub_;
  ros::ServiceClient make_plan_;
  ros::ServiceClient cancel_;
  ros::ServiceServer restart_srv_;
  ros::Publisher markers_pub_;
  ros::Publisher status_pub_;
  ros::Timer timer_;

  mbot::navigation::FrontierExplorer explorer_;
  mbot::common::OccupancyMap map_;
  mbot::planning::ObstacleDistanceGrid grid_;
  bool have_map_ = false;

  // The goal last sent (map frame) and what is known about it.
  bool goal_sent_ = false;
  double goal_x_ = 0.0;
  double goal_y_ = 0.0;
  bool goal_has_heading_ = false;  // the home goal; frontier goals take any heading
  ros::Time goal_sent_at_;
  mbot::navigation::GoalFeedback feedback_ = mbot::navigation::GoalFeedback::kNone;
  // The last word of the planner and of the controller on it ("state: message"), for the log
  // when the goal makes no progress.
  std::string planner_said_;
  std::string controller_said_;

  std::string last_state_;
  std::string last_message_;
  ros::Time last_status_;
};

}  // namespace mbot_navigation
