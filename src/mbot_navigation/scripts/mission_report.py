#!/usr/bin/python3
"""mission_report: watches an exploration mission and reports it when the explorer is done.

Waits for frontier_explorer's status `done` (or `failed`, or ~timeout_s of sim time), then
  - saves the SLAM map through mbot_slam's ~save_map (PGM + YAML) into ~output_dir,
  - draws map + ground-truth and SLAM trajectories into ~output_dir/explore.png,
  - prints ONE summary line: time, explored area, share of the reachable free space that is known
    (when ~world_file is given), collisions, final pose error (SLAM vs ground truth) and distance
    from home,
  - and reports in the JSON what a comparison of explorers needs: `explore_done_s` (sim time
    from the first exploring status until the explorer first leaves exploring, i.e. starts home
    or stops), `coverage_99_s` (until 99 % of the reachable free space was known; sampled every
    2 s of sim time; `coverage_90_s` and `coverage_95_s` likewise), `path_length_m` (ground
    truth), `path_to_done_m` (the part of it driven from the first exploring status until
    explore_done_s: divided by the controller's top speed, a lower bound on explore_done_s for
    that route, so a time can be split into route and driving) and, with ~world_file,
    `wall_precision` (map_agreement's share of occupied map cells within 1.5 cells of a world
    wall),
  - publishes the numbers as JSON on ~summary (std_msgs/String, latched), writes ~report_file,
  - and exits when ~exit_when_done (the launch file marks it required: everything shuts down).

Ground truth (/mbot_sim/ground_truth, /mbot_sim/collisions) exists only in the simulator; on a
real robot those fields are reported as null.
"""
import json
import math
import os
import sys
import threading

import numpy as np
import rospkg
import rospy
from geometry_msgs.msg import PoseWithCovarianceStamped
from mbot_msgs.msg import NavStatus
from mbot_msgs.srv import SaveMap
from nav_msgs.msg import OccupancyGrid, Odometry, Path
from std_msgs.msg import String, UInt32

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.join(rospkg.RosPack().get_path('mbot_slam'), 'scripts'))
import map_agreement  # noqa: E402  (map_server reader)


def reachable_cells(world, start_xy, clearance_m):
    """World-frame centres (xs, ys) of the reachable free cells of the world.

    Reachable: world free cells 4-connected to the start cell through free cells whose centre is
    at least clearance_m from every occupied world cell (where the robot's centre can go), plus
    the free cells within clearance_m of those (what a robot there has beside it)."""
    grid, res = world['grid'], world['resolution']
    ox, oy = world['origin']
    h, w = grid.shape
    occ = grid == 100
    r = int(math.ceil(clearance_m / res))

    def dilate(mask, strict):
        """Cells within clearance_m (strictly closer when strict) of a set cell."""
        pad = np.pad(mask, r)
        out = np.zeros_like(mask)
        for dr in range(-r, r + 1):
            for dc in range(-r, r + 1):
                d2 = (dr * dr + dc * dc) * res * res
                if d2 < clearance_m ** 2 or (not strict and d2 <= clearance_m ** 2):
                    out |= pad[r + dr:r + dr + h, r + dc:r + dc + w]
        return out

    near = dilate(occ, True)
    centre_ok = (grid == 0) & ~near
    sc, sr = int((start_xy[0] - ox) / res), int((start_xy[1] - oy) / res)
    seen = np.zeros_like(occ)
    if not (0 <= sr < h and 0 <= sc < w and centre_ok[sr, sc]):
        return 0, 0.0
    stack = [(sr, sc)]
    seen[sr, sc] = True
    while stack:
        rr, cc = stack.pop()
        for nr, nc in ((rr + 1, cc), (rr - 1, cc), (rr, cc + 1), (rr, cc - 1)):
            if 0 <= nr < h and 0 <= nc < w and centre_ok[nr, nc] and not seen[nr, nc]:
                seen[nr, nc] = True
                stack.append((nr, nc))
    reach = dilate(seen, False) & (grid == 0)
    rows, cols = np.nonzero(reach)
    return ox + (cols + 0.5) * res, oy + (rows + 0.5) * res


