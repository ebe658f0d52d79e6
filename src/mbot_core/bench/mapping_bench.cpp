// Mapping cost per 360-ray scan: integrateRays (and integrateScan for comparison) on a
// 10 m x 10 m grid at 0.05 m, and scan preparation with and without de-skew.
//
//   mapping_bench --benchmark_min_time=0.5
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "mbot_core/common/log_odds_grid.h"
#include "mbot_core/sim/lidar.h"
#include "mbot_core/sim/world.h"
#include "mbot_core/slam/mapper.h"
#include "mbot_core/slam/odom_history.h"
#include "mbot_core/slam/scan_preparation.h"

namespace {

using mbot::geometry::Pose2D;

// A 9.9 m square room (walls one 0.05 m cell thick) with a pillar, the robot off-centre: ranges
// from ~0.5 m to ~11 m, like a real room scan. The grid spans exactly the world.
mbot::sim::World room() {
  mbot::common::OccupancyMap m;
  m.width = m.height = 200;
  m.resolution_m = 0.05;
  m.origin_x_m = m.origin_y_m = -5.0;
  m.cells.assign(200 * 200, mbot::common::kFreeCell);
  for (int r = 0; r < 200; ++r) {
    for (int c = 0; c < 200; ++c) {
      const bool border = r == 0 || c == 0 || r == 199 || c == 199;
      const bool pillar = r >= 120 && r < 130 && c >= 60 && c < 70;
      if (border || pillar) m.cells[r * 200 + c] = mbot::common::kOccupiedCell;
    }
  }
  return mbot::sim::World(m);
}

// A scan of the room while turning at 2 rad/s and driving at 0.3 m/s (8 Hz, 360 rays).
struct Fixture {
  mbot::slam::LaserScan scan;
  mbot::slam::OdomHistory odom;
  Pose2D mount{-0.03, 0.0, M_PI};
  Pose2D body_at_ref;
  double t_ref = 0.0;

  Fixture() {
    const mbot::sim::World world = room();
    auto pose_at = [](double t) { return Pose2D{-3.0 + 0.3 * t, -3.5 + 0.1 * t, 0.2 + 2.0 * t}; };
    mbot::sim::LidarParams lp;
    lp.mount = mount;
    mbot::sim::Lidar lidar(lp, 0.0);
    std::mt19937_64 rng(1);
    for (int i = 0; i <= 130; ++i) lidar.advance((i - 1) * 0.001, i * 0.001, pose_at, world, rng);
    const mbot::sim::Scan s = lidar.takeScans().at(0);
    scan = {s.stamp_s,   s.angle_min, s.angle_increment, s.time_increment,
            s.range_min, s.range_max, s.ranges};
    for (int i = -100; i < 100; ++i) odom.push(i * 0.01, pose_at(i * 0.01));  // full: 200
    t_ref = mbot::slam::latestRayTime(scan);
    body_at_ref = pose_at(t_ref);
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

mbot::common::LogOddsGrid grid10m() {
  mbot::common::LogOddsGridOptions o;  // 200 x 200 at 0.05 m, origin (-5, -5)
  return mbot::common::LogOddsGrid(o);
}

// range(0): max range (m).
void BM_IntegrateRays(benchmark::State& state) {
  const Fixture& f = fixture();
  const double max_range = static_cast<double>(state.range(0));
  mbot::slam::ScanPreparationOptions po;
  po.max_range_m = max_range;
  mbot::common::LaserRays rays;
  mbot::slam::ScanPreparer(po).prepare(f.scan, f.mount, f.t_ref, &f.odom, &rays);
  mbot::slam::MapperOptions mo;
  mo.max_range_m = max_range;
  mbot::slam::Mapper mapper(mo);
  mbot::common::LogOddsGrid grid = grid10m();
  for (auto _ : state) {
    benchmark::DoNotOptimize(mapper.integrateRays(f.body_at_ref, rays, &grid));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(rays.rays.size()));
  state.counters["rays"] = static_cast<double>(rays.rays.size());
}
BENCHMARK(BM_IntegrateRays)->Arg(5)->Arg(12)->Unit(benchmark::kMicrosecond);

void BM_IntegrateScan(benchmark::State& state) {
  const Fixture& f = fixture();
  mbot::slam::MapperOptions mo;
  mo.max_range_m = static_cast<double>(state.range(0));
  mbot::slam::Mapper mapper(mo);
  mbot::common::LogOddsGrid grid = grid10m();
  const Pose2D laser = mbot::geometry::compose(f.body_at_ref, f.mount);
  for (auto _ : state) {
    benchmark::DoNotOptimize(mapper.integrateScan(laser, f.scan.ranges, f.scan.angle_min,
                                                  f.scan.angle_increment, f.scan.range_min,
                                                  f.scan.range_max, &grid));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(f.scan.ranges.size()));
}
BENCHMARK(BM_IntegrateScan)->Arg(5)->Arg(12)->Unit(benchmark::kMicrosecond);

// range(0): 1 = de-skew with a full 200-sample history, 0 = no history.
void BM_PrepareScan(benchmark::State& state) {
  const Fixture& f = fixture();
  const bool deskew = state.range(0) != 0;
  const mbot::slam::ScanPreparer prep{mbot::slam::ScanPreparationOptions{}};
  mbot::common::LaserRays rays;
  for (auto _ : state) {
    const mbot::slam::ScanPreparationStats st =
        prep.prepare(f.scan, f.mount, f.t_ref, deskew ? &f.odom : nullptr, &rays);
    if (st.deskewApplied() != deskew) state.SkipWithError("unexpected de-skew status");
    benchmark::DoNotOptimize(rays.rays.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(f.scan.ranges.size()));
}
BENCHMARK(BM_PrepareScan)->ArgName("deskew")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
