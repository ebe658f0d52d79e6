#include "mbot_slam/slam_pipeline.h"

#include <tf2/LinearMath/Matrix3x3.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/exceptions.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace mbot_slam {
namespace {

constexpr double kHistoryStepS = 0.01;  // odometry samples along a sweep for de-skew
constexpr double kMaxRebaseStdXyM = 0.5;
// The share of a rebased cloud that follows a reachable odometry step (rebaseOdometry).
constexpr double kFollowedShare = 0.5;

// The newest ray's time: the scan's reference time, when its odometry must be there.
double referenceTime(const sensor_msgs::LaserScan& scan) {
  return scan.header.stamp.toSec() +
         std::max(0.0, (static_cast<double>(scan.ranges.size()) - 1.0) *
                           (std::isfinite(scan.time_increment) ? scan.time_increment : 0.0));
}

ros::Time toRosTime(double t_s) {
  ros::Time t;
  t.fromSec(std::max(0.0, t_s));
  return t;
}

mbot::slam::OdomHistoryOptions historyOptions() {
  mbot::slam::OdomHistoryOptions o;
  o.capacity = 1000;  // sweeps up to 10 s
  return o;
}

}  // namespace

mbot::geometry::Pose2D planarMount(const geometry_msgs::Transform& base_to_laser, bool* mirrored) {
  const tf2::Quaternion q(base_to_laser.rotation.x, base_to_laser.rotation.y,
                          base_to_laser.rotation.z, base_to_laser.rotation.w);
  const tf2::Matrix3x3 r(q.length2() > 0.0 ? q.normalized() : tf2::Quaternion::getIdentity());
  *mirrored = r[2][2] < 0.0;
  // The laser's x axis, seen from above, gives the mounting yaw; a mirrored laser's bearings
  // turn the other way around it.
  return {base_to_laser.translation.x, base_to_laser.translation.y, std::atan2(r[1][0], r[0][0])};
}

SlamPipeline::SlamPipeline(const SlamNodeOptions& options, const tf2::BufferCore* tf)
    : options_(options),
      tf_(tf),
      slam_(options.slam, static_cast<uint64_t>(options.seed)),
      preparer_(options.scan),
      history_(historyOptions()) {}

bool SlamPipeline::setTunableOptions(const SlamNodeOptions& options, std::string* error) {
  if (!slam_.setTunableOptions(options.slam, error)) return false;
  options_.slam = slam_.options();
  options_.sensor_model = options.sensor_model;
  options_.localization_sensor_model = options.localization_sensor_model;
  return true;
}

mbot::slam::ScanAdmission SlamPipeline::addScan(const sensor_msgs::LaserScan& scan, double now_s) {
  const mbot::slam::ScanAdmission a =
      mbot::slam::admitScan(options_.admission, scan.header.stamp.toSec(), scan.ranges.size(),
                            scan.time_increment, scan.scan_time, now_s, last_admitted_stamp_s_);
  if (!a.accepted()) return a;
  last_admitted_stamp_s_ = scan.header.stamp.toSec();
  while (queue_.size() >= static_cast<size_t>(std::max(1, options_.scan_queue_size))) {
    queue_.pop_front();
    ++dropped_from_queue_;
  }
  queue_.push_back(scan);
  return a;
}

void SlamPipeline::clearQueue() {
  queue_.clear();
  last_admitted_stamp_s_ = 0.0;
  have_last_odom_ = false;
  rebase_next_ = false;
  discontinuity_until_s_ = -1.0;
}

void SlamPipeline::markOdometryDiscontinuity(double up_to_s, double gap_s,
                                             const std::string& reason) {
  discontinuity_until_s_ = std::max(discontinuity_until_s_, up_to_s);
  discontinuity_gap_s_ = std::isfinite(gap_s) ? std::max(0.0, gap_s) : 0.0;
  discontinuity_reason_ = reason;
  rebase_next_ = true;
}

