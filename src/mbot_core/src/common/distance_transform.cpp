#include "mbot_core/common/distance_transform.h"

#include <algorithm>
#include <limits>

namespace mbot::common {
namespace {

// 1D squared distance transform of sampled function f (Felzenszwalb & Huttenlocher 2012):
// d[q] = min_p (q - p)^2 + f[p]. v, z are scratch of size n and n + 1.
void distanceTransform1d(const float* f, int n, float* d, int* v, double* z) {
  int k = 0;
  v[0] = 0;
  z[0] = -std::numeric_limits<double>::infinity();
  z[1] = std::numeric_limits<double>::infinity();
  auto intersection = [&](int q, int p) {
    return ((static_cast<double>(f[q]) + static_cast<double>(q) * q) -
            (static_cast<double>(f[p]) + static_cast<double>(p) * p)) /
           (2.0 * (q - p));
  };
  for (int q = 1; q < n; ++q) {
    double s = intersection(q, v[k]);
    while (s <= z[k]) {  // z[0] = -inf ends this at k = 0
      --k;
      s = intersection(q, v[k]);
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = std::numeric_limits<double>::infinity();
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const double dq = q - v[k];
    d[q] = static_cast<float>(dq * dq + f[v[k]]);
  }
}

}  // namespace

std::vector<float> squaredDistanceTransform(const std::vector<unsigned char>& occupied, int width,
                                            int height, int cap_cells) {
  const size_t cells = static_cast<size_t>(std::max(width, 0)) * std::max(height, 0);
  std::vector<float> result(cells);
  if (cells == 0 || occupied.size() < cells) return result;
  cap_cells = std::max(cap_cells, 0);
  const float cap = static_cast<float>(cap_cells) + 1.0f;  // > cap: exact below cap (see below)
  const float cap2 = static_cast<float>(cap_cells) * static_cast<float>(cap_cells);

  // Pass 1, per column: distance (cells) to the nearest occupied cell in the same column,
  // capped at cap_cells + 1. Capping keeps the values finite and leaves every distance
  // <= cap_cells exact: any candidate through a capped column costs > cap_cells^2.
  std::vector<float> g(cells);
  for (int col = 0; col < width; ++col) {
    float dist = cap;
    for (int row = 0; row < height; ++row) {
      const size_t i = static_cast<size_t>(row) * width + col;
      dist = occupied[i] ? 0.0f : std::min(dist + 1.0f, cap);
      g[i] = dist;
    }
    dist = cap;
    for (int row = height - 1; row >= 0; --row) {
      const size_t i = static_cast<size_t>(row) * width + col;
      dist = occupied[i] ? 0.0f : std::min(dist + 1.0f, cap);
      g[i] = std::min(g[i], dist);
    }
  }
  // Pass 2, per row: lower envelope of parabolas over the squared column distances.
  std::vector<float> f(width);
  std::vector<int> v(width);
  std::vector<double> z(static_cast<size_t>(width) + 1);
  for (int row = 0; row < height; ++row) {
    float* out = &result[static_cast<size_t>(row) * width];
    const float* grow = &g[static_cast<size_t>(row) * width];
    for (int col = 0; col < width; ++col) f[col] = grow[col] * grow[col];
    distanceTransform1d(f.data(), width, out, v.data(), z.data());
    for (int col = 0; col < width; ++col) out[col] = std::min(out[col], cap2);
  }
  return result;
}

}  // namespace mbot::common
