#!/usr/bin/python3
"""Regenerates the SLAM bags in bags/ by recording the simulator (record_bag.launch).

  square.bag  arena, the seed's 1 m square driven 4 times by drive_square (seed Fig. 9)
  maze.bag    maze world, a depth-first tour through every 0.6 m maze cell and back to the start
  fast.bag    arena, fast loops (0.5 m/s, 3 rad/s turns): where the seed saw maps smear

Usage: record_bags.py [--out DIR] [--only NAME ...] [--rtf F]
Needs the workspace built and sourced (roslaunch must find mbot_slam and mbot_bringup). Each bag
takes its sim duration / rtf of wall time. The simulator is seeded, but recording runs on
wall-clock scheduling, so two recordings are close, not bit-identical.
"""
import argparse
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
WORLDS = os.path.join(HERE, "..", "..", "mbot_sim", "worlds")

MAZE_CELL_M = 0.6
MAZE_COLS, MAZE_ROWS = 6, 5


def read_pgm(path):
    with open(path, "rb") as f:
        data = f.read()
    tokens, pos = [], 0
    while len(tokens) < 4:
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            while data[pos:pos + 1] not in (b"\n", b""):
                pos += 1
            continue
        start = pos
        while not data[pos:pos + 1].isspace():
            pos += 1
        tokens.append(data[start:pos])
    if tokens[0] != b"P5":
        raise ValueError("%s: only binary PGM (P5) is supported" % path)
    width, height = int(tokens[1]), int(tokens[2])
    pixels = data[pos + 1:pos + 1 + width * height]
    return width, height, pixels


def maze_tour(world_yaml):
    """Cell centres of a depth-first tour of the maze's cells, ending back at cell (0, 0)."""
    origin, resolution, image = None, None, None
    with open(world_yaml) as f:
        for line in f:
            key, _, value = line.partition(":")
            if key.strip() == "origin":
                origin = [float(v) for v in value.strip().strip("[]").split(",")]
            elif key.strip() == "resolution":
                resolution = float(value)
            elif key.strip() == "image":
                image = value.strip()
    width, height, pixels = read_pgm(os.path.join(os.path.dirname(world_yaml), image))

    def blocked(x, y):
        col = int((x - origin[0]) / resolution)
        row = height - 1 - int((y - origin[1]) / resolution)
        return pixels[row * width + col] < 128

    def open_between(a, b):
        (ax, ay), (bx, by) = [(c * MAZE_CELL_M, r * MAZE_CELL_M) for c, r in (a, b)]
        return not any(blocked(ax + (bx - ax) * k / 24.0, ay + (by - ay) * k / 24.0) for k in range(25))

    visited, tour = {(0, 0)}, [(0, 0)]

    def visit(cell):
        c, r = cell
        for nxt in ((c + 1, r), (c, r + 1), (c - 1, r), (c, r - 1)):
            if (0 <= nxt[0] < MAZE_COLS and 0 <= nxt[1] < MAZE_ROWS and nxt not in visited
                    and open_between(cell, nxt)):
                visited.add(nxt)
                tour.append(nxt)
                visit(nxt)
                tour.append(cell)

    visit((0, 0))
    if len(visited) != MAZE_COLS * MAZE_ROWS:
        raise RuntimeError("maze tour reached %d of %d cells" % (len(visited), MAZE_COLS * MAZE_ROWS))
    # Drop the waypoints where the tour just passes straight through a cell.
    points = [(c * MAZE_CELL_M, r * MAZE_CELL_M) for c, r in tour]
    keep = [points[0]]
    for prev, cur, nxt in zip(points, points[1:], points[2:]):
        straight = (cur[0] - prev[0]) * (nxt[1] - cur[1]) == (cur[1] - prev[1]) * (nxt[0] - cur[0])
        if not straight or (nxt == prev):
            keep.append(cur)
    keep.append(points[-1])
    return keep[1:]


def fast_loops():
    """Two laps of a 2.4 m x 2.0 m rectangle and a figure through the arena's middle."""
    rect = [(1.2, -1.0), (1.2, 1.0), (-1.2, 1.0), (-1.2, -1.0)]
    return [(0.0, -1.0)] + rect + rect + [(1.2, 1.0), (-1.2, -1.0), (0.0, -1.0), (0.0, 0.0)]


BAGS = {
    "square": dict(world="arena", x=-0.5, y=-0.5, drive="square"),
    "maze": dict(world="maze", waypoints=lambda: maze_tour(os.path.join(WORLDS, "maze.yaml")),
                 linear_mps=0.3, angular_radps=2.0),
    "fast": dict(world="arena", waypoints=fast_loops, linear_mps=0.5, angular_radps=3.0),
}


def record(name, out_dir, rtf):
    spec = BAGS[name]
    bag = os.path.join(out_dir, name + ".bag")
    args = ["roslaunch", "mbot_slam", "record_bag.launch", "bag:=" + bag, "world:=" + spec["world"],
            "rtf:=%g" % rtf]
    for key in ("x", "y", "linear_mps", "angular_radps"):
        if key in spec:
            args.append("%s:=%g" % (key, spec[key]))
    with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False) as f:
        if "waypoints" in spec:
            f.write("waypoints: [%s]\n" % ", ".join("[%.3f, %.3f]" % p for p in spec["waypoints"]()))
            args += ["drive:=waypoints", "waypoints_file:=" + f.name]
        else:
            args += ["drive:=" + spec["drive"]]
    print("record_bags: %s" % " ".join(args), flush=True)
    try:
        subprocess.run(args, check=True, stdout=subprocess.DEVNULL if name else None)
    finally:
        os.unlink(f.name)
    print("record_bags: wrote %s (%.1f MB)" % (bag, os.path.getsize(bag) / 1e6), flush=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=os.path.join(HERE, "..", "..", "..", "bags"))
    parser.add_argument("--only", nargs="*", choices=sorted(BAGS), default=sorted(BAGS))
    parser.add_argument("--rtf", type=float, default=2.0)
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    for name in args.only:
        record(name, os.path.abspath(args.out), args.rtf)
    return 0


if __name__ == "__main__":
    sys.exit(main())
