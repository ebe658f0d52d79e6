// mbot_slam: the ROS node around SlamPipeline (see slam_node_main.cpp for the interface).
//
// backend: graph (slam and mapping modes). The particle filter stays the front end, on its own
// map; every scan it maps goes, with its pose, rays and odometry, into a bounded queue
// (graph/queue_size) served by mbot_core's AsyncLiveGraph worker thread, so matching and Ceres
// never stall the scan callback. The worker keeps the correction C = map_graph <- map_frontend
// of the newest keyframe, and hands out (at most every map_publish_period_s, at once after an
// optimisation) the map drawn from the optimised keyframes and the graph. Published:
//  - /map, /map_metadata, static_map, save_map: the back end's map (the front end's until its
//    first keyframe);
//  - /slam/pose, /slam/particles, /slam/trajectory and map -> odom: C (+) the front end's;
//  - /slam/graph (latched MarkerArray, with each new map): keyframes, consecutive edges, loop
//    closures (namespaces keyframes, edges, loop_closures).
// Jumps of the front end's pose: /initialpose and ~global_localization first fold (foldGraph:
// wait for the worker, run its pending optimisation, make the back end's map the front end's
// map at the corrected map -> odom, restart the graph on it as its base), so the pose given in
// the published map is a pose in the front end's map; then the pose is set. ~reset and the
// clock jumping back forget the graph with the map. An odometry rebase keeps the graph (the
// front end's pose does not jump) but gives it no odometry until its next keyframe. The restart
// state holds the back end's map and the corrected pose; a resumed node starts a graph on it.
#include "mbot_slam/slam_node.h"

#include <dynamic_reconfigure/Config.h>
#include <geometry_msgs/PoseArray.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <nav_msgs/MapMetaData.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/exceptions.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>

#include "mbot_core/common/map_io.h"
#include "mbot_core/geometry/angles.h"
#include "mbot_core/geometry/pose2d.h"
#include "mbot_core/geometry/pose_input.h"
#include "mbot_ros_common/param_reader.h"
#include "mbot_slam/map_conversion.h"

namespace mbot_slam {
namespace {

using mbot::geometry::Pose2D;

constexpr double kLogThrottleS = 5.0;
constexpr size_t kMaxTrajectoryPoses = 20000;
constexpr double kMaxTfFutureS = 1.0;           // tf further ahead of the clock is dropped
constexpr double kInitialPoseMapMarginM = 0.5;  // /initialpose further off the map is refused

geometry_msgs::Quaternion yawQuaternion(double yaw) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(yaw / 2.0);
  q.w = std::cos(yaw / 2.0);
  return q;
}

geometry_msgs::Pose toPoseMsg(const Pose2D& p) {
  geometry_msgs::Pose m;
  m.position.x = p.x;
  m.position.y = p.y;
  m.orientation = yawQuaternion(p.theta);
  return m;
}

double yawOf(const geometry_msgs::Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

// ROS parameters -> options through the shared table, with ParamReader's checks (types, ranges,
// unknown keys).
class RosParamVisitor {
 public:
  explicit RosParamVisitor(mbot_ros_common::ParamReader* p) : p_(p) {}
  template <typename T>
  void real(const std::string& key, T* value, double lo, double hi, bool) {
    double v = *value;
    p_->readInRange(key, &v, lo, hi);
    *value = static_cast<T>(v);
  }
  void integer(const std::string& key, int* value, double lo, double hi, bool) {
    p_->readInRange(key, value, lo, hi);
  }
  void flag(const std::string& key, bool* value, bool) { p_->read(key, value); }
  void text(const std::string& key, std::string* value, bool) { p_->read(key, value); }

 private:
  mbot_ros_common::ParamReader* p_;
};

}  // namespace

bool loadNodeOptions(const ros::NodeHandle& pnh, SlamNodeOptions* o, std::string* error) {
  mbot_ros_common::ParamReader p(pnh);
  RosParamVisitor visitor(&p);
  visitParams(o, visitor);
  if (!p.finish()) {
    *error = p.error();
    return false;
  }
  *error = o->finalize();
  return error->empty();
}

SlamNode::SlamNode(ros::NodeHandle nh, ros::NodeHandle pnh, const SlamNodeOptions& options)
    : options_(options),
      nh_(nh),
      pnh_(pnh),
      tf_buffer_(ros::Duration(30.0)),
      odom_watch_(options.odom_jump),
      tf_listener_(tf_buffer_, kMaxTfFutureS, "mbot_slam"),
      pipeline_(options, &tf_buffer_) {
  tf_listener_.setObserver([this](const geometry_msgs::TransformStamped& t) { onOdomSample(t); });
  if (options_.backend != "graph") return;
  if (options_.slam.mode == mbot::slam::SlamMode::kLocalization) {
    ROS_WARN(
        "mbot_slam: parameter 'backend' = graph is ignored in localization mode (the map is "
        "fixed): the particle filter alone");
    return;
  }
  mbot::slam::LiveGraphOptions g;
  g.backend = options_.graph;
  g.grid = options_.slam.grid;
  g.max_map_size_m = options_.slam.max_map_size_m;
  g.map_grow_margin_m = options_.slam.map_grow_margin_m;
  g.mapper = options_.slam.mapper;
  g.queue_size = options_.graph_queue_size;
  g.output_period_s = options_.map_publish_period_s;
  graph_ = std::make_unique<mbot::slam::AsyncLiveGraph>(g);  // options validated in finalize()
}

Pose2D SlamNode::correction() const {
  if (!graph_) return Pose2D{};
  const Pose2D c = graph_->correction();
  // Never a non-finite map -> odom: the last finite correction stays (Ceres gives finite poses;
  // this is the guard, not a path).
  if (std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.theta)) last_correction_ = c;
  return last_correction_;
}

