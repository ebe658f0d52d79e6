#include "mbot_core/slam/action_model.h"

#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "mbot_core/common/random.h"
#include "mbot_core/geometry/angles.h"
#include "sincos.h"

namespace mbot::slam {
namespace {

bool finiteNonNegative(double v) { return std::isfinite(v) && v >= 0.0; }

bool finitePose(const geometry::Pose2D& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta);
}

}  // namespace

std::string ActionModelOptions::validate(const std::string& prefix) const {
  if (!finiteNonNegative(k1)) return prefix + "k1 must be finite and >= 0";
  if (!finiteNonNegative(k2)) return prefix + "k2 must be finite and >= 0";
  if (!finiteNonNegative(min_dist_m)) return prefix + "min_dist_m must be finite and >= 0";
  if (!finiteNonNegative(min_theta_rad)) return prefix + "min_theta_rad must be finite and >= 0";
  if (!finiteNonNegative(min_std_xy_m)) return prefix + "min_std_xy_m must be finite and >= 0";
  if (!finiteNonNegative(min_std_theta_rad)) {
    return prefix + "min_std_theta_rad must be finite and >= 0";
  }
  return "";
}

ActionModel::ActionModel(const ActionModelOptions& options) : options_(options) {
  const std::string error = options_.validate("ActionModelOptions.");
  if (!error.empty()) throw std::invalid_argument(error);
}

MotionIncrement ActionModel::decompose(const geometry::Pose2D& from, const geometry::Pose2D& to,
                                       double min_dist_for_alpha_m) {
  const double dx = to.x - from.x;
  const double dy = to.y - from.y;
  MotionIncrement inc;
  inc.dtheta_rad = geometry::angleDiff(to.theta, from.theta);
  inc.ds_m = std::hypot(dx, dy);
  if (inc.ds_m < min_dist_for_alpha_m || inc.ds_m == 0.0) return inc;
  inc.alpha_rad = geometry::angleDiff(std::atan2(dy, dx), from.theta);
  if (std::abs(inc.alpha_rad) > M_PI / 2.0) {
    // Backing up: the motion is along the reversed heading.
    inc.alpha_rad = geometry::wrapAngle(inc.alpha_rad + M_PI);
    inc.ds_m = -inc.ds_m;
  }
  return inc;
}

bool ActionModel::updateOdometry(const geometry::Pose2D& odom) {
  increment_ = MotionIncrement{};
  if (!finitePose(odom)) return false;
  if (!initialized_) {
    initialized_ = true;
    last_applied_ = odom;
    return false;
  }
  const MotionIncrement inc = decompose(last_applied_, odom, options_.min_dist_m);
  if (std::abs(inc.ds_m) < options_.min_dist_m &&
      std::abs(inc.dtheta_rad) < options_.min_theta_rad) {
    return false;  // too small: keep accumulating against last_applied_
  }
  increment_ = inc;
  last_applied_ = odom;
  return true;
}

geometry::Pose2D ActionModel::sample(const geometry::Pose2D& particle, std::mt19937_64& rng) const {
  return sample(particle, increment_, rng);
}

geometry::Pose2D ActionModel::sample(const geometry::Pose2D& particle, const MotionIncrement& inc,
                                     std::mt19937_64& rng) const {
  const double rot2 = geometry::angleDiff(inc.dtheta_rad, inc.alpha_rad);
  const double min_var_theta = options_.min_std_theta_rad * options_.min_std_theta_rad;
  const double min_var_xy = options_.min_std_xy_m * options_.min_std_xy_m;
  // Eq. 7, with N(0, k|x|) read as variance k|x|.
  const double e1 =
      std::sqrt(options_.k1 * std::abs(inc.alpha_rad) + min_var_theta) * common::gaussian(rng);
  const double e2 =
      std::sqrt(options_.k2 * std::abs(inc.ds_m) + min_var_xy) * common::gaussian(rng);
  const double e3 = std::sqrt(options_.k1 * std::abs(rot2) + min_var_theta) * common::gaussian(rng);
  // Eq. 8.
  const double heading = particle.theta + inc.alpha_rad + e1;
  const double ds = inc.ds_m + e2;
  return {particle.x + ds * std::cos(heading), particle.y + ds * std::sin(heading),
          geometry::wrapAngle(particle.theta + inc.dtheta_rad + e1 + e3)};
}

