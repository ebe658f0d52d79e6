#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "mbot_core/common/log_odds_grid.h"
#include "mbot_core/navigation/exploration.h"
#include "mbot_core/navigation/motion_controller.h"
#include "mbot_core/planning/astar_planner.h"
#include "mbot_core/planning/obstacle_distance_grid.h"
#include "mbot_core/planning/path_simplifier.h"
#include "mbot_core/sim/world.h"
#include "mbot_core/slam/mapper.h"

namespace mbot::navigation {
namespace {

using common::OccupancyMap;
using geometry::Pose2D;

// Rows written top (highest row) first: '.' free, '#' occupied, '?' unknown.
OccupancyMap makeMap(const std::vector<std::string>& rows, double res = 0.1) {
  OccupancyMap m;
  m.height = static_cast<int>(rows.size());
  m.width = static_cast<int>(rows[0].size());
  m.resolution_m = res;
  m.cells.assign(static_cast<size_t>(m.width) * m.height, common::kUnknownCell);
  for (int i = 0; i < m.height; ++i) {
    const int row = m.height - 1 - i;
    for (int col = 0; col < m.width; ++col) {
      const char ch = rows[i][col];
      m.cells[static_cast<size_t>(row) * m.width + col] =
          ch == '.' ? common::kFreeCell
                    : (ch == '#' ? common::kOccupiedCell : common::kUnknownCell);
    }
  }
  return m;
}

// A 3 m x 0.5 m corridor (0.1 m cells) open to unknown space at both ends: one frontier at
// col 1 (x 0.15), one at col 28 (x 2.85). With the default 0.1 m clearance only the middle row
// is navigable; the targets are the cells 0.5 m inside: (0.65, 0.25) and (2.35, 0.25).
// `left` / `right` replace the end columns (e.g. "#" closes that end, "??" moves it inwards).
OccupancyMap corridor(const std::string& left = "?", const std::string& right = "?") {
  const int inner = 30 - static_cast<int>(left.size()) - static_cast<int>(right.size());
  const std::string wall(30, '#');
  const std::string mid = left + std::string(inner, '.') + right;
  return makeMap({wall, mid, mid, mid, wall});
}

// A closed room (no unknown cell reachable).
OccupancyMap closedRoom() {
  const std::string wall(12, '#');
  const std::string mid = "#" + std::string(10, '.') + "#";
  return makeMap({wall, mid, mid, mid, mid, wall});
}

const Pose2D kRobot{0.85, 0.25, 0.3};  // col 8, middle row
constexpr double kLeftX = 0.65;
constexpr double kRightX = 2.35;
// Fallback targets: the navigable cell nearest each frontier's middle cell.
constexpr double kLeftMidX = 0.25;
constexpr double kRightMidX = 2.75;
constexpr double kTargetY = 0.25;

// A fake planner: succeeds unless `fails(x, y)`, counts the calls.
struct FakePlanner {
  std::function<bool(double, double)> fails = [](double, double) { return false; };
  bool transient = false;
  int calls = 0;
  std::vector<std::pair<double, double>> asked;
  PlanFunction fn() {
    return [this](double x, double y) {
      ++calls;
      asked.emplace_back(x, y);
      PlanCheck c;
      c.ok = !fails(x, y);
      c.length_m = c.ok ? std::hypot(x - kRobot.x, y - kRobot.y) : 0.0;
      c.message = c.ok ? "" : "unreachable";
      c.transient = !c.ok && transient;
      return c;
    };
  }
};

bool nearPoint(double x, double y, double ex, double ey) {
  return std::hypot(x - ex, y - ey) < 1e-6;
}

TEST(NavigationExplorerOptions, ValidateNamesTheField) {
  EXPECT_EQ(ExplorerOptions{}.validate(), "");
  ExplorerOptions o;
  o.blacklist_radius_m = -1.0;
  EXPECT_NE(o.validate("ex.").find("ex.blacklist_radius_m"), std::string::npos);
  o = ExplorerOptions{};
  o.max_plan_attempts = 0;
  EXPECT_NE(o.validate().find("max_plan_attempts"), std::string::npos);
  o = ExplorerOptions{};
  o.goal_timeout_s = 0.0;
  EXPECT_NE(o.validate().find("goal_timeout_s"), std::string::npos);
  o.goal_timeout_s = NAN;
  EXPECT_NE(o.validate().find("goal_timeout_s"), std::string::npos);
  o = ExplorerOptions{};
  o.home_tolerance_m = -0.1;
  EXPECT_NE(o.validate().find("home_tolerance_m"), std::string::npos);
  o = ExplorerOptions{};
  o.goal_reached_radius_m = -0.1;
  EXPECT_NE(o.validate().find("goal_reached_radius_m"), std::string::npos);
  o = ExplorerOptions{};
  o.goal_frontier_seen_fraction = 1.5;
  EXPECT_NE(o.validate().find("goal_frontier_seen_fraction"), std::string::npos);
  o.goal_frontier_seen_fraction = NAN;
  EXPECT_NE(o.validate().find("goal_frontier_seen_fraction"), std::string::npos);
  o = ExplorerOptions{};
  o.frontier.target_radius_m = 0.0;
  EXPECT_NE(o.validate("ex.").find("ex.frontier.target_radius_m"), std::string::npos);
  EXPECT_THROW(FrontierExplorer{o}, std::invalid_argument);
  EXPECT_NO_THROW(FrontierExplorer{ExplorerOptions{}});
}

TEST(NavigationExplorer, StateNames) {
  EXPECT_STREQ(toString(ExplorerState::kWaitingForMap), "waiting_for_map");
  EXPECT_STREQ(toString(ExplorerState::kExploring), "exploring");
  EXPECT_STREQ(toString(ExplorerState::kReturningHome), "returning_home");
  EXPECT_STREQ(toString(ExplorerState::kDone), "done");
  EXPECT_STREQ(toString(ExplorerState::kFailed), "failed");
  EXPECT_STREQ(toString(GoalFeedback::kReached), "reached");
}

TEST(NavigationExplorer, PicksNearestFrontierAndKeepsItWhileItMovesALittle) {
  FrontierExplorer ex{ExplorerOptions{}};
  EXPECT_EQ(ex.state(), ExplorerState::kWaitingForMap);
  FakePlanner planner;
  ExplorerStep s = ex.update(corridor(), kRobot, GoalFeedback::kNone, 0.0, planner.fn());
  EXPECT_EQ(s.state, ExplorerState::kExploring);
  ASSERT_TRUE(s.new_goal) << s.message;
  EXPECT_TRUE(s.has_goal);
  EXPECT_FALSE(s.stop);
  EXPECT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, kLeftX, kTargetY)) << s.goal_x_m;
  EXPECT_FALSE(s.goal_yaw_rad.has_value());
  EXPECT_EQ(s.plan_attempts, 1);
  EXPECT_EQ(planner.calls, 1);
  EXPECT_EQ(s.frontiers.frontiers.size(), 2u);
  EXPECT_EQ(s.blacklisted, 0);

  // Same map, goal active: nothing new, no planning.
  s = ex.update(corridor(), kRobot, GoalFeedback::kActive, 0.5, planner.fn());
  EXPECT_FALSE(s.new_goal);
  EXPECT_FALSE(s.stop);
  EXPECT_TRUE(s.has_goal);
  EXPECT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, kLeftX, kTargetY));
  EXPECT_EQ(planner.calls, 1);

  // The robot moved closer and the frontier receded by a cell (now at x 0.25, its target moved
  // to 0.75): the goal is kept, no replanning (no thrashing).
  const Pose2D closer{0.75, 0.25, 0.0};
  s = ex.update(corridor("??"), closer, GoalFeedback::kActive, 1.0, planner.fn());
  EXPECT_FALSE(s.new_goal) << s.message;
  EXPECT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, kLeftX, kTargetY));
  EXPECT_EQ(planner.calls, 1);
  EXPECT_EQ(s.state, ExplorerState::kExploring);
}