bool SlamNode::start(std::string* error) {
  if (options_.slam.mode == mbot::slam::SlamMode::kLocalization) {
    mbot::common::OccupancyMap map;
    std::string why;
    if (!mbot::common::loadMap(options_.map_file, &map, &why) ||
        !pipeline_.slam().setKnownMap(map, &why)) {
      *error = "map_file '" + options_.map_file + "': " + why;
      return false;
    }
    ROS_INFO("mbot_slam: localization on %s (%d x %d cells at %.3f m)", options_.map_file.c_str(),
             map.width, map.height, map.resolution_m);
  }
  map_pub_ = nh_.advertise<nav_msgs::OccupancyGrid>("map", 1, true);
  metadata_pub_ = nh_.advertise<nav_msgs::MapMetaData>("map_metadata", 1, true);
  // map_server's name, in the node's namespace as map_server has it.
  static_map_srv_ = nh_.advertiseService("static_map", &SlamNode::onStaticMap, this);
  pose_pub_ = nh_.advertise<geometry_msgs::PoseWithCovarianceStamped>("slam/pose", 10);
  particles_pub_ = nh_.advertise<geometry_msgs::PoseArray>("slam/particles", 2);
  path_pub_ = nh_.advertise<nav_msgs::Path>("slam/trajectory", 1, true);
  if (graph_) graph_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("slam/graph", 1, true);
  scan_sub_ = nh_.subscribe("scan", 20, &SlamNode::onScan, this);
  initial_pose_sub_ = nh_.subscribe("initialpose", 2, &SlamNode::onInitialPose, this);
  save_srv_ = pnh_.advertiseService("save_map", &SlamNode::onSaveMap, this);
  reset_srv_ = pnh_.advertiseService("reset", &SlamNode::onReset, this);
  global_srv_ = pnh_.advertiseService("global_localization", &SlamNode::onGlobal, this);
  reconfigure_ = std::make_unique<dynamic_reconfigure::Server<SlamConfig>>(pnh_);
  reconfigure_->setCallback(
      [this](SlamConfig& config, uint32_t level) { onReconfigure(config, level); });
  setUpState();
  timer_ = nh_.createTimer(ros::Duration(0.02), &SlamNode::onTimer, this);
  if (graph_) {
    // The back end's results also when the ROS clock stands (a bag paused or at its end).
    graph_timer_ = nh_.createWallTimer(ros::WallDuration(0.05),
                                       [this](const ros::WallTimerEvent&) { publishMap(false); });
  }
  publishMap(true);
  ROS_INFO("mbot_slam: mode %s, sensor model %s, %d particles, frames %s -> %s -> %s, back end %s",
           options_.mode.c_str(), options_.activeSensorModel().c_str(),
           options_.slam.filter.num_particles, options_.map_frame.c_str(),
           options_.odom_frame.c_str(), options_.base_frame.c_str(), graph_ ? "graph" : "none");
  return true;
}

void SlamNode::onScan(const sensor_msgs::LaserScan::ConstPtr& scan) {
  const ros::Time now = ros::Time::now();
  checkClock(now);
  maybeResume(now);
  // Before the first /clock message (simulated time) there is no clock to check against.
  const mbot::slam::ScanAdmission a =
      pipeline_.addScan(*scan, now.isZero() ? std::nan("") : now.toSec());
  if (!a.accepted()) {
    ++scans_refused_;
    ROS_WARN_THROTTLE(kLogThrottleS,
                      "mbot_slam: scan (frame '%s') dropped: %s (%lu dropped so far)",
                      scan->header.frame_id.c_str(), a.reason.c_str(),
                      static_cast<unsigned long>(scans_refused_));
  }
  if (pipeline_.droppedFromQueue() != queue_drops_logged_) {
    queue_drops_logged_ = pipeline_.droppedFromQueue();
    ROS_WARN_THROTTLE(kLogThrottleS,
                      "mbot_slam: scan queue full (scan_queue_size %d, odometry tf behind): oldest "
                      "scan dropped (%lu so far)",
                      options_.scan_queue_size, static_cast<unsigned long>(queue_drops_logged_));
  }
  processPending();
}

void SlamNode::onTimer(const ros::TimerEvent&) {
  const ros::Time now = ros::Time::now();
  checkClock(now);
  maybeResume(now);
  processPending();
  publishTransform(now);
  publishMap(false);
  maybeSaveState();
}

