#include "mbot_core/slam/pose_graph_live.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace mbot::slam {
namespace {

using geometry::Pose2D;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

}  // namespace

std::string LiveGraphOptions::validate(const std::string& prefix) const {
  std::string e = backend.validate(prefix);
  if (e.empty()) e = grid.validate(prefix + "grid.");
  if (e.empty()) e = mapper.validate(prefix + "mapper.");
  if (!e.empty()) return e;
  if (!std::isfinite(max_map_size_m) || max_map_size_m < 0.0) {
    return prefix + "max_map_size_m must be >= 0";
  }
  if (!std::isfinite(map_grow_margin_m) || map_grow_margin_m < 0.0) {
    return prefix + "map_grow_margin_m must be >= 0";
  }
  if (queue_size < 1) return prefix + "queue_size must be >= 1";
  if (!std::isfinite(output_period_s) || output_period_s < 0.0) {
    return prefix + "output_period_s must be >= 0";
  }
  return "";
}

// ---------------------------------------------------------------------------------------------

LiveGraphSession::LiveGraphSession(const LiveGraphOptions& options,
                                   std::unique_ptr<common::LogOddsGrid> base)
    : options_(options),
      backend_(options.backend),
      mapper_(options.mapper),
      base_(std::move(base)) {
  const std::string e = options.validate();
  if (!e.empty()) throw std::invalid_argument(e);
  if (base_) {
    const common::LogOddsGridOptions& a = base_->options();
    const common::LogOddsGridOptions& b = options.grid;
    if (a.resolution_m != b.resolution_m || a.min_log_odds != b.min_log_odds ||
        a.max_log_odds != b.max_log_odds) {
      throw std::invalid_argument("the base grid's resolution or log odds limits differ");
    }
    map_ = std::make_unique<common::LogOddsGrid>(*base_);
  }
}

BackendStep LiveGraphSession::add(const GraphScan& scan) {
  if (scan.odom_break) odom_suppressed_ = true;
  const Pose2D* odom = scan.has_odom && !odom_suppressed_ ? &scan.odom : nullptr;
  const BackendStep step = backend_.addScan(scan.stamp_s, scan.frontend_pose, scan.rays, odom);
  if (step.keyframe) odom_suppressed_ = false;
  if (step.keyframe || step.optimized) updateMap();
  return step;
}

void LiveGraphSession::finish() {
  backend_.finish();
  updateMap();
}

Pose2D LiveGraphSession::correction() const { return backend_.correct(Pose2D{}); }

GraphView LiveGraphSession::view() const {
  GraphView v;
  v.keyframes = backend_.keyframePoses();
  v.closures = backend_.closures();
  return v;
}

std::unique_ptr<common::LogOddsGrid> LiveGraphSession::freshGrid() const {
  if (base_) return std::make_unique<common::LogOddsGrid>(*base_);
  return std::make_unique<common::LogOddsGrid>(options_.grid);
}

common::GridGrowthOptions LiveGraphSession::growth(const common::LogOddsGrid& g) const {
  const double res = g.resolutionM();
  const int max_cells = static_cast<int>(std::floor(options_.max_map_size_m / res + 1e-6));
  common::GridGrowthOptions out;
  out.max_width_cells = std::max(g.width(), max_cells);
  out.max_height_cells = std::max(g.height(), max_cells);
  out.margin_cells = static_cast<int>(std::ceil(options_.map_grow_margin_m / res));
  return out;
}

