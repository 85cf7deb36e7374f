"""Label placement: greedy, in display points, avoiding markers, segments and earlier labels.

Numpy only: the placer reads the axes' data-to-display transform and measures text with the
renderer it is given, but imports nothing of matplotlib.
"""
from __future__ import annotations

import math

import numpy as np

from compliance_synth.tolerances import (LABEL_NEARER_WEIGHT, LABEL_OWN_MARGIN, LABEL_REPAIR_SHARE, LABEL_REPAIR_TRIALS,
                                         LABEL_SAME_POINT, LABEL_TIE)

# Candidate offsets around an anchor, in rank order (rank = radius index * 8 + direction index):
# (ox, oy, ux, uy) with (ox, oy) the offset of the box corner/edge nearest the anchor.
_PLACE_RADII = (4.0, 9.0, 16.0, 26.0)
_PLACE_DIRS = ((1, 1), (1, -1), (-1, 1), (-1, -1), (1, 0), (-1, 0), (0, 1), (0, -1))


# The build view's labels are longer (coordinates, values, units) and drawn with leaders: they may
# also go farther from their anchors.
_FAR_RADII = _PLACE_RADII + (40.0, 60.0, 90.0)
# ... and in more directions: the eight, then the eight between them (their long labels fit
# between the links of a chain at a shallower or steeper angle)
_FAR_DIRS = _PLACE_DIRS + ((2, 1), (2, -1), (-2, 1), (-2, -1), (1, 2), (1, -2), (-1, 2), (-1, -2))


def _candidate_offsets(radii=_PLACE_RADII, dirs=_PLACE_DIRS):
    rows = []
    for r in radii:
        for ux, uy in dirs:
            n = math.hypot(ux, uy)
            rows.append((r * ux / n, r * uy / n, ux, uy))
    return np.array(rows, dtype=float)