TEST(NavigationExplorer, VanishedFrontierSwitchesGoalWithoutBlacklisting) {
  FrontierExplorer ex{ExplorerOptions{}};
  FakePlanner planner;
  ExplorerStep s = ex.update(corridor(), kRobot, GoalFeedback::kNone, 0.0, planner.fn());
  ASSERT_TRUE(s.new_goal);
  // The left end turns out to be a wall: that frontier is gone, the right one is chosen.
  s = ex.update(corridor("#"), kRobot, GoalFeedback::kActive, 0.5, planner.fn());
  ASSERT_TRUE(s.new_goal) << s.message;
  EXPECT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, kRightX, kTargetY)) << s.goal_x_m;
  EXPECT_EQ(s.blacklisted, 0);
  EXPECT_NE(s.message.find("explored"), std::string::npos) << s.message;
}

TEST(NavigationExplorer, GoalWithinReachedRadiusCountsAsReached) {
  ExplorerOptions o;
  o.goal_reached_radius_m = 0.15;
  FrontierExplorer ex{o};
  FakePlanner planner;
  ExplorerStep s = ex.update(corridor(), kRobot, GoalFeedback::kNone, 0.0, planner.fn());
  ASSERT_TRUE(s.new_goal);
  ASSERT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, kLeftX, kTargetY));
  // 0.2 m away (0.85 -> 0.65 was 0.2 m at the start): not yet.
  s = ex.update(corridor(), Pose2D{0.82, 0.25, 0.0}, GoalFeedback::kActive, 0.5, planner.fn());
  EXPECT_FALSE(s.new_goal) << s.message;
  EXPECT_EQ(s.blacklisted, 0);
  // 0.1 m away: dropped without the controller's feedback and not blacklisted (its frontier is
  // still there); the next goal follows at once (no stop). The left target is now at the
  // robot: the left frontier's middle is chosen.
  s = ex.update(corridor(), Pose2D{0.75, 0.25, 0.0}, GoalFeedback::kActive, 1.0, planner.fn());
  EXPECT_TRUE(s.new_goal) << s.message;
  EXPECT_FALSE(s.stop);
  EXPECT_EQ(s.blacklisted, 0);
  EXPECT_NE(s.message.find("goal_reached_radius_m"), std::string::npos) << s.message;
  EXPECT_FALSE(nearPoint(s.goal_x_m, s.goal_y_m, kLeftX, kTargetY));
}

TEST(NavigationExplorer, GoalWithinToleranceIsReachedAndBlacklisted) {
  ExplorerOptions o;
  o.goal_tolerance_m = 0.05;
  FrontierExplorer ex{o};
  FakePlanner planner;
  ExplorerStep s = ex.update(corridor(), kRobot, GoalFeedback::kNone, 0.0, planner.fn());
  ASSERT_TRUE(s.new_goal);
  ASSERT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, kLeftX, kTargetY));
  const double gx = s.goal_x_m, gy = s.goal_y_m;
  // 0.08 m short: still driving.
  s = ex.update(corridor(), Pose2D{gx + 0.08, gy, 0.0}, GoalFeedback::kActive, 0.5, planner.fn());
  EXPECT_FALSE(s.new_goal) << s.message;
  EXPECT_EQ(s.blacklisted, 0);
  // 0.04 m short, the controller still creeping: reached, as if it had said so (blacklisted),
  // and the next goal follows.
  s = ex.update(corridor(), Pose2D{gx + 0.04, gy, 0.0}, GoalFeedback::kActive, 1.0, planner.fn());
  EXPECT_TRUE(s.new_goal) << s.message;
  EXPECT_EQ(s.blacklisted, 1);
  EXPECT_NE(s.message.find("goal_tolerance_m"), std::string::npos) << s.message;
  EXPECT_FALSE(nearPoint(s.goal_x_m, s.goal_y_m, gx, gy));
  o.goal_tolerance_m = -0.01;
  EXPECT_NE(o.validate().find("goal_tolerance_m"), std::string::npos);
}

TEST(NavigationExplorer, ARobotThatStandsStillGivesUpTheGoalAfterProgressTimeout) {
  ExplorerOptions o;
  o.progress_timeout_s = 10.0;
  FrontierExplorer ex{o};
  FakePlanner planner;
  ExplorerStep s = ex.update(corridor(), kRobot, GoalFeedback::kNone, 0.0, planner.fn());
  ASSERT_TRUE(s.new_goal);
  const double gx = s.goal_x_m, gy = s.goal_y_m;
  // Moving, even away from the goal (a path round a wall), in 3 cm steps: every second one adds
  // up to progress (the last at 20 s).
  Pose2D p = kRobot;
  for (int i = 1; i <= 20; ++i) {
    p.x += 0.03;
    s = ex.update(corridor(), p, GoalFeedback::kActive, 1.0 * i, planner.fn());
    ASSERT_FALSE(s.new_goal) << i << ": " << s.message;
    ASSERT_FALSE(s.no_progress);
  }
  EXPECT_EQ(s.blacklisted, 0);
  // Then it stands (turning on the spot, 2 cm of noise) for 10 s: still the goal...
  for (int i = 1; i <= 10; ++i) {
    const Pose2D still{p.x + (i % 2 ? 0.02 : 0.0), p.y, 0.3 * i};
    s = ex.update(corridor(), still, GoalFeedback::kActive, 20.0 + i, planner.fn());
    ASSERT_FALSE(s.new_goal) << i << ": " << s.message;
  }
  // ... and 0.5 s later it is given up (blacklisted) and the next goal chosen.
  s = ex.update(corridor(), p, GoalFeedback::kActive, 30.5, planner.fn());
  EXPECT_TRUE(s.no_progress) << s.message;
  EXPECT_TRUE(s.new_goal) << s.message;
  EXPECT_EQ(s.blacklisted, 1);
  EXPECT_NE(s.message.find("progress_timeout_s"), std::string::npos) << s.message;
  ASSERT_EQ(ex.blacklist().size(), 1u);
  EXPECT_TRUE(nearPoint(ex.blacklist()[0].x_m, ex.blacklist()[0].y_m, gx, gy));
  EXPECT_EQ(ex.blacklist()[0].reason, "no progress");
  // Off (0): the same standing only ends with goal_timeout_s.
  FrontierExplorer off{ExplorerOptions{}};
  s = off.update(corridor(), kRobot, GoalFeedback::kNone, 0.0, planner.fn());
  s = off.update(corridor(), kRobot, GoalFeedback::kActive, 40.0, planner.fn());
  EXPECT_FALSE(s.new_goal) << s.message;
  o.progress_timeout_s = -1.0;
  EXPECT_NE(o.validate().find("progress_timeout_s"), std::string::npos);
}

TEST(NavigationExplorer, MiddleFirstAimsAtTheFrontiersMiddleThenItsNearestPoint) {
  ExplorerOptions o;
  o.middle_first = true;
  FrontierExplorer ex{o};
  FakePlanner planner;
  // The left frontier's middle first, not the detector's target (0.65, 0.25) nearer the robot.
  ExplorerStep s = ex.update(corridor(), kRobot, GoalFeedback::kNone, 0.0, planner.fn());
  ASSERT_TRUE(s.new_goal) << s.message;
  EXPECT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, kLeftMidX, kTargetY)) << s.goal_x_m;
  EXPECT_NE(s.message.find("middle of frontier"), std::string::npos) << s.message;
  // Its middle cannot be planned: blacklisted, and the usable cell nearest the middle is next,
  // 0.3 m from it, just outside blacklist_radius_m (0.25 m).
  planner.fails = [](double x, double) { return std::abs(x - kLeftMidX) < 1e-6; };
  FrontierExplorer ex2{o};
  s = ex2.update(corridor(), kRobot, GoalFeedback::kNone, 0.0, planner.fn());
  ASSERT_TRUE(s.new_goal) << s.message;
  EXPECT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, kLeftMidX + 0.3, kTargetY)) << s.message;
  // Without the option the detector's target comes first, as before.
  FrontierExplorer off{ExplorerOptions{}};
  planner.fails = [](double, double) { return false; };
  s = off.update(corridor(), kRobot, GoalFeedback::kNone, 0.0, planner.fn());
  EXPECT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, kLeftX, kTargetY)) << s.goal_x_m;
}

