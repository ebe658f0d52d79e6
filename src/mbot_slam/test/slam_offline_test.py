#!/usr/bin/python3
"""slam_offline on the project's simulator bags (bags/*.bag): full SLAM on the maze bag against
the ground truth and the simulator's world, localization on a known map, de-skew on the fast
bag, odometry-only mapping for contrast, and bad input (missing bag, bad parameters, corrupt
map). Needs no roscore; runs directly or under rostest. Prints the measured numbers."""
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
SCRIPTS = os.path.join(HERE, '..', 'scripts')
sys.path.insert(0, SCRIPTS)
import map_agreement  # noqa: E402
import slam_tum  # noqa: E402

REPO = os.path.abspath(os.path.join(HERE, '..', '..', '..'))
BAGS = os.path.join(REPO, 'bags')
CONFIG = os.path.join(REPO, 'src', 'mbot_bringup', 'config', 'mbot_slam.yaml')
WORLDS = os.path.join(REPO, 'src', 'mbot_sim', 'worlds')
# mbot_slam_building.yaml: the overlay for a building's log, loaded after CONFIG.
BUILDING = os.path.join(REPO, 'src', 'mbot_bringup', 'config', 'mbot_slam_building.yaml')
# The real logs (../shared/datasets beside the repository, or $MBOT_DATASETS).
DATASETS = os.environ.get('MBOT_DATASETS') or os.path.join(REPO, '..', 'shared', 'datasets')


def carmen_bag(test, log, bag, *args):
    """Converts a CARMEN log to `bag` with carmen_to_bag.py (extra options `args`); fails `test`
    with the converter's output when it fails."""
    conv = subprocess.run([sys.executable, os.path.join(SCRIPTS, 'carmen_to_bag.py'), log, bag] +
                          list(args), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          universal_newlines=True)
    test.assertEqual(conv.returncode, 0, conv.stdout)


def find_runner():
    for prefix in os.environ.get('CMAKE_PREFIX_PATH', '').split(':') + [os.path.join(REPO, 'devel')]:
        path = os.path.join(prefix, 'lib', 'mbot_slam', 'slam_offline')
        if prefix and os.access(path, os.X_OK):
            return path
    raise RuntimeError('slam_offline not built (looked in CMAKE_PREFIX_PATH and devel/)')


RUNNER = find_runner()


def run(bag, out, *args):
    cmd = [RUNNER, os.path.join(BAGS, bag), '--out', out, '--config', CONFIG, '--quiet'] + list(args)
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True)
    metrics = None
    if proc.returncode == 0:
        with open(os.path.join(out, 'metrics.json')) as f:
            metrics = json.load(f)
    return proc, metrics


def odometry_rmse(out):
    truth = slam_tum.read_tum(os.path.join(out, 'ground_truth.tum'))
    odom = slam_tum.read_tum(os.path.join(out, 'odometry.tum'))
    errors = [math.hypot(a[1] - b[1], a[2] - b[2]) for a, b in zip(odom, truth)]
    return math.sqrt(sum(e * e for e in errors) / len(errors))


class SlamOfflineTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix='slam_offline_test_')

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def out(self, name):
        return os.path.join(self.tmp, name)

    def test_full_slam_on_the_maze_bag(self):
        out = self.out('maze_slam')
        proc, m = run('maze.bag', out)
        self.assertEqual(proc.returncode, 0, proc.stderr)
        agree = map_agreement.agreement(os.path.join(out, 'map.yaml'),
                                        os.path.join(WORLDS, 'maze.yaml'))
        odom = odometry_rmse(out)
        print('maze full SLAM: RMSE %.4f m, max %.4f m, final %.4f m (odometry RMSE %.4f m); '
              'map agreement %.1f %% (occupied %.1f %%), coverage %.1f %%, wall faces found %.1f %%, '
              '%d free cells outside the world; %d scans, %.1fx real time, update %.2f ms'
              % (m['rmse_m'], m['max_error_m'], m['final_error_m'], odom,
                 100 * agree['agreement'], 100 * agree['occupied_right'],
                 100 * agree['coverage'], 100 * agree['walls_found'],
                 agree['free_outside_world'], m['scans'],
                                        m['real_time_factor'], m['mean_update_ms']))
        self.assertGreater(m['scans'], 1200)
        self.assertEqual(m['scans_dropped'], 0)
        self.assertLessEqual(m['rmse_m'], 0.05)
        self.assertLessEqual(m['max_error_m'], 0.10)
        self.assertLess(m['rmse_m'], odom / 3.0)
        self.assertGreaterEqual(agree['agreement'], 0.95)
        self.assertGreaterEqual(agree['occupied_right'], 0.9)
        self.assertGreaterEqual(agree['coverage'], 0.85)
        self.assertGreaterEqual(agree['walls_found'], 0.9)
        for name in ('trajectory.tum', 'odometry.tum', 'ground_truth.tum', 'map.pgm'):
            self.assertTrue(os.path.getsize(os.path.join(out, name)) > 0, name)

    def test_odometry_only_mapping_is_much_worse(self):
        out = self.out('maze_mapping')
        proc, m = run('maze.bag', out, '--mode', 'mapping')
        self.assertEqual(proc.returncode, 0, proc.stderr)
        agree = map_agreement.agreement(os.path.join(out, 'map.yaml'),
                                        os.path.join(WORLDS, 'maze.yaml'))
        print('maze odometry-only mapping: RMSE %.4f m, map agreement %.1f %% (occupied %.1f %%)'
              % (m['rmse_m'], 100 * agree['agreement'], 100 * agree['occupied_right']))
        self.assertGreater(m['rmse_m'], 0.1)
        self.assertLess(agree['occupied_right'], 0.8)

    def test_localization_on_the_known_world(self):
        for bag, world in (('maze.bag', 'maze'), ('square.bag', 'arena')):
            out = self.out('loc_' + world)
            proc, m = run(bag, out, '--mode', 'localization', '--map-file',
                          os.path.join(WORLDS, world + '.yaml'))
            self.assertEqual(proc.returncode, 0, proc.stderr)
            print('localization on %s (%s): RMSE %.4f m, max %.4f m, update %.2f ms'
                  % (world, bag, m['rmse_m'], m['max_error_m'], m['mean_update_ms']))
            self.assertLessEqual(m['rmse_m'], 0.05)
            self.assertLessEqual(m['max_error_m'], 0.10)

    def test_deskew_helps_on_the_fast_bag(self):
        results = {}
        for deskew in ('true', 'false'):
            out = self.out('fast_deskew_' + deskew)
            proc, m = run('fast.bag', out, '--set', 'deskew=' + deskew)
            self.assertEqual(proc.returncode, 0, proc.stderr)
            results[deskew] = m
        print('fast bag: de-skew RMSE %.4f / max %.4f m; without %.4f / %.4f m'
              % (results['true']['rmse_m'], results['true']['max_error_m'],
                 results['false']['rmse_m'], results['false']['max_error_m']))
        self.assertLess(results['true']['max_error_m'], results['false']['max_error_m'])
        self.assertLessEqual(results['true']['rmse_m'], 0.05)

    def test_bad_input_fails_with_a_reason(self):
        out = self.out('bad')
        proc = subprocess.run([RUNNER, '/nonexistent/x.bag', '--out', out], stderr=subprocess.PIPE,
                              universal_newlines=True)
        self.assertEqual(proc.returncode, 1)
        self.assertIn('x.bag', proc.stderr)
        proc, _ = run('square.bag', out, '--set', 'k7=1')
        self.assertEqual(proc.returncode, 1)
        self.assertIn("unknown parameter 'k7'", proc.stderr)
        proc, _ = run('square.bag', out, '--set', 'k1=-1')
        self.assertEqual(proc.returncode, 1)
        self.assertIn("'k1'", proc.stderr)
        proc, _ = run('square.bag', out, '--set', 'num_particles=many')
        self.assertIn("'num_particles'", proc.stderr)
        corrupt = os.path.join(self.tmp, 'corrupt.yaml')
        with open(corrupt, 'w') as f:
            f.write('image: nothing.pgm\nresolution: 0.05\n')
        proc, _ = run('square.bag', out, '--mode', 'localization', '--map-file', corrupt)
        self.assertEqual(proc.returncode, 1)
        self.assertIn('corrupt.yaml', proc.stderr)
        proc, _ = run('square.bag', out, '--mode', 'localization')
        self.assertIn("'map_file'", proc.stderr)


if __name__ == '__main__':
    try:
        import rosunit
        rosunit.unitrun('mbot_slam', 'slam_offline', SlamOfflineTest)
    except ImportError:
        unittest.main()
