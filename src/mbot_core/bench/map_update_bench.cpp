// The cost of one mapped scan vs the map's size: integrate a 360-ray scan (5 m rays) into the
// log-odds grid, then refresh the sensor model's table, either whole (setMap: what SlamSystem
// did before the incremental field) or only where the scan changed (updateMap: what it does
// now). Grids of 20, 100 and 200 m at 0.05 m with office-like walls; the robot walks along a
// loop in the middle, so every iteration changes a different region.
//
//   map_update_bench --benchmark_filter=MapUpdate
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <vector>

#include "mbot_core/common/laser_rays.h"
#include "mbot_core/common/log_odds_grid.h"
#include "mbot_core/slam/mapper.h"
#include "mbot_core/slam/sensor_model.h"

namespace {

namespace common = mbot::common;
namespace slam = mbot::slam;
using mbot::geometry::Pose2D;

constexpr double kRes = 0.05;

// A ring of rays of `range` m (a room around the robot, some rays without return).
common::LaserRays ringScan(double range) {
  common::LaserRays rays;
  for (int i = 0; i < 360; ++i) {
    const double a = i * M_PI / 180.0;
    const double r = range * (0.6 + 0.4 * std::abs(std::cos(3 * a)));
    common::LaserRay ray;
    ray.end_x = static_cast<float>(r * std::cos(a));
    ray.end_y = static_cast<float>(r * std::sin(a));
    ray.hit = i % 17 != 0;
    rays.rays.push_back(ray);
  }
  return rays;
}

std::unique_ptr<common::LogOddsGrid> officeGrid(double size_m) {
  common::LogOddsGridOptions o;
  o.width_cells = o.height_cells = static_cast<int>(std::lround(size_m / kRes));
  o.resolution_m = kRes;
  o.origin_x_m = o.origin_y_m = -size_m / 2;
  auto grid = std::make_unique<common::LogOddsGrid>(o);
  // Walls every 4 m in both directions (a building's worth of occupied cells), free between.
  for (int row = 0; row < o.height_cells; ++row) {
    for (int col = 0; col < o.width_cells; ++col) {
      const bool wall = col % 80 == 0 || row % 80 == 0;
      grid->update(col, row, wall ? 3.5f : -1.0f);
    }
  }
  grid->clearChangedCells();
  return grid;
}

template <typename Field>
void mapUpdate(benchmark::State& state, Field* field) {
  const double size_m = static_cast<double>(state.range(0));
  const bool incremental = state.range(1) != 0;
  auto grid = officeGrid(size_m);
  slam::MapperOptions mo;
  mo.max_range_m = 5.0;
  slam::Mapper mapper(mo);
  const common::LaserRays rays = ringScan(4.0);
  field->setMap(*grid);
  int k = 0;
  for (auto _ : state) {
    const double a = 0.05 * k++;
    const Pose2D pose{3.0 * std::cos(a), 3.0 * std::sin(a), a};
    mapper.integrateRays(pose, rays, grid.get());
    if (incremental) {
      field->updateMap(*grid, grid->changedCells());
    } else {
      field->setMap(*grid);
    }
    grid->clearChangedCells();
    benchmark::DoNotOptimize(field->cellLogLikelihood(0, 0));
  }
  state.SetLabel(std::to_string(static_cast<int>(size_m)) + " m grid, " +
                 (incremental ? "incremental" : "full rebuild"));
}

void BM_MapUpdateSimplified(benchmark::State& state) {
  slam::SimplifiedLikelihoodFieldOptions o;
  o.rays.interpolate = true;
  slam::SimplifiedLikelihoodField field(o);
  mapUpdate(state, &field);
}

void BM_MapUpdateGaussian(benchmark::State& state) {
  slam::GaussianLikelihoodField field{slam::GaussianLikelihoodFieldOptions{}};
  mapUpdate(state, &field);
}

void sizes(benchmark::internal::Benchmark* b) {
  for (int size : {20, 100, 200}) {
    for (int incremental : {0, 1}) b->Args({size, incremental});
  }
  b->Unit(benchmark::kMillisecond);
}

BENCHMARK(BM_MapUpdateSimplified)->Apply(sizes);
BENCHMARK(BM_MapUpdateGaussian)->Apply(sizes);

}  // namespace

BENCHMARK_MAIN();
