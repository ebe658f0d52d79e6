// Offline kidnapped-robot trials (the fast twin of test/kidnapped.test): SlamSystem in
// localization mode on a map_server map, the robot turning on the spot at 1 rad/s, 8 scans a
// second ray-cast in the same map (range noise, dropouts), noisy odometry; after a few seconds
// at the start pose it is teleported to each kidnap pose in turn and must be back within
// 0.1 m for 2 s, within 15 s. Prints the recovery rate and times per kidnap over many seeds.
//
//   kidnap_sim src/mbot_sim/worlds/maze.yaml [--seeds 50] [--first-seed 1] [--particles 1000]
//              [--candidates 50] [--kidnap x,y,theta]... [--verbose]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "mbot_core/common/map_io.h"
#include "mbot_core/common/random.h"
#include "mbot_core/geometry/angles.h"
#include "mbot_core/geometry/pose2d.h"
#include "mbot_core/sim/world.h"
#include "mbot_core/slam/slam_system.h"

namespace {

using mbot::geometry::Pose2D;
namespace common = mbot::common;
namespace slam = mbot::slam;
namespace sim = mbot::sim;

constexpr double kScanRateHz = 8.0;
constexpr double kTurnRadps = 1.0;
constexpr double kMaxRangeM = 5.0;
constexpr double kRecoverS = 15.0;
constexpr double kWindowS = 17.0;

common::LaserRays scanAt(const sim::World& world, const Pose2D& pose, std::mt19937_64& rng) {
  common::LaserRays scan;
  for (int i = 0; i < 360; ++i) {
    const double a = -M_PI + 2.0 * M_PI * i / 360.0;
    double r = world.castRay(pose.x, pose.y, pose.theta + a, 12.0);
    if (r < 0.15 || common::uniform01(rng) < 0.01) continue;  // too close / dropout
    r += (0.005 + 0.005 * r) * common::gaussian(rng);
    common::LaserRay ray;
    ray.hit = r < kMaxRangeM;
    if (!ray.hit) r = kMaxRangeM;
    ray.end_x = static_cast<float>(r * std::cos(a));
    ray.end_y = static_cast<float>(r * std::sin(a));
    scan.rays.push_back(ray);
  }
  return scan;
}

// The config of src/mbot_bringup/config/mbot_slam.yaml for localization.
slam::SlamSystemOptions yamlOptions() {
  slam::SlamSystemOptions o;
  o.mode = slam::SlamMode::kLocalization;
  o.filter.num_particles = 1000;
  o.filter.injection_candidates = 50;
  o.filter.estimate_top_fraction = 0.5;
  o.simplified.rays.interpolate = true;
  return o;
}

struct Stats {
  int trials = 0;
  int recovered = 0;
  double sum_s = 0.0;
  double max_s = 0.0;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: %s map.yaml [--seeds N] [--particles N] [--candidates N] "
                 "[--kidnap x,y,theta]... [--verbose]\n",
                 argv[0]);
    return 2;
  }
  int seeds = 50;
  int first_seed = 1;
  bool verbose = false;
  slam::SlamSystemOptions options = yamlOptions();
  std::vector<Pose2D> kidnaps;
  int random_kidnaps = 0;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seeds" && i + 1 < argc) {
      seeds = std::atoi(argv[++i]);
    } else if (a == "--first-seed" && i + 1 < argc) {
      first_seed = std::atoi(argv[++i]);
    } else if (a == "--particles" && i + 1 < argc) {
      options.filter.num_particles = std::atoi(argv[++i]);
    } else if (a == "--lost-fit" && i + 1 < argc) {
      options.filter.lost_fit = std::atof(argv[++i]);
    } else if (a == "--search" && i + 1 < argc) {
      options.filter.global_search_candidates = std::atoi(argv[++i]);
    } else if (a == "--search-beams" && i + 1 < argc) {
      options.filter.global_search_beams = std::atoi(argv[++i]);
    } else if (a == "--hypotheses" && i + 1 < argc) {
      options.filter.global_search_hypotheses = std::atoi(argv[++i]);
    } else if (a == "--search-particles" && i + 1 < argc) {
      options.filter.global_search_particles = std::atoi(argv[++i]);
    } else if (a == "--candidates" && i + 1 < argc) {
      options.filter.injection_candidates = std::atoi(argv[++i]);
    } else if (a == "--kidnap" && i + 1 < argc) {
      Pose2D p;
      if (std::sscanf(argv[++i], "%lf,%lf,%lf", &p.x, &p.y, &p.theta) != 3) return 2;
      kidnaps.push_back(p);
    } else if (a == "--random-kidnaps" && i + 1 < argc) {
      random_kidnaps = std::atoi(argv[++i]);
    } else if (a == "--verbose") {
      verbose = true;
    } else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  if (kidnaps.empty() && random_kidnaps == 0)
    kidnaps = {{1.8, 1.2, 2.0}, {2.4, 1.8, -1.0}, {0.6, 2.4, -1.0}};

  mbot::common::OccupancyMap map;
  std::string error;
  if (!mbot::common::loadMap(argv[1], &map, &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  const sim::World world(map);
  // The filter's fit (ParticleFilter step 7), to print the truth's fit with --verbose.
  slam::GaussianLikelihoodFieldOptions fit_options;
  fit_options.sigma_hit_m = options.filter.fit_sigma_m;
  fit_options.z_hit = 1.0;
  fit_options.z_rand = 0.05;
  fit_options.range_max_m = 1.0;
  fit_options.max_dist_m = 3.0 * options.filter.fit_sigma_m;
  fit_options.rays.interpolate = true;
  fit_options.distance_to_cell_edge = true;
  slam::GaussianLikelihoodField fit_model(fit_options);
  fit_model.setMap(map);
  auto fitAt = [&](const common::LaserRays& rays, const Pose2D& pose) {
    slam::PreparedScan scan;
    slam::prepareScan(rays, fit_model.rayOptions(), &scan);
    return scan.empty() ? 0.0 : std::exp(fit_model.logLikelihood(scan, pose) / scan.size());
  };
  // --random-kidnaps: poses uniform over the free space at least 0.15 m from any wall.
  std::mt19937_64 kidnap_rng(12345);
  while (static_cast<int>(kidnaps.size()) < random_kidnaps) {
    const double x = map.origin_x_m + common::uniform01(kidnap_rng) * map.width * map.resolution_m;
    const double y = map.origin_y_m + common::uniform01(kidnap_rng) * map.height * map.resolution_m;
    if (world.discCollides(x, y, 0.15)) continue;
    kidnaps.push_back({x, y, -M_PI + 2.0 * M_PI * common::uniform01(kidnap_rng)});
  }
  std::vector<Stats> stats(kidnaps.size());
  // Wall time of SlamSystem::update, split by whether the filter was lost (the search ran).
  double lost_ms = 0.0, tracking_ms = 0.0;
  int lost_updates = 0, other_updates = 0;
  int tracking_updates = 0;
  int tracking_lost = 0;
  int never_localized = 0;
  const double dt = 1.0 / kScanRateHz;
  for (int seed = first_seed; seed < first_seed + seeds; ++seed) {
    std::mt19937_64 rng(common::deriveSeed(seed, 99));
    slam::SlamSystem system(options, seed);
    if (!system.setKnownMap(map, &error)) {
      std::fprintf(stderr, "%s\n", error.c_str());
      return 1;
    }
    Pose2D truth{0.0, 0.0, 0.0};
    Pose2D odom{0.3, -0.2, 0.5};  // the odom frame is anywhere
    double t = 0.0;
    // Runs until the error is < 0.1 m for 2 s (returns the time it first fell under) or until
    // `window_s` passed (returns -1).
    auto run = [&](double window_s) {
      const double start = t;
      double good_since = -1.0;
      while (t < start + window_s) {
        t += dt;
        const double dtheta = kTurnRadps * dt;
        truth.theta = mbot::geometry::wrapAngle(truth.theta + dtheta);
        // Odometry of a turn on the spot: 2 % rotation error, a little slip.
        odom = mbot::geometry::compose(
            odom, Pose2D{0.001 * common::gaussian(rng), 0.001 * common::gaussian(rng),
                         dtheta * (1.0 + 0.02 * common::gaussian(rng))});
        const common::LaserRays rays = scanAt(world, truth, rng);
        const auto t0 = std::chrono::steady_clock::now();
        const slam::SlamUpdate u = system.update(odom, rays);
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count();
        if (u.filter.lost) {
          lost_ms += ms;
          ++lost_updates;
        } else if (u.localized) {
          tracking_ms += ms;
          ++other_updates;
        }
        const double e = std::hypot(u.pose.x - truth.x, u.pose.y - truth.y);
        if (e < 0.05 && u.localized) {
          ++tracking_updates;
          if (u.filter.lost) ++tracking_lost;
        }
        if (verbose) {
          std::printf(
              "  t %.3f err %.3f est (%.2f %.2f %.2f) random %d fit %.3f lost %d "
              "search %d best %.3f w_fast/w_slow %.3f truth fit %.3f\n",
              t - start, e, u.pose.x, u.pose.y, u.pose.theta, u.filter.random_particles,
              u.filter.fit, u.filter.lost, u.filter.search_particles, u.filter.best_search_fit,
              u.filter.w_slow > 0.0 ? u.filter.w_fast / u.filter.w_slow : 0.0, fitAt(rays, truth));
        }
        if (e < 0.1) {
          if (good_since < 0.0) good_since = t;
          if (t - good_since >= 2.0) return good_since - start;
        } else {
          good_since = -1.0;
        }
      }
      return -1.0;
    };
    if (run(20.0) < 0.0) {
      ++never_localized;
      continue;
    }
    for (size_t k = 0; k < kidnaps.size(); ++k) {
      truth = kidnaps[k];
      const double r = run(kWindowS);
      Stats& s = stats[k];
      ++s.trials;
      const bool ok = r >= 0.0 && r <= kRecoverS;
      if (ok) {
        ++s.recovered;
        s.sum_s += r;
        s.max_s = std::max(s.max_s, r);
      }
      if (verbose || !ok) {
        std::printf("seed %d kidnap (%.1f, %.1f): %s\n", seed, kidnaps[k].x, kidnaps[k].y,
                    ok ? std::to_string(r).c_str() : "FAILED");
      }
    }
  }
  int all = 0, ok = 0;
  for (size_t k = 0; k < kidnaps.size(); ++k) {
    const Stats& s = stats[k];
    all += s.trials;
    ok += s.recovered;
    std::printf("kidnap (%.1f, %.1f, %.1f): %d / %d recovered, mean %.2f s, max %.2f s\n",
                kidnaps[k].x, kidnaps[k].y, kidnaps[k].theta, s.recovered, s.trials,
                s.recovered ? s.sum_s / s.recovered : 0.0, s.max_s);
  }
  std::printf("total %d / %d recovered, %d runs never localized at the start\n", ok, all,
              never_localized);
  std::printf("updates within 0.05 m: %d, %d of them lost (fit < lost_fit)\n", tracking_updates,
              tracking_lost);
  std::printf("mean update %.3f ms when not lost (%d), %.3f ms when lost (%d)\n",
              other_updates ? tracking_ms / other_updates : 0.0, other_updates,
              lost_updates ? lost_ms / lost_updates : 0.0, lost_updates);
  return 0;
}