bool SlamPipeline::rebase(double gap_s, double t_ref, const mbot::geometry::Pose2D& odom) {
  // 2 sigma = what the robot can move and turn unmeasured in gap_s (at least the fixed floor).
  const double std_xy = std::min(
      kMaxRebaseStdXyM,
      std::max(options_.odom_rebase_std_xy_m, 0.5 * options_.odom_rebase_speed_m_s * gap_s));
  const double std_theta = std::min(M_PI, std::max(options_.odom_rebase_std_theta_rad,
                                                   0.5 * options_.odom_rebase_rate_rad_s * gap_s));
  // The odometry's step across the break is one the robot can make in that time: it may have
  // been measured (a respawned driver, a stalled odometry), so half the cloud follows it.
  mbot::slam::OdometryJumpOptions reach = options_.odom_jump;
  reach.max_speed_m_s = options_.odom_rebase_speed_m_s;
  reach.max_rate_rad_s = options_.odom_rebase_rate_rad_s;
  const bool reachable =
      have_last_odom_ && t_ref > last_odom_t_s_ &&
      !mbot::slam::isOdometryJump(reach, last_odom_t_s_, last_odom_, t_ref, odom, nullptr);
  slam_.rebaseOdometry(std_xy, std_theta, options_.relocalize_scans,
                       reachable ? kFollowedShare : 0.0, options_.odom_rebase_std_xy_m,
                       options_.odom_rebase_std_theta_rad);
  return reachable;
}

bool SlamPipeline::lookupMount(const std::string& frame_id, geometry_msgs::Transform* mount,
                               std::string* error) {
  try {
    *mount = tf_->lookupTransform(options_.base_frame, frame_id, ros::Time(0)).transform;
    mounts_[frame_id] = *mount;
    return true;
  } catch (const tf2::TransformException& e) {
    const auto it = mounts_.find(frame_id);
    if (it != mounts_.end()) {
      *mount = it->second;
      return true;
    }
    *error = e.what();
    return false;
  }
}

bool SlamPipeline::lookupOdom(double t_s, mbot::geometry::Pose2D* pose) const {
  try {
    const geometry_msgs::TransformStamped t =
        tf_->lookupTransform(options_.odom_frame, options_.base_frame, toRosTime(t_s));
    const tf2::Quaternion q(t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z,
                            t.transform.rotation.w);
    double roll = 0.0, pitch = 0.0, yaw = 0.0;
    tf2::Matrix3x3(q).getRPY(roll, pitch, yaw);
    *pose = {t.transform.translation.x, t.transform.translation.y, yaw};
    return std::isfinite(pose->x) && std::isfinite(pose->y) && std::isfinite(pose->theta);
  } catch (const tf2::TransformException&) {
    return false;
  }
}

SlamPipeline::Readiness SlamPipeline::check(const sensor_msgs::LaserScan& scan, double newest_s,
                                            std::string* reason) const {
  const double t_ref = referenceTime(scan);
  std::string error;
  if (tf_->canTransform(options_.odom_frame, options_.base_frame, toRosTime(t_ref), &error)) {
    return Readiness::kReady;
  }
  if (newest_s - t_ref > options_.scan_wait_s) {
    *reason = "no " + options_.odom_frame + " -> " + options_.base_frame + " transform at " +
              std::to_string(t_ref) + " s (" + error + ")";
    return Readiness::kDrop;
  }
  return Readiness::kWait;
}

void SlamPipeline::process(double now_s, bool flush,
                           const std::function<void(const ScanOutcome&)>& on_outcome) {
  while (!queue_.empty()) {
    const sensor_msgs::LaserScan& scan = queue_.front();
    // A sweep that began before the discontinuity was noticed may straddle it.
    const double t_first =
        scan.header.stamp.toSec() +
        std::min(0.0, (static_cast<double>(scan.ranges.size()) - 1.0) *
                          (std::isfinite(scan.time_increment) ? scan.time_increment : 0.0));
    ScanOutcome outcome;
    if (t_first <= discontinuity_until_s_) {
      outcome.frame_id = scan.header.frame_id;
      outcome.stamp_s = scan.header.stamp.toSec();
      outcome.dropped_reason = "odometry discontinuous before it (" + discontinuity_reason_ + ")";
    } else {
      std::string reason;
      const Readiness r = check(scan, flush ? 1e300 : now_s, &reason);
      if (r == Readiness::kReady && !flush && referenceTime(scan) > odom_vetted_until_s_) return;
      if (r == Readiness::kWait) return;
      if (r == Readiness::kDrop) {
        outcome.frame_id = scan.header.frame_id;
        outcome.stamp_s = scan.header.stamp.toSec();
        outcome.dropped_reason = reason;
      } else {
        outcome = run(scan);
      }
    }
    queue_.pop_front();
    if (on_outcome) on_outcome(outcome);
  }
}