void SlamNode::checkClock(const ros::Time& now) {
  if (now.isZero() || !clock_watch_.jumpedBack(now.toSec())) return;
  // The ROS clock itself went back (a looped bag on simulated time, a restarted simulator): the
  // odometry and the world started again. One scan with an old stamp is not such evidence.
  ROS_WARN("mbot_slam: the ROS clock jumped back to %.3f s: clearing tf and restarting SLAM",
           now.toSec());
  tf_buffer_.clear();
  pipeline_.clearQueue();
  {
    std::lock_guard<std::mutex> lock(odom_mutex_);
    odom_watch_.reset();
    pending_odom_break_ = OdomBreak{};
    odom_seen_until_s_ = -1.0;
  }
  pipeline_.slam().reset();
  restartGraph(nullptr);
  trajectory_.poses.clear();
  have_transform_ = false;
  last_stamp_ = ros::Time();
  last_sent_stamp_ = ros::Time();
  publishMap(true);
}

void SlamNode::setUpState() {
  if (options_.state_save_period_s <= 0.0) return;
  std::string dir = options_.state_dir;
  if (dir.empty()) {
    const char* ros_home = std::getenv("ROS_HOME");
    const char* home = std::getenv("HOME");
    dir =
        ros_home && *ros_home ? std::string(ros_home) : std::string(home ? home : "/tmp") + "/.ros";
    dir += "/mbot_slam";
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    ROS_WARN(
        "mbot_slam: state_dir '%s' cannot be created (%s): the state is not saved, a "
        "restarted node starts afresh",
        dir.c_str(), ec.message().c_str());
    return;
  }
  if (!nh_.getParam("/run_id", run_id_) || run_id_.empty()) run_id_ = "no_run_id";
  for (char& c : run_id_) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  }
  state_path_ = dir + "/" + run_id_ + ".state";
  // Other roscore runs' states older than a day are of no use to anyone.
  const auto day_ago = std::filesystem::file_time_type::clock::now() - std::chrono::hours(24);
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (entry.path().extension() == ".state" && entry.path().string() != state_path_ &&
        entry.last_write_time(ec) < day_ago) {
      std::filesystem::remove(entry.path(), ec);
    }
  }
  state_writer_ = std::make_unique<StateWriter>([](const std::string& why) {
    ROS_WARN_THROTTLE(60.0, "mbot_slam: saving the state failed: %s", why.c_str());
  });
}

void SlamNode::maybeResume(const ros::Time& now) {
  if (resume_checked_ || now.isZero()) return;
  resume_checked_ = true;
  if (state_path_.empty()) return;
  std::error_code ec;
  if (!std::filesystem::exists(state_path_, ec)) return;  // the first start in this run
  mbot::slam::SlamSnapshot snapshot;
  std::string why;
  if (!mbot::slam::loadSlamSnapshot(state_path_, &snapshot, &why)) {
    ROS_WARN("mbot_slam: not resuming: %s", why.c_str());
    return;
  }
  const double age = now.toSec() - snapshot.stamp_s;
  if (age < -1.0 || age > options_.resume_max_age_s) {
    ROS_INFO("mbot_slam: not resuming from %s: it is %.1f s old (resume_max_age_s %.1f)",
             state_path_.c_str(), age, options_.resume_max_age_s);
    return;
  }
  if (!pipeline_.slam().restore(snapshot, options_.resume_std_xy_m, options_.resume_std_theta_rad,
                                &why, options_.relocalize_scans)) {
    ROS_WARN("mbot_slam: not resuming from %s: %s", state_path_.c_str(), why.c_str());
    return;
  }
  ROS_WARN(
      "mbot_slam: resumed from %s (%.1f s old): map %s, robot at x %.3f y %.3f yaw %.3f "
      "when it was saved",
      state_path_.c_str(), age, snapshot.has_grid ? "restored" : "from map_file", snapshot.pose.x,
      snapshot.pose.y, snapshot.pose.theta);
  // The saved map is the back end's (maybeSaveState): the new graph draws on it.
  restartGraph(pipeline_.slam().grid());
  publishMap(true);
}

void SlamNode::maybeSaveState() {
  if (!state_writer_ || !have_transform_) return;
  const ros::WallTime now = ros::WallTime::now();
  if (!last_state_save_.isZero() &&
      (now - last_state_save_).toSec() < options_.state_save_period_s) {
    return;
  }
  last_state_save_ = now;
  mbot::slam::SlamSnapshot snapshot = pipeline_.slam().snapshot();
  if (graph_ && graph_output_ && graph_output_->grid && snapshot.has_grid) {
    // The back end's map (what /map shows) and the corrected pose: a respawned node resumes
    // in the published map, and a new graph starts on it (maybeResume).
    const mbot::common::LogOddsGrid& g = *graph_output_->grid;
    const Pose2D c = correction();
    snapshot.grid = g.options();
    snapshot.log_odds = g.logOdds();
    snapshot.observed = g.observedMask();
    snapshot.pose = mbot::geometry::compose(c, snapshot.pose);
    snapshot.map_to_odom = mbot::geometry::compose(c, snapshot.map_to_odom);
  }
  snapshot.run_id = run_id_;
  snapshot.stamp_s = last_stamp_.toSec();
  state_writer_->submit(state_path_, std::move(snapshot));
}

