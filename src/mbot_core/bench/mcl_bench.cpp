// MCL timing: a full particle filter update (action model + sensor model + resampling + fit
// check) by map (office 200 x 200 at 0.05 m; Willow Garage 566 x 608 at 0.1 m from
// $MBOT_DATASETS), particles (1000, 5000), beams (30, all 360) and sensor model; the sensor
// models alone (ns per ray); the table rebuild (setMap) on 200 x 200 and 400 x 400 grids.
//
//   mcl_bench --benchmark_filter=Update    Google Benchmark (or no filter for everything)
//   mcl_bench --table [updates] [models]   per-update ms (median thread CPU time) and ns per
//                                          ray, by map, model (digits, default 23), particles,
//                                          beams
//   mcl_bench --dump DIR                   the scenes as text for the amcl comparison harness
//   MCL_BENCH_DEBUG=1 with --table: also each run's last fit / lost / injected / search counts
#include <benchmark/benchmark.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "mbot_core/common/log_odds_grid.h"
#include "mbot_core/common/map_io.h"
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

// A map, a pose on it and a 360-ray scan from that pose (simulated, 12 m range).
struct Scene {
  std::string name;
  common::OccupancyMap map;
  std::unique_ptr<mbot::sim::World> world;
  Pose2D pose;
  common::LaserRays scan;
  // Lost-robot check. The scans are cast in sim::World, where unknown cells are solid; Willow
  // has unknown pixels inside the building that no sensor model counts as walls, so with the
  // defaults (0.05 m, 0.95) a scan from the true pose fits at about 0.35 and the filter would
  // call itself lost and run the global search on every update. The Willow scene widens them
  // so the timed updates are tracking ones, as amcl's are.
  double fit_sigma_m = 0.05;
  double lost_fit = 0.95;
};

int hitCount(const common::LaserRays& scan) {
  int hits = 0;
  for (const auto& r : scan.rays) hits += r.hit ? 1 : 0;
  return hits;
}

Scene officeScene() {
  Scene s;
  s.name = "office";
  s.map = officeMap(10.0, 0.05);
  s.world = std::make_unique<mbot::sim::World>(s.map);
  s.pose = {1.7, 1.5, 0.3};
  s.scan = scanAt(*s.world, s.pose);
  return s;
}

std::string datasetsDir() {
  const char* env = std::getenv("MBOT_DATASETS");
  return env != nullptr && *env != '\0' ? env : "../shared/datasets";
}

// The Willow Garage map (566 x 608 at 0.1 m, a 1.4 MB float table): the pose is the free cell,
// on a fixed 2 m lattice, whose scan has the most rays ending on occupied (not unknown) cells.
// Empty name when the map is absent.
Scene willowScene() {
  Scene s;
  std::string error;
  if (!common::loadMap(datasetsDir() + "/willow_garage_map/willow-2010-02-18-0.10.yaml", &s.map,
                       &error)) {
    std::fprintf(stderr, "mcl_bench: Willow scene skipped: %s\n", error.c_str());
    return s;
  }
  s.name = "willow";
  s.fit_sigma_m = 0.1;
  s.lost_fit = 0.3;
  s.world = std::make_unique<mbot::sim::World>(s.map);
  int best = -1;
  for (int row = 10; row < s.map.height; row += 20) {
    for (int col = 10; col < s.map.width; col += 20) {
      if (s.map.at(col, row) != common::kFreeCell) continue;
      double x = 0, y = 0;
      s.world->cellToWorld(col, row, &x, &y);
      const Pose2D p{x, y, 0.3};
      const common::LaserRays scan = scanAt(*s.world, p);
      // Rays ending on an occupied (not unknown) cell: a pose inside the building.
      int hits = 0;
      for (const auto& r : scan.rays) {
        if (!r.hit) continue;
        const double len = std::hypot(r.end_x, r.end_y);
        const double k = (len + 0.5 * s.map.resolution_m) / std::max(len, 1e-9);
        const double a = p.theta;
        const double wx = p.x + k * (std::cos(a) * r.end_x - std::sin(a) * r.end_y);
        const double wy = p.y + k * (std::sin(a) * r.end_x + std::cos(a) * r.end_y);
        int c = 0, rr = 0;
        if (s.world->worldToCell(wx, wy, &c, &rr) && s.map.at(c, rr) >= 50) ++hits;
      }
      if (hits > best) {
        best = hits;
        s.pose = p;
        s.scan = scan;
      }
    }
  }
  return s;
}

