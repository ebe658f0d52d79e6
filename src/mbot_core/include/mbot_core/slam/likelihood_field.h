// The per-cell lookup table both MCL sensor models score scans with, and the scan scoring loop.
//
// A sensor model (sensor_model.h) fills one float per map cell: the log-likelihood term of a
// laser end point falling in that cell. Scoring a particle is then, per used hit ray: transform
// the end point by the particle's pose (float), floor it to a cell, bounds check, one table
// load, add. Ray origins and no-return rays are not used (end-point models).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "mbot_core/common/laser_rays.h"
#include "mbot_core/geometry/pose2d.h"
#include "mbot_core/slam/particle.h"

namespace mbot::slam {

// Which hit rays of a LaserRays a sensor model scores.
struct RaySelectionOptions {
  int ray_stride = 1;  // use every ray_stride-th hit ray (>= 1), counted over hit rays only
  // After the stride, at most this many rays, evenly spaced over those left; 0 = no limit.
  int max_beams = 0;
  // false: an end point scores its cell's value (the seed's Algorithm 2). true: bilinear
  // interpolation between the four nearest cell centres, so the likelihood is continuous in
  // the pose; without it a wall face lying on a cell boundary leaves the pose free to wander
  // up to half a cell (about 4 times the cost per ray).
  bool interpolate = false;

  std::string validate(const std::string& prefix = "") const;
};

// The selected hit rays' end points in the body frame (m), structure-of-arrays so the scoring
// loop streams them. Reuse one across updates: prepareScan() only reallocates when it grows.
struct PreparedScan {
  std::vector<float> end_x;
  std::vector<float> end_y;
  size_t size() const { return end_x.size(); }
  bool empty() const { return end_x.empty(); }
};

// Selects rays per `options` (which must be valid): hit rays with finite end points only.
void prepareScan(const common::LaserRays& rays, const RaySelectionOptions& options,
                 PreparedScan* scan);

// The grid geometry and per-cell table. Row-major, cells[row * width + col], row 0 at the
// origin; the origin pose (x, y, yaw) is the world pose of the outer corner of cell (0, 0).
// Before any map is set the table is empty and every point is off the map.
class LikelihoodField {
 public:
  int width() const { return width_; }
  int height() const { return height_; }
  double resolutionM() const { return resolution_m_; }
  const geometry::Pose2D& origin() const { return origin_; }
  bool hasMap() const { return !table_.empty(); }
  // The rays a filter should prepareScan() for this model (from the model's options).
  const RaySelectionOptions& rayOptions() const { return rays_; }

  // Log-likelihood term of one end point in cell (col, row); offMapLogLikelihood() outside.
  float cellLogLikelihood(int col, int row) const;
  // The same for a world point (m, map frame).
  float pointLogLikelihood(double x_m, double y_m) const;
  float offMapLogLikelihood() const { return off_map_; }

  // Sum over the scan's rays of the end points' terms with the body at `pose` (map frame).
  // 0 for an empty scan. A non-finite pose scores every ray as off the map.
  double logLikelihood(const PreparedScan& scan, const geometry::Pose2D& pose) const;
  // logLikelihood() of every particle's pose into (*out)[i] (resized to particles.size()).
  void logLikelihoods(const PreparedScan& scan, const ParticleVector& particles,
                      std::vector<double>* out) const;

  // For tests and benchmarks: logLikelihood() on the portable scalar loop only (no SSE2/NEON).
  // Equal to logLikelihood() within float rounding.
  double scalarLogLikelihood(const PreparedScan& scan, const geometry::Pose2D& pose) const;
  // For tests and benchmarks: the vectorised loop logLikelihood() takes on this build, "sse2"
  // (x86), "neon" (ARM) or "scalar" (none).
  static const char* simdPath();
  // For tests: whether the bilinear SSE2 loop's corner table (pairs_) was built.
  bool hasCornerTable() const { return !pairs_.empty(); }

 protected:
  LikelihoodField() = default;
  ~LikelihoodField() = default;
  LikelihoodField(const LikelihoodField&) = default;
  LikelihoodField& operator=(const LikelihoodField&) = default;

  // Sets the geometry and resizes the table (contents unspecified; the caller fills it).
  void resetGeometry(int width, int height, double resolution_m, const geometry::Pose2D& origin,
                     float off_map_log_likelihood);
  // Sets the table entry of in-map cell (col, row) (for filling it after resetGeometry()).
  void setCell(int col, int row, float value) {
    const size_t k = (static_cast<size_t>(row) + 1) * (width_ + 2) + col + 1;
    table_[k] = value;
    if (!pairs_.empty()) {
      pairs_[2 * k] = value;
      pairs_[2 * (k - (width_ + 2)) + 1] = value;
    }
  }
  void setRayOptions(const RaySelectionOptions& rays) { rays_ = rays; }

 private:
  double score(const PreparedScan& scan, const geometry::Pose2D& pose, bool simd) const;
  double interpolatedSum(const float* ex, const float* ey, size_t n, float px, float py, float c,
                         float s, bool simd) const;

 private:
  int width_ = 0;
  int height_ = 0;
  double resolution_m_ = 1.0;
  geometry::Pose2D origin_;
  double origin_cos_ = 1.0;
  double origin_sin_ = 0.0;
  float off_map_ = 0.0f;
  RaySelectionOptions rays_;
  std::vector<float> table_;  // (width + 2) x (height + 2): a border of off-map cells
  // The bilinear SSE2 loop's copy (x86 builds with interpolate, tables under 2^22 cells): for
  // bordered cell k = row * (width + 2) + col, pairs_[2k] = table_[k] and pairs_[2k + 1] = the
  // cell above, so one 16-byte load at pairs_[2k] reads all four corners of a bilinear lookup.
  std::vector<float> pairs_;
};

}  // namespace mbot::slam