void SlamNode::onOdomSample(const geometry_msgs::TransformStamped& t) {
  // A name in tf may carry a leading '/' (tf1 style; tf2 ignores it); ours cannot (finalize()).
  // No copy: this runs for every transform on /tf.
  const auto is = [](const std::string& name, const std::string& frame) {
    return name == frame || (name.size() == frame.size() + 1 && name[0] == '/' &&
                             name.compare(1, std::string::npos, frame) == 0);
  };
  if (!is(t.header.frame_id, options_.odom_frame) || !is(t.child_frame_id, options_.base_frame)) {
    return;
  }
  const Pose2D pose{t.transform.translation.x, t.transform.translation.y,
                    yawOf(t.transform.rotation)};
  std::lock_guard<std::mutex> lock(odom_mutex_);
  odom_seen_until_s_ = std::max(odom_seen_until_s_, t.header.stamp.toSec());
  std::string why;
  if (!odom_watch_.discontinuity(t.header.stamp.toSec(), pose, &why)) return;
  OdomBreak& b = pending_odom_break_;
  b.up_to_s = b.pending ? std::max(b.up_to_s, t.header.stamp.toSec()) : t.header.stamp.toSec();
  b.gap_s = b.pending ? std::max(b.gap_s, odom_watch_.lastGapS()) : odom_watch_.lastGapS();
  b.why = why;
  b.pending = true;
}

void SlamNode::watchOdometry() {
  // onOdomSample sees each sample before it enters the buffer. The pipeline processes only
  // scans up to the newest sample watched when the break (if any) was taken here: a scan
  // interpolated from a sample after a break cannot be processed before the break is handed on.
  OdomBreak b;
  double seen_until_s = 0.0;
  {
    std::lock_guard<std::mutex> lock(odom_mutex_);
    b = pending_odom_break_;
    pending_odom_break_ = OdomBreak{};
    seen_until_s = odom_seen_until_s_;
  }
  // No dynamic sample yet (none since a clock reset, or a static odom -> base_link): no gate.
  pipeline_.setOdometryVettedUntil(seen_until_s < 0.0 ? std::numeric_limits<double>::infinity()
                                                      : seen_until_s);
  if (!b.pending) return;
  ROS_WARN(
      "mbot_slam: %s -> %s discontinuous: %s; scans up to %.3f s dropped, the next one "
      "rebases the odometry (map -> odom absorbs it)",
      options_.odom_frame.c_str(), options_.base_frame.c_str(), b.why.c_str(), b.up_to_s);
  pipeline_.markOdometryDiscontinuity(b.up_to_s, b.gap_s, b.why);
}

void SlamNode::processPending() {
  watchOdometry();
  pipeline_.process(ros::Time::now().toSec(), false,
                    [this](const ScanOutcome& o) { onOutcome(o); });
}

