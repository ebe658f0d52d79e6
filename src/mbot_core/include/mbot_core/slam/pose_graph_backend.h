// The pose-graph back end of the SLAM: loop closure on top of a local front end (the particle
// filter SlamSystem, whose per-scan poses are locally accurate but drift over a building).
// ROS-free; needs Ceres (library mbot_core_graph).
//
// Design (after Karto / Cartographer / Kümmerle et al. 2009; our own code):
//  - Nodes are keyframes: the first scan, then every scan after keyframe_min_dist_m or
//    keyframe_min_angle_rad of front-end motion since the previous keyframe. A keyframe keeps
//    the front end's pose, its prepared rays (to rebuild the map) and its hit points thinned
//    to point_spacing_m (to match).
//  - Edges: consecutive keyframes get the front end's relative pose, with a standard deviation
//    that grows with the motion (odom_sigma_*), never robust (the front end is trusted
//    locally). With local_match, that relative pose is first refined by matching the new
//    keyframe against the submap of the local_match_keyframes keyframes before it (a small
//    window around the front end's motion, local_search_*, and, when the odometry is given,
//    around the odometry's motion too, the better match kept); a match scoring local_min_score
//    or more, and local_override_margin more than the front end's own motion, replaces it (sigma
//    local_sigma_*): the front end's particle noise and the jumps of a particle filter on a map
//    with doubled walls do not reach the graph. Loop closures get the scan matcher's relative pose
//    with loop_sigma_*, robust (the optimiser's Cauchy / Huber loss).
//  - Loop-closure candidates, tried every loop_check_every keyframes: earlier keyframes at
//    least loop_min_travel_m back along the path whose current estimate lies within the search
//    window of the new keyframe's estimate. The window grows with the path length since the
//    last verified closure (drift accumulates with it): loop_search_xy_m + loop_search_xy_per_m
//    * travel, capped at loop_search_max_xy_m, and likewise in angle. At most
//    loop_max_candidates candidates (nearest first, each at least submap_keyframes from the
//    others) are matched per try.
//  - Matching: the query (the new keyframe and query_keyframes before it, in its frame) is
//    matched by the branch-and-bound correlative matcher (scan_matcher.h) over that window
//    against the candidate's local submap (the candidate and submap_keyframes keyframes on each
//    side, in its frame, placed by the current estimates: locally consistent).
//  - Verification: a match is accepted only when its score reaches loop_min_score and no other
//    place in the window (loop_ambiguity_xy_m / _theta_rad away from it) scores within
//    loop_min_margin of it (a maze or a row of identical doors fits in several places). A
//    closure that merely confirms the estimate (loop_agree_*) is added too (loop_add_agreeing:
//    more constraints where the graph is right), without an optimisation of its own. After each
//    optimisation, closures still violated by more than loop_max_error_sigmas (inconsistent
//    with the odometry and the other closures) are removed and the graph is optimised again.
//  - Optimisation (Ceres, pose_graph.h) after each accepted closure, at most every
//    optimize_every_keyframes keyframes (closures found in between wait), and in finish().
//    The first keyframe is fixed.
//  - Optional (refine): every match refined by ScanMatcher::refine (continuous point-to-line
//    fit), its covariance on the edge with fit_covariance_scale. Off by default (measured worse
//    on the real logs; src/mbot_slam/README.md "Pose-graph back end").
//  - Output: every scan's corrected pose (its keyframe's optimised pose (+) the front end's
//    motion since that keyframe) and the map rebuilt from the optimised keyframes.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "mbot_core/common/laser_rays.h"
#include "mbot_core/common/log_odds_grid.h"
#include "mbot_core/geometry/pose2d.h"
#include "mbot_core/slam/mapper.h"
#include "mbot_core/slam/pose_graph.h"
#include "mbot_core/slam/scan_matcher.h"

namespace mbot::slam {

inline ScanMatcherOptions defaultBackendMatcher() {
  ScanMatcherOptions m;
  m.angle_step_cells = 2.0;
  return m;
}

struct PoseGraphBackendOptions {
  double keyframe_min_dist_m = 0.1;     // >= 0
  double keyframe_min_angle_rad = 0.1;  // >= 0
  double point_spacing_m = 0.05;        // thinning of the stored hit points, >= 0

  // Front-end edges: sigma_xy = odom_sigma_xy_m + odom_sigma_xy_per_m * distance,
  // sigma_theta = odom_sigma_theta_rad + odom_sigma_theta_per_rad * |rotation|
  //              + odom_sigma_theta_per_m * distance. All > 0 (the bases) or >= 0.
  double odom_sigma_xy_m = 0.01;
  double odom_sigma_xy_per_m = 0.05;
  double odom_sigma_theta_rad = 0.005;
  double odom_sigma_theta_per_rad = 0.05;
  double odom_sigma_theta_per_m = 0.01;