def known_fraction(xs, ys, slam_msg):
    """Share of the points (xs, ys) whose cell is known (free or occupied) in the SLAM map."""
    if not len(xs):
        return 0.0
    info = slam_msg.info
    data = np.array(slam_msg.data, dtype=np.int16).reshape(info.height, info.width)
    mc = np.floor((xs - info.origin.position.x) / info.resolution).astype(int)
    mr = np.floor((ys - info.origin.position.y) / info.resolution).astype(int)
    inside = (mc >= 0) & (mr >= 0) & (mc < info.width) & (mr < info.height)
    known = np.zeros(len(xs), dtype=bool)
    known[inside] = data[mr[inside], mc[inside]] >= 0
    return float(known.mean())


def reachable_known(world, slam_msg, start_xy, clearance_m):
    """(reachable free cells of the world, share of them known in the SLAM map)."""
    xs, ys = reachable_cells(world, start_xy, clearance_m)
    if not len(xs):
        return 0, 0.0
    return int(len(xs)), known_fraction(xs, ys, slam_msg)


def path_length(truth, t0=None, t1=None):
    """Length (m) of the ground-truth polyline [(t, x, y), ...], or of its part from t0 to t1
    (sim seconds; None: from the start, to the end)."""
    pts = [p for p in truth if (t0 is None or p[0] >= t0) and (t1 is None or p[0] <= t1)]
    return float(sum(math.hypot(b[1] - a[1], b[2] - a[2]) for a, b in zip(pts, pts[1:])))


