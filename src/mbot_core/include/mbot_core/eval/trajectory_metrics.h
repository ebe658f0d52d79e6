// Trajectory error metrics of a planar SLAM run against a reference trajectory.
//
//   - associate(): pairs estimate and reference samples one-to-one by time.
//   - alignSE2(): the rotation and translation (no scale) that best lays the estimate on the
//     reference in the least-squares sense (closed form, Horn / Umeyama restricted to SE(2)).
//   - absoluteTrajectoryError(): position errors of the paired poses after that alignment
//     (ATE as in Sturm et al. 2012, planar).
//   - relativePoseError(): the relation-based metric of Kuemmerle et al. 2009, "On measuring the
//     accuracy of SLAM algorithms": for each relation (t1, t2, reference motion d* from the pose
//     at t1 to the pose at t2, in the frame of the pose at t1), the estimate's motion d between
//     its poses at t1 and t2 is compared with d* through e = d* (-) d, i.e. inverse(d*) o d. The
//     translational error is |(e.x, e.y)| and the rotational error |e.theta|; reported as mean
//     and standard deviation of the absolute errors (their squared means too). No alignment is
//     needed: relative motions do not depend on the map frame.
// ROS-free; every input is checked (NaN poses, unsorted times): nothing here throws.
#pragma once

#include <cstddef>
#include <vector>

#include "mbot_core/geometry/pose2d.h"

namespace mbot::eval {

struct StampedPose {
  double t = 0.0;  // s
  geometry::Pose2D pose;
};
using Trajectory = std::vector<StampedPose>;

struct PosePair {
  size_t estimate = 0;   // index into the estimate trajectory
  size_t reference = 0;  // index into the reference trajectory
};

// One-to-one pairs by time: each estimate sample takes the reference sample nearest in time
// within max_dt_s; a reference sample claimed by several keeps only the estimate nearest to it.
// Both trajectories must be sorted by time (unsorted or non-finite samples are skipped). The
// result is in increasing time order.
std::vector<PosePair> associate(const Trajectory& estimate, const Trajectory& reference,
                                double max_dt_s);

// The SE(2) transform T minimising sum |T o estimate_i - reference_i|^2 over the positions (the
// headings do not enter). Fewer than 2 pairs, or all estimate positions equal: the translation
// between the first pair (or identity when there is none), no rotation.
geometry::Pose2D alignSE2(const std::vector<geometry::Pose2D>& estimate,
                          const std::vector<geometry::Pose2D>& reference);

struct AteResult {
  int samples = 0;
  double rmse_m = 0.0;
  double mean_m = 0.0;
  double median_m = 0.0;
  double max_m = 0.0;
  double heading_rmse_rad = 0.0;  // after the alignment's rotation
  geometry::Pose2D alignment;     // applied to the estimate (identity without alignment)
};

// ATE over equal-length lists of paired poses. align = false: the poses are compared as given.
// Empty input: samples = 0 and all errors 0.
AteResult absoluteTrajectoryError(const std::vector<geometry::Pose2D>& estimate,
                                  const std::vector<geometry::Pose2D>& reference, bool align);

struct Relation {
  double t1 = 0.0;
  double t2 = 0.0;
  geometry::Pose2D delta;  // reference motion from the pose at t1 to the pose at t2, in t1's frame
};

// Relations between consecutive samples of `reference` (the default set when no relations file
// is given).
std::vector<Relation> consecutiveRelations(const Trajectory& reference);

struct RelativeErrorResult {
  int relations = 0;  // scored
  int unmatched = 0;  // relations without an estimate pose within max_dt_s of t1 or of t2
  double trans_mean_m = 0.0;
  double trans_std_m = 0.0;
  double trans_max_m = 0.0;
  double rot_mean_rad = 0.0;
  double rot_std_rad = 0.0;
  double rot_max_rad = 0.0;
  double trans_sq_mean_m2 = 0.0;  // mean of the squared errors (metricEvaluator's -q)
  double rot_sq_mean_rad2 = 0.0;
};

// Kuemmerle et al. 2009 relative error of `estimate` (sorted by time) over `relations`; the
// estimate pose for a relation time is the sample nearest in time, if within max_dt_s.
RelativeErrorResult relativePoseError(const Trajectory& estimate,
                                      const std::vector<Relation>& relations, double max_dt_s);

// How good is the reference? The three-cornered hat (Gray and Allan 1974, from clock
// comparisons): three independent measurements a, b, c of the same relative motions (e.g. a
// reference trajectory's, a SLAM estimate's and a scan-to-scan match's) with error variances
// sa, sb, sc give V_ab = sa + sb, V_ac = sa + sc, V_bc = sb + sc for the mean squared
// differences (translation of between(x_i, y_i)), hence sa = (V_ab + V_ac - V_bc) / 2 and so on.
// A negative value means the errors were not independent (or too few pairs); it is reported as
// it comes. Lists of unequal length use the common prefix; non-finite triples are skipped.
struct ThreeCorneredHat {
  int pairs = 0;
  double mean_ab_m = 0.0;  // mean translational difference |between(a_i, b_i)|
  double mean_ac_m = 0.0;
  double mean_bc_m = 0.0;
  double var_a_m2 = 0.0;  // each measurement's own translational error variance (m^2)
  double var_b_m2 = 0.0;
  double var_c_m2 = 0.0;
};
ThreeCorneredHat threeCorneredHat(const std::vector<geometry::Pose2D>& a,
                                  const std::vector<geometry::Pose2D>& b,
                                  const std::vector<geometry::Pose2D>& c);

// The index of the sample of a time-sorted trajectory nearest to t within max_dt_s, or -1.
long nearestSample(const Trajectory& trajectory, double t, double max_dt_s);

}  // namespace mbot::eval
