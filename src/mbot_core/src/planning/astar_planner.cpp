#include "mbot_core/planning/astar_planner.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace mbot::planning {
namespace {

constexpr double kSqrt2 = 1.41421356237309504880;

// Moves: 0..3 cardinal (E, N, W, S), 4..7 diagonal (NE, NW, SW, SE). Diagonal 4 + a needs the
// cardinal cells a and (a + 1) % 4 beside it (no corner cutting).
constexpr int kDc[8] = {1, 0, -1, 0, 1, -1, -1, 1};
constexpr int kDr[8] = {0, 1, 0, -1, 1, 1, -1, -1};

// Pruned moves. A node i reached from its parent p by move k needs not try a neighbour j that
// p reaches directly by an allowed move no dearer than the move k plus the move i -> j (or
// j == p): p was expanded before i, so j already holds a g at most that, and the move from i
// could not improve it. PruneTable::mask[k][moves of p] is the mask of i's moves to skip with
// uniform costs (direct move strictly shorter); k == 8 (the start, no parent) skips nothing.
// With obstacle penalties a direct diagonal p -> j may be dearer than two straight moves
// through a cheaper i, but a direct straight move p -> j never is: it costs
// straight + q(p) + q(j), and every move costs at least straight + the q of both its ends, so
// p -> i -> j costs at least 2 straight + q(p) + q(j) (also in the integer units, where a
// diagonal's q part is floor((q(a) + q(b)) * diag / straight) >= q(a) + q(b)).
// PruneTable::band_mask skips j == p and the j that p reaches by an allowed straight move:
// for a diagonal k that is the uniform-cost set, for a straight k the uniform-cost set less
// the two diagonal ones.
// log2 of the open list's buckets per straight move (see setGrid()): finer for uniform costs,
// whose few distinct keys are usually in buckets of their own anyway; coarser with penalties,
// where keys are spread and a bucket per key costs a bucket change per pop.
constexpr int kBucketFraction = 9;
constexpr int kBandBucketFraction = 7;

// A bucket's entries in push order -> key descending, push order kept among equal keys (a
// stable sort), so the back is the smallest key pushed last. Usually already so or short
// (insertion sort); otherwise a bottom-up merge sort through `scratch` (no allocation once it
// has grown, unlike std::stable_sort).
template <typename Entry>
void sortBucket(std::vector<Entry>* bucket, std::vector<Entry>* scratch) {
  std::vector<Entry>& v = *bucket;
  const size_t n = v.size();
  size_t k = 1;
  while (k < n && v[k - 1].key >= v[k].key) ++k;
  if (k == n) return;
  if (n <= 32) {
    for (; k < n; ++k) {
      const Entry e = v[k];
      size_t j = k;
      while (j > 0 && v[j - 1].key < e.key) {
        v[j] = v[j - 1];
        --j;
      }
      v[j] = e;
    }
    return;
  }
  if (scratch->size() < n) scratch->resize(n);
  Entry* src = v.data();
  Entry* dst = scratch->data();
  for (size_t width = 1; width < n; width *= 2) {
    for (size_t lo = 0; lo < n; lo += 2 * width) {
      const size_t mid = std::min(n, lo + width);
      const size_t hi = std::min(n, lo + 2 * width);
      size_t a = lo;
      size_t b = mid;
      size_t o = lo;
      while (a < mid && b < hi) dst[o++] = src[b].key > src[a].key ? src[b++] : src[a++];
      while (a < mid) dst[o++] = src[a++];
      while (b < hi) dst[o++] = src[b++];
    }
    std::swap(src, dst);
  }
  if (src != v.data()) std::copy(src, src + n, v.data());
}

struct PruneTable {
  uint8_t mask[9][256];
  uint8_t band_mask[9][256];
  PruneTable() : mask{}, band_mask{} {
    for (int k = 0; k < 8; ++k) {
      const double ck = k >= 4 ? kSqrt2 : 1.0;
      for (int mp = 0; mp < 256; ++mp) {
        uint8_t m = 0;
        uint8_t b = 0;
        for (int d = 0; d < 8; ++d) {
          const int x = kDc[k] + kDc[d];  // j relative to p
          const int y = kDr[k] + kDr[d];
          if (x == 0 && y == 0) {
            m |= static_cast<uint8_t>(1u << d);
            b |= static_cast<uint8_t>(1u << d);
            continue;
          }
          for (int e = 0; e < 8; ++e) {
            if (kDc[e] != x || kDr[e] != y || !(mp >> e & 1)) continue;
            const double direct = e >= 4 ? kSqrt2 : 1.0;
            const double via_i = ck + (d >= 4 ? kSqrt2 : 1.0);
            if (direct < via_i - 1e-9) m |= static_cast<uint8_t>(1u << d);
            if (e < 4) b |= static_cast<uint8_t>(1u << d);
          }
        }
        mask[k][mp] = m;
        band_mask[k][mp] = b;
      }
    }
  }
};
const PruneTable kPrune;

std::string cellText(const Cell& c) {
  return "(" + std::to_string(c.col) + ", " + std::to_string(c.row) + ")";
}

std::string numText(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3f", v);
  return buf;
}

}  // namespace