class MissionReport:
    def __init__(self):
        self.lock = threading.Lock()
        self.world_file = rospy.get_param('~world_file', '')
        self.output_dir = os.path.expanduser(rospy.get_param('~output_dir', '~/.ros/mbot_explore'))
        self.report_file = rospy.get_param('~report_file', '')
        self.timeout_s = float(rospy.get_param('~timeout_s', 900.0))
        self.clearance_m = float(rospy.get_param('~robot_clearance_m', 0.15))
        self.exit_when_done = bool(rospy.get_param('~exit_when_done', True))
        # The start pose (the home the explorer returns to); the launch file passes its x, y.
        self.home = (float(rospy.get_param('~home_x', 0.0)), float(rospy.get_param('~home_y', 0.0)))
        self.status = None
        self.started = None
        self.explore_done = None  # when the explorer first left `exploring`
        # When 90, 95 and 99 % of the reachable free space were first known (sim time).
        self.coverage_at = {0.90: None, 0.95: None, 0.99: None}
        self.reach = None         # (xs, ys) of the reachable free world cells, computed once
        self.map = None
        self.truth = []   # (t, x, y)
        self.slam = None  # last PoseWithCovarianceStamped
        self.trajectory = None
        self.collisions = None
        self.summary_pub = rospy.Publisher('~summary', String, queue_size=1, latch=True)
        rospy.Subscriber('frontier_explorer/status', NavStatus, self.on_status)
        rospy.Subscriber('map', OccupancyGrid, self.on_map)
        rospy.Subscriber('mbot_sim/ground_truth', Odometry, self.on_truth)
        rospy.Subscriber('mbot_sim/collisions', UInt32, self.on_collisions)
        rospy.Subscriber('slam/pose', PoseWithCovarianceStamped, self.on_slam)
        rospy.Subscriber('slam/trajectory', Path, self.on_trajectory)

    def on_status(self, msg):
        with self.lock:
            self.status = msg
            if self.started is None and msg.state == 'exploring':
                self.started = rospy.Time.now()
            elif (self.started is not None and self.explore_done is None and
                  msg.state in ('returning_home', 'done', 'failed')):
                self.explore_done = rospy.Time.now()

    def on_map(self, msg):
        with self.lock:
            self.map = msg

    def on_truth(self, msg):
        p = msg.pose.pose.position
        with self.lock:
            if not self.truth or math.hypot(p.x - self.truth[-1][1], p.y - self.truth[-1][2]) > 0.01:
                self.truth.append((msg.header.stamp.to_sec(), p.x, p.y))

    def on_collisions(self, msg):
        self.collisions = int(msg.data)

    def on_slam(self, msg):
        self.slam = msg

    def on_trajectory(self, msg):
        self.trajectory = msg

    def sample_coverage(self, now):
        """Records when 90, 95 and 99 % of the reachable free space are first known (needs
        ~world_file)."""
        with self.lock:
            m, started = self.map, self.started
        pending = [f for f, t in self.coverage_at.items() if t is None]
        if m is None or started is None or not pending or not self.world_file:
            return
        if self.reach is None:
            self.reach = reachable_cells(map_agreement.load(self.world_file), self.home,
                                         self.clearance_m)
        known = known_fraction(self.reach[0], self.reach[1], m)
        for f in pending:
            if known >= f:
                self.coverage_at[f] = now

    def wait(self):
        rate = rospy.Rate(5)
        t0 = None
        last_sample = None
        while not rospy.is_shutdown():
            now = rospy.Time.now()
            if t0 is None and not now.is_zero():
                t0 = now
            if not now.is_zero() and (last_sample is None or (now - last_sample).to_sec() >= 2.0):
                last_sample = now
                self.sample_coverage(now)
            with self.lock:
                state = self.status.state if self.status else None
            if state in ('done', 'failed'):
                return state
            if t0 is not None and (now - t0).to_sec() > self.timeout_s:
                return 'timeout'
            try:
                rate.sleep()
            except rospy.ROSInterruptException:
                return 'interrupted'
        return 'interrupted'

    def save_map(self):
        os.makedirs(self.output_dir, exist_ok=True)
        path = os.path.join(self.output_dir, 'map.yaml')
        try:
            rospy.wait_for_service('mbot_slam/save_map', timeout=10.0)
            res = rospy.ServiceProxy('mbot_slam/save_map', SaveMap)(path)
            return path if res.success else None
        except (rospy.ROSException, rospy.ServiceException) as e:
            rospy.logerr('mission_report: map not saved: %s', e)
            return None

    def draw(self, png):
        import matplotlib
        matplotlib.use('Agg')
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(7, 6))
        m = self.map
        if m is not None:
            info = m.info
            data = np.array(m.data, dtype=np.int16).reshape(info.height, info.width)
            img = np.where(data < 0, 0.75, np.where(data >= 50, 0.0, 1.0))
            x0, y0 = info.origin.position.x, info.origin.position.y
            ax.imshow(img, cmap='gray', vmin=0, vmax=1, origin='lower', interpolation='nearest',
                      extent=[x0, x0 + info.width * info.resolution,
                              y0, y0 + info.height * info.resolution])
            # Zoom to the walls found and the path driven (stray free rays do not count).
            rows, cols = np.nonzero(data >= 50)
            xs = list(x0 + (cols + 0.5) * info.resolution) + [t[1] for t in self.truth]
            ys = list(y0 + (rows + 0.5) * info.resolution) + [t[2] for t in self.truth]
            if xs:
                ax.set_xlim(min(xs) - 0.3, max(xs) + 0.3)
                ax.set_ylim(min(ys) - 0.3, max(ys) + 0.3)
        if self.truth:
            t = np.array(self.truth)
            ax.plot(t[:, 1], t[:, 2], '-', color='tab:green', lw=1.5, label='ground truth')
            ax.plot(self.home[0], self.home[1], 'o', color='tab:blue', label='start')
            ax.plot(t[-1, 1], t[-1, 2], 'x', color='tab:red', ms=10, label='end')
        if self.trajectory is not None and self.trajectory.poses:
            xs = [p.pose.position.x for p in self.trajectory.poses]
            ys = [p.pose.position.y for p in self.trajectory.poses]
            ax.plot(xs, ys, '--', color='tab:orange', lw=1.0, label='SLAM pose')
        ax.set_aspect('equal')
        ax.set_xlabel('x (m)')
        ax.set_ylabel('y (m)')
        ax.set_title('MBot exploration: map and trajectory')
        ax.legend(loc='upper right', fontsize=8)
        fig.tight_layout()
        fig.savefig(png, dpi=110)
        plt.close(fig)

    def report(self, outcome):
        with self.lock:
            now = rospy.Time.now()
            start = self.started
            r = {'outcome': outcome,
                 'message': self.status.message if self.status else '',
                 'time_s': round((now - start).to_sec(), 1) if start else None}
            m = self.map
            if m is not None:
                data = np.array(m.data, dtype=np.int16)
                cell = m.info.resolution ** 2
                r['known_free_m2'] = round(float((data == 0).sum() * cell), 2)
                r['known_m2'] = round(float((data >= 0).sum() * cell), 2)
            home = self.home if self.truth else None
            if self.world_file and m is not None and home is not None:
                world = map_agreement.load(self.world_file)
                n, frac = reachable_known(world, m, home, self.clearance_m)
                r['reachable_free_cells'] = n
                r['reachable_known_fraction'] = round(frac, 4)
            r['collisions'] = self.collisions
            r['explore_done_s'] = (round((self.explore_done - start).to_sec(), 1)
                                   if start and self.explore_done else None)
            for f, t in self.coverage_at.items():
                r['coverage_%d_s' % round(100 * f)] = (round((t - start).to_sec(), 1)
                                                       if start and t else None)
            r['path_length_m'] = round(path_length(self.truth), 2) if self.truth else None
            r['path_to_done_m'] = (round(path_length(self.truth, start.to_sec(),
                                                     self.explore_done.to_sec()), 2)
                                   if self.truth and start and self.explore_done else None)
            if self.truth and self.slam is not None:
                p = self.slam.pose.pose.position
                r['final_pose_error_m'] = round(math.hypot(p.x - self.truth[-1][1],
                                                           p.y - self.truth[-1][2]), 4)
            if home is not None:
                r['home_error_m'] = round(math.hypot(self.truth[-1][1] - home[0],
                                                     self.truth[-1][2] - home[1]), 4)
        r['map_file'] = self.save_map()
        r['wall_precision'] = None
        if self.world_file and r['map_file']:
            try:
                a = map_agreement.agreement(r['map_file'], self.world_file)
                r['wall_precision'] = round(a['occupied_right'], 4)
                r['free_outside_world'] = a['free_outside_world']
            except Exception as e:  # noqa: BLE001 - a scoring failure must not lose the report
                rospy.logerr('mission_report: map not scored: %s', e)
        os.makedirs(self.output_dir, exist_ok=True)
        png = os.path.join(self.output_dir, 'explore.png')
        try:
            self.draw(png)
            r['png_file'] = png
        except Exception as e:  # noqa: BLE001 - a plotting failure must not lose the report
            rospy.logerr('mission_report: no PNG: %s', e)
            r['png_file'] = None
        return r


