#!/usr/bin/python3
"""Planar trajectories in TUM format, and the error metrics of the SLAM evaluation tools.

A trajectory is a numpy array of shape (N, 4): columns t (s), x (m), y (m), yaw (rad), sorted by t.
TUM lines are `t x y z qx qy qz qw`; `#` lines and blank lines are comments. Reading keeps only the
yaw of the quaternion (the trajectories of a planar robot: z = 0, yaw-only rotation); writing
writes z = 0 and a yaw-only quaternion.

Used by eval_slam.py and the tests; imported by adding this file's directory to sys.path.
"""
import math

import numpy as np


def wrap(a):
    """Angle(s) wrapped to [-pi, pi)."""
    return (np.asarray(a, dtype=float) + math.pi) % (2.0 * math.pi) - math.pi


def yaw_of_quaternion(qx, qy, qz, qw):
    return np.arctan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))


def read_tum(path):
    """Reads a TUM file into an (N, 4) array [t, x, y, yaw] sorted by time.

    Raises ValueError naming the file and line for a line that is not 8 numbers."""
    rows = []
    with open(path) as f:
        for number, line in enumerate(f, 1):
            line = line.strip()
            if not line or line.startswith('#'):
                continue
            fields = line.split()
            try:
                if len(fields) != 8:
                    raise ValueError('%d fields' % len(fields))
                t, x, y, _, qx, qy, qz, qw = (float(v) for v in fields)
            except ValueError as e:
                raise ValueError('%s:%d: not a TUM line `t x y z qx qy qz qw` (%s)'
                                 % (path, number, e)) from None
            rows.append((t, x, y, float(yaw_of_quaternion(qx, qy, qz, qw))))
    track = np.array(rows, dtype=float).reshape(-1, 4)
    return track[np.argsort(track[:, 0], kind='stable')]


def write_tum(path, track, comment=None):
    """Writes an (N, 4) [t, x, y, yaw] array as TUM lines (z = 0, yaw-only quaternion)."""
    with open(path, 'w') as f:
        if comment:
            f.write('# %s\n' % comment)
        f.write('# t x y z qx qy qz qw\n')
        for t, x, y, yaw in np.asarray(track, dtype=float):
            f.write('%.6f %.6f %.6f 0 0 0 %.9f %.9f\n'
                    % (t, x, y, math.sin(yaw / 2.0), math.cos(yaw / 2.0)))


def interpolate(track, times):
    """The track at `times`: linear in x, y and in the (shortest-way) yaw difference.

    Returns an (M, 4) array and a boolean mask of the times inside [first, last] track time;
    rows outside the track are NaN."""
    track = np.asarray(track, dtype=float)
    times = np.asarray(times, dtype=float)
    out = np.full((len(times), 4), np.nan)
    out[:, 0] = times
    if len(track) == 0:
        return out, np.zeros(len(times), dtype=bool)
    inside = (times >= track[0, 0]) & (times <= track[-1, 0])
    if len(track) == 1:
        out[inside, 1:] = track[0, 1:]
        return out, inside
    t = times[inside]
    i = np.clip(np.searchsorted(track[:, 0], t, side='right'), 1, len(track) - 1)
    t0, t1 = track[i - 1, 0], track[i, 0]
    f = np.where(t1 > t0, (t - t0) / np.where(t1 > t0, t1 - t0, 1.0), 0.0)
    a, b = track[i - 1], track[i]
    out[inside, 1] = a[:, 1] + f * (b[:, 1] - a[:, 1])
    out[inside, 2] = a[:, 2] + f * (b[:, 2] - a[:, 2])
    out[inside, 3] = wrap(a[:, 3] + f * wrap(b[:, 3] - a[:, 3]))
    return out, inside


def errors(estimate, reference):
    """Errors of `estimate` against `reference` interpolated to the estimate's times.

    Both are (N, 4) [t, x, y, yaw] in the same frame. Estimate poses outside the reference's time
    span are left out. Returns a dict with arrays `t`, `position_m` (Euclidean xy error) and
    `heading_rad` (wrapped, signed estimate - reference), and the scalars `rmse_m`, `max_error_m`,
    `final_error_m`, `heading_rmse_rad`, `max_heading_error_rad`, `final_heading_error_rad`
    (None when no estimate pose lies inside the reference), and `samples`."""
    estimate = np.asarray(estimate, dtype=float).reshape(-1, 4)
    ref, inside = interpolate(reference, estimate[:, 0])
    est = estimate[inside]
    ref = ref[inside]
    position = np.hypot(est[:, 1] - ref[:, 1], est[:, 2] - ref[:, 2])
    heading = wrap(est[:, 3] - ref[:, 3])
    result = {'t': est[:, 0], 'position_m': position, 'heading_rad': heading,
              'samples': int(len(est))}
    if len(est):
        result.update(rmse_m=float(np.sqrt(np.mean(position ** 2))),
                      max_error_m=float(position.max()), final_error_m=float(position[-1]),
                      heading_rmse_rad=float(np.sqrt(np.mean(heading ** 2))),
                      max_heading_error_rad=float(np.abs(heading).max()),
                      final_heading_error_rad=float(abs(heading[-1])))
    else:
        result.update(rmse_m=None, max_error_m=None, final_error_m=None, heading_rmse_rad=None,
                      max_heading_error_rad=None, final_heading_error_rad=None)
    return result


def path_length(track):
    """Length of the xy path (m)."""
    track = np.asarray(track, dtype=float).reshape(-1, 4)
    return float(np.hypot(np.diff(track[:, 1]), np.diff(track[:, 2])).sum())
