// The pose-graph back end (pose_graph_backend.h) for a live SLAM node: the map kept up to date
// from the optimised keyframes, and a worker thread so that matching and optimisation never
// stall the caller. ROS-free; needs Ceres (library mbot_core_graph).
//
//  - LiveGraphSession (one thread): a PoseGraphBackend plus the map drawn from its keyframes
//    on top of an optional base grid (what an earlier graph folded into, or a map a restarted
//    node resumed). A keyframe is drawn as soon as it exists; when the keyframes already drawn
//    moved (an optimisation), the map is redrawn from the base. The map grows like the front
//    end's (max_map_size_m; 0 = the grid keeps its size).
//  - AsyncLiveGraph: a session on a worker thread behind a bounded queue. push() only copies
//    the scan into the queue (the oldest is dropped when it is full); the worker publishes,
//    after each scan, the correction (map_graph <- map_frontend of the newest keyframe) and, at
//    most every output_period_s and at once after an optimisation, an Output: a copy of the map,
//    the graph (keyframe poses, loop closures) and the statistics. restart() starts a new graph
//    without waiting for the worker; drain() waits for the queue to empty, runs the pending
//    optimisation and returns the final Output (to fold it into a new base).
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "mbot_core/common/laser_rays.h"
#include "mbot_core/common/log_odds_grid.h"
#include "mbot_core/common/occupancy_map.h"
#include "mbot_core/geometry/pose2d.h"
#include "mbot_core/slam/mapper.h"
#include "mbot_core/slam/pose_graph_backend.h"

namespace mbot::slam {

struct LiveGraphOptions {
  PoseGraphBackendOptions backend;
  // The map's geometry without a base grid (the front end's initial grid), its growth and the
  // mapper drawing the keyframes (the front end's).
  common::LogOddsGridOptions grid;
  double max_map_size_m = 0.0;  // 0: fixed size, else >= the grid's size
  double map_grow_margin_m = 2.0;
  slam::MapperOptions mapper;
  int queue_size = 200;          // AsyncLiveGraph: scans waiting for the worker, >= 1
  double output_period_s = 1.0;  // AsyncLiveGraph: a new Output at most this often, >= 0

  // Empty when valid, else a message naming the first bad field (prefix + field name).
  std::string validate(const std::string& prefix = "") const;
};

// One front-end result for the graph.
struct GraphScan {
  double stamp_s = 0.0;
  geometry::Pose2D frontend_pose;
  common::LaserRays rays;
  bool has_odom = false;
  geometry::Pose2D odom;
  // The odometry was discontinuous before this scan (rebased): its motion since the previous
  // keyframe means nothing, so no odometry goes to the graph until the next keyframe.
  bool odom_break = false;
};

// What the graph looks like (for display): keyframe poses in the map frame, the loop-closure
// edges (keyframe indices); consecutive keyframes are joined by front-end edges.
struct GraphView {
  std::vector<geometry::Pose2D> keyframes;
  std::vector<std::pair<int, int>> closures;
};

class LiveGraphSession {
 public:
  // `options` must be valid (throws std::invalid_argument otherwise). `base` (may be null):
  // the map the keyframes are drawn on; its resolution and log odds limits must be the grid's.
  LiveGraphSession(const LiveGraphOptions& options, std::unique_ptr<common::LogOddsGrid> base);

  BackendStep add(const GraphScan& scan);
  void finish();  // the pending optimisation (PoseGraphBackend::finish) and the map after it

  // map_graph <- map_frontend (identity before the first keyframe).
  geometry::Pose2D correction() const;
  // The base with the keyframes drawn at their current poses; null while there is neither.
  const common::LogOddsGrid* map() const { return map_.get(); }
  bool mapLimitReached() const { return map_limited_; }
  GraphView view() const;
  const PoseGraphBackend& backend() const { return backend_; }
  int redraws() const { return redraws_; }  // full redraws (after optimisations)

