"""Shared by the bad-input and fault suites (bad_input_test.py, faults_test.py): watches the
simulated stack of navigate.launch (ground truth, collisions, SLAM pose, planner and controller
statuses, node PIDs) and drives goals between two cells of the maze's first corridor."""
import math
import threading
import xmlrpc.client

import rosgraph
import rosnode
import rospy
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, Twist
from mbot_msgs.msg import NavStatus
from nav_msgs.msg import Odometry
from sensor_msgs.msg import LaserScan
from std_msgs.msg import UInt32

# Two cells of the maze's start corridor, seen from the start: the robot drives between them.
WAYPOINTS = [(0.0, 1.2, math.pi / 2), (0.0, 0.0, -math.pi / 2)]
STACK_NODES = ['/mbot_sim', '/mbot_driver', '/odometry', '/mbot_slam', '/astar_planner',
               '/motion_controller', '/robot_state_publisher']


def yaw_of(q):
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


class Stack:
    def __init__(self):
        self.lock = threading.Lock()
        self.truth = None
        self.collisions = 0
        self.slam = None          # (receive sim time, PoseWithCovarianceStamped)
        self.planner = None
        self.controller = None
        self.controller_states = []  # (sim time, state) history
        self.scan = None
        self.cmd = None
        rospy.Subscriber('mbot_sim/ground_truth', Odometry, self._on_truth)
        rospy.Subscriber('mbot_sim/collisions', UInt32, self._on_collisions)
        rospy.Subscriber('slam/pose', PoseWithCovarianceStamped, self._on_slam)
        rospy.Subscriber('astar_planner/status', NavStatus, self._on_planner)
        rospy.Subscriber('motion_controller/status', NavStatus, self._on_controller)
        rospy.Subscriber('scan', LaserScan, self._on_scan)
        rospy.Subscriber('cmd_vel', Twist, self._on_cmd)
        self.goal_pub = rospy.Publisher('move_base_simple/goal', PoseStamped, queue_size=1)

    # --- subscriptions -------------------------------------------------------------------------
    def _on_truth(self, msg):
        with self.lock:
            self.truth = msg

    def _on_collisions(self, msg):
        self.collisions = msg.data

    def _on_slam(self, msg):
        with self.lock:
            self.slam = (rospy.get_time(), msg)

    def _on_planner(self, msg):
        self.planner = msg

    def _on_controller(self, msg):
        self.controller = msg
        with self.lock:
            self.controller_states.append((rospy.get_time(), msg.state))

    def _on_scan(self, msg):
        self.scan = msg

    def _on_cmd(self, msg):
        self.cmd = (rospy.get_time(), msg)

    # --- queries -------------------------------------------------------------------------------
    def wait_for(self, cond, limit_s, what):
        end = rospy.get_time() + limit_s
        while not rospy.is_shutdown() and rospy.get_time() < end:
            if cond():
                return True
            rospy.sleep(0.05)
        raise AssertionError('timed out after %.0f s sim time waiting for %s' % (limit_s, what))

    def position(self):
        with self.lock:
            p = self.truth.pose.pose
        return p.position.x, p.position.y, yaw_of(p.orientation)

    def speed(self):
        with self.lock:
            t = self.truth.twist.twist
        return abs(t.linear.x) + abs(t.angular.z)

    def stop_after(self, since):
        """After a cancel at sim time `since`: waits for a zero /cmd_vel sent after it and for the
        robot to stand still, then watches 3 s. Returns (where it stood, how far it moved)."""
        self.wait_for(lambda: self.cmd is not None and self.cmd[0] >= since and
                      self.cmd[1].linear.x == 0.0 and self.cmd[1].angular.z == 0.0, 2.0,
                      'a zero /cmd_vel after the cancel')
        self.wait_for(lambda: self.speed() < 0.01, 3.0, 'the robot to stand still')
        x1, y1, _ = self.position()
        rospy.sleep(3.0)
        x2, y2, _ = self.position()
        return (x1, y1), math.hypot(x2 - x1, y2 - y1)

    def slam_error(self):
        """Distance between the SLAM pose and the ground truth, and the pose's age (sim s)."""
        with self.lock:
            received, msg = self.slam
            p = self.truth.pose.pose.position
        q = msg.pose.pose.position
        return math.hypot(q.x - p.x, q.y - p.y), rospy.get_time() - received

    def node_pids(self, names=STACK_NODES):
        """PID of each node (None when it does not answer)."""
        master = rosgraph.Master('/stack_harness')
        pids = {}
        for name in names:
            try:
                uri = rosnode.get_api_uri(master, name, skip_cache=True)
                code, _, pid = xmlrpc.client.ServerProxy(uri).getPid('/stack_harness')
                pids[name] = pid if code == 1 else None
            except Exception:  # noqa: BLE001 - a dead node answers with any socket error
                pids[name] = None
        return pids

    def wait_ready(self):
        while rospy.get_time() == 0.0 and not rospy.is_shutdown():
            rospy.sleep(0.1)
        self.wait_for(lambda: self.truth is not None and self.slam is not None and
                      self.planner is not None and self.controller is not None and
                      self.scan is not None, 60.0, 'the simulator and the nodes')
        while self.goal_pub.get_num_connections() == 0:
            rospy.sleep(0.1)
        rospy.sleep(3.0)  # localization settles on the start pose

    # --- driving -------------------------------------------------------------------------------
    def send_goal(self, x, y, yaw, frame='map'):
        g = PoseStamped()
        g.header.frame_id = frame
        g.header.stamp = rospy.Time.now()
        g.pose.position.x, g.pose.position.y = x, y
        g.pose.orientation.z, g.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
        self.goal_pub.publish(g)
        # The goal's own stamp: the planner copies the goal into its status, so a status about
        # this goal is found by it. (A status's header stamp is the planner's clock, which may
        # run a /clock tick behind this node's: it cannot tell which goal a status is about.)
        return g.header.stamp

    def start_drive(self):
        """Sends the waypoint farther from the robot and waits until it drives; returns it."""
        x, y, _ = self.position()
        goal = max(WAYPOINTS, key=lambda w: math.hypot(w[0] - x, w[1] - y))
        self.send_goal(*goal)
        self.wait_for(lambda: self.speed() > 0.1, 20.0, 'the robot to drive to %s' % (goal,))
        return goal

    def reach(self, goal, limit_s=60.0):
        """Sends `goal` (again) and waits for goal_reached; returns the ground-truth error."""
        sent = self.send_goal(*goal)
        self.wait_for(lambda: self.controller is not None and
                      self.controller.state == 'goal_reached' and
                      self.controller.header.stamp >= sent, limit_s,
                      'goal %s to be reached' % (goal,))
        rospy.sleep(0.5)
        x, y, _ = self.position()
        return math.hypot(x - goal[0], y - goal[1])
