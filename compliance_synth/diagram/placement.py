"""Label placement: greedy, in display points, avoiding markers, segments and earlier labels.

Numpy only: the placer reads the axes' data-to-display transform and measures text with the
renderer it is given, but imports nothing of matplotlib.
"""
from __future__ import annotations

import math

import numpy as np

from compliance_synth.tolerances import LABEL_TIE

# Candidate offsets around an anchor, in rank order (rank = radius index * 8 + direction index):
# (ox, oy, ux, uy) with (ox, oy) the offset of the box corner/edge nearest the anchor.
_PLACE_RADII = (4.0, 9.0, 16.0, 26.0)
_PLACE_DIRS = ((1, 1), (1, -1), (-1, 1), (-1, -1), (1, 0), (-1, 0), (0, 1), (0, -1))


# The build view's labels are longer (coordinates, values, units) and drawn with leaders: they may
# also go farther from their anchors.
_FAR_RADII = _PLACE_RADII + (40.0, 60.0, 90.0)


def _candidate_offsets(radii=_PLACE_RADII):
    rows = []
    for r in radii:
        for ux, uy in _PLACE_DIRS:
            n = math.hypot(ux, uy)
            rows.append((r * ux / n, r * uy / n, ux, uy))
    return np.array(rows, dtype=float)


_CANDIDATES = _candidate_offsets()
_FAR_CANDIDATES = _candidate_offsets(_FAR_RADII)