const char* toString(PlanStatus status) {
  switch (status) {
    case PlanStatus::kOk:
      return "ok";
    case PlanStatus::kStartInObstacle:
      return "start_in_obstacle";
    case PlanStatus::kGoalInObstacle:
      return "goal_in_obstacle";
    case PlanStatus::kStartOffMap:
      return "start_off_map";
    case PlanStatus::kGoalOffMap:
      return "goal_off_map";
    case PlanStatus::kUnreachable:
      return "unreachable";
    case PlanStatus::kTimedOut:
      return "timed_out";
  }
  return "unknown";
}

AStarOptions AStarOptions::pureGrid() {
  AStarOptions o;
  o.min_clearance_m = 0.0;
  o.cost_band_m = 0.0;
  o.cost_weight = 0.0;
  return o;
}

std::string AStarOptions::validate(const std::string& prefix) const {
  if (!std::isfinite(min_clearance_m) || min_clearance_m < 0.0) {
    return prefix + "min_clearance_m must be finite and >= 0";
  }
  if (!std::isfinite(cost_band_m) || cost_band_m < 0.0) {
    return prefix + "cost_band_m must be finite and >= 0";
  }
  if (!std::isfinite(cost_weight) || cost_weight < 0.0) {
    return prefix + "cost_weight must be finite and >= 0";
  }
  if (!std::isfinite(cost_exponent) || cost_exponent <= 0.0) {
    return prefix + "cost_exponent must be finite and > 0";
  }
  if (max_expansions < 0) return prefix + "max_expansions must be >= 0 (0 = no limit)";
  return "";
}

AStarPlanner::AStarPlanner(const AStarOptions& options) : options_(options) {
  const std::string error = options_.validate("AStarOptions.");
  if (!error.empty()) throw std::invalid_argument(error);
}