void LiveGraphSession::updateMap() {
  const std::vector<Pose2D> poses = backend_.keyframePoses();
  const std::vector<Keyframe>& kf = backend_.keyframes();
  if (poses.empty() || poses.size() != kf.size()) return;
  bool moved = drawn_.size() > poses.size();
  for (size_t i = 0; i < drawn_.size() && !moved; ++i) {
    const Pose2D& a = drawn_[i];
    const Pose2D& b = poses[i];
    moved = a.x != b.x || a.y != b.y || a.theta != b.theta;
  }
  const bool grows = options_.max_map_size_m > 0.0;
  auto include = [&](const common::CellBox& box) {
    if (box.empty()) return;
    if (grows) {
      if (map_->growToInclude(box, growth(*map_)).limited) map_limited_ = true;
    } else if (box.min_col < 0 || box.min_row < 0 || box.max_col >= map_->width() ||
               box.max_row >= map_->height()) {
      map_limited_ = true;  // the fixed grid clips the rays
    }
  };
  if (moved || !map_) {
    if (moved) ++redraws_;
    map_ = freshGrid();
    map_limited_ = false;
    drawn_.clear();
    common::CellBox box;
    for (size_t i = 0; i < poses.size(); ++i)
      box.add(mapper_.rayCells(poses[i], kf[i].rays, *map_));
    include(box);
  }
  for (size_t i = drawn_.size(); i < poses.size(); ++i) {
    include(mapper_.rayCells(poses[i], kf[i].rays, *map_));
    mapper_.integrateRays(poses[i], kf[i].rays, map_.get());
    drawn_.push_back(poses[i]);
  }
}

// ---------------------------------------------------------------------------------------------

AsyncLiveGraph::AsyncLiveGraph(const LiveGraphOptions& options) : options_(options) {
  const std::string e = options.validate();
  if (!e.empty()) throw std::invalid_argument(e);
  worker_ = std::thread([this] { run(); });
}

AsyncLiveGraph::~AsyncLiveGraph() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  done_.notify_all();
  if (worker_.joinable()) worker_.join();
}

bool AsyncLiveGraph::push(GraphScan scan) {
  bool room = true;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (queue_.size() >= static_cast<size_t>(options_.queue_size)) {
      queue_.pop_front();
      ++dropped_;
      room = false;
    }
    queue_.emplace_back(std::move(scan),
                        std::chrono::duration<double>(Clock::now().time_since_epoch()).count());
  }
  wake_.notify_one();
  return room;
}

Pose2D AsyncLiveGraph::correction() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return correction_;
}

std::shared_ptr<const AsyncLiveGraph::Output> AsyncLiveGraph::takeOutput() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (latest_taken_) return nullptr;
  latest_taken_ = true;
  return latest_;
}

std::shared_ptr<const AsyncLiveGraph::Output> AsyncLiveGraph::latestOutput() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return latest_;
}

void AsyncLiveGraph::restart(std::unique_ptr<common::LogOddsGrid> base) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++generation_;
    queue_.clear();
    restart_pending_ = true;
    restart_base_ = std::move(base);
    correction_ = Pose2D{};
    latest_.reset();
    latest_taken_ = true;
    sequence_ = 0;
  }
  wake_.notify_all();
}

std::shared_ptr<const AsyncLiveGraph::Output> AsyncLiveGraph::drain() {
  std::unique_lock<std::mutex> lock(mutex_);
  const uint64_t ticket = ++drain_requested_;
  wake_.notify_all();
  done_.wait(lock, [&] { return drain_served_ >= ticket || stop_; });
  return latest_;
}

uint64_t AsyncLiveGraph::generation() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return generation_;
}

uint64_t AsyncLiveGraph::dropped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return dropped_;
}

AsyncLiveGraph::Timing AsyncLiveGraph::timing() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return timing_;
}

size_t AsyncLiveGraph::queued() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return queue_.size();
}

std::shared_ptr<AsyncLiveGraph::Output> AsyncLiveGraph::makeOutput(const LiveGraphSession& s,
                                                                   uint64_t generation,
                                                                   bool optimized) {
  auto out = std::make_shared<Output>();
  out->generation = generation;
  out->correction = s.correction();
  if (s.map()) {
    out->grid = std::make_shared<const common::LogOddsGrid>(*s.map());
    out->map = out->grid->toOccupancyMap();
  }
  out->map_limit_reached = s.mapLimitReached();
  out->view = s.view();
  out->stats = s.backend().stats();
  out->optimized = optimized;
  return out;
}

