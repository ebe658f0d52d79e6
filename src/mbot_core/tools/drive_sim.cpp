// Offline drive of one path: the mbot_core simulator with the firmware core in the loop (as
// mbot_sim runs it: ticks, IMU and battery in, duties out, every 10 ms), the motion controller
// on a pose sampled from the ground truth, and the drive-quality metrics of the result. No ROS,
// deterministic, much faster than real time: for tuning the controller.
//
//   drive_sim [--controller polar|pursuit] [--lookahead M] [--integral-gain G] [--rate HZ]
//             [--pose-rate HZ] [--pose-delay S]
//             [--pose-noise M] [--pose-noise-yaw RAD] [--max-speed M/S] [--seed N]
//             [--start X,Y,YAW] [--heading YAW] [--trace FILE] X,Y X,Y ...
//
// The path is the waypoints given (the first is usually the start). The controller runs at
// --rate (default 20 Hz, motion_controller.yaml's control_rate_hz) on the true pose plus an error
// drawn anew at --pose-rate (default 8 Hz: the map pose is odometry at 100 Hz composed with
// SLAM's map -> odom correction, which changes once a scan; 0 = every control step) and held in
// between, uniform in +- --pose-noise m / --pose-noise-yaw rad (default 0.003 m / 0.005 rad, the
// order of the particle cloud's spread measured in motion_controller.yaml). --pose-delay S (default
// 0) gives the controller the true pose of S seconds before (tf's latency on a loaded computer).
// Commands go to the firmware as VEL_CMD frames (its cascade: feed- forward + wheel PID), with a
// TIMESYNC every 0.5 s. The world is an empty 20 x 20 m floor centred on the start. The other
// controller options are MotionControllerOptions' defaults with motion_controller.yaml's tolerances
// (goal 0.01 m / 0.03 rad, waypoints 0.10 m).
//
// Prints the drive quality as JSON (drive_quality's fields plus goal_error_m, reached); exit code
// 0 when the goal was reached, 1 when not (60 s of simulated time), 2 on a usage error.
// --trace FILE writes "t x y theta v w" of the truth and command every control step.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "mbot/app.h"
#include "mbot/protocol.h"
#include "mbot_core/common/occupancy_map.h"
#include "mbot_core/navigation/drive_quality.h"
#include "mbot_core/navigation/motion_controller.h"
#include "mbot_core/sim/firmware_inputs.h"
#include "mbot_core/sim/simulator.h"

namespace {

namespace nav = mbot::navigation;

int usage(const std::string& msg) {
  std::fprintf(
      stderr,
      "%s\nusage: drive_sim [--controller polar|pursuit] [--lookahead M] "
      "[--integral-gain G] [--rate HZ] "
      "[--pose-rate HZ] [--pose-delay S] [--pose-noise M] [--pose-noise-yaw RAD] [--max-speed M/S] "
      "[--seed N] [--start X,Y,YAW] [--heading YAW] [--trace FILE] X,Y X,Y ...\n",
      msg.c_str());
  return 2;
}

bool parseNumbers(const std::string& s, std::vector<double>* out) {
  out->clear();
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (end == item.c_str() || *end != '\0' || !std::isfinite(v)) return false;
    out->push_back(v);
  }
  return true;
}

void send(mbot_app_t* app, uint16_t topic, const void* payload, uint16_t len, uint64_t now_us) {
  uint8_t frame[MBOT_MAX_FRAME];
  const int n = mbot_encode_frame(topic, payload, len, frame, sizeof(frame));
  if (n > 0) mbot_app_receive(app, frame, static_cast<size_t>(n), now_us);
}

}  // namespace

