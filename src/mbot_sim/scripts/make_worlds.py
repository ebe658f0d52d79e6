#!/usr/bin/python3
"""Generates the simulator's worlds as map_server maps (PGM + YAML) in mbot_sim/worlds/.

Worlds (see worlds/README.md):
  maze    BotLab-like maze of 0.6 m cells (6 x 5 cells, 3.6 x 3.0 m), 0.05 m walls, built from a
          fixed seed as a random spanning tree of the cells plus a few extra openings (loops).
  arena   empty walled 4 x 4 m room, (0, 0) at its centre.
  office  12 x 10 m floor: rooms on both sides of a 1.2 m corridor, 0.8 m doorways, furniture.
  campus  24 x 21 m floor (larger than the SLAM grid's default size): 4 x 3 rooms of 6 x 7 m
          joined by 1 m doorways (a random spanning tree of the rooms plus a few extra doors,
          fixed seed) and furniture along the walls.
  wing    24 x 5 m: 4 rooms of 6 x 5 m in a row, made like the campus (longer than the SLAM
          grid's default size, small enough to explore in a test).

Every world is made so that the robot's start pose (0, 0, heading 0) lies in free space, far from
any wall. Output is deterministic: the same script writes byte-identical files on every run, and
`--check` verifies that the files in the output directory are what the script makes.

Pixel values (map_server, negate 0, trinary): 254 = free, 0 = occupied. No unknown cells: a world
is ground truth, every cell is known.

Usage: make_worlds.py [--out DIR] [--check]
"""
import argparse
import os
import random
import sys
import tempfile

import numpy as np

RESOLUTION_M = 0.05
FREE = 254
OCCUPIED = 0
ROBOT_RADIUS_M = 0.10  # MBot Classic plate radius 0.09 m plus a little clearance
MAZE_SEED = 550        # ROB 550
MAZE_COLS, MAZE_ROWS, MAZE_CELL_M = 6, 5, 0.6
MAZE_EXTRA_OPENINGS = 3
CAMPUS_SEED = 2026
CAMPUS_COLS, CAMPUS_ROWS, CAMPUS_ROOM_W_M, CAMPUS_ROOM_H_M = 4, 3, 6.0, 7.0
CAMPUS_EXTRA_DOORS = 3
WING_SEED = 2027
WING_COLS, WING_ROOM_W_M, WING_ROOM_H_M = 4, 6.0, 5.0


class Grid:
    """An occupancy image in metric coordinates. (x, y) = (0, 0) is the image's lower-left corner;
    rectangles are given in metres and snapped to the 0.05 m pixel grid."""

    def __init__(self, width_m, height_m):
        self.w = self._px(width_m)
        self.h = self._px(height_m)
        self.cells = np.full((self.h, self.w), FREE, dtype=np.uint8)  # row 0 = y 0 (bottom)

    @staticmethod
    def _px(metres):
        return int(round(metres / RESOLUTION_M))

    def fill(self, x0, y0, x1, y1, value=OCCUPIED):
        """Sets the pixels of [x0, x1) x [y0, y1) (metres) to value."""
        c0, c1 = sorted((self._px(x0), self._px(x1)))
        r0, r1 = sorted((self._px(y0), self._px(y1)))
        assert 0 <= c0 < c1 <= self.w and 0 <= r0 < r1 <= self.h, (x0, y0, x1, y1)
        self.cells[r0:r1, c0:c1] = value

    def border(self, thickness_m):
        t = self._px(thickness_m)
        self.cells[:t, :] = OCCUPIED
        self.cells[-t:, :] = OCCUPIED
        self.cells[:, :t] = OCCUPIED
        self.cells[:, -t:] = OCCUPIED

    def image(self):
        """Rows top to bottom, as a PGM stores them."""
        return self.cells[::-1, :]


def inflate(occupied, radius_px):
    """Occupied cells grown by a disc of radius_px (pixels); pure numpy shifts."""
    out = occupied.copy()
    h, w = occupied.shape
    for dr in range(-radius_px, radius_px + 1):
        for dc in range(-radius_px, radius_px + 1):
            if dr * dr + dc * dc > radius_px * radius_px:
                continue
            src = occupied[max(0, -dr):h - max(0, dr), max(0, -dc):w - max(0, dc)]
            out[max(0, dr):h - max(0, -dr), max(0, dc):w - max(0, -dc)] |= src
    return out


