"""Geometry of candidate label boxes in display points, for many boxes at once (numpy only).

The boxes are given as four arrays ``x0, y0, x1, y1`` (n,); every function is elementwise
arithmetic, comparisons and exact reductions (minimum, maximum, any): no summation or product
whose rounding could depend on the CPU or the BLAS, so a placement is the same bits everywhere.
"""
from __future__ import annotations

import numpy as np


def overlaps(x0, y0, x1, y1, others):
    """Overlap areas of the boxes with ``others`` (m, 4): (n, m)."""
    o = np.asarray(others, dtype=float).reshape(-1, 4)
    dx = np.minimum(x1[:, None], o[None, :, 2]) - np.maximum(x0[:, None], o[None, :, 0])
    dy = np.minimum(y1[:, None], o[None, :, 3]) - np.maximum(y0[:, None], o[None, :, 1])
    return np.where((dx > 0) & (dy > 0), dx * dy, 0.0)


def segments_meet_boxes(p, q, x0, y0, x1, y1):
    """Liang-Barsky for every (box, segment) pair: does segment p[k]q[k] meet box i? (n, m)

    Edge by edge (left, right, bottom, top): the entry parameter t0 and the exit t1 after each
    edge are running maxima and minima, and a pair misses once t0 > t1 after some edge (for
    finite ends that is after the last; an infinite end can make a later t0 NaN)."""
    px, py = p[None, :, 0], p[None, :, 1]
    dx, dy = q[None, :, 0] - px, q[None, :, 1] - py
    t0, t1 = 0.0, 1.0
    miss = np.zeros((len(x0), len(p)), dtype=bool)
    for pp, qq in ((-dx, px - x0[:, None]), (dx, x1[:, None] - px), (-dy, py - y0[:, None]), (dy, y1[:, None] - py)):
        zero = pp == 0
        with np.errstate(divide="ignore", invalid="ignore"):
            r = qq / np.where(zero, 1.0, pp)
        t0 = np.maximum(t0, np.where(pp < 0, r, 0.0))
        t1 = np.minimum(t1, np.where(pp > 0, r, 1.0))
        miss |= (zero & (qq < 0)) | (t0 > t1)
    return ~miss


def point_distances(x0, y0, x1, y1, pts):
    """Distances (n, m) of the boxes to the points ``pts`` (m, 2); 0 inside."""
    pts = np.asarray(pts, dtype=float).reshape(-1, 2)
    px, py = pts[None, :, 0], pts[None, :, 1]
    dx = np.maximum(np.maximum(x0[:, None] - px, 0.0), px - x1[:, None])
    dy = np.maximum(np.maximum(y0[:, None] - py, 0.0), py - y1[:, None])
    return np.sqrt(dx * dx + dy * dy)


def polyline_distance(x0, y0, x1, y1, pts):
    """Distance (n,) of the boxes to the polyline through ``pts`` (k, 2); 0 where they meet.

    Apart, a box and a segment are nearest at an end of the segment or at a corner of the box:
    the least of the vertices' distances to the box and the corners' distances to the segments."""
    pts = np.asarray(pts, dtype=float).reshape(-1, 2)
    d = point_distances(x0, y0, x1, y1, pts).min(axis=1)
    if len(pts) < 2:
        return d
    p, q = pts[:-1], pts[1:]
    ex, ey = q[:, 0] - p[:, 0], q[:, 1] - p[:, 1]                             # (k-1,)
    n2 = ex * ex + ey * ey
    safe = np.where(n2 > 0, n2, 1.0)
    for cx in (x0, x1):
        for cy in (y0, y1):
            rx, ry = cx[:, None] - p[None, :, 0], cy[:, None] - p[None, :, 1]  # (n, k-1)
            t = np.clip((rx * ex + ry * ey) / safe, 0.0, 1.0)
            fx, fy = rx - t * ex, ry - t * ey
            d = np.minimum(d, np.sqrt(fx * fx + fy * fy).min(axis=1))
    meets = segments_meet_boxes(p, q, x0, y0, x1, y1).any(axis=1)
    return np.where(meets, 0.0, d)


def entry_points(ax_, ay_, x0, y0, x1, y1):
    """Where the line from the anchor ``(ax_, ay_)`` to each box's centre enters the box (n, 2):
    the end of the leader drawn to it (the anchor itself when inside)."""
    cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
    dx, dy = cx - ax_, cy - ay_
    with np.errstate(divide="ignore", invalid="ignore"):
        tx = np.where(dx > 0, (x0 - ax_) / dx, np.where(dx < 0, (x1 - ax_) / dx, 0.0))
        ty = np.where(dy > 0, (y0 - ay_) / dy, np.where(dy < 0, (y1 - ay_) / dy, 0.0))
    t = np.clip(np.maximum(tx, ty), 0.0, 1.0)
    return np.stack([ax_ + t * dx, ay_ + t * dy], axis=1)


def segments_cross(a, b, c, d):
    """Do the segments a[i]b[i] (n, 2) cross c[k]d[k] (m, 2) properly (not at a shared end)? (n, m)"""
    def orient(p, q, r):
        return (q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) - (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0])

    a, b = a[:, None, :], b[:, None, :]
    c, d = c[None, :, :], d[None, :, :]
    return (orient(a, b, c) * orient(a, b, d) < 0) & (orient(c, d, a) * orient(c, d, b) < 0)
