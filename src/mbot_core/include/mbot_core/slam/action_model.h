// Odometry action model of the seed report (II-B-2a, Eq. 7-8, Table VI): rotate-translate-rotate
// decomposition of the odometry increment with noise whose variance grows with the motion.
//
//   alpha = atan2(dy, dx) - theta_prev       (first rotation)
//   ds    = sqrt(dx^2 + dy^2)                (translation; negative when driving backwards)
//   dtheta = theta - theta_prev              (total rotation)
//   e1 ~ N(0, k1 |alpha|), e2 ~ N(0, k2 |ds|), e3 ~ N(0, k1 |dtheta - alpha|)
//   x' = x + (ds + e2) cos(theta + alpha + e1)
//   y' = y + (ds + e2) sin(theta + alpha + e1)
//   theta' = theta + dtheta + e1 + e3
//
// N(0, k|x|) is read as VARIANCE k|x| (standard deviation sqrt(k |x|)), as the BotLab template
// does. The gates min_dist_m / min_theta_rad decide when an odometry increment is large enough to
// be applied; smaller increments keep accumulating against the last applied odometry pose.
#pragma once

#include <random>
#include <string>

#include "mbot_core/geometry/pose2d.h"
#include "mbot_core/slam/particle.h"

namespace mbot::slam {

struct ActionModelOptions {
  // Table VI of the seed report. The report's text says k1 = 0.0005 but its Table VI (the tuned
  // values) says 0.005; we use the table.
  double k1 = 0.005;  // rotation noise variance per radian of rotation (rad^2 / rad), >= 0
  double k2 = 0.001;  // translation noise variance per metre of translation (m^2 / m), >= 0
  // An increment is applied when |ds| >= min_dist_m or |dtheta| >= min_theta_rad (both >= 0).
  double min_dist_m = 0.00025;
  double min_theta_rad = 0.002;
  // Noise floor added in quadrature to every applied increment: translation std
  // sqrt(k2 |ds| + min_std_xy_m^2), each rotation's std sqrt(k1 |rot| + min_std_theta_rad^2).
  // Not in the seed (0 reproduces it), on by default: the seed's model adds no heading and no
  // lateral noise on a straight drive (alpha = dtheta = 0) and no position noise on a turn on
  // the spot, so the cloud collapses onto a few particles it cannot move away from. In the
  // tracking test (0.3 m / 0.3 rad initial error, 1000 particles, 20 seeds) 11/20 runs end
  // within 5 cm with 0, 20/20 with 0.003.
  double min_std_xy_m = 0.003;
  double min_std_theta_rad = 0.003;

  // Empty when valid, else a message naming the first bad field (prefix + field name).
  std::string validate(const std::string& prefix = "") const;
};

// An odometry increment decomposed as rotate (alpha) - translate (ds) - rotate (dtheta - alpha).
struct MotionIncrement {
  double alpha_rad = 0.0;   // in (-pi/2, pi/2] (0 when |ds| < min_dist_m, see decompose())
  double ds_m = 0.0;        // signed: < 0 when the robot backed up
  double dtheta_rad = 0.0;  // total heading change, wrapped to (-pi, pi]
};

class ActionModel {
 public:
  // `options` must be valid; throws std::invalid_argument with validate()'s message otherwise.
  explicit ActionModel(const ActionModelOptions& options);

  const ActionModelOptions& options() const { return options_; }

  // Decomposes the odometry motion from `from` to `to` (both in the odometry frame). A motion
  // whose direction is more than 90 degrees from the heading at `from` is driving backwards:
  // ds < 0 and alpha is the direction turned by 180 degrees, so backing up is not a U-turn. When
  // |ds| < min_dist_for_alpha_m alpha is 0: the direction of a (near) zero translation is
  // meaningless and would only inflate the rotation noise of a turn on the spot.
  static MotionIncrement decompose(const geometry::Pose2D& from, const geometry::Pose2D& to,
                                   double min_dist_for_alpha_m = 0.0);

  // Feeds the latest odometry pose. The first call (after construction or reset()) only stores
  // it and returns false. Later calls return true when the motion since the last APPLIED pose
  // passes the gates; that motion becomes increment() and `odom` the new applied pose. Otherwise
  // they return false, increment() is zero and the motion keeps accumulating. A non-finite pose
  // is ignored (returns false).
  bool updateOdometry(const geometry::Pose2D& odom);

  // The increment accepted by the last updateOdometry() call (zero if it returned false).
  const MotionIncrement& increment() const { return increment_; }
  bool initialized() const { return initialized_; }
  // The odometry pose the last applied increment ended at (or the first pose).
  const geometry::Pose2D& lastAppliedOdometry() const { return last_applied_; }

  // A sample of the particle's pose after increment() (Eq. 8). Deterministic given `rng`:
  // draws exactly three common::gaussian() values.
  geometry::Pose2D sample(const geometry::Pose2D& particle, std::mt19937_64& rng) const;
  // The same for an explicit increment.
  geometry::Pose2D sample(const geometry::Pose2D& particle, const MotionIncrement& inc,
                          std::mt19937_64& rng) const;
  // Every particle's pose moved in place by a sample of the same distribution as sample()
  // (weights untouched), deterministic given `rng`. Faster than calling sample() per particle:
  // the per-update terms are computed once and the normals are drawn in pairs (Marsaglia's polar
  // method), so the random stream (not the distribution) differs from sample()'s.
  void apply(ParticleVector* particles, std::mt19937_64& rng) const;

  // Forgets the odometry reference: the next updateOdometry() initializes again.
  void reset();

 private:
  const ActionModelOptions options_;
  bool initialized_ = false;
  geometry::Pose2D last_applied_;
  MotionIncrement increment_;
};

}  // namespace mbot::slam
