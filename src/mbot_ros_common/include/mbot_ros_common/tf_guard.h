// A tf listener for the navigation and SLAM nodes that keeps one bad transform from denying tf.
//
// tf2 drops every transform older than (newest stamp - cache time, 10 s) for a frame pair, so
// ONE odom -> base_link stamped now + 100 s would make tf ignore all normal transforms for about
// 100 s (the pose freezes or lookups fail with extrapolation). This listener subscribes to /tf
// and /tf_static itself (instead of tf2_ros::TransformListener) and drops, before they reach the
// buffer, non-static transforms stamped more than max_future_s ahead of ros::Time::now(); the
// first drop per child frame is logged with the frames and the stamps, later ones every 10 s.
// Like tf2_ros::TransformListener it clears the buffer when ros::Time jumps back (bag loop,
// simulator restart), and it runs its callbacks on its own thread.
//
// An observer (setObserver) sees every non-static transform that goes into the buffer, on the
// listener's thread, just before it goes in: a node can watch a stream sample by sample (gaps in
// the odometry), which polling the buffer's newest transform cannot tell from its own stalls.
#pragma once

#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/buffer.h>

#include <functional>
#include <map>
#include <mutex>
#include <string>

namespace mbot_ros_common {

class GuardedTfListener {
 public:
  // `who`: the node's name for log lines. max_future_s > 0.
  GuardedTfListener(tf2_ros::Buffer& buffer, double max_future_s, const std::string& who);
  ~GuardedTfListener();
  GuardedTfListener(const GuardedTfListener&) = delete;
  GuardedTfListener& operator=(const GuardedTfListener&) = delete;

  // Transforms dropped so far for being stamped in the future.
  unsigned long droppedCount() const;

  using Observer = std::function<void(const geometry_msgs::TransformStamped&)>;
  // Called on the listener's thread for each non-static transform accepted, before the buffer
  // holds it; an empty function removes it. When this returns, the previous observer is no
  // longer running.
  void setObserver(Observer observer);

 private:
  // Member callbacks taking the event keep the connection header (the publisher's name).
  void onDynamic(const ros::MessageEvent<tf2_msgs::TFMessage const>& e) { onTf(e, false); }
  void onStatic(const ros::MessageEvent<tf2_msgs::TFMessage const>& e) { onTf(e, true); }
  void onTf(const ros::MessageEvent<tf2_msgs::TFMessage const>& event, bool is_static);

  tf2_ros::Buffer& buffer_;
  const double max_future_s_;
  const std::string who_;
  ros::CallbackQueue queue_;
  ros::NodeHandle nh_;
  ros::Subscriber tf_sub_;
  ros::Subscriber static_sub_;
  ros::AsyncSpinner spinner_;

  mutable std::mutex mutex_;
  ros::Time last_now_;
  std::map<std::string, ros::WallTime> last_warned_;  // per child frame
  unsigned long dropped_ = 0;
  Observer observer_;
};

}  // namespace mbot_ros_common