def reachable(free, start_rc):
    """Cells of `free` 4-connected to start_rc (breadth-first flood fill)."""
    seen = np.zeros_like(free, dtype=bool)
    if not free[start_rc]:
        return seen
    stack = [start_rc]
    seen[start_rc] = True
    h, w = free.shape
    while stack:
        r, c = stack.pop()
        for nr, nc in ((r + 1, c), (r - 1, c), (r, c + 1), (r, c - 1)):
            if 0 <= nr < h and 0 <= nc < w and free[nr, nc] and not seen[nr, nc]:
                seen[nr, nc] = True
                stack.append((nr, nc))
    return seen


def check_world(name, grid, origin, points_m):
    """Checks that the robot (a disc of ROBOT_RADIUS_M) fits at the start (0, 0) and can drive from
    there to every point in points_m (world coordinates). Raises AssertionError otherwise."""
    radius_px = int(np.ceil(ROBOT_RADIUS_M / RESOLUTION_M))
    drivable = ~inflate(grid.cells == OCCUPIED, radius_px)

    def rc(x, y):
        return (int((y - origin[1]) / RESOLUTION_M), int((x - origin[0]) / RESOLUTION_M))

    start = rc(0.0, 0.0)
    assert drivable[start], '%s: start (0, 0) is within %.2f m of a wall' % (name, ROBOT_RADIUS_M)
    seen = reachable(drivable, start)
    for x, y in points_m:
        assert seen[rc(x, y)], '%s: (%.2f, %.2f) is not reachable from the start' % (name, x, y)


# ------------------------------------------------------------------------------------------ maze

def maze_tree(cols, rows, rng):
    """Random spanning tree of the cols x rows cell graph (randomized depth-first search).
    Returns the set of open passages, each a frozenset of two (col, row) cells."""
    passages = set()
    visited = {(0, 0)}
    stack = [(0, 0)]
    while stack:
        c, r = stack[-1]
        nbrs = [(c + dc, r + dr) for dc, dr in ((1, 0), (-1, 0), (0, 1), (0, -1))
                if 0 <= c + dc < cols and 0 <= r + dr < rows and (c + dc, r + dr) not in visited]
        if not nbrs:
            stack.pop()
            continue
        nxt = nbrs[rng.randrange(len(nbrs))]
        passages.add(frozenset(((c, r), nxt)))
        visited.add(nxt)
        stack.append(nxt)
    assert len(passages) == cols * rows - 1  # a tree
    return passages


def make_maze():
    rng = random.Random(MAZE_SEED)
    cols, rows, cell = MAZE_COLS, MAZE_ROWS, MAZE_CELL_M
    passages = maze_tree(cols, rows, rng)
    # Extra openings make loops, so a planner has choices and a lost robot can close a loop.
    walls = sorted([frozenset(((c, r), (c + 1, r))) for c in range(cols - 1) for r in range(rows)] +
                   [frozenset(((c, r), (c, r + 1))) for c in range(cols) for r in range(rows - 1)],
                   key=sorted)
    closed = [w for w in walls if w not in passages]
    for w in rng.sample(closed, MAZE_EXTRA_OPENINGS):
        passages.add(w)

    t = RESOLUTION_M  # wall thickness: one pixel
    grid = Grid(cols * cell + t, rows * cell + t)
    # Wall lines sit on the cell boundaries; a closed wall spans its boundary including the posts.
    for c in range(cols + 1):
        for r in range(rows):
            inner = 0 < c < cols
            if inner and frozenset(((c - 1, r), (c, r))) in passages:
                continue
            grid.fill(c * cell, r * cell, c * cell + t, (r + 1) * cell + t)
    for r in range(rows + 1):
        for c in range(cols):
            inner = 0 < r < rows
            if inner and frozenset(((c, r - 1), (c, r))) in passages:
                continue
            grid.fill(c * cell, r * cell, (c + 1) * cell + t, r * cell + t)
    # Posts at every lattice point, as the BotLab maze's wall pieces have.
    for c in range(cols + 1):
        for r in range(rows + 1):
            grid.fill(c * cell, r * cell, c * cell + t, r * cell + t)
    # Start: centre of cell (0, 0), the lower-left one. Its free interior is [t, cell] in x and y.
    centre = (t + cell) / 2.0
    origin = (-centre, -centre)
    goals = [((c + 0.5) * cell + t / 2 - centre, (r + 0.5) * cell + t / 2 - centre)
             for c in range(cols) for r in range(rows)]
    check_world('maze', grid, origin, goals)
    return grid, origin, len(passages) - (cols * rows - 1)