ScanOutcome SlamPipeline::run(const sensor_msgs::LaserScan& msg) {
  const auto wall_start = std::chrono::steady_clock::now();
  ScanOutcome out;
  out.frame_id = msg.header.frame_id;

  mbot::slam::LaserScan scan;
  scan.stamp_s = msg.header.stamp.toSec();
  scan.angle_min = msg.angle_min;
  scan.angle_increment = msg.angle_increment;
  scan.time_increment = msg.time_increment;
  scan.range_min = msg.range_min;
  scan.range_max = msg.range_max;
  scan.ranges = msg.ranges;
  const double t_ref = mbot::slam::latestRayTime(scan);
  out.stamp_s = t_ref;

  if (scan.ranges.empty()) {
    out.dropped_reason = "empty scan (no ranges)";
    return out;
  }
  geometry_msgs::Transform mount_tf;
  std::string mount_error;
  if (!lookupMount(msg.header.frame_id, &mount_tf, &mount_error)) {
    out.dropped_reason = "no transform " + options_.base_frame + " -> '" + msg.header.frame_id +
                         "' (" + mount_error + ")";
    return out;
  }
  bool mirrored = false;
  const mbot::geometry::Pose2D mount = planarMount(mount_tf, &mirrored);
  if (mirrored) {
    scan.angle_min = -scan.angle_min;
    scan.angle_increment = -scan.angle_increment;
  }
  if (!lookupOdom(t_ref, &out.odom)) {
    out.dropped_reason = "no odometry at the scan's time";
    return out;
  }
  if (rebase_next_) {
    rebase_next_ = false;
    out.odometry_jump = true;
    out.odometry_jump_reason = discontinuity_reason_;
    out.odometry_step_followed = rebase(discontinuity_gap_s_, t_ref, out.odom);
  } else if (have_last_odom_ &&
             mbot::slam::isOdometryJump(options_.odom_jump, last_odom_t_s_, last_odom_, t_ref,
                                        out.odom, &out.odometry_jump_reason)) {
    out.odometry_jump = true;
    out.odometry_step_followed = rebase(t_ref - last_odom_t_s_, t_ref, out.odom);
  }
  have_last_odom_ = true;
  last_odom_t_s_ = t_ref;
  last_odom_ = out.odom;

  const mbot::slam::OdomHistory* history = nullptr;
  if (options_.scan.deskew && !out.odometry_jump && std::isfinite(scan.time_increment) &&
      scan.time_increment != 0.0) {
    history_.clear();
    const double span = (static_cast<double>(scan.ranges.size()) - 1.0) * scan.time_increment;
    const double t0 = std::min(scan.stamp_s, scan.stamp_s + span);
    const double t1 = std::max(scan.stamp_s, scan.stamp_s + span);
    mbot::geometry::Pose2D p;
    for (double t = t0; t < t1; t += kHistoryStepS) {
      if (lookupOdom(t, &p)) history_.push(t, p);
    }
    if (lookupOdom(t1, &p)) history_.push(t1, p);
    history = &history_;
  }
  out.preparation = preparer_.prepare(scan, mount, t_ref, history, &rays_);
  out.rays_skipped = rays_.rays_skipped;
  if (rays_.rays.empty()) {
    out.dropped_reason = "no usable ray (" + std::to_string(rays_.rays_skipped) + " skipped)";
    return out;
  }
  out.update = slam_.update(out.odom, rays_);
  out.processed = true;
  out.update_wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return out;
}

}  // namespace mbot_slam
