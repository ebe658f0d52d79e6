#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "mbot_core/geometry/angles.h"
#include "mbot_core/navigation/motion_controller.h"

namespace mbot::navigation {
namespace {

using geometry::Pose2D;

TEST(NavigationStability, TableVGainsAreStable) {
  const PolarGains table_v;  // defaults: k_d 3.0, k_alpha 50, k_beta -10
  EXPECT_DOUBLE_EQ(table_v.k_rho, 3.0);
  EXPECT_DOUBLE_EQ(table_v.k_alpha, 50.0);
  EXPECT_DOUBLE_EQ(table_v.k_beta, -10.0);
  EXPECT_EQ(checkStrongStability(table_v), "");
  EXPECT_EQ(MotionControllerOptions{}.validate(""), "");
}

TEST(NavigationStability, EachViolatedInequalityNamesItself) {
  // (1) only: k_rho <= 0 (the third still holds: 50 - 16.67 + 0.64 > 0).
  std::string e = checkStrongStability(PolarGains{-1.0, 50.0, -10.0});
  EXPECT_NE(e.find("(1) k_rho > 0"), std::string::npos) << e;
  EXPECT_NE(e.find("k_rho = -1"), std::string::npos) << e;
  EXPECT_EQ(e.find("(2)"), std::string::npos) << e;
  EXPECT_EQ(e.find("(3)"), std::string::npos) << e;

  // (2) only: k_beta >= 0.
  e = checkStrongStability(PolarGains{3.0, 50.0, 1.0});
  EXPECT_NE(e.find("(2) k_beta < 0"), std::string::npos) << e;
  EXPECT_NE(e.find("k_beta = 1"), std::string::npos) << e;
  EXPECT_EQ(e.find("(1)"), std::string::npos) << e;
  EXPECT_EQ(e.find("(3)"), std::string::npos) << e;

  // (3) only: 10 + 5/3 (-10) - 2/pi 3 = -8.58 < 0.
  e = checkStrongStability(PolarGains{3.0, 10.0, -10.0});
  EXPECT_NE(e.find("(3) k_alpha + 5/3 k_beta - 2/pi k_rho > 0"), std::string::npos) << e;
  EXPECT_NE(e.find("= -8.57"), std::string::npos) << e;
  EXPECT_EQ(e.find("(1)"), std::string::npos) << e;
  EXPECT_EQ(e.find("(2)"), std::string::npos) << e;

  // Boundary: exactly zero is not "> 0".
  const double k_alpha_zero = -5.0 / 3.0 * -10.0 + 2.0 / M_PI * 3.0;
  e = checkStrongStability(PolarGains{3.0, k_alpha_zero - 1e-9, -10.0});
  EXPECT_NE(e.find("(3)"), std::string::npos) << e;
  EXPECT_EQ(checkStrongStability(PolarGains{3.0, k_alpha_zero + 1e-6, -10.0}), "");

  // All three at once, and non-finite gains.
  e = checkStrongStability(PolarGains{0.0, 0.0, 0.0});
  EXPECT_NE(e.find("(1)"), std::string::npos) << e;
  EXPECT_NE(e.find("(2)"), std::string::npos) << e;
  EXPECT_NE(e.find("(3)"), std::string::npos) << e;
  EXPECT_NE(checkStrongStability(PolarGains{NAN, 50.0, -10.0}), "");
}

TEST(NavigationMotionController, RefusesUnstableGainsAndBadLimits) {
  MotionControllerOptions o;
  o.gains = PolarGains{3.0, 10.0, -10.0};
  try {
    MotionController c(o);
    FAIL() << "unstable gains accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gains: Eq. 5 (3)"), std::string::npos) << e.what();
  }
  MotionControllerOptions limits;
  limits.max_linear_speed_m_s = 0.0;
  limits.turn_in_place_exit_rad = 1.0;  // > enter
  const std::string err = limits.validate("controller.");
  EXPECT_NE(err.find("controller.max_linear_speed_m_s"), std::string::npos) << err;
  EXPECT_NE(err.find("controller.turn_in_place_exit_rad"), std::string::npos) << err;
  EXPECT_THROW(MotionController{limits}, std::invalid_argument);
}

