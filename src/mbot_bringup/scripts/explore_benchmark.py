#!/usr/bin/python3
"""Runs exploration missions (explore.launch, headless, on mbot_sim) over worlds and seeds and
prints one table: per world and seed the time to exploration done, the total (with the return
home), the times to 95 and 99 % of the reachable free space, coverage, collisions, the path
driven until exploration done (over 0.25 m/s: the fastest that route could be done) and in all,
the wall precision of the map left and the distance from home; then the mean per world.

    explore_benchmark.py --worlds maze office --seeds 1 2 3 [--rtf 1] [--jobs 1] [--out DIR]

Every mission gets its own ROS master (port --port-base + n, 11500 by default: two benchmarks at
once need ranges that do not overlap), pty and output folder, so --jobs N runs N at once (each
mission needs about one core at rtf 1: keep N x rtf within the cores you have, or the simulator
falls behind and the times stretch). Times are sim seconds from the explorer's first
`exploring` status (mission_report.py's explore_done_s, time_s, coverage_99_s). The JSON of each
mission stays in DIR (default /tmp/explore_benchmark) and the table is also written to
DIR/table.md. Exit code 1 when a mission did not report."""
import argparse
import json
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

COLUMNS = [('explore_done_s', 'done (s)', '%.1f'), ('time_s', 'total (s)', '%.1f'),
           ('coverage_95_s', '95 % (s)', '%.1f'), ('coverage_99_s', '99 % (s)', '%.1f'),
           ('reachable_known_fraction', 'coverage', '%.3f'),
           ('collisions', 'collisions', '%d'), ('path_to_done_m', 'path to done (m)', '%.1f'),
           ('path_length_m', 'path (m)', '%.1f'),
           ('wall_precision', 'wall precision', '%.3f'), ('home_error_m', 'home (m)', '%.3f')]


def world_path(world):
    """A world name (mbot_sim/worlds/<name>.yaml) or a path to a world YAML."""
    if os.path.exists(world):
        return os.path.abspath(world)
    pkg = subprocess.run(['rospack', 'find', 'mbot_sim'], stdout=subprocess.PIPE,
                         universal_newlines=True, check=True).stdout.strip()
    return os.path.join(pkg, 'worlds', world + '.yaml')


def run_mission(n, world, seed, args):
    name = '%s_seed%d' % (os.path.splitext(os.path.basename(world))[0], seed)
    out = os.path.join(args.out, name)
    os.makedirs(out, exist_ok=True)
    report = os.path.join(out, 'report.json')
    if os.path.exists(report):
        os.remove(report)
    port = args.port_base + n
    env = dict(os.environ, ROS_MASTER_URI='http://localhost:%d' % port)
    cmd = ['roslaunch', '-p', str(port), 'mbot_bringup', 'explore.launch', 'headless:=true',
           'world_file:=%s' % world_path(world), 'seed:=%d' % seed, 'rtf:=%g' % args.rtf,
           'report_file:=%s' % report, 'output_dir:=%s' % out, 'timeout_s:=%g' % args.timeout_s,
           'port:=/tmp/mbot_explore_bench_%d_%d' % (os.getpid(), n)]
    for extra in args.arg:
        cmd.append(extra)
    t0 = time.time()
    with open(os.path.join(out, 'roslaunch.log'), 'w') as log:
        try:
            subprocess.run(cmd, env=env, stdout=log, stderr=subprocess.STDOUT,
                           timeout=args.timeout_s / args.rtf * 2 + 120)
        except subprocess.TimeoutExpired:
            pass
    wall = time.time() - t0
    r = None
    if os.path.exists(report):
        with open(report) as f:
            r = json.load(f)
    print('explore_benchmark: %s: %s (%.0f s wall)' %
          (name, r.get('outcome') if r else 'no report', wall), file=sys.stderr, flush=True)
    return name, r


def fmt(r, key, form):
    v = r.get(key) if r else None
    return form % v if v is not None else 'n/a'


def table(rows):
    lines = ['| world | seed | outcome | ' + ' | '.join(c[1] for c in COLUMNS) + ' |',
             '|' + '---|' * (3 + len(COLUMNS))]
    worlds = []
    for (world, seed), (_, r) in rows:
        if world not in worlds:
            worlds.append(world)
        lines.append('| %s | %d | %s | %s |' % (world, seed, r.get('outcome') if r else 'no report',
                                              ' | '.join(fmt(r, k, f) for k, _, f in COLUMNS)))
    for world in worlds:
        rs = [r for (w, _), (_, r) in rows if w == world and r]
        cells = []
        for key, _, form in COLUMNS:
            vals = [r[key] for r in rs if r.get(key) is not None]
            cells.append((form % (sum(vals) / len(vals)) if form != '%d' else
                          '%d' % sum(vals)) if vals else 'n/a')
        lines.append('| %s | mean | %d/%d done | %s |' % (
            world, sum(1 for r in rs if r.get('outcome') == 'done'),
            sum(1 for (w, _), _ in rows if w == world), ' | '.join(cells)))
    return '\n'.join(lines)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--worlds', nargs='+', default=['maze'],
                   help='mbot_sim world names or world YAML paths')
    p.add_argument('--seeds', nargs='+', type=int, default=[1])
    p.add_argument('--rtf', type=float, default=1.0, help='simulator real-time factor')
    p.add_argument('--jobs', type=int, default=1, help='missions at once')
    p.add_argument('--timeout-s', type=float, default=900.0, help='sim seconds per mission')
    p.add_argument('--out', default='/tmp/explore_benchmark')
    p.add_argument('--port-base', type=int, default=11500,
                   help='mission n gets ROS master port PORT_BASE + n (two benchmarks at once: '
                   'give them ranges that do not overlap)')
    p.add_argument('--arg', action='append', default=[],
                   help='extra roslaunch argument for every mission, e.g. --arg x:=0.2')
    args = p.parse_args(argv)
    if args.rtf <= 0 or args.jobs < 1 or args.timeout_s <= 0:
        p.error('--rtf and --timeout-s must be > 0, --jobs >= 1')
    os.makedirs(args.out, exist_ok=True)
    jobs = [(w, s) for w in args.worlds for s in args.seeds]
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(lambda js: run_mission(js[0], js[1][0], js[1][1], args),
                                enumerate(jobs)))
    rows = [((os.path.splitext(os.path.basename(w))[0], s), res)
            for (w, s), res in zip(jobs, results)]
    text = table(rows)
    print(text)
    with open(os.path.join(args.out, 'table.md'), 'w') as f:
        f.write(text + '\n')
    return 0 if all(r for _, (_, r) in rows) else 1


if __name__ == '__main__':
    sys.exit(main())
