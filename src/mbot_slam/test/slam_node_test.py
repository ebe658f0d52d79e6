#!/usr/bin/python3
"""The mbot_slam node on bags/maze.bag played with its clock (slam_node.test): /map, /slam/pose,
/slam/particles and map -> odom tf appear; the pose follows the bag's ground truth; a live
dynamic_reconfigure change of the particle count takes effect; save_map writes a loadable map;
/initialpose (as rviz sends it) re-initializes the filter there; reset clears the map. Then bad
start-up parameters and a missing map file stop a second node with a message naming them."""
import math
import os
import subprocess
import tempfile
import threading
import unittest

import dynamic_reconfigure.client
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import PoseArray, PoseWithCovarianceStamped
from mbot_msgs.srv import SaveMap
from nav_msgs.msg import OccupancyGrid, Odometry
from std_srvs.srv import Empty


def yaw_of(q):
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def wait_for(predicate, timeout_s, what):
    deadline = rospy.get_time() + timeout_s
    while not rospy.is_shutdown() and rospy.get_time() < deadline:
        if predicate():
            return
        rospy.sleep(0.05)
    raise AssertionError('timed out (%.0f s sim) waiting for %s' % (timeout_s, what))


class SlamNodeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('slam_node_test')
        cls.lock = threading.Lock()
        cls.map = None
        cls.pose = None
        cls.particles = None
        cls.truth = []
        cls.errors = []
        rospy.Subscriber('map', OccupancyGrid, cls.on_map)
        rospy.Subscriber('slam/pose', PoseWithCovarianceStamped, cls.on_pose)
        rospy.Subscriber('slam/particles', PoseArray, cls.on_particles)
        rospy.Subscriber('mbot_sim/ground_truth', Odometry, cls.on_truth)
        cls.tf = tf2_ros.Buffer()
        cls.listener = tf2_ros.TransformListener(cls.tf)

    @classmethod
    def on_map(cls, msg):
        cls.map = msg

    @classmethod
    def on_particles(cls, msg):
        cls.particles = msg

    @classmethod
    def on_truth(cls, msg):
        p = msg.pose.pose.position
        with cls.lock:
            cls.truth.append((msg.header.stamp.to_sec(), p.x, p.y))
            del cls.truth[:-500]

    @classmethod
    def on_pose(cls, msg):
        cls.pose = msg
        t = msg.header.stamp.to_sec()
        with cls.lock:
            for (t0, x0, y0), (t1, x1, y1) in zip(cls.truth, cls.truth[1:]):
                if t0 <= t <= t1 and t1 > t0:
                    f = (t - t0) / (t1 - t0)
                    gx, gy = x0 + f * (x1 - x0), y0 + f * (y1 - y0)
                    p = msg.pose.pose.position
                    cls.errors.append((t, math.hypot(p.x - gx, p.y - gy)))
                    break

    def test_node(self):
        wait_for(lambda: self.map is not None and self.pose is not None, 30.0, '/map and /slam/pose')
        self.assertEqual(self.map.header.frame_id, 'map')
        self.assertAlmostEqual(self.map.info.resolution, 0.05, places=5)
        self.assertIn(100, self.map.data)
        self.assertIn(0, self.map.data)
        wait_for(lambda: self.tf.can_transform('map', 'base_link', rospy.Time(0)), 10.0,
                 'tf map -> base_link')
        t = self.tf.lookup_transform('map', 'odom', rospy.Time(0))
        self.assertTrue(all(math.isfinite(v) for v in (t.transform.translation.x,
                                                       t.transform.translation.y)))

        # Tracking: 30 s of bag time against the ground truth.
        start = rospy.get_time()
        wait_for(lambda: rospy.get_time() > start + 30.0, 60.0, '30 s of bag time')
        errors = [e for _, e in self.errors]
        self.assertGreater(len(errors), 100)
        rms = math.sqrt(sum(e * e for e in errors) / len(errors))
        print('slam node on maze.bag: %d poses, RMS error %.4f m, max %.4f m'
              % (len(errors), rms, max(errors)))
        self.assertLess(rms, 0.05)
        self.assertLess(max(errors), 0.10)
        wait_for(lambda: self.particles is not None, 5.0, '/slam/particles')
        self.assertEqual(len(self.particles.poses), 1000)

        # Live reconfiguration.
        client = dynamic_reconfigure.client.Client('mbot_slam', timeout=10)
        client.update_configuration({'num_particles': 300, 'k1': 0.01})
        wait_for(lambda: self.particles is not None and len(self.particles.poses) == 300, 10.0,
                 '300 particles after reconfigure')
        # Refused values leave the node running with what it had.
        self.assertEqual(rospy.get_param('/mbot_slam/mode'), 'slam')

        # Saving the map.
        path = os.path.join(tempfile.mkdtemp(), 'saved.yaml')
        rospy.wait_for_service('mbot_slam/save_map', 5.0)
        res = rospy.ServiceProxy('mbot_slam/save_map', SaveMap)(path)
        self.assertTrue(res.success, res.message)
        self.assertTrue(os.path.getsize(path.replace('.yaml', '.pgm')) > 1000)
        res = rospy.ServiceProxy('mbot_slam/save_map', SaveMap)('/nonexistent/dir/m.yaml')
        self.assertFalse(res.success)
        self.assertIn('/nonexistent/dir', res.message)

        # rviz's "2D Pose Estimate": the cloud is re-initialized there.
        msg = PoseWithCovarianceStamped()
        msg.header.frame_id = 'map'
        msg.header.stamp = rospy.Time.now()
        msg.pose.pose.position.x, msg.pose.pose.position.y = 5.0, -4.0
        msg.pose.pose.orientation.z, msg.pose.pose.orientation.w = math.sin(0.5), math.cos(0.5)
        msg.pose.covariance[0] = msg.pose.covariance[7] = 0.25 ** 2
        msg.pose.covariance[35] = 0.1 ** 2
        pub = rospy.Publisher('initialpose', PoseWithCovarianceStamped, queue_size=1, latch=True)
        pub.publish(msg)

        def near_clicked():
            p = self.particles
            if p is None or not p.poses:
                return False
            mx = sum(q.position.x for q in p.poses) / len(p.poses)
            my = sum(q.position.y for q in p.poses) / len(p.poses)
            return math.hypot(mx - 5.0, my + 4.0) < 0.5
        wait_for(near_clicked, 10.0, 'particles around the clicked pose')

        # Reset: a fresh map (the next scans start a new one).
        rospy.ServiceProxy('mbot_slam/reset', Empty)()
        wait_for(lambda: self.map is not None and
                 sum(1 for v in self.map.data if v == 100) < 400, 10.0, 'a fresh map after reset')

    def test_bad_parameters_stop_the_node_naming_them(self):
        cases = [
            (['_mode:=bogus'], "'mode'"),
            (['_k1:=-1.0'], "/bad_slam/k1"),
            (['_num_particles:=0'], "/bad_slam/num_particles"),
            (['_typo_key:=3'], "/bad_slam/typo_key"),
            (['_mode:=localization', '_map_file:=/nonexistent/map.yaml'], '/nonexistent/map.yaml'),
        ]
        for args, expected in cases:
            proc = subprocess.run(['rosrun', 'mbot_slam', 'mbot_slam', '__name:=bad_slam'] + args,
                                  stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                  universal_newlines=True, timeout=30)
            for key in ('mode', 'k1', 'num_particles', 'typo_key', 'map_file'):
                if rospy.has_param('/bad_slam/' + key):
                    rospy.delete_param('/bad_slam/' + key)
            self.assertEqual(proc.returncode, 1, '%s: %s' % (args, proc.stdout))
            self.assertIn(expected, proc.stdout, args)


if __name__ == '__main__':
    rostest.rosrun('mbot_slam', 'slam_node', SlamNodeTest)
