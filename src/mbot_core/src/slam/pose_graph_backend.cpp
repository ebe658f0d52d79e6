#include "mbot_core/slam/pose_graph_backend.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "mbot_core/geometry/angles.h"

namespace mbot::slam {
namespace {

using geometry::between;
using geometry::compose;
using geometry::Pose2D;

bool finitePose(const Pose2D& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta);
}

Eigen::Matrix3d diagonalInformation(double sigma_xy, double sigma_theta) {
  return Eigen::Vector3d(1.0 / (sigma_xy * sigma_xy), 1.0 / (sigma_xy * sigma_xy),
                         1.0 / (sigma_theta * sigma_theta))
      .asDiagonal();
}

// The local matcher searches a small window: a small coarse block keeps the bound tight.
ScanMatcherOptions localMatcherOptions(const PoseGraphBackendOptions& o) {
  ScanMatcherOptions m = o.matcher;
  m.coarse_factor = std::min(m.coarse_factor, 4);
  return m;
}

// The information of a refined fit: its covariance scaled, every sigma at least the minimum
// (a floor added to the covariance) and at most the fixed sigma (its information added).
Eigen::Matrix3d fitInformation(const RefineResult& fit, const PoseGraphBackendOptions& o,
                               double max_sigma_xy, double max_sigma_theta) {
  Eigen::Matrix3d cov = o.fit_covariance_scale * fit.covariance;
  cov.diagonal() += Eigen::Vector3d(o.fit_sigma_min_xy_m * o.fit_sigma_min_xy_m,
                                    o.fit_sigma_min_xy_m * o.fit_sigma_min_xy_m,
                                    o.fit_sigma_min_theta_rad * o.fit_sigma_min_theta_rad);
  Eigen::Matrix3d info = cov.inverse();
  info += diagonalInformation(max_sigma_xy, max_sigma_theta);
  return 0.5 * (info + info.transpose());
}

double seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace

std::string PoseGraphBackendOptions::validate(const std::string& prefix) const {
  auto nonneg = [](double v) { return std::isfinite(v) && v >= 0.0; };
  auto pos = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!nonneg(keyframe_min_dist_m)) return prefix + "keyframe_min_dist_m must be >= 0";
  if (!nonneg(keyframe_min_angle_rad)) return prefix + "keyframe_min_angle_rad must be >= 0";
  if (!nonneg(point_spacing_m)) return prefix + "point_spacing_m must be >= 0";
  if (!pos(odom_sigma_xy_m)) return prefix + "odom_sigma_xy_m must be > 0";
  if (!nonneg(odom_sigma_xy_per_m)) return prefix + "odom_sigma_xy_per_m must be >= 0";
  if (!pos(odom_sigma_theta_rad)) return prefix + "odom_sigma_theta_rad must be > 0";
  if (!nonneg(odom_sigma_theta_per_rad)) return prefix + "odom_sigma_theta_per_rad must be >= 0";
  if (!nonneg(odom_sigma_theta_per_m)) return prefix + "odom_sigma_theta_per_m must be >= 0";
  if (loop_check_every < 1) return prefix + "loop_check_every must be >= 1";
  if (local_match_keyframes < 1) return prefix + "local_match_keyframes must be >= 1";
  if (!nonneg(local_search_xy_m)) return prefix + "local_search_xy_m must be >= 0";
  if (!nonneg(local_search_theta_rad)) return prefix + "local_search_theta_rad must be >= 0";
  if (!(local_min_score > 0.0 && local_min_score <= 1.0)) {
    return prefix + "local_min_score must be in (0, 1]";
  }
  if (!nonneg(local_min_margin)) return prefix + "local_min_margin must be >= 0";
  if (!pos(local_ambiguity_xy_m)) return prefix + "local_ambiguity_xy_m must be > 0";
  if (!nonneg(local_ambiguity_theta_rad)) return prefix + "local_ambiguity_theta_rad must be >= 0";
  if (!nonneg(local_override_margin)) return prefix + "local_override_margin must be >= 0";
  if (!nonneg(local_agree_xy_m)) return prefix + "local_agree_xy_m must be >= 0";
  if (!nonneg(local_fuse_gate)) return prefix + "local_fuse_gate must be >= 0";
  if (!nonneg(local_keep_rms_ratio)) return prefix + "local_keep_rms_ratio must be >= 0";
  if (!nonneg(local_agree_theta_rad)) return prefix + "local_agree_theta_rad must be >= 0";
  if (!nonneg(local_query_spacing_m)) return prefix + "local_query_spacing_m must be >= 0";
  if (!pos(local_sigma_xy_m)) return prefix + "local_sigma_xy_m must be > 0";
  if (!pos(local_sigma_theta_rad)) return prefix + "local_sigma_theta_rad must be > 0";
  if (!pos(loop_min_travel_m)) return prefix + "loop_min_travel_m must be > 0";
  if (loop_max_candidates < 1) return prefix + "loop_max_candidates must be >= 1";
  if (submap_keyframes < 0) return prefix + "submap_keyframes must be >= 0";
  if (query_keyframes < 0) return prefix + "query_keyframes must be >= 0";
  if (!nonneg(loop_search_xy_m)) return prefix + "loop_search_xy_m must be >= 0";
  if (!nonneg(loop_search_xy_per_m)) return prefix + "loop_search_xy_per_m must be >= 0";
  if (!nonneg(loop_search_max_xy_m) || loop_search_max_xy_m > 20.0) {
    return prefix + "loop_search_max_xy_m must be in [0, 20]";
  }
  if (!nonneg(loop_search_theta_rad)) return prefix + "loop_search_theta_rad must be >= 0";
  if (!nonneg(loop_search_theta_per_m)) return prefix + "loop_search_theta_per_m must be >= 0";
  if (!nonneg(loop_search_max_theta_rad) || loop_search_max_theta_rad > M_PI) {
    return prefix + "loop_search_max_theta_rad must be in [0, pi]";
  }
  if (!(loop_min_score > 0.0 && loop_min_score <= 1.0)) {
    return prefix + "loop_min_score must be in (0, 1]";
  }
  if (!nonneg(loop_min_margin)) return prefix + "loop_min_margin must be >= 0";
  if (!pos(loop_ambiguity_xy_m)) return prefix + "loop_ambiguity_xy_m must be > 0";
  if (!nonneg(loop_ambiguity_theta_rad)) return prefix + "loop_ambiguity_theta_rad must be >= 0";
  if (!nonneg(loop_agree_xy_m)) return prefix + "loop_agree_xy_m must be >= 0";
  if (!nonneg(loop_agree_theta_rad)) return prefix + "loop_agree_theta_rad must be >= 0";
  if (!pos(loop_sigma_xy_m)) return prefix + "loop_sigma_xy_m must be > 0";
  if (!pos(loop_sigma_theta_rad)) return prefix + "loop_sigma_theta_rad must be > 0";
  if (!pos(loop_max_error_sigmas)) return prefix + "loop_max_error_sigmas must be > 0";
  if (optimize_every_keyframes < 1) return prefix + "optimize_every_keyframes must be >= 1";
  if (!(refine_min_inliers >= 0.0 && refine_min_inliers <= 1.0)) {
    return prefix + "refine_min_inliers must be in [0, 1]";
  }
  if (!nonneg(fit_covariance_scale)) return prefix + "fit_covariance_scale must be >= 0";
  if (!pos(fit_sigma_min_xy_m)) return prefix + "fit_sigma_min_xy_m must be > 0";
  if (!pos(fit_sigma_min_theta_rad)) return prefix + "fit_sigma_min_theta_rad must be > 0";
  std::string e = refiner.validate(prefix + "refiner.");
  if (!e.empty()) return e;
  e = matcher.validate(prefix + "matcher.");
  if (!e.empty()) return e;
  return optimizer.validate(prefix + "optimizer.");
}

