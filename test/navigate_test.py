#!/usr/bin/python3
"""Goal clicking (navigate.test): goals on /move_base_simple/goal, as rviz sends them, on the
map SLAM builds from the start cell of the maze (it sees north up the first corridor).

- A goal inside a wall is refused: astar_planner/status says goal_in_obstacle, the robot stays.
- A goal off the map is refused with goal_off_map; one in space not mapped yet (the far corner
  of the maze) with goal_in_obstacle (unknown_is_obstacle), its message saying so.
- A goal in the seen corridor is reached: the ground-truth position ends within 0.05 m of it,
  the heading within 0.15 rad of the clicked arrow (it stops within 0.03 rad and coasts a
  little), with no collision. Prints the time taken.
- That drive is measured (mbot_core navigation/drive_quality.h through its drive_quality tool,
  on the first /plan answering the goal and the ground truth from the click to goal_reached):
  lateral RMS and max from the plan on its straight segment, side changes (weaving), driven /
  planned length. Printed; asserted with margin against the targets (RMS <= 1 cm, length
  <= 1.05 x planned, no weaving).
- Cancelling (astar_planner/cancel) while the robot drives stops it: /cmd_vel goes to zero and
  the robot stands still.
"""
import json
import math
import os
import subprocess
import tempfile
import threading
import unittest

import roslib.packages
import rospy
import rostest
from nav_msgs.msg import Odometry, Path
from std_srvs.srv import Trigger

from stack_harness import Stack