def line(r):
    def fmt(key, form, missing='n/a'):
        return form % r[key] if r.get(key) is not None else missing
    reach = (' (%.1f %% of the reachable free space)' % (100 * r['reachable_known_fraction'])
             if r.get('reachable_known_fraction') is not None else '')
    return ('mission: %s in %s s sim time, explored %s m^2 free%s, %s collisions, '
            'final pose error %s m, %s m from home; map %s, picture %s'
            % (r['outcome'], fmt('time_s', '%.1f'), fmt('known_free_m2', '%.2f'), reach,
               fmt('collisions', '%d'), fmt('final_pose_error_m', '%.3f'),
               fmt('home_error_m', '%.3f'), r.get('map_file'), r.get('png_file')))


def main():
    rospy.init_node('mission_report')
    node = MissionReport()
    outcome = node.wait()
    if outcome == 'interrupted':
        return
    r = node.report(outcome)
    text = line(r)
    print(text, flush=True)
    rospy.loginfo(text)
    node.summary_pub.publish(String(data=json.dumps(r)))
    if node.report_file:
        with open(node.report_file + '.tmp', 'w') as f:
            json.dump(r, f, indent=1)
        os.replace(node.report_file + '.tmp', node.report_file)
    if not node.exit_when_done:
        rospy.spin()


if __name__ == '__main__':
    main()