PoseGraphBackend::PoseGraphBackend(const PoseGraphBackendOptions& options)
    : options_(options), matcher_(options.matcher), local_matcher_(localMatcherOptions(options)) {
  const std::string error = options.validate();
  if (!error.empty()) throw std::invalid_argument(error);
}

PoseGraphBackend::~PoseGraphBackend() = default;

BackendStep PoseGraphBackend::addScan(double stamp_s, const Pose2D& frontend_pose,
                                      const common::LaserRays& rays, const Pose2D* odom) {
  if (odom && !finitePose(*odom)) odom = nullptr;
  BackendStep step;
  if (!finitePose(frontend_pose)) {
    step.pose = scans_.empty() ? Pose2D{} : trajectory().back().pose;
    return step;
  }
  if (keyframes_.empty()) {
    addKeyframe(stamp_s, frontend_pose, rays, odom);
    step.keyframe = true;
  } else {
    const Keyframe& last = keyframes_.back();
    const Pose2D d = between(last.frontend_pose, frontend_pose);
    if (std::hypot(d.x, d.y) >= options_.keyframe_min_dist_m ||
        std::abs(d.theta) >= options_.keyframe_min_angle_rad) {
      addKeyframe(stamp_s, frontend_pose, rays, odom);
      step.keyframe = true;
      const int k = static_cast<int>(keyframes_.size()) - 1;
      if (options_.loop_closure && k % options_.loop_check_every == 0) {
        step.closures_added = tryLoopClosures(k);
        if (step.closures_added > 0) pending_optimize_ = true;
      }
      if (pending_optimize_ && k - last_optimized_keyframe_ >= options_.optimize_every_keyframes) {
        optimize(&step);
      }
    }
  }
  const int kf = static_cast<int>(keyframes_.size()) - 1;
  scans_.push_back({stamp_s, kf, between(keyframes_[kf].frontend_pose, frontend_pose)});
  step.pose = compose(graph_.pose(kf), scans_.back().relative);
  return step;
}