// Sensor models on one map: 0 simplified, 1 gaussian, 2 simplified + bilinear (the default of
// mbot_slam.yaml), 3 gaussian + bilinear; max_beams = 0 (all rays) or the beam count asked for.
struct Model {
  std::unique_ptr<slam::SimplifiedLikelihoodField> simplified;
  std::unique_ptr<slam::GaussianLikelihoodField> gaussian;
  const slam::LikelihoodField& get() const {
    if (simplified) return *simplified;
    return *gaussian;
  }
};

Model makeModel(const common::OccupancyMap& map, int which, int max_beams) {
  Model out;
  if (which == 0 || which == 2) {
    slam::SimplifiedLikelihoodFieldOptions o;
    o.rays.interpolate = which == 2;
    o.rays.max_beams = max_beams;
    out.simplified = std::make_unique<slam::SimplifiedLikelihoodField>(o);
    out.simplified->setMap(map);
  } else {
    slam::GaussianLikelihoodFieldOptions o;
    o.rays.interpolate = which == 3;
    o.rays.max_beams = max_beams;
    out.gaussian = std::make_unique<slam::GaussianLikelihoodField>(o);
    out.gaussian->setMap(map);
  }
  return out;
}

const char* modelName(int which) {
  static const char* names[] = {"simplified", "gaussian", "simplified+interp", "gaussian+interp"};
  return names[std::clamp(which, 0, 3)];
}

const Scene& scene(int which) {
  static const Scene office = officeScene();
  static const Scene willow = willowScene();
  return which == 0 ? office : willow;
}

// One filter as the benchmarks run it: default options, free space from the map, a cloud of
// 0.1 m / 0.05 rad around the scene's pose, one forced first update.
struct FilterRun {
  const Scene& s;
  Model model;
  slam::ParticleFilter pf;
  int step = 0;
  FilterRun(const Scene& scene, int particles, int beams, int which)
      : s(scene), model(makeModel(scene.map, which, beams)), pf(options(scene, particles), 1) {
    pf.setFreeSpace(s.map);
    pf.initializeAroundPose(s.pose, 0.1, 0.1, 0.05);
    pf.update({0, 0, 0}, s.scan, model.get());
  }
  static slam::ParticleFilterOptions options(const Scene& scene, int particles) {
    slam::ParticleFilterOptions o;
    o.num_particles = particles;
    o.fit_sigma_m = scene.fit_sigma_m;
    o.lost_fit = scene.lost_fit;
    return o;
  }
  // Odometry alternates 1 cm forward / back so every update passes the gates.
  slam::UpdateResult next() { return pf.update({(++step % 2) * 0.01, 0, 0}, s.scan, model.get()); }
};