_CANDIDATES = _candidate_offsets()
_FAR_CANDIDATES = _candidate_offsets(_FAR_RADII, _FAR_DIRS)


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
        self.placed = []     # per placed label: its text, box and the anchor (points) it is tied to
        self.markers = []    # marker boxes
        self.points = []     # the centres of the point markers (joints, attachment points, ...)
        self.leaders = []    # (anchor, box centre) of each label placed with a leader (far)
        self.far = far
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
        self.points.append((float(x), float(y)))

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

    def scores(self, x0, y0, x1, y1, ignore_tags=(), own=None, anchor=None):
        """Penalty of every candidate box: outside the frame, over earlier labels, over markers,
        crossed by segments (except those tagged ``ignore_tags``); with ``own`` (:meth:`owner`),
        nearer another marker than its own; with ``anchor`` (far: the label has a leader from
        there to the box's centre), a leader crossing an earlier one."""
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
        if own is not None:
            terms.append(self._nearer_penalty(x0, y0, x1, y1, area, own)[:, None])
        if anchor is not None and self.leaders:
            terms.append(self._leader_penalty(x0, y0, x1, y1, area, anchor))
        # cumulative sum: the same left-to-right additions as a scalar loop over the obstacles
        return np.cumsum(np.hstack(terms), axis=1)[:, -1]

    def owner(self, text, anchors):
        """What a label belongs to, in display points: ``(points, segments, others)`` -- its
        anchors and, for a spring's label (its text starts with the name its zig-zag is tagged
        with), the spring from end to end; ``others`` the centres of the point markers not on
        its own points (the other joints and attachment points, construction points, ...)."""
        pts = [tuple(self.to_pt(a)) for a in anchors]
        words = text.split()
        name = words[0] if words else None
        zig = [(p, q) for p, q, tag in self.segments if tag == ("spring", name)]
        segs = []
        if zig:
            e0, e1 = (float(zig[0][0][0]), float(zig[0][0][1])), (float(zig[-1][1][0]), float(zig[-1][1][1]))
            pts += [e0, e1]
            segs.append((e0, e1))
        own = np.array(pts, dtype=float).reshape(-1, 2)
        others = [p for p in self.points
                  if not bool((((own[:, 0] - p[0]) ** 2 + (own[:, 1] - p[1]) ** 2) <= LABEL_SAME_POINT ** 2).any())]
        return own, segs, np.array(others, dtype=float).reshape(-1, 2)

    @staticmethod
    def _box_point_d2(x0, y0, x1, y1, pts):
        """Squared distances (n, m) of the boxes to the points ``pts`` (m, 2); 0 inside."""
        px, py = pts[None, :, 0], pts[None, :, 1]
        dx = np.maximum(np.maximum(x0[:, None] - px, 0.0), px - x1[:, None])
        dy = np.maximum(np.maximum(y0[:, None] - py, 0.0), py - y1[:, None])
        return dx * dx + dy * dy

    @classmethod
    def _box_segment_d2(cls, x0, y0, x1, y1, p, q):
        """Squared distance (n,) of the boxes to the segment ``pq``: 0 where they meet, else the
        least of its ends against the box and of the box's corners against it."""
        ends = np.array([p, q], dtype=float)
        d2 = cls._box_point_d2(x0, y0, x1, y1, ends).min(axis=1)
        dx, dy = q[0] - p[0], q[1] - p[1]
        n2 = dx * dx + dy * dy
        for cx in (x0, x1):
            for cy in (y0, y1):
                t = np.clip(((cx - p[0]) * dx + (cy - p[1]) * dy) / n2, 0.0, 1.0) if n2 > 0 else 0.0 * cx
                ex, ey = cx - p[0] - t * dx, cy - p[1] - t * dy
                d2 = np.minimum(d2, ex * ex + ey * ey)
        hit = cls._segs_hit_boxes(np.array([p], dtype=float), np.array([q], dtype=float), x0, y0, x1, y1)[:, 0]
        return np.where(hit, 0.0, d2)

    def _nearer_penalty(self, x0, y0, x1, y1, area, own):
        """A box nearer another marker than its own points and segments (``own``, by less than
        ``LABEL_OWN_MARGIN`` points to spare) costs ``LABEL_NEARER_WEIGHT`` of its area, plus its
        width per point of the shortfall."""
        pts, segs, others = own
        if not len(others):
            return np.zeros(len(x0))
        d2_own = self._box_point_d2(x0, y0, x1, y1, pts).min(axis=1)
        for p, q in segs:
            d2_own = np.minimum(d2_own, self._box_segment_d2(x0, y0, x1, y1, p, q))
        d_other = np.sqrt(self._box_point_d2(x0, y0, x1, y1, others).min(axis=1))
        short = np.sqrt(d2_own) + LABEL_OWN_MARGIN - d_other
        return np.where(short > 0, LABEL_NEARER_WEIGHT * area + short * (x1 - x0), 0.0)

    def _leader_penalty(self, x0, y0, x1, y1, area, anchor):
        """``LABEL_NEARER_WEIGHT`` of the area for each earlier leader the leader from ``anchor``
        to a box's centre crosses (n, m)."""
        ax_, ay_ = anchor
        cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
        lead = np.array(self.leaders, dtype=float).reshape(-1, 4)
        a0, a1, c0, c1 = (lead[None, :, k] for k in range(4))

        def orient(px, py, qx, qy, rx, ry):
            return (qx - px) * (ry - py) - (qy - py) * (rx - px)

        o1 = orient(ax_, ay_, cx[:, None], cy[:, None], a0, a1)
        o2 = orient(ax_, ay_, cx[:, None], cy[:, None], c0, c1)
        o3 = orient(a0, a1, c0, c1, ax_, ay_)
        o4 = orient(a0, a1, c0, c1, cx[:, None], cy[:, None])
        cross = (o1 * o2 < 0) & (o3 * o4 < 0)
        return np.where(cross, (LABEL_NEARER_WEIGHT * area)[:, None], 0.0)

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
        own = self.owner(text, anchors)
        for i, a in enumerate(anchors):
            if best is not None and best < 0.5 * i - LABEL_TIE:
                break
            ax_, ay_ = self.to_pt(a)
            x0 = np.where(ux > 0, ax_ + ox, np.where(ux < 0, ax_ + ox - w, ax_ - w / 2))
            y0 = np.where(uy > 0, ay_ + oy, np.where(uy < 0, ay_ + oy - h, ay_ - h / 2))
            x1, y1 = x0 + w, y0 + h
            sc = (self.scores(x0, y0, x1, y1, ignore_tags, own, (ax_, ay_) if self.far else None)
                  + 0.02 * w * h * 0.05 * rank + 0.5 * float(i))
            # first candidate better than every earlier one by more than 1e-9 (a scalar scan keeps
            # the tie-breaking of the rank order exactly)
            for k, sk in enumerate(sc.tolist()):
                if best is None or sk < best - LABEL_TIE:
                    best, pick = sk, (i, k, (float(x0[k]), float(y0[k]), float(x1[k]), float(y1[k])), (ax_, ay_))
        i, k, box, ap = pick
        anchor = anchors[i]
        self.boxes.append(box)
        # the penalty alone: the score less the rank and anchor terms
        penalty = best - 0.02 * w * h * 0.05 * float(k) - 0.5 * float(i)
        self.placed.append({"text": text, "box": box, "anchor": ap, "score": best, "penalty": penalty,
                            "area": w * h})
        cx, cy = (box[0] + box[2]) / 2, (box[1] + box[3]) / 2
        if self.far:
            self.leaders.append((ap[0], ap[1], cx, cy))
        return anchor, (cx - ap[0], cy - ap[1])


    def place_all(self, items):
        """Place the labels ``items`` ((text, anchors, fontsize, ignore_tags, weight) each, in order
        of priority) and return what :meth:`place` returns for each, in that order.

        Greedily in order first; then, while it lowers the sum of their scores, a label whose
        penalty is at least ``LABEL_REPAIR_SHARE`` of its area (a link across it, another joint
        nearer, a crossed leader) is placed first and the others after it in their order (the
        worst such label first, ties by order; at most ``LABEL_REPAIR_TRIALS`` orders per label
        tried).  Deterministic: the same orders are tried for the same drawing."""
        start = (len(self.boxes), len(self.placed), len(self.leaders))
        order = list(range(len(items)))
        best = self._place_in(items, order, start)
        tried = {tuple(order)}
        for _ in range(LABEL_REPAIR_TRIALS * len(items)):
            spots, total, records = best
            bad = sorted((k for k in order if records[k]["penalty"] >= LABEL_REPAIR_SHARE * records[k]["area"]),
                         key=lambda k: (-records[k]["penalty"], k))
            trials = [[k] + [j for j in order if j != k] for k in bad]
            trials = [t for t in trials if tuple(t) not in tried]
            if not trials:
                break
            trial = trials[0]
            tried.add(tuple(trial))
            got = self._place_in(items, trial, start)
            if got[1] < total - LABEL_TIE:
                order, best = trial, got
        self._place_in(items, order, start)
        return best[0]

    def _place_in(self, items, order, start):
        """The labels ``items`` placed in ``order`` after the first ``start`` (boxes, records,
        leaders) are kept: ``(spots, total score, records)``, spots and records by item."""
        nb, npl, nl = start
        del self.boxes[nb:], self.placed[npl:], self.leaders[nl:]
        spots, records, total = [None] * len(items), [None] * len(items), 0.0
        for k in order:
            text, anchors, fontsize, ignore, weight = items[k]
            spots[k] = self.place(text, anchors, fontsize, ignore, weight)
            records[k] = self.placed[-1]
            total += records[k]["score"]
        return spots, total, records


def box_of(placer, pts):
    """The box ``(x0, y0, x1, y1)`` in display points of the data points ``pts``."""
    arr = np.array([placer.to_pt(p) for p in pts])
    return (arr[:, 0].min(), arr[:, 1].min(), arr[:, 0].max(), arr[:, 1].max())
