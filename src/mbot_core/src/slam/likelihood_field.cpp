#include "mbot_core/slam/likelihood_field.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "sincos.h"

#if defined(__SSE2__)
#include <emmintrin.h>  // baseline on x86-64: no -march flag needed
#include <xmmintrin.h>
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#include <immintrin.h>  // the AVX2 loop, compiled with a target attribute, run if the CPU has it
#endif
#elif defined(__ARM_NEON) || defined(__aarch64__)
#include <arm_neon.h>  // baseline on aarch64 (Raspberry Pi 4): no -march flag needed
#define MBOT_LIKELIHOOD_NEON 1
#endif

namespace mbot::slam {
namespace {

bool finitePose(const geometry::Pose2D& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta);
}

#if defined(__SSE2__)
// (cell[0], cell[1], cell[stride], cell[stride + 1]) in two 64-bit loads (__m64 may alias float).
inline __m128 quadAt(const float* cell, int stride) {
  const __m128 low = _mm_loadl_pi(_mm_setzero_ps(), reinterpret_cast<const __m64*>(cell));
  return _mm_loadh_pi(low, reinterpret_cast<const __m64*>(cell + stride));
}
#endif

#if defined(__SSE2__) && defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#define MBOT_LIKELIHOOD_AVX2 1
// Whether this CPU runs the AVX2 loop below (checked once; the build's baseline stays SSE2).
bool cpuHasAvx2() {
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
}

// Rays k and k + 4 in one register (low / high lane): (t00, t01, t10, t11) each.
__attribute__((target("avx2"))) inline __m256 quads(const float* pairs, const int32_t* idx, int k) {
  return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(pairs + idx[k])),
                              _mm_loadu_ps(pairs + idx[k + 4]), 1);
}

// The bilinear loop over the corner table, eight rays at a time, for i + 8 <= n; returns the
// sum and sets *done to the rays consumed. The same float operations per ray as the SSE2 loop
// (no FMA: the compiler may not fuse them without the fma target), so only the summation order
// differs.
__attribute__((target("avx2"))) double avx2Bilinear(const float* pairs, const float* ex,
                                                    const float* ey, size_t n, float px, float py,
                                                    float c, float s, float umax, float vmax,
                                                    int stride, size_t* done) {
  const __m256 vpx = _mm256_set1_ps(px), vpy = _mm256_set1_ps(py);
  const __m256 vc = _mm256_set1_ps(c), vs = _mm256_set1_ps(s);
  const __m256 zero = _mm256_setzero_ps();
  const __m256 vumax = _mm256_set1_ps(umax), vvmax = _mm256_set1_ps(vmax);
  const __m256 vstride = _mm256_set1_ps(static_cast<float>(stride));
  __m256 acc = _mm256_setzero_ps();
  alignas(32) int32_t idx[8];
  size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m256 x = _mm256_loadu_ps(ex + i);
    const __m256 y = _mm256_loadu_ps(ey + i);
    __m256 u = _mm256_add_ps(vpx, _mm256_sub_ps(_mm256_mul_ps(vc, x), _mm256_mul_ps(vs, y)));
    __m256 v = _mm256_add_ps(vpy, _mm256_add_ps(_mm256_mul_ps(vs, x), _mm256_mul_ps(vc, y)));
    u = _mm256_min_ps(_mm256_max_ps(u, zero), vumax);
    v = _mm256_min_ps(_mm256_max_ps(v, zero), vvmax);
    const __m256 fu = _mm256_cvtepi32_ps(_mm256_cvttps_epi32(u));
    const __m256 fv = _mm256_cvtepi32_ps(_mm256_cvttps_epi32(v));
    const __m256 du = _mm256_sub_ps(u, fu);
    const __m256 dv = _mm256_sub_ps(v, fv);
    _mm256_store_si256(
        reinterpret_cast<__m256i*>(idx),
        _mm256_slli_epi32(_mm256_cvttps_epi32(_mm256_add_ps(_mm256_mul_ps(fv, vstride), fu)), 1));
    const __m256 r0 = quads(pairs, idx, 0), r1 = quads(pairs, idx, 1);
    const __m256 r2 = quads(pairs, idx, 2), r3 = quads(pairs, idx, 3);
    const __m256 lo01 = _mm256_unpacklo_ps(r0, r1), lo23 = _mm256_unpacklo_ps(r2, r3);
    const __m256 hi01 = _mm256_unpackhi_ps(r0, r1), hi23 = _mm256_unpackhi_ps(r2, r3);
    const __m256 t00 = _mm256_shuffle_ps(lo01, lo23, 0x44);
    const __m256 t01 = _mm256_shuffle_ps(lo01, lo23, 0xEE);
    const __m256 t10 = _mm256_shuffle_ps(hi01, hi23, 0x44);
    const __m256 t11 = _mm256_shuffle_ps(hi01, hi23, 0xEE);
    const __m256 bottom = _mm256_add_ps(t00, _mm256_mul_ps(du, _mm256_sub_ps(t10, t00)));
    const __m256 top = _mm256_add_ps(t01, _mm256_mul_ps(du, _mm256_sub_ps(t11, t01)));
    acc = _mm256_add_ps(acc, _mm256_add_ps(bottom, _mm256_mul_ps(dv, _mm256_sub_ps(top, bottom))));
  }
  alignas(32) float lanes[8];
  _mm256_store_ps(lanes, acc);
  double total = 0.0;
  for (float lane : lanes) total += lane;
  *done = i;
  return total;
}
#endif