// Full update (action model + sensor model + resampling + fit check) by scene (0 office 200 x
// 200 at 0.05 m, 1 Willow 566 x 608 at 0.1 m), particles, beams (0 = all 360) and model.
void BM_Update(benchmark::State& state) {
  const Scene& s = scene(static_cast<int>(state.range(0)));
  if (s.name.empty()) {
    state.SkipWithError("Willow map not found (set MBOT_DATASETS)");
    return;
  }
  const int which = static_cast<int>(state.range(3));
  FilterRun run(s, static_cast<int>(state.range(1)), static_cast<int>(state.range(2)), which);
  for (auto _ : state) {
    const slam::UpdateResult r = run.next();
    benchmark::DoNotOptimize(r);
  }
  const int rays = run.pf.lastUpdate().rays_used;
  state.SetLabel(s.name + " " + modelName(which));
  state.counters["rays"] = rays;
  state.counters["ns_per_ray"] = benchmark::Counter(
      static_cast<double>(rays) * state.range(1),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Update)
    ->ArgsProduct({{0, 1}, {1000, 5000}, {30, 0}, {0, 1, 2, 3}})
    ->Unit(benchmark::kMillisecond);

// The sensor model alone: scan log-likelihood of 1000 particles, by model and scene.
void BM_SensorOnly(benchmark::State& state) {
  const Scene& s = scene(static_cast<int>(state.range(1)));
  if (s.name.empty()) {
    state.SkipWithError("Willow map not found (set MBOT_DATASETS)");
    return;
  }
  const int which = static_cast<int>(state.range(0));
  const Model model = makeModel(s.map, which, 0);
  const slam::LikelihoodField& m = model.get();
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
  state.SetLabel(s.name + " " + modelName(which));
  state.counters["ns_per_ray"] = benchmark::Counter(
      static_cast<double>(scan.size() * particles.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_SensorOnly)->ArgsProduct({{0, 1, 2, 3}, {0, 1}})->Unit(benchmark::kMicrosecond);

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

double threadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// --table [updates]: per-update ms (median thread CPU time over `updates` updates, after 10
// warm-up updates) and ns per ray (ms / (particles x rays)) by scene, model, particles and
// beams, one line each, in the format the amcl comparison harness prints.
int printTable(int updates, const std::vector<int>& models) {
  std::printf("%-7s %-18s %9s %6s %6s %10s %10s\n", "map", "model", "particles", "beams", "rays",
              "ms/update", "ns/ray");
  for (int sc = 0; sc < 2; ++sc) {
    const Scene& s = scene(sc);
    if (s.name.empty()) continue;
    for (int which : models) {
      for (int particles : {1000, 5000}) {
        for (int beams : {30, 360}) {
          FilterRun run(s, particles, beams == 360 ? 0 : beams, which);
          for (int k = 0; k < 10; ++k) run.next();
          std::vector<double> t(updates);
          for (double& v : t) {
            const double t0 = threadCpuSeconds();
            run.next();
            v = threadCpuSeconds() - t0;
          }
          std::nth_element(t.begin(), t.begin() + t.size() / 2, t.end());
          const double ms = 1e3 * t[t.size() / 2];
          const int rays = run.pf.lastUpdate().rays_used;
          if (std::getenv("MCL_BENCH_DEBUG")) {
            const auto& u = run.pf.lastUpdate();
            std::printf("fit %.3f lost %d random %d search %d\n", u.fit, u.lost, u.random_particles,
                        u.search_particles);
          }
          std::printf("%-7s %-18s %9d %6d %6d %10.4f %10.2f\n", s.name.c_str(), modelName(which),
                      particles, beams, rays, ms,
                      1e6 * ms / (static_cast<double>(particles) * rays));
          std::fflush(stdout);
        }
      }
    }
  }
  return 0;
}

// --dump DIR: each scene as DIR/<map>.scene (text) for the amcl comparison harness: "width
// height resolution origin_x origin_y", the cells row-major (row 0 at the origin, -1 unknown,
// 0..100), "pose x y theta", "rays n", then n lines "hit end_x end_y" (body frame, m).
int dumpScenes(const std::string& dir) {
  for (int sc = 0; sc < 2; ++sc) {
    const Scene& s = scene(sc);
    if (s.name.empty()) continue;
    const std::string path = dir + "/" + s.name + ".scene";
    FILE* f = std::fopen(path.c_str(), "w");
    if (f == nullptr) {
      std::fprintf(stderr, "mcl_bench: cannot write %s\n", path.c_str());
      return 1;
    }
    std::fprintf(f, "%d %d %.9g %.9g %.9g\n", s.map.width, s.map.height, s.map.resolution_m,
                 s.map.origin_x_m, s.map.origin_y_m);
    for (size_t i = 0; i < s.map.cells.size(); ++i) {
      std::fprintf(f, "%d%c", s.map.cells[i], (i + 1) % s.map.width == 0 ? '\n' : ' ');
    }
    std::fprintf(f, "pose %.9g %.9g %.9g\nrays %zu\n", s.pose.x, s.pose.y, s.pose.theta,
                 s.scan.rays.size());
    for (const auto& r : s.scan.rays)
      std::fprintf(f, "%d %.9g %.9g\n", r.hit ? 1 : 0, r.end_x, r.end_y);
    std::fclose(f);
    std::printf("%s\n", path.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--table") {
      const int updates = i + 1 < argc ? std::max(10, std::atoi(argv[i + 1])) : 200;
      std::vector<int> models = {2, 3};
      if (i + 2 < argc) {
        models.clear();
        for (const char* c = argv[i + 2]; *c != '\0'; ++c) {
          if (*c >= '0' && *c <= '3') models.push_back(*c - '0');
        }
      }
      return printTable(updates, models);
    }
    if (arg == "--dump" && i + 1 < argc) return dumpScenes(argv[i + 1]);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