int main(int argc, char** argv) {
  nav::MotionControllerOptions o;
  o.mode = nav::ControllerMode::kPursuit;
  o.waypoint_tolerance_m = 0.10;
  o.goal_position_tolerance_m = 0.01;
  o.goal_heading_tolerance_rad = 0.03;
  double rate_hz = 20.0, pose_rate_hz = 8.0, noise_m = 0.003, noise_yaw = 0.005, delay_s = 0.0;
  uint64_t seed = 1;
  mbot::geometry::Pose2D start{0.0, 0.0, 0.0};
  bool have_start = false;
  nav::Path path;
  std::string trace_file;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](double* out) {
      if (i + 1 >= argc) return false;
      char* end = nullptr;
      *out = std::strtod(argv[++i], &end);
      return *end == '\0' && std::isfinite(*out);
    };
    double v = 0.0;
    std::vector<double> xs;
    if (a == "--controller") {
      if (i + 1 >= argc || !nav::parseControllerMode(argv[++i], &o.mode)) {
        return usage("--controller: polar or pursuit");
      }
    } else if (a == "--lookahead") {
      if (!value(&o.lookahead_m)) return usage("bad --lookahead");
    } else if (a == "--integral-gain") {
      if (!value(&o.lateral_integral_gain)) return usage("bad --integral-gain");
    } else if (a == "--rate") {
      if (!value(&rate_hz) || rate_hz <= 0.0) return usage("bad --rate");
    } else if (a == "--pose-rate") {
      if (!value(&pose_rate_hz) || pose_rate_hz < 0.0) return usage("bad --pose-rate");
    } else if (a == "--pose-delay") {
      if (!value(&delay_s) || !(delay_s >= 0.0 && delay_s <= 5.0)) {
        return usage("bad --pose-delay (0..5 s)");
      }
    } else if (a == "--pose-noise") {
      if (!value(&noise_m) || noise_m < 0.0) return usage("bad --pose-noise");
    } else if (a == "--pose-noise-yaw") {
      if (!value(&noise_yaw) || noise_yaw < 0.0) return usage("bad --pose-noise-yaw");
    } else if (a == "--max-speed") {
      if (!value(&o.max_linear_speed_m_s)) return usage("bad --max-speed");
    } else if (a == "--seed") {
      if (!value(&v) || v < 0.0) return usage("bad --seed");
      seed = static_cast<uint64_t>(v);
    } else if (a == "--heading") {
      if (!value(&v)) return usage("bad --heading");
      path.final_heading_rad = v;
    } else if (a == "--start") {
      if (i + 1 >= argc || !parseNumbers(argv[++i], &xs) || xs.size() != 3) {
        return usage("bad --start");
      }
      start = {xs[0], xs[1], xs[2]};
      have_start = true;
    } else if (a == "--trace") {
      if (i + 1 >= argc) return usage("bad --trace");
      trace_file = argv[++i];
    } else if (parseNumbers(a, &xs) && xs.size() == 2) {
      path.waypoints.push_back({xs[0], xs[1]});
    } else {
      return usage("unknown argument " + a);
    }
  }
  if (path.waypoints.empty()) return usage("no path");
  if (!have_start) start = {path.waypoints[0].x, path.waypoints[0].y, 0.0};
  const std::string bad = o.validate("");
  if (!bad.empty()) return usage(bad);

  // An empty floor around the start.
  mbot::common::OccupancyMap map;
  map.resolution_m = 0.05;
  map.width = map.height = 400;
  map.origin_x_m = start.x - 10.0;
  map.origin_y_m = start.y - 10.0;
  map.cells.assign(static_cast<size_t>(map.width) * map.height, 0);
  mbot::sim::SimulatorOptions so;
  so.seed = seed;
  so.initial_pose = start;
  std::string error;
  auto sim = mbot::sim::Simulator::create(so, mbot::sim::World(map), &error);
  if (!sim) return usage("simulator: " + error);

  // The firmware, with mbot_sim.yaml's FRAM calibration (the seed's BOT 107, not the true
  // motors: a robot calibrated once).
  mbot_app_config_t config;
  mbot_app_default_config(&config);
  mbot_params_t params;
  mbot_params_default(&params);
  const float slope_pos[2] = {0.061115f, 0.061115f}, itrcpt_pos[2] = {0.0993f, 0.0868f};
  const float slope_neg[2] = {0.059206f, 0.061115f}, itrcpt_neg[2] = {-0.1055f, -0.0854f};
  for (int k = 0; k < 2; ++k) {
    params.motor_polarity[k] = 1;
    params.encoder_polarity[k] = 1;
    params.slope_pos[k] = slope_pos[k];
    params.itrcpt_pos[k] = itrcpt_pos[k];
    params.slope_neg[k] = slope_neg[k];
    params.itrcpt_neg[k] = itrcpt_neg[k];
  }
  static mbot_app_t app;  // large; not on the stack
  if (mbot_app_init(&app, &config, &params) != MBOT_OK) return usage("firmware init failed");
  mbot_app_set_host_connected(&app, 1);

  nav::MotionController controller(o);
  controller.setPath(path);
  std::mt19937_64 rng(seed * 7919u + 17u);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::ofstream trace;
  if (!trace_file.empty()) trace.open(trace_file);

  const double fw_dt = config.control_period_s;
  const double ctrl_dt = 1.0 / rate_hz;
  double next_sync = 0.0, next_ctrl = 0.0, next_pose = 0.0, next_record = 0.0;
  mbot::geometry::Pose2D measured = start;
  mbot::geometry::Pose2D pose_error{0.0, 0.0, 0.0};
  std::vector<nav::StampedPose> driven;
  std::deque<std::pair<double, mbot::geometry::Pose2D>> history;  // (t, truth), for --pose-delay
  bool reached = false;
  uint8_t tx[MBOT_APP_TX_MAX];
  for (int step = 0; sim->time() < 60.0; ++step) {
    const double t = step * fw_dt;
    const uint64_t now_us = static_cast<uint64_t>(std::llround(t * 1e6));
    if (t >= next_sync - 1e-9) {
      const mbot_timestamp_t ts{static_cast<int64_t>(now_us)};
      send(&app, MBOT_TOPIC_TIMESYNC, &ts, sizeof(ts), now_us);
      next_sync += 0.5;
    }
    const mbot::geometry::Pose2D truth = sim->truePose();
    history.push_back({t, truth});
    while (history.size() > 1 && history[1].first <= t - delay_s + 1e-9) history.pop_front();
    const mbot::geometry::Pose2D seen = history.front().second;  // the truth delay_s ago
    if (t >= next_record - 1e-9) {
      driven.push_back({t, truth.x, truth.y, truth.theta});
      next_record += 0.02;
    }
    if (t >= next_ctrl - 1e-9) {
      if (pose_rate_hz <= 0.0 || t >= next_pose - 1e-9) {
        pose_error = {noise_m * unit(rng), noise_m * unit(rng), noise_yaw * unit(rng)};
        if (pose_rate_hz > 0.0) next_pose += 1.0 / pose_rate_hz;
      }
      measured = {seen.x + pose_error.x, seen.y + pose_error.y, seen.theta + pose_error.theta};
      const nav::ControlCommand cmd = controller.update(measured, ctrl_dt);
      const mbot_twist2d_t tw{static_cast<int64_t>(now_us), static_cast<float>(cmd.v_m_s), 0.0f,
                              static_cast<float>(cmd.w_rad_s)};
      send(&app, MBOT_TOPIC_VEL_CMD, &tw, sizeof(tw), now_us);
      if (trace) {
        trace << t << " " << truth.x << " " << truth.y << " " << truth.theta << " " << cmd.v_m_s
              << " " << cmd.w_rad_s << "\n";
      }
      next_ctrl += ctrl_dt;
      if (cmd.status == nav::ControllerStatus::kGoalReached && cmd.v_m_s == 0.0 &&
          cmd.w_rad_s == 0.0) {
        reached = true;
        driven.push_back({t, truth.x, truth.y, truth.theta});
        break;
      }
    }
    const mbot_app_inputs_t in = mbot::sim::firmwareInputs(*sim, now_us);
    mbot_app_outputs_t out{};
    mbot_app_step(&app, &in, &out, tx, sizeof(tx));
    sim->setDuty(out.duty[0], out.duty[1]);
    sim->runUntil(t + fw_dt);
  }
  // The robot settles (coasting after the last command) before the goal error is taken.
  sim->runUntil(sim->time() + 1.0);
  const mbot::geometry::Pose2D end = sim->truePose();

  std::vector<nav::PlanPoint> plan;
  for (const nav::Waypoint& w : path.waypoints) plan.push_back({w.x, w.y});
  if (plan.size() == 1) plan.insert(plan.begin(), nav::PlanPoint{start.x, start.y});
  const nav::DriveQuality q = nav::measureDriveQuality(plan, driven, nav::DriveQualityOptions{});
  std::printf(
      "{\"controller\": \"%s\", \"lookahead_m\": %.3f, \"reached\": %s, \"time_s\": %.2f, "
      "\"goal_error_m\": %.4f, \"planned_length_m\": %.4f, \"driven_length_m\": %.4f, "
      "\"length_ratio\": %.4f, \"scored_length_m\": %.3f, \"lateral_rms_m\": %.5f, "
      "\"lateral_max_m\": %.5f, \"side_changes\": %d}\n",
      nav::toString(o.mode), o.lookahead_m, reached ? "true" : "false", q.time_s,
      std::hypot(end.x - path.waypoints.back().x, end.y - path.waypoints.back().y),
      q.planned_length_m, q.driven_length_m, q.length_ratio, q.scored_length_m, q.lateral_rms_m,
      q.lateral_max_m, q.side_changes);
  return reached ? 0 : 1;
}
