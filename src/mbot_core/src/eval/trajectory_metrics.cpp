#include "mbot_core/eval/trajectory_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mbot_core/geometry/angles.h"

namespace mbot::eval {

using geometry::Pose2D;

namespace {

bool finitePose(const StampedPose& s) {
  return std::isfinite(s.t) && std::isfinite(s.pose.x) && std::isfinite(s.pose.y) &&
         std::isfinite(s.pose.theta);
}

bool finitePose(const Pose2D& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta);
}

double meanOf(const std::vector<double>& v) {
  double sum = 0.0;
  for (double x : v) sum += x;
  return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
}

double stdOf(const std::vector<double>& v, double mean) {
  if (v.size() < 2) return 0.0;
  double sum = 0.0;
  for (double x : v) sum += (x - mean) * (x - mean);
  return std::sqrt(sum / static_cast<double>(v.size()));
}

}  // namespace

long nearestSample(const Trajectory& trajectory, double t, double max_dt_s) {
  if (trajectory.empty() || !std::isfinite(t)) return -1;
  const auto it = std::lower_bound(trajectory.begin(), trajectory.end(), t,
                                   [](const StampedPose& s, double v) { return s.t < v; });
  long best = -1;
  double best_dt = std::numeric_limits<double>::infinity();
  for (auto c : {it, it == trajectory.begin() ? trajectory.end() : it - 1}) {
    if (c == trajectory.end() || !finitePose(*c)) continue;
    const double dt = std::abs(c->t - t);
    if (dt < best_dt) {
      best_dt = dt;
      best = static_cast<long>(c - trajectory.begin());
    }
  }
  return best >= 0 && best_dt <= max_dt_s ? best : -1;
}

std::vector<PosePair> associate(const Trajectory& estimate, const Trajectory& reference,
                                double max_dt_s) {
  // reference index -> (estimate index, |dt|) of its nearest claimant
  std::vector<long> claim(reference.size(), -1);
  std::vector<double> claim_dt(reference.size(), std::numeric_limits<double>::infinity());
  double last_t = -std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < estimate.size(); ++i) {
    if (!finitePose(estimate[i]) || estimate[i].t < last_t) continue;
    last_t = estimate[i].t;
    const long r = nearestSample(reference, estimate[i].t, max_dt_s);
    if (r < 0) continue;
    const double dt = std::abs(reference[r].t - estimate[i].t);
    if (dt < claim_dt[r]) {
      claim_dt[r] = dt;
      claim[r] = static_cast<long>(i);
    }
  }
  std::vector<PosePair> pairs;
  for (size_t r = 0; r < reference.size(); ++r) {
    if (claim[r] < 0) continue;
    if (!pairs.empty() && static_cast<long>(pairs.back().estimate) >= claim[r]) continue;
    pairs.push_back({static_cast<size_t>(claim[r]), r});
  }
  return pairs;
}

Pose2D alignSE2(const std::vector<Pose2D>& estimate, const std::vector<Pose2D>& reference) {
  const size_t n = std::min(estimate.size(), reference.size());
  if (n == 0) return {};
  double ex = 0.0, ey = 0.0, rx = 0.0, ry = 0.0;
  for (size_t i = 0; i < n; ++i) {
    ex += estimate[i].x;
    ey += estimate[i].y;
    rx += reference[i].x;
    ry += reference[i].y;
  }
  ex /= n;
  ey /= n;
  rx /= n;
  ry /= n;
  double dot = 0.0, cross = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double ax = estimate[i].x - ex, ay = estimate[i].y - ey;
    const double bx = reference[i].x - rx, by = reference[i].y - ry;
    dot += ax * bx + ay * by;
    cross += ax * by - ay * bx;
  }
  const double theta = (dot == 0.0 && cross == 0.0) ? 0.0 : std::atan2(cross, dot);
  const double c = std::cos(theta), s = std::sin(theta);
  return {rx - (c * ex - s * ey), ry - (s * ex + c * ey), theta};
}