void PoseGraphBackend::addKeyframe(double stamp_s, const Pose2D& frontend_pose,
                                   const common::LaserRays& rays, const Pose2D* odom) {
  Keyframe kf;
  kf.stamp_s = stamp_s;
  kf.has_odom = odom != nullptr;
  if (odom) kf.odom = *odom;
  kf.frontend_pose = frontend_pose;
  kf.rays = rays;
  std::vector<Point2> hits;
  hits.reserve(rays.rays.size());
  for (const common::LaserRay& r : rays.rays) {
    if (r.hit) hits.push_back({r.end_x, r.end_y});
  }
  kf.points = thinPoints(hits, options_.point_spacing_m);
  if (keyframes_.empty()) {
    graph_.addNode(frontend_pose, true);
  } else {
    const int prev = static_cast<int>(keyframes_.size()) - 1;
    const Keyframe& last = keyframes_.back();
    const Pose2D d = between(last.frontend_pose, frontend_pose);
    const double dist = std::hypot(d.x, d.y);
    kf.travel_m = last.travel_m + dist;
    double sxy = options_.odom_sigma_xy_m + options_.odom_sigma_xy_per_m * dist;
    double sth = options_.odom_sigma_theta_rad +
                 options_.odom_sigma_theta_per_rad * std::abs(d.theta) +
                 options_.odom_sigma_theta_per_m * dist;
    Pose2D z = d;
    Eigen::Matrix3d info;
    bool have_info = false;
    if (options_.local_match && !kf.points.empty()) {
      const auto start = std::chrono::steady_clock::now();
      local_matcher_.setReference(submapPoints(prev, options_.local_match_keyframes - 1, 0));
      const std::vector<Point2> query = thinPoints(kf.points, options_.local_query_spacing_m);
      SearchWindow window{options_.local_search_xy_m, options_.local_search_theta_rad};
      if (options_.local_min_margin > 0.0) {
        window.second_exclusion_xy_m = options_.local_ambiguity_xy_m;
        window.second_exclusion_theta_rad = options_.local_ambiguity_theta_rad;
      }
      MatchResult r = local_matcher_.match(query, d, window, options_.local_min_score);
      if (options_.local_use_odometry && kf.has_odom && last.has_odom) {
        const Pose2D d_odom = between(last.odom, kf.odom);
        const Pose2D apart = between(d, d_odom);
        // A second search only where the odometry's guess lies outside the first window.
        if (std::abs(apart.x) > 0.5 * window.xy_m || std::abs(apart.y) > 0.5 * window.xy_m ||
            std::abs(apart.theta) > 0.5 * window.theta_rad) {
          const MatchResult ro =
              local_matcher_.match(query, d_odom, window, options_.local_min_score);
          if (ro.valid && ro.score > r.score) r = ro;
        }
      }
      // Only an unambiguous match (no other place in the window within local_min_margin: a
      // featureless corridor fits anywhere along its axis) overrides the front end.
      if (r.valid && r.score >= options_.local_min_score &&
          (options_.local_min_margin <= 0.0 ||
           r.score - r.second_score >= options_.local_min_margin) &&
          r.score > local_matcher_.score(query, d) + options_.local_override_margin) {
        const double fe_sxy = sxy, fe_sth = sth;  // the front end's
        double fit_rms = 0.0;
        z = r.pose;
        sxy = options_.local_sigma_xy_m;
        sth = options_.local_sigma_theta_rad;
        info = diagonalInformation(sxy, sth);
        have_info = true;
        ++stats_.local_matches;
        if (options_.refine) {
          const RefineResult fit = local_matcher_.refine(kf.points, r.pose, options_.refiner);
          if (fit.valid && fit.inlier_fraction >= options_.refine_min_inliers) {
            z = fit.pose;
            fit_rms = fit.rms_m;
            ++stats_.refinements;
            if (options_.fit_covariance_scale > 0.0) info = fitInformation(fit, options_, sxy, sth);
          }
        }
        const Pose2D apart = between(d, z);
        bool keep_frontend = std::hypot(apart.x, apart.y) <= options_.local_agree_xy_m &&
                             std::abs(apart.theta) <= options_.local_agree_theta_rad;
        if (!keep_frontend && options_.local_keep_rms_ratio > 0.0 && fit_rms > 0.0) {
          // The front end's motion fits the submap (nearly) as well as the refined match.
          RefineOptions once = options_.refiner;
          once.max_iterations = 1;
          const RefineResult at_d = local_matcher_.refine(kf.points, d, once);
          keep_frontend = at_d.valid && at_d.inlier_fraction >= options_.refine_min_inliers &&
                          at_d.rms_m <= options_.local_keep_rms_ratio * fit_rms;
        }
        if (keep_frontend) {
          z = d;  // the front end agrees: its motion and its sigma
          info = diagonalInformation(fe_sxy, fe_sth);
          --stats_.local_matches;
          ++stats_.local_agreeing;
        } else if (options_.local_fuse_gate > 0.0) {
          // Both are measurements of the same motion (in prev's frame): where they agree
          // within the gate (Mahalanobis, their covariances summed), the information-weighted
          // mean; else (a front-end jump) the match alone.
          const Eigen::Matrix3d info_fe = diagonalInformation(fe_sxy, fe_sth);
          const Eigen::Vector3d diff(z.x - d.x, z.y - d.y, geometry::angleDiff(z.theta, d.theta));
          const Eigen::Matrix3d sum_cov = info_fe.inverse() + info.inverse();
          const double m2 = diff.dot(sum_cov.ldlt().solve(diff));
          if (m2 <= options_.local_fuse_gate * options_.local_fuse_gate) {
            const Eigen::Matrix3d fused = info_fe + info;
            const Eigen::Vector3d step = fused.ldlt().solve(info * diff);
            z = Pose2D{d.x + step.x(), d.y + step.y(), geometry::wrapAngle(d.theta + step.z())};
            info = 0.5 * (fused + fused.transpose());
            ++stats_.local_fused;
          }
        }
      } else {
        ++stats_.local_fallbacks;
      }
      stats_.local_wall_s += seconds(start);
    }
    const int node = graph_.addNode(compose(graph_.pose(prev), z));
    PoseGraphEdge e;
    e.from = prev;
    e.to = node;
    e.measurement = z;
    e.information = have_info ? info : diagonalInformation(sxy, sth);
    e.robust = false;
    graph_.addEdge(e);
    is_closure_.push_back(0);
  }
  keyframes_.push_back(std::move(kf));
  stats_.keyframes = static_cast<int>(keyframes_.size());
}