# ----------------------------------------------------------------------------------------- arena

def make_arena():
    inner, wall = 4.0, 0.10
    grid = Grid(inner + 2 * wall, inner + 2 * wall)
    grid.border(wall)
    origin = (-(inner / 2 + wall), -(inner / 2 + wall))
    # The seed's 1 m square starting at (0, 0) heading +x, turning left: corners to (1, 1).
    check_world('arena', grid, origin, [(1.0, 0.0), (1.0, 1.0), (0.0, 1.0), (-1.5, -1.5)])
    return grid, origin


# ---------------------------------------------------------------------------------------- office

def make_office():
    """12 x 10 m. Local coordinates (metres from the lower-left outer corner); the start (world
    (0, 0)) is local (1.0, 5.0), the west end of the corridor, facing east along it."""
    W, H, wall, door = 12.0, 10.0, 0.10, 0.80
    grid = Grid(W, H)
    grid.border(wall)

    def hwall(x0, x1, y, doors=()):
        """Horizontal wall from x0 to x1 whose lower face is at y, with doorways centred at doors."""
        cuts = sorted((d - door / 2, d + door / 2) for d in doors)
        x = x0
        for a, b in cuts + [(x1, x1)]:
            if a > x:
                grid.fill(x, y, a, y + wall)
            x = max(x, b)

    def vwall(x, y0, y1, doors=()):
        cuts = sorted((d - door / 2, d + door / 2) for d in doors)
        y = y0
        for a, b in cuts + [(y1, y1)]:
            if a > y:
                grid.fill(x, y, x + wall, a)
            y = max(y, b)

    # Corridor: free y in [4.4, 5.6] (1.2 m), the whole width of the floor.
    hwall(0.0, W, 4.3, doors=(2.0, 6.0, 10.0))     # south rooms' doors
    hwall(0.0, W, 5.6, doors=(1.5, 5.2, 9.6))      # north rooms' doors
    # South: three 4 m rooms, S1 and S2 joined by an inner door (a loop through the corridor).
    vwall(4.0, 0.0, 4.3, doors=(1.2,))
    vwall(8.0, 0.0, 4.3)
    # North: N1 (small office), N2 (meeting room), N3 (open plan), N2 and N3 joined by a door.
    vwall(3.0, 5.7, H)
    vwall(7.5, 5.7, H, doors=(8.6,))

    # Furniture (solid blocks to the lidar: desks, cabinets, shelves, a pillar).
    furniture = [
        (0.6, 0.6, 2.2, 1.4),      # S1 desk
        (0.1, 3.0, 0.5, 4.3),      # S1 cabinet along the west wall (leaves the door clear)
        (5.0, 1.6, 7.0, 2.6),      # S2 table in the middle
        (4.1, 0.1, 4.6, 0.6),      # S2 bin in the corner
        (8.1, 0.1, 11.9, 0.5),     # S3 shelf along the south wall
        (9.0, 2.0, 9.8, 3.6),      # S3 desk
        (10.8, 1.8, 11.9, 2.6),    # S3 desk against the east wall
        (0.1, 8.9, 1.3, 9.9),      # N1 desk in the corner
        (2.4, 6.8, 2.9, 8.4),      # N1 shelf along the east wall
        (4.2, 7.2, 6.6, 8.2),      # N2 meeting table
        (8.6, 7.0, 8.9, 7.3),      # N3 pillar
        (9.8, 6.6, 11.4, 7.4),     # N3 desk row
        (9.8, 8.6, 11.4, 9.4),     # N3 desk row
        (7.6, 9.5, 8.6, 9.9),      # N3 printer along the north wall
    ]
    for x0, y0, x1, y1 in furniture:
        grid.fill(x0, y0, x1, y1)

    origin = (-1.0, -5.0)
    room_points_local = [(3.0, 2.5), (6.0, 3.3), (10.0, 1.2), (1.5, 7.5), (5.2, 9.0),
                         (9.6, 8.0), (11.5, 5.0)]
    check_world('office', grid, origin, [(x + origin[0], y + origin[1])
                                         for x, y in room_points_local])
    return grid, origin


# ---------------------------------------------------------------------------------------- campus

