// The mbot_slam parameters: one table shared by the node (ROS parameters, checked at start-up),
// the offline runner (a YAML file plus --set key=value, no roscore) and dynamic_reconfigure
// (the live subset, cfg/Slam.cfg uses the same names). Keys are flat because
// dynamic_reconfigure's are. Defaults and documentation: mbot_bringup/config/mbot_slam.yaml.
#pragma once

#include <map>
#include <string>

#include "mbot_core/slam/input_checks.h"
#include "mbot_core/slam/pose_graph_backend.h"
#include "mbot_core/slam/scan_preparation.h"
#include "mbot_core/slam/slam_system.h"

namespace mbot_slam {

struct SlamNodeOptions {
  SlamNodeOptions() {
    slam.grid.origin_x_m = -grid_width_m / 2;
    slam.grid.origin_y_m = -grid_height_m / 2;
    scan.no_return_clear_m = 0.0;  // mbot_slam.yaml explains the choice
    slam.max_map_size_m = 200.0;   // the map grows (mbot_slam.yaml)
  }
  std::string mode = "slam";  // slam | localization | mapping
  // simplified | gaussian: the model of the slam and mapping modes, and (localization_
  // sensor_model) of localization on a known map; each the more accurate in its mode, measured
  // (mbot_slam.yaml, README "MCL speed").
  std::string sensor_model = "simplified";
  std::string localization_sensor_model = "gaussian";
  std::string map_file;  // localization: map_server YAML
  std::string map_frame = "map";
  std::string odom_frame = "odom";
  std::string base_frame = "base_link";
  int seed = 1;
  bool publish_tf = true;
  double map_publish_period_s = 1.0;   // /map at most this often (it is latched)
  double transform_tolerance_s = 0.1;  // map -> odom is stamped this far ahead, as amcl does
  double scan_wait_s = 0.5;            // a scan waits this long for odometry tf to cover it
  // The map being built (slam, mapping): its initial size, centred on the origin; it grows up
  // to slam.max_map_size_m (0 = it keeps this size).
  double grid_width_m = 20.0;
  double grid_height_m = 20.0;
  mbot::slam::SlamSystemOptions slam;
  mbot::slam::ScanPreparationOptions scan;
  // Untrusted input: scan timing against the clock, the scan queue, odometry discontinuities.
  mbot::slam::ScanAdmissionOptions admission;
  int scan_queue_size = 20;  // scans waiting for odometry; the oldest is dropped beyond it
  mbot::slam::OdometryJumpOptions odom_jump;
  // After an odometry discontinuity or a resume: the cloud is spread this much and the next
  // relocalize_scans scans only localize (weighed against the map even standing still).
  double odom_rebase_std_xy_m = 0.1;
  double odom_rebase_std_theta_rad = 0.1;
  // ... or, across a silence of gap_s, half of what the robot can move / turn in it.
  double odom_rebase_speed_m_s = 0.5;
  double odom_rebase_rate_rad_s = 3.0;
  int relocalize_scans = 8;
  // Restarts: the node's state (map, pose, map -> odom) is saved every state_save_period_s
  // (wall clock; 0 = never) to <state_dir>/<roscore run_id>.state ("" = $ROS_HOME/mbot_slam,
  // ~/.ros/mbot_slam without ROS_HOME); a node started in the same roscore run resumes from it
  // when it is at most resume_max_age_s old (ROS time), in a cloud of resume_std_*.
  std::string state_dir;
  double state_save_period_s = 5.0;
  double resume_max_age_s = 60.0;
  double resume_std_xy_m = 0.05;
  double resume_std_theta_rad = 0.05;

  // The pose-graph back end (node only; slam_offline has --backend / --graph-set): none (the
  // particle filter alone) | graph (loop closure behind it, slam and mapping modes). Its
  // options are the graph/ keys (PoseGraphBackendOptions' field names; matcher.X is
  // graph/matcher_X, optimizer.X is graph/X); graph_queue_size scans wait for its worker.
  std::string backend = "none";
  mbot::slam::PoseGraphBackendOptions graph;
  int graph_queue_size = 200;

