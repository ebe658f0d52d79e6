#include "mbot_core/slam/input_checks.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "mbot_core/geometry/angles.h"

namespace mbot::slam {
namespace {

ScanAdmission refuse(ScanVerdict verdict, const std::string& reason) {
  ScanAdmission a;
  a.verdict = verdict;
  a.reason = reason;
  return a;
}

std::string num(double v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}

bool finitePose(const geometry::Pose2D& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta);
}

}  // namespace

std::string ScanAdmissionOptions::validate(const std::string& prefix) const {
  if (!(max_future_s >= 0.0 && std::isfinite(max_future_s)))
    return prefix + "max_future_s must be >= 0";
  if (!(max_age_s > 0.0 && std::isfinite(max_age_s))) return prefix + "max_age_s must be > 0";
  if (!(max_sweep_s > 0.0 && std::isfinite(max_sweep_s))) return prefix + "max_sweep_s must be > 0";
  if (!(max_sweep_scan_time_ratio >= 1.0 && std::isfinite(max_sweep_scan_time_ratio))) {
    return prefix + "max_sweep_scan_time_ratio must be >= 1";
  }
  if (max_rays < 1) return prefix + "max_rays must be >= 1";
  return "";
}

ScanAdmission admitScan(const ScanAdmissionOptions& o, double stamp_s, size_t num_rays,
                        double time_increment_s, double scan_time_s, double now_s,
                        double previous_stamp_s) {
  if (!std::isfinite(stamp_s) || stamp_s <= 0.0) {
    return refuse(ScanVerdict::kBadStamp, "header.stamp " + num(stamp_s) + " s is not a time");
  }
  if (num_rays == 0) return refuse(ScanVerdict::kBadSize, "ranges is empty");
  if (num_rays > static_cast<size_t>(o.max_rays)) {
    return refuse(ScanVerdict::kBadSize, "ranges has " + std::to_string(num_rays) +
                                             " rays (max_rays " + std::to_string(o.max_rays) + ")");
  }
  if (!std::isfinite(time_increment_s)) {
    return refuse(ScanVerdict::kBadTiming, "time_increment " + num(time_increment_s) + " s");
  }
  if (!std::isfinite(scan_time_s) || scan_time_s < 0.0) {
    return refuse(ScanVerdict::kBadTiming, "scan_time " + num(scan_time_s) + " s");
  }
  const double sweep_s = std::fabs(time_increment_s) * (static_cast<double>(num_rays) - 1.0);
  double max_sweep = o.max_sweep_s;
  if (scan_time_s > 0.0) max_sweep = std::min(max_sweep, o.max_sweep_scan_time_ratio * scan_time_s);
  if (sweep_s > max_sweep) {
    return refuse(ScanVerdict::kBadTiming, "sweep (n - 1) * time_increment = " + num(sweep_s) +
                                               " s (time_increment " + num(time_increment_s) +
                                               " s, scan_time " + num(scan_time_s) +
                                               " s) exceeds " + num(max_sweep) + " s");
  }
  if (std::isfinite(now_s)) {
    if (stamp_s > now_s + o.max_future_s) {
      return refuse(ScanVerdict::kFuture,
                    "header.stamp " + num(stamp_s) + " s is " + num(stamp_s - now_s) +
                        " s ahead of now (max_future_s " + num(o.max_future_s) + ")");
    }
    if (stamp_s < now_s - o.max_age_s) {
      return refuse(ScanVerdict::kTooOld, "header.stamp " + num(stamp_s) + " s is " +
                                              num(now_s - stamp_s) + " s old (max_age_s " +
                                              num(o.max_age_s) + ")");
    }
  }
  if (previous_stamp_s > 0.0 && stamp_s <= previous_stamp_s) {
    return refuse(ScanVerdict::kNotMonotonic, "header.stamp " + num(stamp_s) +
                                                  " s is not after the previous scan's " +
                                                  num(previous_stamp_s) + " s");
  }
  return ScanAdmission{};
}