#if defined(__SSE2__)
// The pose's grid offset and rotation and the clamp limits, broadcast for the SSE2 loops (as
// NeonFrame for NEON).
struct SseFrame {
  __m128 px, py, c, s, zero, umax, vmax, stride;
  SseFrame(float px_, float py_, float c_, float s_, float umax_, float vmax_, int stride_)
      : px(_mm_set1_ps(px_)),
        py(_mm_set1_ps(py_)),
        c(_mm_set1_ps(c_)),
        s(_mm_set1_ps(s_)),
        zero(_mm_setzero_ps()),
        umax(_mm_set1_ps(umax_)),
        vmax(_mm_set1_ps(vmax_)),
        stride(_mm_set1_ps(static_cast<float>(stride_))) {}
};

// For the end points ex[0..3], ey[0..3] under the frame, clamped to [0, umax] x [0, vmax]: the
// fractions (du, dv) within their cells and the cells' row-major indices (row * stride + col;
// floor by truncation: u, v >= 0).
inline void sseGridCells(const SseFrame& f, const float* ex, const float* ey, __m128* du,
                         __m128* dv, __m128i* cell) {
  const __m128 x = _mm_loadu_ps(ex);
  const __m128 y = _mm_loadu_ps(ey);
  __m128 u = _mm_add_ps(f.px, _mm_sub_ps(_mm_mul_ps(f.c, x), _mm_mul_ps(f.s, y)));
  __m128 v = _mm_add_ps(f.py, _mm_add_ps(_mm_mul_ps(f.s, x), _mm_mul_ps(f.c, y)));
  u = _mm_min_ps(_mm_max_ps(u, f.zero), f.umax);
  v = _mm_min_ps(_mm_max_ps(v, f.zero), f.vmax);
  const __m128 fu = _mm_cvtepi32_ps(_mm_cvttps_epi32(u));
  const __m128 fv = _mm_cvtepi32_ps(_mm_cvttps_epi32(v));
  *du = _mm_sub_ps(u, fu);
  *dv = _mm_sub_ps(v, fv);
  *cell = _mm_cvttps_epi32(_mm_add_ps(_mm_mul_ps(fv, f.stride), fu));
}
#endif

#if defined(MBOT_LIKELIHOOD_NEON)
// The pose's grid offset and rotation and the clamp limits, broadcast for both NEON loops.
struct NeonFrame {
  float32x4_t px, py, c, s, zero, umax, vmax;
  NeonFrame(float px_, float py_, float c_, float s_, float umax_, float vmax_)
      : px(vdupq_n_f32(px_)),
        py(vdupq_n_f32(py_)),
        c(vdupq_n_f32(c_)),
        s(vdupq_n_f32(s_)),
        zero(vdupq_n_f32(0.0f)),
        umax(vdupq_n_f32(umax_)),
        vmax(vdupq_n_f32(vmax_)) {}
};