  // Converts the names (mode, sensor_model / localization_sensor_model) and the grid size into
  // `slam`; empty when valid, else a message naming the key.
  std::string finalize();
  // The model the mode uses: localization_sensor_model in localization, else sensor_model.
  const std::string& activeSensorModel() const;
};

// Kinds of values a key holds.
enum class ParamKind { kReal, kInt, kBool, kText };

// Visits every parameter: v(key, pointer, lo, hi, live). `live` keys may change while running
// (dynamic_reconfigure). Pointers are into *o.
template <typename Visitor>
void visitParams(SlamNodeOptions* o, Visitor& v) {
  mbot::slam::SlamSystemOptions& s = o->slam;
  mbot::slam::ActionModelOptions& a = s.filter.action;
  // Start-up only.
  v.text("mode", &o->mode, false);
  v.text("map_file", &o->map_file, false);
  v.text("map_frame", &o->map_frame, false);
  v.text("odom_frame", &o->odom_frame, false);
  v.text("base_frame", &o->base_frame, false);
  v.integer("seed", &o->seed, 0, 2147483647, false);
  v.flag("publish_tf", &o->publish_tf, false);
  v.real("map_publish_period_s", &o->map_publish_period_s, 0.0, 3600.0, false);
  v.real("transform_tolerance_s", &o->transform_tolerance_s, 0.0, 10.0, false);
  v.real("scan_wait_s", &o->scan_wait_s, 0.0, 10.0, false);
  v.real("grid_width_m", &o->grid_width_m, 0.5, 2000.0, false);
  v.real("grid_height_m", &o->grid_height_m, 0.5, 2000.0, false);
  v.real("grid_resolution_m", &s.grid.resolution_m, 0.005, 1.0, false);
  v.real("grid_origin_x_m", &s.grid.origin_x_m, -1e5, 1e5, false);
  v.real("grid_origin_y_m", &s.grid.origin_y_m, -1e5, 1e5, false);
  v.real("max_map_size_m", &s.max_map_size_m, 0.0, 1e5, false);
  v.real("map_grow_margin_m", &s.map_grow_margin_m, 0.0, 1e4, false);
  v.real("min_log_odds", &s.grid.min_log_odds, -1000.0, 0.0, false);
  v.real("max_log_odds", &s.grid.max_log_odds, 0.0, 1000.0, false);
  v.real("initial_x_m", &s.initial_pose.x, -1e5, 1e5, false);
  v.real("initial_y_m", &s.initial_pose.y, -1e5, 1e5, false);
  v.real("initial_yaw_rad", &s.initial_pose.theta, -10.0, 10.0, false);
  v.real("max_range_m", &o->scan.max_range_m, 0.1, 100.0, false);
  v.real("min_range_m", &o->scan.min_range_m, 0.0, 10.0, false);
  v.real("no_return_clear_m", &o->scan.no_return_clear_m, 0.0, 100.0, false);
  v.flag("deskew", &o->scan.deskew, false);
  v.real("scan_max_future_s", &o->admission.max_future_s, 0.0, 60.0, false);
  v.real("scan_max_age_s", &o->admission.max_age_s, 0.01, 3600.0, false);
  v.real("scan_max_sweep_s", &o->admission.max_sweep_s, 0.001, 10.0, false);
  v.integer("scan_max_rays", &o->admission.max_rays, 1, 1000000, false);
  v.integer("scan_queue_size", &o->scan_queue_size, 1, 10000, false);
  v.real("odom_max_speed_m_s", &o->odom_jump.max_speed_m_s, 0.01, 100.0, false);
  v.real("odom_max_rate_rad_s", &o->odom_jump.max_rate_rad_s, 0.01, 1000.0, false);
  v.real("odom_max_gap_s", &o->odom_jump.max_gap_s, 0.01, 60.0, false);
  v.real("odom_rebase_std_xy_m", &o->odom_rebase_std_xy_m, 0.0, 10.0, false);
  v.real("odom_rebase_std_theta_rad", &o->odom_rebase_std_theta_rad, 0.0, 3.2, false);
  v.real("odom_rebase_speed_m_s", &o->odom_rebase_speed_m_s, 0.0, 10.0, false);
  v.real("odom_rebase_rate_rad_s", &o->odom_rebase_rate_rad_s, 0.0, 100.0, false);
  v.integer("relocalize_scans", &o->relocalize_scans, 0, 1000, false);
  v.text("state_dir", &o->state_dir, false);
  v.real("state_save_period_s", &o->state_save_period_s, 0.0, 3600.0, false);
  v.real("resume_max_age_s", &o->resume_max_age_s, 0.0, 1e6, false);
  v.real("resume_std_xy_m", &o->resume_std_xy_m, 0.0, 10.0, false);
  v.real("resume_std_theta_rad", &o->resume_std_theta_rad, 0.0, 3.2, false);
  // The pose-graph back end (start-up only).
  mbot::slam::PoseGraphBackendOptions& g = o->graph;
  v.text("backend", &o->backend, false);
  v.integer("graph/queue_size", &o->graph_queue_size, 1, 1000000, false);
  v.real("graph/keyframe_min_dist_m", &g.keyframe_min_dist_m, 0.0, 100.0, false);
  v.real("graph/keyframe_min_angle_rad", &g.keyframe_min_angle_rad, 0.0, 10.0, false);
  v.real("graph/point_spacing_m", &g.point_spacing_m, 0.0, 10.0, false);
  v.real("graph/odom_sigma_xy_m", &g.odom_sigma_xy_m, 0.0, 100.0, false);
  v.real("graph/odom_sigma_xy_per_m", &g.odom_sigma_xy_per_m, 0.0, 100.0, false);
  v.real("graph/odom_sigma_theta_rad", &g.odom_sigma_theta_rad, 0.0, 10.0, false);
  v.real("graph/odom_sigma_theta_per_rad", &g.odom_sigma_theta_per_rad, 0.0, 100.0, false);
  v.real("graph/odom_sigma_theta_per_m", &g.odom_sigma_theta_per_m, 0.0, 100.0, false);
  v.flag("graph/local_match", &g.local_match, false);
  v.integer("graph/local_match_keyframes", &g.local_match_keyframes, 0, 10000, false);
  v.real("graph/local_search_xy_m", &g.local_search_xy_m, 0.0, 100.0, false);
  v.real("graph/local_search_theta_rad", &g.local_search_theta_rad, 0.0, 10.0, false);
  v.real("graph/local_min_score", &g.local_min_score, 0.0, 1.0, false);
  v.real("graph/local_override_margin", &g.local_override_margin, 0.0, 1.0, false);
  v.real("graph/local_min_margin", &g.local_min_margin, 0.0, 1.0, false);
  v.real("graph/local_ambiguity_xy_m", &g.local_ambiguity_xy_m, 0.0, 100.0, false);
  v.real("graph/local_ambiguity_theta_rad", &g.local_ambiguity_theta_rad, 0.0, 10.0, false);
  v.flag("graph/local_use_odometry", &g.local_use_odometry, false);
  v.real("graph/local_query_spacing_m", &g.local_query_spacing_m, 0.0, 10.0, false);
  v.real("graph/local_sigma_xy_m", &g.local_sigma_xy_m, 0.0, 100.0, false);
  v.real("graph/local_sigma_theta_rad", &g.local_sigma_theta_rad, 0.0, 10.0, false);
  v.flag("graph/loop_closure", &g.loop_closure, false);
  v.integer("graph/loop_check_every", &g.loop_check_every, 0, 100000, false);
  v.real("graph/loop_min_travel_m", &g.loop_min_travel_m, 0.0, 1e5, false);
  v.integer("graph/loop_max_candidates", &g.loop_max_candidates, 0, 1000, false);
  v.integer("graph/submap_keyframes", &g.submap_keyframes, 0, 10000, false);
  v.integer("graph/query_keyframes", &g.query_keyframes, 0, 10000, false);
  v.real("graph/loop_search_xy_m", &g.loop_search_xy_m, 0.0, 1000.0, false);
  v.real("graph/loop_search_xy_per_m", &g.loop_search_xy_per_m, 0.0, 100.0, false);
  v.real("graph/loop_search_max_xy_m", &g.loop_search_max_xy_m, 0.0, 1000.0, false);
  v.real("graph/loop_search_theta_rad", &g.loop_search_theta_rad, 0.0, 10.0, false);
  v.real("graph/loop_search_theta_per_m", &g.loop_search_theta_per_m, 0.0, 10.0, false);
  v.real("graph/loop_search_max_theta_rad", &g.loop_search_max_theta_rad, 0.0, 10.0, false);
  v.real("graph/loop_min_score", &g.loop_min_score, 0.0, 1.0, false);
  v.real("graph/loop_min_margin", &g.loop_min_margin, 0.0, 1.0, false);
  v.real("graph/loop_agree_xy_m", &g.loop_agree_xy_m, 0.0, 100.0, false);
  v.real("graph/loop_agree_theta_rad", &g.loop_agree_theta_rad, 0.0, 10.0, false);
  v.real("graph/loop_ambiguity_xy_m", &g.loop_ambiguity_xy_m, 0.0, 100.0, false);
  v.real("graph/loop_ambiguity_theta_rad", &g.loop_ambiguity_theta_rad, 0.0, 10.0, false);
  v.real("graph/loop_sigma_xy_m", &g.loop_sigma_xy_m, 0.0, 100.0, false);
  v.real("graph/loop_sigma_theta_rad", &g.loop_sigma_theta_rad, 0.0, 10.0, false);
  v.real("graph/loop_max_error_sigmas", &g.loop_max_error_sigmas, 0.0, 1e6, false);
  v.integer("graph/optimize_every_keyframes", &g.optimize_every_keyframes, 0, 100000, false);
  v.real("graph/matcher_resolution_m", &g.matcher.resolution_m, 0.0, 10.0, false);
  v.real("graph/matcher_sigma_m", &g.matcher.sigma_m, 0.0, 10.0, false);
  v.integer("graph/matcher_coarse_factor", &g.matcher.coarse_factor, 0, 64, false);
  v.real("graph/matcher_angle_step_rad", &g.matcher.angle_step_rad, 0.0, 1.0, false);
  v.real("graph/loss_scale", &g.optimizer.loss_scale, 0.0, 1e6, false);
  v.real("graph/initial_loss_scale", &g.optimizer.initial_loss_scale, 0.0, 1e6, false);
  v.integer("graph/max_iterations", &g.optimizer.max_iterations, 0, 100000, false);
  // Live.
  v.flag("global_localization", &s.global_localization, true);
  v.real("initial_std_xy_m", &s.initial_std_xy_m, 0.0, 100.0, true);
  v.real("initial_std_theta_rad", &s.initial_std_theta_rad, 0.0, 10.0, true);
  v.integer("num_particles", &s.filter.num_particles, 1, 1000000, true);
  v.real("k1", &a.k1, 0.0, 10.0, true);
  v.real("k2", &a.k2, 0.0, 10.0, true);
  v.real("min_dist_m", &a.min_dist_m, 0.0, 10.0, true);
  v.real("min_theta_rad", &a.min_theta_rad, 0.0, 10.0, true);
  v.real("min_std_xy_m", &a.min_std_xy_m, 0.0, 10.0, true);
  v.real("min_std_theta_rad", &a.min_std_theta_rad, 0.0, 10.0, true);
  v.real("resample_ess_ratio", &s.filter.resample_ess_ratio, 0.0, 1.0, true);
  v.real("alpha_slow", &s.filter.alpha_slow, 0.0, 1.0, true);
  v.real("alpha_fast", &s.filter.alpha_fast, 0.0, 1.0, true);
  v.real("max_random_fraction", &s.filter.max_random_fraction, 0.0, 1.0, true);
  v.integer("injection_candidates", &s.filter.injection_candidates, 1, 100000, true);
  v.real("estimate_top_fraction", &s.filter.estimate_top_fraction, 0.0, 1.0, true);
  v.real("lost_fit", &s.filter.lost_fit, 0.0, 1.0, false);
  v.real("fit_sigma_m", &s.filter.fit_sigma_m, 0.001, 10.0, false);
  v.integer("global_search_candidates", &s.filter.global_search_candidates, 0, 1000000, false);
  v.integer("global_search_beams", &s.filter.global_search_beams, 1, 100000, false);
  v.integer("global_search_hypotheses", &s.filter.global_search_hypotheses, 1, 10000, false);
  v.integer("global_search_particles", &s.filter.global_search_particles, 0, 1000000, false);
  v.text("sensor_model", &o->sensor_model, true);
  v.text("localization_sensor_model", &o->localization_sensor_model, true);
  v.real("zeta", &s.simplified.zeta, 0.0, 1.0, true);
  v.real("temperature", &s.simplified.temperature, 0.001, 1e6, true);
  v.real("sigma_hit_m", &s.gaussian.sigma_hit_m, 0.001, 10.0, true);
  v.real("z_hit", &s.gaussian.z_hit, 0.0, 1.0, true);
  v.real("z_rand", &s.gaussian.z_rand, 0.0, 1.0, true);
  v.real("max_dist_m", &s.gaussian.max_dist_m, 0.01, 100.0, true);
  v.real("laser_range_max_m", &s.gaussian.range_max_m, 0.1, 1000.0, true);
  v.integer("ray_stride", &s.simplified.rays.ray_stride, 1, 1000, true);
  v.integer("max_beams", &s.simplified.rays.max_beams, 0, 100000, true);
  v.flag("interpolate", &s.simplified.rays.interpolate, true);
  v.real("l_occ", &s.mapper.l_occ, 0.0, 1000.0, true);
  v.real("l_free", &s.mapper.l_free, -1000.0, 0.0, true);
  v.real("protect_log_odds", &s.mapper.protect_log_odds, 0.0, 1000.0, false);
  v.real("l_occ_range_m", &s.mapper.l_occ_range_m, 0.0, 1000.0, false);
  v.real("map_update_min_dist_m", &s.map_update_min_dist_m, 0.0, 100.0, true);
  v.real("map_update_min_angle_rad", &s.map_update_min_angle_rad, 0.0, 10.0, true);
}

// Sets parameters from text values (a YAML file's scalars, --set key=value, or a
// dynamic_reconfigure Config converted to text). Unknown keys, unparsable values and values
// outside their range fail with a message naming the key; with live_only, start-up keys fail
// too. Returns false with *error at the first problem (*o may then be partly updated).
bool setParamsFromText(const std::map<std::string, std::string>& values, bool live_only,
                       SlamNodeOptions* o, std::string* error);

// Reads a flat YAML file of `key: value` lines (comments and blank lines allowed, no nesting)
// into *values. False with *error naming the file and line on a syntax problem.
bool readFlatYaml(const std::string& path, std::map<std::string, std::string>* values,
                  std::string* error);

// Every parameter as text (for the runner's metrics.json), in table order.
std::map<std::string, std::string> paramsAsText(SlamNodeOptions o);

}  // namespace mbot_slam
