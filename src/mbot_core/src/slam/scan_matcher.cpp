#include "mbot_core/slam/scan_matcher.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <unordered_set>

#include "mbot_core/geometry/angles.h"

namespace mbot::slam {

std::string ScanMatcherOptions::validate(const std::string& prefix) const {
  if (!(resolution_m > 0.0) || !std::isfinite(resolution_m)) {
    return prefix + "resolution_m must be > 0";
  }
  if (!(sigma_m > 0.0) || !std::isfinite(sigma_m)) return prefix + "sigma_m must be > 0";
  if (coarse_factor < 1 || coarse_factor > 64) return prefix + "coarse_factor must be in [1, 64]";
  if (!(angle_step_rad >= 0.0) || !std::isfinite(angle_step_rad)) {
    return prefix + "angle_step_rad must be >= 0";
  }
  if (!(angle_step_cells > 0.0) || !std::isfinite(angle_step_cells)) {
    return prefix + "angle_step_cells must be > 0";
  }
  if (!(normal_radius_m > 0.0) || !std::isfinite(normal_radius_m)) {
    return prefix + "normal_radius_m must be > 0";
  }
  return "";
}

std::string RefineOptions::validate(const std::string& prefix) const {
  if (max_iterations < 1) return prefix + "max_iterations must be >= 1";
  if (!(max_correspondence_m > 0.0) || !std::isfinite(max_correspondence_m)) {
    return prefix + "max_correspondence_m must be > 0";
  }
  if (!(huber_m > 0.0) || !std::isfinite(huber_m)) return prefix + "huber_m must be > 0";
  if (!(point_weight >= 0.0 && point_weight <= 1.0))
    return prefix + "point_weight must be in [0, 1]";
  return "";
}

ScanMatcher::ScanMatcher(const ScanMatcherOptions& options) : options_(options) {
  const std::string error = options.validate();
  if (!error.empty()) throw std::invalid_argument(error);
}

void ScanMatcher::setReference(const std::vector<Point2>& points) {
  width_ = height_ = 0;
  fine_.clear();
  coarse_.clear();
  ref_points_.clear();
  ref_normals_.clear();
  nearest_.clear();
  double min_x = std::numeric_limits<double>::infinity(), min_y = min_x;
  double max_x = -min_x, max_y = -min_x;
  size_t n = 0;
  for (const Point2& p : points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    min_x = std::min(min_x, p.x);
    min_y = std::min(min_y, p.y);
    max_x = std::max(max_x, p.x);
    max_y = std::max(max_y, p.y);
    ++n;
  }
  if (n == 0) return;
  const double res = options_.resolution_m;
  const int radius = static_cast<int>(std::ceil(3.0 * options_.sigma_m / res));
  const double margin = (radius + 2) * res;
  origin_x_ = min_x - margin;
  origin_y_ = min_y - margin;
  width_ = static_cast<int>(std::ceil((max_x - min_x + 2 * margin) / res)) + 1;
  height_ = static_cast<int>(std::ceil((max_y - min_y + 2 * margin) / res)) + 1;
  fine_.assign(static_cast<size_t>(width_) * height_, 0.0f);
  nearest_.assign(fine_.size(), -1);
  ref_points_.reserve(n);
  for (const Point2& p : points) {
    if (std::isfinite(p.x) && std::isfinite(p.y)) ref_points_.push_back(p);
  }
  const double inv_two_sigma2 = 1.0 / (2.0 * options_.sigma_m * options_.sigma_m);
  for (size_t k = 0; k < ref_points_.size(); ++k) {
    const Point2& p = ref_points_[k];
    const int pc = static_cast<int>(std::floor((p.x - origin_x_) / res));
    const int pr = static_cast<int>(std::floor((p.y - origin_y_) / res));
    for (int r = pr - radius; r <= pr + radius; ++r) {
      const double cy = origin_y_ + (r + 0.5) * res - p.y;
      for (int c = pc - radius; c <= pc + radius; ++c) {
        const double cx = origin_x_ + (c + 0.5) * res - p.x;
        const float v = static_cast<float>(std::exp(-(cx * cx + cy * cy) * inv_two_sigma2));
        const size_t cell_index = static_cast<size_t>(r) * width_ + c;
        float& cell = fine_[cell_index];
        // The largest value is the nearest point.
        if (v > cell || nearest_[cell_index] < 0) {
          cell = std::max(cell, v);
          nearest_[cell_index] = static_cast<int>(k);
        }
      }
    }
  }
  computeNormals();
  // coarse(c, r) = max of fine over [c, c + D) x [r, r + D): rows first, then columns.
  const int d = options_.coarse_factor;
  std::vector<float> rows(fine_.size(), 0.0f);
  for (int r = 0; r < height_; ++r) {
    for (int c = 0; c < width_; ++c) {
      float m = 0.0f;
      for (int k = 0; k < d && c + k < width_; ++k) m = std::max(m, fine_[r * width_ + c + k]);
      rows[r * width_ + c] = m;
    }
  }
  coarse_.assign(fine_.size(), 0.0f);
  for (int r = 0; r < height_; ++r) {
    for (int c = 0; c < width_; ++c) {
      float m = 0.0f;
      for (int k = 0; k < d && r + k < height_; ++k) m = std::max(m, rows[(r + k) * width_ + c]);
      coarse_[r * width_ + c] = m;
    }
  }
}

double ScanMatcher::bilinear(double x, double y) const {
  const double gx = (x - origin_x_) / options_.resolution_m - 0.5;
  const double gy = (y - origin_y_) / options_.resolution_m - 0.5;
  if (!std::isfinite(gx) || !std::isfinite(gy)) return 0.0;
  const double fx = std::floor(gx), fy = std::floor(gy);
  if (fx < -2 || fy < -2 || fx > width_ + 1 || fy > height_ + 1) return 0.0;
  const int c = static_cast<int>(fx), r = static_cast<int>(fy);
  const double ax = gx - fx, ay = gy - fy;
  return (1 - ay) * ((1 - ax) * fine(c, r) + ax * fine(c + 1, r)) +
         ay * ((1 - ax) * fine(c, r + 1) + ax * fine(c + 1, r + 1));
}

double ScanMatcher::score(const std::vector<Point2>& query, const geometry::Pose2D& pose) const {
  if (!hasReference() || query.empty()) return 0.0;
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  double sum = 0.0;
  for (const Point2& p : query) {
    sum += bilinear(pose.x + c * p.x - s * p.y, pose.y + s * p.x + c * p.y);
  }
  return sum / query.size();
}

MatchResult ScanMatcher::match(const std::vector<Point2>& query, const geometry::Pose2D& guess,
                               const SearchWindow& window, double min_score) const {
  MatchResult result;
  result.pose = guess;
  std::vector<Point2> pts;
  pts.reserve(query.size());
  double max_r = 0.0;
  for (const Point2& p : query) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    pts.push_back(p);
    max_r = std::max(max_r, std::hypot(p.x, p.y));
  }
  if (!hasReference() || pts.empty() || !std::isfinite(guess.x) || !std::isfinite(guess.y) ||
      !std::isfinite(guess.theta) || !(window.xy_m >= 0.0) || !(window.theta_rad >= 0.0)) {
    return result;
  }
  result.valid = true;
  const double res = options_.resolution_m;
  double step = options_.angle_step_rad;
  if (step <= 0.0) step = max_r > res ? options_.angle_step_cells * res / max_r : 0.1;
  const int num_angles = static_cast<int>(std::ceil(window.theta_rad / step));
  const int w = static_cast<int>(std::ceil(window.xy_m / res));
  const int d = options_.coarse_factor;
  const size_t n = pts.size();