def make_campus():
    """4 x 3 rooms of 6 x 7 m (24 x 21 m outer); see make_rooms."""
    return make_rooms('campus', CAMPUS_SEED, CAMPUS_COLS, CAMPUS_ROWS, CAMPUS_ROOM_W_M,
                      CAMPUS_ROOM_H_M, CAMPUS_EXTRA_DOORS)


def make_wing():
    """4 rooms of 6 x 5 m in a row (24 x 5 m outer); see make_rooms."""
    return make_rooms('wing', WING_SEED, WING_COLS, 1, WING_ROOM_W_M, WING_ROOM_H_M, 0)


def make_rooms(name, seed, cols, rows, rw, rh, extra_doors):
    """cols x rows rooms of rw x rh m, 0.1 m walls. Which neighbouring rooms share a 1 m doorway
    is a random spanning tree of the rooms (like the maze's cells) plus extra_doors more doors;
    each doorway sits at a random place along its wall. Furniture: 1-3 blocks per room against
    its walls, never in front of a doorway. The start (world (0, 0)) is the centre of the
    lower-left room, facing +x."""
    rng = random.Random(seed)
    wall, door = 0.10, 1.0
    W, H = cols * rw, rows * rh
    grid = Grid(W, H)
    grid.border(wall)
    passages = maze_tree(cols, rows, rng)
    walls = sorted([frozenset(((c, r), (c + 1, r))) for c in range(cols - 1) for r in range(rows)] +
                   [frozenset(((c, r), (c, r + 1))) for c in range(cols) for r in range(rows - 1)],
                   key=sorted)
    closed = [w for w in walls if w not in passages]
    for w in rng.sample(closed, extra_doors):
        passages.add(w)
    doors = {}  # passage -> doorway centre along its wall (metres, local x or y)
    for c in range(1, cols):  # vertical walls at x = c * rw
        for r in range(rows):
            x = c * rw - wall / 2
            p = frozenset(((c - 1, r), (c, r)))
            y0, y1 = r * rh, (r + 1) * rh
            if p in passages:
                d = round(rng.uniform(y0 + 1.2, y1 - 1.2) / RESOLUTION_M) * RESOLUTION_M
                doors[p] = ('v', x, d)
                grid.fill(x, y0, x + wall, d - door / 2)
                grid.fill(x, d + door / 2, x + wall, y1)
            else:
                grid.fill(x, y0, x + wall, y1)
    for r in range(1, rows):  # horizontal walls at y = r * rh
        for c in range(cols):
            y = r * rh - wall / 2
            p = frozenset(((c, r - 1), (c, r)))
            x0, x1 = c * rw, (c + 1) * rw
            if p in passages:
                d = round(rng.uniform(x0 + 1.2, x1 - 1.2) / RESOLUTION_M) * RESOLUTION_M
                doors[p] = ('h', d, y)
                grid.fill(x0, y, d - door / 2, y + wall)
                grid.fill(d + door / 2, y, x1, y + wall)
            else:
                grid.fill(x0, y, x1, y + wall)

    def near_door(x0, y0, x1, y1):
        for kind, a, b in doors.values():
            dx, dy = (a, b) if kind == 'h' else (a, b)
            # A 2.2 m square centred on the doorway stays clear.
            if x0 < dx + 1.1 and x1 > dx - 1.1 and y0 < dy + 1.1 and y1 > dy - 1.1:
                return True
        return False

    for c in range(cols):
        for r in range(rows):
            x0, y0 = c * rw + wall, r * rh + wall  # room interior, roughly
            x1, y1 = (c + 1) * rw - wall, (r + 1) * rh - wall
            placed, tries = 0, 0
            want = rng.randint(1, 3)
            while placed < want and tries < 50:
                tries += 1
                long_m = round(rng.uniform(1.0, 2.5) / RESOLUTION_M) * RESOLUTION_M
                deep_m = round(rng.uniform(0.4, 0.9) / RESOLUTION_M) * RESOLUTION_M
                side = rng.randrange(4)
                if side in (0, 1):  # against the south / north wall
                    a = round(rng.uniform(x0 + 0.3, x1 - 0.3 - long_m) / RESOLUTION_M) * RESOLUTION_M
                    box = ((a, y0, a + long_m, y0 + deep_m) if side == 0 else
                           (a, y1 - deep_m, a + long_m, y1))
                else:  # against the west / east wall
                    a = round(rng.uniform(y0 + 0.3, y1 - 0.3 - long_m) / RESOLUTION_M) * RESOLUTION_M
                    box = ((x0, a, x0 + deep_m, a + long_m) if side == 2 else
                           (x1 - deep_m, a, x1, a + long_m))
                centre_clear = (c, r) != (0, 0) or not (box[0] < rw / 2 + 1.0 and
                                                        box[2] > rw / 2 - 1.0 and
                                                        box[1] < rh / 2 + 1.0 and
                                                        box[3] > rh / 2 - 1.0)
                if near_door(*box) or not centre_clear:
                    continue
                grid.fill(*box)
                placed += 1

    origin = (-rw / 2, -rh / 2)
    centres = [((c + 0.5) * rw + origin[0], (r + 0.5) * rh + origin[1])
               for c in range(cols) for r in range(rows)]
    check_world(name, grid, origin, centres)
    return grid, origin


