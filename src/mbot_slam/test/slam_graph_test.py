#!/usr/bin/python3
"""mbot_slam with backend:=graph on the maze bag (slam_graph.test): /slam/graph carries the
keyframes, their consecutive edges and at least one loop closure (the test lets closures that
agree with the estimate in: on the maze the particle filter leaves nothing to correct), in their
own namespaces and in the map frame; /map is drawn from the keyframes (static_map answers with
it, save_map writes it), /slam/pose follows the simulator's ground truth; an /initialpose folds
the back end's map into the front end and restarts the graph without losing the map; a kill -9
of the node: the respawned node resumes on the back end's map and starts a graph on it. The node
stopped for 0.25 s (SIGSTOP, as a loaded machine may stall it) takes up the odometry where it
left it: no discontinuity, no rebase (the odometry stream had no gap, only the node did)."""
import math
import os
import shutil
import signal
import subprocess
import xmlrpc.client
import tempfile
import threading
import time
import unittest

import rosgraph
import rospy
import rostest
from geometry_msgs.msg import PoseWithCovarianceStamped
from mbot_msgs.srv import SaveMap
from nav_msgs.msg import OccupancyGrid, Odometry
from nav_msgs.srv import GetMap
from rosgraph_msgs.msg import Log
from visualization_msgs.msg import Marker, MarkerArray


def wait_wall(predicate, timeout_s, what):
    deadline = time.time() + timeout_s
    while time.time() < deadline:
        if predicate():
            return
        time.sleep(0.05)
    raise AssertionError('timed out (%.0f s) waiting for %s' % (timeout_s, what))


def slam_pid():
    try:
        uri = rosgraph.Master('/slam_graph_test').lookupNode('/mbot_slam')
        code, _, pid = xmlrpc.client.ServerProxy(uri).getPid('/slam_graph_test')
        return pid if code == 1 else None
    except Exception:  # not registered (yet), or dead
        return None


def by_ns(array):
    return {m.ns: m for m in array.markers if m.action == Marker.ADD}


def known_cells(grid):
    return sum(1 for v in grid.data if v >= 0)


def yaw(q):
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


class SlamGraphTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('slam_graph_test')
        cls.lock = threading.Lock()
        cls.graphs = []
        cls.map = None
        cls.maps = []
        cls.truth = []  # (t, x, y, yaw)
        cls.poses = []  # (t, x, y, yaw)
        cls.breaks = []  # mbot_slam's log lines on odometry discontinuities
        rospy.Subscriber('slam/graph', MarkerArray, cls.on_graph)
        rospy.Subscriber('map', OccupancyGrid, cls.on_map)
        rospy.Subscriber('mbot_sim/ground_truth', Odometry, cls.on_truth)
        rospy.Subscriber('slam/pose', PoseWithCovarianceStamped, cls.on_pose)
        rospy.Subscriber('rosout', Log, cls.on_log)
        # Not latched: a respawned node would take it again.
        cls.initial_pub = rospy.Publisher('initialpose', PoseWithCovarianceStamped, queue_size=1)

    @classmethod
    def on_graph(cls, msg):
        with cls.lock:
            cls.graphs.append(msg)

    @classmethod
    def on_map(cls, msg):
        with cls.lock:
            cls.map = msg
            cls.maps.append(msg)
            del cls.maps[:-5]

    @classmethod
    def on_log(cls, msg):
        if msg.name == '/mbot_slam' and 'discontinuous' in msg.msg:
            with cls.lock:
                cls.breaks.append(msg.msg)

    @classmethod
    def on_truth(cls, msg):
        p = msg.pose.pose
        with cls.lock:
            cls.truth.append((msg.header.stamp.to_sec(), p.position.x, p.position.y,
                              yaw(p.orientation)))

    @classmethod
    def on_pose(cls, msg):
        p = msg.pose.pose
        with cls.lock:
            cls.poses.append((msg.header.stamp.to_sec(), p.position.x, p.position.y,
                              yaw(p.orientation)))

    def latest_graph(self):
        with self.lock:
            for g in reversed(self.graphs):
                if by_ns(g):
                    return g
        return None

    def pose_error(self, since_s=0.0):
        """Worst position error of /slam/pose against the nearest ground truth since since_s."""
        with self.lock:
            truth = list(self.truth)
            poses = [p for p in self.poses if p[0] >= since_s]
        self.assertTrue(truth and poses, 'no pose or no ground truth')
        worst = 0.0
        j = 0
        for t, x, y, _ in poses:
            while j + 1 < len(truth) and abs(truth[j + 1][0] - t) <= abs(truth[j][0] - t):
                j += 1
            if abs(truth[j][0] - t) < 0.05:
                worst = max(worst, math.hypot(truth[j][1] - x, truth[j][2] - y))
        return worst, len(poses)

    def check_graph(self, array):
        ns = by_ns(array)
        self.assertIn('keyframes', ns)
        self.assertIn('edges', ns)
        nodes, edges = ns['keyframes'], ns['edges']
        self.assertEqual(nodes.type, Marker.SPHERE_LIST)
        self.assertEqual(edges.type, Marker.LINE_LIST)
        for m in ns.values():
            self.assertEqual(m.header.frame_id, 'map')
            for p in m.points:
                self.assertTrue(math.isfinite(p.x) and math.isfinite(p.y))
        n = len(nodes.points)
        self.assertEqual(len(edges.points), 2 * (n - 1))
        # Consecutive keyframes are close (0.1 m apart, a few cm more at most).
        for i, (a, b) in enumerate(zip(edges.points[0::2], edges.points[1::2])):
            self.assertLess(math.hypot(a.x - b.x, a.y - b.y), 0.5,
                            'keyframes %d-%d of %d: (%.3f, %.3f) -> (%.3f, %.3f)' %
                            (i, i + 1, n, a.x, a.y, b.x, b.y))
        return ns

    def test_graph_map_pose_and_fold(self):
        # 0. A stall of the node (0.25 s wall, 0.75 s of the bag) is not a gap in the odometry.
        # (Not longer: the player's outgoing queue holds 100 messages, 0.28 s of the bag's /tf at
        # 3x, plus what the socket buffers take; a 1 s stall lost samples there, a real gap in
        # what the node receives.)
        wait_wall(lambda: self.latest_graph() is not None and
                  len(by_ns(self.latest_graph())['keyframes'].points) >= 20, 60, '20 keyframes')
        pid = slam_pid()
        self.assertIsNotNone(pid)
        os.kill(pid, signal.SIGSTOP)
        try:
            time.sleep(0.25)
        finally:
            os.kill(pid, signal.SIGCONT)

        # 1. The graph grows and closes loops.
        def closed():
            g = self.latest_graph()
            return g is not None and 'loop_closures' in by_ns(g)
        wait_wall(closed, 90, 'a loop closure on /slam/graph')
        ns = self.check_graph(self.latest_graph())
        loops = ns['loop_closures']
        self.assertEqual(loops.type, Marker.LINE_LIST)
        self.assertGreater(len(loops.points), 0)
        self.assertEqual(len(loops.points) % 2, 0)
        keyframes_before = len(ns['keyframes'].points)
        self.assertGreater(keyframes_before, 50)
        # The namespaces differ in colour: loop closures stand out from the edges.
        e, c = ns['edges'].color, loops.color
        self.assertGreater(abs(e.r - c.r) + abs(e.g - c.g) + abs(e.b - c.b), 0.5)
        # Every keyframe lies on a known free cell of /map.
        grid = self.map
        self.assertIsNotNone(grid)
        info = grid.info
        for p in ns['keyframes'].points:
            col = int(math.floor((p.x - info.origin.position.x) / info.resolution))
            row = int(math.floor((p.y - info.origin.position.y) / info.resolution))
            self.assertTrue(0 <= col < info.width and 0 <= row < info.height)
            self.assertEqual(grid.data[row * info.width + col], 0, (p.x, p.y))
        # static_map answers with the back end's map as /map has it; save_map writes it.
        rospy.wait_for_service('static_map', 10)
        answer = rospy.ServiceProxy('static_map', GetMap)().map
        self.assertGreater(known_cells(answer), 2000)
        time.sleep(0.5)  # static_map publishes what it answers first (if newer than /map)
        with self.lock:
            same = [m for m in self.maps if m.info == answer.info and m.data == answer.data]
        self.assertTrue(same, 'static_map is not one of the latest /map messages')
        tmp = tempfile.mkdtemp(prefix='slam_graph_test_')
        try:
            rospy.wait_for_service('mbot_slam/save_map', 10)
            res = rospy.ServiceProxy('mbot_slam/save_map', SaveMap)(os.path.join(tmp, 'm.yaml'))
            self.assertTrue(res.success, res.message)
            self.assertTrue(os.path.exists(os.path.join(tmp, 'm.pgm')))
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        # The corrected pose follows the ground truth.
        worst, n = self.pose_error()
        self.assertGreater(n, 100)
        self.assertLess(worst, 0.1)
        with self.lock:
            self.assertEqual(self.breaks, [], 'the stall was taken for an odometry break')
        known_before = known_cells(self.map)

        # 2. /initialpose at the true pose: the map is folded into the front end, the graph
        # restarts (few keyframes), the map keeps what it had and the pose stays right.
        with self.lock:
            t, x, y, th = self.truth[-1]
        msg = PoseWithCovarianceStamped()
        msg.header.frame_id = 'map'
        msg.pose.pose.position.x = x
        msg.pose.pose.position.y = y
        msg.pose.pose.orientation.z = math.sin(th / 2)
        msg.pose.pose.orientation.w = math.cos(th / 2)
        msg.pose.covariance[0] = msg.pose.covariance[7] = 0.02 ** 2
        msg.pose.covariance[35] = 0.02 ** 2
        wait_wall(lambda: self.initial_pub.get_num_connections() > 0, 10, '/initialpose subscriber')
        with self.lock:
            seen = len(self.graphs)
        self.initial_pub.publish(msg)

        def restarted():
            with self.lock:
                later = self.graphs[seen:]
            return any(by_ns(g) and len(by_ns(g)['keyframes'].points) < keyframes_before / 2
                       for g in later)
        wait_wall(restarted, 30, 'the graph to restart after /initialpose')
        wait_wall(lambda: len(by_ns(self.latest_graph())['keyframes'].points) > 20, 60,
                  'keyframes in the new graph')
        self.check_graph(self.latest_graph())
        self.assertGreater(known_cells(self.map), 0.95 * known_before)
        worst, n = self.pose_error(since_s=t + 2.0)
        self.assertGreater(n, 10)
        self.assertLess(worst, 0.1)

        # 3. kill -9 after a state save (every 5 s, wall): the respawned node resumes on the
        # back end's map (nothing lost) and its new graph grows on it.
        time.sleep(6.0)
        pid = slam_pid()
        self.assertIsNotNone(pid)
        known_before = known_cells(self.map)
        with self.lock:
            t_kill = self.poses[-1][0]
            seen = len(self.graphs)
        os.kill(pid, signal.SIGKILL)
        wait_wall(lambda: slam_pid() not in (None, pid), 30, 'the respawned node')

        def regrown():
            with self.lock:
                later = [g for g in self.graphs[seen:] if by_ns(g)]
            return later and len(by_ns(later[-1])['keyframes'].points) > 10
        wait_wall(regrown, 40, 'a graph in the respawned node')
        self.check_graph(self.latest_graph())
        self.assertGreater(known_cells(self.map), 0.95 * known_before)
        worst, n = self.pose_error(since_s=t_kill + 3.0)
        self.assertGreater(n, 10)
        self.assertLess(worst, 0.1)

    def test_z_bad_graph_parameters_stop_the_node_naming_them(self):  # after the bag test
        cases = [
            (['_backend:=bogus'], "'backend'"),
            (['_backend:=graph', '_graph/loop_min_score:=0.0'], 'graph/loop_min_score'),
            (['_backend:=graph', '_graph/matcher_coarse_factor:=0'], 'graph/matcher_coarse_factor'),
            (['_backend:=graph', '_graph/loop_max_candidates:=-1'], 'graph/loop_max_candidates'),
            (['_graph/typo_key:=3'], '/bad_graph_slam/graph/typo_key'),
        ]
        for args, expected in cases:
            proc = subprocess.run(['rosrun', 'mbot_slam', 'mbot_slam', '__name:=bad_graph_slam'] +
                                  args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                  universal_newlines=True, timeout=30)
            if rospy.has_param('/bad_graph_slam'):
                rospy.delete_param('/bad_graph_slam')
            self.assertEqual(proc.returncode, 1, '%s: %s' % (args, proc.stdout))
            self.assertIn(expected, proc.stdout, args)


if __name__ == '__main__':
    rostest.rosrun('mbot_slam', 'slam_graph', SlamGraphTest)