void AStarPlanner::setGrid(const ObstacleDistanceGrid& grid) {
  width_ = grid.width();
  height_ = grid.height();
  resolution_m_ = grid.resolutionM();
  origin_x_m_ = grid.originXM();
  origin_y_m_ = grid.originYM();
  cos_yaw_ = std::cos(grid.originYawRad());
  sin_yaw_ = std::sin(grid.originYawRad());

  const size_t n = static_cast<size_t>(width_) * static_cast<size_t>(height_);
  // Division by the width as a multiply and shift: with l = ceil(log2 width) and
  // m = ceil(2^(32 + l) / width), floor(i * m / 2^(32 + l)) = floor(i / width) for every
  // i < 2^32 (Granlund and Montgomery 1994); i < 2^31 keeps i * m < 2^64.
  {
    int l = 0;
    while ((int64_t{1} << l) < std::max(width_, 1)) ++l;
    row_shift_ = 32 + l;
    const uint64_t w = static_cast<uint64_t>(std::max(width_, 1));
    row_magic_ = ((uint64_t{1} << row_shift_) + w - 1) / w;
  }
  penalty_.resize(n);
  const double clear = options_.min_clearance_m;
  const double band = options_.cost_band_m;
  const bool band_option = band > 0.0 && options_.cost_weight > 0.0;
  float min_penalty = 1e31f;
  float max_penalty = 0.0f;
  for (int row = 0; row < height_; ++row) {
    for (int col = 0; col < width_; ++col) {
      const size_t i = static_cast<size_t>(row) * width_ + col;
      if (!isPassable(grid, col, row, clear)) {
        penalty_[i] = -1.0f;
        continue;
      }
      const double excess = grid.distanceM(col, row) - clear;  // >= -1e-6
      double p = 0.0;
      if (band_option && excess < band) {
        const double x = std::min(1.0, (band - std::max(0.0, excess)) / band);
        p = options_.cost_weight * std::pow(x, options_.cost_exponent);
      }
      penalty_[i] = static_cast<float>(p);
      min_penalty = std::min(min_penalty, penalty_[i]);
      max_penalty = std::max(max_penalty, penalty_[i]);
    }
  }
  if (min_penalty > 1e30f) min_penalty = 0.0f;
  use_band_ = max_penalty > 0.0f;

  // Units: 2^unit_shift_ per straight move, as fine as q = half penalty * 2^shift fits 31
  // bits and the dearest conceivable path (every cell, each by the dearest diagonal) 62 bits.
  const double max_half = 0.5 * static_cast<double>(max_penalty);
  const double worst_path =
      static_cast<double>(std::max<size_t>(n, 1)) * 1.5 * (1.0 + 2 * max_half);
  unit_shift_ = 24;
  while (unit_shift_ > 0 && (std::ldexp(max_half, unit_shift_) >= 2147483647.0 ||
                             std::ldexp(worst_path, unit_shift_) >= 1.4e14)) {
    --unit_shift_;
  }
  straight_units_ = uint64_t{1} << unit_shift_;
  diag_units_ = static_cast<uint64_t>(std::llround(std::ldexp(kSqrt2, unit_shift_)));
  auto quantise = [this](float penalty) {
    return static_cast<uint32_t>(std::llround(std::ldexp(0.5 * penalty, unit_shift_)));
  };
  // The cheapest moves of the map bound every move from below: the heuristic, exactly
  // consistent in these integers (octile over costs h_straight_ <= h_diag_ <= 2 h_straight_).
  const uint64_t q_min = quantise(min_penalty);
  h_straight_ = straight_units_ + 2 * q_min;
  h_diag_ = diag_units_ + ((2 * q_min * diag_units_) >> unit_shift_);

  // Bucket queue geometry: window = the dearest move + the dearest heuristic move; buckets of
  // 2^-kBucketFraction (2^-kBandBucketFraction with penalties) of a straight move, widened until
  // at most 4096 buckets span the window plus one bucket.
  const uint64_t max_q = quantise(max_penalty);
  const uint64_t max_move = diag_units_ + ((2 * max_q * diag_units_) >> unit_shift_);
  window_units_ = max_move + h_diag_ + 1;
  bucket_shift_ = std::max(0, unit_shift_ - (use_band_ ? kBandBucketFraction : kBucketFraction));
  while ((window_units_ >> bucket_shift_) + 2 > 4096) ++bucket_shift_;
  size_t bucket_count = 64;
  while (bucket_count < (window_units_ >> bucket_shift_) + 2) bucket_count *= 2;
  buckets_.resize(bucket_count);
  for (auto& b : buckets_) b.clear();
  bucket_bits_.assign(bucket_count / 64, 0);

  if (state_.size() != n) {  // a new size invalidates every stamp
    state_.assign(n, 0);
    search_id_ = 0;
  }
  q_.assign(n, 0);
  moves_.assign(n, 0);
  parent_move_.assign(n, 0);
  auto passable = [this](int col, int row) {
    return col >= 0 && row >= 0 && col < width_ && row < height_ &&
           penalty_[static_cast<size_t>(row) * width_ + col] >= 0.0f;
  };
  for (int row = 0; row < height_; ++row) {
    for (int col = 0; col < width_; ++col) {
      const size_t i = static_cast<size_t>(row) * width_ + col;
      q_[i] = penalty_[i] > 0.0f ? quantise(penalty_[i]) : 0u;
      if (!passable(col, row)) continue;
      uint8_t m = 0;
      for (int k = 0; k < 4; ++k) {
        if (passable(col + kDc[k], row + kDr[k])) m |= static_cast<uint8_t>(1u << k);
      }
      for (int a = 0; a < 4; ++a) {
        const int k = 4 + a;
        const bool sides = (m >> a & 1u) && (m >> ((a + 1) % 4) & 1u);
        if (sides && passable(col + kDc[k], row + kDr[k])) m |= static_cast<uint8_t>(1u << k);
      }
      moves_[i] = m;
    }
  }
}

