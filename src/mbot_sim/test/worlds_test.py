#!/usr/bin/python3
"""The worlds in mbot_sim/worlds are what scripts/make_worlds.py makes (`--check`, which also
runs the generator's own checks of every world: the start disc is free and every room or cell is
reachable from it), and a file changed by hand is caught. Needs no roscore."""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, '..', 'scripts', 'make_worlds.py')
WORLDS = os.path.join(HERE, '..', 'worlds')


def check(directory):
    return subprocess.run(['/usr/bin/python3', SCRIPT, '--out', directory, '--check'],
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          universal_newlines=True, check=False)


class WorldsTest(unittest.TestCase):
    def test_worlds_are_generated(self):
        r = check(WORLDS)
        self.assertEqual(r.returncode, 0, r.stdout)
        for name in ('maze', 'arena', 'office', 'campus', 'wing'):
            for ext in ('.pgm', '.yaml'):
                self.assertTrue(os.path.exists(os.path.join(WORLDS, name + ext)), name + ext)

    def test_a_changed_file_is_caught(self):
        with tempfile.TemporaryDirectory() as d:
            for f in os.listdir(WORLDS):
                shutil.copy(os.path.join(WORLDS, f), d)
            with open(os.path.join(d, 'wing.pgm'), 'r+b') as f:
                f.seek(-1, os.SEEK_END)
                last = f.read(1)
                f.seek(-1, os.SEEK_END)
                f.write(bytes([last[0] ^ 0xFF]))
            r = check(d)
            self.assertNotEqual(r.returncode, 0, r.stdout)
            self.assertIn('wing.pgm', r.stdout)


if __name__ == '__main__':
    try:
        import rosunit
    except ImportError:
        unittest.main()
    else:
        rosunit.unitrun('mbot_sim', 'worlds', WorldsTest)
