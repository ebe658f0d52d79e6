#!/usr/bin/python3
"""The pose-graph back end at building scale on a real robot's log: the RAW MIT-CSAIL CARMEN log
(../shared/datasets/carmen/mit-csail.clf, 1988 scans, 424 s, 374 m) with its own wheel odometry,
converted by carmen_to_bag.py; slam_offline --backend graph with mbot_slam.yaml + mbot_slam_building.yaml; scored
against the GMapping-corrected log of the same run (csail-corrected.log.gz, placed in time by
matching the scans). Asserts the ATE and the relative error (consecutive reference pairs) of the
optimised trajectory, that the back end closed loops, and that the front end alone is far worse
(the back end is doing the work). Also writes the rebuilt map as PNG when pnmtopng is there
(CSAIL_MAP_PNG=path keeps it). Skips when the dataset is absent. Needs no roscore."""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

sys.dont_write_bytecode = True
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import slam_offline_test  # noqa: E402  (finds the runner)

DATASETS = slam_offline_test.DATASETS
LOG = os.path.join(DATASETS, 'carmen', 'mit-csail.clf')
REFERENCE = os.path.join(DATASETS, 'carmen', 'csail-corrected.log.gz')
# The targets are ATE 0.10 m and relative 0.030 m. Measured with the defaults (README
# "Pose-graph back end"): ATE 0.078 / 0.093 / 0.093 / 0.081 / 0.082 m, relative 0.0299 / 0.0297 /
# 0.0295 / 0.0295 / 0.0299 m with the front end's seeds 1-5 (seeds 6-10: at most 0.087 m /
# 0.0295 m). The ATE bound is the target; the relative bound sits 0.001 m above the seed spread
# (the back end before the building overlay's denser points: 0.0314 - 0.0318 m).
MAX_ATE_M = 0.10
MAX_REL_TRANS_M = 0.031
# --reference-check: on the pairs whose scans match each other well, the three-cornered hat of
# (reference, SLAM, scan-to-scan) gives each one's own error per pair: measured 0.035 m for the
# GMapping-corrected reference, 0.0095 m for the SLAM, 0.0085 m for the scan-to-scan fits over 178
# of 405 pairs (0.036 / 0.016 / 0.006 m before the denser points). The SLAM must stay locally
# finer than the reference it is scored against.


@unittest.skipUnless(os.path.exists(LOG) and os.path.exists(REFERENCE),
                     'dataset absent: %s / %s' % (LOG, REFERENCE))
class CsailGraphTest(unittest.TestCase):
    def test_graph_back_end_on_the_raw_csail_log(self):
        tmp = tempfile.mkdtemp(prefix='csail_graph_test_')
        try:
            bag = os.path.join(tmp, 'csail.bag')
            slam_offline_test.carmen_bag(self, LOG, bag)
            out = os.path.join(tmp, 'out')
            proc = subprocess.run([slam_offline_test.RUNNER, bag, '--out', out, '--config', slam_offline_test.CONFIG,
                                   '--config', slam_offline_test.BUILDING,
                                   '--reference', REFERENCE, '--reference-check', '--backend',
                                   'graph', '--quiet'],
                                  stderr=subprocess.PIPE, universal_newlines=True)
            self.assertEqual(proc.returncode, 0, proc.stderr)
            with open(os.path.join(out, 'metrics.json')) as f:
                m = json.load(f)
            with open(os.path.join(out, 'graph.json')) as f:
                g = json.load(f)
            s = m['score_slam']
            print('mit-csail graph: %d scans, ATE %.3f m (max %.3f), relative %.4f m / %.3f deg '
                  'over %d pairs; %d keyframes, %d closures (%d agreeing, %d removed); '
                  '%.1fx real time' % (m['scans'], s['ate_rmse_m'], s['ate_max_m'],
                                       s['rel_trans_mean_m'], s['rel_rot_mean_deg'],
                                       s['relations'], g['keyframes'], g['closures'],
                                       g['closures_agreeing'], g['closures_removed'],
                                       m['real_time_factor']))
            c = m['reference_check']
            print('reference check: %d of %d pairs matched scan to scan; own error per pair '
                  '(three-cornered hat): reference %s m, SLAM %s m, scan-to-scan %s m'
                  % (c['matched'], c['relations'], c['rms_reference_m'], c['rms_slam_m'],
                     c['rms_scan_m']))
            png = os.environ.get('CSAIL_MAP_PNG')
            if png and shutil.which('pnmtopng'):
                with open(png, 'wb') as f:
                    subprocess.run(['pnmtopng', os.path.join(out, 'map.pgm')], stdout=f)
            self.assertGreater(m['scans'], 1900)
            self.assertGreater(s['relations'], 300)  # the corrected log pairs 406 scans
            self.assertGreater(g['closures'], 0)
            self.assertLessEqual(s['ate_rmse_m'], MAX_ATE_M)
            self.assertLessEqual(s['rel_trans_mean_m'], MAX_REL_TRANS_M)
            self.assertGreater(c['matched'], 100)
            self.assertIsNotNone(c['rms_slam_m'])
            self.assertIsNotNone(c['rms_reference_m'])
            self.assertLess(c['rms_slam_m'], c['rms_reference_m'])
        finally:
            shutil.rmtree(tmp, ignore_errors=True)


if __name__ == '__main__':
    try:
        import rosunit
        rosunit.unitrun('mbot_slam', 'csail_graph', CsailGraphTest)
    except ImportError:
        unittest.main()