TEST(NavigationExplorer, AGoalIsDroppedByReachedRadiusOnlyOnce) {
  ExplorerOptions o;
  o.goal_reached_radius_m = 0.2;
  FrontierExplorer ex{o};
  FakePlanner planner;
  ExplorerStep s = ex.update(corridor("#"), kRobot, GoalFeedback::kNone, 0.0, planner.fn());
  ASSERT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, kRightX, kTargetY)) << s.goal_x_m;
  const Pose2D near_right{2.2, 0.25, 0.0};
  s = ex.update(corridor("#"), near_right, GoalFeedback::kActive, 1.0, planner.fn());
  ASSERT_TRUE(s.new_goal) << s.message;  // dropped near (2.35, 0.25); the middle is next
  EXPECT_FALSE(nearPoint(s.goal_x_m, s.goal_y_m, kRightX, kTargetY));
  // That goal fails; back at the start the right target is chosen again...
  s = ex.update(corridor("#"), kRobot, GoalFeedback::kFailed, 2.0, planner.fn());
  ASSERT_TRUE(s.new_goal) << s.message;
  ASSERT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, kRightX, kTargetY)) << s.goal_x_m;
  // ... and is not dropped near it a second time: it takes the controller's kReached.
  s = ex.update(corridor("#"), near_right, GoalFeedback::kActive, 3.0, planner.fn());
  EXPECT_FALSE(s.new_goal) << s.message;
  EXPECT_EQ(s.blacklisted, 1);
  s = ex.update(corridor("#"), near_right, GoalFeedback::kReached, 4.0, planner.fn());
  EXPECT_EQ(s.blacklisted, 2);
}

TEST(NavigationExplorer, CandidatesWithinReachedRadiusComeLast) {
  ExplorerOptions o;
  o.goal_reached_radius_m = 0.25;  // the left target is 0.2 m from the robot, the right 1.5 m
  FrontierExplorer ex{o};
  FakePlanner planner;
  const ExplorerStep s = ex.update(corridor(), kRobot, GoalFeedback::kNone, 0.0, planner.fn());
  ASSERT_TRUE(s.new_goal) << s.message;
  EXPECT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, kRightX, kTargetY)) << s.goal_x_m;
}

TEST(NavigationExplorer, GoalGivenWithinReachedRadiusNeedsTheControllersFeedback) {
  ExplorerOptions o;
  o.goal_reached_radius_m = 0.25;
  FrontierExplorer ex{o};
  FakePlanner planner;
  // The left end is closed: the right target, 0.2 m away, is the only candidate.
  const Pose2D near_right{2.15, 0.25, 0.0};
  ExplorerStep s = ex.update(corridor("#"), near_right, GoalFeedback::kNone, 0.0, planner.fn());
  ASSERT_TRUE(s.new_goal);
  ASSERT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, kRightX, kTargetY)) << s.goal_x_m;
  s = ex.update(corridor("#"), near_right, GoalFeedback::kActive, 0.5, planner.fn());
  EXPECT_FALSE(s.new_goal) << s.message;
  EXPECT_FALSE(s.stop);
  EXPECT_EQ(s.blacklisted, 0);
  s = ex.update(corridor("#"), near_right, GoalFeedback::kReached, 1.0, planner.fn());
  EXPECT_EQ(s.blacklisted, 1);
  EXPECT_NE(s.message.find("reached"), std::string::npos) << s.message;
}

TEST(NavigationExplorer, GoalIsDroppedOnceItsFrontierIsSeen) {
  // The left end (col 0) turns out free and a side opening shows above cols 0-2: the goal's
  // frontier (col 1, rows 1-3) is 2/3 seen, a new frontier (row 3, cols 0-2) lies within reach
  // of the goal. The vanish rule keeps the goal; the seen rule (at <= 2/3) drops it.
  const std::string mid = "." + std::string(28, '.') + "?";
  const OccupancyMap later =
      makeMap({"???" + std::string(27, '#'), mid, mid, mid, std::string(30, '#')});
  for (const double fraction : {0.0, 0.9, 0.6}) {
    SCOPED_TRACE("goal_frontier_seen_fraction " + std::to_string(fraction));
    ExplorerOptions o;
    o.goal_frontier_seen_fraction = fraction;
    FrontierExplorer ex{o};
    FakePlanner planner;
    ExplorerStep s = ex.update(corridor(), kRobot, GoalFeedback::kNone, 0.0, planner.fn());
    ASSERT_TRUE(s.new_goal);
    ASSERT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, kLeftX, kTargetY));
    s = ex.update(later, kRobot, GoalFeedback::kActive, 0.5, planner.fn());
    EXPECT_EQ(s.blacklisted, 0);
    if (fraction == 0.6) {
      EXPECT_TRUE(s.new_goal) << s.message;
      EXPECT_NE(s.message.find("seen"), std::string::npos) << s.message;
    } else {
      EXPECT_FALSE(s.new_goal) << s.message;
      EXPECT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, kLeftX, kTargetY));
    }
  }
  // A frontier cell that is unknown again is not seen.
  ExplorerOptions o;
  o.goal_frontier_seen_fraction = 0.1;
  FrontierExplorer ex{o};
  FakePlanner planner;
  ExplorerStep s = ex.update(corridor(), kRobot, GoalFeedback::kNone, 0.0, planner.fn());
  ASSERT_TRUE(s.new_goal);
  s = ex.update(corridor("??"), kRobot, GoalFeedback::kActive, 0.5, planner.fn());
  EXPECT_FALSE(s.new_goal) << s.message;
}

TEST(NavigationExplorer, PlanCandidatesTakesTheShortestPlan) {
  // The left frontier is nearer by centroid but 10 m away by path (behind a wall, say).
  int calls = 0;
  const PlanFunction plan = [&calls](double x, double y) {
    ++calls;
    PlanCheck c;
    c.ok = true;
    c.length_m = x < 1.0 ? 10.0 : std::hypot(x - kRobot.x, y - kRobot.y);
    return c;
  };
  for (const int k : {1, 2, 5}) {
    SCOPED_TRACE("plan_candidates " + std::to_string(k));
    ExplorerOptions o;
    o.plan_candidates = k;
    FrontierExplorer ex{o};
    calls = 0;
    const ExplorerStep s = ex.update(corridor(), kRobot, GoalFeedback::kNone, 0.0, plan);
    ASSERT_TRUE(s.new_goal) << s.message;
    EXPECT_EQ(calls, k == 1 ? 1 : 2);  // two frontiers, one candidate each
    EXPECT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, k == 1 ? kLeftX : kRightX, kTargetY))
        << s.goal_x_m;
    EXPECT_DOUBLE_EQ(s.goal_plan_length_m, k == 1 ? 10.0 : kRightX - kRobot.x);
    EXPECT_EQ(s.blacklisted, 0);
  }
  ExplorerOptions o;
  o.plan_candidates = 0;
  EXPECT_NE(o.validate().find("plan_candidates"), std::string::npos);
}

TEST(NavigationExplorer, TurnCostPrefersTheFrontierAhead) {
  // Left frontier: centroid 0.7 m away, its target behind a robot facing +x; right: 2 m ahead.
  for (const double cost : {0.0, 1.0}) {
    for (const double heading : {0.0, M_PI}) {
      SCOPED_TRACE("turn_cost_m_per_rad " + std::to_string(cost) + ", heading " +
                   std::to_string(heading));
      ExplorerOptions o;
      o.turn_cost_m_per_rad = cost;
      FrontierExplorer ex{o};
      FakePlanner planner;
      const Pose2D robot{kRobot.x, kRobot.y, heading};
      const ExplorerStep s = ex.update(corridor(), robot, GoalFeedback::kNone, 0.0, planner.fn());
      ASSERT_TRUE(s.new_goal) << s.message;
      // 0.7 + 1 m/rad x pi > 2.0 + 0: ahead wins only when turning costs and the left is behind.
      const bool right = cost > 0.0 && heading == 0.0;
      EXPECT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, right ? kRightX : kLeftX, kTargetY))
          << s.goal_x_m;
    }
  }
  ExplorerOptions o;
  o.turn_cost_m_per_rad = -0.1;
  EXPECT_NE(o.validate().find("turn_cost_m_per_rad"), std::string::npos);
  o.turn_cost_m_per_rad = NAN;
  EXPECT_NE(o.validate().find("turn_cost_m_per_rad"), std::string::npos);
}

