// From sensor_msgs/LaserScan and tf to SlamSystem updates, shared by the node and the offline
// bag runner (which fills a tf2::BufferCore from the bag: no roscore, same code).
//
// A scan waits in a queue until the odometry tf (odom -> base_frame) covers its newest ray, then
// it is prepared (laser mounting pose from tf, de-skew from odometry sampled along the sweep)
// and handed to the SlamSystem with the odometry pose at its reference time (the newest ray's
// time). Scans that wait longer than scan_wait_s, or that cannot be used (no laser transform,
// empty, bad geometry), are dropped with a reason; nothing here throws on bad data.
#pragma once

#include <sensor_msgs/LaserScan.h>
#include <tf2/buffer_core.h>

#include <deque>
#include <functional>
#include <memory>
#include <string>

#include "mbot_core/slam/odom_history.h"
#include "mbot_core/slam/scan_preparation.h"
#include "mbot_core/slam/slam_system.h"
#include "mbot_slam/slam_params.h"

namespace mbot_slam {

struct ScanOutcome {
  bool processed = false;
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

  // Queues a scan (a copy is kept).
  void addScan(const sensor_msgs::LaserScan& scan);
  // Processes the queued scans, oldest first, whose odometry is available; a scan still waiting
  // after now_s - its newest ray > scan_wait_s is dropped. With flush, every queued scan is
  // processed or dropped now. Calls `on_outcome` for each processed or dropped scan.
  void process(double now_s, bool flush, const std::function<void(const ScanOutcome&)>& on_outcome);
  size_t queued() const { return queue_.size(); }

  // Live parameter changes (dynamic_reconfigure); false with *error when invalid.
  bool setTunableOptions(const SlamNodeOptions& options, std::string* error);

 private:
  enum class Readiness { kReady, kWait, kDrop };
  Readiness check(const sensor_msgs::LaserScan& scan, double newest_s, std::string* reason) const;
  ScanOutcome run(const sensor_msgs::LaserScan& scan);
  bool lookupOdom(double t_s, mbot::geometry::Pose2D* pose) const;

  SlamNodeOptions options_;
  const tf2::BufferCore* tf_;
  mbot::slam::SlamSystem slam_;
  mbot::slam::ScanPreparer preparer_;
  mbot::slam::OdomHistory history_;
  mbot::slam::LaserRays rays_;
  std::deque<sensor_msgs::LaserScan> queue_;
};

// The laser's pose in base_frame projected to the plane. A laser mounted upside down (its z
// axis pointing down) sees the world mirrored: *mirrored is set and the bearings must be
// negated before the mounting yaw is applied.
mbot::geometry::Pose2D planarMount(const geometry_msgs::Transform& base_to_laser, bool* mirrored);

}  // namespace mbot_slam