void SlamNode::onOutcome(const ScanOutcome& o) {
  if (o.odometry_jump) {
    ROS_WARN_THROTTLE(kLogThrottleS,
                      "mbot_slam: %s: a restarted odometry node or a glitch; the estimate is "
                      "kept and map -> odom absorbs the jump%s",
                      o.odometry_jump_reason.c_str(),
                      o.odometry_step_followed
                          ? " (half the cloud follows the odometry's step: it may have gone on "
                            "measuring)"
                          : "");
  }
  if (!o.processed) {
    ROS_WARN_THROTTLE(kLogThrottleS, "mbot_slam: scan at %.3f s (frame '%s') skipped: %s",
                      o.stamp_s, o.frame_id.c_str(), o.dropped_reason.c_str());
    return;
  }
  if (o.preparation.deskew == mbot::slam::DeskewStatus::kOutsideHistory) {
    ROS_WARN_THROTTLE(kLogThrottleS,
                      "mbot_slam: odometry does not cover a whole sweep: scan used without "
                      "de-skew");
  }
  const mbot::slam::SlamUpdate& u = o.update;
  if (u.map_limit_reached) {
    const mbot::common::LogOddsGrid* g = pipeline_.slam().grid();
    ROS_ERROR_THROTTLE(kLogThrottleS,
                       "mbot_slam: the scan at %.3f s reaches beyond the largest map allowed "
                       "(%d x %d cells at %.3f m, max_map_size_m %.1f; 0 = fixed size): what lies "
                       "beyond is NOT mapped and localization there will fail. Raise "
                       "max_map_size_m or move grid_origin_*_m",
                       o.stamp_s, g ? g->width() : 0, g ? g->height() : 0,
                       g ? g->resolutionM() : 0.0, options_.slam.max_map_size_m);
  }
  if (u.map_grew) {
    const mbot::common::LogOddsGrid* g = pipeline_.slam().grid();
    ROS_INFO_THROTTLE(kLogThrottleS,
                      "mbot_slam: the map grew to %d x %d cells (%.1f x %.1f m), origin (%.2f, "
                      "%.2f)",
                      g->width(), g->height(), g->width() * g->resolutionM(),
                      g->height() * g->resolutionM(), g->originXM(), g->originYM());
  }
  if (u.pose_off_map) {
    ROS_ERROR_THROTTLE(kLogThrottleS,
                       "mbot_slam: the robot's estimate (%.2f, %.2f) is OFF the loaded map '%s' "
                       "(localization mode: the map is fixed): the pose cannot be trusted",
                       u.pose.x, u.pose.y, options_.map_file.c_str());
  } else if (u.rays_checked > 0 && 2 * u.rays_off_map > u.rays_checked) {
    ROS_ERROR_THROTTLE(kLogThrottleS,
                       "mbot_slam: %d of %d scan end points fall OFF the loaded map '%s' "
                       "(localization mode: the map is fixed): the robot is leaving the map",
                       u.rays_off_map, u.rays_checked, options_.map_file.c_str());
  }
  feedGraph(o);
  if (global_after_fold_) {
    // The fold's restore took effect on this scan: now the global spread.
    global_after_fold_ = false;
    ROS_INFO("mbot_slam: global localization %s",
             pipeline_.slam().initializeGlobal() ? "started" : "impossible (no map)");
  }
  ros::Time stamp;
  stamp.fromSec(o.stamp_s);
  last_stamp_ = stamp;
  have_transform_ = true;
  publishTransform(stamp);

  const Pose2D c = correction();
  const Pose2D pose = mbot::geometry::compose(c, o.update.pose);
  geometry_msgs::PoseWithCovarianceStamped pose_msg;
  pose_msg.header.stamp = stamp;
  pose_msg.header.frame_id = options_.map_frame;
  pose_msg.pose.pose = toPoseMsg(pose);
  // Covariance of the particle cloud (x, y, yaw; weighted).
  const mbot::slam::ParticleVector& particles = pipeline_.slam().particles();
  double sw = 0.0, cxx = 0.0, cyy = 0.0, cxy = 0.0, ctt = 0.0;
  for (const auto& p : particles) {
    const double w = p.weight;
    const Pose2D q = mbot::geometry::compose(c, p.pose);
    const double dx = q.x - pose.x, dy = q.y - pose.y;
    const double dt = mbot::geometry::wrapAngle(q.theta - pose.theta);
    sw += w;
    cxx += w * dx * dx;
    cyy += w * dy * dy;
    cxy += w * dx * dy;
    ctt += w * dt * dt;
  }
  if (sw > 0.0) {
    pose_msg.pose.covariance[0] = cxx / sw;
    pose_msg.pose.covariance[1] = pose_msg.pose.covariance[6] = cxy / sw;
    pose_msg.pose.covariance[7] = cyy / sw;
    pose_msg.pose.covariance[35] = ctt / sw;
  }
  pose_pub_.publish(pose_msg);

  if (particles_pub_.getNumSubscribers() > 0) {
    geometry_msgs::PoseArray cloud;
    cloud.header = pose_msg.header;
    cloud.poses.reserve(particles.size());
    for (const auto& p : particles) {
      cloud.poses.push_back(toPoseMsg(mbot::geometry::compose(c, p.pose)));
    }
    particles_pub_.publish(cloud);
  }

  geometry_msgs::PoseStamped step;
  step.header = pose_msg.header;
  step.pose = pose_msg.pose.pose;
  trajectory_.header = pose_msg.header;
  if (trajectory_.poses.size() >= kMaxTrajectoryPoses) {
    trajectory_.poses.erase(trajectory_.poses.begin(),
                            trajectory_.poses.begin() + kMaxTrajectoryPoses / 2);
  }
  trajectory_.poses.push_back(step);
  if (path_pub_.getNumSubscribers() > 0) path_pub_.publish(trajectory_);
}

void SlamNode::publishTransform(const ros::Time& stamp) {
  if (!options_.publish_tf || !have_transform_) return;
  const Pose2D m = mbot::geometry::compose(correction(), pipeline_.slam().mapToOdom());
  geometry_msgs::TransformStamped t;
  t.header.stamp = std::max(stamp, last_stamp_) + ros::Duration(options_.transform_tolerance_s);
  // tf2 warns about (and drops) a second transform with the same stamp: on simulated time the
  // timer can fire twice within one clock tick.
  if (t.header.stamp <= last_sent_stamp_) return;
  last_sent_stamp_ = t.header.stamp;
  t.header.frame_id = options_.map_frame;
  t.child_frame_id = options_.odom_frame;
  t.transform.translation.x = m.x;
  t.transform.translation.y = m.y;
  t.transform.rotation = yawQuaternion(m.theta);
  tf_broadcaster_.sendTransform(t);
}

void SlamNode::publishMap(bool force) {
  // With the back end, its map once it has one (it throttles itself to map_publish_period_s).
  if (graph_ && (takeGraphOutput() || graph_output_)) return;
  const mbot::slam::SlamSystem& slam = pipeline_.slam();
  if (!slam.hasMap() || slam.mapVersion() == published_map_version_) return;
  const ros::WallTime now = ros::WallTime::now();
  if (!force && (now - last_map_publish_).toSec() < options_.map_publish_period_s) return;
  published_map_ = toOccupancyGrid(slam.map(), options_.map_frame,
                                   last_stamp_.isZero() ? ros::Time::now() : last_stamp_);
  metadata_pub_.publish(published_map_.info);
  map_pub_.publish(published_map_);
  published_map_version_ = slam.mapVersion();
  last_map_publish_ = now;
}

bool SlamNode::onStaticMap(nav_msgs::GetMap::Request&, nav_msgs::GetMap::Response& res) {
  // The current map, published now if it is newer than /map: the answer and /map agree.
  publishMap(true);
  if (published_map_.data.empty()) {
    ROS_WARN_THROTTLE(kLogThrottleS, "mbot_slam: static_map: no map yet (no scan processed)");
    return false;
  }
  res.map = published_map_;
  return true;
}

