#!/usr/bin/python3
"""SLAM on a real robot's log: ../shared/datasets/carmen/freiburg-079-corrected.log.gz (Freiburg
building 079, SICK 180 deg, 4791 scans, 422 m). The corrected log's poses are the reference; the
odometry is made from them with seeded noise and drift (carmen_to_bag.py --odom-noise 1), then
slam_offline runs full SLAM on the converted bag with the pose-graph back end (--backend graph:
0.075 m RMSE, 0.092 m with the particle filter alone). Prints the SLAM and odometry RMSE against the
reference; asserts SLAM is at least twice as good as the odometry it started from. Skips when
the dataset is absent. Needs no roscore."""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

sys.dont_write_bytecode = True
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, '..', 'scripts'))
import slam_offline_test  # noqa: E402  (finds the runner)
import slam_tum  # noqa: E402

DATASETS = slam_offline_test.DATASETS
LOG = os.path.join(DATASETS, 'carmen', 'freiburg-079-corrected.log.gz')
# The building spans about x -24..12 m, y -8..8 m; the SICK sees 50 m, mapped out to 10 m.
FREIBURG = ['--set', 'grid_width_m=60', '--set', 'grid_height_m=40', '--set', 'grid_origin_x_m=-36',
            '--set', 'grid_origin_y_m=-20', '--set', 'max_range_m=10', '--set', 'k1=0.05',
            '--set', 'laser_range_max_m=50']


@unittest.skipUnless(os.path.exists(LOG), 'dataset absent: %s' % LOG)
class FreiburgTest(unittest.TestCase):
    def test_slam_beats_noisy_odometry_on_freiburg_079(self):
        tmp = tempfile.mkdtemp(prefix='freiburg_test_')
        try:
            bag = os.path.join(tmp, 'freiburg.bag')
            slam_offline_test.carmen_bag(self, LOG, bag, '--odom-noise', '1')
            out = os.path.join(tmp, 'out')
            proc = subprocess.run([slam_offline_test.RUNNER, bag, '--out', out, '--config',
                                   slam_offline_test.CONFIG, '--config', slam_offline_test.BUILDING,
                                   '--ground-truth-topic', '/ground_truth',
                                   '--quiet', '--backend', 'graph'] + FREIBURG,
                                  stderr=subprocess.PIPE,
                                  universal_newlines=True)
            self.assertEqual(proc.returncode, 0, proc.stderr)
            with open(os.path.join(out, 'metrics.json')) as f:
                m = json.load(f)
            truth = slam_tum.read_tum(os.path.join(out, 'ground_truth.tum'))
            odom = slam_tum.read_tum(os.path.join(out, 'odometry.tum'))
            e = [math.hypot(a[1] - b[1], a[2] - b[2]) for a, b in zip(odom, truth)]
            odom_rmse = math.sqrt(sum(x * x for x in e) / len(e))
            print('freiburg-079: %d scans, SLAM RMSE %.3f m (max %.3f, final %.3f) vs odometry '
                  'RMSE %.3f m; %.1fx real time, update %.2f ms'
                  % (m['scans'], m['rmse_m'], m['max_error_m'], m['final_error_m'], odom_rmse,
                     m['real_time_factor'], m['mean_update_ms']))
            for name in ('slam', 'odometry'):  # against the bag's ground truth (the reference)
                s = m['score_' + name]
                print('freiburg-079 %s: ATE %.3f m (SE(2)-aligned), relative error %.4f m / '
                      '%.3f deg over %d consecutive pairs'
                      % (name, s['ate_rmse_m'], s['rel_trans_mean_m'], s['rel_rot_mean_deg'],
                         s['relations']))
            self.assertGreater(m['scans'], 4500)
            self.assertGreater(odom_rmse, 1.0)  # the noise really is there
            self.assertLess(m['rmse_m'], 0.5 * odom_rmse)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)


if __name__ == '__main__':
    try:
        import rosunit
        rosunit.unitrun('mbot_slam', 'freiburg', FreiburgTest)
    except ImportError:
        unittest.main()
