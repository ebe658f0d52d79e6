#!/usr/bin/python3
"""move_base compatibility (move_base.test): the /move_base action with a plain actionlib
SimpleActionClient and /move_base/make_plan, on the map SLAM builds from the start cell of the
maze (it sees north up the first corridor, x = 0, y = 0 .. 1.2).

- make_plan from the robot's pose (empty start frame) to the corridor's end: a path that starts
  at the robot, ends at the goal and crosses only free cells of /map (sampled every half cell);
  from an explicit start it starts there. A goal in a wall: an empty plan; with a tolerance a
  path to a free cell within the tolerance of it.
- A goal in a wall is ABORTED, the planner's reason (goal_in_obstacle) in the result text; the
  robot stays.
- A reachable goal SUCCEEDS with the ground truth within 0.05 m of it; feedback carried the
  robot's pose in the map frame.
- A second goal (from a second client) while the first drives: the first is PREEMPTED, the second
  drives. Cancelling it while the robot drives: PREEMPTED, /cmd_vel goes to zero and the ground
  truth comes to rest and stays.
- A /move_base_simple/goal while an action goal drives: the action is PREEMPTED (the text names
  the newer goal) and the robot reaches the topic's goal (one owner of the active goal).
"""
import math
import subprocess
import unittest

import actionlib
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import PoseStamped
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
from nav_msgs.msg import OccupancyGrid
from nav_msgs.srv import GetPlan

from stack_harness import Stack

WALL = (0.3, 0.0)  # the wall between maze cells (0, 0) and (1, 0)
END = (0.0, 1.2)   # the centre of maze cell (0, 2), up the start corridor


def pose(x, y, yaw=0.0, frame='map'):
    p = PoseStamped()
    p.header.frame_id = frame
    p.header.stamp = rospy.Time.now()
    p.pose.position.x, p.pose.position.y = x, y
    p.pose.orientation.z, p.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return p


def goal(x, y, yaw=0.0):
    return MoveBaseGoal(target_pose=pose(x, y, yaw))