  bool local_match = true;
  // The local submap: this many keyframes before the new one (32 x 0.1 m: a few metres of
  // walls, so that consecutive matches share most of their reference and their errors do not
  // simply add up; 8 drifted twice as much on the CSAIL log), >= 1.
  int local_match_keyframes = 32;
  double local_search_xy_m = 0.5;       // >= 0
  double local_search_theta_rad = 0.3;  // >= 0
  double local_min_score = 0.4;         // in (0, 1]
  // The match replaces the front end's motion only when it scores this much better than the
  // front end's own motion does (a particle filter is locally finer than the matcher's grid;
  // what the match must catch is a jump), >= 0.
  double local_override_margin = 0.0;
  // Unambiguous only: the best match beats any other place local_ambiguity_* away by this.
  double local_min_margin = 0.0;           // >= 0 (0: off)
  double local_ambiguity_xy_m = 0.2;       // > 0
  double local_ambiguity_theta_rad = 0.1;  // >= 0
  // A (refined) local match that agrees with the front end's motion to within these keeps the
  // front end's motion and sigma: the match is there to catch the front end's jumps, and where
  // there is none a map-referenced particle filter is locally finer than a chain of
  // scan-to-submap matches (whose errors add up). 0: off (the match always replaces it).
  double local_agree_xy_m = 0.0;       // >= 0
  double local_agree_theta_rad = 0.0;  // >= 0
  // > 0: the front end's motion is kept (as with local_agree_*) when its point-to-line RMS
  // against the local submap is at most this times the refined match's: it fits the submap as
  // well, and it is map-referenced. 0: off.
  double local_keep_rms_ratio = 0.0;
  // > 0: a (refined) local match whose difference from the front end's motion is within this
  // many sigmas (Mahalanobis, both covariances) is fused with it (information-weighted mean,
  // informations added); beyond, the match alone (a front-end jump). 0: the match alone.
  double local_fuse_gate = 0.0;
  bool local_use_odometry = true;        // search around the odometry's motion too
  double local_query_spacing_m = 0.1;    // thinning of the query points, >= 0
  double local_sigma_xy_m = 0.02;        // > 0
  double local_sigma_theta_rad = 0.005;  // > 0

  bool loop_closure = true;
  int loop_check_every = 2;        // keyframes, >= 1
  double loop_min_travel_m = 8.0;  // > 0
  int loop_max_candidates = 2;     // >= 1
  int submap_keyframes = 12;       // each side of a candidate, >= 0
  int query_keyframes = 4;         // before the new keyframe, >= 0
  double loop_search_xy_m = 0.6;   // >= 0
  double loop_search_xy_per_m = 0.03;
  double loop_search_max_xy_m = 4.0;
  double loop_search_theta_rad = 0.15;
  double loop_search_theta_per_m = 0.004;
  double loop_search_max_theta_rad = 0.6;
  double loop_min_score = 0.7;    // in (0, 1]
  double loop_min_margin = 0.05;  // best minus runner-up score, >= 0
  // A verified closure that agrees with the current estimate to within these "agrees": it
  // needs no optimisation of its own and is added only with loop_add_agreeing (below).
  double loop_agree_xy_m = 0.08;
  double loop_agree_theta_rad = 0.04;
  double loop_ambiguity_xy_m = 0.3;        // > 0: how far a runner-up must be ...
  double loop_ambiguity_theta_rad = 0.15;  // ... in position or in angle
  double loop_sigma_xy_m = 0.1;            // > 0
  double loop_sigma_theta_rad = 0.05;      // > 0
  double loop_max_error_sigmas = 6.0;      // > 0
  int optimize_every_keyframes = 5;        // >= 1

  // Continuous refinement (ScanMatcher::refine) of every match after the branch and bound:
  // the edge gets the refined pose instead of the grid's. Off by default: measured on the real
  // logs it made them worse (the local chain on Freiburg 079 0.075 -> 0.087..0.101 m, CSAIL no
  // better; README "Pose-graph back end"); on the MBot bags it helps the maze.
  bool refine = false;
  bool refine_loop = true;  // the loop closures' matches too (with refine)
  RefineOptions refiner;
  // A refined fit is used only when it pairs at least this fraction of the query points, in
  // [0, 1]; else the grid's pose is kept.
  double refine_min_inliers = 0.5;
  // > 0: edges refined by a fit get its covariance (ScanMatcher::refine) times this, each
  // direction's sigma clamped to at least the *_min below and at most the fixed sigma above
  // (local_sigma_*, loop_sigma_*); 0: the fixed sigmas.
  double fit_covariance_scale = 0.0;
  double fit_sigma_min_xy_m = 0.002;        // > 0
  double fit_sigma_min_theta_rad = 0.0005;  // > 0
  // Verified closures that agree with the estimate (loop_agree_*) are added too (else only
  // counted): more constraints where the graph is already right.
  bool loop_add_agreeing = true;
  // The matchers' options; the angular step is two cells at the farthest point (refine fits
  // the angle below it: half the matching time for the same result).
  ScanMatcherOptions matcher = defaultBackendMatcher();
  PoseGraphOptimizerOptions optimizer;