bool AStarPlanner::worldToCell(const WorldPoint& p, Cell* cell) const {
  const double dx = p.x_m - origin_x_m_;
  const double dy = p.y_m - origin_y_m_;
  const double gx = (cos_yaw_ * dx + sin_yaw_ * dy) / resolution_m_;
  const double gy = (-sin_yaw_ * dx + cos_yaw_ * dy) / resolution_m_;
  if (!std::isfinite(gx) || !std::isfinite(gy) || std::abs(gx) > 1e9 || std::abs(gy) > 1e9) {
    cell->col = cell->row = -1;
    return false;
  }
  cell->col = static_cast<int>(std::floor(gx));
  cell->row = static_cast<int>(std::floor(gy));
  return cell->col >= 0 && cell->row >= 0 && cell->col < width_ && cell->row < height_;
}

WorldPoint AStarPlanner::cellToWorld(const Cell& cell) const {
  const double gx = (cell.col + 0.5) * resolution_m_;
  const double gy = (cell.row + 0.5) * resolution_m_;
  return {origin_x_m_ + cos_yaw_ * gx - sin_yaw_ * gy, origin_y_m_ + sin_yaw_ * gx + cos_yaw_ * gy};
}

PlanResult AStarPlanner::fail(PlanStatus status, const std::string& message) const {
  PlanResult r;
  r.status = status;
  r.message = message;
  return r;
}

PlanResult AStarPlanner::plan(const WorldPoint& start, const WorldPoint& goal) {
  Cell s;
  Cell g;
  const bool s_in = worldToCell(start, &s);
  const bool g_in = worldToCell(goal, &g);
  if (!s_in) {
    return fail(PlanStatus::kStartOffMap,
                "start (" + numText(start.x_m) + ", " + numText(start.y_m) + ") m is off the map");
  }
  if (!g_in) {
    return fail(PlanStatus::kGoalOffMap,
                "goal (" + numText(goal.x_m) + ", " + numText(goal.y_m) + ") m is off the map");
  }
  return plan(s, g);
}

