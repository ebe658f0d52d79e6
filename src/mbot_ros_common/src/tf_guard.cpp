#include "mbot_ros_common/tf_guard.h"

#include <tf2/exceptions.h>

#include <utility>

namespace mbot_ros_common {

GuardedTfListener::GuardedTfListener(tf2_ros::Buffer& buffer, double max_future_s,
                                     const std::string& who)
    : buffer_(buffer), max_future_s_(max_future_s), who_(who), spinner_(1, &queue_) {
  nh_.setCallbackQueue(&queue_);
  // tf2_ros::TransformListener queues 100 /tf messages: 0.3 s of a bag played at 3x (120
  // messages a second). A process stopped for longer (a loaded machine) then loses samples when
  // it resumes; 2000 hold several seconds of any stream here.
  tf_sub_ = nh_.subscribe("/tf", 2000, &GuardedTfListener::onDynamic, this);
  static_sub_ = nh_.subscribe("/tf_static", 100, &GuardedTfListener::onStatic, this);
  spinner_.start();
}

GuardedTfListener::~GuardedTfListener() {
  spinner_.stop();
  tf_sub_.shutdown();
  static_sub_.shutdown();
}

void GuardedTfListener::setObserver(Observer observer) {
  std::lock_guard<std::mutex> lock(mutex_);
  observer_ = std::move(observer);
}

unsigned long GuardedTfListener::droppedCount() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return dropped_;
}

void GuardedTfListener::onTf(const ros::MessageEvent<tf2_msgs::TFMessage const>& event,
                             bool is_static) {
  std::lock_guard<std::mutex> lock(mutex_);
  const ros::Time now = ros::Time::now();
  if (now < last_now_) {
    ROS_WARN("%s: ros::Time jumped back by %.3f s: clearing the tf buffer", who_.c_str(),
             (last_now_ - now).toSec());
    buffer_.clear();
  }
  last_now_ = now;
  const std::string authority = event.getPublisherName();
  for (const geometry_msgs::TransformStamped& t : event.getConstMessage()->transforms) {
    // Before the first /clock (sim time 0) there is nothing to compare with.
    if (!is_static && !now.isZero() && (t.header.stamp - now).toSec() > max_future_s_) {
      ++dropped_;
      const ros::WallTime wall = ros::WallTime::now();
      auto it = last_warned_.find(t.child_frame_id);
      if (it == last_warned_.end() || (wall - it->second).toSec() >= 10.0) {
        ROS_WARN(
            "%s: dropped tf %s -> %s from %s stamped %.3f, %.3f s ahead of now %.3f "
            "(tf_max_future_s %.3f; tf2 would otherwise discard every normal transform of this "
            "frame until then); %lu dropped so far",
            who_.c_str(), t.header.frame_id.c_str(), t.child_frame_id.c_str(), authority.c_str(),
            t.header.stamp.toSec(), (t.header.stamp - now).toSec(), now.toSec(), max_future_s_,
            dropped_);
        last_warned_[t.child_frame_id] = wall;
      }
      continue;
    }
    if (!is_static && observer_) observer_(t);
    try {
      buffer_.setTransform(t, authority, is_static);
    } catch (const tf2::TransformException& e) {
      ROS_ERROR_THROTTLE(5.0, "%s: tf %s -> %s from %s refused: %s", who_.c_str(),
                         t.header.frame_id.c_str(), t.child_frame_id.c_str(), authority.c_str(),
                         e.what());
    }
  }
}

}  // namespace mbot_ros_common