// A 5 m corridor (0.1 m cells) open at both ends, with a branch going up at x 2.0-2.3 that ends
// in unknown space. Targets: left (0.55, 0.25), right (4.35, 0.25), the branch's (2.25, 0.25).
OccupancyMap corridorWithBranch() {
  std::string top(50, '#');
  std::string branch(50, '#');
  for (int col = 20; col <= 22; ++col) {
    top[col] = '?';
    branch[col] = '.';
  }
  const std::string mid = "?" + std::string(48, '.') + "?";
  return makeMap({top, branch, branch, branch, branch, mid, mid, mid, std::string(50, '#')});
}

TEST(NavigationExplorer, TourOrderVisitsTheFarSideFirstWhenThatIsShorterOverall) {
  // Robot at x 3.05: the branch's target is nearest (0.8 m), then the right end's (1.3 m), the
  // left's (2.5 m). Nearest first: branch, left, right = 0.8 + 1.7 + 3.8 = 6.3 m. The tour:
  // right, branch, left = 1.3 + 2.1 + 1.7 = 5.1 m.
  const OccupancyMap map = corridorWithBranch();
  const Pose2D robot{3.05, 0.25, 0.0};
  for (const FrontierOrder order : {FrontierOrder::kNearestCentroid, FrontierOrder::kTour}) {
    SCOPED_TRACE(toString(order));
    ExplorerOptions o;
    o.order = order;
    FrontierExplorer ex{o};
    FakePlanner planner;
    ExplorerStep s = ex.update(map, robot, GoalFeedback::kNone, 0.0, planner.fn());
    ASSERT_TRUE(s.new_goal) << s.message;
    ASSERT_EQ(s.frontiers.frontiers.size(), 3u);
    if (order == FrontierOrder::kTour) {
      EXPECT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, 4.35, 0.25)) << s.message;
      // The right end fails to plan: the tour from the robot over the two left is the branch
      // first (it is on the way), then the left end.
      planner.fails = [](double x, double) { return x > 4.0; };
      FrontierExplorer ex2{o};
      s = ex2.update(map, robot, GoalFeedback::kNone, 0.0, planner.fn());
      ASSERT_TRUE(s.new_goal) << s.message;
      EXPECT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, 2.25, 0.25)) << s.message;
    } else {
      EXPECT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, 2.25, 0.25)) << s.message;
    }
  }
  // Later legs weighted w: right, branch, left costs 1.3 + 3.8 w, branch, left, right 0.8 + 5.5 w
  // (the other orders more). w 0.5: 3.2 against 3.55 m, the right end; w 0.2: 2.06 against 1.9
  // m, the branch; w 0 is nearest by path first: the branch.
  for (const double weight : {0.0, 0.2, 0.5}) {
    SCOPED_TRACE("tour_later_weight " + std::to_string(weight));
    ExplorerOptions o;
    o.order = FrontierOrder::kTour;
    o.tour_later_weight = weight;
    FrontierExplorer ex{o};
    FakePlanner planner;
    const ExplorerStep s = ex.update(map, robot, GoalFeedback::kNone, 0.0, planner.fn());
    ASSERT_TRUE(s.new_goal) << s.message;
    const double x = weight == 0.5 ? 4.35 : 2.25;
    EXPECT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, x, 0.25)) << s.message;
  }
  ExplorerOptions bad;
  for (const double w : {-0.1, 1.5, static_cast<double>(NAN)}) {
    bad.tour_later_weight = w;
    EXPECT_NE(bad.validate().find("tour_later_weight"), std::string::npos) << w;
  }
  FrontierOrder parsed = FrontierOrder::kNearestCentroid;
  ASSERT_TRUE(parseFrontierOrder("tour", &parsed));
  EXPECT_EQ(parsed, FrontierOrder::kTour);
  EXPECT_FALSE(parseFrontierOrder("tsp", &parsed));
  EXPECT_EQ(parsed, FrontierOrder::kTour);
}

TEST(NavigationExplorer, UnplannableFrontierIsBlacklistedAndTheNextOneTried) {
  FrontierExplorer ex{ExplorerOptions{}};
  FakePlanner planner;
  planner.fails = [](double x, double) { return x < 0.7; };
  ExplorerStep s = ex.update(corridor(), kRobot, GoalFeedback::kNone, 0.0, planner.fn());
  ASSERT_TRUE(s.new_goal) << s.message;
  // Left target fails, then the left frontier's fallback (its middle), then the right one plans.
  EXPECT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, kRightX, kTargetY));
  EXPECT_EQ(s.plan_attempts, 3);
  EXPECT_EQ(s.blacklisted, 2);
  ASSERT_EQ(ex.blacklist().size(), 2u);
  EXPECT_TRUE(nearPoint(ex.blacklist()[0].x_m, ex.blacklist()[0].y_m, kLeftX, kTargetY));
  EXPECT_TRUE(nearPoint(ex.blacklist()[1].x_m, ex.blacklist()[1].y_m, kLeftMidX, kTargetY));
  EXPECT_NE(ex.blacklist()[0].reason.find("plan failed"), std::string::npos);

  // The right goal fails at the controller: blacklisted; its fallback is tried next.
  s = ex.update(corridor(), kRobot, GoalFeedback::kFailed, 1.0, planner.fn());
  EXPECT_EQ(s.blacklisted, 3);
  ASSERT_TRUE(s.new_goal) << s.message;
  EXPECT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, kRightMidX, kTargetY)) << s.goal_x_m;
  EXPECT_EQ(ex.blacklist()[2].reason, "goal failed");
  // That fails too: nothing left -> home.
  s = ex.update(corridor(), kRobot, GoalFeedback::kFailed, 2.0, planner.fn());
  EXPECT_EQ(s.blacklisted, 4);
  EXPECT_EQ(s.state, ExplorerState::kReturningHome) << s.message;
  ASSERT_TRUE(s.new_goal);
  EXPECT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, kRobot.x, kRobot.y));  // home = first pose
  ASSERT_TRUE(s.goal_yaw_rad.has_value());
  EXPECT_DOUBLE_EQ(*s.goal_yaw_rad, kRobot.theta);
  // The blacklisted left targets were planned once each.
  EXPECT_EQ(std::count_if(planner.asked.begin(), planner.asked.end(),
                          [](const auto& p) { return p.first < 0.7; }),
            2);
}

TEST(NavigationExplorer, TransientPlanFailureIsNotBlacklisted) {
  FrontierExplorer ex{ExplorerOptions{}};
  FakePlanner planner;
  planner.fails = [](double, double) { return true; };
  planner.transient = true;
  ExplorerStep s = ex.update(corridor(), kRobot, GoalFeedback::kNone, 0.0, planner.fn());
  EXPECT_FALSE(s.new_goal);
  EXPECT_EQ(s.state, ExplorerState::kExploring);
  EXPECT_EQ(s.blacklisted, 0);
  EXPECT_EQ(planner.calls, 1);
  EXPECT_NE(s.message.find("transient"), std::string::npos) << s.message;
  planner.transient = false;
  planner.fails = [](double, double) { return false; };
  s = ex.update(corridor(), kRobot, GoalFeedback::kNone, 0.5, planner.fn());
  ASSERT_TRUE(s.new_goal);
  EXPECT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, kLeftX, kTargetY));
}