template <bool kBand>
void AStarPlanner::search(int32_t start_i, int32_t goal_i, int goal_col, int goal_row,
                          int* expanded_out, bool* found, bool* timed_out) {
  // New search: bump the stamp; on wrap-around (16 bits) clear them once.
  if (++search_id_ >= 0x8000u) {
    std::fill(state_.begin(), state_.end(), 0);
    search_id_ = 1;
  }
  constexpr uint64_t kGMask = (uint64_t{1} << 48) - 1;
  const uint64_t open_tag = uint64_t{2 * search_id_} << 48;
  const uint64_t closed_tag = open_tag + (uint64_t{1} << 48);
  const uint64_t hs = h_straight_;
  const uint64_t hd_minus_hs = h_diag_ - h_straight_;
  auto heuristic = [=](int col, int row) {
    const uint64_t dc = static_cast<uint64_t>(std::abs(col - goal_col));
    const uint64_t dr = static_cast<uint64_t>(std::abs(row - goal_row));
    return std::max(dc, dr) * hs + std::min(dc, dr) * hd_minus_hs;
  };
  // The queue (empty: every search empties what it leaves, see the end).
  const size_t bucket_mask = buckets_.size() - 1;
  const int bshift = bucket_shift_;
  uint64_t last = heuristic(start_i % width_, start_i / width_);
  size_t cur = (last >> bshift) & bucket_mask;
  std::vector<OpenEntry>* const buckets = buckets_.data();
  uint64_t* const bits = bucket_bits_.data();
  auto push = [&](uint64_t key, int32_t index, unsigned todo, int move)
      __attribute__((always_inline)) {
    key = std::max(key, last);  // never needed with a consistent heuristic: a safeguard
    const size_t b = (key >> bshift) & bucket_mask;
    std::vector<OpenEntry>& v = buckets[b];
    const OpenEntry e{key, index, static_cast<uint8_t>(todo), static_cast<uint8_t>(move)};
    if (b != cur) {
      v.push_back(e);
      bits[b >> 6] |= uint64_t{1} << (b & 63);
      return;
    }
    // The current bucket, sorted: in front of the entries with smaller keys (usually none).
    v.push_back(e);
    size_t k = v.size() - 1;
    while (k > 0 && v[k - 1].key < key) {
      v[k] = v[k - 1];
      --k;
    }
    v[k] = e;
  };
  // Makes the next non-empty bucket after `cur` (circularly) the current one; false if none.
  const size_t words = bucket_bits_.size();
  auto advance = [&]() {
    size_t w = (cur + 1) >> 6;
    uint64_t m = (cur + 1) & 63 ? ~uint64_t{0} << ((cur + 1) & 63) : ~uint64_t{0};
    if (w >= words) {
      w = 0;
      m = ~uint64_t{0};
    }
    for (size_t tries = 0; tries <= words; ++tries) {
      const uint64_t x = bits[w] & m;
      if (x != 0) {
        const size_t b = w * 64 + __builtin_ctzll(x);
        bits[w] &= ~(uint64_t{1} << (b & 63));
        cur = b;
        std::vector<OpenEntry>& v = buckets[b];
        if (v.size() > 1) sortBucket(&v, &scratch_);
        return true;
      }
      m = ~uint64_t{0};
      w = w + 1 == words ? 0 : w + 1;
    }
    return false;
  };

  uint64_t* const state = state_.data();
  const uint32_t* const qs = q_.data();
  const uint8_t* const moves = moves_.data();
  uint8_t* const parent_move = parent_move_.data();
  int32_t offset[8];
  for (int k = 0; k < 8; ++k) offset[k] = kDr[k] * width_ + kDc[k];
  const uint64_t step[2] = {straight_units_, diag_units_};
  const int shift = unit_shift_;
  const int max_expansions = options_.max_expansions;
  const uint64_t row_magic = row_magic_;
  const int row_shift = row_shift_;

  state[start_i] = open_tag;               // g = 0
  push(last, start_i, moves[start_i], 8);  // no parent: nothing pruned

  int expanded = 0;
  for (;;) {
    if (buckets[cur].empty() && !advance()) break;
    std::vector<OpenEntry>& v = buckets[cur];
    const OpenEntry top = v.back();
    v.pop_back();
    const int32_t i = top.index;
    last = top.key;
    const uint64_t s = state[i];
    if (s >= closed_tag) continue;  // stale entry
    // The entry is the one of the node's g: its move is the node's parent move.
    parent_move[i] = top.move;
    if (i == goal_i) {
      *found = true;
      break;
    }
    if (max_expansions > 0 && expanded >= max_expansions) {
      *timed_out = true;
      break;
    }
    state[i] = closed_tag | (s & kGMask);
    ++expanded;
    const int row = static_cast<int>((static_cast<uint64_t>(i) * row_magic) >> row_shift);
    const int col = i - row * width_;
    const uint64_t g_i = s & kGMask;
    const uint64_t q_i = kBand ? qs[i] : 0;
    const unsigned moves_i = moves[i];
    const uint8_t* const prune = kBand ? kPrune.band_mask[0] : kPrune.mask[0];
    const unsigned todo = top.todo;
    for (unsigned m = todo; m != 0; m &= m - 1) {
      const int k = __builtin_ctz(m);
      const int32_t j = i + offset[k];
      const uint64_t sj = state[j];
      if (!kBand && sj >= closed_tag) continue;
      uint64_t cost = step[k >= 4];
      if (kBand) {
        const uint64_t q = q_i + qs[j];
        cost += k >= 4 ? (q * diag_units_) >> shift : q;
      }
      const uint64_t ng = g_i + cost;
      // With penalties whether a neighbour is closed and whether it improves are hard to
      // predict: one branch for both (a closed state is >= closed_tag) is faster than two.
      const bool better = kBand ? (sj < open_tag) | (((open_tag | ng) < sj) & (sj < closed_tag))
                                : sj < open_tag || (open_tag | ng) < sj;
      if (better) {
        state[j] = open_tag | ng;
        push(ng + heuristic(col + kDc[k], row + kDr[k]), j, moves[j] & ~prune[k * 256 + moves_i],
             k);
      }
    }
  }
  // A found or timed-out search leaves entries: empty their buckets for the next one.
  buckets[cur].clear();
  for (size_t w = 0; w < words; ++w) {
    for (uint64_t x = bits[w]; x != 0; x &= x - 1) buckets[w * 64 + __builtin_ctzll(x)].clear();
    bits[w] = 0;
  }
  *expanded_out = expanded;
}