void AsyncLiveGraph::run() {
  std::unique_ptr<LiveGraphSession> session;
  uint64_t gen = 0;
  Clock::time_point last_output = Clock::now();
  bool dirty = false;            // the map or graph changed since the last Output
  bool optimized_since = false;  // ... by an optimisation
  bool have_output = false;

  std::unique_lock<std::mutex> lock(mutex_);
  session = std::make_unique<LiveGraphSession>(options_, nullptr);
  // Lock held on entry and exit; the Output is made outside it.
  auto emit = [&]() {
    busy_ = true;
    lock.unlock();
    std::shared_ptr<Output> out = makeOutput(*session, gen, optimized_since);
    lock.lock();
    busy_ = false;
    last_output = Clock::now();
    dirty = false;
    optimized_since = false;
    have_output = true;
    if (gen != generation_) return;
    out->sequence = ++sequence_;
    correction_ = out->correction;
    latest_ = std::move(out);
    latest_taken_ = false;
  };
  const auto period = std::chrono::duration<double>(options_.output_period_s);
  while (true) {
    const bool due_wait = dirty;
    auto ready = [&] {
      return stop_ || restart_pending_ || !queue_.empty() || drain_requested_ != drain_served_ ||
             (dirty && secondsSince(last_output) >= options_.output_period_s);
    };
    if (due_wait) {
      wake_.wait_for(lock, period, ready);
    } else {
      wake_.wait(lock, ready);
    }
    if (stop_) break;
    if (restart_pending_) {
      restart_pending_ = false;
      gen = generation_;
      std::unique_ptr<common::LogOddsGrid> base = std::move(restart_base_);
      busy_ = true;
      lock.unlock();
      session.reset();
      session = std::make_unique<LiveGraphSession>(options_, std::move(base));
      lock.lock();
      busy_ = false;
      optimized_since = false;
      have_output = false;
      dirty = false;
      if (session->map() && gen == generation_) emit();  // the base alone, at once
      continue;
    }
    if (!queue_.empty()) {
      std::pair<GraphScan, double> item = std::move(queue_.front());
      queue_.pop_front();
      const double now_epoch =
          std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
      timing_.max_wait_s = std::max(timing_.max_wait_s, now_epoch - item.second);
      busy_ = true;
      lock.unlock();
      const Clock::time_point t0 = Clock::now();
      const BackendStep step = session->add(item.first);
      const double dt = secondsSince(t0);
      lock.lock();
      busy_ = false;
      if (gen != generation_) continue;  // restarted meanwhile
      ++timing_.scans;
      timing_.add_wall_s += dt;
      timing_.max_add_wall_s = std::max(timing_.max_add_wall_s, dt);
      if (step.optimized) {
        ++timing_.optimized_scans;
        timing_.optimized_add_wall_s += dt;
        optimized_since = true;
      }
      correction_ = session->correction();
      if (step.keyframe || step.optimized) dirty = true;
      if (dirty && (optimized_since || !have_output ||
                    secondsSince(last_output) >= options_.output_period_s)) {
        emit();
      }
      continue;
    }
    if (drain_requested_ != drain_served_) {
      const uint64_t serving = drain_requested_;
      const int optimizations = session->backend().stats().optimizations;
      busy_ = true;
      lock.unlock();
      session->finish();
      lock.lock();
      busy_ = false;
      if (gen == generation_) {
        if (session->backend().stats().optimizations != optimizations) optimized_since = true;
        correction_ = session->correction();
        if (session->map()) emit();
      }
      drain_served_ = std::max(drain_served_, serving);
      done_.notify_all();
      continue;
    }
    if (dirty && secondsSince(last_output) >= options_.output_period_s) emit();
  }
}

}  // namespace mbot::slam
