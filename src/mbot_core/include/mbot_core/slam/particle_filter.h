// Monte Carlo Localization (seed report II-B-2c): a particle filter with the odometry action
// model (action_model.h), a likelihood-field sensor model (sensor_model.h), low-variance
// resampling and augmented MCL random-particle injection (Thrun, Probabilistic Robotics,
// Table 8.3).
//
// One update(odom, rays, model):
//  1. the action model is fed the odometry pose; when its gates say the robot has not moved the
//     update stops there (nothing changes) -- except the first update after an initialize*(),
//     which weights and resamples anyway when force_first_update is set;
//  2. every particle is moved by a sample of the action model;
//  3. log w_i += log p(z | x_i, m), then subtract the max, exp, normalize. A non-finite or zero
//     total resets the weights to uniform (reported in UpdateResult::weights_reset);
//  4. the estimate is computed from these weights (before resampling, so injected random
//     particles do not bias it);
//  5. w_slow / w_fast follow the mean likelihood; w_avg uses the per-ray geometric mean
//     likelihood exp(log p(z | x_i, m) / rays_used) of each particle (prior-weighted), so its
//     scale does not depend on the number of rays and never underflows;
//  6. when ESS = 1 / sum(w_i^2) < resample_ess_ratio * N (always with the default 1), low-variance
//     resampling; each slot is instead a random particle with probability
//     min(max_random_fraction, max(0, 1 - w_fast / w_slow)) (only when a free-space map was
//     given and alpha_slow > 0): the most likely, under the current scan, of
//     injection_candidates poses drawn uniformly over the free cells with uniform headings;
//  7. lost-robot search (only with a free-space map, alpha_slow > 0 and
//     global_search_candidates > 0): the fit of the estimate, the geometric mean per ray of
//     exp(-d^2 / (2 fit_sigma_m^2)) (floored at 0.05) with d the distance of the ray's end point
//     to the nearest occupied cell, is a normalised measure in (0, 1] that does not depend on
//     the sensor model's scale (about 0.95 for a correct pose in a known map). While it is below
//     lost_fit the filter is lost: global_search_candidates uniform free poses are scored with a
//     coarse field (2 fit_sigma_m, global_search_beams rays), the best global_search_hypotheses
//     are refined by hill climbing on the fit (the estimate too, before it is called lost).
//     Hypotheses that fit like a correct pose (>= lost_fit) take every slot of the resampled set
//     (jittered copies, shared evenly), since the filter's own sensor model may prefer the
//     look-alike cloud it has; otherwise those that fit better than the estimate replace
//     global_search_particles random slots and the sensor model decides on the next update.
//     A good fit stops the search, so tracking costs one fit evaluation per update.
#pragma once

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "mbot_core/common/laser_rays.h"
#include "mbot_core/common/log_odds_grid.h"
#include "mbot_core/common/occupancy_map.h"
#include "mbot_core/geometry/pose2d.h"
#include "mbot_core/slam/action_model.h"
#include "mbot_core/slam/likelihood_field.h"
#include "mbot_core/slam/particle.h"
#include "mbot_core/slam/sensor_model.h"

namespace mbot::slam {

struct ParticleFilterOptions {
  int num_particles = 1000;  // in [1, 1000000]
  // Resample when ESS < resample_ess_ratio * N; >= 1 resamples every update (the seed's
  // behaviour, default); in (0, 1].
  double resample_ess_ratio = 1.0;
  // Augmented MCL averages; 0 <= alpha_slow < alpha_fast <= 1. alpha_slow = 0 disables random
  // particle injection (plain MCL).
  double alpha_slow = 0.001;
  double alpha_fast = 0.1;
  // Upper bound on the injection probability max(0, 1 - w_fast / w_slow), in [0, 1]. Without
  // it a kidnapped filter spirals: the random particles' own low likelihood keeps w_fast low,
  // so almost every particle is replaced again and a found pose can never gather particles.
  double max_random_fraction = 0.5;
  // Each injected particle is the most likely of this many uniform free-space poses under the
  // current scan (sensor-based resetting, as in Mixture MCL); 1 = plain uniform injection
  // (Thrun Table 8.3). In [1, 100000].
  int injection_candidates = 20;
  // Lost-robot search (file comment, step 7). lost_fit in [0, 1] (0 = never lost, no search);
  // fit_sigma_m > 0; global_search_candidates in [0, 1000000] (0 = off);
  // global_search_beams >= 1; global_search_hypotheses >= 1; global_search_particles in
  // [0, num_particles] (clamped to the particle count).
  double lost_fit = 0.95;
  double fit_sigma_m = 0.05;
  int global_search_candidates = 5000;
  int global_search_beams = 40;
  int global_search_hypotheses = 10;
  int global_search_particles = 100;
  // The estimate uses the highest-weight ceil(estimate_top_fraction * N) particles (their
  // weights renormalized); 1 = all particles (default). Lower values follow the dominant mode
  // when the cloud is still multi-modal. In (0, 1].
  double estimate_top_fraction = 1.0;
  // Weight and resample on the first update after initialize*() even without motion.
  bool force_first_update = true;
  ActionModelOptions action;

