#!/usr/bin/python3
"""Exploration of a world (explore.test: the maze; explore_wing.test: the 24 m wing): waits for
mission_report's summary and checks it: explored to the end (frontier_explorer done), at least
99 % of the reachable free space known, no collision, the robot back within 0.05 m of its start,
the map saved as PGM + YAML and the PNG drawn, the map's walls where the world's are (wall
precision >= ~min_wall_precision, 0.98 unless the test says otherwise; no free cell outside the
world, or at most ~max_free_outside_world). Prints the summary."""
import json
import os
import unittest

import rospy
import rostest
from std_msgs.msg import String


class ExploreTest(unittest.TestCase):
    def test_exploration_completes(self):
        rospy.init_node('explore_test')
        min_wall_precision = rospy.get_param('~min_wall_precision', 0.98)
        max_free_outside = rospy.get_param('~max_free_outside_world', 0)
        msg = rospy.wait_for_message('mission_report/summary', String,
                                     timeout=rospy.get_param('~timeout_s', 850.0))
        r = json.loads(msg.data)
        print('exploration summary: %s' % json.dumps(r, sort_keys=True))
        self.assertEqual(r['outcome'], 'done', r.get('message'))
        self.assertGreaterEqual(r['reachable_known_fraction'], 0.99)
        self.assertEqual(r['collisions'], 0)
        self.assertLess(r['home_error_m'], 0.05)
        self.assertLess(r['final_pose_error_m'], 0.05)
        # What explore_benchmark.py tables: exploration done before the mission (return home)
        # ends, 99 % coverage reached, a path driven, and the walls of the map where the world's are.
        self.assertIsNotNone(r['explore_done_s'])
        self.assertLessEqual(r['explore_done_s'], r['time_s'])
        self.assertIsNotNone(r['coverage_99_s'])
        self.assertGreater(r['path_length_m'], 5.0)
        # The drive until exploration done is a part of the whole, driven at no more than the
        # controller's 0.25 m/s (plus a margin for the simulated wheels' overshoot).
        self.assertGreater(r['path_to_done_m'], 2.0)
        self.assertLessEqual(r['path_to_done_m'], r['path_length_m'])
        self.assertLessEqual(r['path_to_done_m'], 0.27 * r['explore_done_s'])
        self.assertGreaterEqual(r['wall_precision'], min_wall_precision)
        self.assertLessEqual(r['free_outside_world'], max_free_outside)
        self.assertTrue(r['map_file'] and os.path.exists(r['map_file']), r['map_file'])
        self.assertTrue(os.path.exists(os.path.splitext(r['map_file'])[0] + '.pgm'))
        self.assertTrue(r['png_file'] and os.path.getsize(r['png_file']) > 10000)


if __name__ == '__main__':
    rostest.rosrun('mbot_bringup', 'explore', ExploreTest)