std::vector<Point2> PoseGraphBackend::submapPoints(int center, int before, int after) const {
  std::vector<Point2> out;
  const int n = static_cast<int>(keyframes_.size());
  const Pose2D& c = graph_.pose(center);
  for (int i = std::max(0, center - before); i <= std::min(n - 1, center + after); ++i) {
    const Pose2D rel = between(c, graph_.pose(i));
    const double cs = std::cos(rel.theta), sn = std::sin(rel.theta);
    for (const Point2& p : keyframes_[i].points) {
      out.push_back({rel.x + cs * p.x - sn * p.y, rel.y + sn * p.x + cs * p.y});
    }
  }
  return thinPoints(out, options_.point_spacing_m);
}

int PoseGraphBackend::tryLoopClosures(int k) {
  const Keyframe& now = keyframes_[k];
  const double since = now.travel_m - last_closure_travel_m_;
  const double window_xy =
      std::min(options_.loop_search_max_xy_m,
               options_.loop_search_xy_m + options_.loop_search_xy_per_m * since);
  const double window_theta =
      std::min(options_.loop_search_max_theta_rad,
               options_.loop_search_theta_rad + options_.loop_search_theta_per_m * since);
  const Pose2D& pk = graph_.pose(k);
  // Candidates: far enough back along the path, estimate inside the window (the matcher's
  // window is a square of half-width window_xy around the estimate).
  std::vector<std::pair<double, int>> near;
  for (int j = 0; j < k; ++j) {
    if (now.travel_m - keyframes_[j].travel_m < options_.loop_min_travel_m) break;
    const Pose2D& pj = graph_.pose(j);
    const double d = std::hypot(pj.x - pk.x, pj.y - pk.y);
    if (d <= window_xy * M_SQRT2) near.push_back({d, j});
  }
  std::sort(near.begin(), near.end());
  std::vector<int> chosen;
  for (const auto& dj : near) {
    if (static_cast<int>(chosen.size()) >= options_.loop_max_candidates) break;
    bool apart = true;
    for (int c : chosen) apart = apart && std::abs(c - dj.second) > options_.submap_keyframes;
    if (apart) chosen.push_back(dj.second);
  }
  int added = 0;
  bool verified = false;
  for (int j : chosen) {
    const MatchOutcome m = matchCandidate(j, k, window_xy, window_theta);
    if (m == MatchOutcome::kAdded) ++added;
    verified = verified || m != MatchOutcome::kRejected;
  }
  if (verified) last_closure_travel_m_ = now.travel_m;
  return added;
}

