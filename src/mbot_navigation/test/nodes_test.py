#!/usr/bin/python3
"""astar_planner and motion_controller on a synthetic map with a kinematic robot (nodes.test).

The map (3 x 2 m, 0.05 m cells): border walls, an inner wall at x = 1.5 with two gaps (south
y 0.05..0.65, north y 1.35..1.95), and a closed 0.6 m box (interior unreachable) at the east.
The script integrates /cmd_vel as a unicycle at 50 Hz and broadcasts tf map -> base_link."""
import math
import subprocess
import threading
import unittest

import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import PoseStamped, TransformStamped, Twist
from mbot_msgs.msg import NavStatus
from mbot_msgs.srv import PlanPath, PlanPathRequest
from nav_msgs.msg import OccupancyGrid, Path

RES, W, H = 0.05, 60, 40


def make_map(close_south_gap=False):
    cells = [0] * (W * H)

    def wall(c, r):
        cells[r * W + c] = 100
    for c in range(W):
        wall(c, 0)
        wall(c, H - 1)
    for r in range(H):
        wall(0, r)
        wall(W - 1, r)
    for r in range(H):  # x = 1.5 (column 30); gaps rows 1..12 and 27..38
        if 13 <= r <= 26 or (close_south_gap and r <= 12):
            wall(30, r)
    for c in range(44, 57):  # box x 2.2..2.85, y 0.2..0.85
        wall(c, 4)
        wall(c, 16)
    for r in range(4, 17):
        wall(44, r)
        wall(56, r)
    m = OccupancyGrid()
    m.header.frame_id = 'map'
    m.header.stamp = rospy.Time.now()
    m.info.resolution = RES
    m.info.width, m.info.height = W, H
    m.info.origin.orientation.w = 1.0
    m.data = cells
    return m