  // Per angle: every point's fine cell at zero translation offset.
  std::vector<std::vector<int>> cols(2 * num_angles + 1), rows(2 * num_angles + 1);
  for (int k = -num_angles; k <= num_angles; ++k) {
    const double th = guess.theta + k * step;
    const double c = std::cos(th), s = std::sin(th);
    auto& cc = cols[k + num_angles];
    auto& rr = rows[k + num_angles];
    cc.resize(n);
    rr.resize(n);
    for (size_t i = 0; i < n; ++i) {
      const double x = guess.x + c * pts[i].x - s * pts[i].y;
      const double y = guess.y + s * pts[i].x + c * pts[i].y;
      cc[i] = static_cast<int>(std::floor((x - origin_x_) / res));
      rr[i] = static_cast<int>(std::floor((y - origin_y_) / res));
    }
  }

  struct Candidate {
    float bound;
    int angle;  // index into cols / rows
    int i0;
    int j0;
  };
  std::vector<Candidate> candidates;
  for (int a = 0; a <= 2 * num_angles; ++a) {
    const auto& cc = cols[a];
    const auto& rr = rows[a];
    for (int j0 = -w; j0 <= w; j0 += d) {
      for (int i0 = -w; i0 <= w; i0 += d) {
        double sum = 0.0;
        for (size_t i = 0; i < n; ++i) sum += coarse(cc[i] + i0, rr[i] + j0);
        const float bound = static_cast<float>(sum / n);
        if (bound > min_score) candidates.push_back({bound, a, i0, j0});
      }
    }
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& l, const Candidate& r) { return l.bound > r.bound; });

  double best = -1.0;
  int best_a = num_angles, best_i = 0, best_j = 0;
  for (const Candidate& cand : candidates) {
    if (cand.bound <= best) break;
    const auto& cc = cols[cand.angle];
    const auto& rr = rows[cand.angle];
    for (int j = cand.j0; j < cand.j0 + d && j <= w; ++j) {
      for (int i = cand.i0; i < cand.i0 + d && i <= w; ++i) {
        double sum = 0.0;
        for (size_t p = 0; p < n; ++p) sum += fine(cc[p] + i, rr[p] + j);
        ++result.evaluated;
        const double s = sum / n;
        if (s > best) {
          best = s;
          best_a = cand.angle;
          best_i = i;
          best_j = j;
        }
      }
    }
  }
  if (best < 0.0) return result;  // nothing reached min_score

  // The runner-up outside the best's neighbourhood, by the same bound (stops as soon as no
  // block can beat it).
  if (window.second_exclusion_xy_m > 0.0) {
    const int ex = static_cast<int>(std::ceil(window.second_exclusion_xy_m / res));
    const int ea = static_cast<int>(std::ceil(window.second_exclusion_theta_rad / step));
    double second = min_score;
    for (const Candidate& cand : candidates) {
      if (cand.bound <= second) break;
      const bool near_angle = std::abs(cand.angle - best_a) <= ea;
      const auto& cc = cols[cand.angle];
      const auto& rr = rows[cand.angle];
      for (int j = cand.j0; j < cand.j0 + d && j <= w; ++j) {
        for (int i = cand.i0; i < cand.i0 + d && i <= w; ++i) {
          if (near_angle && std::abs(i - best_i) <= ex && std::abs(j - best_j) <= ex) continue;
          double sum = 0.0;
          for (size_t p = 0; p < n; ++p) sum += fine(cc[p] + i, rr[p] + j);
          ++result.evaluated;
          second = std::max(second, sum / n);
        }
      }
    }
    result.second_score = second > min_score ? second : 0.0;
  }

  // Refinement below the grid step: coordinate ascent on the bilinear score, shrinking steps,
  // kept inside the window.
  geometry::Pose2D pose{guess.x + best_i * res, guess.y + best_j * res,
                        guess.theta + (best_a - num_angles) * step};
  double best_score = score(pts, pose);
  double sxy = 0.5 * res, sth = 0.5 * step;
  for (int level = 0; level < 4; ++level) {
    for (int iter = 0; iter < 8; ++iter) {
      bool improved = false;
      const geometry::Pose2D deltas[6] = {{sxy, 0, 0},  {-sxy, 0, 0}, {0, sxy, 0},
                                          {0, -sxy, 0}, {0, 0, sth},  {0, 0, -sth}};
      for (const geometry::Pose2D& dlt : deltas) {
        const geometry::Pose2D p{pose.x + dlt.x, pose.y + dlt.y, pose.theta + dlt.theta};
        if (std::abs(p.x - guess.x) > window.xy_m + res ||
            std::abs(p.y - guess.y) > window.xy_m + res ||
            std::abs(p.theta - guess.theta) > window.theta_rad + step) {
          continue;
        }
        const double s = score(pts, p);
        if (s > best_score) {
          best_score = s;
          pose = p;
          improved = true;
        }
      }
      if (!improved) break;
    }
    sxy *= 0.5;
    sth *= 0.5;
  }
  pose.theta = geometry::wrapAngle(pose.theta);
  result.pose = pose;
  result.score = best_score;
  return result;
}