  // Empty when valid, else a message naming the first bad field (prefix + field name).
  std::string validate(const std::string& prefix = "") const;
};

struct Keyframe {
  double stamp_s = 0.0;
  geometry::Pose2D frontend_pose;  // the front end's estimate (map frame of the front end)
  double travel_m = 0.0;           // front-end path length from the first keyframe
  bool has_odom = false;
  geometry::Pose2D odom;       // odometry at stamp_s (when given)
  common::LaserRays rays;      // as given (body frame), for the map
  std::vector<Point2> points;  // thinned hit points (body frame), for matching
};

struct BackendStep {
  bool keyframe = false;     // the scan became a keyframe
  int closures_added = 0;    // loop closures accepted by the matcher on this scan
  int closures_removed = 0;  // closures dropped as inconsistent after an optimisation
  bool optimized = false;    // the graph was optimised on this scan
  geometry::Pose2D pose;     // the scan's corrected pose
};

struct BackendStats {
  int keyframes = 0;
  int local_matches = 0;      // front-end edges replaced by a local match
  int local_fallbacks = 0;    // no clearly better local match: the front end's edge kept
  int local_agreeing = 0;     // the match agreed with the front end (local_agree_*): kept
  int local_fused = 0;        // the match fused with the front end's motion (local_fuse_gate)
  double local_wall_s = 0.0;  // time spent in local matching
  int loop_tries = 0;         // candidate matches run
  int closures_accepted = 0;  // currently in the graph
  int closures_removed = 0;
  int closures_ambiguous = 0;  // matches refused: another place in the window fit as well
  int closures_agreeing = 0;   // verified matches that agreed with the estimate (added only
                               // with loop_add_agreeing)
  int refinements = 0;         // matches refined by the continuous fit
  int optimizations = 0;
  double match_wall_s = 0.0;     // time spent matching (for the offline tools' tables)
  double optimize_wall_s = 0.0;  // time spent in Ceres
};

struct StampedPose {
  double stamp_s = 0.0;
  geometry::Pose2D pose;
};

class PoseGraphBackend {
 public:
  // `options` must be valid; throws std::invalid_argument with validate()'s message otherwise.
  explicit PoseGraphBackend(const PoseGraphBackendOptions& options);
  ~PoseGraphBackend();

  const PoseGraphBackendOptions& options() const { return options_; }

  // One front-end result: the scan's pose in the front end's map frame and its rays (body
  // frame at stamp_s). A non-finite pose is ignored (returned step has keyframe = false and
  // the last corrected pose).
  // `odom` (optional) is the odometry pose at stamp_s: its motion is a second guess for the
  // local match (a particle filter can jump where the odometry does not).
  BackendStep addScan(double stamp_s, const geometry::Pose2D& frontend_pose,
                      const common::LaserRays& rays, const geometry::Pose2D* odom = nullptr);
  // Runs the pending optimisation (if closures are waiting) and the consistency check.
  void finish();

  // The correction map_graph <- map_frontend of the latest keyframe, applied to a front-end
  // pose (identity before the first keyframe).
  geometry::Pose2D correct(const geometry::Pose2D& frontend_pose) const;
  // Every scan given to addScan (with a finite pose), corrected by its keyframe.
  std::vector<StampedPose> trajectory() const;
  // Keyframe poses after the latest optimisation.
  std::vector<geometry::Pose2D> keyframePoses() const;
  const std::vector<Keyframe>& keyframes() const { return keyframes_; }
  const PoseGraph& graph() const { return graph_; }
  // Indices (from, to) of the loop-closure edges now in the graph.
  std::vector<std::pair<int, int>> closures() const;
  const BackendStats& stats() const { return stats_; }

  // A new grid with every keyframe's rays integrated at its optimised pose. With `growth`, the
  // grid first grows (LogOddsGrid::growToInclude, within growth's maximum size) to hold every
  // keyframe's rays; without, rays beyond it are clipped.
  std::unique_ptr<common::LogOddsGrid> rebuildMap(
      const common::LogOddsGridOptions& grid, const slam::MapperOptions& mapper,
      const common::GridGrowthOptions* growth = nullptr) const;

 private:
  void addKeyframe(double stamp_s, const geometry::Pose2D& frontend_pose,
                   const common::LaserRays& rays, const geometry::Pose2D* odom);
  int tryLoopClosures(int k);
  enum class MatchOutcome { kRejected, kAdded, kAgreeing };
  MatchOutcome matchCandidate(int j, int k, double window_xy, double window_theta);
  void optimize(BackendStep* step);
  std::vector<Point2> submapPoints(int center, int before, int after) const;

  const PoseGraphBackendOptions options_;
  PoseGraph graph_;
  std::vector<Keyframe> keyframes_;
  std::vector<char> is_closure_;  // per graph edge
  ScanMatcher matcher_;
  ScanMatcher local_matcher_;
  struct ScanRecord {
    double stamp_s;
    int keyframe;
    geometry::Pose2D relative;  // between(keyframe frontend pose, scan frontend pose)
  };
  std::vector<ScanRecord> scans_;
  double last_closure_travel_m_ = 0.0;
  bool pending_optimize_ = false;
  int last_optimized_keyframe_ = 0;
  BackendStats stats_;
};

}  // namespace mbot::slam