# ---------------------------------------------------------------------------------------- output

def pgm_bytes(grid):
    img = grid.image()
    return b'P5\n%d %d\n255\n' % (img.shape[1], img.shape[0]) + img.tobytes()


def yaml_text(name, origin, comment):
    return ('# %s world of mbot_sim, generated by scripts/make_worlds.py; do not edit.\n'
            '# %s\n'
            '# Robot start pose: x 0, y 0, heading 0 (facing +x).\n'
            'image: %s.pgm\n'
            'resolution: %.2f\n'
            'origin: [%.3f, %.3f, 0.0]\n'
            'negate: 0\n'
            'occupied_thresh: 0.65\n'
            'free_thresh: 0.196\n') % (name, comment, name, RESOLUTION_M, origin[0], origin[1])


def build_all():
    """Returns {file name: bytes} of every world."""
    maze, maze_origin, loops = make_maze()
    arena, arena_origin = make_arena()
    office, office_origin = make_office()
    campus, campus_origin = make_campus()
    wing, wing_origin = make_wing()
    worlds = [
        ('maze', maze, maze_origin, '%d x %d cells of %.1f m, seed %d, %d extra openings (loops)'
         % (MAZE_COLS, MAZE_ROWS, MAZE_CELL_M, MAZE_SEED, loops)),
        ('arena', arena, arena_origin, 'empty 4 x 4 m room, 0.1 m walls, (0, 0) at its centre'),
        ('office', office, office_origin, '12 x 10 m floor: 6 rooms, 1.2 m corridor, 0.8 m doors'),
        ('campus', campus, campus_origin, '%d x %d rooms of %.0f x %.0f m, seed %d, 1 m doors, '
         'furniture' % (CAMPUS_COLS, CAMPUS_ROWS, CAMPUS_ROOM_W_M, CAMPUS_ROOM_H_M, CAMPUS_SEED)),
        ('wing', wing, wing_origin, '%d rooms of %.0f x %.0f m in a row, seed %d, 1 m doors, '
         'furniture' % (WING_COLS, WING_ROOM_W_M, WING_ROOM_H_M, WING_SEED)),
    ]
    files = {}
    for name, grid, origin, comment in worlds:
        files[name + '.pgm'] = pgm_bytes(grid)
        files[name + '.yaml'] = yaml_text(name, origin, comment).encode()
    return files


def main():
    default_out = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'worlds')
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--out', default=default_out, help='output directory (default: %(default)s)')
    parser.add_argument('--check', action='store_true',
                        help='write nothing; exit 1 if the files in --out differ from generated ones')
    args = parser.parse_args()
    files = build_all()
    if args.check:
        stale = []
        for name, data in sorted(files.items()):
            path = os.path.join(args.out, name)
            if not os.path.exists(path) or open(path, 'rb').read() != data:
                stale.append(name)
        if stale:
            print('make_worlds: out of date in %s: %s (run make_worlds.py)' %
                  (args.out, ', '.join(stale)), file=sys.stderr)
            return 1
        print('make_worlds: %d files up to date in %s' % (len(files), args.out))
        return 0
    os.makedirs(args.out, exist_ok=True)
    for name, data in sorted(files.items()):
        # Write to a temporary file first so a reader never sees half a map.
        fd, tmp = tempfile.mkstemp(dir=args.out, prefix='.' + name)
        with os.fdopen(fd, 'wb') as f:
            f.write(data)
        os.chmod(tmp, 0o644)
        os.replace(tmp, os.path.join(args.out, name))
        print('make_worlds: wrote %s' % os.path.normpath(os.path.join(args.out, name)))
    return 0


if __name__ == '__main__':
    sys.exit(main())