PoseGraphBackend::MatchOutcome PoseGraphBackend::matchCandidate(int j, int k, double window_xy,
                                                                double window_theta) {
  const auto start = std::chrono::steady_clock::now();
  ++stats_.loop_tries;
  matcher_.setReference(submapPoints(j, options_.submap_keyframes, options_.submap_keyframes));
  const std::vector<Point2> query = submapPoints(k, options_.query_keyframes, 0);
  const Pose2D guess = between(graph_.pose(j), graph_.pose(k));
  SearchWindow window{window_xy, window_theta};
  window.second_exclusion_xy_m = options_.loop_ambiguity_xy_m;
  window.second_exclusion_theta_rad = options_.loop_ambiguity_theta_rad;
  const MatchResult r = matcher_.match(query, guess, window, options_.loop_min_score);
  if (!r.valid || r.score < options_.loop_min_score) {
    stats_.match_wall_s += seconds(start);
    return MatchOutcome::kRejected;
  }
  if (r.score - r.second_score < options_.loop_min_margin) {
    stats_.match_wall_s += seconds(start);
    ++stats_.closures_ambiguous;
    return MatchOutcome::kRejected;
  }
  Pose2D z = r.pose;
  Eigen::Matrix3d info =
      diagonalInformation(options_.loop_sigma_xy_m, options_.loop_sigma_theta_rad);
  if (options_.refine && options_.refine_loop) {
    const RefineResult fit = matcher_.refine(query, r.pose, options_.refiner);
    if (fit.valid && fit.inlier_fraction >= options_.refine_min_inliers) {
      z = fit.pose;
      ++stats_.refinements;
      if (options_.fit_covariance_scale > 0.0) {
        info =
            fitInformation(fit, options_, options_.loop_sigma_xy_m, options_.loop_sigma_theta_rad);
      }
    }
  }
  stats_.match_wall_s += seconds(start);
  const Pose2D disagreement = between(guess, z);
  const bool agrees = std::hypot(disagreement.x, disagreement.y) <= options_.loop_agree_xy_m &&
                      std::abs(disagreement.theta) <= options_.loop_agree_theta_rad;
  if (agrees) {
    ++stats_.closures_agreeing;
    if (!options_.loop_add_agreeing) return MatchOutcome::kAgreeing;
  }
  PoseGraphEdge e;
  e.from = j;
  e.to = k;
  e.measurement = z;
  e.information = info;
  e.robust = true;
  if (!graph_.addEdge(e)) return MatchOutcome::kRejected;
  is_closure_.push_back(1);
  ++stats_.closures_accepted;
  // An agreeing closure needs no optimisation of its own (the graph is consistent there).
  return agrees ? MatchOutcome::kAgreeing : MatchOutcome::kAdded;
}

