#!/usr/bin/python3
"""mbot_slam with backend:=graph on the raw MIT-CSAIL log (slam_graph_csail.test): the log is
converted with carmen_to_bag.py and played at 8x; the live back end closes loops (at least one
loop closure on /slam/graph), its map spans the building, /slam/pose stays finite and no scan is
dropped from the back end's queue (graph/queue_size holds the whole log: the worker may lag on a
loaded machine, and catches up after the bag). Prints the back end's own timing line (per scan, per
optimising scan, the queue). Skips when the dataset is absent."""
import math
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import PoseWithCovarianceStamped
from nav_msgs.msg import OccupancyGrid
from rosgraph_msgs.msg import Log
from visualization_msgs.msg import Marker, MarkerArray

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import slam_offline_test  # noqa: E402  (the shared CARMEN conversion)

DATASETS = slam_offline_test.DATASETS
LOG = os.path.join(DATASETS, 'carmen', 'mit-csail.clf')
RATE = 8


def by_ns(array):
    return {m.ns: m for m in array.markers if m.action == Marker.ADD}


@unittest.skipUnless(os.path.exists(LOG), 'dataset absent: %s' % LOG)
class SlamGraphCsailTest(unittest.TestCase):
    def test_live_back_end_closes_loops_on_csail(self):
        rospy.init_node('slam_graph_csail_test')
        lock = threading.Lock()
        graphs, poses, logs = [], [], []
        maps = [None]

        def on_graph(m):
            if by_ns(m):
                with lock:
                    graphs.append(m)

        def on_pose(m):
            p = m.pose.pose.position
            with lock:
                poses.append((p.x, p.y))

        def on_log(m):
            if m.name == '/mbot_slam' and 'graph:' in m.msg:
                with lock:
                    logs.append(m.msg)

        rospy.Subscriber('slam/graph', MarkerArray, on_graph)
        rospy.Subscriber('slam/pose', PoseWithCovarianceStamped, on_pose)
        rospy.Subscriber('map', OccupancyGrid, lambda m: maps.__setitem__(0, m))
        rospy.Subscriber('rosout', Log, on_log)
        tmp = tempfile.mkdtemp(prefix='slam_graph_csail_')
        try:
            bag = os.path.join(tmp, 'csail.bag')
            slam_offline_test.carmen_bag(self, LOG, bag)
            start = time.time()
            play = subprocess.run(['rosbag', 'play', '--clock', '--delay=2', '--rate=%d' % RATE,
                                   '--quiet', bag], stdout=subprocess.PIPE,
                                  stderr=subprocess.STDOUT, universal_newlines=True, timeout=120)
            self.assertEqual(play.returncode, 0, play.stdout)
            wall = time.time() - start

            # The back end catches up after the bag (its results come on the wall clock).
            def settled():
                with lock:
                    n = len(graphs)
                time.sleep(5.0)
                with lock:
                    return len(graphs) == n
            deadline = time.time() + 40
            while not settled() and time.time() < deadline:
                pass
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        with lock:
            self.assertTrue(graphs, 'no /slam/graph')
            last = by_ns(graphs[-1])
            closures = max(len(by_ns(g).get('loop_closures', Marker()).points) // 2 for g in graphs)
            print('csail at %dx: %.1f s wall, %d keyframes, at most %d loop closures shown, %d graph '
                  'messages' % (RATE, wall, len(last['keyframes'].points), closures, len(graphs)))
            for line in logs[-3:]:
                print(line)
            self.assertGreater(len(last['keyframes'].points), 1000)
            self.assertGreaterEqual(closures, 1)
            self.assertTrue(poses)
            self.assertTrue(all(math.isfinite(x) and math.isfinite(y) for x, y in poses))
            self.assertTrue(logs)
            self.assertIn(' 0 dropped', logs[-1])
        grid = maps[0]
        self.assertIsNotNone(grid)
        size = (grid.info.width * grid.info.resolution, grid.info.height * grid.info.resolution)
        print('map %.1f x %.1f m' % size)
        self.assertGreater(max(size), 40.0)  # the building: about 60 x 70 m


if __name__ == '__main__':
    rostest.rosrun('mbot_slam', 'slam_graph_csail', SlamGraphCsailTest)