def wall_distance(m, x, y):
    best = 1e9
    for i, v in enumerate(m.data):
        if v == 100:
            cx, cy = (i % W + 0.5) * RES, (i // W + 0.5) * RES
            best = min(best, math.hypot(cx - x, cy - y))
    return best


class Robot:
    """A unicycle that follows /cmd_vel and publishes tf map -> base_link."""

    def __init__(self, x, y, theta):
        self.lock = threading.Lock()
        self.x, self.y, self.theta = x, y, theta
        self.v = self.w = 0.0
        self.publish_tf = True
        self.last_cmd = None
        self.tf = tf2_ros.TransformBroadcaster()
        rospy.Subscriber('cmd_vel', Twist, self.on_cmd)
        self.timer = rospy.Timer(rospy.Duration(0.02), self.step)

    def on_cmd(self, msg):
        with self.lock:
            self.v, self.w = msg.linear.x, msg.angular.z
            self.last_cmd = (rospy.get_time(), msg.linear.x, msg.angular.z)

    def step(self, _):
        with self.lock:
            self.theta += self.w * 0.02
            self.x += self.v * 0.02 * math.cos(self.theta)
            self.y += self.v * 0.02 * math.sin(self.theta)
            t = TransformStamped()
            t.header.stamp = rospy.Time.now()
            t.header.frame_id, t.child_frame_id = 'map', 'base_link'
            t.transform.translation.x, t.transform.translation.y = self.x, self.y
            t.transform.rotation.z = math.sin(self.theta / 2)
            t.transform.rotation.w = math.cos(self.theta / 2)
            send = self.publish_tf
        if send:
            self.tf.sendTransform(t)


def goal(x, y, yaw=None):
    g = PoseStamped()
    g.header.frame_id = 'map'
    g.header.stamp = rospy.Time.now()
    g.pose.position.x, g.pose.position.y = x, y
    if yaw is not None:
        g.pose.orientation.z, g.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return g


class NodesTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('navigation_nodes_test')

    def setUp(self):
        self.plan = None
        self.planner = None
        self.controller = None
        rospy.Subscriber('plan', Path, self.on_plan)
        rospy.Subscriber('astar_planner/status', NavStatus, lambda m: setattr(self, 'planner', m))
        rospy.Subscriber('motion_controller/status', NavStatus,
                         lambda m: setattr(self, 'controller', m))
        self.map_pub = rospy.Publisher('map', OccupancyGrid, queue_size=1, latch=True)
        self.goal_pub = rospy.Publisher('move_base_simple/goal', PoseStamped, queue_size=1)
        rospy.wait_for_service('astar_planner/make_plan', 30.0)
        self.make_plan = rospy.ServiceProxy('astar_planner/make_plan', PlanPath)

    def on_plan(self, msg):
        self.plan = msg

    def wait_for(self, cond, limit_s, what):
        end = rospy.get_time() + limit_s
        while not rospy.is_shutdown() and rospy.get_time() < end:
            if cond():
                return
            rospy.sleep(0.05)
        self.fail('timed out after %.0f s waiting for %s' % (limit_s, what))

    def request(self, gx, gy, start=None):
        req = PlanPathRequest()
        req.goal = goal(gx, gy)
        if start is not None:
            req.use_start = True
            req.start = goal(*start)
        return self.make_plan(req)

    def test_planner_and_controller(self):
        # Before any map: refused with no_map.
        self.assertEqual(self.request(1.0, 1.0, start=(0.5, 0.5)).status, 'no_map')
        m = make_map()
        self.map_pub.publish(m)
        self.wait_for(lambda: self.request(0.6, 0.6, start=(0.5, 0.5)).status == 'ok', 10.0,
                      'the planner to take the map')

        # A plan through the south gap, with clearance, from the exact start to the exact goal.
        res = self.request(2.0, 0.4, start=(0.5, 0.5))
        self.assertTrue(res.success, res.message)
        pts = [(p.pose.position.x, p.pose.position.y) for p in res.path.poses]
        self.assertEqual(pts[0], (0.5, 0.5))
        self.assertEqual(pts[-1], (2.0, 0.4))
        self.assertEqual(res.path.header.frame_id, 'map')
        self.assertGreaterEqual(res.length_m, 1.5 - 1e-6)
        for x, y in pts[1:-1]:
            self.assertGreaterEqual(wall_distance(m, x, y), 0.15 - 1e-6, (x, y))
        # Refusals, each with its own status.
        for (gx, gy), status in [((1.525, 1.0), 'goal_in_obstacle'), ((2.5, 0.5), 'unreachable'),
                                 ((5.0, 1.0), 'goal_off_map'), ((float('nan'), 1.0), 'bad_goal'),
                                 ((1.0, 0.08), 'goal_in_obstacle')]:
            r = self.request(gx, gy, start=(0.5, 0.5))
            self.assertFalse(r.success)
            self.assertEqual(r.status, status, '%s: %s' % ((gx, gy), r.message))
            self.assertTrue(r.message)
        # No robot pose on tf yet: no_pose.
        self.assertEqual(self.request(1.0, 1.0).status, 'no_pose')

        robot = Robot(0.5, 0.5, 0.0)
        self.wait_for(lambda: self.request(1.0, 1.0).status == 'ok', 5.0, 'the robot pose on tf')

        # An rviz goal: /plan, then the controller drives there and turns to the arrow.
        sent = rospy.Time.now()
        self.goal_pub.publish(goal(2.0, 1.0, math.pi / 2))
        self.wait_for(lambda: self.plan is not None and self.plan.header.stamp >= sent and
                      len(self.plan.poses) >= 2, 5.0, 'a /plan')
        # The status comes on its own topic: it may arrive after the plan.
        self.wait_for(lambda: self.planner.header.stamp >= sent, 5.0, 'a planner status')
        self.assertEqual(self.planner.state, 'ok', self.planner.message)
        self.wait_for(lambda: self.controller is not None and self.controller.state ==
                      'goal_reached' and self.controller.header.stamp >= sent, 60.0,
                      'the goal to be reached')
        rospy.sleep(0.7)
        err = math.hypot(robot.x - 2.0, robot.y - 1.0)
        yaw_err = abs(math.atan2(math.sin(robot.theta - math.pi / 2),
                                 math.cos(robot.theta - math.pi / 2)))
        print('kinematic robot: goal error %.3f m, heading error %.3f rad' % (err, yaw_err))
        self.assertLess(err, 0.05)
        self.assertLess(yaw_err, 0.1)
        self.assertEqual((robot.v, robot.w), (0.0, 0.0))

        # A goal in a wall from rviz: refused with a status and an empty /plan.
        sent = rospy.Time.now()
        self.goal_pub.publish(goal(1.525, 1.0, 0.0))
        self.wait_for(lambda: self.planner.header.stamp >= sent, 5.0, 'a planner status')
        self.assertEqual(self.planner.state, 'goal_in_obstacle')
        self.wait_for(lambda: self.plan.header.stamp >= sent and not self.plan.poses, 5.0,
                      'an empty /plan')

        # Replanning: heading back west through the south gap, the gap closes: the planner
        # replans through the north gap.
        sent = rospy.Time.now()
        self.goal_pub.publish(goal(0.5, 0.4, 0.0))
        self.wait_for(lambda: self.plan.header.stamp >= sent and self.plan.poses, 5.0, 'a /plan')
        self.assertTrue(all(p.pose.position.y < 1.05 for p in self.plan.poses),
                        'the first plan should take the south gap')
        rospy.sleep(1.0)
        closed = rospy.Time.now()
        self.map_pub.publish(make_map(close_south_gap=True))
        self.wait_for(lambda: self.planner.header.stamp >= closed and
                      self.planner.state == 'replanned', 5.0, 'a replan')
        self.assertTrue(any(p.pose.position.y > 1.3 for p in self.plan.poses),
                        'the new plan should take the north gap')

        # Stale pose: tf stops, the controller stops the robot and says why.
        rospy.sleep(1.0)
        self.assertNotEqual(self.controller.state, 'goal_reached')
        robot.publish_tf = False
        stale = rospy.get_time()
        self.wait_for(lambda: self.controller.state == 'stale_pose', 3.0, 'a stale_pose status')
        self.wait_for(lambda: robot.last_cmd[0] > stale + 0.3 and robot.last_cmd[1:] == (0.0, 0.0),
                      3.0, 'a zero /cmd_vel')
        # Fresh again: it drives on and arrives.
        robot.publish_tf = True
        self.wait_for(lambda: self.controller.state == 'goal_reached', 90.0, 'the goal')
        self.assertLess(math.hypot(robot.x - 0.5, robot.y - 0.4), 0.05)

    def test_bad_parameters_stop_the_nodes_naming_them(self):
        cases = [
            ('motion_controller', ['_k_beta:=1.0'], 'Eq. 5 (2)'),
            ('motion_controller', ['_k_alpha:=1.0'], 'Eq. 5 (3)'),
            ('motion_controller', ['_max_linear_speed_m_s:=-1'], '/bad_node/max_linear_speed_m_s'),
            ('astar_planner', ['_min_clearance_m:=-0.1'], '/bad_node/min_clearance_m'),
            ('astar_planner', ['_typo_key:=3'], '/bad_node/typo_key'),
            ('frontier_explorer', ['_goal_timeout_s:=0'], '/bad_node/goal_timeout_s'),
        ]
        for node, args, expected in cases:
            proc = subprocess.run(['rosrun', 'mbot_navigation', node, '__name:=bad_node'] + args,
                                  stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                  universal_newlines=True, timeout=30)
            for name in rospy.get_param_names():
                if name.startswith('/bad_node/'):
                    rospy.delete_param(name)
            self.assertEqual(proc.returncode, 1, '%s %s: %s' % (node, args, proc.stdout))
            self.assertIn(expected, proc.stdout, '%s %s' % (node, args))


if __name__ == '__main__':
    rostest.rosrun('mbot_navigation', 'navigation_nodes', NodesTest)
