#include "mbot_core/slam/particle_filter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "mbot_core/common/random.h"
#include "mbot_core/geometry/angles.h"
#include "sincos.h"

namespace mbot::slam {
namespace {

constexpr int kMaxParticles = 1000000;

bool usableWeight(double w) { return std::isfinite(w) && w > 0.0; }

const ParticleFilterOptions& validated(const ParticleFilterOptions& options) {
  const std::string error = options.validate("ParticleFilterOptions.");
  if (!error.empty()) throw std::invalid_argument(error);
  return options;
}

}  // namespace

std::string ParticleFilterOptions::validate(const std::string& prefix) const {
  if (num_particles < 1 || num_particles > kMaxParticles) {
    return prefix + "num_particles must be in [1, 1000000]";
  }
  if (!(std::isfinite(resample_ess_ratio) && resample_ess_ratio > 0.0 &&
        resample_ess_ratio <= 1.0)) {
    return prefix + "resample_ess_ratio must be in (0, 1]";
  }
  if (!(std::isfinite(alpha_slow) && alpha_slow >= 0.0 && alpha_slow <= 1.0)) {
    return prefix + "alpha_slow must be in [0, 1]";
  }
  if (!(std::isfinite(alpha_fast) && alpha_fast >= 0.0 && alpha_fast <= 1.0)) {
    return prefix + "alpha_fast must be in [0, 1]";
  }
  if (alpha_slow > 0.0 && !(alpha_slow < alpha_fast)) {
    return prefix + "alpha_slow must be < alpha_fast (or 0 to disable random particles)";
  }
  if (!(std::isfinite(max_random_fraction) && max_random_fraction >= 0.0 &&
        max_random_fraction <= 1.0)) {
    return prefix + "max_random_fraction must be in [0, 1]";
  }
  if (injection_candidates < 1 || injection_candidates > 100000) {
    return prefix + "injection_candidates must be in [1, 100000]";
  }
  if (!(std::isfinite(lost_fit) && lost_fit >= 0.0 && lost_fit <= 1.0)) {
    return prefix + "lost_fit must be in [0, 1]";
  }
  if (!(std::isfinite(fit_sigma_m) && fit_sigma_m > 0.0 && fit_sigma_m <= 10.0)) {
    return prefix + "fit_sigma_m must be in (0, 10]";
  }
  if (global_search_candidates < 0 || global_search_candidates > 1000000) {
    return prefix + "global_search_candidates must be in [0, 1000000]";
  }
  if (global_search_beams < 1 || global_search_beams > 100000) {
    return prefix + "global_search_beams must be in [1, 100000]";
  }
  if (global_search_hypotheses < 1 || global_search_hypotheses > 10000) {
    return prefix + "global_search_hypotheses must be in [1, 10000]";
  }
  if (global_search_particles < 0 || global_search_particles > kMaxParticles) {
    return prefix + "global_search_particles must be in [0, 1000000]";
  }
  if (!(std::isfinite(estimate_top_fraction) && estimate_top_fraction > 0.0 &&
        estimate_top_fraction <= 1.0)) {
    return prefix + "estimate_top_fraction must be in (0, 1]";
  }
  return action.validate(prefix + "action.");
}

void lowVarianceResampleIndices(const std::vector<double>& weights, size_t count, double offset01,
                                std::vector<int>* indices) {
  indices->resize(count);
  const size_t n = weights.size();
  if (count == 0) return;
  if (n == 0) {
    indices->clear();
    return;
  }
  double total = 0.0;
  for (double w : weights) total += usableWeight(w) ? w : 0.0;
  if (!(total > 0.0) || !std::isfinite(total)) {
    for (size_t m = 0; m < count; ++m) (*indices)[m] = static_cast<int>(m * n / count);
    return;
  }
  auto weight = [&](size_t i) { return usableWeight(weights[i]) ? weights[i] : 0.0; };
  const double step = total / static_cast<double>(count);
  const double r = std::clamp(offset01, 0.0, 1.0) * step;
  size_t i = 0;
  double c = weight(0);
  for (size_t m = 0; m < count; ++m) {
    const double u = r + static_cast<double>(m) * step;
    while (u >= c && i + 1 < n) c += weight(++i);
    (*indices)[m] = static_cast<int>(i);
  }
}

ParticleFilter::ParticleFilter(const ParticleFilterOptions& options, uint64_t seed)
    : options_(validated(options)),
      action_(std::make_unique<ActionModel>(options_.action)),
      rng_(seed) {
  particles_.assign(options_.num_particles, Particle{{}, 1.0 / options_.num_particles});
}

void ParticleFilter::setOptions(const ParticleFilterOptions& options) {
  auto action = std::make_unique<ActionModel>(validated(options).action);
  if (action_->initialized()) action->updateOdometry(action_->lastAppliedOdometry());
  action_ = std::move(action);
  const int old_n = options_.num_particles;
  const bool rebuild = options.fit_sigma_m != options_.fit_sigma_m ||
                       options.global_search_beams != options_.global_search_beams;
  options_ = options;
  if (rebuild && fit_model_) buildFitModels(fit_map_);
  options_.num_particles = old_n;
  setNumParticles(options.num_particles);
  computeEstimate();
}

size_t ParticleFilter::setFreeSpace(const common::OccupancyMap& map) {
  free_cells_.clear();
  free_cell_size_m_ = map.resolution_m;
  free_cell_cos_ = std::cos(map.origin_yaw_rad);
  free_cell_sin_ = std::sin(map.origin_yaw_rad);
  for (int row = 0; row < map.height; ++row) {
    for (int col = 0; col < map.width; ++col) {
      const int8_t v = map.at(col, row);
      if (v < 0 || v >= 50) continue;
      const double cx = col * map.resolution_m;
      const double cy = row * map.resolution_m;
      free_cells_.push_back({map.origin_x_m + free_cell_cos_ * cx - free_cell_sin_ * cy,
                             map.origin_y_m + free_cell_sin_ * cx + free_cell_cos_ * cy});
    }
  }
  buildFitModels(map);
  return free_cells_.size();
}

size_t ParticleFilter::setFreeSpace(const common::LogOddsGrid& grid) {
  free_cells_.clear();
  free_cell_size_m_ = grid.resolutionM();
  free_cell_cos_ = 1.0;
  free_cell_sin_ = 0.0;
  const float threshold = grid.options().occupied_threshold;
  for (int row = 0; row < grid.height(); ++row) {
    for (int col = 0; col < grid.width(); ++col) {
      if (!grid.observed(col, row) || grid.at(col, row) > threshold) continue;
      free_cells_.push_back(
          {grid.originXM() + col * grid.resolutionM(), grid.originYM() + row * grid.resolutionM()});
    }
  }
  buildFitModels(grid.toOccupancyMap());
  return free_cells_.size();
}

void ParticleFilter::buildFitModels(const common::OccupancyMap& map) {
  if (&map != &fit_map_) fit_map_ = map;
  // Per ray log(exp(-d^2 / (2 sigma^2)) + 0.05): 0 on a wall, log(1.05) at most, about
  // log(0.05) = -3 beyond 3 sigma or off the map. exp(mean) is the fit in (0.05, 1.05].
  GaussianLikelihoodFieldOptions fit;
  fit.sigma_hit_m = options_.fit_sigma_m;
  fit.z_hit = 1.0;
  fit.z_rand = 0.05;
  fit.range_max_m = 1.0;
  fit.max_dist_m = 3.0 * options_.fit_sigma_m;
  fit.rays.interpolate = true;
  fit.distance_to_cell_edge = true;
  fit_model_ = std::make_unique<GaussianLikelihoodField>(fit);
  fit_model_->setMap(fit_map_);
  // The coarse search field is twice as wide, so a candidate a few cells and degrees off the
  // true pose still scores well; cell lookups and few rays keep thousands of candidates cheap.
  GaussianLikelihoodFieldOptions coarse = fit;
  coarse.sigma_hit_m = 2.0 * options_.fit_sigma_m;
  coarse.max_dist_m = 6.0 * options_.fit_sigma_m;
  coarse.rays.interpolate = false;
  coarse.rays.max_beams = options_.global_search_beams;
  search_model_ = std::make_unique<GaussianLikelihoodField>(coarse);
  search_model_->setMap(fit_map_);
}

bool ParticleFilter::searchEnabled() const {
  return options_.alpha_slow > 0.0 && !free_cells_.empty() && fit_model_ != nullptr;
}

double ParticleFilter::fitOf(const geometry::Pose2D& pose) const {
  if (fit_scan_.empty()) return 0.0;
  return std::min(1.0, std::exp(fit_model_->logLikelihood(fit_scan_, pose) /
                                static_cast<double>(fit_scan_.size())));
}

geometry::Pose2D ParticleFilter::refine(const geometry::Pose2D& start, double* fit) const {
  // Coordinate hill climbing on the fit: from steps of about a coarse-field width down to a
  // tenth of a cell, moving while a step in x, y or theta improves it.
  geometry::Pose2D best = start;
  double best_ll = fit_model_->logLikelihood(fit_scan_, best);
  double step_xy = options_.fit_sigma_m;
  double step_theta = 0.04;
  for (int level = 0; level < 4; ++level) {
    for (int moves = 0; moves < 8; ++moves) {
      bool improved = false;
      for (int k = 0; k < 6; ++k) {
        geometry::Pose2D p = best;
        const double sign = (k % 2 == 0) ? 1.0 : -1.0;
        if (k < 2) {
          p.x += sign * step_xy;
        } else if (k < 4) {
          p.y += sign * step_xy;
        } else {
          p.theta = geometry::wrapAngle(p.theta + sign * step_theta);
        }
        const double ll = fit_model_->logLikelihood(fit_scan_, p);
        if (ll > best_ll) {
          best_ll = ll;
          best = p;
          improved = true;
        }
      }
      if (!improved) break;
    }
    step_xy *= 0.5;
    step_theta *= 0.5;
  }
  *fit = std::min(1.0, std::exp(best_ll / static_cast<double>(fit_scan_.size())));
  return best;
}

void ParticleFilter::globalSearch(UpdateResult* result) {
  // Coarse scores of uniform free poses; keep the best global_search_hypotheses.
  const int candidates = options_.global_search_candidates;
  const size_t keep = static_cast<size_t>(std::min(options_.global_search_hypotheses, candidates));
  search_scored_.clear();
  search_scored_.reserve(candidates);
  for (int k = 0; k < candidates; ++k) {
    const geometry::Pose2D pose = randomFreePose();
    search_scored_.emplace_back(search_model_->logLikelihood(search_scan_, pose), pose);
  }
  auto better = [](const auto& a, const auto& b) { return a.first > b.first; };
  if (keep < search_scored_.size()) {
    std::nth_element(search_scored_.begin(), search_scored_.begin() + (keep - 1),
                     search_scored_.end(), better);
    search_scored_.resize(keep);
  }
  // Refine, keep those that explain the scan better than the estimate.
  hypotheses_.clear();
  for (const auto& scored : search_scored_) {
    double fit = 0.0;
    const geometry::Pose2D pose = refine(scored.second, &fit);
    result->best_search_fit = std::max(result->best_search_fit, fit);
    if (fit > result->fit) hypotheses_.emplace_back(fit, pose);
  }
}

geometry::Pose2D ParticleFilter::randomFreePose() {
  const size_t n = free_cells_.size();
  const size_t k = std::min(n - 1, static_cast<size_t>(common::uniform01(rng_) * n));
  const double u = common::uniform01(rng_) * free_cell_size_m_;
  const double v = common::uniform01(rng_) * free_cell_size_m_;
  const double theta = geometry::wrapAngle(-M_PI + 2.0 * M_PI * common::uniform01(rng_));
  return {free_cells_[k].x_m + free_cell_cos_ * u - free_cell_sin_ * v,
          free_cells_[k].y_m + free_cell_sin_ * u + free_cell_cos_ * v, theta};
}

void ParticleFilter::onInitialized() {
  pending_first_update_ = true;
  computeEstimate();
}

void ParticleFilter::initializeAroundPose(const geometry::Pose2D& mean, double std_x_m,
                                          double std_y_m, double std_theta_rad) {
  const double w = 1.0 / particles_.size();
  for (Particle& p : particles_) {
    p.pose.x = mean.x + std::abs(std_x_m) * common::gaussian(rng_);
    p.pose.y = mean.y + std::abs(std_y_m) * common::gaussian(rng_);
    p.pose.theta =
        geometry::wrapAngle(mean.theta + std::abs(std_theta_rad) * common::gaussian(rng_));
    p.weight = w;
  }
  onInitialized();
}

bool ParticleFilter::initializeUniform() {
  if (free_cells_.empty()) return false;
  const double w = 1.0 / particles_.size();
  for (Particle& p : particles_) {
    p.pose = randomFreePose();
    p.weight = w;
  }
  onInitialized();
  return true;
}

void ParticleFilter::setParticles(const ParticleVector& particles) {
  if (particles.empty()) return;
  particles_ = particles;
  normalizeOrReset();
  onInitialized();
}

void ParticleFilter::setNumParticles(int n) {
  if (n < 1 || n > kMaxParticles) {
    throw std::invalid_argument("ParticleFilter::setNumParticles: n must be in [1, 1000000]");
  }
  if (static_cast<size_t>(n) == particles_.size()) return;
  weights_.resize(particles_.size());
  for (size_t i = 0; i < particles_.size(); ++i) weights_[i] = particles_[i].weight;
  lowVarianceResampleIndices(weights_, n, common::uniform01(rng_), &indices_);
  scratch_particles_.resize(n);
  for (int m = 0; m < n; ++m) {
    scratch_particles_[m] = particles_[indices_[m]];
    scratch_particles_[m].weight = 1.0 / n;
  }
  particles_.swap(scratch_particles_);
  options_.num_particles = n;
  computeEstimate();
}

void ParticleFilter::normalizeOrReset() {
  double total = 0.0;
  for (const Particle& p : particles_) total += usableWeight(p.weight) ? p.weight : 0.0;
  const bool ok = total > 0.0 && std::isfinite(total);
  const double uniform = 1.0 / particles_.size();
  for (Particle& p : particles_) {
    p.weight = ok ? (usableWeight(p.weight) ? p.weight / total : 0.0) : uniform;
  }
}

void ParticleFilter::computeEstimate() {
  const size_t n = particles_.size();
  size_t k = static_cast<size_t>(std::ceil(options_.estimate_top_fraction * n - 1e-9));
  k = std::clamp<size_t>(k, 1, n);
  indices_.resize(n);
  std::iota(indices_.begin(), indices_.end(), 0);
  if (k < n) {
    std::nth_element(indices_.begin(), indices_.begin() + (k - 1), indices_.end(),
                     [this](int a, int b) { return particles_[a].weight > particles_[b].weight; });
  }
  double sw = 0.0;
  for (size_t j = 0; j < k; ++j) sw += particles_[indices_[j]].weight;
  const bool uniform = !(sw > 0.0) || !std::isfinite(sw);
  double x = 0.0, y = 0.0, s = 0.0, c = 0.0;
  for (size_t j = 0; j < k; ++j) {
    const Particle& p = particles_[indices_[j]];
    const double w = uniform ? 1.0 / k : p.weight / sw;
    x += w * p.pose.x;
    y += w * p.pose.y;
    double st = 0.0, ct = 0.0;
    detail::sinCos(p.pose.theta, &st, &ct);
    s += w * st;
    c += w * ct;
  }
  estimate_ = {x, y, std::atan2(s, c)};
}

void ParticleFilter::resample(double random_probability, const LikelihoodField& model,
                              UpdateResult* result) {
  const size_t n = particles_.size();
  weights_.resize(n);
  for (size_t i = 0; i < n; ++i) weights_[i] = particles_[i].weight;
  lowVarianceResampleIndices(weights_, n, common::uniform01(rng_), &indices_);
  scratch_particles_.resize(n);
  const double w = 1.0 / n;
  int random = 0;
  for (size_t m = 0; m < n; ++m) {
    if (random_probability > 0.0 && common::uniform01(rng_) < random_probability) {
      // Sensor-based injection: the best of injection_candidates uniform free poses for the
      // current scan (1 = Thrun's uniform injection). A kidnapped robot's new pose is a speck
      // in (x, y, theta); scoring candidates finds it in a few updates instead of hundreds.
      geometry::Pose2D best = randomFreePose();
      if (options_.injection_candidates > 1 && !scan_.empty() && model.hasMap()) {
        double best_ll = model.logLikelihood(scan_, best);
        for (int k = 1; k < options_.injection_candidates; ++k) {
          const geometry::Pose2D candidate = randomFreePose();
          const double ll = model.logLikelihood(scan_, candidate);
          if (ll > best_ll) {
            best_ll = ll;
            best = candidate;
          }
        }
      }
      scratch_particles_[m].pose = best;
      ++random;
    } else {
      scratch_particles_[m].pose = particles_[indices_[m]].pose;
    }
    scratch_particles_[m].weight = w;
  }
  // Lost-robot search hypotheses (step 7) replace random slots, in jittered copies. When some
  // fit like a correct pose (>= lost_fit) while the estimate does not, they take every slot:
  // the filter's sensor model may prefer the look-alike cloud it already has (the simplified
  // field scores end points inside thick walls above those on the faces), so as long as that
  // cloud survives it can win the next weighting again.
  size_t confident = 0;
  for (const auto& h : hypotheses_) confident += h.first >= options_.lost_fit ? 1 : 0;
  if (confident > 0 && options_.global_search_particles > 0) {
    std::stable_partition(hypotheses_.begin(), hypotheses_.end(),
                          [this](const auto& h) { return h.first >= options_.lost_fit; });
    hypotheses_.resize(confident);
  }
  const int slots = confident > 0 && options_.global_search_particles > 0
                        ? static_cast<int>(n)
                        : std::min<int>(options_.global_search_particles, static_cast<int>(n));
  if (!hypotheses_.empty() && slots > 0) {
    for (int j = 0; j < slots; ++j) {
      const geometry::Pose2D& h = hypotheses_[j % hypotheses_.size()].second;
      const size_t m = slots == static_cast<int>(n)
                           ? static_cast<size_t>(j)
                           : std::min(n - 1, static_cast<size_t>(common::uniform01(rng_) * n));
      scratch_particles_[m].pose = {h.x + 0.01 * common::gaussian(rng_),
                                    h.y + 0.01 * common::gaussian(rng_),
                                    geometry::wrapAngle(h.theta + 0.01 * common::gaussian(rng_))};
    }
    result->search_particles = slots;
  }
  hypotheses_.clear();
  particles_.swap(scratch_particles_);
  result->resampled = true;
  result->random_particles = random;
}

UpdateResult ParticleFilter::update(const geometry::Pose2D& odom, const common::LaserRays& rays,
                                    const LikelihoodField& model) {
  UpdateResult result;
  result.moved = action_->updateOdometry(odom);
  const bool forced = pending_first_update_ && options_.force_first_update;
  if (!result.moved && !forced) {
    result.w_slow = w_slow_;
    result.w_fast = w_fast_;
    return result;
  }
  result.updated = true;
  pending_first_update_ = false;
  if (result.moved) action_->apply(&particles_, rng_);

  prepareScan(rays, model.rayOptions(), &scan_);
  result.rays_used = static_cast<int>(scan_.size());
  const size_t n = particles_.size();
  if (scan_.empty() || !model.hasMap()) {
    // No measurement: the motion is applied, the weights stay.
    double sum2 = 0.0;
    for (const Particle& p : particles_) sum2 += p.weight * p.weight;
    result.ess = sum2 > 0.0 ? 1.0 / sum2 : 0.0;
    result.w_slow = w_slow_;
    result.w_fast = w_fast_;
    computeEstimate();
    last_update_ = result;
    return result;
  }

  model.logLikelihoods(scan_, particles_, &log_likelihoods_);
  // Log weights; w_avg from the per-ray geometric mean likelihoods.
  const double inv_rays = 1.0 / static_cast<double>(scan_.size());
  double w_avg = 0.0;
  double max_lw = -std::numeric_limits<double>::infinity();
  // After resampling every prior is 1 / N: its log is taken once, not per particle.
  double last_prior = 0.0, last_log_prior = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double ll = log_likelihoods_[i];
    const double prior = particles_[i].weight;
    double lw = -std::numeric_limits<double>::infinity();
    if (std::isfinite(ll) && usableWeight(prior)) {
      w_avg += prior * std::exp(ll * inv_rays);
      if (prior != last_prior) {
        last_prior = prior;
        last_log_prior = std::log(prior);
      }
      lw = last_log_prior + ll;
    }
    log_likelihoods_[i] = lw;
    max_lw = std::max(max_lw, lw);
  }
  double total = 0.0;
  if (std::isfinite(max_lw)) {
    for (size_t i = 0; i < n; ++i) {
      const double w = std::exp(log_likelihoods_[i] - max_lw);
      particles_[i].weight = w;
      total += w;
    }
  }
  if (total > 0.0 && std::isfinite(total)) {
    for (Particle& p : particles_) p.weight /= total;
  } else {
    for (Particle& p : particles_) p.weight = 1.0 / n;
    result.weights_reset = true;
  }
  double sum2 = 0.0;
  for (const Particle& p : particles_) sum2 += p.weight * p.weight;
  result.ess = 1.0 / sum2;