  // Empty when valid, else a message naming the first bad field (prefix + field name).
  std::string validate(const std::string& prefix = "") const;
};

struct UpdateResult {
  bool updated = false;  // false: no motion past the gates, nothing was done
  bool moved = false;    // the action model was applied
  bool resampled = false;
  bool weights_reset = false;  // the likelihoods were unusable (NaN / all zero): uniform weights
  int rays_used = 0;           // hit rays the sensor model scored
  int random_particles = 0;    // injected during this update's resampling
  // Fit of the estimate to the scan in (0, 1] (step 7; 0 when not computed: no free-space map,
  // no injection, or no rays).
  double fit = 0.0;
  bool lost = false;             // fit < lost_fit: the global search ran
  int search_particles = 0;      // particles set to refined search hypotheses (N: a reset)
  double best_search_fit = 0.0;  // best refined hypothesis' fit (when lost)
  double ess = 0.0;              // effective sample size of the weights before resampling
  double w_avg = 0.0;            // mean per-ray geometric-mean likelihood
  double w_slow = 0.0;
  double w_fast = 0.0;
};

// Low-variance (systematic) resampling indices: `count` draws from normalized `weights` with one
// offset in [0, 1) (scaled by 1 / count). Particle i is copied floor(count w_i) or
// ceil(count w_i) times. Negative or NaN weights count as 0; if they all are, uniform.
void lowVarianceResampleIndices(const std::vector<double>& weights, size_t count, double offset01,
                                std::vector<int>* indices);

class ParticleFilter {
 public:
  // `options` must be valid; throws std::invalid_argument with validate()'s message otherwise.
  // All randomness comes from a std::mt19937_64 seeded with `seed`. The filter starts with
  // num_particles particles at the origin; call an initialize*() first.
  ParticleFilter(const ParticleFilterOptions& options, uint64_t seed);

  const ParticleFilterOptions& options() const { return options_; }
  // Replaces the options live (dynamic reconfigure), keeping the particles, w_slow / w_fast and
  // the action model's odometry reference; a different num_particles resamples as
  // setNumParticles(). Throws std::invalid_argument (and changes nothing) for invalid options.
  void setOptions(const ParticleFilterOptions& options);

  // Free space for uniform initialization and random injection: cells with value in [0, 50)
  // (not unknown, not occupied; as sim::World) of a known map, or the observed cells at or
  // below the occupied threshold of a log-odds grid (SLAM). Poses are uniform within a cell,
  // headings uniform. Returns the number of free cells.
  size_t setFreeSpace(const common::OccupancyMap& map);
  size_t setFreeSpace(const common::LogOddsGrid& grid);
  size_t freeCellCount() const { return free_cells_.size(); }

  // Gaussian cloud around `mean` (std devs in m, m, rad; >= 0), uniform weights.
  void initializeAroundPose(const geometry::Pose2D& mean, double std_x_m, double std_y_m,
                            double std_theta_rad);
  // Uniform over the free space; returns false (particles unchanged) if there is none.
  bool initializeUniform();
  // Replaces the particle set (weights normalized; uniform if they are unusable).
  void setParticles(const ParticleVector& particles);
  // Changes N by low-variance resampling of the current set (a no-op for the same N);
  // n in [1, 1000000], else std::invalid_argument.
  void setNumParticles(int n);

  // One filter step (see the file comment). `model` must have a map.
  UpdateResult update(const geometry::Pose2D& odom, const common::LaserRays& rays,
                      const LikelihoodField& model);

  const ParticleVector& particles() const { return particles_; }
  int numParticles() const { return static_cast<int>(particles_.size()); }
  // Weighted mean x, y and circular mean heading (see estimate_top_fraction), from the last
  // update or initialization.
  const geometry::Pose2D& estimate() const { return estimate_; }
  const UpdateResult& lastUpdate() const { return last_update_; }
  double wSlow() const { return w_slow_; }
  double wFast() const { return w_fast_; }
  ActionModel& actionModel() { return *action_; }
  const ActionModel& actionModel() const { return *action_; }
  std::mt19937_64& rng() { return rng_; }

 private:
  geometry::Pose2D randomFreePose();
  void computeEstimate();
  void normalizeOrReset();
  void resample(double random_probability, const LikelihoodField& model, UpdateResult* result);
  void onInitialized();
  void buildFitModels(const common::OccupancyMap& map);
  bool searchEnabled() const;
  double fitOf(const geometry::Pose2D& pose) const;
  geometry::Pose2D refine(const geometry::Pose2D& start, double* fit) const;
  void globalSearch(UpdateResult* result);

  ParticleFilterOptions options_;
  std::unique_ptr<ActionModel> action_;
  std::mt19937_64 rng_;
  ParticleVector particles_;
  ParticleVector scratch_particles_;
  PreparedScan scan_;
  std::vector<double> log_likelihoods_;
  std::vector<double> weights_;
  std::vector<int> indices_;
  struct FreeCell {
    double x_m;  // world position of the cell's lower-left corner
    double y_m;
  };
  std::vector<FreeCell> free_cells_;
  // Step 7: fit_model_ (fit_sigma_m, bilinear, all rays) and search_model_ (coarse), built from
  // the free-space map in setFreeSpace(); fit_scan_ / search_scan_ are the current scan for them.
  std::unique_ptr<GaussianLikelihoodField> fit_model_;
  std::unique_ptr<GaussianLikelihoodField> search_model_;
  common::OccupancyMap fit_map_;
  PreparedScan fit_scan_;
  PreparedScan search_scan_;
  std::vector<std::pair<double, geometry::Pose2D>> search_scored_;
  std::vector<std::pair<double, geometry::Pose2D>> hypotheses_;
  double free_cell_size_m_ = 0.05;
  double free_cell_cos_ = 1.0;  // yaw of the free-space map's origin
  double free_cell_sin_ = 0.0;
  double w_slow_ = 0.0;
  double w_fast_ = 0.0;
  bool pending_first_update_ = true;
  geometry::Pose2D estimate_;
  UpdateResult last_update_;
};

}  // namespace mbot::slam