// Grid coordinates of the end points ex[0..3], ey[0..3] under the frame, clamped to
// [0, umax] x [0, vmax].
inline void neonGridCoords(const NeonFrame& f, const float* ex, const float* ey, float32x4_t* u,
                           float32x4_t* v) {
  const float32x4_t x = vld1q_f32(ex);
  const float32x4_t y = vld1q_f32(ey);
  *u = vaddq_f32(f.px, vsubq_f32(vmulq_f32(f.c, x), vmulq_f32(f.s, y)));
  *v = vaddq_f32(f.py, vaddq_f32(vmulq_f32(f.s, x), vmulq_f32(f.c, y)));
  *u = vminq_f32(vmaxq_f32(*u, f.zero), f.umax);
  *v = vminq_f32(vmaxq_f32(*v, f.zero), f.vmax);
}

// The four lanes summed in double, lane 0 first (as the SSE2 loops sum theirs).
inline double neonSum(float32x4_t acc) {
  return static_cast<double>(vgetq_lane_f32(acc, 0)) + vgetq_lane_f32(acc, 1) +
         vgetq_lane_f32(acc, 2) + vgetq_lane_f32(acc, 3);
}
#endif

}  // namespace

std::string RaySelectionOptions::validate(const std::string& prefix) const {
  if (ray_stride < 1) return prefix + "ray_stride must be >= 1";
  if (max_beams < 0) return prefix + "max_beams must be >= 0 (0 = no limit)";
  return "";
}

void prepareScan(const common::LaserRays& rays, const RaySelectionOptions& options,
                 PreparedScan* scan) {
  scan->end_x.clear();
  scan->end_y.clear();
  const int stride = std::max(1, options.ray_stride);
  int hit_index = 0;
  for (const common::LaserRay& ray : rays.rays) {
    if (!ray.hit || !std::isfinite(ray.end_x) || !std::isfinite(ray.end_y)) continue;
    if (hit_index++ % stride != 0) continue;
    scan->end_x.push_back(ray.end_x);
    scan->end_y.push_back(ray.end_y);
  }
  const size_t n = scan->size();
  if (options.max_beams > 0 && n > static_cast<size_t>(options.max_beams)) {
    const size_t m = static_cast<size_t>(options.max_beams);
    for (size_t i = 0; i < m; ++i) {  // j >= i, so compacting in place is safe
      const size_t j = i * n / m;
      scan->end_x[i] = scan->end_x[j];
      scan->end_y[i] = scan->end_y[j];
    }
    scan->end_x.resize(m);
    scan->end_y.resize(m);
  }
}

// The table is stored with a one-cell border holding the off-map value, (width + 2) x
// (height + 2), so the scoring loop clamps instead of branching: any point off the map clamps
// into the border.
void LikelihoodField::resetGeometry(int width, int height, double resolution_m,
                                    const geometry::Pose2D& origin, float off_map_log_likelihood) {
  width_ = width;
  height_ = height;
  resolution_m_ = resolution_m;
  origin_ = origin;
  origin_cos_ = std::cos(origin.theta);
  origin_sin_ = std::sin(origin.theta);
  off_map_ = off_map_log_likelihood;
  const size_t stride = static_cast<size_t>(width) + 2;
  table_.assign(stride * (static_cast<size_t>(height) + 2), off_map_log_likelihood);
  pairs_.clear();
#if defined(__SSE2__)
  if (rays_.interpolate && table_.size() < (size_t{1} << 22)) {
    pairs_.assign(2 * table_.size(), off_map_log_likelihood);
  }
#endif
}

float LikelihoodField::cellLogLikelihood(int col, int row) const {
  if (col < 0 || row < 0 || col >= width_ || row >= height_ || table_.empty()) return off_map_;
  return table_[(static_cast<size_t>(row) + 1) * (width_ + 2) + col + 1];
}

float LikelihoodField::pointLogLikelihood(double x_m, double y_m) const {
  if (table_.empty() || !std::isfinite(x_m) || !std::isfinite(y_m)) return off_map_;
  const double dx = x_m - origin_.x;
  const double dy = y_m - origin_.y;
  const double u = (origin_cos_ * dx + origin_sin_ * dy) / resolution_m_;
  const double v = (-origin_sin_ * dx + origin_cos_ * dy) / resolution_m_;
  if (!(u >= 0.0 && v >= 0.0 && u < width_ && v < height_)) return off_map_;
  return cellLogLikelihood(static_cast<int>(u), static_cast<int>(v));
}

double LikelihoodField::logLikelihood(const PreparedScan& scan,
                                      const geometry::Pose2D& pose) const {
  return score(scan, pose, true);
}

