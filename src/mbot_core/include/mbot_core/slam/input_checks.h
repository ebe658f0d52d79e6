// Rules for the untrusted inputs of SLAM: the timing of a scan, the clock, and the odometry it is
// paired with. Each check names the field and the value it refused; nothing here reads a clock
// (now_s is passed in) or throws on bad data.
#pragma once

#include <cstddef>
#include <string>

#include "mbot_core/geometry/pose2d.h"

namespace mbot::slam {

struct ScanAdmissionOptions {
  // A scan whose first ray is stamped later than now + max_future_s, or whose newest ray is
  // later than now + max_future_s + max_sweep_s, is dropped (a far-future stamp must not make
  // the queue wait on odometry that will never come).
  double max_future_s = 0.5;
  // A scan stamped earlier than now - max_age_s is dropped (odometry that old may be gone from
  // the tf buffer; a stamp of 0 or from another clock is caught here).
  double max_age_s = 2.0;
  // Sweep duration |(n - 1) * time_increment| at most max_sweep_s, and at most
  // max_sweep_scan_time_ratio * scan_time when the scan gives a positive scan_time.
  double max_sweep_s = 1.0;
  double max_sweep_scan_time_ratio = 2.0;
  // Ray count bound (an RPLidar A1 gives 360-1450; 100 000 rays would stall the filter).
  int max_rays = 8192;

  // Empty when valid, else a message naming the first bad field (prefix + field name).
  std::string validate(const std::string& prefix = "") const;
};

enum class ScanVerdict {
  kAccept,
  kBadStamp,      // zero, negative or not finite
  kFuture,        // beyond now + max_future_s
  kTooOld,        // before now - max_age_s
  kNotMonotonic,  // older than the previous accepted scan
  kBadTiming,     // time_increment / scan_time not finite, sweep too long
  kBadSize,       // no ray, or more than max_rays
};

struct ScanAdmission {
  ScanVerdict verdict = ScanVerdict::kAccept;
  std::string reason;  // names the field and the value when not accepted
  bool accepted() const { return verdict == ScanVerdict::kAccept; }
};

// Checks a scan's header against the clock. `previous_stamp_s` is the stamp of the last
// accepted scan (<= 0: none). A scan with the same stamp as the previous one is a duplicate and
// is refused as kNotMonotonic.
ScanAdmission admitScan(const ScanAdmissionOptions& options, double stamp_s, size_t num_rays,
                        double time_increment_s, double scan_time_s, double now_s,
                        double previous_stamp_s);

// Detects the clock itself jumping back (a looped bag on simulated time, a restarted simulator):
// the evidence that justifies restarting SLAM. One message carrying an old stamp is not.
class ClockWatch {
 public:
  explicit ClockWatch(double tolerance_s = 1.0) : tolerance_s_(tolerance_s) {}
  // True when now_s is more than tolerance_s before the latest time seen; the watch then starts
  // again from now_s. Non-finite times are ignored (false).
  bool jumpedBack(double now_s);
  void reset() { have_ = false; }

 private:
  double tolerance_s_;
  bool have_ = false;
  double latest_s_ = 0.0;
};

struct OdometryJumpOptions {
  // Odometry moving faster than this between two scans is not motion but a discontinuity: a
  // restarted odometry node (its frame back at 0), or a glitch. The MBot Classic drives at most
  // ~0.8 m/s and turns at most ~9 rad/s.
  double max_speed_m_s = 1.5;
  double max_rate_rad_s = 12.0;
  // Allowed on top of speed * dt (timing jitter, one late odometry sample).
  double margin_m = 0.05;
  double margin_rad = 0.1;
  // A silence longer than this in the odometry stream is a discontinuity: a restarted odometry
  // resumes at its own origin (anywhere, at any heading), a stalled one after motion nothing
  // measured; SLAM then relocalizes against its map. Process restarts take 0.4 s and more.
  double max_gap_s = 0.2;

  std::string validate(const std::string& prefix = "") const;
};

// True (with *why naming the step) when the odometry from (t0_s, p0) to (t1_s, p1) moved
// implausibly, or a pose or time is not finite. dt = |t1 - t0|.
bool isOdometryJump(const OdometryJumpOptions& options, double t0_s, const geometry::Pose2D& p0,
                    double t1_s, const geometry::Pose2D& p1, std::string* why);

// Watches the odometry stream sample by sample (every odom -> base_link tf as it arrives: a poll
// of the newest one cannot tell a silence of the odometry from a stall of the poller) for
// discontinuities: time going back by more than max_gap_s, a silence longer than max_gap_s, or
// a step faster than the robot can move (isOdometryJump). A sample at most max_gap_s older than
// the newest is late, not a break: ignored.
class OdometryWatch {
 public:
  explicit OdometryWatch(const OdometryJumpOptions& options) : options_(options) {}
  // The next sample. True (with *why) when the stream was discontinuous since the newest one
  // before it; the same sample again, or a late one, is no news (false).
  bool discontinuity(double stamp_s, const geometry::Pose2D& pose, std::string* why);
  void reset() { have_ = false; }
  // The time between the two samples of the last discontinuity (how long the motion went
  // unmeasured).
  double lastGapS() const { return last_gap_s_; }

 private:
  OdometryJumpOptions options_;
  double last_gap_s_ = 0.0;
  bool have_ = false;
  double stamp_s_ = 0.0;
  geometry::Pose2D pose_;
};

}  // namespace mbot::slam
