// A bounded, time-ordered buffer of odometry poses, answering "where was the body at time t"
// for scan de-skew (seed report: maps smear when the robot turns during a lidar sweep).
//
// Poses are base_link in the odom frame (m, rad), times in seconds on the same clock as the
// scans. Only relative motion between two times is meant to be used (between(at(t0), at(t1))),
// so the odom frame's drift does not matter.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "mbot_core/geometry/pose2d.h"

namespace mbot::slam {

struct OdomHistoryOptions {
  // Samples kept; pushing into a full buffer drops the oldest. >= 2. 2 s at 100 Hz.
  int capacity = 200;
  // at() also answers up to this far before the oldest / after the newest sample, extrapolating
  // the first / last segment at its constant velocity (a single sample is held). 0 = interpolate
  // only. In [0, 1] s; keep it near one odometry period so a scan whose last ray is slightly
  // newer than the last odometry message can still be de-skewed.
  double extrapolation_tolerance_s = 0.0;
  // A sample older than the newest by more than this is a clock jump (bag loop, simulator
  // restart): the history is cleared and restarts from it. A smaller step back, or the same
  // time, is an out-of-order sample and is rejected. > 0.
  double backwards_jump_reset_s = 1.0;

  // Empty when valid, else a message naming the first bad field (prefix + field name).
  std::string validate(const std::string& prefix = "") const;
};

enum class OdomPushResult {
  kAdded,               // appended (possibly dropping the oldest sample)
  kRestarted,           // time jumped back by more than backwards_jump_reset_s: cleared, then added
  kRejectedNonFinite,   // NaN/inf time or pose component: ignored
  kRejectedOutOfOrder,  // not newer than the newest sample (and no reset): ignored
};

struct OdomSample {
  double t_s = 0.0;
  geometry::Pose2D pose;  // base_link in odom
};

class OdomHistory {
 public:
  // `options` must be valid; throws std::invalid_argument with validate()'s message otherwise.
  explicit OdomHistory(const OdomHistoryOptions& options = OdomHistoryOptions());

  const OdomHistoryOptions& options() const { return options_; }

  // Adds the pose of base_link in odom at time t_s. Never throws; bad samples are reported by
  // the return value (the caller logs them) and leave the history unchanged.
  OdomPushResult push(double t_s, const geometry::Pose2D& pose_in_odom);

  // The pose at t_s: linear in x and y, along the shortest arc in theta, between the two
  // samples around t_s (the sample itself at a sample's exact time). Returns false and leaves
  // *pose_in_odom untouched when the history is empty, t_s is not finite, or t_s is outside
  // [oldest() - tol, newest() + tol] (tol = extrapolation_tolerance_s). `pose_in_odom` must not
  // be null.
  bool at(double t_s, geometry::Pose2D* pose_in_odom) const;
  // Whether at(t_s) would succeed.
  bool covers(double t_s) const;

  bool empty() const { return size_ == 0; }
  size_t size() const { return size_; }
  size_t capacity() const { return buffer_.size(); }
  // Times of the oldest and newest samples (s); NaN when empty.
  double oldest() const;
  double newest() const;
  // The i-th sample from the oldest (i < size()).
  const OdomSample& sample(size_t i) const { return buffer_[(head_ + i) % buffer_.size()]; }

  void clear();

 private:
  const OdomHistoryOptions options_;
  std::vector<OdomSample> buffer_;  // ring buffer of capacity samples, allocated once
  size_t head_ = 0;                 // index of the oldest sample
  size_t size_ = 0;
};

}  // namespace mbot::slam