double LikelihoodField::scalarLogLikelihood(const PreparedScan& scan,
                                            const geometry::Pose2D& pose) const {
  return score(scan, pose, false);
}

const char* LikelihoodField::simdPath() {
#if defined(__SSE2__)
  return "sse2";
#elif defined(MBOT_LIKELIHOOD_NEON)
  return "neon";
#else
  return "scalar";
#endif
}

double LikelihoodField::score(const PreparedScan& scan, const geometry::Pose2D& pose,
                              bool simd) const {
  const size_t n = scan.size();
  if (n == 0) return 0.0;
  if (table_.empty() || !finitePose(pose)) return static_cast<double>(off_map_) * n;

  // The body pose in grid coordinates (cells, +1 for the border), folded with 1/resolution
  // into the rotation so a ray costs 4 multiply-adds.
  const double inv_res = 1.0 / resolution_m_;
  const double dx = pose.x - origin_.x;
  const double dy = pose.y - origin_.y;
  const double gx = origin_cos_ * dx + origin_sin_ * dy;
  const double gy = -origin_sin_ * dx + origin_cos_ * dy;
  const double gth = pose.theta - origin_.theta;
  // Clamp the pose far off the map so float stays exact enough; its points are off the map
  // anyway (a body more than 1e6 cells away cannot see the map with a finite-range laser).
  const float px = static_cast<float>(std::clamp(gx * inv_res + 1.0, -1e6, 1e6));
  const float py = static_cast<float>(std::clamp(gy * inv_res + 1.0, -1e6, 1e6));
  double sin_gth = 0.0, cos_gth = 0.0;
  detail::sinCos(gth, &sin_gth, &cos_gth);
  const float c = static_cast<float>(cos_gth * inv_res);
  const float s = static_cast<float>(sin_gth * inv_res);

  const float* ex = scan.end_x.data();
  const float* ey = scan.end_y.data();
  const float* table = table_.data();
  const int stride = width_ + 2;
  if (rays_.interpolate) return interpolatedSum(ex, ey, n, px, py, c, s, simd);
  const float umax = static_cast<float>(width_ + 1);
  const float vmax = static_cast<float>(height_ + 1);
  size_t i = 0;
  double total = 0.0;
#if defined(__SSE2__)
  // Four rays at a time. The cell index is formed in float (row * stride + col), exact while
  // the table has fewer than 2^24 cells (SSE2 has no 32-bit integer multiply); larger tables
  // take the scalar loop.
  if (simd && table_.size() < (size_t{1} << 24)) {
    const SseFrame frame(px, py, c, s, umax, vmax, stride);
    __m128 acc = _mm_setzero_ps();
    alignas(16) int32_t idx[4];
    for (; i + 4 <= n; i += 4) {
      __m128 du, dv;  // unused here: the nearest cell only
      __m128i cell;
      sseGridCells(frame, ex + i, ey + i, &du, &dv, &cell);
      _mm_store_si128(reinterpret_cast<__m128i*>(idx), cell);
      acc =
          _mm_add_ps(acc, _mm_setr_ps(table[idx[0]], table[idx[1]], table[idx[2]], table[idx[3]]));
    }
    alignas(16) float lanes[4];
    _mm_store_ps(lanes, acc);
    total = static_cast<double>(lanes[0]) + lanes[1] + lanes[2] + lanes[3];
  }
#elif defined(MBOT_LIKELIHOOD_NEON)
  // Four rays at a time, the same arithmetic as the SSE2 loop; NEON has a 32-bit integer
  // multiply-add, so the cell index is formed in int32 like the scalar loop's.
  if (simd && table_.size() <= static_cast<size_t>(std::numeric_limits<int32_t>::max())) {
    const NeonFrame frame(px, py, c, s, umax, vmax);
    float32x4_t acc = vdupq_n_f32(0.0f);
    alignas(16) int32_t idx[4];
    alignas(16) float t[4];
    for (; i + 4 <= n; i += 4) {
      float32x4_t u, v;
      neonGridCoords(frame, ex + i, ey + i, &u, &v);
      // Truncation is floor for u, v >= 0 (a NaN converts to 0, a border cell).
      const int32x4_t iu = vcvtq_s32_f32(u);
      const int32x4_t iv = vcvtq_s32_f32(v);
      vst1q_s32(idx, vmlaq_n_s32(iu, iv, stride));
      t[0] = table[idx[0]];
      t[1] = table[idx[1]];
      t[2] = table[idx[2]];
      t[3] = table[idx[3]];
      acc = vaddq_f32(acc, vld1q_f32(t));
    }
    total = neonSum(acc);
  }
#endif
  auto term = [&](size_t k) {
    const float u = std::min(std::max(px + c * ex[k] - s * ey[k], 0.0f), umax);
    const float v = std::min(std::max(py + s * ex[k] + c * ey[k], 0.0f), vmax);
    return table[static_cast<int>(v) * stride + static_cast<int>(u)];
  };
  // Four accumulators: float addition is not reassociated by the compiler.
  float a0 = 0.0f, a1 = 0.0f, a2 = 0.0f, a3 = 0.0f;
  for (; i + 4 <= n; i += 4) {
    a0 += term(i);
    a1 += term(i + 1);
    a2 += term(i + 2);
    a3 += term(i + 3);
  }
  for (; i < n; ++i) a0 += term(i);
  return total + a0 + a1 + a2 + a3;
}

