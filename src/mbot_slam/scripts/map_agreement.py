#!/usr/bin/python3
"""How well a SLAM map agrees with the simulator's world.

  map_agreement.py SLAM_MAP.yaml WORLD.yaml [--json]

Both are map_server maps. Only SLAM cells inside the world's bounds that the SLAM map knows
(free or occupied) are judged, with half a cell of tolerance for the two grids' offsets:
  - an occupied SLAM cell is right when a world wall cell centre lies within 1.5 SLAM cells of
    its centre (the wall is where the map says, give or take one cell);
  - a free SLAM cell is right when no world wall cell centre lies within half a cell of its
    centre (it does not overlap a wall).
Prints the agreement (right / judged), the fraction of the world's free area the SLAM map has
seen as free (coverage), the fraction of the world's wall faces with an occupied SLAM cell within
1.5 cells (walls found), and the counts. Also a module: agreement(slam_yaml, world_yaml) -> dict.
"""
import argparse
import json
import os
import sys

import numpy as np

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import eval_slam  # noqa: E402  (its map reader)


def load(yaml_path):
    """{'grid' (0 free, 100 occupied, -1 unknown; row 0 at the bottom), 'resolution', 'origin'}."""
    shown, extent = eval_slam.read_map(yaml_path)
    grid = np.where(np.isnan(shown), -1, np.where(shown > 0.5, 100, 0))[::-1, :]
    return {'grid': grid, 'resolution': (extent[1] - extent[0]) / shown.shape[1],
            'origin': (extent[0], extent[2])}


def _cells(m):
    """(centres_x, centres_y, values) of a map from load()."""
    grid, res, origin = m['grid'], m['resolution'], m['origin']
    h, w = grid.shape
    cols, rows = np.meshgrid(np.arange(w), np.arange(h))
    return (origin[0] + (cols + 0.5) * res, origin[1] + (rows + 0.5) * res, grid)


def agreement(slam_yaml, world_yaml):
    slam = load(slam_yaml)
    world = load(world_yaml)
    sx, sy, sv = _cells(slam)
    wx, wy, wv = _cells(world)
    res = slam['resolution']
    xmin, ymin = world['origin'][0], world['origin'][1]
    xmax = xmin + wv.shape[1] * world['resolution']
    ymax = ymin + wv.shape[0] * world['resolution']
    inside = (sx > xmin) & (sx < xmax) & (sy > ymin) & (sy < ymax) & (sv >= 0)
    walls = np.stack([wx[wv == 100], wy[wv == 100]], axis=1)
    cells = np.stack([sx[inside], sy[inside]], axis=1)
    values = sv[inside]
    # Nearest wall centre per judged cell, in chunks (a few thousand x a few thousand).
    nearest = np.empty(len(cells))
    for i in range(0, len(cells), 2048):
        d = cells[i:i + 2048, None, :] - walls[None, :, :]
        nearest[i:i + 2048] = np.sqrt((d ** 2).sum(axis=2)).min(axis=1)
    occupied = values == 100
    right_occ = occupied & (nearest <= 1.5 * res + 1e-9)
    right_free = (~occupied) & (nearest >= 0.5 * res - 1e-9)
    judged = len(values)
    # Coverage: world free cells whose SLAM cell is known free.
    fc = np.stack([wx[wv == 0], wy[wv == 0]], axis=1)
    col = np.floor((fc[:, 0] - slam['origin'][0]) / res).astype(int)
    row = np.floor((fc[:, 1] - slam['origin'][1]) / res).astype(int)
    ok = (col >= 0) & (row >= 0) & (col < sv.shape[1]) & (row < sv.shape[0])
    seen = np.zeros(len(fc), dtype=bool)
    seen[ok] = sv[row[ok], col[ok]] == 0
    # Walls found: world wall cells next to free space (the faces a lidar can see) with an
    # occupied SLAM cell within 1.5 SLAM cells.
    wall = wv == 100
    free = wv == 0
    face = wall & (np.roll(free, 1, 0) | np.roll(free, -1, 0) | np.roll(free, 1, 1) |
                   np.roll(free, -1, 1))
    faces = np.stack([wx[face], wy[face]], axis=1)
    occ_cells = np.stack([sx[sv == 100], sy[sv == 100]], axis=1)
    found = np.zeros(len(faces), dtype=bool)
    if len(occ_cells):
        for i in range(0, len(faces), 2048):
            d = faces[i:i + 2048, None, :] - occ_cells[None, :, :]
            found[i:i + 2048] = np.sqrt((d ** 2).sum(axis=2)).min(axis=1) <= 1.5 * res + 1e-9
    return {
        'walls_found': float(found.mean()) if len(faces) else 0.0,
        'agreement': float((right_occ.sum() + right_free.sum()) / judged) if judged else 0.0,
        'occupied_right': float(right_occ.sum() / max(1, occupied.sum())),
        'free_right': float(right_free.sum() / max(1, (~occupied).sum())),
        'coverage': float(seen.mean()) if len(fc) else 0.0,
        'judged_cells': int(judged),
        'occupied_cells': int(occupied.sum()),
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('slam_map')
    parser.add_argument('world')
    parser.add_argument('--json', action='store_true')
    args = parser.parse_args()
    try:
        result = agreement(args.slam_map, args.world)
    except (KeyError, OSError, ValueError) as e:
        print('map_agreement: %s' % e, file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(result))
    else:
        print('map_agreement: %.1f %% of %d judged cells agree (occupied %.1f %%, free %.1f %%); '
              'coverage of the world\'s free area %.1f %%; wall faces found %.1f %%' %
              (100 * result['agreement'], result['judged_cells'], 100 * result['occupied_right'],
               100 * result['free_right'], 100 * result['coverage'], 100 * result['walls_found']))
    return 0


if __name__ == '__main__':
    sys.exit(main())