TEST(NavigationExplorer, MaxPlanAttemptsEndsTheRound) {
  ExplorerOptions o;
  o.max_plan_attempts = 1;
  FrontierExplorer ex{o};
  FakePlanner planner;
  // Every frontier target fails; home (the robot's start) plans.
  planner.fails = [](double x, double y) { return !nearPoint(x, y, kRobot.x, kRobot.y); };
  ExplorerStep s = ex.update(corridor(), kRobot, GoalFeedback::kNone, 0.0, planner.fn());
  EXPECT_EQ(s.plan_attempts, 1);
  EXPECT_EQ(s.blacklisted, 1);
  EXPECT_FALSE(s.new_goal);
  EXPECT_FALSE(s.has_goal);
  EXPECT_EQ(s.state, ExplorerState::kExploring) << s.message;
  EXPECT_NE(s.message.find("this round"), std::string::npos) << s.message;
  // One frontier target per round: left, left middle, right, right middle; the round whose
  // failure leaves nothing goes home at once (one more attempt).
  for (int round = 2; round <= 3; ++round) {
    s = ex.update(corridor(), kRobot, GoalFeedback::kNone, round, planner.fn());
    EXPECT_EQ(s.plan_attempts, 1);
    EXPECT_EQ(s.blacklisted, round);
    EXPECT_EQ(s.state, ExplorerState::kExploring) << s.message;
  }
  s = ex.update(corridor(), kRobot, GoalFeedback::kNone, 4.0, planner.fn());
  EXPECT_EQ(s.blacklisted, 4);
  EXPECT_EQ(s.plan_attempts, 2);
  EXPECT_EQ(s.state, ExplorerState::kReturningHome) << s.message;
  EXPECT_TRUE(s.new_goal);
}

TEST(NavigationExplorer, GoalTimeoutBlacklists) {
  FrontierExplorer ex{ExplorerOptions{}};  // 60 s
  FakePlanner planner;
  ExplorerStep s = ex.update(corridor(), kRobot, GoalFeedback::kNone, 100.0, planner.fn());
  ASSERT_TRUE(s.new_goal);
  s = ex.update(corridor(), kRobot, GoalFeedback::kActive, 159.0, planner.fn());
  EXPECT_FALSE(s.new_goal);
  EXPECT_EQ(s.blacklisted, 0);
  s = ex.update(corridor(), kRobot, GoalFeedback::kActive, 160.5, planner.fn());
  ASSERT_TRUE(s.new_goal) << s.message;
  EXPECT_EQ(s.blacklisted, 1);
  EXPECT_EQ(ex.blacklist()[0].reason, "timed out");
  EXPECT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, kLeftMidX, kTargetY));
  EXPECT_NE(s.message.find("not reached within"), std::string::npos) << s.message;
}

TEST(NavigationExplorer, ReachedGoalsThenHomeThenDone) {
  FrontierExplorer ex{ExplorerOptions{}};
  const Pose2D home{0.55, 0.25, -1.0};
  ex.setHome(home);
  FakePlanner planner;
  ExplorerStep s = ex.update(corridor(), kRobot, GoalFeedback::kNone, 0.0, planner.fn());
  ASSERT_TRUE(s.new_goal);
  // Reached, but the frontier is still there (the sensor could not resolve it from there): the
  // target is "visited" and not chosen again; the frontier's middle is tried instead.
  const Pose2D at_left{kLeftX, kTargetY, 0.0};
  s = ex.update(corridor(), at_left, GoalFeedback::kReached, 5.0, planner.fn());
  ASSERT_TRUE(s.new_goal) << s.message;
  EXPECT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, kLeftMidX, kTargetY)) << s.goal_x_m;
  EXPECT_EQ(s.blacklisted, 1);
  EXPECT_EQ(ex.blacklist()[0].reason, "reached");
  EXPECT_NE(s.message.find("middle"), std::string::npos) << s.message;
  // Still there: the left frontier is given up, the right one is next.
  const Pose2D at_left_mid{kLeftMidX, kTargetY, 0.0};
  s = ex.update(corridor(), at_left_mid, GoalFeedback::kReached, 8.0, planner.fn());
  ASSERT_TRUE(s.new_goal) << s.message;
  EXPECT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, kRightX, kTargetY)) << s.goal_x_m;
  EXPECT_EQ(s.blacklisted, 2);
  // Driving past the left frontier again (its detector target is the robot's own cell then)
  // does not pull the robot back to it.
  s = ex.update(corridor(), Pose2D{0.45, kTargetY, 0.0}, GoalFeedback::kActive, 9.0, planner.fn());
  EXPECT_FALSE(s.new_goal) << s.message;
  // The right end is explored on the way and reached: only closed space is left -> home.
  const Pose2D at_right{kRightX, kTargetY, 0.0};
  s = ex.update(corridor("#", "#"), at_right, GoalFeedback::kReached, 15.0, planner.fn());
  EXPECT_EQ(s.state, ExplorerState::kReturningHome) << s.message;
  ASSERT_TRUE(s.new_goal);
  EXPECT_FALSE(s.stop);
  EXPECT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, home.x, home.y));
  ASSERT_TRUE(s.goal_yaw_rad.has_value());
  EXPECT_DOUBLE_EQ(*s.goal_yaw_rad, home.theta);
  // Driving home.
  s = ex.update(corridor("#", "#"), kRobot, GoalFeedback::kActive, 16.0, planner.fn());
  EXPECT_EQ(s.state, ExplorerState::kReturningHome);
  EXPECT_FALSE(s.new_goal);
  EXPECT_FALSE(s.stop);
  // Home reached -> done, stop.
  const Pose2D at_home{home.x + 0.02, home.y, home.theta};
  s = ex.update(corridor("#", "#"), at_home, GoalFeedback::kReached, 20.0, planner.fn());
  EXPECT_EQ(s.state, ExplorerState::kDone);
  EXPECT_TRUE(s.stop);
  EXPECT_FALSE(s.new_goal);
  EXPECT_NEAR(s.home_distance_m, 0.02, 1e-9);
  EXPECT_NE(s.message.find("done"), std::string::npos) << s.message;
  // Final: further updates only report it and plan nothing.
  const int calls = planner.calls;
  s = ex.update(corridor(), kRobot, GoalFeedback::kNone, 21.0, planner.fn());
  EXPECT_EQ(s.state, ExplorerState::kDone);
  EXPECT_FALSE(s.new_goal);
  EXPECT_EQ(planner.calls, calls);
  // reset() starts over.
  ex.reset();
  EXPECT_EQ(ex.state(), ExplorerState::kWaitingForMap);
  EXPECT_TRUE(ex.blacklist().empty());
  s = ex.update(corridor(), kRobot, GoalFeedback::kNone, 30.0, planner.fn());
  EXPECT_TRUE(s.new_goal);
  EXPECT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, kLeftX, kTargetY));
}

TEST(NavigationExplorer, ClosedSpaceWithoutReturnHomeIsDone) {
  ExplorerOptions o;
  o.return_home = false;
  FrontierExplorer ex{o};
  FakePlanner planner;
  const Pose2D robot{0.55, 0.35, 0.0};
  const ExplorerStep s = ex.update(closedRoom(), robot, GoalFeedback::kNone, 0.0, planner.fn());
  EXPECT_EQ(s.state, ExplorerState::kDone) << s.message;
  EXPECT_TRUE(s.stop);
  EXPECT_FALSE(s.new_goal);
  EXPECT_EQ(planner.calls, 0);
}

