#!/usr/bin/python3
"""rostest: teleop_keyboard on a pseudo-terminal.

Types at it like a terminal with auto-repeat does and checks /cmd_vel: 10 Hz while a key is held,
one zero on release and on space, nothing while idle, speed keys, and that the terminal is put
back (canonical mode, echo) on SIGINT. Also: no terminal, or a bad parameter, stops it with a
message.

The exact timing of a held key (repeat delay, repeat timeout) is KeyHold's, unit-tested with
injected time (key_mapping_test.cpp); here the bounds are loose, for a loaded machine: the
teleop under test waits 0.3 s for a repeat instead of 0.15 s, so the typing thread may lag that
much behind its 33 ms repeats without a release being seen.
"""
import os
import signal
import subprocess
import termios
import threading
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import Twist

PKG = 'mbot_teleop'
REPEAT_TIMEOUT_S = 0.3  # the teleop under test's repeat_key_timeout_s (default 0.15)


class Teleop:
    """teleop_keyboard with a pty as its terminal."""

    def __init__(self, name):
        self.master, self.slave = os.openpty()
        self.proc = subprocess.Popen(['rosrun', PKG, 'teleop_keyboard', '__name:=' + name],
                                     stdin=self.slave, stdout=self.slave, stderr=self.slave,
                                     start_new_session=True)
        self.output = b''
        self.reader = threading.Thread(target=self._drain, daemon=True)
        self.reader.start()

    def _drain(self):
        while True:
            try:
                data = os.read(self.master, 1024)
            except OSError:
                return
            if not data:
                return
            self.output += data

    def lflag(self):
        return termios.tcgetattr(self.slave)[3]

    def raw(self):
        return not self.lflag() & (termios.ICANON | termios.ECHO)

    def type(self, keys):
        os.write(self.master, keys.encode() if isinstance(keys, str) else keys)

    def hold(self, key, seconds, delay=0.5, period=0.033):
        """A held key as a terminal reports it: one byte, the repeat delay, then repeats."""
        end = time.time() + seconds
        self.type(key)
        time.sleep(min(delay, seconds))
        while time.time() < end:
            self.type(key)
            time.sleep(period)

    def close(self):
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        os.close(self.master)
        os.close(self.slave)


def wait_for(predicate, timeout):
    end = time.time() + timeout
    while time.time() < end:
        if predicate():
            return True
        time.sleep(0.02)
    return predicate()


class TeleopKeyboardTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('teleop_keyboard_test')
        cls.lock = threading.Lock()
        cls.msgs = []
        rospy.Subscriber('/cmd_vel', Twist, cls.on_cmd)

    @classmethod
    def on_cmd(cls, msg):
        with cls.lock:
            cls.msgs.append((time.time(), round(msg.linear.x, 6), round(msg.angular.z, 6)))

    def since(self, t):
        with self.lock:
            return [m for m in self.msgs if m[0] >= t]

    def start(self, name):
        teleop = Teleop(name)
        self.addCleanup(teleop.close)
        self.assertTrue(wait_for(teleop.raw, 20.0), 'teleop never put the terminal in raw mode')
        # Wait for the test's subscription to be connected to the new publisher.
        self.assertTrue(wait_for(lambda: teleop.output.count(b'speeds:') > 0, 10.0))
        time.sleep(1.0)
        return teleop

    def test_keys_drive_release_stops_and_sigint_restores_the_terminal(self):
        rospy.set_param('/teleop_under_test/repeat_key_timeout_s', REPEAT_TIMEOUT_S)
        teleop = self.start('teleop_under_test')
        lflag_before = termios.ICANON | termios.ECHO

        # Hold 'i' for 2 s: forward at the default 0.2 m/s, published at about 10 Hz.
        t0 = time.time()
        teleop.hold('i', 2.0)
        t_release = time.time()
        time.sleep(0.6)
        held = [m for m in self.since(t0) if m[0] < t_release]
        self.assertTrue(held, 'nothing published while a key was held')
        self.assertTrue(all(m[1:] == (0.2, 0.0) for m in held), held)
        self.assertGreaterEqual(len(held), 10, held)
        self.assertLessEqual(len(held), 30, held)
        # The last repeat came just before t_release; the key counts as held for up to
        # repeat_key_timeout_s after it, then exactly one zero, then silence.
        time.sleep(REPEAT_TIMEOUT_S)
        after = self.since(t_release)
        zeros = [m for m in after if m[1:] == (0.0, 0.0)]
        self.assertEqual(len(zeros), 1, 'one stop on release, then silence: %s' % after)
        self.assertEqual(after[-1], zeros[0], after)
        self.assertLess(zeros[0][0] - t_release, REPEAT_TIMEOUT_S + 0.5, 'release noticed too late')
        self.assertTrue(all(m[0] - t_release < REPEAT_TIMEOUT_S + 0.3
                            for m in after if m[1:] == (0.2, 0.0)), after)

        # One tap of 'j': turn left (1.0 rad/s) until the first-key timeout, then stop.
        t1 = time.time()
        teleop.type('j')
        time.sleep(1.2)
        tap = self.since(t1)
        self.assertEqual(tap[0][1:], (0.0, 1.0), tap)
        self.assertEqual(tap[-1][1:], (0.0, 0.0), tap)
        turning = [m for m in tap if m[1:] == (0.0, 1.0)]
        self.assertGreaterEqual(turning[-1][0] - turning[0][0], 0.5, tap)

        # Faster, then hold the back-right key, then space stops at once.
        teleop.type('+')
        t2 = time.time()
        teleop.hold('.', 0.8)
        t_space = time.time()
        teleop.type(' ')
        time.sleep(0.4)
        moves = self.since(t2)
        self.assertEqual(moves[0][1:], (-0.22, 1.1), moves)
        stops = [m for m in moves if m[0] >= t_space]
        self.assertTrue(stops and stops[0][1:] == (0.0, 0.0), moves)
        self.assertLess(stops[0][0] - t_space, 0.5)

        # Hold a key and interrupt: a last zero, exit 0, terminal back in canonical echo mode.
        t3 = time.time()
        teleop.type('w')
        time.sleep(0.2)
        os.killpg(teleop.proc.pid, signal.SIGINT)
        self.assertEqual(teleop.proc.wait(timeout=15), 0, teleop.output.decode(errors='replace'))
        time.sleep(0.3)
        last = self.since(t3)
        self.assertEqual(last[0][1:], (0.22, 0.0), last)  # still the faster speed
        self.assertEqual(last[-1][1:], (0.0, 0.0), last)
        self.assertEqual(teleop.lflag() & lflag_before, lflag_before, 'terminal not restored')

    def test_quit_key_restores_the_terminal(self):
        teleop = self.start('teleop_quit')
        teleop.type('q')
        self.assertEqual(teleop.proc.wait(timeout=15), 0)
        self.assertFalse(teleop.raw())

    def test_needs_a_terminal_and_valid_parameters(self):
        proc = subprocess.run(['rosrun', PKG, 'teleop_keyboard', '__name:=teleop_no_tty'],
                              stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True, timeout=30)
        self.assertEqual(proc.returncode, 1)
        self.assertIn('not a terminal', proc.stderr)
        rospy.set_param('/teleop_bad/linear_mps', 1.0)  # above max_linear_mps (0.5)
        proc = subprocess.run(['rosrun', PKG, 'teleop_keyboard', '__name:=teleop_bad'],
                              stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True, timeout=30)
        self.assertEqual(proc.returncode, 1)
        self.assertIn('linear_mps', proc.stderr)
        rospy.set_param('/teleop_typo/rate_hx', 10.0)
        proc = subprocess.run(['rosrun', PKG, 'teleop_keyboard', '__name:=teleop_typo'],
                              stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True, timeout=30)
        self.assertEqual(proc.returncode, 1)
        self.assertIn('rate_hx', proc.stderr)


if __name__ == '__main__':
    rostest.rosrun(PKG, 'teleop_keyboard_test', TeleopKeyboardTest)