TEST(NavigationMotionController, PolarStateMatchesFigure2) {
  // Robot at the origin facing +y, target at (1, 1) with heading 0.
  const PolarState s = toPolar(Pose2D{0.0, 0.0, M_PI / 2}, 1.0, 1.0, 0.0);
  EXPECT_NEAR(s.rho, std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(s.alpha, -M_PI / 4, 1e-12);  // target direction is 45 deg right of the heading
  EXPECT_NEAR(s.beta, -M_PI / 4, 1e-12);   // final heading 0 is 45 deg right of that direction
}

// Kinematic unicycle with exact arc integration, and every limit checked at every step.
struct SimOutcome {
  Pose2D pose;
  bool reached = false;
  int steps = 0;
  double travelled_m = 0.0;
  double max_corridor_error_m = 0.0;
  double arrival_heading_error_rad = -1.0;  // |final heading - theta| when the position was reached
};

Pose2D integrate(const Pose2D& p, double v, double w, double dt) {
  Pose2D n = p;
  if (std::abs(w) < 1e-9) {
    n.x += v * dt * std::cos(p.theta);
    n.y += v * dt * std::sin(p.theta);
  } else {
    n.x += v / w * (std::sin(p.theta + w * dt) - std::sin(p.theta));
    n.y -= v / w * (std::cos(p.theta + w * dt) - std::cos(p.theta));
  }
  n.theta = geometry::wrapAngle(p.theta + w * dt);
  return n;
}

double distanceToPolyline(const std::vector<Waypoint>& wps, double x, double y) {
  double best = std::hypot(x - wps[0].x, y - wps[0].y);
  for (size_t i = 0; i + 1 < wps.size(); ++i) {
    const double ax = wps[i].x, ay = wps[i].y, bx = wps[i + 1].x, by = wps[i + 1].y;
    const double l2 = (bx - ax) * (bx - ax) + (by - ay) * (by - ay);
    double t = l2 > 0 ? ((x - ax) * (bx - ax) + (y - ay) * (by - ay)) / l2 : 0.0;
    t = std::min(1.0, std::max(0.0, t));
    best = std::min(best, std::hypot(x - (ax + t * (bx - ax)), y - (ay + t * (by - ay))));
  }
  return best;
}

SimOutcome simulate(MotionController* c, Pose2D pose, double dt, double max_time_s,
                    const std::vector<Waypoint>* corridor = nullptr) {
  const MotionControllerOptions& o = c->options();
  SimOutcome out;
  double last_v = 0.0, last_w = 0.0;
  const double eps = 1e-9;
  for (out.steps = 0; out.steps * dt < max_time_s; ++out.steps) {
    const ControlCommand cmd = c->update(pose, dt);
    EXPECT_NE(cmd.status, ControllerStatus::kInvalidInput);
    EXPECT_GE(cmd.v_m_s, 0.0);  // forward only
    EXPECT_LE(cmd.v_m_s, o.max_linear_speed_m_s + eps);
    EXPECT_LE(std::abs(cmd.w_rad_s), o.max_angular_speed_rad_s + eps);
    EXPECT_LE(std::abs(cmd.v_m_s - last_v), o.max_linear_accel_m_s2 * dt + eps);
    EXPECT_LE(std::abs(cmd.w_rad_s - last_w), o.max_angular_accel_rad_s2 * dt + eps);
    EXPECT_GE(cmd.progress, 0.0);
    EXPECT_LE(cmd.progress, 1.0);
    if (cmd.status == ControllerStatus::kTurningInPlace ||
        cmd.status == ControllerStatus::kTurningToFinalHeading) {
      // Turning in place asks for v = 0; a robot still moving brakes at the limit.
      EXPECT_LE(cmd.v_m_s, std::max(0.0, last_v - o.max_linear_accel_m_s2 * dt) + eps);
    }
    last_v = cmd.v_m_s;
    last_w = cmd.w_rad_s;
    if (out.arrival_heading_error_rad < 0.0 &&
        (cmd.status == ControllerStatus::kTurningToFinalHeading ||
         cmd.status == ControllerStatus::kGoalReached)) {
      out.arrival_heading_error_rad = std::abs(cmd.polar.beta);
    }
    if (cmd.status == ControllerStatus::kGoalReached && cmd.v_m_s == 0.0 && cmd.w_rad_s == 0.0) {
      out.reached = true;
      break;
    }
    const Pose2D next = integrate(pose, cmd.v_m_s, cmd.w_rad_s, dt);
    out.travelled_m += std::hypot(next.x - pose.x, next.y - pose.y);
    pose = next;
    if (corridor) {
      out.max_corridor_error_m =
          std::max(out.max_corridor_error_m, distanceToPolyline(*corridor, pose.x, pose.y));
    }
  }
  out.pose = pose;
  return out;
}

TEST(NavigationMotionController, ReachesGoalPoseFromManyStartPoses) {
  const MotionControllerOptions o;
  const double dt = 0.05;  // 20 Hz, as the node runs it
  int cases = 0;
  int total_steps = 0;
  double arrival_error_sum = 0.0;
  double initial_beta_sum = 0.0;
  double max_arrival_error = 0.0;
  for (double x : {-1.5, -0.6, 0.0, 0.7, 1.6}) {
    for (double y : {-1.2, 0.0, 0.9}) {
      for (int k = 0; k < 8; ++k) {
        const Pose2D start{x, y, -M_PI + k * M_PI / 4 + 0.1};
        for (bool with_heading : {true, false}) {
          MotionController c(o);
          Path path;
          path.waypoints = {Waypoint{0.3, 0.2}};
          if (with_heading) path.final_heading_rad = 0.5;
          ASSERT_TRUE(c.setPath(path));
          const SimOutcome r = simulate(&c, start, dt, 60.0);
          const double straight = std::hypot(0.3 - x, 0.2 - y);
          SCOPED_TRACE(::testing::Message() << "start (" << start.x << ", " << start.y << ", "
                                            << start.theta << ") heading " << with_heading);
          ASSERT_TRUE(r.reached) << "not reached after " << r.steps << " steps, at (" << r.pose.x
                                 << ", " << r.pose.y << ", " << r.pose.theta << ")";
          // A little coasting after the tolerance is crossed is allowed.
          EXPECT_LT(std::hypot(r.pose.x - 0.3, r.pose.y - 0.2), o.goal_position_tolerance_m + 0.01);
          if (with_heading) {
            EXPECT_LT(std::abs(geometry::angleDiff(0.5, r.pose.theta)),
                      o.goal_heading_tolerance_rad + 0.02);
          }
          // No oscillation blow-up: the route stays short compared with the straight line.
          EXPECT_LT(r.travelled_m, 2.0 * straight + 0.5);
          if (with_heading) {
            ASSERT_GE(r.arrival_heading_error_rad, 0.0);
            arrival_error_sum += r.arrival_heading_error_rad;
            initial_beta_sum += std::abs(toPolar(start, 0.3, 0.2, 0.5).beta);
            max_arrival_error = std::max(max_arrival_error, r.arrival_heading_error_rad);
          }
          total_steps += r.steps;
          ++cases;
        }
      }
    }
  }
  EXPECT_GE(cases, 200);
  // The beta term of Eq. 4 turns the approach towards the final heading: on arrival the heading
  // error is well below the initial |beta| (with Table V's k_alpha / k_beta ratio it decays
  // roughly as rho^0.2, so only partly; the final turn in place does the rest). With the sign of
  // the beta term flipped this mean is larger than the initial one.
  EXPECT_LT(arrival_error_sum, 0.7 * initial_beta_sum);
  printf("cases %d mean steps %.1f mean arrival heading error %.3f max %.3f initial %.3f\n", cases,
         double(total_steps) / cases, arrival_error_sum / (cases / 2), max_arrival_error,
         initial_beta_sum / (cases / 2));
}

TEST(NavigationMotionController, ReachesGoalAtOtherControlRates) {
  for (double dt : {0.01, 0.02, 0.1}) {
    for (ControllerMode mode : {ControllerMode::kPolar, ControllerMode::kPursuit}) {
      SCOPED_TRACE(toString(mode));
      MotionControllerOptions o;
      o.mode = mode;
      MotionController c(o);
      Path path;
      path.waypoints = {Waypoint{0.0, 0.0}, Waypoint{1.0, -0.5}};
      path.final_heading_rad = M_PI;
      ASSERT_TRUE(c.setPath(path));
      const SimOutcome r = simulate(&c, Pose2D{0.0, 0.0, 2.0}, dt, 60.0);
      EXPECT_TRUE(r.reached) << "dt " << dt << " steps " << r.steps;
      EXPECT_LT(std::hypot(r.pose.x - 1.0, r.pose.y + 0.5), 0.04) << "dt " << dt;
      EXPECT_LT(std::abs(geometry::angleDiff(M_PI, r.pose.theta)), 0.07) << "dt " << dt;
    }
  }
}

TEST(NavigationMotionController, FollowsLShapedPathWithinCorridor) {
  MotionController c(MotionControllerOptions{});
  Path path;
  path.waypoints = {Waypoint{0.0, 0.0}, Waypoint{0.5, 0.0}, Waypoint{1.0, 0.0}, Waypoint{1.5, 0.0},
                    Waypoint{1.5, 0.5}, Waypoint{1.5, 1.0}, Waypoint{1.5, 1.5}};
  ASSERT_TRUE(c.setPath(path));
  // Start slightly off the path and misaligned.
  const SimOutcome r = simulate(&c, Pose2D{0.0, 0.03, 0.2}, 0.05, 60.0, &path.waypoints);
  ASSERT_TRUE(r.reached);
  EXPECT_LT(std::hypot(r.pose.x - 1.5, r.pose.y - 1.5), 0.04);
  EXPECT_LT(r.max_corridor_error_m, 0.08);
  EXPECT_LT(r.travelled_m, 3.3);
  // Intermediate waypoints are passed without stopping: the straight leg is driven at full speed.
  MotionController c2(MotionControllerOptions{});
  ASSERT_TRUE(c2.setPath(path));
  Pose2D pose{0.0, 0.0, 0.0};
  double max_v_near_wp1 = 0.0;
  for (int i = 0; i < 400; ++i) {
    const ControlCommand cmd = c2.update(pose, 0.05);
    if (std::abs(pose.x - 0.5) < 0.05 && std::abs(pose.y) < 0.05) {
      max_v_near_wp1 = std::max(max_v_near_wp1, cmd.v_m_s);
    }
    pose = integrate(pose, cmd.v_m_s, cmd.w_rad_s, 0.05);
  }
  EXPECT_GT(max_v_near_wp1, 0.2);
}

TEST(NavigationMotionController, TurnsInPlaceWhenTargetIsBehind) {
  const MotionControllerOptions o;
  MotionController c(o);
  Path path;
  path.waypoints = {Waypoint{-1.0, 0.1}};
  ASSERT_TRUE(c.setPath(path));
  Pose2D pose{0.0, 0.0, 0.0};
  ControlCommand cmd = c.update(pose, 0.05);
  EXPECT_EQ(cmd.status, ControllerStatus::kTurningInPlace);
  EXPECT_EQ(cmd.v_m_s, 0.0);
  EXPECT_GT(cmd.w_rad_s, 0.0);  // target is at +174 deg: turn CCW
  EXPECT_NEAR(cmd.w_rad_s, o.max_angular_accel_rad_s2 * 0.05, 1e-12);  // from rest
  int turning_steps = 0;
  while (cmd.status == ControllerStatus::kTurningInPlace && turning_steps < 400) {
    pose = integrate(pose, cmd.v_m_s, cmd.w_rad_s, 0.05);
    cmd = c.update(pose, 0.05);
    ++turning_steps;
  }
  EXPECT_EQ(cmd.status, ControllerStatus::kDriving);
  EXPECT_LT(turning_steps, 60);
  EXPECT_EQ(pose.x, 0.0);  // no translation while turning
  EXPECT_EQ(pose.y, 0.0);
  const double heading_error = geometry::angleDiff(std::atan2(0.1, -1.0), pose.theta);
  EXPECT_LT(std::abs(heading_error), o.turn_in_place_exit_rad);
}

TEST(NavigationMotionController, StatusIdleInvalidAndClear) {
  MotionController c(MotionControllerOptions{});
  ControlCommand cmd = c.update(Pose2D{}, 0.05);
  EXPECT_EQ(cmd.status, ControllerStatus::kIdle);
  EXPECT_EQ(cmd.v_m_s, 0.0);
  Path bad;
  bad.waypoints = {Waypoint{NAN, 0.0}};
  EXPECT_FALSE(c.setPath(bad));
  EXPECT_FALSE(c.hasPath());
  Path path;
  path.waypoints = {Waypoint{2.0, 0.0}};
  ASSERT_TRUE(c.setPath(path));
  EXPECT_EQ(c.update(Pose2D{NAN, 0.0, 0.0}, 0.05).status, ControllerStatus::kInvalidInput);
  EXPECT_EQ(c.update(Pose2D{}, 0.0).status, ControllerStatus::kInvalidInput);
  Pose2D pose;
  for (int i = 0; i < 20; ++i) {
    pose = integrate(pose, cmd.v_m_s, cmd.w_rad_s, 0.05);
    cmd = c.update(pose, 0.05);
  }
  EXPECT_EQ(cmd.status, ControllerStatus::kDriving);
  EXPECT_EQ(cmd.target_index, 0);
  EXPECT_GT(cmd.progress, 0.0);
  EXPECT_LT(cmd.progress, 1.0);
  EXPECT_NEAR(cmd.distance_to_goal_m, 2.0 - pose.x, 0.01);
  // Clearing ramps down at the acceleration limit instead of a step to zero.
  c.clear();
  const double v_before = cmd.v_m_s;
  cmd = c.update(pose, 0.05);
  EXPECT_EQ(cmd.status, ControllerStatus::kIdle);
  EXPECT_NEAR(cmd.v_m_s, std::max(0.0, v_before - 0.5 * 0.05), 1e-12);
  c.reset();
  EXPECT_EQ(c.update(pose, 0.05).v_m_s, 0.0);
  // resetCommand keeps the path: it drives on from standstill at the acceleration limit.
  ASSERT_TRUE(c.setPath(path));
  for (int i = 0; i < 10; ++i) cmd = c.update(pose, 0.05);
  ASSERT_GT(cmd.v_m_s, 0.05 * 0.5);
  c.resetCommand();
  EXPECT_TRUE(c.hasPath());
  cmd = c.update(pose, 0.05);
  EXPECT_EQ(cmd.status, ControllerStatus::kDriving);
  EXPECT_NEAR(cmd.v_m_s, 0.5 * 0.05, 1e-9);
}

MotionControllerOptions pursuitOptions() {
  MotionControllerOptions o;
  o.mode = ControllerMode::kPursuit;
  return o;
}

TEST(NavigationPursuit, ModeNamesAndOptionChecks) {
  ControllerMode m = ControllerMode::kPolar;
  EXPECT_TRUE(parseControllerMode("pursuit", &m));
  EXPECT_EQ(m, ControllerMode::kPursuit);
  EXPECT_STREQ(toString(m), "pursuit");
  EXPECT_TRUE(parseControllerMode("polar", &m));
  EXPECT_EQ(m, ControllerMode::kPolar);
  EXPECT_FALSE(parseControllerMode("Pursuit", &m));
  EXPECT_FALSE(parseControllerMode("", &m));
  EXPECT_EQ(m, ControllerMode::kPolar);
  EXPECT_EQ(MotionControllerOptions{}.mode, ControllerMode::kPolar);  // the seed's by default
  EXPECT_EQ(pursuitOptions().validate(), "");

  MotionControllerOptions o = pursuitOptions();
  o.lookahead_m = 0.0;
  o.corner_tolerance_m = NAN;
  o.align_tolerance_rad = o.turn_in_place_enter_rad;
  const std::string e = o.validate("c/");
  EXPECT_NE(e.find("c/lookahead_m"), std::string::npos) << e;
  EXPECT_NE(e.find("c/corner_tolerance_m"), std::string::npos) << e;
  EXPECT_NE(e.find("c/align_tolerance_rad"), std::string::npos) << e;
  // Pursuit keeps the Eq. 5 check.
  o = pursuitOptions();
  o.gains = PolarGains{3.0, 10.0, -10.0};
  EXPECT_NE(o.validate().find("Eq. 5 (3)"), std::string::npos);
  EXPECT_THROW(MotionController{o}, std::invalid_argument);
}

// Signed lateral offset of (x, y) from the line y = 0 driven towards +x.
TEST(NavigationPursuit, ConvergesOntoAStraightLineWithoutOvershoot) {
  for (double e0 : {0.05, -0.03, 0.01}) {
    SCOPED_TRACE(e0);
    MotionController c(pursuitOptions());
    Path path;
    path.waypoints = {Waypoint{0.0, 0.0}, Waypoint{3.0, 0.0}};
    ASSERT_TRUE(c.setPath(path));
    Pose2D pose{0.0, e0, 0.0};
    double overshoot = 0.0;
    double late_max = 0.0;
    int side_changes = 0;
    double last_e = e0;
    for (int i = 0; i < 1000; ++i) {
      const ControlCommand cmd = c.update(pose, 0.05);
      if (c.goalReached() && cmd.v_m_s == 0.0 && cmd.w_rad_s == 0.0) break;
      pose = integrate(pose, cmd.v_m_s, cmd.w_rad_s, 0.05);
      overshoot = std::max(overshoot, -pose.y * (e0 > 0 ? 1.0 : -1.0));
      if (pose.x > 1.5) late_max = std::max(late_max, std::abs(pose.y));
      if (std::abs(pose.y) > 0.001 && (pose.y > 0) != (last_e > 0)) {
        ++side_changes;
        last_e = pose.y;
      }
    }
    EXPECT_TRUE(c.goalReached());
    // Damping ~0.7: a few percent; within 1 cm of the line the integral adds a little (2 mm).
    EXPECT_LT(overshoot, std::max(0.1 * std::abs(e0), 0.002));
    EXPECT_LE(side_changes, 1);
    EXPECT_LT(late_max, 0.001);  // on the line after 1.5 m (errors decay as exp(-s / L))
    // Pursuit's goal: within the tolerance and at most half of it short along the path.
    EXPECT_LT(std::hypot(pose.x - 3.0, pose.y),
              0.5 * pursuitOptions().goal_position_tolerance_m + 0.002);
  }
}

TEST(NavigationPursuit, StopsAndTurnsAtSharpCornersAndDrivesTheLine) {
  MotionController c(pursuitOptions());
  Path path;
  // The same L as the seed's test (with its intermediate points) and a final heading.
  path.waypoints = {Waypoint{0.0, 0.0}, Waypoint{0.5, 0.0}, Waypoint{1.0, 0.0}, Waypoint{1.5, 0.0},
                    Waypoint{1.5, 0.5}, Waypoint{1.5, 1.0}, Waypoint{1.5, 1.5}};
  path.final_heading_rad = M_PI;
  ASSERT_TRUE(c.setPath(path));
  const SimOutcome r = simulate(&c, Pose2D{0.0, 0.03, 0.2}, 0.05, 60.0, &path.waypoints);
  ASSERT_TRUE(r.reached);
  EXPECT_LT(std::hypot(r.pose.x - 1.5, r.pose.y - 1.5), 0.02);
  EXPECT_LT(std::abs(geometry::angleDiff(M_PI, r.pose.theta)), 0.05);
  // The seed's law allows 8 cm and 3.3 m here; pursuit stays on the line and drives its length.
  EXPECT_LT(r.max_corridor_error_m, 0.035);  // the start offset, nothing more
  EXPECT_LT(r.travelled_m, 3.0 * 1.01);

  // At the corner it stops (turns in place) and passes the intermediate points at speed.
  MotionController c2(pursuitOptions());
  ASSERT_TRUE(c2.setPath(path));
  Pose2D pose{0.0, 0.0, 0.0};
  double max_v_near_wp1 = 0.0;
  bool turned_at_corner = false;
  double corner_gap = 1.0;
  for (int i = 0; i < 600 && !c2.goalReached(); ++i) {
    const ControlCommand cmd = c2.update(pose, 0.05);
    if (std::abs(pose.x - 0.5) < 0.05 && std::abs(pose.y) < 0.05) {
      max_v_near_wp1 = std::max(max_v_near_wp1, cmd.v_m_s);
    }
    if (cmd.status == ControllerStatus::kTurningInPlace) {
      turned_at_corner = true;
      corner_gap = std::min(corner_gap, std::hypot(pose.x - 1.5, pose.y));
      EXPECT_GE(cmd.target_index, 4);  // the corner is passed: the next waypoint is ahead
    }
    pose = integrate(pose, cmd.v_m_s, cmd.w_rad_s, 0.05);
  }
  EXPECT_TRUE(c2.goalReached());
  EXPECT_GT(max_v_near_wp1, 0.2);
  EXPECT_TRUE(turned_at_corner);
  EXPECT_LT(corner_gap, 0.015);
}

TEST(NavigationPursuit, RoundsShallowCornersWithoutStopping) {
  MotionController c(pursuitOptions());
  Path path;
  const double turn = 0.4;  // rad, below turn_in_place_enter_rad
  path.waypoints = {Waypoint{0.0, 0.0}, Waypoint{1.0, 0.0},
                    Waypoint{1.0 + std::cos(turn), std::sin(turn)}};
  ASSERT_TRUE(c.setPath(path));
  Pose2D pose{0.0, 0.0, 0.0};
  double min_v_near_corner = 1.0;
  for (int i = 0; i < 600 && !c.goalReached(); ++i) {
    const ControlCommand cmd = c.update(pose, 0.05);
    EXPECT_NE(cmd.status, ControllerStatus::kTurningInPlace);
    if (std::hypot(pose.x - 1.0, pose.y) < 0.05)
      min_v_near_corner = std::min(min_v_near_corner, cmd.v_m_s);
    pose = integrate(pose, cmd.v_m_s, cmd.w_rad_s, 0.05);
  }
  EXPECT_TRUE(c.goalReached());
  EXPECT_GT(min_v_near_corner, 0.15);
}

// corner_stop_rad above a right angle: the L's corner is rounded at speed (no turn in place),
// cutting it by no more than a few centimetres; at the default the robot stops there.
TEST(NavigationPursuit, CornerStopRadDecidesWhichCornersAreRounded) {
  Path path;
  path.waypoints = {Waypoint{0.0, 0.0}, Waypoint{1.5, 0.0}, Waypoint{1.5, 1.5}};
  for (const double stop_rad : {0.87, 1.75}) {
    SCOPED_TRACE(stop_rad);
    MotionControllerOptions o = pursuitOptions();
    o.corner_stop_rad = stop_rad;
    MotionController c(o);
    ASSERT_TRUE(c.setPath(path));
    Pose2D pose{0.0, 0.0, 0.0};
    bool turned = false;
    double min_v_near_corner = 1.0;
    double max_error = 0.0;
    for (int i = 0; i < 600 && !c.goalReached(); ++i) {
      const ControlCommand cmd = c.update(pose, 0.05);
      if (i > 5 && cmd.status == ControllerStatus::kTurningInPlace) turned = true;
      if (std::hypot(pose.x - 1.5, pose.y) < 0.15) {
        min_v_near_corner = std::min(min_v_near_corner, cmd.v_m_s);
      }
      pose = integrate(pose, cmd.v_m_s, cmd.w_rad_s, 0.05);
      max_error = std::max(max_error, distanceToPolyline(path.waypoints, pose.x, pose.y));
    }
    EXPECT_TRUE(c.goalReached());
    if (stop_rad < M_PI / 2) {
      EXPECT_TRUE(turned);
      EXPECT_LT(min_v_near_corner, 0.01);
      EXPECT_LT(max_error, 0.01);
    } else {
      EXPECT_FALSE(turned);
      EXPECT_GT(min_v_near_corner, 0.1);
      EXPECT_LT(max_error, 0.1);
    }
  }
  MotionControllerOptions o = pursuitOptions();
  o.corner_stop_rad = 0.0;
  EXPECT_NE(o.validate("c/").find("c/corner_stop_rad"), std::string::npos);
  o.corner_stop_rad = 3.5;
  EXPECT_NE(o.validate("c/").find("c/corner_stop_rad"), std::string::npos);
}

// A robot that is not the kinematic model: the pose comes at 10 Hz, 60 ms late, with 2 mm / 5 mrad
// noise, and the wheels reach the commanded twist through a 60 ms first-order lag (the firmware's
// filtered wheel PID). The seed's law at Table V gains is compared on the same run.
struct LaggedRun {
  double lateral_rms_m = 0.0;
  double lateral_max_m = 0.0;
  int side_changes = 0;
  bool reached = false;
};

LaggedRun laggedRun(const MotionControllerOptions& o, uint32_t seed) {
  MotionController c(o);
  Path path;
  path.waypoints = {Waypoint{0.0, 0.0}, Waypoint{2.5, 0.0}};
  EXPECT_TRUE(c.setPath(path));
  const double dt = 0.05;
  const double sub = 0.005;
  Pose2D truth{0.0, 0.004, 0.02};
  std::vector<Pose2D> history;
  uint32_t state = seed;
  auto noise = [&]() {  // uniform in [-1, 1], a fixed LCG so the test is deterministic
    state = state * 1664525u + 1013904223u;
    return (state >> 8) / double(1u << 23) - 1.0;
  };
  Pose2D measured = truth;
  double v = 0.0, w = 0.0;
  LaggedRun out;
  double sum = 0.0;
  int n = 0;
  int side = 0;
  for (int i = 0; i < 1200 && !c.goalReached(); ++i) {
    if (i % 2 == 0 && history.size() >= 1) {  // 10 Hz, 60 ms (about one control step) late
      const Pose2D& late = history[history.size() > 12 ? history.size() - 12 : 0];
      measured =
          Pose2D{late.x + 0.002 * noise(), late.y + 0.002 * noise(), late.theta + 0.005 * noise()};
    }
    const ControlCommand cmd = c.update(measured, dt);
    for (int k = 0; k < 10; ++k) {
      v += (cmd.v_m_s - v) * sub / 0.06;
      w += (cmd.w_rad_s - w) * sub / 0.06;
      truth = integrate(truth, v, w, sub);
      history.push_back(truth);
    }
    if (truth.x > 0.3 && truth.x < 2.2) {
      sum += truth.y * truth.y;
      ++n;
      out.lateral_max_m = std::max(out.lateral_max_m, std::abs(truth.y));
      const int s = truth.y > 0.003 ? 1 : truth.y < -0.003 ? -1 : 0;
      if (s != 0 && side != 0 && s != side) ++out.side_changes;
      if (s != 0) side = s;
    }
  }
  out.reached = c.goalReached();
  out.lateral_rms_m = n > 0 ? std::sqrt(sum / n) : 0.0;
  return out;
}

TEST(NavigationPursuit, DrivesStraightWithALaggedNoisyPose) {
  for (uint32_t seed : {1u, 2u, 3u}) {
    const LaggedRun p = laggedRun(pursuitOptions(), seed);
    const LaggedRun seed_law = laggedRun(MotionControllerOptions{}, seed);
    printf(
        "seed %u: pursuit lateral RMS %.2f mm max %.2f mm side changes %d | polar %.2f mm max "
        "%.2f mm side changes %d\n",
        seed, 1e3 * p.lateral_rms_m, 1e3 * p.lateral_max_m, p.side_changes,
        1e3 * seed_law.lateral_rms_m, 1e3 * seed_law.lateral_max_m, seed_law.side_changes);
    EXPECT_TRUE(p.reached);
    EXPECT_LT(p.lateral_rms_m, 0.005);
    EXPECT_LT(p.lateral_max_m, 0.01);
    EXPECT_LE(p.side_changes, 1);
  }
}

}  // namespace
}  // namespace mbot::navigation