// Bilinear interpolation between cell centres. Grid coordinates (u, v) include the border, so
// cell k's centre is at k + 0.5; u - 0.5 is clamped to [0, width + 0.99] so the four cells read are
// always inside the bordered table (points off the map blend into the off-map value).
double LikelihoodField::interpolatedSum(const float* ex, const float* ey, size_t n, float px,
                                        float py, float c, float s, bool simd) const {
  static_cast<void>(simd);  // unused on a build with no vector loop
  const float* table = table_.data();
  const int stride = width_ + 2;
  // The lower-left cell read is at most (width, height), so its +1 neighbours stay in the
  // border; 0.99 keeps the floor below width + 1 in float for any map under ~16000 cells.
  const float umax = static_cast<float>(width_) + 0.99f;
  const float vmax = static_cast<float>(height_) + 0.99f;
  const float half = 0.5f;
  size_t i = 0;
  double total = 0.0;
#if defined(__SSE2__)
  if (simd && !pairs_.empty()) {
    // As the loop below, with the four corners of a ray in one 16-byte load from pairs_ (eight
    // rays at a time first on a CPU with AVX2).
    const float* pairs = pairs_.data();
#if defined(MBOT_LIKELIHOOD_AVX2)
    if (n >= 8 && cpuHasAvx2()) {
      total += avx2Bilinear(pairs, ex, ey, n, px - half, py - half, c, s, umax, vmax, stride, &i);
    }
#endif
    const SseFrame frame(px - half, py - half, c, s, umax, vmax, stride);
    __m128 acc = _mm_setzero_ps();
    alignas(16) int32_t idx[4];
    for (; i + 4 <= n; i += 4) {
      __m128 du, dv;
      __m128i cell;
      sseGridCells(frame, ex + i, ey + i, &du, &dv, &cell);
      _mm_store_si128(reinterpret_cast<__m128i*>(idx), _mm_slli_epi32(cell, 1));
      // Each load is (t00, t01, t10, t11) of one ray; transposed, one vector per corner.
      __m128 t00 = _mm_loadu_ps(pairs + idx[0]);
      __m128 t01 = _mm_loadu_ps(pairs + idx[1]);
      __m128 t10 = _mm_loadu_ps(pairs + idx[2]);
      __m128 t11 = _mm_loadu_ps(pairs + idx[3]);
      _MM_TRANSPOSE4_PS(t00, t01, t10, t11);
      const __m128 bottom = _mm_add_ps(t00, _mm_mul_ps(du, _mm_sub_ps(t10, t00)));
      const __m128 top = _mm_add_ps(t01, _mm_mul_ps(du, _mm_sub_ps(t11, t01)));
      acc = _mm_add_ps(acc, _mm_add_ps(bottom, _mm_mul_ps(dv, _mm_sub_ps(top, bottom))));
    }
    alignas(16) float lanes[4];
    _mm_store_ps(lanes, acc);
    total += static_cast<double>(lanes[0]) + lanes[1] + lanes[2] + lanes[3];
  } else if (simd && table_.size() < (size_t{1} << 24)) {
    const SseFrame frame(px - half, py - half, c, s, umax, vmax, stride);
    __m128 acc = _mm_setzero_ps();
    alignas(16) int32_t idx[4];
    for (; i + 4 <= n; i += 4) {
      __m128 du, dv;
      __m128i cell;
      sseGridCells(frame, ex + i, ey + i, &du, &dv, &cell);
      _mm_store_si128(reinterpret_cast<__m128i*>(idx), cell);
      // Per ray two 64-bit loads, the cell pair of its row and of the row above, give
      // (t00, t10, t01, t11); a 4 x 4 transpose turns the four rays' into one vector per corner.
      __m128 t00 = quadAt(table + idx[0], stride);
      __m128 t10 = quadAt(table + idx[1], stride);
      __m128 t01 = quadAt(table + idx[2], stride);
      __m128 t11 = quadAt(table + idx[3], stride);
      _MM_TRANSPOSE4_PS(t00, t10, t01, t11);
      const __m128 bottom = _mm_add_ps(t00, _mm_mul_ps(du, _mm_sub_ps(t10, t00)));
      const __m128 top = _mm_add_ps(t01, _mm_mul_ps(du, _mm_sub_ps(t11, t01)));
      acc = _mm_add_ps(acc, _mm_add_ps(bottom, _mm_mul_ps(dv, _mm_sub_ps(top, bottom))));
    }
    alignas(16) float lanes[4];
    _mm_store_ps(lanes, acc);
    total = static_cast<double>(lanes[0]) + lanes[1] + lanes[2] + lanes[3];
  }
#elif defined(MBOT_LIKELIHOOD_NEON)
  if (simd && table_.size() <= static_cast<size_t>(std::numeric_limits<int32_t>::max())) {
    const NeonFrame frame(px - half, py - half, c, s, umax, vmax);
    float32x4_t acc = vdupq_n_f32(0.0f);
    alignas(16) int32_t idx[4];
    alignas(16) float t[4][4];  // t[corner][lane]: corners 00, 10, 01, 11
    for (; i + 4 <= n; i += 4) {
      float32x4_t u, v;
      neonGridCoords(frame, ex + i, ey + i, &u, &v);
      const int32x4_t iu = vcvtq_s32_f32(u);
      const int32x4_t iv = vcvtq_s32_f32(v);
      const float32x4_t du = vsubq_f32(u, vcvtq_f32_s32(iu));
      const float32x4_t dv = vsubq_f32(v, vcvtq_f32_s32(iv));
      vst1q_s32(idx, vmlaq_n_s32(iu, iv, stride));
      for (int lane = 0; lane < 4; ++lane) {
        const float* cell = table + idx[lane];
        t[0][lane] = cell[0];
        t[1][lane] = cell[1];
        t[2][lane] = cell[stride];
        t[3][lane] = cell[stride + 1];
      }
      const float32x4_t t00 = vld1q_f32(t[0]), t10 = vld1q_f32(t[1]);
      const float32x4_t t01 = vld1q_f32(t[2]), t11 = vld1q_f32(t[3]);
      const float32x4_t bottom = vaddq_f32(t00, vmulq_f32(du, vsubq_f32(t10, t00)));
      const float32x4_t top = vaddq_f32(t01, vmulq_f32(du, vsubq_f32(t11, t01)));
      acc = vaddq_f32(acc, vaddq_f32(bottom, vmulq_f32(dv, vsubq_f32(top, bottom))));
    }
    total = neonSum(acc);
  }
#endif
  for (; i < n; ++i) {
    const float u = std::min(std::max(px - half + c * ex[i] - s * ey[i], 0.0f), umax);
    const float v = std::min(std::max(py - half + s * ex[i] + c * ey[i], 0.0f), vmax);
    const int iu = static_cast<int>(u);
    const int iv = static_cast<int>(v);
    const float du = u - iu;
    const float dv = v - iv;
    const float* t = table + iv * stride + iu;
    const float bottom = t[0] + du * (t[1] - t[0]);
    const float top = t[stride] + du * (t[stride + 1] - t[stride]);
    total += bottom + dv * (top - bottom);
  }
  return total;
}

void LikelihoodField::logLikelihoods(const PreparedScan& scan, const ParticleVector& particles,
                                     std::vector<double>* out) const {
  out->resize(particles.size());
  for (size_t i = 0; i < particles.size(); ++i) (*out)[i] = logLikelihood(scan, particles[i].pose);
}

}  // namespace mbot::slam