class NavigateTest(unittest.TestCase):
    def setUp(self):
        rospy.init_node('navigate_test')
        self.s = Stack()
        self.lock = threading.Lock()
        self.truth = []  # (stamp, x, y, yaw) of every ground-truth message
        self.plans = []  # (receive time, [(x, y)])
        rospy.Subscriber('mbot_sim/ground_truth', Odometry, self.on_truth, queue_size=100)
        rospy.Subscriber('plan', Path, self.on_plan, queue_size=10)

    def on_truth(self, m):
        p = m.pose.pose
        q = p.orientation
        yaw = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))
        with self.lock:
            self.truth.append((m.header.stamp.to_sec(), p.position.x, p.position.y, yaw))

    def on_plan(self, m):
        with self.lock:
            self.plans.append((rospy.get_time(), [(p.pose.position.x, p.pose.position.y)
                                                  for p in m.poses]))

    def drive_quality(self, sent, reached):
        """drive_quality's metrics of the drive from `sent` to `reached` (sim s)."""
        with self.lock:
            plan = next((p for t, p in self.plans if t >= sent and p), None)
            poses = [p for p in self.truth if sent <= p[0] <= reached]
        self.assertIsNotNone(plan, 'no /plan after the goal')
        tool = roslib.packages.find_node('mbot_core', 'drive_quality')
        self.assertTrue(tool, 'mbot_core drive_quality tool not built')
        with tempfile.NamedTemporaryFile('w', suffix='.txt', delete=False) as f:
            for x, y in plan:
                f.write('plan %.6f %.6f\n' % (x, y))
            for t, x, y, th in poses:
                f.write('pose %.6f %.6f %.6f %.6f\n' % (t, x, y, th))
        try:
            out = subprocess.run([tool[0], f.name], stdout=subprocess.PIPE,
                                 universal_newlines=True, check=False)
        finally:
            os.unlink(f.name)
        q = json.loads(out.stdout)
        self.assertTrue(q['valid'], q['error'])
        return q

    def click(self, x, y, yaw):
        """What rviz's SetGoal tool publishes: the fixed frame, now, z = 0, a yaw quaternion."""
        return self.s.send_goal(x, y, yaw)

    def planner_state_after(self, sent, x, y):
        """The planner's state about the goal (x, y) clicked at `sent`, or None yet."""
        p = self.s.planner
        if p is None or p.goal.header.stamp != sent:  # the status carries the goal it is about
            return None
        g = p.goal.pose.position
        return p.state if math.hypot(g.x - x, g.y - y) < 1e-6 else None

    def test_goals(self):
        while rospy.get_time() == 0.0:
            rospy.sleep(0.1)
        self.s.wait_for(lambda: self.s.truth is not None and self.s.planner is not None and
                        self.s.controller is not None, 30.0, 'the simulator and the nodes')
        rospy.sleep(3.0)  # localization settles on the start pose
        while self.s.goal_pub.get_num_connections() == 0:
            rospy.sleep(0.1)

        # 1. A goal in a wall (the wall between maze cells (0, 0) and (1, 0) at x = 0.3).
        x0, y0, _ = self.s.position()
        sent = self.click(0.3, 0.0, 0.0)
        self.s.wait_for(lambda: self.planner_state_after(sent, 0.3, 0.0) is not None, 5.0,
                        'a planner status')
        self.assertEqual(self.s.planner.state, 'goal_in_obstacle', self.s.planner.message)
        rospy.sleep(1.0)
        x, y, _ = self.s.position()
        self.assertLess(math.hypot(x - x0, y - y0), 0.02, 'the robot moved after a refused goal')

        # 2. Off the map.
        sent = self.click(20.0, 0.0, 0.0)
        self.s.wait_for(lambda: self.planner_state_after(sent, 20.0, 0.0) is not None, 5.0,
                        'a planner status')
        self.assertEqual(self.s.planner.state, 'goal_off_map', self.s.planner.message)

        # 3. The far (north-east) cell: not seen yet.
        sent = self.click(3.0, 2.4, 0.0)
        self.s.wait_for(lambda: self.planner_state_after(sent, 3.0, 2.4) is not None, 5.0,
                        'a planner status')
        self.assertEqual(self.s.planner.state, 'goal_in_obstacle', self.s.planner.message)
        self.assertIn('unknown', self.s.planner.message)

        # 4. Up the corridor: the centre of maze cell (0, 2), arrow pointing east (its opening).
        gx, gy, gyaw = 0.0, 1.2, 0.0
        t0 = rospy.get_time()
        sent = self.click(gx, gy, gyaw)
        self.s.wait_for(lambda: self.planner_state_after(sent, gx, gy) is not None, 5.0,
                        'a planner status')
        self.assertEqual(self.s.planner.state, 'ok', self.s.planner.message)
        plan_m = self.s.planner.distance_m
        self.s.wait_for(lambda: self.s.controller.state == 'goal_reached' and
                        self.s.controller.header.stamp >= sent, 60.0, 'the goal to be reached')
        reached = self.s.controller.header.stamp.to_sec()
        rospy.sleep(1.0)
        x, y, yaw = self.s.position()
        err = math.hypot(x - gx, y - gy)
        yaw_err = abs(math.atan2(math.sin(yaw - gyaw), math.cos(yaw - gyaw)))
        slam_err, _ = self.s.slam_error()
        print('goal (%.1f, %.1f): reached in %.1f s sim time along a %.2f m plan, position error '
              '%.3f m (localization error %.3f m), heading error %.3f rad, %d collisions'
              % (gx, gy, rospy.get_time() - t0, plan_m, err, slam_err, yaw_err, self.s.collisions))
        self.assertLess(err, 0.05)
        self.assertLess(yaw_err, 0.15)
        self.assertEqual(self.s.collisions, 0)
        q = self.drive_quality(sent.to_sec(), reached)
        print('drive quality: plan %.3f m with %d straight segment(s), driven %.3f m (ratio %.3f), '
              'lateral on %.2f m of straight segments: RMS %.2f cm, max %.2f cm, %d side changes'
              % (q['planned_length_m'], q['straight_segments'], q['driven_length_m'],
                 q['length_ratio'], q['scored_length_m'], 100 * q['lateral_rms_m'],
                 100 * q['lateral_max_m'], q['side_changes']))
        self.assertGreater(q['scored_length_m'], 0.5, 'too little of the drive was scored')
        # Targets: RMS <= 1 cm, length <= 1.05 x planned, no weaving; asserted with margin.
        self.assertLess(q['lateral_rms_m'], 0.007)
        self.assertLess(q['lateral_max_m'], 0.015)
        self.assertLessEqual(q['side_changes'], 1)
        self.assertLess(q['length_ratio'], 1.04)

        # 5. Cancel while driving back to the start: the robot stops and stays.
        self.click(0.0, 0.0, 0.0)
        self.s.wait_for(lambda: self.s.speed() > 0.2, 30.0, 'the robot to drive')
        cancel = rospy.ServiceProxy('astar_planner/cancel', Trigger)
        self.assertTrue(cancel().success)
        cancelled = rospy.get_time()
        _, moved = self.s.stop_after(cancelled)
        self.assertLess(moved, 0.01, 'the robot moved after the cancel')
        self.assertEqual(self.s.controller.state, 'cancelled')
        self.assertEqual(self.s.collisions, 0)


if __name__ == '__main__':
    rostest.rosrun('mbot_bringup', 'navigate', NavigateTest)