bool ClockWatch::jumpedBack(double now_s) {
  if (!std::isfinite(now_s)) return false;
  if (have_ && now_s < latest_s_ - tolerance_s_) {
    latest_s_ = now_s;
    return true;
  }
  if (!have_ || now_s > latest_s_) latest_s_ = now_s;
  have_ = true;
  return false;
}

std::string OdometryJumpOptions::validate(const std::string& prefix) const {
  if (!(max_speed_m_s > 0.0 && std::isfinite(max_speed_m_s)))
    return prefix + "max_speed_m_s must be > 0";
  if (!(max_rate_rad_s > 0.0 && std::isfinite(max_rate_rad_s))) {
    return prefix + "max_rate_rad_s must be > 0";
  }
  if (!(margin_m >= 0.0 && std::isfinite(margin_m))) return prefix + "margin_m must be >= 0";
  if (!(margin_rad >= 0.0 && std::isfinite(margin_rad))) return prefix + "margin_rad must be >= 0";
  if (!(max_gap_s > 0.0 && std::isfinite(max_gap_s))) return prefix + "max_gap_s must be > 0";
  return "";
}

bool isOdometryJump(const OdometryJumpOptions& o, double t0_s, const geometry::Pose2D& p0,
                    double t1_s, const geometry::Pose2D& p1, std::string* why) {
  if (!std::isfinite(t0_s) || !std::isfinite(t1_s) || !finitePose(p0) || !finitePose(p1)) {
    if (why) *why = "odometry pose or time not finite";
    return true;
  }
  const double dt = std::fabs(t1_s - t0_s);
  const double d = std::hypot(p1.x - p0.x, p1.y - p0.y);
  const double a = std::fabs(geometry::wrapAngle(p1.theta - p0.theta));
  const double max_d = o.max_speed_m_s * dt + o.margin_m;
  const double max_a = o.max_rate_rad_s * dt + o.margin_rad;
  if (d <= max_d && a <= max_a) return false;
  if (why) {
    std::ostringstream s;
    s.precision(4);
    s << "odometry moved " << d << " m and " << a << " rad in " << dt << " s (at most " << max_d
      << " m, " << max_a << " rad): from (" << p0.x << ", " << p0.y << ", " << p0.theta << ") to ("
      << p1.x << ", " << p1.y << ", " << p1.theta << ")";
    *why = s.str();
  }
  return true;
}

bool OdometryWatch::discontinuity(double stamp_s, const geometry::Pose2D& pose, std::string* why) {
  if (!std::isfinite(stamp_s) || !finitePose(pose)) return false;  // tf never holds those
  if (!have_) {
    have_ = true;
    stamp_s_ = stamp_s;
    pose_ = pose;
    return false;
  }
  if (stamp_s == stamp_s_) return false;
  // A late sample (a burst reordered on its way, a clock offset re-estimated upstream: both in
  // the MBot's own recordings): tf sorts it in; it neither breaks nor resumes the stream.
  if (stamp_s < stamp_s_ && stamp_s_ - stamp_s <= options_.max_gap_s) return false;
  bool jump = false;
  std::string reason;
  if (stamp_s < stamp_s_) {
    jump = true;
    reason = "odometry time went back from " + num(stamp_s_) + " to " + num(stamp_s) + " s";
  } else if (stamp_s - stamp_s_ > options_.max_gap_s) {
    // Nothing measured the motion across a silence, and a restarted odometry resumes at its own
    // origin, which may be anywhere from a few centimetres to metres from the old pose, at any
    // heading: no step bound can tell the two apart, so every silence is a discontinuity.
    jump = true;
    reason = "no odometry for " + num(stamp_s - stamp_s_) + " s (max_gap_s " +
             num(options_.max_gap_s) + "): restarted or stalled";
  } else {
    jump = isOdometryJump(options_, stamp_s_, pose_, stamp_s, pose, &reason);
  }
  if (jump) last_gap_s_ = std::fabs(stamp_s - stamp_s_);
  stamp_s_ = stamp_s;
  pose_ = pose;
  if (jump && why) *why = reason;
  return jump;
}

}  // namespace mbot::slam