void ScanMatcher::computeNormals() {
  // Buckets of normal_radius_m: a point's neighbours are in its bucket and the 8 around it.
  const double b = options_.normal_radius_m;
  ref_normals_.assign(ref_points_.size(), Point2{0.0, 0.0});
  if (ref_points_.empty()) return;
  const int bw = static_cast<int>(std::ceil(width_ * options_.resolution_m / b)) + 1;
  const int bh = static_cast<int>(std::ceil(height_ * options_.resolution_m / b)) + 1;
  auto bucket = [&](const Point2& p) {
    const int c = std::clamp(static_cast<int>(std::floor((p.x - origin_x_) / b)), 0, bw - 1);
    const int r = std::clamp(static_cast<int>(std::floor((p.y - origin_y_) / b)), 0, bh - 1);
    return std::make_pair(c, r);
  };
  std::vector<int> start(static_cast<size_t>(bw) * bh + 1, 0);
  for (const Point2& p : ref_points_) {
    const auto cr = bucket(p);
    ++start[static_cast<size_t>(cr.second) * bw + cr.first + 1];
  }
  for (size_t i = 1; i < start.size(); ++i) start[i] += start[i - 1];
  std::vector<int> fill(start.begin(), start.end() - 1);
  std::vector<int> order(ref_points_.size());
  for (size_t k = 0; k < ref_points_.size(); ++k) {
    const auto cr = bucket(ref_points_[k]);
    order[fill[static_cast<size_t>(cr.second) * bw + cr.first]++] = static_cast<int>(k);
  }
  const double b2 = b * b;
  for (size_t k = 0; k < ref_points_.size(); ++k) {
    const Point2& p = ref_points_[k];
    const auto cr = bucket(p);
    double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
    int m = 0;
    for (int r = std::max(0, cr.second - 1); r <= std::min(bh - 1, cr.second + 1); ++r) {
      for (int c = std::max(0, cr.first - 1); c <= std::min(bw - 1, cr.first + 1); ++c) {
        const size_t bi = static_cast<size_t>(r) * bw + c;
        for (int t = start[bi]; t < start[bi + 1]; ++t) {
          const Point2& q = ref_points_[order[t]];
          const double dx = q.x - p.x, dy = q.y - p.y;
          if (dx * dx + dy * dy > b2) continue;
          sx += dx;
          sy += dy;
          sxx += dx * dx;
          sxy += dx * dy;
          syy += dy * dy;
          ++m;
        }
      }
    }
    if (m < 3) continue;
    const double mx = sx / m, my = sy / m;
    const double cxx = sxx / m - mx * mx, cxy = sxy / m - mx * my, cyy = syy / m - my * my;
    // Eigen-decomposition of the 2 x 2 scatter: a line when the smaller spread is small.
    const double tr = cxx + cyy, det = cxx * cyy - cxy * cxy;
    const double disc = std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
    const double l_small = 0.5 * tr - disc, l_big = 0.5 * tr + disc;
    if (!(l_big > 0.0) || l_small > 0.05 * l_big) continue;
    // Eigenvector of l_small.
    double nx = cxy, ny = l_small - cxx;
    if (std::abs(nx) + std::abs(ny) < 1e-12) {
      nx = l_small - cyy;
      ny = cxy;
    }
    const double len = std::hypot(nx, ny);
    if (!(len > 1e-12)) continue;
    ref_normals_[k] = {nx / len, ny / len};
  }
}