AteResult absoluteTrajectoryError(const std::vector<Pose2D>& estimate,
                                  const std::vector<Pose2D>& reference, bool align) {
  AteResult r;
  const size_t n = std::min(estimate.size(), reference.size());
  if (n == 0) return r;
  r.alignment = align ? alignSE2(estimate, reference) : Pose2D{};
  std::vector<double> err;
  err.reserve(n);
  double sq = 0.0, hsq = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const Pose2D p = geometry::compose(r.alignment, estimate[i]);
    const double e = std::hypot(p.x - reference[i].x, p.y - reference[i].y);
    const double h = geometry::wrapAngle(p.theta - reference[i].theta);
    err.push_back(e);
    sq += e * e;
    hsq += h * h;
    r.max_m = std::max(r.max_m, e);
  }
  r.samples = static_cast<int>(n);
  r.rmse_m = std::sqrt(sq / n);
  r.heading_rmse_rad = std::sqrt(hsq / n);
  r.mean_m = meanOf(err);
  std::sort(err.begin(), err.end());
  r.median_m = n % 2 ? err[n / 2] : 0.5 * (err[n / 2 - 1] + err[n / 2]);
  return r;
}

std::vector<Relation> consecutiveRelations(const Trajectory& reference) {
  std::vector<Relation> out;
  for (size_t i = 1; i < reference.size(); ++i) {
    const StampedPose& a = reference[i - 1];
    const StampedPose& b = reference[i];
    if (!finitePose(a) || !finitePose(b)) continue;
    out.push_back({a.t, b.t, geometry::between(a.pose, b.pose)});
  }
  return out;
}

RelativeErrorResult relativePoseError(const Trajectory& estimate,
                                      const std::vector<Relation>& relations, double max_dt_s) {
  RelativeErrorResult r;
  std::vector<double> trans, rot;
  for (const Relation& rel : relations) {
    const long a = nearestSample(estimate, rel.t1, max_dt_s);
    const long b = nearestSample(estimate, rel.t2, max_dt_s);
    if (a < 0 || b < 0 || !std::isfinite(rel.delta.x) || !std::isfinite(rel.delta.y) ||
        !std::isfinite(rel.delta.theta)) {
      ++r.unmatched;
      continue;
    }
    const Pose2D d = geometry::between(estimate[a].pose, estimate[b].pose);
    const Pose2D e = geometry::between(rel.delta, d);
    trans.push_back(std::hypot(e.x, e.y));
    rot.push_back(std::abs(geometry::wrapAngle(e.theta)));
  }
  r.relations = static_cast<int>(trans.size());
  if (trans.empty()) return r;
  r.trans_mean_m = meanOf(trans);
  r.rot_mean_rad = meanOf(rot);
  r.trans_std_m = stdOf(trans, r.trans_mean_m);
  r.rot_std_rad = stdOf(rot, r.rot_mean_rad);
  for (size_t i = 0; i < trans.size(); ++i) {
    r.trans_sq_mean_m2 += trans[i] * trans[i] / trans.size();
    r.rot_sq_mean_rad2 += rot[i] * rot[i] / rot.size();
    r.trans_max_m = std::max(r.trans_max_m, trans[i]);
    r.rot_max_rad = std::max(r.rot_max_rad, rot[i]);
  }
  return r;
}

ThreeCorneredHat threeCorneredHat(const std::vector<Pose2D>& a, const std::vector<Pose2D>& b,
                                  const std::vector<Pose2D>& c) {
  ThreeCorneredHat h;
  const size_t n = std::min(a.size(), std::min(b.size(), c.size()));
  double v_ab = 0.0, v_ac = 0.0, v_bc = 0.0;
  auto diff = [](const Pose2D& x, const Pose2D& y) {
    const Pose2D e = geometry::between(x, y);
    return std::hypot(e.x, e.y);
  };
  for (size_t i = 0; i < n; ++i) {
    if (!finitePose(a[i]) || !finitePose(b[i]) || !finitePose(c[i])) continue;
    const double ab = diff(a[i], b[i]), ac = diff(a[i], c[i]), bc = diff(b[i], c[i]);
    h.mean_ab_m += ab;
    h.mean_ac_m += ac;
    h.mean_bc_m += bc;
    v_ab += ab * ab;
    v_ac += ac * ac;
    v_bc += bc * bc;
    ++h.pairs;
  }
  if (h.pairs == 0) return h;
  const double k = 1.0 / h.pairs;
  h.mean_ab_m *= k;
  h.mean_ac_m *= k;
  h.mean_bc_m *= k;
  v_ab *= k;
  v_ac *= k;
  v_bc *= k;
  h.var_a_m2 = 0.5 * (v_ab + v_ac - v_bc);
  h.var_b_m2 = 0.5 * (v_ab + v_bc - v_ac);
  h.var_c_m2 = 0.5 * (v_ac + v_bc - v_ab);
  return h;
}

}  // namespace mbot::eval
