// From sensor_msgs/LaserScan and tf to SlamSystem updates, shared by the node and the offline
// bag runner (which fills a tf2::BufferCore from the bag: no roscore, same code).
//
// A scan waits in a queue until the odometry tf (odom -> base_frame) covers its newest ray, then
// it is prepared (laser mounting pose from tf, de-skew from odometry sampled along the sweep)
// and handed to the SlamSystem with the odometry pose at its reference time (the newest ray's
// time). Scans are checked before they are queued (stamp against the clock, monotonic stamps,
// sweep duration, ray count: mbot_core/slam/input_checks.h), the queue is bounded, and scans
// that wait longer than scan_wait_s, or that cannot be used (no laser transform, empty, bad
// geometry), are dropped with a reason; nothing here throws on bad data. An odometry step
// faster than the robot can move (a restarted odometry node) rebases the SLAM odometry.
#pragma once

#include <sensor_msgs/LaserScan.h>
#include <tf2/buffer_core.h>

#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>

#include "mbot_core/slam/odom_history.h"
#include "mbot_core/slam/scan_preparation.h"
#include "mbot_core/slam/slam_system.h"
#include "mbot_slam/slam_params.h"

namespace mbot_slam {

struct ScanOutcome {
  bool processed = false;
  bool odometry_jump = false;  // the odometry jumped before this scan: rebased (reason below)
  std::string odometry_jump_reason;
  // The odometry's step across the jump is one the robot can make in that time
  // (odom_rebase_speed_m_s, odom_rebase_rate_rad_s): half the rebased cloud follows it.
  bool odometry_step_followed = false;
  std::string dropped_reason;  // when not processed
  std::string frame_id;
  double stamp_s = 0.0;         // the reference time (newest ray)
  mbot::geometry::Pose2D odom;  // base in odom at stamp_s
  mbot::slam::SlamUpdate update;
  mbot::slam::ScanPreparationStats preparation;
  int rays_skipped = 0;
  double update_wall_s = 0.0;  // preparation + SLAM update, wall clock
};

class SlamPipeline {
 public:
  // `options` must have been finalize()d. `tf` must outlive the pipeline.
  SlamPipeline(const SlamNodeOptions& options, const tf2::BufferCore* tf);

  mbot::slam::SlamSystem& slam() { return slam_; }
  const mbot::slam::SlamSystem& slam() const { return slam_; }
  const SlamNodeOptions& options() const { return options_; }

  // Checks a scan against the admission rules (the clock is now_s; NaN when there is none, as
  // offline) and queues a copy. A refused scan is not queued: the result says why. When the
  // queue is full its oldest scan is dropped (counted in droppedFromQueue()).
  mbot::slam::ScanAdmission addScan(const sensor_msgs::LaserScan& scan, double now_s);
  // Forgets the queued scans and the admission and odometry history (a time reset).
  void clearQueue();
  // The odometry was discontinuous up to up_to_s (its newest sample when that was noticed: a
  // restarted odometry node, a stall): scans whose first ray is not later are dropped (tf
  // would interpolate them across the break), and the next scan rebases the SLAM odometry.
  // gap_s: how long the motion went unmeasured; the rebased cloud is spread for what the robot
  // can do in that time (odom_rebase_speed_m_s, odom_rebase_rate_rad_s). When the odometry's
  // step across it is one the robot can make in that time, half the cloud follows that step
  // instead (the odometry node may have measured it: a respawned driver, a stall).
  void markOdometryDiscontinuity(double up_to_s, double gap_s, const std::string& reason);
  // Scans whose newest ray is later than this wait (not dropped while their odometry is in tf;
  // flush ignores it): the node's odometry watch has not yet seen the samples they would be
  // interpolated from. +inf (the default, offline): no gate.
  void setOdometryVettedUntil(double t_s) { odom_vetted_until_s_ = t_s; }
  uint64_t droppedFromQueue() const { return dropped_from_queue_; }
  // Processes the queued scans, oldest first, whose odometry is available; a scan still waiting
  // after now_s - its newest ray > scan_wait_s is dropped. With flush, every queued scan is
  // processed or dropped now. Calls `on_outcome` for each processed or dropped scan.
  void process(double now_s, bool flush, const std::function<void(const ScanOutcome&)>& on_outcome);
  size_t queued() const { return queue_.size(); }
  // The prepared rays (body frame at the reference time) of the scan last given to the SLAM:
  // during on_outcome, those of the processed scan it reports.
  const mbot::common::LaserRays& lastRays() const { return rays_; }

  // Live parameter changes (dynamic_reconfigure); false with *error when invalid.
  bool setTunableOptions(const SlamNodeOptions& options, std::string* error);

 private:
  enum class Readiness { kReady, kWait, kDrop };
  Readiness check(const sensor_msgs::LaserScan& scan, double newest_s, std::string* reason) const;
  ScanOutcome run(const sensor_msgs::LaserScan& scan);
  bool lookupOdom(double t_s, mbot::geometry::Pose2D* pose) const;
  bool lookupMount(const std::string& frame_id, geometry_msgs::Transform* mount,
                   std::string* error);

  SlamNodeOptions options_;
  const tf2::BufferCore* tf_;
  mbot::slam::SlamSystem slam_;
  mbot::slam::ScanPreparer preparer_;
  mbot::slam::OdomHistory history_;
  mbot::common::LaserRays rays_;
  std::deque<sensor_msgs::LaserScan> queue_;
  double last_admitted_stamp_s_ = 0.0;
  uint64_t dropped_from_queue_ = 0;
  bool rebase_next_ = false;
  double discontinuity_gap_s_ = 0.0;
  // Returns whether half the cloud follows the odometry's step (ScanOutcome).
  bool rebase(double gap_s, double t_ref, const mbot::geometry::Pose2D& odom);
  double discontinuity_until_s_ = -1.0;
  double odom_vetted_until_s_ = std::numeric_limits<double>::infinity();
  std::string discontinuity_reason_;
  bool have_last_odom_ = false;
  double last_odom_t_s_ = 0.0;
  mbot::geometry::Pose2D last_odom_;
  // Laser mounts seen (static in practice): kept when tf forgets them (a cleared buffer).
  std::map<std::string, geometry_msgs::Transform> mounts_;
};

// The laser's pose in base_frame projected to the plane. A laser mounted upside down (its z
// axis pointing down) sees the world mirrored: *mirrored is set and the bearings must be
// negated before the mounting yaw is applied.
mbot::geometry::Pose2D planarMount(const geometry_msgs::Transform& base_to_laser, bool* mirrored);

}  // namespace mbot_slam
