// MCL timing: a full particle filter update (action model + sensor model + resampling) with a
// 360-ray scan on a 10 m x 10 m map at 0.05 m, for both sensor models, and the sensor models'
// table rebuild (setMap) on 200 x 200 and 400 x 400 grids.
//
//   mcl_bench --benchmark_filter=Update   (or no filter for everything)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>

#include "mbot_core/common/log_odds_grid.h"
#include "mbot_core/common/occupancy_map.h"
#include "mbot_core/common/random.h"
#include "mbot_core/sim/world.h"
#include "mbot_core/slam/particle_filter.h"
#include "mbot_core/slam/sensor_model.h"

namespace {

using mbot::geometry::Pose2D;
namespace common = mbot::common;
namespace slam = mbot::slam;

void fillRect(common::OccupancyMap* m, double x0, double y0, double x1, double y1) {
  for (int row = 0; row < m->height; ++row) {
    for (int col = 0; col < m->width; ++col) {
      const double x = (col + 0.5) * m->resolution_m;
      const double y = (row + 0.5) * m->resolution_m;
      if (x >= x0 && x <= x1 && y >= y0 && y <= y1) {
        m->cells[static_cast<size_t>(row) * m->width + col] = common::kOccupiedCell;
      }
    }
  }
}

// An office-like map: outer walls, a 3 x 3 grid of rooms with doorways, some furniture.
common::OccupancyMap officeMap(double size_m, double res) {
  common::OccupancyMap m;
  m.width = m.height = static_cast<int>(std::lround(size_m / res));
  m.resolution_m = res;
  m.cells.assign(static_cast<size_t>(m.width) * m.height, common::kFreeCell);
  const double t = 0.1;  // wall thickness
  fillRect(&m, 0, 0, size_m, t);
  fillRect(&m, 0, size_m - t, size_m, size_m);
  fillRect(&m, 0, 0, t, size_m);
  fillRect(&m, size_m - t, 0, size_m, size_m);
  for (int k = 1; k < 3; ++k) {
    const double w = k * size_m / 3;
    for (int seg = 0; seg < 3; ++seg) {  // walls with a 1 m doorway per room
      const double a = seg * size_m / 3, b = (seg + 1) * size_m / 3;
      fillRect(&m, w - t / 2, a, w + t / 2, b - 1.2);
      fillRect(&m, a, w - t / 2, b - 1.2, w + t / 2);
    }
  }
  std::mt19937_64 rng(7);
  for (int i = 0; i < 25; ++i) {
    const double x = 0.5 + mbot::common::uniform01(rng) * (size_m - 1.5);
    const double y = 0.5 + mbot::common::uniform01(rng) * (size_m - 1.5);
    fillRect(&m, x, y, x + 0.2 + 0.4 * mbot::common::uniform01(rng),
             y + 0.2 + 0.4 * mbot::common::uniform01(rng));
  }
  return m;
}

common::LaserRays scanAt(const mbot::sim::World& world, const Pose2D& pose, int n = 360) {
  common::LaserRays scan;
  for (int i = 0; i < n; ++i) {
    const double a = -M_PI + 2.0 * M_PI * i / n;
    const double r = world.castRay(pose.x, pose.y, pose.theta + a, 12.0);
    common::LaserRay ray;
    ray.hit = r < 12.0;
    ray.end_x = static_cast<float>(std::min(r, 12.0) * std::cos(a));
    ray.end_y = static_cast<float>(std::min(r, 12.0) * std::sin(a));
    scan.rays.push_back(ray);
  }
  return scan;
}

struct Scene {
  common::OccupancyMap map = officeMap(10.0, 0.05);
  mbot::sim::World world{map};
  Pose2D pose{1.7, 1.5, 0.3};
  common::LaserRays scan = scanAt(world, pose);
  slam::GaussianLikelihoodField gaussian{slam::GaussianLikelihoodFieldOptions{}};
  slam::SimplifiedLikelihoodField simplified{slam::SimplifiedLikelihoodFieldOptions{}};
  // The same with bilinear interpolation (what mbot_slam's config uses).
  slam::GaussianLikelihoodField gaussian_interp{
      interpolated(slam::GaussianLikelihoodFieldOptions{})};
  slam::SimplifiedLikelihoodField simplified_interp{
      interpolated(slam::SimplifiedLikelihoodFieldOptions{})};
  Scene() {
    gaussian.setMap(map);
    simplified.setMap(map);
    gaussian_interp.setMap(map);
    simplified_interp.setMap(map);
  }
  template <typename Options>
  static Options interpolated(Options o) {
    o.rays.interpolate = true;
    return o;
  }
};

const Scene& scene() {
  static const Scene s;
  return s;
}

// 0 simplified, 1 gaussian, 2 simplified interpolated, 3 gaussian interpolated.
const slam::LikelihoodField& model(const Scene& s, int which) {
  switch (which) {
    case 0:
      return s.simplified;
    case 1:
      return s.gaussian;
    case 2:
      return s.simplified_interp;
    default:
      return s.gaussian_interp;
  }
}

const char* modelName(int which) {
  static const char* names[] = {"simplified", "gaussian", "simplified+interp", "gaussian+interp"};
  return names[std::clamp(which, 0, 3)];
}

// Full update: odometry alternates 1 cm forward / back so every update passes the gates.
void BM_Update(benchmark::State& state) {
  const Scene& s = scene();
  slam::ParticleFilterOptions o;
  o.num_particles = static_cast<int>(state.range(0));
  slam::ParticleFilter pf(o, 1);
  pf.setFreeSpace(s.map);
  pf.initializeAroundPose(s.pose, 0.1, 0.1, 0.05);
  const slam::LikelihoodField& m = model(s, static_cast<int>(state.range(1)));
  pf.update({0, 0, 0}, s.scan, m);
  int i = 0;
  for (auto _ : state) {
    const double x = (++i % 2) * 0.01;
    const slam::UpdateResult r = pf.update({x, 0, 0}, s.scan, m);
    benchmark::DoNotOptimize(r);
  }
  state.SetLabel(modelName(static_cast<int>(state.range(1))));
  state.counters["rays"] = static_cast<double>(pf.lastUpdate().rays_used);
}
BENCHMARK(BM_Update)
    ->ArgsProduct({{100, 300, 500, 1000, 5000, 10000}, {0, 1, 2, 3}})
    ->Unit(benchmark::kMillisecond);

// The sensor model alone: scan log-likelihood of 1000 particles.
void BM_SensorOnly(benchmark::State& state) {
  const Scene& s = scene();
  const slam::LikelihoodField& m = model(s, static_cast<int>(state.range(0)));
  slam::ParticleVector particles(1000);
  std::mt19937_64 rng(3);
  for (auto& p : particles) {
    p.pose = {s.pose.x + 0.1 * mbot::common::gaussian(rng),
              s.pose.y + 0.1 * mbot::common::gaussian(rng),
              s.pose.theta + 0.05 * mbot::common::gaussian(rng)};
  }
  slam::PreparedScan scan;
  slam::prepareScan(s.scan, m.rayOptions(), &scan);
  std::vector<double> out;
  for (auto _ : state) {
    m.logLikelihoods(scan, particles, &out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetLabel(modelName(static_cast<int>(state.range(0))));
  state.counters["ns_per_ray"] = benchmark::Counter(
      static_cast<double>(scan.size() * particles.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_SensorOnly)->DenseRange(0, 3)->Unit(benchmark::kMicrosecond);

// Table rebuild: the simplified model from a log-odds grid (what full SLAM does after every map
// update), the Gaussian model from an occupancy map and from a log-odds grid (EDT included).
void BM_SetMap(benchmark::State& state) {
  const int cells = static_cast<int>(state.range(0));
  const int which = static_cast<int>(state.range(1));
  const common::OccupancyMap map = officeMap(cells * 0.05, 0.05);
  common::LogOddsGridOptions go;
  go.width_cells = go.height_cells = cells;
  go.resolution_m = 0.05;
  go.origin_x_m = go.origin_y_m = 0.0;
  common::LogOddsGrid grid(go);
  for (int row = 0; row < cells; ++row) {
    for (int col = 0; col < cells; ++col)
      grid.update(col, row, map.at(col, row) >= 50 ? 3.5f : -1.0f);
  }
  slam::SimplifiedLikelihoodField simplified{slam::SimplifiedLikelihoodFieldOptions{}};
  slam::GaussianLikelihoodField gaussian{slam::GaussianLikelihoodFieldOptions{}};
  for (auto _ : state) {
    if (which == 0) simplified.setMap(grid);
    if (which == 1) gaussian.setMap(map);
    if (which == 2) gaussian.setMap(grid);
    benchmark::ClobberMemory();
  }
  state.SetLabel(which == 0 ? "simplified<-LogOddsGrid"
                            : (which == 1 ? "gaussian<-OccupancyMap" : "gaussian<-LogOddsGrid"));
}
BENCHMARK(BM_SetMap)->ArgsProduct({{200, 400}, {0, 1, 2}})->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