TEST(NavigationExplorer, NoFrontierMustHoldForFinishConfirmS) {
  ExplorerOptions o;
  o.return_home = false;
  o.finish_confirm_s = 1.0;
  FrontierExplorer ex{o};
  FakePlanner planner;
  const Pose2D robot{0.55, 0.35, 0.0};
  ExplorerStep s = ex.update(closedRoom(), robot, GoalFeedback::kNone, 0.0, planner.fn());
  EXPECT_EQ(s.state, ExplorerState::kExploring) << s.message;
  EXPECT_NE(s.message.find("confirming"), std::string::npos) << s.message;
  s = ex.update(closedRoom(), robot, GoalFeedback::kNone, 0.6, planner.fn());
  EXPECT_EQ(s.state, ExplorerState::kExploring) << s.message;
  // A frontier shows up again: the wait starts over.
  s = ex.update(corridor(), kRobot, GoalFeedback::kNone, 0.8, planner.fn());
  ASSERT_TRUE(s.new_goal) << s.message;
  s = ex.update(closedRoom(), robot, GoalFeedback::kActive, 1.2, planner.fn());
  EXPECT_EQ(s.state, ExplorerState::kExploring) << s.message;
  EXPECT_TRUE(s.stop);  // the goal's frontier is gone: the robot waits standing
  s = ex.update(closedRoom(), robot, GoalFeedback::kNone, 2.1, planner.fn());
  EXPECT_EQ(s.state, ExplorerState::kExploring) << s.message;
  s = ex.update(closedRoom(), robot, GoalFeedback::kNone, 2.2, planner.fn());
  EXPECT_EQ(s.state, ExplorerState::kDone) << s.message;
  EXPECT_EQ(planner.calls, 1);
  o.finish_confirm_s = -1.0;
  EXPECT_NE(o.validate().find("finish_confirm_s"), std::string::npos);
}

TEST(NavigationExplorer, UnplannableHomeFails) {
  FrontierExplorer ex{ExplorerOptions{}};
  FakePlanner planner;
  planner.fails = [](double, double) { return true; };
  const Pose2D robot{0.55, 0.35, 0.0};
  const ExplorerStep s = ex.update(closedRoom(), robot, GoalFeedback::kNone, 0.0, planner.fn());
  EXPECT_EQ(s.state, ExplorerState::kFailed);
  EXPECT_TRUE(s.stop);
  EXPECT_NE(s.message.find("home"), std::string::npos) << s.message;
  EXPECT_EQ(ex.state(), ExplorerState::kFailed);
}

TEST(NavigationExplorer, FailedHomeGoalIsReplannedThenFails) {
  ExplorerOptions o;
  o.max_plan_attempts = 2;
  FrontierExplorer ex{o};
  FakePlanner planner;
  const Pose2D robot{0.55, 0.35, 0.0};
  ExplorerStep s = ex.update(closedRoom(), robot, GoalFeedback::kNone, 0.0, planner.fn());
  ASSERT_EQ(s.state, ExplorerState::kReturningHome);
  EXPECT_TRUE(s.new_goal);
  s = ex.update(closedRoom(), robot, GoalFeedback::kFailed, 1.0, planner.fn());
  EXPECT_EQ(s.state, ExplorerState::kReturningHome) << s.message;
  EXPECT_TRUE(s.new_goal);  // home again
  EXPECT_TRUE(s.goal_yaw_rad.has_value());
  s = ex.update(closedRoom(), robot, GoalFeedback::kFailed, 2.0, planner.fn());
  EXPECT_EQ(s.state, ExplorerState::kFailed) << s.message;
  EXPECT_TRUE(s.stop);
  EXPECT_FALSE(s.new_goal);
}

TEST(NavigationExplorer, HomeTimeoutFails) {
  FrontierExplorer ex{ExplorerOptions{}};
  FakePlanner planner;
  const Pose2D robot{0.55, 0.35, 0.0};
  ExplorerStep s = ex.update(closedRoom(), robot, GoalFeedback::kNone, 10.0, planner.fn());
  ASSERT_EQ(s.state, ExplorerState::kReturningHome);
  s = ex.update(closedRoom(), robot, GoalFeedback::kActive, 69.0, planner.fn());
  EXPECT_EQ(s.state, ExplorerState::kReturningHome);
  s = ex.update(closedRoom(), robot, GoalFeedback::kActive, 71.0, planner.fn());
  EXPECT_EQ(s.state, ExplorerState::kFailed) << s.message;
  EXPECT_TRUE(s.stop);
  EXPECT_NE(s.message.find("home not reached"), std::string::npos) << s.message;
}

TEST(NavigationExplorer, TimeoutsGrowWithThePlannedLength) {
  ExplorerOptions o;
  o.goal_timeout_per_m_s = 100.0;
  FrontierExplorer ex{o};
  FakePlanner planner;
  const Pose2D robot{0.55, 0.35, 0.0};
  ExplorerStep s = ex.update(closedRoom(), robot, GoalFeedback::kNone, 10.0, planner.fn());
  ASSERT_EQ(s.state, ExplorerState::kReturningHome);
  const double length = s.goal_plan_length_m;
  ASSERT_GT(length, 0.0);
  const double limit = 60.0 + 100.0 * length;
  s = ex.update(closedRoom(), robot, GoalFeedback::kActive, 10.0 + limit - 1.0, planner.fn());
  EXPECT_EQ(s.state, ExplorerState::kReturningHome) << s.message;  // beyond the 60 s alone
  s = ex.update(closedRoom(), robot, GoalFeedback::kActive, 10.0 + limit + 1.0, planner.fn());
  EXPECT_EQ(s.state, ExplorerState::kFailed) << s.message;
  EXPECT_NE(s.message.find("home not reached"), std::string::npos) << s.message;

  o.goal_timeout_per_m_s = -1.0;
  EXPECT_NE(o.validate().find("goal_timeout_per_m_s"), std::string::npos);
}

TEST(NavigationExplorer, ResumesExploringWhenANewFrontierAppearsOnTheWayHome) {
  FrontierExplorer ex{ExplorerOptions{}};
  FakePlanner planner;
  ExplorerStep s = ex.update(corridor("#", "#"), kRobot, GoalFeedback::kNone, 0.0, planner.fn());
  ASSERT_EQ(s.state, ExplorerState::kReturningHome);
  s = ex.update(corridor("#", "?"), kRobot, GoalFeedback::kActive, 1.0, planner.fn());
  EXPECT_EQ(s.state, ExplorerState::kExploring) << s.message;
  ASSERT_TRUE(s.new_goal);
  EXPECT_TRUE(nearPoint(s.goal_x_m, s.goal_y_m, kRightX, kTargetY));
}

TEST(NavigationExplorer, BadInputLeavesTheStateUnchanged) {
  FrontierExplorer ex{ExplorerOptions{}};
  FakePlanner planner;
  ExplorerStep s =
      ex.update(corridor(), Pose2D{NAN, 0.0, 0.0}, GoalFeedback::kNone, 0.0, planner.fn());
  EXPECT_EQ(s.state, ExplorerState::kWaitingForMap);
  EXPECT_FALSE(s.message.empty());
  EXPECT_FALSE(ex.hasHome());  // a non-finite pose is not taken as home
  OccupancyMap bad = corridor();
  bad.cells.pop_back();
  s = ex.update(bad, kRobot, GoalFeedback::kNone, 0.0, planner.fn());
  EXPECT_EQ(s.state, ExplorerState::kWaitingForMap);
  EXPECT_NE(s.message.find("cells"), std::string::npos) << s.message;
  bad = corridor();
  bad.resolution_m = 0.0;
  s = ex.update(bad, kRobot, GoalFeedback::kNone, 0.0, planner.fn());
  EXPECT_EQ(s.state, ExplorerState::kWaitingForMap);
  EXPECT_EQ(planner.calls, 0);

  s = ex.update(corridor(), kRobot, GoalFeedback::kNone, 0.0, planner.fn());
  ASSERT_TRUE(s.new_goal);
  s = ex.update(corridor(), kRobot, GoalFeedback::kActive, NAN, planner.fn());
  EXPECT_EQ(s.state, ExplorerState::kExploring);
  EXPECT_TRUE(s.has_goal);
  EXPECT_FALSE(s.new_goal);
  EXPECT_FALSE(s.stop);
  s = ex.update(bad, kRobot, GoalFeedback::kFailed, 1.0, planner.fn());
  EXPECT_TRUE(s.has_goal);
  EXPECT_EQ(s.blacklisted, 0);  // the feedback of an ignored update is not used
  // Robot inside a wall, no free cell nearby: a message, the goal is kept.
  s = ex.update(corridor(), Pose2D{1.5, -2.0, 0.0}, GoalFeedback::kActive, 1.0, planner.fn());
  EXPECT_EQ(s.state, ExplorerState::kExploring);
  EXPECT_TRUE(s.has_goal);
  EXPECT_NE(s.message.find("frontier detection failed"), std::string::npos) << s.message;
  // An empty plan function never throws: treated as a transient failure.
  FrontierExplorer ex2{ExplorerOptions{}};
  s = ex2.update(corridor(), kRobot, GoalFeedback::kNone, 0.0, PlanFunction{});
  EXPECT_EQ(s.state, ExplorerState::kExploring);
  EXPECT_FALSE(s.new_goal);
  EXPECT_EQ(s.blacklisted, 0);
}

