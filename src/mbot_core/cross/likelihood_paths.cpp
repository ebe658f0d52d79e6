// Times LikelihoodField::logLikelihood() (the vector loop of this build: NEON on aarch64, SSE2 on
// x86) against scalarLogLikelihood() (the portable loop) on one 360-ray scan of a 10 m x 10 m
// map at 0.05 m, nearest-cell and interpolated, and prints ns per ray for each. Under qemu the
// times are an emulation-cost proxy, not Pi 4 times. Never a test (no timed assertions).
//
//   likelihood_paths [--path both|simd|scalar] [--mode nearest|interp] [--calls N]
// --path simd|scalar runs only that loop N times on the --mode field, printing nothing, so an
// instruction counter (a qemu TCG plugin) can compare whole runs; --calls 0 gives the baseline.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>

#include "mbot_core/common/occupancy_map.h"
#include "mbot_core/slam/likelihood_field.h"
#include "mbot_core/slam/sensor_model.h"

namespace {

namespace common = mbot::common;
namespace slam = mbot::slam;
using mbot::geometry::Pose2D;

// Outer walls plus random 0.2-0.6 m blocks.
common::OccupancyMap testMap() {
  common::OccupancyMap m;
  m.width = m.height = 200;
  m.resolution_m = 0.05;
  m.cells.assign(static_cast<size_t>(m.width) * m.height, common::kFreeCell);
  std::mt19937 rng(3);
  auto fill = [&m](int c0, int r0, int c1, int r1) {
    for (int r = r0; r < r1 && r < m.height; ++r) {
      for (int c = c0; c < c1 && c < m.width; ++c) {
        m.cells[static_cast<size_t>(r) * m.width + c] = common::kOccupiedCell;
      }
    }
  };
  fill(0, 0, 200, 2);
  fill(0, 198, 200, 200);
  fill(0, 0, 2, 200);
  fill(198, 0, 200, 200);
  std::uniform_int_distribution<int> pos(5, 185), size(4, 12);
  for (int i = 0; i < 30; ++i) {
    const int c = pos(rng), r = pos(rng);
    fill(c, r, c + size(rng), r + size(rng));
  }
  return m;
}

// 360 rays of 0.3-6 m around the body.
slam::PreparedScan testScan() {
  slam::PreparedScan scan;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> range(0.3f, 6.0f);
  for (int i = 0; i < 360; ++i) {
    const float a = static_cast<float>(-M_PI + 2.0 * M_PI * i / 360);
    const float r = range(rng);
    scan.end_x.push_back(r * std::cos(a));
    scan.end_y.push_back(r * std::sin(a));
  }
  return scan;
}

// Sum of `calls` scores at slightly different poses (the sum keeps the work observable).
double run(const slam::LikelihoodField& f, const slam::PreparedScan& scan, bool simd, long calls) {
  double sum = 0.0;
  for (long k = 0; k < calls; ++k) {
    const Pose2D pose{5.0 + 1e-4 * (k % 97), 5.0 - 1e-4 * (k % 89), 0.01 * (k % 31)};
    sum += simd ? f.logLikelihood(scan, pose) : f.scalarLogLikelihood(scan, pose);
  }
  return sum;
}

double nsPerRay(const slam::LikelihoodField& f, const slam::PreparedScan& scan, bool simd,
                long calls, double* sum) {
  const auto t0 = std::chrono::steady_clock::now();
  *sum = run(f, scan, simd, calls);
  const auto t1 = std::chrono::steady_clock::now();
  return std::chrono::duration<double, std::nano>(t1 - t0).count() /
         (static_cast<double>(calls) * scan.size());
}

}  // namespace

int main(int argc, char** argv) {
  std::string path = "both";
  std::string mode = "nearest";
  long calls = 2000;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--path") && i + 1 < argc) {
      path = argv[++i];
    } else if (!std::strcmp(argv[i], "--mode") && i + 1 < argc) {
      mode = argv[++i];
    } else if (!std::strcmp(argv[i], "--calls") && i + 1 < argc) {
      calls = std::strtol(argv[++i], nullptr, 10);
    } else {
      std::fprintf(stderr,
                   "usage: %s [--path both|simd|scalar] [--mode nearest|interp] [--calls N]\n",
                   argv[0]);
      return 2;
    }
  }
  if ((path != "both" && path != "simd" && path != "scalar") ||
      (mode != "nearest" && mode != "interp") || calls < 0 || (path == "both" && calls == 0)) {
    std::fprintf(stderr, "likelihood_paths: bad --path, --mode or --calls\n");
    return 2;
  }

  const common::OccupancyMap map = testMap();
  const slam::PreparedScan scan = testScan();
  slam::SimplifiedLikelihoodFieldOptions nearest_options;
  slam::SimplifiedLikelihoodFieldOptions interp_options;
  interp_options.rays.interpolate = true;
  slam::SimplifiedLikelihoodField nearest(nearest_options), interp(interp_options);
  nearest.setMap(map);
  interp.setMap(map);

  if (path != "both") {
    const bool simd = path == "simd";
    const double sum = run(mode == "nearest" ? nearest : interp, scan, simd, calls);
    return std::isfinite(sum) ? 0 : 1;
  }

  std::printf("likelihood loops (%s vs scalar), %zu rays x %ld calls, ns per ray:\n",
              slam::LikelihoodField::simdPath(), scan.size(), calls);
  std::printf("  %-14s %10s %10s %8s\n", "mode", "vector", "scalar", "ratio");
  int status = 0;
  const slam::LikelihoodField* fields[] = {&nearest, &interp};
  const char* names[] = {"nearest cell", "interpolated"};
  for (int m = 0; m < 2; ++m) {
    double sum_v = 0.0, sum_s = 0.0;
    const double v = nsPerRay(*fields[m], scan, true, calls, &sum_v);
    const double s = nsPerRay(*fields[m], scan, false, calls, &sum_s);
    std::printf("  %-14s %10.2f %10.2f %7.2fx\n", names[m], v, s, s / v);
    // The loops agree within float rounding (likelihood_simd_test checks it properly).
    if (!(std::abs(sum_v - sum_s) <= 1e-4 * std::abs(sum_s) + 1e-3)) {
      std::fprintf(stderr, "likelihood_paths: %s sums differ: %.6f vs %.6f\n", names[m], sum_v,
                   sum_s);
      status = 1;
    }
  }
  return status;
}