def run_move_base(name, params, wait_s=20.0):
    """Starts a second move_base as node `name` with these parameters (absolute keys); returns
    (exit code, or None when it still ran after wait_s, and its stderr)."""
    for key, value in params.items():
        rospy.set_param(key, value)
    proc = subprocess.Popen(['rosrun', 'mbot_navigation', 'move_base', '__name:=' + name],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        code = proc.wait(timeout=wait_s)
    except subprocess.TimeoutExpired:
        code = None
        proc.terminate()
        proc.wait(timeout=10)
    return code, proc.stderr.read()


class MoveBaseTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('move_base_test')

    def setUp(self):
        self.s = Stack()
        self.map = None
        rospy.Subscriber('map', OccupancyGrid, self._on_map)
        self.client = actionlib.SimpleActionClient('move_base', MoveBaseAction)
        self.client2 = actionlib.SimpleActionClient('move_base', MoveBaseAction)
        self.feedback = []

    def _on_map(self, msg):
        self.map = msg

    def _on_feedback(self, fb):
        self.feedback.append(fb)

    def free(self, x, y):
        """True when (x, y) lies in a known free cell of /map (the planner's obstacles are
        cells >= 50 and unknown ones)."""
        m = self.map
        col = int(math.floor((x - m.info.origin.position.x) / m.info.resolution))
        row = int(math.floor((y - m.info.origin.position.y) / m.info.resolution))
        if not (0 <= col < m.info.width and 0 <= row < m.info.height):
            return False
        v = m.data[row * m.info.width + col]
        return 0 <= v < 50

    def assert_collision_free(self, plan):
        step = self.map.info.resolution / 2
        pts = [(p.pose.position.x, p.pose.position.y) for p in plan.poses]
        for (ax, ay), (bx, by) in zip(pts, pts[1:]):
            n = max(1, int(math.ceil(math.hypot(bx - ax, by - ay) / step)))
            for i in range(n + 1):
                x, y = ax + (bx - ax) * i / n, ay + (by - ay) * i / n
                self.assertTrue(self.free(x, y), 'plan crosses a non-free cell at (%.3f, %.3f)'
                                % (x, y))

    def wait_done(self, client, limit_s, what):
        self.s.wait_for(lambda: client.get_state() not in (GoalStatus.PENDING, GoalStatus.ACTIVE),
                        limit_s, what)
        return client.get_state(), client.get_goal_status_text()

    def test_bad_parameters_are_named(self):
        # A misspelt key, a value out of range, and a bad clearance in the planner's namespace.
        code, err = run_move_base('mb_typo', {'/mb_typo/goal_timout_s': 5.0})
        self.assertEqual(code, 1, err)
        self.assertIn('/mb_typo/goal_timout_s', err)
        code, err = run_move_base('mb_range', {'/mb_range/goal_timeout_s': -1.0})
        self.assertEqual(code, 1, err)
        self.assertIn('/mb_range/goal_timeout_s', err)
        code, err = run_move_base('mb_planner', {'/mb_planner/planner_ns': 'mb_fake_planner',
                                                 '/mb_fake_planner/min_clearance_m': 7.0})
        self.assertEqual(code, 1, err)
        self.assertIn('/mb_fake_planner/min_clearance_m', err)

    def test_move_base(self):
        self.s.wait_ready()
        self.assertTrue(self.client.wait_for_server(rospy.Duration(30.0)), 'no /move_base action')
        self.assertTrue(self.client2.wait_for_server(rospy.Duration(30.0)))
        rospy.wait_for_service('move_base/make_plan', timeout=30.0)
        make_plan = rospy.ServiceProxy('move_base/make_plan', GetPlan)
        self.s.wait_for(lambda: self.map is not None, 10.0, '/map')

        # 1. make_plan from the robot's pose (empty start) up the corridor.
        x0, y0, _ = self.s.position()
        plan = make_plan(start=PoseStamped(), goal=pose(*END), tolerance=0.0).plan
        self.assertGreaterEqual(len(plan.poses), 2, 'no plan up the seen corridor')
        self.assertEqual(plan.header.frame_id, 'map')
        first, last = plan.poses[0].pose.position, plan.poses[-1].pose.position
        self.assertLess(math.hypot(first.x - x0, first.y - y0), 0.1, 'plan does not start at the robot')
        self.assertLess(math.hypot(last.x - END[0], last.y - END[1]), 1e-6)
        self.assert_collision_free(plan)
        # From an explicit start.
        plan = make_plan(start=pose(0.0, 0.3), goal=pose(*END), tolerance=0.0).plan
        self.assertGreaterEqual(len(plan.poses), 2)
        p = plan.poses[0].pose.position
        self.assertLess(math.hypot(p.x - 0.0, p.y - 0.3), 1e-6, 'plan does not start at `start`')
        self.assert_collision_free(plan)
        # A goal in a wall: empty; with a tolerance: a free cell near it.
        plan = make_plan(start=PoseStamped(), goal=pose(*WALL), tolerance=0.0).plan
        self.assertEqual(len(plan.poses), 0, 'a plan into a wall')
        plan = make_plan(start=PoseStamped(), goal=pose(0.2, 0.0), tolerance=0.25).plan
        self.assertGreaterEqual(len(plan.poses), 1, 'nothing within the tolerance')
        last = plan.poses[-1].pose.position
        self.assertLessEqual(abs(last.x - 0.2), 0.25 + 1e-6)
        self.assertLessEqual(abs(last.y - 0.0), 0.25 + 1e-6)
        self.assert_collision_free(plan)
        print('make_plan: corridor, explicit start, wall (empty), wall with tolerance -> (%.2f, %.2f)'
              % (last.x, last.y))

        # 2. An action goal in a wall: ABORTED with the planner's reason; the robot stays.
        self.client.send_goal(goal(*WALL))
        state, text = self.wait_done(self.client, 10.0, 'the wall goal to end')
        print('wall goal: %s: %s' % (state, text))
        self.assertEqual(state, GoalStatus.ABORTED, text)
        self.assertIn('goal_in_obstacle', text)
        rospy.sleep(1.0)
        x, y, _ = self.s.position()
        self.assertLess(math.hypot(x - x0, y - y0), 0.02, 'the robot moved after an aborted goal')

        # 3. A reachable goal: SUCCEEDED within 0.05 m (ground truth), with pose feedback.
        t0 = rospy.get_time()
        self.client.send_goal(goal(END[0], END[1], 0.0), feedback_cb=self._on_feedback)
        state, text = self.wait_done(self.client, 60.0, 'the corridor goal to end')
        rospy.sleep(1.0)
        x, y, _ = self.s.position()
        err = math.hypot(x - END[0], y - END[1])
        print('corridor goal: %s: %s in %.1f s sim time, ground-truth error %.3f m, %d feedbacks'
              % (state, text, rospy.get_time() - t0, err, len(self.feedback)))
        self.assertEqual(state, GoalStatus.SUCCEEDED, text)
        self.assertLess(err, 0.05)
        self.assertGreater(len(self.feedback), 0, 'no feedback')
        fb = self.feedback[-1].base_position
        self.assertEqual(fb.header.frame_id, 'map')
        self.assertLess(math.hypot(fb.pose.position.x - x, fb.pose.position.y - y), 0.1,
                        'feedback is not the robot pose')
        self.assertEqual(self.s.collisions, 0)

        # 4. A second goal preempts the first; cancelling the second stops the robot.
        self.client.send_goal(goal(0.0, 0.0, -math.pi / 2))
        self.s.wait_for(lambda: self.s.speed() > 0.1 and self.s.position()[1] < 1.0, 30.0,
                        'the robot to drive down the corridor')
        self.client2.send_goal(goal(0.0, 0.2, -math.pi / 2))
        state, text = self.wait_done(self.client, 5.0, 'the first goal to be preempted')
        print('first goal: %s: %s' % (state, text))
        self.assertEqual(state, GoalStatus.PREEMPTED, text)
        # Each client reads the server's status on its own subscription: the second may learn
        # that its goal is active a moment after the first learns it was preempted.
        self.s.wait_for(lambda: self.client2.get_state() != GoalStatus.PENDING, 2.0,
                        'the second goal to leave PENDING')
        self.assertEqual(self.client2.get_state(), GoalStatus.ACTIVE,
                         self.client2.get_goal_status_text())
        self.s.wait_for(lambda: self.s.speed() > 0.1 and self.s.position()[1] < 0.8, 30.0,
                        'the robot to drive to the second goal')
        self.client2.cancel_goal()
        cancelled = rospy.get_time()
        state, text = self.wait_done(self.client2, 5.0, 'the cancel')
        print('second goal cancelled: %s: %s' % (state, text))
        self.assertEqual(state, GoalStatus.PREEMPTED, text)
        (x1, y1), moved = self.s.stop_after(cancelled)
        self.assertLess(moved, 0.01, 'the robot moved after the cancel')
        self.assertGreater(y1, 0.25, 'the cancel came too late to show a stop')

        # 5. /move_base_simple/goal while an action goal drives: the action is preempted, the
        #    topic goal is driven.
        self.client.send_goal(goal(END[0], END[1], 0.0))
        self.s.wait_for(lambda: self.s.speed() > 0.1, 30.0, 'the robot to drive up the corridor')
        sent = self.s.send_goal(0.0, 0.3, -math.pi / 2)
        state, text = self.wait_done(self.client, 5.0, 'the action to be preempted by the topic')
        print('action vs /move_base_simple/goal: %s: %s' % (state, text))
        self.assertEqual(state, GoalStatus.PREEMPTED, text)
        self.assertIn('newer goal', text)
        self.s.wait_for(lambda: self.s.controller.state == 'goal_reached' and
                        self.s.controller.header.stamp >= sent and
                        abs(self.s.controller.goal.pose.position.y - 0.3) < 1e-6, 60.0,
                        'the topic goal to be reached')
        rospy.sleep(0.5)
        x, y, _ = self.s.position()
        self.assertLess(math.hypot(x - 0.0, y - 0.3), 0.05)
        self.assertEqual(self.s.collisions, 0)


if __name__ == '__main__':
    rostest.rosrun('mbot_bringup', 'move_base_action', MoveBaseTest)
