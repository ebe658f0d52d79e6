#include "mbot_core/sim/lidar.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mbot_core/common/random.h"

namespace mbot::sim {
namespace {

bool nonNegativeFinite(double v) { return std::isfinite(v) && v >= 0.0; }

}  // namespace

std::string LidarParams::validate(const std::string& p) const {
  if (!(std::isfinite(rate_hz) && rate_hz > 0.0 && rate_hz <= 100.0)) {
    return p + "rate_hz must be in (0, 100]";
  }
  if (rays_per_revolution < 3 || rays_per_revolution > 100000) {
    return p + "rays_per_revolution must be in [3, 100000]";
  }
  if (!(std::isfinite(range_min_m) && range_min_m >= 0.0)) {
    return p + "range_min_m must be finite and >= 0";
  }
  if (!(std::isfinite(range_max_m) && range_max_m > range_min_m)) {
    return p + "range_max_m must be finite and > range_min_m";
  }
  if (!nonNegativeFinite(range_noise_stddev_m)) {
    return p + "range_noise_stddev_m must be finite and >= 0";
  }
  if (!nonNegativeFinite(range_noise_fraction)) {
    return p + "range_noise_fraction must be finite and >= 0";
  }
  if (!(dropout_probability >= 0.0 && dropout_probability <= 1.0)) {
    return p + "dropout_probability must be in [0, 1]";
  }
  if (!std::isfinite(mount.x) || !std::isfinite(mount.y) || !std::isfinite(mount.theta)) {
    return p + "mount must be finite";
  }
  return "";
}

Lidar::Lidar(const LidarParams& params, double first_ray_time_s)
    : params_(params),
      first_ray_time_s_(first_ray_time_s),
      time_increment_s_(1.0 / (params.rate_hz * params.rays_per_revolution)) {}

double Lidar::angleMin() const { return -M_PI; }

double Lidar::angleIncrement() const { return 2.0 * M_PI / params_.rays_per_revolution; }

void Lidar::store(float range) {
  const int n = params_.rays_per_revolution;
  const int64_t index = next_ray_ % n;
  if (index == 0) {
    current_ = Scan();
    current_.stamp_s = rayTime(next_ray_);
    current_.angle_min = angleMin();
    current_.angle_increment = angleIncrement();
    current_.time_increment = time_increment_s_;
    current_.scan_time = scanTime();
    current_.range_min = params_.range_min_m;
    current_.range_max = params_.range_max_m;
    current_.ranges.reserve(static_cast<size_t>(n));
  }
  current_.ranges.push_back(range);
  ++next_ray_;
  if (index == n - 1) {
    if (done_.size() >= kMaxPendingScans) {
      done_.erase(done_.begin());
      ++dropped_scans_;
    }
    done_.push_back(std::move(current_));
    current_ = Scan();
  }
}

void Lidar::advance(double t0_s, double t1_s,
                    const std::function<geometry::Pose2D(double)>& pose_at, const World& world,
                    std::mt19937_64& rng) {
  const float inf = std::numeric_limits<float>::infinity();
  const int n = params_.rays_per_revolution;
  while (rayTime(next_ray_) <= t0_s) {
    ++skipped_rays_;
    store(inf);
  }
  while (rayTime(next_ray_) <= t1_s) {
    const double t = rayTime(next_ray_);
    const geometry::Pose2D laser = geometry::compose(pose_at(t), params_.mount);
    const double angle = laser.theta + angleMin() + (next_ray_ % n) * angleIncrement();
    float range = inf;
    const bool dropout =
        params_.dropout_probability > 0.0 && common::uniform01(rng) < params_.dropout_probability;
    if (!dropout) {
      const double truth = world.castRay(laser.x, laser.y, angle, params_.range_max_m);
      if (truth >= params_.range_min_m && truth < params_.range_max_m) {
        const double sigma = params_.range_noise_stddev_m + params_.range_noise_fraction * truth;
        double r = truth;
        if (sigma > 0.0) r += sigma * common::gaussian(rng);
        range = static_cast<float>(std::clamp(r, params_.range_min_m, params_.range_max_m));
      }
    }
    store(range);
  }
}

std::vector<Scan> Lidar::takeScans() {
  std::vector<Scan> out;
  out.swap(done_);
  return out;
}

}  // namespace mbot::sim
