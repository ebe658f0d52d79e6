// The vectorised scoring loop compiled on this machine (SSE2 on x86, NEON on ARM) against the
// portable scalar loop, on random maps, poses and rays, including rays near and past the map
// edges and scans whose size is not a multiple of the vector width.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "../src/slam/sincos.h"
#include "mbot_core/slam/likelihood_field.h"

namespace mbot::slam {
namespace {

using geometry::Pose2D;

constexpr double kPi = 3.14159265358979323846;

// A LikelihoodField with a random table: values in [lo, 0], off-map value -8.
class RandomField : public LikelihoodField {
 public:
  // options_first: the ray options are set before the table is built, as the sensor models do
  // (an x86 build then keeps the bilinear loop's corner table); false: after, so the bilinear
  // SSE2 loop reads the plain table.
  RandomField(int width, int height, double resolution_m, const Pose2D& origin, bool interpolate,
              float lo, std::mt19937* rng, bool options_first = true) {
    RaySelectionOptions rays;
    rays.interpolate = interpolate;
    if (options_first) setRayOptions(rays);
    resetGeometry(width, height, resolution_m, origin, -8.0f);
    std::uniform_real_distribution<float> value(lo, 0.0f);
    for (int row = 0; row < height; ++row) {
      for (int col = 0; col < width; ++col) setCell(col, row, value(*rng));
    }
    if (!options_first) setRayOptions(rays);
  }
};

// Grid coordinates (cells, map frame, no border) of body point (bx, by) at `pose`, in double.
void gridPoint(const LikelihoodField& f, const Pose2D& pose, double bx, double by, double* u,
               double* v) {
  const double wx = pose.x + std::cos(pose.theta) * bx - std::sin(pose.theta) * by;
  const double wy = pose.y + std::sin(pose.theta) * bx + std::cos(pose.theta) * by;
  const double dx = wx - f.origin().x, dy = wy - f.origin().y;
  const double co = std::cos(f.origin().theta), so = std::sin(f.origin().theta);
  *u = (co * dx + so * dy) / f.resolutionM();
  *v = (-so * dx + co * dy) / f.resolutionM();
}

double distanceToInteger(double x) { return std::abs(x - std::round(x)); }

struct Case {
  PreparedScan scan;
  Pose2D pose;
};

// A random pose on or up to 3 m around the map, and n rays of up to 12 m. With
// `avoid_cell_edges`, rays whose end point lies within 2e-3 cells of a cell edge (in exact
// arithmetic) are redrawn: float rounding (< 1e-4 cells here) differs between the loops, and
// on an edge it can pick the neighbouring cell, which is not a rounding-size difference.
Case randomCase(const LikelihoodField& f, size_t n, bool avoid_cell_edges, std::mt19937* rng) {
  const double w = f.width() * f.resolutionM(), h = f.height() * f.resolutionM();
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Case out;
  const double bu = -3.0 + unit(*rng) * (w + 6.0), bv = -3.0 + unit(*rng) * (h + 6.0);
  const double co = std::cos(f.origin().theta), so = std::sin(f.origin().theta);
  out.pose = Pose2D{f.origin().x + co * bu - so * bv, f.origin().y + so * bu + co * bv,
                    (unit(*rng) * 2.0 - 1.0) * kPi};
  while (out.scan.size() < n) {
    const double a = unit(*rng) * 2.0 * kPi, r = 0.05 + unit(*rng) * 12.0;
    const float bx = static_cast<float>(r * std::cos(a)), by = static_cast<float>(r * std::sin(a));
    if (avoid_cell_edges) {
      double u = 0.0, v = 0.0;
      gridPoint(f, out.pose, bx, by, &u, &v);
      if (distanceToInteger(u) < 2e-3 || distanceToInteger(v) < 2e-3) continue;
    }
    out.scan.end_x.push_back(bx);
    out.scan.end_y.push_back(by);
  }
  return out;
}

// Runs many random cases on a few random maps and checks the two loops agree within
// n * tol_per_ray; returns the largest |difference| / n seen.
double compareLoops(bool interpolate, double tol_per_ray, bool options_first = true) {
  std::mt19937 rng(interpolate ? 1234u : 4321u);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double worst = 0.0;
  int off_map_rays = 0, on_map_rays = 0;
  for (int map = 0; map < 6; ++map) {
    const int width = 20 + static_cast<int>(unit(rng) * 200);
    const int height = 20 + static_cast<int>(unit(rng) * 200);
    const double res = map % 2 == 0 ? 0.05 : 0.025 + unit(rng) * 0.1;
    const Pose2D origin{(unit(rng) - 0.5) * 20.0, (unit(rng) - 0.5) * 20.0,
                        map < 2 ? 0.0 : (unit(rng) * 2.0 - 1.0) * kPi};
    const RandomField field(width, height, res, origin, interpolate, -10.0f, &rng, options_first);
#if defined(__SSE2__)
    EXPECT_EQ(field.hasCornerTable(), interpolate && options_first);
#else
    EXPECT_FALSE(field.hasCornerTable());
#endif
    for (int k = 0; k < 400; ++k) {
      const size_t n = static_cast<size_t>(unit(rng) * 181);  // 0..180, any remainder mod 4
      const Case c = randomCase(field, n, !interpolate, &rng);
      for (size_t i = 0; i < n; ++i) {
        double u = 0.0, v = 0.0;
        gridPoint(field, c.pose, c.scan.end_x[i], c.scan.end_y[i], &u, &v);
        const bool on = u >= 0.0 && v >= 0.0 && u < width && v < height;
        (on ? on_map_rays : off_map_rays) += 1;
      }
      const double simd = field.logLikelihood(c.scan, c.pose);
      const double scalar = field.scalarLogLikelihood(c.scan, c.pose);
      EXPECT_TRUE(std::isfinite(simd));
      if (n == 0) {
        EXPECT_EQ(simd, 0.0);
        EXPECT_EQ(scalar, 0.0);
        continue;
      }
      EXPECT_NEAR(simd, scalar, tol_per_ray * n) << "map " << map << " case " << k << " n " << n
                                                 << " path " << LikelihoodField::simdPath();
      worst = std::max(worst, std::abs(simd - scalar) / n);
    }
  }
  // The random cases do reach both sides of the map edges.
  EXPECT_GT(on_map_rays, 10000);
  EXPECT_GT(off_map_rays, 10000);
  return worst;
}

TEST(LikelihoodSimdTest, ReportsCompiledPath) {
  const std::string path = LikelihoodField::simdPath();
#if defined(__SSE2__)
  EXPECT_EQ(path, "sse2");
#elif defined(__ARM_NEON) || defined(__aarch64__)
  EXPECT_EQ(path, "neon");
#else
  EXPECT_EQ(path, "scalar");
#endif
}

// Nearest cell: the loops read the same cells (end points kept off cell edges), so only the
// summation order differs: table values up to 10 in magnitude, float sums of up to 180 terms.
TEST(LikelihoodSimdTest, NearestCellMatchesScalar) {
  const double worst = compareLoops(false, 1e-6 * 10.0);
  RecordProperty("worst_per_ray", std::to_string(worst));
}

// Bilinear: continuous in the end point, so float rounding of the grid coordinates (a few
// 1e-6 cells at these map sizes) moves a term by that times a neighbour difference (up to 10).
// Allowed: 2e-5 cells' worth per ray (the largest seen is about 1/10 of the tolerance).
TEST(LikelihoodSimdTest, InterpolatedMatchesScalar) {
  const double worst = compareLoops(true, 1e-6 * 10.0 + 2e-5 * 10.0);
  RecordProperty("worst_per_ray", std::to_string(worst));
}

// The same through the bilinear loop that reads the plain table (no corner table).
TEST(LikelihoodSimdTest, InterpolatedWithoutCornerTableMatchesScalar) {
  const double worst = compareLoops(true, 1e-6 * 10.0 + 2e-5 * 10.0, false);
  RecordProperty("worst_per_ray", std::to_string(worst));
}

TEST(LikelihoodSimdTest, NonFinitePoseAndNoMapMatchScalar) {
  std::mt19937 rng(7);
  for (bool interpolate : {false, true}) {
    const RandomField field(50, 40, 0.05, Pose2D{}, interpolate, -10.0f, &rng);
    const Case c = randomCase(field, 37, false, &rng);
    const Pose2D bad{std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0};
    EXPECT_EQ(field.logLikelihood(c.scan, bad), field.scalarLogLikelihood(c.scan, bad));
    EXPECT_DOUBLE_EQ(field.logLikelihood(c.scan, bad), -8.0 * 37);
    // Far off the map: every ray in the border, both loops give exactly n * off-map.
    const Pose2D far{1e9, -1e9, 0.3};
    EXPECT_DOUBLE_EQ(field.logLikelihood(c.scan, far), -8.0 * 37);
    EXPECT_DOUBLE_EQ(field.scalarLogLikelihood(c.scan, far), -8.0 * 37);
  }
}

}  // namespace
}  // namespace mbot::slam

