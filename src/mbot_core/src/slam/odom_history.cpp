#include "mbot_core/slam/odom_history.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "mbot_core/geometry/angles.h"

namespace mbot::slam {
namespace {

bool finitePose(const geometry::Pose2D& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta);
}

// The pose a fraction f of the way from a to b (f outside [0, 1] extrapolates).
geometry::Pose2D lerp(const geometry::Pose2D& a, const geometry::Pose2D& b, double f) {
  return {a.x + f * (b.x - a.x), a.y + f * (b.y - a.y),
          geometry::wrapAngle(a.theta + f * geometry::angleDiff(b.theta, a.theta))};
}

}  // namespace

std::string OdomHistoryOptions::validate(const std::string& prefix) const {
  if (capacity < 2 || capacity > 1000000) return prefix + "capacity must be in [2, 1000000]";
  if (!(extrapolation_tolerance_s >= 0.0 && extrapolation_tolerance_s <= 1.0)) {
    return prefix + "extrapolation_tolerance_s must be in [0, 1]";
  }
  if (!(std::isfinite(backwards_jump_reset_s) && backwards_jump_reset_s > 0.0)) {
    return prefix + "backwards_jump_reset_s must be finite and > 0";
  }
  return "";
}

OdomHistory::OdomHistory(const OdomHistoryOptions& options) : options_(options) {
  const std::string error = options_.validate("OdomHistoryOptions.");
  if (!error.empty()) throw std::invalid_argument(error);
  buffer_.resize(static_cast<size_t>(options_.capacity));
}

OdomPushResult OdomHistory::push(double t_s, const geometry::Pose2D& pose_in_odom) {
  if (!std::isfinite(t_s) || !finitePose(pose_in_odom)) return OdomPushResult::kRejectedNonFinite;
  OdomPushResult result = OdomPushResult::kAdded;
  if (!empty() && !(t_s > newest())) {
    if (newest() - t_s <= options_.backwards_jump_reset_s) {
      return OdomPushResult::kRejectedOutOfOrder;
    }
    clear();
    result = OdomPushResult::kRestarted;
  }
  const OdomSample s{t_s,
                     {pose_in_odom.x, pose_in_odom.y, geometry::wrapAngle(pose_in_odom.theta)}};
  if (size_ < buffer_.size()) {
    buffer_[(head_ + size_) % buffer_.size()] = s;
    ++size_;
  } else {  // full: overwrite the oldest
    buffer_[head_] = s;
    head_ = (head_ + 1) % buffer_.size();
  }
  return result;
}

double OdomHistory::oldest() const {
  return empty() ? std::numeric_limits<double>::quiet_NaN() : sample(0).t_s;
}

double OdomHistory::newest() const {
  return empty() ? std::numeric_limits<double>::quiet_NaN() : sample(size_ - 1).t_s;
}

bool OdomHistory::covers(double t_s) const {
  const double tol = options_.extrapolation_tolerance_s;
  return !empty() && std::isfinite(t_s) && t_s >= oldest() - tol && t_s <= newest() + tol;
}

bool OdomHistory::at(double t_s, geometry::Pose2D* pose_in_odom) const {
  if (!covers(t_s)) return false;
  if (size_ == 1) {
    *pose_in_odom = sample(0).pose;
    return true;
  }
  // Segment [lo, lo + 1] holding t_s: binary search for the last sample with time <= t_s,
  // clamped so that times before the oldest / after the newest use the end segments.
  size_t lo = 0;
  size_t hi = size_ - 1;  // invariant (inside the range): sample(lo).t_s <= t_s < sample(hi).t_s
  if (t_s >= sample(hi).t_s) {
    lo = hi - 1;
  } else if (t_s > sample(0).t_s) {
    while (hi - lo > 1) {
      const size_t mid = lo + (hi - lo) / 2;
      if (sample(mid).t_s <= t_s) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
  }
  const OdomSample& a = sample(lo);
  const OdomSample& b = sample(lo + 1);
  // Exact sample times return the sample itself (no rounding from f = 0 or 1).
  if (t_s == a.t_s) {
    *pose_in_odom = a.pose;
  } else if (t_s == b.t_s) {
    *pose_in_odom = b.pose;
  } else {
    *pose_in_odom = lerp(a.pose, b.pose, (t_s - a.t_s) / (b.t_s - a.t_s));
  }
  return true;
}

void OdomHistory::clear() {
  head_ = 0;
  size_ = 0;
}

}  // namespace mbot::slam
