#!/usr/bin/python3
"""rostest (driver_sim_time.test): mbot_driver with use_sim_time, connected to a fake Pico for
2 s before the first /clock message, then with a clock starting at 100 s.

Before the clock, ROS time is 0: the driver must neither synchronise the Pico to it nor publish
frames stamped from it (they would lie minutes before the robot's other data). Once the clock
runs, encoders come, stamped on it."""
import os
import struct
import sys
import threading
import time
import unittest

import rospy
import rostest
from mbot_msgs.msg import WheelEncoders
from rosgraph_msgs.msg import Clock

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fake_pico  # noqa: E402

CLOCK_START_S = 100.0


class DriverSimTimeTest(unittest.TestCase):
    def test_no_frame_or_sync_before_the_clock(self):
        rospy.init_node('driver_sim_time_test')
        pico = fake_pico.FakePico(rospy.get_param('~port'))
        stamps = []
        rospy.Subscriber('/mbot/encoders', WheelEncoders,
                         lambda m: stamps.append(m.header.stamp.to_sec()))
        clock_pub = rospy.Publisher('/clock', Clock, queue_size=10)
        try:
            time.sleep(2.0)  # the driver connects to the Pico, with no clock
            self.assertEqual(stamps, [], 'encoders published before the first /clock')
            syncs = pico.frames(fake_pico.TIMESYNC)
            self.assertEqual(syncs, [], 'TIMESYNC sent before the first /clock: %s'
                             % [struct.unpack('<q', p)[0] for _, p in syncs])

            stop = threading.Event()

            def run_clock():
                t0 = time.time()
                while not stop.is_set():
                    clock_pub.publish(Clock(clock=rospy.Time.from_sec(
                        CLOCK_START_S + time.time() - t0)))
                    time.sleep(0.005)

            clock = threading.Thread(target=run_clock, daemon=True)
            clock.start()
            end = time.time() + 10.0
            while time.time() < end and len(stamps) < 20:
                time.sleep(0.05)
            stop.set()
            clock.join()
            self.assertGreaterEqual(len(stamps), 20, 'no encoders once the clock ran')
            self.assertGreaterEqual(min(stamps), CLOCK_START_S, 'an encoder stamp before the clock')
            syncs = [struct.unpack('<q', p)[0] * 1e-6 for _, p in pico.frames(fake_pico.TIMESYNC)]
            self.assertTrue(syncs)
            self.assertGreaterEqual(min(syncs), CLOCK_START_S, 'a TIMESYNC before the clock')
        finally:
            pico.close()


if __name__ == '__main__':
    rostest.rosrun('mbot_driver', 'driver_sim_time', DriverSimTimeTest)