PlanResult AStarPlanner::plan(const Cell& start, const Cell& goal) {
  auto inside = [this](const Cell& c) {
    return c.col >= 0 && c.row >= 0 && c.col < width_ && c.row < height_;
  };
  auto size_text = [this] { return std::to_string(width_) + " x " + std::to_string(height_); };
  if (!inside(start)) {
    return fail(PlanStatus::kStartOffMap,
                "start cell " + cellText(start) + " is off the " + size_text() + " map");
  }
  if (!inside(goal)) {
    return fail(PlanStatus::kGoalOffMap,
                "goal cell " + cellText(goal) + " is off the " + size_text() + " map");
  }
  const int32_t start_i = start.row * width_ + start.col;
  const int32_t goal_i = goal.row * width_ + goal.col;
  auto clear_text = [this] {
    return " (an obstacle or closer than min_clearance_m " + numText(options_.min_clearance_m) +
           ")";
  };
  if (penalty_[start_i] < 0.0f) {
    return fail(PlanStatus::kStartInObstacle,
                "start cell " + cellText(start) + " is impassable" + clear_text());
  }
  if (penalty_[goal_i] < 0.0f) {
    return fail(PlanStatus::kGoalInObstacle,
                "goal cell " + cellText(goal) + " is impassable" + clear_text());
  }

  int expanded = 0;
  bool found = false;
  bool timed_out = false;
  if (use_band_) {
    search<true>(start_i, goal_i, goal.col, goal.row, &expanded, &found, &timed_out);
  } else {
    search<false>(start_i, goal_i, goal.col, goal.row, &expanded, &found, &timed_out);
  }

  PlanResult r;
  r.nodes_expanded = expanded;
  if (!found) {
    r.status = timed_out ? PlanStatus::kTimedOut : PlanStatus::kUnreachable;
    r.message = timed_out
                    ? "no path from " + cellText(start) + " to " + cellText(goal) +
                          " within max_expansions " + std::to_string(options_.max_expansions)
                    : "goal cell " + cellText(goal) + " is not reachable from start cell " +
                          cellText(start) + " (" + std::to_string(expanded) + " cells searched)";
    return r;
  }
  r.status = PlanStatus::kOk;
  int32_t offset[8];
  for (int k = 0; k < 8; ++k) offset[k] = kDr[k] * width_ + kDc[k];
  for (int32_t i = goal_i;;) {
    r.cells.push_back({i % width_, i / width_});
    const int k = parent_move_[i];
    if (i == start_i || k >= 8) break;
    i -= offset[k];
  }
  std::reverse(r.cells.begin(), r.cells.end());
  // Cost and length in double from the header formula (the search's integers only chose the
  // path).
  const double step[2] = {resolution_m_, kSqrt2 * resolution_m_};
  r.points.reserve(r.cells.size());
  for (size_t k = 0; k < r.cells.size(); ++k) {
    r.points.push_back(cellToWorld(r.cells[k]));
    if (k > 0) {
      const Cell& a = r.cells[k - 1];
      const Cell& b = r.cells[k];
      const double s = step[a.col != b.col && a.row != b.row];
      r.length_m += s;
      const double pa = penalty_[static_cast<size_t>(a.row) * width_ + a.col];
      const double pb = penalty_[static_cast<size_t>(b.row) * width_ + b.col];
      r.cost += s * (1.0 + 0.5 * pa + 0.5 * pb);
    }
  }
  return r;
}

}  // namespace mbot::planning
