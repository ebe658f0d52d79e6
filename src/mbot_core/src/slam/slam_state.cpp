#include "mbot_core/slam/slam_state.h"

#include <cmath>
#include <cstring>
#include <type_traits>

#include "mbot_core/common/map_io.h"

namespace mbot::slam {
namespace {

constexpr char kMagic[8] = {'M', 'B', 'O', 'T', 'S', 'L', 'A', 'M'};
constexpr uint32_t kVersion = 1;
constexpr uint32_t kMaxText = 4096;

uint64_t fnv1a(const char* data, size_t n) {
  uint64_t h = 14695981039346656037ull;
  for (size_t i = 0; i < n; ++i) {
    h ^= static_cast<uint8_t>(data[i]);
    h *= 1099511628211ull;
  }
  return h;
}

class Writer {
 public:
  template <typename T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable<T>::value, "plain values only");
    const char* p = reinterpret_cast<const char*>(&v);
    out.append(p, sizeof(T));
  }
  void text(const std::string& s) {
    put(static_cast<uint32_t>(s.size()));
    out += s;
  }
  void pose(const geometry::Pose2D& p) {
    put(p.x);
    put(p.y);
    put(p.theta);
  }
  std::string out;
};

class Reader {
 public:
  explicit Reader(const std::string& in) : in_(in) {}
  template <typename T>
  bool get(T* v) {
    if (in_.size() - pos_ < sizeof(T)) return false;
    std::memcpy(v, in_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  bool text(std::string* s) {
    uint32_t n = 0;
    if (!get(&n) || n > kMaxText || in_.size() - pos_ < n) return false;
    s->assign(in_, pos_, n);
    pos_ += n;
    return true;
  }
  bool pose(geometry::Pose2D* p) { return get(&p->x) && get(&p->y) && get(&p->theta); }
  bool bytes(size_t n, void* dst) {
    if (in_.size() - pos_ < n) return false;
    std::memcpy(dst, in_.data() + pos_, n);
    pos_ += n;
    return true;
  }
  size_t remaining() const { return in_.size() - pos_; }

 private:
  const std::string& in_;
  size_t pos_ = 0;
};

bool finitePose(const geometry::Pose2D& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta);
}

bool fail(std::string* error, const std::string& why) {
  if (error) *error = why;
  return false;
}

}  // namespace

std::string encodeSlamSnapshot(const SlamSnapshot& s) {
  Writer w;
  w.out.append(kMagic, sizeof(kMagic));
  w.put(kVersion);
  w.text(s.mode);
  w.text(s.run_id);
  w.put(s.stamp_s);
  w.pose(s.pose);
  w.pose(s.map_to_odom);
  w.put(static_cast<uint8_t>(s.has_grid ? 1 : 0));
  if (s.has_grid) {
    const common::LogOddsGridOptions& g = s.grid;
    w.put(static_cast<int32_t>(g.width_cells));
    w.put(static_cast<int32_t>(g.height_cells));
    w.put(g.resolution_m);
    w.put(g.origin_x_m);
    w.put(g.origin_y_m);
    w.put(g.min_log_odds);
    w.put(g.max_log_odds);
    w.put(g.occupied_threshold);
    w.put(static_cast<uint64_t>(s.log_odds.size()));
    w.out.append(reinterpret_cast<const char*>(s.log_odds.data()),
                 s.log_odds.size() * sizeof(float));
    w.put(static_cast<uint64_t>(s.observed.size()));
    w.out.append(reinterpret_cast<const char*>(s.observed.data()), s.observed.size());
  }
  w.put(fnv1a(w.out.data(), w.out.size()));
  return w.out;
}

bool decodeSlamSnapshot(const std::string& bytes, SlamSnapshot* out, std::string* error) {
  if (bytes.size() < sizeof(kMagic) + sizeof(uint32_t) + sizeof(uint64_t) ||
      std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) {
    return fail(error, "not an mbot_slam state file (bad magic)");
  }
  const size_t body = bytes.size() - sizeof(uint64_t);
  uint64_t sum = 0;
  std::memcpy(&sum, bytes.data() + body, sizeof(sum));
  if (sum != fnv1a(bytes.data(), body))
    return fail(error, "checksum mismatch (corrupt or truncated)");
  const std::string payload = bytes.substr(sizeof(kMagic), body - sizeof(kMagic));
  Reader r(payload);
  uint32_t version = 0;
  SlamSnapshot s;
  uint8_t has_grid = 0;
  if (!r.get(&version) || version != kVersion) {
    return fail(error, "unsupported state version " + std::to_string(version));
  }
  if (!r.text(&s.mode) || !r.text(&s.run_id) || !r.get(&s.stamp_s) || !r.pose(&s.pose) ||
      !r.pose(&s.map_to_odom) || !r.get(&has_grid) || has_grid > 1) {
    return fail(error, "truncated header");
  }
  if (!std::isfinite(s.stamp_s) || !finitePose(s.pose) || !finitePose(s.map_to_odom)) {
    return fail(error, "non-finite stamp or pose");
  }
  s.has_grid = has_grid == 1;
  if (s.has_grid) {
    int32_t w = 0, h = 0;
    common::LogOddsGridOptions& g = s.grid;
    if (!r.get(&w) || !r.get(&h) || !r.get(&g.resolution_m) || !r.get(&g.origin_x_m) ||
        !r.get(&g.origin_y_m) || !r.get(&g.min_log_odds) || !r.get(&g.max_log_odds) ||
        !r.get(&g.occupied_threshold)) {
      return fail(error, "truncated grid geometry");
    }
    g.width_cells = w;
    g.height_cells = h;
    const std::string bad = g.validate("grid.");
    if (!bad.empty()) return fail(error, bad);
    const uint64_t cells = static_cast<uint64_t>(w) * static_cast<uint64_t>(h);
    uint64_t n = 0;
    if (!r.get(&n) || n != cells || r.remaining() < n * sizeof(float)) {
      return fail(error, "log odds do not match the grid's " + std::to_string(cells) + " cells");
    }
    s.log_odds.resize(n);
    r.bytes(n * sizeof(float), s.log_odds.data());
    if (!r.get(&n) || n != cells || r.remaining() < n) {
      return fail(error,
                  "observed flags do not match the grid's " + std::to_string(cells) + " cells");
    }
    s.observed.resize(n);
    r.bytes(n, s.observed.data());
    // Cell values are checked by LogOddsGrid::assign when the state is restored.
  }
  if (r.remaining() != 0) return fail(error, "trailing bytes");
  *out = std::move(s);
  return true;
}

bool saveSlamSnapshot(const std::string& path, const SlamSnapshot& snapshot, std::string* error) {
  return common::writeFileAtomically(path, encodeSlamSnapshot(snapshot), error);
}

bool loadSlamSnapshot(const std::string& path, SlamSnapshot* out, std::string* error) {
  std::string bytes;
  if (!common::readFile(path, &bytes, error)) return false;
  if (!decodeSlamSnapshot(bytes, out, error)) {
    if (error) *error = path + ": " + *error;
    return false;
  }
  return true;
}

}  // namespace mbot::slam