namespace {

// A pair of independent standard normals (Marsaglia's polar method: a point uniform in the unit
// disc by rejection, about 1.27 tries; one log, one sqrt and no trigonometry per two normals,
// where common::gaussian() spends a log, a sqrt and a cos per normal).
inline void gaussianPair(std::mt19937_64& rng, double* a, double* b) {
  // Both coordinates from one 64-bit draw (32 bits each, centred on the 2^-32 grid so the
  // square is symmetric about 0).
  constexpr double kScale = 2.0 / 4294967296.0;  // 2^-31
  double x = 0.0, y = 0.0, r2 = 0.0;
  do {
    const uint64_t bits = rng();
    x = (static_cast<double>(bits >> 32) + 0.5) * kScale - 1.0;
    y = (static_cast<double>(bits & 0xffffffffu) + 0.5) * kScale - 1.0;
    r2 = x * x + y * y;
  } while (r2 >= 1.0);
  const double f = std::sqrt(-2.0 * std::log(r2) / r2);
  *a = x * f;
  *b = y * f;
}

// geometry::wrapAngle() with its result for angles already in (-pi, pi] (the common case: a
// wrapped heading plus a small increment) taken without the remainder() call; same values.
inline double wrapFast(double a) { return a > -M_PI && a <= M_PI ? a : geometry::wrapAngle(a); }

}  // namespace

void ActionModel::apply(ParticleVector* particles, std::mt19937_64& rng) const {
  // sample() per particle with the per-update terms hoisted and the three normals of each
  // particle drawn in pairs (three pairs per two particles).
  const MotionIncrement& inc = increment_;
  const double rot2 = geometry::angleDiff(inc.dtheta_rad, inc.alpha_rad);
  const double min_var_theta = options_.min_std_theta_rad * options_.min_std_theta_rad;
  const double min_var_xy = options_.min_std_xy_m * options_.min_std_xy_m;
  const double sd1 = std::sqrt(options_.k1 * std::abs(inc.alpha_rad) + min_var_theta);
  const double sd2 = std::sqrt(options_.k2 * std::abs(inc.ds_m) + min_var_xy);
  const double sd3 = std::sqrt(options_.k1 * std::abs(rot2) + min_var_theta);
  auto move = [&](geometry::Pose2D* p, double n1, double n2, double n3) {
    const double e1 = sd1 * n1;
    const double e3 = sd3 * n3;
    const double heading = p->theta + inc.alpha_rad + e1;
    const double ds = inc.ds_m + sd2 * n2;
    double sh = 0.0, ch = 0.0;
    detail::sinCos(heading, &sh, &ch);
    *p = {p->x + ds * ch, p->y + ds * sh, wrapFast(p->theta + inc.dtheta_rad + e1 + e3)};
  };
  const size_t n = particles->size();
  Particle* ps = particles->data();
  size_t i = 0;
  double g[6];
  for (; i + 2 <= n; i += 2) {
    gaussianPair(rng, &g[0], &g[1]);
    gaussianPair(rng, &g[2], &g[3]);
    gaussianPair(rng, &g[4], &g[5]);
    move(&ps[i].pose, g[0], g[1], g[2]);
    move(&ps[i + 1].pose, g[3], g[4], g[5]);
  }
  if (i < n) {
    gaussianPair(rng, &g[0], &g[1]);
    gaussianPair(rng, &g[2], &g[3]);
    move(&ps[i].pose, g[0], g[1], g[2]);
  }
}

void ActionModel::reset() {
  initialized_ = false;
  last_applied_ = geometry::Pose2D{};
  increment_ = MotionIncrement{};
}

}  // namespace mbot::slam
