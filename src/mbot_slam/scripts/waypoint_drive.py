#!/usr/bin/python3
"""Drives the simulated MBot through a list of waypoints, steering on the simulator's ground truth.

A data-generation tool for recording SLAM bags (scripts/record_bags.py), not a navigation stack:
it reads /mbot_sim/ground_truth, which only the simulator has. For each waypoint [x, y] (world
frame, metres) it turns in place until facing it, then drives towards it, correcting its heading,
and moves on within ~tolerance_m. Publishes /cmd_vel; exits 0 when the last waypoint is reached
(so a launch file with required="true" ends the recording), 1 on timeout.

Parameters: ~waypoints (list of [x, y]), ~linear_mps (0.25), ~angular_radps (1.5),
~tolerance_m (0.05), ~timeout_s (sim time, 600), ~settle_s (sim time to stand still before and
after, 1.0).
"""
import math
import sys

import rospy
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry


def yaw_of(q):
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


def main():
    rospy.init_node("waypoint_drive")
    waypoints = rospy.get_param("~waypoints")
    if not isinstance(waypoints, list) or not waypoints or any(
            not isinstance(w, list) or len(w) != 2 for w in waypoints):
        rospy.logfatal("waypoint_drive: ~waypoints must be a non-empty list of [x, y]")
        sys.exit(2)
    v_max = float(rospy.get_param("~linear_mps", 0.25))
    w_max = float(rospy.get_param("~angular_radps", 1.5))
    tol = float(rospy.get_param("~tolerance_m", 0.05))
    timeout = float(rospy.get_param("~timeout_s", 600.0))
    settle = float(rospy.get_param("~settle_s", 1.0))

    pose = [None]

    def on_truth(msg):
        p = msg.pose.pose
        pose[0] = (p.position.x, p.position.y, yaw_of(p.orientation))

    pub = rospy.Publisher("cmd_vel", Twist, queue_size=1)
    rospy.Subscriber("mbot_sim/ground_truth", Odometry, on_truth, queue_size=1)
    while not rospy.is_shutdown() and (pose[0] is None or rospy.Time.now().to_sec() == 0.0):
        rospy.sleep(0.05)
    start = rospy.Time.now().to_sec()
    rospy.sleep(settle)

    rate = rospy.Rate(50)
    index = 0
    turning = True
    while not rospy.is_shutdown() and index < len(waypoints):
        if rospy.Time.now().to_sec() - start > timeout:
            pub.publish(Twist())
            rospy.logerr("waypoint_drive: timed out at waypoint %d of %d", index, len(waypoints))
            sys.exit(1)
        x, y, th = pose[0]
        gx, gy = waypoints[index]
        dist = math.hypot(gx - x, gy - y)
        cmd = Twist()
        if dist < tol:
            index += 1
            turning = True
        else:
            err = wrap(math.atan2(gy - y, gx - x) - th)
            if turning and abs(err) < 0.05:
                turning = False
            if not turning and abs(err) > 0.6:
                turning = True
            cmd.angular.z = max(-w_max, min(w_max, 3.0 * err))
            if not turning:
                cmd.linear.x = min(v_max, 1.5 * dist + 0.05) * max(0.0, math.cos(err))
        pub.publish(cmd)
        rate.sleep()
    pub.publish(Twist())
    rospy.sleep(settle)
    pub.publish(Twist())
    rospy.loginfo("waypoint_drive: reached %d waypoints in %.1f s", len(waypoints),
                  rospy.Time.now().to_sec() - start)


if __name__ == "__main__":
    main()