class Placer:
    """Greedy placement of text boxes avoiding markers, segments and earlier labels.

    Everything is in display points (the figure is drawn at 72 dpi).  The candidates of one
    label (32 boxes around each of its anchors) are scored at once against all obstacles with
    numpy; the per-box arithmetic and the summation order are those of the scalar rules
    (``score``), so the choice is the same box.
    """

    def __init__(self, ax, renderer, fontprops_for, far=False):
        self.ax = ax
        self.candidates = _FAR_CANDIDATES if far else _CANDIDATES  # far: also 40-90 points away
        self.renderer = renderer
        self.fontprops_for = fontprops_for
        self.scale = 72.0 / ax.figure.dpi
        bb = ax.get_window_extent(renderer)
        self.frame = (bb.x0 * self.scale, bb.y0 * self.scale, bb.x1 * self.scale, bb.y1 * self.scale)
        self.boxes = []      # placed label boxes
        self.markers = []    # marker boxes
        self.segments = []   # (p, q, tag)
        self._segment_cache = {}
        # data -> points: transData is affine (linear axes) and fixed while the labels are placed
        (a, b, c), (d, e, f), _ = ax.transData.get_affine().get_matrix() * self.scale
        self._affine = (float(a), float(b), float(c), float(d), float(e), float(f))

    def to_pt(self, xy):
        a, b, c, d, e, f = self._affine
        x, y = float(xy[0]), float(xy[1])
        return np.array([a * x + b * y + c, d * x + e * y + f])

    def add_marker(self, xy, radius=4.5):
        x, y = self.to_pt(xy)
        self.markers.append((x - radius, y - radius, x + radius, y + radius))

    def add_segment(self, a, b, tag=None):
        self.segments.append((self.to_pt(a), self.to_pt(b), tag))
        self._segment_cache.clear()

    def add_polyline(self, pts, tag=None):
        for a, b in zip(pts[:-1], pts[1:]):
            self.add_segment(a, b, tag)

    def text_size(self, text, fontsize, weight="normal"):
        w, h, d = self.renderer.get_text_width_height_descent(
            text, self.fontprops_for(fontsize, weight), ismath=False)
        # + the rounded white background box (pad 0.12 em each side) and a little air
        pad = 2 * 0.12 * fontsize + 1.5
        return w * self.scale + pad, h * self.scale + pad

    @staticmethod
    def _overlaps(x0, y0, x1, y1, others):
        """Overlap areas of the boxes (x0, y0, x1, y1) (arrays, n) with ``others`` (m, 4): (n, m)."""
        o = np.asarray(others, dtype=float).reshape(-1, 4)
        dx = np.minimum(x1[:, None], o[None, :, 2]) - np.maximum(x0[:, None], o[None, :, 0])
        dy = np.minimum(y1[:, None], o[None, :, 3]) - np.maximum(y0[:, None], o[None, :, 1])
        return np.where((dx > 0) & (dy > 0), dx * dy, 0.0)

    @staticmethod
    def _segs_hit_boxes(p, q, x0, y0, x1, y1):
        """Liang-Barsky for every (box, segment) pair: does segment p[k]q[k] meet box i? (n, m)

        The four edges as one array: the entry parameter t0 and the exit t1 after each edge are
        running maxima and minima along it, and a pair misses once t0 > t1 after some edge
        (for finite ends that is after the last; an infinite end can make a later t0 NaN)."""
        px, py = p[:, 0], p[:, 1]
        dx, dy = q[:, 0] - px, q[:, 1] - py
        pp = np.stack([-dx, dx, -dy, dy])[:, None, :]                             # (4, 1, m)
        qq = np.stack([px - x0[:, None], x1[:, None] - px, py - y0[:, None], y1[:, None] - py])  # (4, n, m)
        zero = pp == 0
        with np.errstate(divide="ignore", invalid="ignore"):
            r = qq / np.where(zero, 1.0, pp)
        t0 = np.maximum.accumulate(np.where(pp < 0, r, 0.0), axis=0)
        t1 = np.minimum.accumulate(np.where(pp > 0, r, 1.0), axis=0)
        return ~((zero & (qq < 0)) | (t0 > t1)).any(axis=0)

    def _segment_arrays(self, ignore_tags):
        """Ends ``p``, ``q`` (m, 2) of the segments not tagged ``ignore_tags`` and their bounding
        boxes ``lo``, ``hi``; kept until a segment is added (the labels are placed after all are)."""
        if ignore_tags not in self._segment_cache:
            kept = [(p, q) for p, q, tag in self.segments if tag is None or tag not in ignore_tags]
            p = np.array([s[0] for s in kept], dtype=float).reshape(-1, 2)
            q = np.array([s[1] for s in kept], dtype=float).reshape(-1, 2)
            self._segment_cache[ignore_tags] = (p, q, np.minimum(p, q), np.maximum(p, q))
        return self._segment_cache[ignore_tags]

    def scores(self, x0, y0, x1, y1, ignore_tags=()):
        """Penalty of every candidate box: outside the frame, over earlier labels, over markers,
        crossed by segments (except those tagged ``ignore_tags``)."""
        fx0, fy0, fx1, fy1 = self.frame
        area = (x1 - x0) * (y1 - y0)
        out = (np.maximum(0.0, fx0 - x0) + np.maximum(0.0, x1 - fx1) + np.maximum(0.0, fy0 - y0)
               + np.maximum(0.0, y1 - fy1))
        terms = [(400.0 * out)[:, None]]
        if self.boxes:
            terms.append(30.0 * self._overlaps(x0, y0, x1, y1, self.boxes))
        if self.markers:
            terms.append(12.0 * self._overlaps(x0, y0, x1, y1, self.markers))
        p, q, lo, hi = self._segment_arrays(ignore_tags)
        if len(p):
            # only segments that reach the box around all candidates can hit one; the others
            # would add zero columns (x + 0.0 == x: the sums are unchanged)
            near = ~((hi[:, 0] < x0.min() - 1.0) | (lo[:, 0] > x1.max() + 1.0)
                     | (hi[:, 1] < y0.min() - 1.0) | (lo[:, 1] > y1.max() + 1.0))
            if near.any():
                hit = self._segs_hit_boxes(p[near], q[near], x0, y0, x1, y1)
                terms.append(np.where(hit, (0.35 * area)[:, None], 0.0))
        # cumulative sum: the same left-to-right additions as a scalar loop over the obstacles
        return np.cumsum(np.hstack(terms), axis=1)[:, -1]

    def place(self, text, anchors, fontsize, ignore_tags=(), weight="normal"):
        """Best box among the candidates around each anchor (data coords); returns
        (anchor_data, box_centre_points) and records the box.

        Anchor ``i``'s candidates cost at least ``0.5 i`` (penalties and the rank term are
        non-negative), so once the best so far is below that by more than the 1e-9 tie margin,
        no later anchor can win: the anchors are scored in turn and the rest skipped (the same
        choice as scoring all of them, since each candidate's score is computed alone).
        """
        w, h = self.text_size(text, fontsize, weight)
        ox, oy, ux, uy = self.candidates.T
        rank = np.arange(len(self.candidates), dtype=float)
        best, pick = None, None
        for i, a in enumerate(anchors):
            if best is not None and best < 0.5 * i - LABEL_TIE:
                break
            ax_, ay_ = self.to_pt(a)
            x0 = np.where(ux > 0, ax_ + ox, np.where(ux < 0, ax_ + ox - w, ax_ - w / 2))
            y0 = np.where(uy > 0, ay_ + oy, np.where(uy < 0, ay_ + oy - h, ay_ - h / 2))
            x1, y1 = x0 + w, y0 + h
            sc = self.scores(x0, y0, x1, y1, ignore_tags) + 0.02 * w * h * 0.05 * rank + 0.5 * float(i)
            # first candidate better than every earlier one by more than 1e-9 (a scalar scan keeps
            # the tie-breaking of the rank order exactly)
            for k, sk in enumerate(sc.tolist()):
                if best is None or sk < best - LABEL_TIE:
                    best, pick = sk, (i, k, (float(x0[k]), float(y0[k]), float(x1[k]), float(y1[k])), (ax_, ay_))
        i, k, box, ap = pick
        anchor = anchors[i]
        self.boxes.append(box)
        cx, cy = (box[0] + box[2]) / 2, (box[1] + box[3]) / 2
        return anchor, (cx - ap[0], cy - ap[1])



def box_of(placer, pts):
    """The box ``(x0, y0, x1, y1)`` in display points of the data points ``pts``."""
    arr = np.array([placer.to_pt(p) for p in pts])
    return (arr[:, 0].min(), arr[:, 1].min(), arr[:, 0].max(), arr[:, 1].max())