namespace mbot::slam {
namespace {

// The filter's sinCos (src/slam/sincos.h) against libm: angles of any quadrant, the wrapped
// range, large and non-finite arguments.
TEST(LikelihoodSimdTest, SinCosMatchesLibm) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> angle(-50.0, 50.0);
  double worst = 0.0;
  for (int k = 0; k < 200000; ++k) {
    const double x = k < 100000 ? angle(rng) : (k - 150000) * (kPi / 100000.0);
    double s = 0.0, c = 0.0;
    detail::sinCos(x, &s, &c);
    worst = std::max({worst, std::abs(s - std::sin(x)), std::abs(c - std::cos(x))});
  }
  EXPECT_LT(worst, 4e-16);
  for (double x : {0.0, -0.0, kPi / 4, kPi / 2, kPi, -kPi, 1e6, -3e7}) {
    double s = 0.0, c = 0.0;
    detail::sinCos(x, &s, &c);
    EXPECT_NEAR(s, std::sin(x), 4e-16) << x;
    EXPECT_NEAR(c, std::cos(x), 4e-16) << x;
  }
  double s = 0.0, c = 0.0;
  detail::sinCos(std::numeric_limits<double>::quiet_NaN(), &s, &c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
}

}  // namespace
}  // namespace mbot::slam