  result.w_avg = w_avg;
  if (options_.alpha_slow > 0.0 && std::isfinite(w_avg) && w_avg > 0.0) {
    w_slow_ = w_slow_ > 0.0 ? w_slow_ + options_.alpha_slow * (w_avg - w_slow_) : w_avg;
    w_fast_ = w_fast_ > 0.0 ? w_fast_ + options_.alpha_fast * (w_avg - w_fast_) : w_avg;
  }
  result.w_slow = w_slow_;
  result.w_fast = w_fast_;

  computeEstimate();

  hypotheses_.clear();
  if (searchEnabled()) {
    prepareScan(rays, fit_model_->rayOptions(), &fit_scan_);
    result.fit = fitOf(estimate_);
    if (result.fit < options_.lost_fit) {
      // The estimate is scored as the search hypotheses are, after hill climbing: a correct
      // pose that is a little off (or the sensor model's bias) is not taken for a lost one.
      double refined = 0.0;
      refine(estimate_, &refined);
      result.fit = std::max(result.fit, refined);
    }
    result.lost = result.fit < options_.lost_fit;
    if (result.lost && options_.global_search_candidates > 0 && !fit_scan_.empty()) {
      prepareScan(rays, search_model_->rayOptions(), &search_scan_);
      globalSearch(&result);
    }
  }

  if (options_.resample_ess_ratio >= 1.0 || result.ess < options_.resample_ess_ratio * n) {
    double p_random = 0.0;
    if (options_.alpha_slow > 0.0 && w_slow_ > 0.0 && !free_cells_.empty()) {
      p_random = std::clamp(1.0 - w_fast_ / w_slow_, 0.0, options_.max_random_fraction);
    }
    resample(p_random, model, &result);
  }
  last_update_ = result;
  return result;
}

}  // namespace mbot::slam