void SlamNode::onInitialPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg) {
  // Untrusted: one bad /initialpose must never become the pose the robot drives on.
  const auto refuse = [](const std::string& why) {
    ROS_WARN_THROTTLE(1.0, "mbot_slam: /initialpose refused, pose kept: %s", why.c_str());
  };
  if (msg->header.frame_id.empty()) {
    refuse("header.frame_id is empty (rviz sends its fixed frame; use '" + options_.map_frame +
           "')");
    return;
  }
  const geometry_msgs::Pose& p = msg->pose.pose;
  const mbot::geometry::PlanarPoseResult in =
      mbot::geometry::checkPlanarPose({p.position.x, p.position.y, p.position.z, p.orientation.x,
                                       p.orientation.y, p.orientation.z, p.orientation.w});
  if (!in.ok) {
    refuse(in.reason);
    return;
  }
  const bool graph_map = graph_output_ && graph_output_->grid;
  const bool have_map = graph_map || pipeline_.slam().hasMap();
  const mbot::common::OccupancyMap map =
      graph_map ? graph_output_->map
                : (have_map ? pipeline_.slam().map() : mbot::common::OccupancyMap{});
  mbot::geometry::CovarianceOptions spread;
  if (have_map) {
    // A spread wider than the map is no pose at all.
    spread.max_std_xy_m = std::max(map.width, map.height) * map.resolution_m;
  }
  const mbot::geometry::PlanarCovarianceResult cov =
      mbot::geometry::checkPlanarCovariance(msg->pose.covariance.data(), 36, spread);
  if (!cov.ok) {
    refuse(cov.reason);
    return;
  }
  geometry_msgs::PoseStamped stamped, out;
  stamped.header = msg->header;
  stamped.pose = p;
  stamped.pose.orientation = yawQuaternion(in.yaw_rad);  // normalised
  try {
    stamped.header.stamp = ros::Time(0);  // the latest transform: rviz stamps with its own clock
    out = tf_buffer_.transform(stamped, options_.map_frame, ros::Duration(0.1));
  } catch (const tf2::TransformException& e) {
    refuse("no transform from '" + msg->header.frame_id + "': " + e.what());
    return;
  }
  const Pose2D pose{out.pose.position.x, out.pose.position.y, yawOf(out.pose.orientation)};
  if (have_map) {
    const mbot::geometry::MapBoundsResult inside =
        mbot::geometry::checkInsideMap(pose.x, pose.y, map, kInitialPoseMapMarginM);
    if (!inside.ok) {
      refuse(inside.reason);
      return;
    }
  }
  const double std_xy = std::sqrt(0.5 * (cov.var_x_m2 + cov.var_y_m2));
  const double std_theta = std::sqrt(cov.var_yaw_rad2);
  // Localize only, moving or not, until the cloud has had the scans to converge: the navigation
  // nodes hold the robot while the spread is large.
  std::string why;
  if (graph_ && !foldGraph(&pose, std_xy, std_theta, options_.relocalize_scans, &why)) {
    // The pose is in the published (corrected) map: the front end's is C^-1 of it.
    ROS_WARN(
        "mbot_slam: /initialpose: the back end's map not folded (%s): pose set in the front "
        "end's map",
        why.c_str());
    pipeline_.slam().setPose(mbot::geometry::compose(mbot::geometry::inverse(correction()), pose),
                             std_xy, std_theta, options_.relocalize_scans);
    restartGraph(nullptr);
  } else if (!graph_) {
    pipeline_.slam().setPose(pose, std_xy, std_theta, options_.relocalize_scans);
  }
  ROS_INFO("mbot_slam: initial pose x %.3f y %.3f yaw %.3f (std %.3f m, %.3f rad)", pose.x, pose.y,
           pose.theta, std_xy, std_theta);
}

bool SlamNode::onSaveMap(mbot_msgs::SaveMap::Request& req, mbot_msgs::SaveMap::Response& res) {
  const std::string path = req.path.empty() ? "mbot_map.yaml" : req.path;
  std::string error;
  if (!pipeline_.slam().hasMap()) {
    res.success = false;
    res.message = "no map yet";
  } else if (!mbot::common::saveMap(
                 path,
                 graph_output_ && graph_output_->grid ? graph_output_->map : pipeline_.slam().map(),
                 &error)) {
    res.success = false;
    res.message = error;
  } else {
    res.success = true;
    res.message = "saved " + path;
  }
  ROS_INFO("mbot_slam: save_map: %s", res.message.c_str());
  return true;
}

bool SlamNode::onReset(std_srvs::Empty::Request&, std_srvs::Empty::Response&) {
  pipeline_.slam().reset();
  restartGraph(nullptr);
  trajectory_.poses.clear();
  ROS_INFO("mbot_slam: reset");
  publishMap(true);
  return true;
}

bool SlamNode::onGlobal(std_srvs::Empty::Request&, std_srvs::Empty::Response&) {
  if (graph_ && pipeline_.slam().hasMap() && options_.slam.mode == mbot::slam::SlamMode::kSlam) {
    // Spread over the published map: fold it into the front end first; the spread follows on
    // the next scan (after the fold's restore).
    std::string why;
    if (foldGraph(nullptr, 0.0, 0.0, 0, &why)) {
      global_after_fold_ = true;
      ROS_INFO("mbot_slam: global localization starts with the next scan");
      return true;
    }
    ROS_WARN("mbot_slam: global localization on the front end's map: %s", why.c_str());
  }
  const bool ok = pipeline_.slam().initializeGlobal();
  ROS_INFO("mbot_slam: global localization %s", ok ? "started" : "impossible (no map)");
  return true;
}

