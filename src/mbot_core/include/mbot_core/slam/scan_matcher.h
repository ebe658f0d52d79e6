// Correlative scan matching by branch and bound over a search window (Olson 2009, "Real-time
// correlative scan matching"; the idea Cartographer's loop closure uses). Eigen-only: no Ceres.
//
// The reference is a point set (wall points of a local submap, in the submap's frame). It is
// rasterised once into a fine score grid: cell value = exp(-d^2 / (2 sigma^2)), d the distance
// from the cell centre to the nearest reference point within 3 sigma (0 beyond). A query scan
// (points in its body frame) placed at pose T scores the mean of the grid values at its
// points' cells, in [0, 1].
//
// The search covers T = guess (+) (dx, dy, dtheta) for |dx|, |dy| <= window.xy_m and
// |dtheta| <= window.theta_rad, on the grid's translation step (one cell) and an angular step
// chosen so the farthest query point moves at most one cell. It is exhaustive in result but
// not in work: a coarse grid holds, per cell, the maximum of the fine grid over the block of
// coarse_factor x coarse_factor fine cells at its lower-left corner, so the coarse score of a
// block of translations bounds the fine score of each of them; blocks are expanded best bound
// first and the search stops when no remaining bound beats the best fine score. The best pose
// is then refined below the grid step (bilinear scores, shrinking steps).
//
// refine() then fits the pose continuously (Gauss-Newton, Eigen only): every query point is
// paired with the nearest reference point (a per-cell nearest-point index built with the score
// grid) and its residual is the distance to the reference's local line (normal from the
// reference points within normal_radius_m; point-to-point where they form no line), under a
// Huber weight. It is not bound to the grid: on clean scans it recovers the pose to millimetres
// where the grid's cells are 5 cm. Its Gauss-Newton Hessian gives the fit's covariance: large
// along a featureless corridor, small across it.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "mbot_core/geometry/pose2d.h"

namespace mbot::slam {

struct Point2 {
  double x = 0.0;
  double y = 0.0;
};

struct ScanMatcherOptions {
  double resolution_m = 0.05;  // fine grid cell and translation step, > 0
  double sigma_m = 0.05;       // score kernel width, > 0
  int coarse_factor = 8;       // coarse block edge in fine cells, >= 1
  // Angular step (rad); 0 = automatic: the farthest query point moves about angle_step_cells
  // cells per step (more than 1 is coarser and faster; refine() then fits the angle).
  double angle_step_rad = 0.0;
  double angle_step_cells = 1.0;  // > 0
  // refine(): reference normals from the points within this radius, > 0.
  double normal_radius_m = 0.15;
  // Empty when valid, else a message naming the first bad field (prefix + field name).
  std::string validate(const std::string& prefix = "") const;
};

struct SearchWindow {
  double xy_m = 0.5;       // half-width in x and in y, >= 0
  double theta_rad = 0.3;  // half-width in angle, >= 0
  // > 0: also find the best pose outside this neighbourhood of the best (MatchResult).
  double second_exclusion_xy_m = 0.0;
  double second_exclusion_theta_rad = 0.0;
};

struct MatchResult {
  bool valid = false;     // a reference and query points were there (score may still be low)
  geometry::Pose2D pose;  // best pose of the query body frame in the reference frame
  double score = 0.0;     // mean fine-grid value at the query points there, [0, 1]
  long evaluated = 0;     // fine poses scored (for benchmarks)
  // With SearchWindow::second_exclusion_xy_m > 0: the best grid score at least that far (or
  // second_exclusion_theta_rad in angle) from the best pose, 0 when none reached min_score. A
  // value close to `score` means the window holds another place that fits as well (a
  // repetitive corridor or maze): the match is ambiguous.
  double second_score = 0.0;
};

struct RefineOptions {
  int max_iterations = 15;             // >= 1
  double max_correspondence_m = 0.15;  // pairs farther apart are ignored, > 0
  double huber_m = 0.02;               // residuals beyond this weigh less (Huber), > 0
  // Weight of the point-to-point pairs (reference points with no line around them) relative
  // to the point-to-line ones, [0, 1].
  double point_weight = 0.1;
  // Empty when valid, else a message naming the first bad field (prefix + field name).
  std::string validate(const std::string& prefix = "") const;
};

struct RefineResult {
  bool valid = false;     // enough pairs for a well-posed fit (else pose = the initial pose)
  geometry::Pose2D pose;  // refined pose of the query body frame in the reference frame
  // Covariance of (x, y, theta) (reference frame): residual variance * inverse Hessian. The
  // pairs are not independent, so it is optimistic in scale but right in shape.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
  int pairs = 0;                 // query points paired at the end
  double rms_m = 0.0;            // weighted RMS of the residuals at the end
  double inlier_fraction = 0.0;  // pairs / query points
  int iterations = 0;
};

class ScanMatcher {
 public:
  // `options` must be valid; throws std::invalid_argument with validate()'s message otherwise.
  explicit ScanMatcher(const ScanMatcherOptions& options);

  const ScanMatcherOptions& options() const { return options_; }

  // Rasterises the reference points (non-finite ones are skipped). An empty set leaves no
  // reference (match() returns invalid).
  void setReference(const std::vector<Point2>& points);
  bool hasReference() const { return width_ > 0; }

  // Mean fine-grid value of `query` (body frame) placed at `pose` (bilinear), [0, 1].
  double score(const std::vector<Point2>& query, const geometry::Pose2D& pose) const;

  // The best placement of `query` within `window` around `guess` (see the file comment).
  // Scores below min_score are not searched for (a faster "no match"): the result then has
  // the best pose found with a score < min_score, or the guess with score 0.
  MatchResult match(const std::vector<Point2>& query, const geometry::Pose2D& guess,
                    const SearchWindow& window, double min_score = 0.0) const;

  // Continuous refinement of `initial` (see the file comment). Needs a reference.
  RefineResult refine(const std::vector<Point2>& query, const geometry::Pose2D& initial,
                      const RefineOptions& options = {}) const;

 private:
  float fine(int col, int row) const {
    return (col >= 0 && row >= 0 && col < width_ && row < height_) ? fine_[row * width_ + col]
                                                                   : 0.0f;
  }
  float coarse(int col, int row) const {
    return (col >= 0 && row >= 0 && col < width_ && row < height_) ? coarse_[row * width_ + col]
                                                                   : 0.0f;
  }
  double bilinear(double x, double y) const;
  void computeNormals();

  const ScanMatcherOptions options_;
  double origin_x_ = 0.0;  // world position of cell (0, 0)'s lower-left corner
  double origin_y_ = 0.0;
  int width_ = 0;
  int height_ = 0;
  std::vector<float> fine_;
  std::vector<float> coarse_;
  std::vector<Point2> ref_points_;   // finite reference points
  std::vector<Point2> ref_normals_;  // unit normal, or (0, 0) where the points form no line
  std::vector<int> nearest_;         // per fine cell: nearest reference point, -1 beyond 3 sigma
};

// Keeps at most one point per square cell of `spacing_m` (the first one seen), for cheaper
// matching with the same geometry. spacing_m <= 0 returns the input.
std::vector<Point2> thinPoints(const std::vector<Point2>& points, double spacing_m);

}  // namespace mbot::slam
