// The mbot_slam node: SlamPipeline on live topics and tf (interface in slam_node_main.cpp).
#pragma once

#include <dynamic_reconfigure/server.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <nav_msgs/GetMap.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <std_srvs/Empty.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <memory>
#include <mutex>
#include <string>

#include "mbot_core/slam/pose_graph_live.h"
#include "mbot_msgs/SaveMap.h"
#include "mbot_ros_common/tf_guard.h"
#include "mbot_slam/SlamConfig.h"
#include "mbot_slam/slam_params.h"
#include "mbot_slam/slam_pipeline.h"
#include "mbot_slam/state_writer.h"

namespace mbot_slam {

// Reads and checks the private parameters; false with *error naming the key.
bool loadNodeOptions(const ros::NodeHandle& pnh, SlamNodeOptions* options, std::string* error);

class SlamNode {
 public:
  SlamNode(ros::NodeHandle nh, ros::NodeHandle pnh, const SlamNodeOptions& options);
  // Loads the map (localization) and starts the topics; false with *error (naming the file).
  bool start(std::string* error);

 private:
  void onScan(const sensor_msgs::LaserScan::ConstPtr& scan);
  void onTimer(const ros::TimerEvent&);
  void onInitialPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg);
  bool onSaveMap(mbot_msgs::SaveMap::Request& req, mbot_msgs::SaveMap::Response& res);
  bool onStaticMap(nav_msgs::GetMap::Request& req, nav_msgs::GetMap::Response& res);
  bool onReset(std_srvs::Empty::Request&, std_srvs::Empty::Response&);
  bool onGlobal(std_srvs::Empty::Request&, std_srvs::Empty::Response&);
  void onReconfigure(SlamConfig& config, uint32_t level);
  void processPending();
  void onOutcome(const ScanOutcome& outcome);
  void publishTransform(const ros::Time& stamp);
  void publishMap(bool force);
  // Untrusted time: the clock jumping back restarts SLAM.
  void checkClock(const ros::Time& now);
  // Each odometry tf sample (tf listener thread): a gap or jump before it is a discontinuity.
  void onOdomSample(const geometry_msgs::TransformStamped& t);
  // Hands a discontinuity onOdomSample found to the pipeline (before it processes scans).
  void watchOdometry();
  // Restarts: resume once from this roscore run's state file; save it now and then.
  void setUpState();
  void maybeResume(const ros::Time& now);
  void maybeSaveState();

  // The pose-graph back end (backend: graph; null otherwise). See slam_node.cpp's comment.
  using GraphOutput = mbot::slam::AsyncLiveGraph::Output;
  // map_graph <- map_frontend: identity without the back end.
  mbot::geometry::Pose2D correction() const;
  void feedGraph(const ScanOutcome& o);
  // The graph's newest Output -> /map, /map_metadata, /slam/graph; false when none is new.
  bool takeGraphOutput();
  void publishGraph(const GraphOutput& out);
  // Before a jump of the front end's pose: waits for the back end, makes its map the front
  // end's map (SlamSystem::restore) at the corrected map -> odom (or at *pose) and restarts the
  // graph on it. False with *why (nothing changed) when the front end refuses it.
  bool foldGraph(const mbot::geometry::Pose2D* pose, double std_xy_m, double std_theta_rad,
                 int relocalize_scans, std::string* why);
  // Forgets the graph; the next one starts on `base` (null: an empty map).
  void restartGraph(const mbot::common::LogOddsGrid* base);

  SlamNodeOptions options_;
  ros::NodeHandle nh_;
  ros::NodeHandle pnh_;
  tf2_ros::Buffer tf_buffer_;
  // The odometry stream, watched sample by sample on the tf listener's thread (onOdomSample):
  // a discontinuity found there waits in pending_odom_break_ for watchOdometry(). Declared
  // before the listener, whose thread uses them until it is destroyed.
  std::mutex odom_mutex_;
  mbot::slam::OdometryWatch odom_watch_;
  struct OdomBreak {
    bool pending = false;
    double up_to_s = 0.0;  // the newest sample's stamp when it was found
    double gap_s = 0.0;    // how long the motion went unmeasured
    std::string why;
  } pending_odom_break_;
  double odom_seen_until_s_ = -1.0;  // the newest odometry sample onOdomSample has watched
  mbot_ros_common::GuardedTfListener tf_listener_;  // drops far-future tf before the buffer
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  SlamPipeline pipeline_;
  ros::Publisher map_pub_, metadata_pub_, pose_pub_, particles_pub_, path_pub_;
  ros::Subscriber scan_sub_, initial_pose_sub_;
  ros::ServiceServer save_srv_, reset_srv_, global_srv_, static_map_srv_;
  std::unique_ptr<dynamic_reconfigure::Server<SlamConfig>> reconfigure_;
  ros::Timer timer_;
  nav_msgs::Path trajectory_;
  ros::Time last_stamp_;
  ros::Time last_sent_stamp_;
  bool have_transform_ = false;
  uint64_t published_map_version_ = 0;
  nav_msgs::OccupancyGrid published_map_;  // the last /map, also static_map's answer
  ros::WallTime last_map_publish_;
  mbot::slam::ClockWatch clock_watch_;
  uint64_t scans_refused_ = 0;
  uint64_t queue_drops_logged_ = 0;
  std::string run_id_;
  std::string state_path_;  // empty: not persisted
  bool resume_checked_ = false;
  ros::WallTime last_state_save_;
  std::unique_ptr<StateWriter> state_writer_;
  std::unique_ptr<mbot::slam::AsyncLiveGraph> graph_;
  ros::Publisher graph_pub_;
  ros::WallTimer graph_timer_;
  std::shared_ptr<const GraphOutput> graph_output_;  // the one on /map (this generation)
  mutable mbot::geometry::Pose2D last_correction_;   // correction(): the last finite one
  bool graph_odom_break_ = false;                    // an odometry rebase since the last feed
  bool global_after_fold_ = false;                   // ~global_localization after a fold
  uint64_t graph_drops_logged_ = 0;
};

}  // namespace mbot_slam