void SlamNode::onReconfigure(SlamConfig& config, uint32_t) {
  dynamic_reconfigure::Config msg;
  config.__toMessage__(msg);
  std::map<std::string, std::string> values;
  for (const auto& p : msg.doubles) {
    std::ostringstream s;
    s.precision(12);
    s << p.value;
    values[p.name] = s.str();
  }
  for (const auto& p : msg.ints) values[p.name] = std::to_string(p.value);
  for (const auto& p : msg.bools) values[p.name] = p.value ? "true" : "false";
  for (const auto& p : msg.strs) values[p.name] = p.value;
  SlamNodeOptions next = options_;
  std::string error;
  if (!setParamsFromText(values, true, &next, &error) || !(error = next.finalize()).empty() ||
      !pipeline_.setTunableOptions(next, &error)) {
    ROS_ERROR("mbot_slam: reconfigure refused, parameters unchanged: %s", error.c_str());
    return;
  }
  options_ = next;
  ROS_INFO_THROTTLE(1.0, "mbot_slam: reconfigured (%s, %d particles, k1 %.4g, k2 %.4g)",
                    options_.activeSensorModel().c_str(), options_.slam.filter.num_particles,
                    options_.slam.filter.action.k1, options_.slam.filter.action.k2);
}

void SlamNode::feedGraph(const ScanOutcome& o) {
  if (!graph_) return;
  if (o.odometry_jump) graph_odom_break_ = true;
  if (!o.update.mapped) return;  // relocalizing, or standing still (map_update_min_*)
  mbot::slam::GraphScan scan;
  scan.stamp_s = o.stamp_s;
  scan.frontend_pose = o.update.pose;
  scan.rays = pipeline_.lastRays();
  scan.has_odom = true;
  scan.odom = o.odom;
  scan.odom_break = graph_odom_break_;
  graph_odom_break_ = false;
  if (!graph_->push(std::move(scan))) {
    ROS_WARN_THROTTLE(kLogThrottleS,
                      "mbot_slam: the back end is behind (graph/queue_size %d full): its oldest "
                      "scan dropped (%lu so far)",
                      options_.graph_queue_size, static_cast<unsigned long>(graph_->dropped()));
  }
}

bool SlamNode::takeGraphOutput() {
  std::shared_ptr<const GraphOutput> out = graph_->takeOutput();
  if (!out) return false;
  graph_output_ = out;
  if (out->grid) {
    published_map_ = toOccupancyGrid(out->map, options_.map_frame,
                                     last_stamp_.isZero() ? ros::Time::now() : last_stamp_);
    metadata_pub_.publish(published_map_.info);
    map_pub_.publish(published_map_);
    last_map_publish_ = ros::WallTime::now();
  }
  if (out->map_limit_reached) {
    ROS_ERROR_THROTTLE(kLogThrottleS,
                       "mbot_slam: the back end's map reaches beyond the largest map allowed "
                       "(max_map_size_m %.1f): what lies beyond is not drawn",
                       options_.slam.max_map_size_m);
  }
  publishGraph(*out);
  const mbot::slam::AsyncLiveGraph::Timing t = graph_->timing();
  const mbot::slam::BackendStats& st = out->stats;
  const double log_period_s = out->optimized ? 0.0 : 30.0;  // (the macro does not bracket it)
  ROS_INFO_THROTTLE(log_period_s,
                    "mbot_slam: graph: %d keyframes, %d loop closures (%d removed), %d "
                    "optimisations; per scan %.2f ms mean, %.1f ms max; %lu optimising scans "
                    "%.1f ms mean; queue %lu, longest wait %.2f s, %lu dropped",
                    st.keyframes, st.closures_accepted, st.closures_removed, st.optimizations,
                    t.scans ? 1e3 * t.add_wall_s / t.scans : 0.0, 1e3 * t.max_add_wall_s,
                    static_cast<unsigned long>(t.optimized_scans),
                    t.optimized_scans ? 1e3 * t.optimized_add_wall_s / t.optimized_scans : 0.0,
                    static_cast<unsigned long>(graph_->queued()), t.max_wait_s,
                    static_cast<unsigned long>(graph_->dropped()));
  return true;
}