// ---------------------------------------------------------------------------------------------
// Closed loop: exploration of a small maze with a simulated lidar, the log-odds mapper, A* +
// path simplification and the motion controller, kinematic unicycle at 20 Hz.

constexpr double kRes = 0.05;
constexpr int kWorldW = 80;  // 4.0 m
constexpr int kWorldH = 70;  // 3.5 m
constexpr double kRobotRadiusM = 0.1;

// A 4 x 3.5 m maze: 0.1 m thick walls; three rooms joined by 1 m openings (top of the first
// wall, bottom of the second), an island in the left room (a loop around it through 0.5 m
// corridors), wall stubs in the middle and right rooms and a pillar leaving a 0.2 m slot that
// the robot does not fit through (seen, not driven).
OccupancyMap makeMaze() {
  OccupancyMap m;
  m.width = kWorldW;
  m.height = kWorldH;
  m.resolution_m = kRes;
  m.cells.assign(static_cast<size_t>(kWorldW) * kWorldH, common::kFreeCell);
  auto wall = [&](int c0, int r0, int c1, int r1) {  // inclusive cell ranges
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c) m.cells[static_cast<size_t>(r) * kWorldW + c] = 100;
  };
  wall(0, 0, kWorldW - 1, 1);
  wall(0, kWorldH - 2, kWorldW - 1, kWorldH - 1);
  wall(0, 0, 1, kWorldH - 1);
  wall(kWorldW - 2, 0, kWorldW - 1, kWorldH - 1);
  wall(30, 0, 31, 47);   // first wall, opening y 2.4 .. 3.4
  wall(54, 22, 55, 69);  // second wall, opening y 0.1 .. 1.1
  wall(12, 22, 19, 41);  // island in the left room
  wall(32, 34, 43, 35);  // stub from the first wall into the middle room
  wall(66, 42, 77, 43);  // stub from the right wall into the right room
  wall(60, 54, 63, 57);  // pillar, 0.2 m from the second wall
  return m;
}

// Free world cells 4-connected to the start cell.
std::vector<std::pair<int, int>> reachableCells(const sim::World& world, int c0, int r0) {
  std::vector<uint8_t> seen(static_cast<size_t>(kWorldW) * kWorldH, 0);
  std::vector<std::pair<int, int>> out;
  std::deque<std::pair<int, int>> q{{c0, r0}};
  seen[static_cast<size_t>(r0) * kWorldW + c0] = 1;
  while (!q.empty()) {
    const auto [c, r] = q.front();
    q.pop_front();
    out.emplace_back(c, r);
    const int dc[4] = {1, -1, 0, 0};
    const int dr[4] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const int nc = c + dc[k];
      const int nr = r + dr[k];
      if (nc < 0 || nr < 0 || nc >= kWorldW || nr >= kWorldH) continue;
      uint8_t& s = seen[static_cast<size_t>(nr) * kWorldW + nc];
      if (s || world.cellSolid(nc, nr)) continue;
      s = 1;
      q.emplace_back(nc, nr);
    }
  }
  return out;
}

// Distance (m) from a point to the nearest solid world cell (its square), searched within 0.5 m.
double wallClearance(const sim::World& world, double x, double y) {
  int col = 0, row = 0;
  world.worldToCell(x, y, &col, &row);
  double best = 0.5;
  for (int r = row - 10; r <= row + 10; ++r) {
    for (int c = col - 10; c <= col + 10; ++c) {
      if (!world.cellSolid(c, r)) continue;
      const double dx = std::max({c * kRes - x, 0.0, x - (c + 1) * kRes});
      const double dy = std::max({r * kRes - y, 0.0, y - (r + 1) * kRes});
      best = std::min(best, std::hypot(dx, dy));
    }
  }
  return best;
}

struct ClosedLoopResult {
  ExplorerState state = ExplorerState::kWaitingForMap;
  std::string last_message;
  double coverage = 0.0;
  double home_error_m = 0.0;
  int collisions = 0;
  double sim_time_s = 0.0;
};