void PoseGraphBackend::optimize(BackendStep* step) {
  const auto start = std::chrono::steady_clock::now();
  for (int round = 0; round < 4; ++round) {
    const PoseGraphSummary s = graph_.optimize(options_.optimizer);
    ++stats_.optimizations;
    if (step) step->optimized = true;
    if (!s.converged) break;
    // Consistency: a closure the optimum still violates badly disagrees with the odometry and
    // the other closures; drop the worst such one and optimise again.
    int worst = -1;
    double worst_error = options_.loop_max_error_sigmas;
    for (int i = 0; i < static_cast<int>(graph_.edges().size()); ++i) {
      if (!is_closure_[i]) continue;
      const double err = graph_.edgeError(i);
      if (err > worst_error) {
        worst_error = err;
        worst = i;
      }
    }
    if (worst < 0) break;
    graph_.removeEdge(worst);
    is_closure_.erase(is_closure_.begin() + worst);
    --stats_.closures_accepted;
    ++stats_.closures_removed;
    if (step) ++step->closures_removed;
  }
  pending_optimize_ = false;
  last_optimized_keyframe_ = static_cast<int>(keyframes_.size()) - 1;
  stats_.optimize_wall_s += seconds(start);
}

void PoseGraphBackend::finish() {
  if (pending_optimize_) optimize(nullptr);
}

Pose2D PoseGraphBackend::correct(const Pose2D& frontend_pose) const {
  if (keyframes_.empty()) return frontend_pose;
  const int k = static_cast<int>(keyframes_.size()) - 1;
  return compose(graph_.pose(k), between(keyframes_[k].frontend_pose, frontend_pose));
}

std::vector<StampedPose> PoseGraphBackend::trajectory() const {
  std::vector<StampedPose> out;
  out.reserve(scans_.size());
  for (const ScanRecord& s : scans_) {
    out.push_back({s.stamp_s, compose(graph_.pose(s.keyframe), s.relative)});
  }
  return out;
}

std::vector<Pose2D> PoseGraphBackend::keyframePoses() const {
  std::vector<Pose2D> out;
  for (int i = 0; i < graph_.numNodes(); ++i) out.push_back(graph_.pose(i));
  return out;
}

std::vector<std::pair<int, int>> PoseGraphBackend::closures() const {
  std::vector<std::pair<int, int>> out;
  for (size_t i = 0; i < graph_.edges().size(); ++i) {
    if (is_closure_[i]) out.push_back({graph_.edges()[i].from, graph_.edges()[i].to});
  }
  return out;
}

std::unique_ptr<common::LogOddsGrid> PoseGraphBackend::rebuildMap(
    const common::LogOddsGridOptions& grid, const slam::MapperOptions& mapper,
    const common::GridGrowthOptions* growth) const {
  auto out = std::make_unique<common::LogOddsGrid>(grid);
  slam::Mapper m(mapper);
  if (growth) {
    common::CellBox box;
    for (size_t i = 0; i < keyframes_.size(); ++i) {
      box.add(m.rayCells(graph_.pose(static_cast<int>(i)), keyframes_[i].rays, *out));
    }
    if (!box.empty()) out->growToInclude(box, *growth);
  }
  for (size_t i = 0; i < keyframes_.size(); ++i) {
    m.integrateRays(graph_.pose(static_cast<int>(i)), keyframes_[i].rays, out.get());
  }
  return out;
}

}  // namespace mbot::slam