void SlamNode::publishGraph(const GraphOutput& out) {
  visualization_msgs::MarkerArray array;
  std_msgs::Header header;
  header.frame_id = options_.map_frame;
  header.stamp = last_stamp_.isZero() ? ros::Time::now() : last_stamp_;
  visualization_msgs::Marker clear;
  clear.header = header;
  clear.action = visualization_msgs::Marker::DELETEALL;
  array.markers.push_back(clear);
  auto marker = [&](const std::string& ns, int type, double scale, float r, float g, float b) {
    visualization_msgs::Marker m;
    m.header = header;
    m.ns = ns;
    m.id = 0;
    m.type = type;
    m.action = visualization_msgs::Marker::ADD;
    m.pose.orientation.w = 1.0;
    m.scale.x = m.scale.y = m.scale.z = scale;
    m.color.r = r;
    m.color.g = g;
    m.color.b = b;
    m.color.a = 1.0f;
    return m;
  };
  auto point = [](const Pose2D& p) {
    geometry_msgs::Point q;
    q.x = p.x;
    q.y = p.y;
    return q;
  };
  const std::vector<Pose2D>& kf = out.view.keyframes;
  // Sizes grow with the graph's extent: a building's graph stays visible zoomed out to it
  // (1.5 cm lines on the MBot's worlds, up to 25 cm on 75 m and more; closures twice as wide
  // as the keyframes, drawn last).
  double min_x = 0.0, max_x = 0.0, min_y = 0.0, max_y = 0.0;
  for (size_t i = 0; i < kf.size(); ++i) {
    min_x = i ? std::min(min_x, kf[i].x) : kf[i].x;
    max_x = i ? std::max(max_x, kf[i].x) : kf[i].x;
    min_y = i ? std::min(min_y, kf[i].y) : kf[i].y;
    max_y = i ? std::max(max_y, kf[i].y) : kf[i].y;
  }
  const double line_m = std::clamp(std::max(max_x - min_x, max_y - min_y) / 300.0, 0.015, 0.25);
  visualization_msgs::Marker nodes =
      marker("keyframes", visualization_msgs::Marker::SPHERE_LIST, 2.0 * line_m, 0.1f, 0.4f, 1.0f);
  visualization_msgs::Marker edges =
      marker("edges", visualization_msgs::Marker::LINE_LIST, line_m, 0.2f, 0.8f, 0.2f);
  visualization_msgs::Marker loops = marker("loop_closures", visualization_msgs::Marker::LINE_LIST,
                                            4.0 * line_m, 1.0f, 0.1f, 0.8f);
  for (size_t i = 0; i < kf.size(); ++i) {
    nodes.points.push_back(point(kf[i]));
    if (i > 0) {
      edges.points.push_back(point(kf[i - 1]));
      edges.points.push_back(point(kf[i]));
    }
  }
  for (const auto& [from, to] : out.view.closures) {
    if (from < 0 || to < 0 || from >= static_cast<int>(kf.size()) ||
        to >= static_cast<int>(kf.size())) {
      continue;
    }
    loops.points.push_back(point(kf[from]));
    loops.points.push_back(point(kf[to]));
  }
  for (visualization_msgs::Marker* m : {&nodes, &edges, &loops}) {
    if (!m->points.empty()) array.markers.push_back(std::move(*m));
  }
  graph_pub_.publish(array);
}

bool SlamNode::foldGraph(const Pose2D* pose, double std_xy_m, double std_theta_rad,
                         int relocalize_scans, std::string* why) {
  const ros::WallTime start = ros::WallTime::now();
  const std::shared_ptr<const GraphOutput> out = graph_->drain();  // blocks: see the brief above
  mbot::slam::SlamSystem& slam = pipeline_.slam();
  if (!out || !out->grid || !slam.grid()) {
    // No keyframe yet: nothing to fold; the front end's map is the map.
    if (pose) slam.setPose(*pose, std_xy_m, std_theta_rad, relocalize_scans);
    restartGraph(nullptr);
    return true;
  }
  const Pose2D c = out->correction;
  mbot::slam::SlamSnapshot snapshot = slam.snapshot();
  snapshot.grid = out->grid->options();
  snapshot.log_odds = out->grid->logOdds();
  snapshot.observed = out->grid->observedMask();
  snapshot.has_grid = true;
  const Pose2D f_m2o = slam.mapToOdom();
  const Pose2D odom = mbot::geometry::compose(mbot::geometry::inverse(f_m2o), slam.pose());
  if (pose) {
    snapshot.pose = *pose;
    snapshot.map_to_odom = mbot::geometry::compose(*pose, mbot::geometry::inverse(odom));
  } else {
    snapshot.pose = mbot::geometry::compose(c, slam.pose());
    snapshot.map_to_odom = mbot::geometry::compose(c, f_m2o);
  }
  if (!slam.restore(snapshot, std_xy_m, std_theta_rad, why, relocalize_scans)) return false;
  const int keyframes = out->stats.keyframes;
  restartGraph(slam.grid());
  ROS_INFO(
      "mbot_slam: the back end's map (%d keyframes) folded into the front end's in %.3f s; "
      "a new graph starts on it",
      keyframes, (ros::WallTime::now() - start).toSec());
  return true;
}

void SlamNode::restartGraph(const mbot::common::LogOddsGrid* base) {
  if (!graph_) return;
  graph_->restart(base ? std::make_unique<mbot::common::LogOddsGrid>(*base) : nullptr);
  graph_output_.reset();
  // The old graph off rviz (the new one follows with its first keyframe).
  if (!graph_pub_) return;
  visualization_msgs::MarkerArray clear;
  clear.markers.resize(1);
  clear.markers[0].header.frame_id = options_.map_frame;
  clear.markers[0].action = visualization_msgs::Marker::DELETEALL;
  graph_pub_.publish(clear);
  graph_odom_break_ = false;
  global_after_fold_ = false;
}

}  // namespace mbot_slam