// Explores the maze from `home` (the start pose) until done/failed or 1200 s simulated.
ClosedLoopResult exploreMaze(const Pose2D& home, const ExplorerOptions& explorer_options = {},
                             double corner_stop_rad = MotionControllerOptions{}.corner_stop_rad) {
  const sim::World world(makeMaze());

  common::LogOddsGridOptions grid_options;
  grid_options.width_cells = kWorldW;
  grid_options.height_cells = kWorldH;
  grid_options.resolution_m = kRes;
  grid_options.origin_x_m = 0.0;
  grid_options.origin_y_m = 0.0;
  common::LogOddsGrid grid(grid_options);
  slam::MapperOptions mapper_options;
  mapper_options.max_range_m = 5.0;
  slam::Mapper mapper(mapper_options);

  // Fake 360-ray lidar at the robot centre, exact ranges. A hit is moved 0.01 m into the wall so
  // its end point lies in the wall cell whichever side the ray comes from (castRay returns the
  // distance to the wall cell's boundary).
  constexpr int kRays = 360;
  constexpr double kMaxRange = 5.0;
  const double increment = 2.0 * M_PI / kRays;
  std::vector<float> ranges(kRays);
  auto scan = [&](const Pose2D& p) {
    for (int i = 0; i < kRays; ++i) {
      const double r = world.castRay(p.x, p.y, p.theta - M_PI + i * increment, kMaxRange);
      ranges[i] = (r + 0.01 < kMaxRange) ? static_cast<float>(r + 0.01)
                                         : std::numeric_limits<float>::infinity();
    }
    mapper.integrateScan(p, ranges, -M_PI, increment, 0.0, kMaxRange, &grid);
  };

  // Planner: unknown is an obstacle. The clearance is 0.2 m between cell centres rather than the
  // planner's default 0.1 m: the collision check is a 0.1 m disc against the walls' squares, so
  // 0.1 m centre-to-centre would already overlap a wall cell by half a cell, and the controller
  // cuts corners between waypoints.
  constexpr double kClearance = 0.2;
  planning::ObstacleDistanceGrid dgrid{planning::ObstacleDistanceOptions{}};
  planning::AStarOptions astar_options;
  astar_options.min_clearance_m = kClearance;
  planning::AStarPlanner planner(astar_options);
  planning::PathSimplifierOptions simplify_options;
  simplify_options.min_clearance_m = kClearance;

  MotionControllerOptions controller_options;
  controller_options.waypoint_tolerance_m = 0.05;
  controller_options.corner_stop_rad = corner_stop_rad;
  MotionController controller(controller_options);

  Pose2D pose = home;
  Path last_path;  // path of the last successful plan() (the explorer's goal is the last one)
  int plans = 0;
  PlanFunction plan = [&](double x, double y) {
    ++plans;
    PlanCheck check;
    planning::Cell start, goal;
    if (!planner.worldToCell({pose.x, pose.y}, &start) || !planner.worldToCell({x, y}, &goal)) {
      check.message = "off the map";
      return check;
    }
    if (!planning::isPassable(dgrid, start.col, start.row, kClearance)) {
      // The robot drifted into the clearance band: start from the nearest passable cell.
      double best = std::numeric_limits<double>::infinity();
      planning::Cell best_cell = start;
      for (int r = start.row - 3; r <= start.row + 3; ++r) {
        for (int c = start.col - 3; c <= start.col + 3; ++c) {
          if (!dgrid.inBounds(c, r) || !planning::isPassable(dgrid, c, r, kClearance)) continue;
          const double d = std::hypot(c - start.col, r - start.row);
          if (d < best) {
            best = d;
            best_cell = planning::Cell{c, r};
          }
        }
      }
      if (!std::isfinite(best)) {
        check.message = "start blocked";
        check.transient = true;
        return check;
      }
      start = best_cell;
    }
    const planning::PlanResult result = planner.plan(start, goal);
    if (!result.ok()) {
      check.message = result.message;
      return check;
    }
    last_path = Path{};
    for (const planning::WorldPoint& p :
         planning::simplifyPath(result.cells, dgrid, simplify_options)) {
      last_path.waypoints.push_back(Waypoint{p.x_m, p.y_m});
    }
    // The goal itself, not its cell's centre (as astar_planner ends its paths): home is
    // returned to within the controller's tolerance, not that plus half a cell.
    if (!last_path.waypoints.empty()) last_path.waypoints.back() = Waypoint{x, y};
    check.ok = true;
    check.length_m = result.length_m;
    return check;
  };
  NavigablePredicate navigable = [&](int col, int row) {
    return planning::isPassable(dgrid, col, row, kClearance);
  };

  FrontierExplorer explorer{explorer_options};
  explorer.setHome(home);

  constexpr double kDt = 0.05;  // 20 Hz control
  constexpr int kMaxSteps = 20 * 1200;
  double t = 0.0;
  int collisions = 0;
  int goals = 0;
  double min_clearance = std::numeric_limits<double>::infinity();
  bool goal_given = false;
  ExplorerState final_state = ExplorerState::kExploring;
  double explore_done_s = 0.0;  // the last switch to returning home
  ExplorerStep last_step;
  std::string last_message;
  const bool verbose = std::getenv("MBOT_EXPLORE_VERBOSE") != nullptr;
  for (int k = 0; k < kMaxSteps; ++k) {
    if (k % 4 == 0) scan(pose);  // 5 Hz scans
    if (k % 10 == 0) {           // 2 Hz explorer
      const OccupancyMap map = grid.toOccupancyMap();
      dgrid.setMap(map);
      planner.setGrid(dgrid);
      const GoalFeedback feedback = !goal_given                ? GoalFeedback::kNone
                                    : controller.goalReached() ? GoalFeedback::kReached
                                                               : GoalFeedback::kActive;
      last_step = explorer.update(map, pose, feedback, t, plan, navigable);
      if (verbose && (last_step.new_goal || last_step.stop || last_step.message != last_message)) {
        std::printf("t %.1f robot (%.2f, %.2f) %s: %s\n", t, pose.x, pose.y,
                    toString(last_step.state), last_step.message.c_str());
      }
      last_message = last_step.message;
      if (verbose && last_step.state == ExplorerState::kReturningHome && last_step.new_goal) {
        for (const Frontier& f : last_step.frontiers.frontiers) {
          std::printf("  frontier %.2f m centroid (%.2f, %.2f) target %d (%.2f, %.2f)\n",
                      f.length_m, f.centroid.x, f.centroid.y, f.has_target, f.target.x, f.target.y);
        }
        for (int r = map.height - 1; r >= 0; --r) {
          std::string line;
          for (int c = 0; c < map.width; ++c) {
            const int v = map.at(c, r);
            line += v < 0 ? ' ' : (v >= 50 ? '#' : (navigable(c, r) ? '.' : ','));
          }
          std::printf("  |%s|\n", line.c_str());
        }
      }
      if (last_step.new_goal) {
        Path path = last_path;
        path.final_heading_rad = last_step.goal_yaw_rad;
        EXPECT_TRUE(controller.setPath(path));
        goal_given = true;
        ++goals;
      } else if (last_step.stop) {
        controller.clear();
        goal_given = false;
      }
      if (last_step.state == ExplorerState::kReturningHome &&
          final_state != ExplorerState::kReturningHome) {
        explore_done_s = t;
      }
      final_state = last_step.state;
      if (final_state == ExplorerState::kDone || final_state == ExplorerState::kFailed) break;
    }
    const ControlCommand cmd = controller.update(pose, kDt);
    // Exact unicycle integration over the step.
    const double v = cmd.v_m_s;
    const double w = cmd.w_rad_s;
    if (std::abs(w) > 1e-9) {
      pose.x += v / w * (std::sin(pose.theta + w * kDt) - std::sin(pose.theta));
      pose.y -= v / w * (std::cos(pose.theta + w * kDt) - std::cos(pose.theta));
    } else {
      pose.x += v * kDt * std::cos(pose.theta);
      pose.y += v * kDt * std::sin(pose.theta);
    }
    pose.theta = std::remainder(pose.theta + w * kDt, 2.0 * M_PI);
    t += kDt;
    if (world.discCollides(pose, kRobotRadiusM)) ++collisions;
    min_clearance = std::min(min_clearance, wallClearance(world, pose.x, pose.y));
  }

  // Coverage: free world cells 4-connected to the start (all of them here, the 0.2 m slot
  // included), known (not unknown) in the built map.
  int c0 = 0, r0 = 0;
  world.worldToCell(home.x, home.y, &c0, &r0);
  const std::vector<std::pair<int, int>> reachable = reachableCells(world, c0, r0);
  const OccupancyMap map = grid.toOccupancyMap();
  int known = 0;
  for (const auto& [c, r] : reachable) known += map.at(c, r) != common::kUnknownCell;
  const double coverage = static_cast<double>(known) / reachable.size();
  const double home_error = std::hypot(pose.x - home.x, pose.y - home.y);
  std::printf(
      "[ closed loop ] state %s after %.1f s simulated (exploration done at %.1f s): %d goals, %d "
      "plan calls, %d blacklisted, "
      "coverage %.1f %% (%d / %zu reachable free cells), final error %.3f m / %.3f rad, "
      "collisions %d, min wall clearance %.3f m\n",
      toString(final_state), t, explore_done_s, goals, plans, last_step.blacklisted,
      100.0 * coverage, known, reachable.size(), home_error,
      std::remainder(pose.theta - home.theta, 2.0 * M_PI), collisions, min_clearance);
  std::printf("[ closed loop ] last message: %s\n", last_step.message.c_str());
  return ClosedLoopResult{final_state, last_step.message, coverage, home_error, collisions, t};
}

// The seed's exploration loop closed over the real mapping/planning/control code. Coverage is
// measured over every free world cell 4-connected to the start (not only those the robot fits
// to), so it includes the 0.2 m slot and the cells along the walls.
TEST(NavigationExplorerClosedLoop, ExploresAMazeAndReturnsHome) {
  for (const Pose2D& home : {Pose2D{0.35, 0.5, 0.0}, Pose2D{3.6, 1.5, 2.0}}) {
    SCOPED_TRACE("start (" + std::to_string(home.x) + ", " + std::to_string(home.y) + ")");
    const ClosedLoopResult r = exploreMaze(home);
    EXPECT_EQ(r.state, ExplorerState::kDone) << r.last_message;
    EXPECT_GE(r.coverage, 0.95);
    EXPECT_EQ(r.collisions, 0);
    EXPECT_LT(r.home_error_m, 0.05);
  }
}

// The same with issue 14's re-targeting while driving on (goal_reached_radius_m too, which the
// shipped frontier_explorer.yaml leaves off): as complete and as safe.
TEST(NavigationExplorerClosedLoop, ExploresAMazeWithRetargeting) {
  ExplorerOptions options;
  options.goal_reached_radius_m = 0.2;
  options.goal_frontier_seen_fraction = 1.0;
  options.finish_confirm_s = 1.0;
  for (const Pose2D& home : {Pose2D{0.35, 0.5, 0.0}, Pose2D{3.6, 1.5, 2.0}}) {
    SCOPED_TRACE("start (" + std::to_string(home.x) + ", " + std::to_string(home.y) + ")");
    const ClosedLoopResult r = exploreMaze(home, options, 1.75);
    EXPECT_EQ(r.state, ExplorerState::kDone) << r.last_message;
    EXPECT_GE(r.coverage, 0.95);
    EXPECT_EQ(r.collisions, 0);
    EXPECT_LT(r.home_error_m, 0.05);
  }
}

}  // namespace
}  // namespace mbot::navigation