 private:
  void updateMap();
  std::unique_ptr<common::LogOddsGrid> freshGrid() const;
  common::GridGrowthOptions growth(const common::LogOddsGrid& g) const;

  LiveGraphOptions options_;
  PoseGraphBackend backend_;
  slam::Mapper mapper_;
  std::unique_ptr<common::LogOddsGrid> base_;
  std::unique_ptr<common::LogOddsGrid> map_;
  std::vector<geometry::Pose2D> drawn_;  // the pose each drawn keyframe was drawn at
  bool map_limited_ = false;
  bool odom_suppressed_ = false;
  int redraws_ = 0;
};

class AsyncLiveGraph {
 public:
  struct Output {
    uint64_t generation = 0;  // restart() count when it was made
    uint64_t sequence = 0;    // per generation, from 1
    geometry::Pose2D correction;
    std::shared_ptr<const common::LogOddsGrid> grid;  // null before the first keyframe
    common::OccupancyMap map;                         // grid->toOccupancyMap()
    bool map_limit_reached = false;
    GraphView view;
    BackendStats stats;
    bool optimized = false;  // an optimisation since the previous Output
  };
  struct Timing {
    uint64_t scans = 0;
    double add_wall_s = 0.0;      // total in LiveGraphSession::add (matching, optimising, map)
    double max_add_wall_s = 0.0;  // the slowest add
    uint64_t optimized_scans = 0;
    double optimized_add_wall_s = 0.0;  // total of the adds that optimised
    double max_wait_s = 0.0;            // longest a scan waited in the queue (wall)
  };

  // `options` must be valid (throws std::invalid_argument otherwise). Starts the worker.
  explicit AsyncLiveGraph(const LiveGraphOptions& options);
  ~AsyncLiveGraph();  // stops the worker after the scan it is on (the queue is dropped)
  AsyncLiveGraph(const AsyncLiveGraph&) = delete;
  AsyncLiveGraph& operator=(const AsyncLiveGraph&) = delete;

  // Queues a copy; false when the queue was full and its oldest scan was dropped. Never waits
  // for the worker.
  bool push(GraphScan scan);
  // The correction after the newest processed scan of this generation (identity before).
  geometry::Pose2D correction() const;
  // The newest Output of this generation not yet taken (null when none).
  std::shared_ptr<const Output> takeOutput();
  // The newest Output of this generation, taken or not (null when none).
  std::shared_ptr<const Output> latestOutput() const;
  // Forgets the graph and the queue and starts a new graph on `base` (may be null) without
  // waiting: the worker finishes the scan it is on and drops its result.
  void restart(std::unique_ptr<common::LogOddsGrid> base);
  // Blocks until every queued scan is processed and the pending optimisation has run; returns
  // the resulting Output (null when the graph has no keyframe).
  std::shared_ptr<const Output> drain();
  uint64_t generation() const;
  uint64_t dropped() const;
  Timing timing() const;
  size_t queued() const;

 private:
  void run();
  std::shared_ptr<Output> makeOutput(const LiveGraphSession& s, uint64_t generation,
                                     bool optimized);

  const LiveGraphOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;  // the worker: a scan, a restart, a drain, or stop
  std::condition_variable done_;  // drain(): the worker caught up
  std::deque<std::pair<GraphScan, double>> queue_;  // with the wall time it was pushed
  bool stop_ = false;
  uint64_t generation_ = 0;
  bool restart_pending_ = false;
  std::unique_ptr<common::LogOddsGrid> restart_base_;
  uint64_t drain_requested_ = 0;  // drains asked / served
  uint64_t drain_served_ = 0;
  bool busy_ = false;  // the worker is processing outside the lock
  geometry::Pose2D correction_;
  std::shared_ptr<const Output> latest_;
  bool latest_taken_ = true;
  uint64_t sequence_ = 0;
  uint64_t dropped_ = 0;
  Timing timing_;
  std::thread worker_;
};

}  // namespace mbot::slam