RefineResult ScanMatcher::refine(const std::vector<Point2>& query, const geometry::Pose2D& initial,
                                 const RefineOptions& options) const {
  RefineResult out;
  out.pose = initial;
  if (!hasReference() || query.empty() || !std::isfinite(initial.x) || !std::isfinite(initial.y) ||
      !std::isfinite(initial.theta)) {
    return out;
  }
  const double res = options_.resolution_m;
  const double max_d2 = options.max_correspondence_m * options.max_correspondence_m;
  geometry::Pose2D pose = initial;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  double sum_w_r2 = 0.0, sum_w = 0.0;
  int residuals = 0, pairs = 0;
  bool ok = false;
  for (int it = 0; it < options.max_iterations; ++it) {
    const double c = std::cos(pose.theta), s = std::sin(pose.theta);
    H.setZero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    sum_w_r2 = sum_w = 0.0;
    residuals = pairs = 0;
    auto add = [&](const Eigen::Vector3d& J, double r, double weight) {
      const double a = std::abs(r);
      const double w = weight * (a <= options.huber_m ? 1.0 : options.huber_m / a);
      H += w * J * J.transpose();
      g += w * J * r;
      sum_w_r2 += w * r * r;
      sum_w += w;
      ++residuals;
    };
    for (const Point2& p : query) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
      const double rx = c * p.x - s * p.y, ry = s * p.x + c * p.y;  // rotated, d/dtheta = (-ry, rx)
      const double qx = pose.x + rx, qy = pose.y + ry;
      const int col = static_cast<int>(std::floor((qx - origin_x_) / res));
      const int row = static_cast<int>(std::floor((qy - origin_y_) / res));
      if (col < 0 || row < 0 || col >= width_ || row >= height_) continue;
      const int idx = nearest_[static_cast<size_t>(row) * width_ + col];
      if (idx < 0) continue;
      const Point2& m = ref_points_[idx];
      const double ex = qx - m.x, ey = qy - m.y;
      if (ex * ex + ey * ey > max_d2) continue;
      ++pairs;
      const Point2& nrm = ref_normals_[idx];
      if (nrm.x != 0.0 || nrm.y != 0.0) {
        add(Eigen::Vector3d(nrm.x, nrm.y, -nrm.x * ry + nrm.y * rx), nrm.x * ex + nrm.y * ey, 1.0);
      } else {
        // A corner or a lone point: the nearest reference point is up to half the thinning
        // away from the true surface, so these pairs weigh less than the lines'.
        add(Eigen::Vector3d(1.0, 0.0, -ry), ex, options.point_weight);
        add(Eigen::Vector3d(0.0, 1.0, rx), ey, options.point_weight);
      }
    }
    out.iterations = it + 1;
    if (residuals < 6) {
      ok = false;
      break;
    }
    // Levenberg damping, tiny: keeps a degenerate direction (a corridor's axis) from jumping.
    Eigen::Matrix3d A = H;
    A.diagonal() += 1e-6 * H.diagonal().cwiseMax(1e-9) + Eigen::Vector3d::Constant(1e-9);
    const Eigen::Vector3d delta = -A.ldlt().solve(g);
    if (!delta.allFinite()) {
      ok = false;
      break;
    }
    ok = true;
    pose.x += delta.x();
    pose.y += delta.y();
    pose.theta += delta.z();
    if (std::hypot(delta.x(), delta.y()) < 1e-5 && std::abs(delta.z()) < 1e-6) break;
  }
  if (!ok) return out;
  pose.theta = geometry::wrapAngle(pose.theta);
  // Covariance at the final linearisation (one iteration before the last small step).
  const double var = sum_w_r2 / std::max(1.0, sum_w - 3.0);
  Eigen::Matrix3d A = H;
  A.diagonal() += Eigen::Vector3d::Constant(1e-9);
  const Eigen::Matrix3d cov = var * A.inverse();
  if (!cov.allFinite()) return out;
  out.valid = true;
  out.pose = pose;
  out.covariance = 0.5 * (cov + cov.transpose());
  out.pairs = pairs;
  out.rms_m = std::sqrt(sum_w_r2 / std::max(sum_w, 1e-12));
  out.inlier_fraction = static_cast<double>(pairs) / query.size();
  return out;
}

std::vector<Point2> thinPoints(const std::vector<Point2>& points, double spacing_m) {
  if (!(spacing_m > 0.0)) return points;
  std::unordered_set<uint64_t> seen;
  std::vector<Point2> out;
  for (const Point2& p : points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    const auto c = static_cast<uint64_t>(static_cast<int64_t>(std::floor(p.x / spacing_m)));
    const auto r = static_cast<uint64_t>(static_cast<int64_t>(std::floor(p.y / spacing_m)));
    if (seen.insert((c << 32) ^ (r & 0xffffffffULL)).second) out.push_back(p);
  }
  return out;
}

}  // namespace mbot::slam
