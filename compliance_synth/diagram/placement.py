"""Label placement in display points, avoiding markers, segments and the other labels.

A label of a component (a joint, a spring, an attachment point's coordinates) also belongs to
what it names: its box should be nearer that than any other joint or attachment point (a
*site*), and no label should lie across a link or a spring (a *stroke*).  In the build view,
whose long labels are joined to their anchors by leaders, the leaders should not cross.

Numpy only: the placer reads the axes' data-to-display transform and measures text with the
renderer it is given, but imports nothing of matplotlib.  The scoring is elementwise arithmetic
(:mod:`.boxes`), so the same drawing places its labels in the same boxes on every machine.
"""
from __future__ import annotations

import itertools
import math

import numpy as np

from compliance_synth.tolerances import LABEL_OWN_MARGIN, LABEL_RANK_STEP, LABEL_SAME_POINT, LABEL_TIE

from .boxes import (entry_points, overlaps, point_distances, polyline_distance, segments_cross,
                    segments_meet_boxes)

# Candidate boxes around an anchor, in rank order (radius, then direction, then slide):
# (ox, oy, fx, fy) with the box's lower left corner at the anchor + (ox, oy) - (fx w, fy h) for a
# box of w x h points: beside the offset point on the side of its direction, centred on it across
# (fx or fy 0.5), and for a box above or below, also slid along it by the fractions _SLIDES
# (between two links that leave a joint downwards, say).  The directions: the eight of the
# compass, then the eight between them (a long label fits between two links at a shallower or
# steeper angle).
_RADII = (4.0, 9.0, 16.0, 26.0)
_DIRS = ((1, 1), (1, -1), (-1, 1), (-1, -1), (1, 0), (-1, 0), (0, 1), (0, -1),
         (2, 1), (2, -1), (-2, 1), (-2, -1), (1, 2), (1, -2), (-1, 2), (-1, -2))
_SLIDES = (0.3, 0.7, 0.1, 0.9)
# The build view's labels are longer (coordinates, values, units) and drawn with leaders: they may
# also go farther from their anchors.
_FAR_RADII = _RADII + (40.0, 60.0, 90.0, 130.0)

# The penalties of a box, in points² (or points² per point of a length), over its area ``A``:
_OUT = 400.0       # per point of the box outside the frame
_ON_LABEL = 30.0   # per point² over an earlier label
_ON_MARKER = 12.0  # per point² over a marker
_ON_LINE = 0.35    # times A, for each segment across the box (a construction line, an axis)
_ON_STROKE = 3.0   # times A more, for each segment of a link or a spring across it
_NEARER = 2.0      # times A, for a component's label nearer another site than its own (by the margin) ...
_SHORT = 1.0       # ... plus its width times this per point it falls short
_CROSSING = 1.0    # times A, for each earlier leader its leader crosses (build view)
_MORE_LINES = 0.05  # times A per line after the first (far: a long label where one line finds no room)
# A box is clean (no fault) below this times its area: a construction line across it at most.
_CLEAN = 0.5


def _candidate_offsets(radii, dirs, slides=()):
    rows = []
    for r in radii:
        for ux, uy in dirs:
            n = math.hypot(ux, uy)
            side = [(0.0 if ux > 0 else 1.0 if ux < 0 else 0.5, 0.0 if uy > 0 else 1.0 if uy < 0 else 0.5)]
            if ux == 0:
                side += [(f, side[0][1]) for f in slides]
            rows += [(r * ux / n, r * uy / n, fx, fy) for fx, fy in side]
    return np.array(rows, dtype=float)


_CANDIDATES = _candidate_offsets(_RADII, _DIRS, _SLIDES)
_FAR_CANDIDATES = _candidate_offsets(_FAR_RADII, _DIRS, _SLIDES)


def is_stroke(tag):
    """Whether a segment tagged ``tag`` is a link (``"chain"``) or a spring (``("spring", name)``)."""
    return tag == "chain" or (isinstance(tag, tuple) and tag[:1] == ("spring",))


class Placer:
    """Placement of a panel's labels, avoiding markers, segments and each other (:meth:`place_all`).

    Everything is in display points (the figure is drawn at 72 dpi).  The candidates of one
    label (boxes around each of its anchors) are scored at once against all obstacles with
    numpy; ties go to the earlier candidate (text variant, anchor, rank).  ``far`` (the build
    view): candidates farther out, long texts also on two or three lines, and the labels'
    leaders kept from crossing.
    """

    def __init__(self, ax, renderer, measure, far=False):
        self.ax = ax
        self.far = far
        self.offsets = _FAR_CANDIDATES if far else _CANDIDATES
        self.renderer = renderer
        self.measure = measure  # (text, fontsize, weight) -> (width, height) in display units
        self.scale = 72.0 / ax.figure.dpi
        bb = ax.get_window_extent(renderer)
        self.frame = (bb.x0 * self.scale, bb.y0 * self.scale, bb.x1 * self.scale, bb.y1 * self.scale)
        self.boxes = []      # placed label boxes (a record)
        self.markers = []    # marker boxes
        self.sites = []      # joints and attachment points (points), what component labels belong to
        self.leaders = []    # (anchor, end) of each placed label's leader (far; a record)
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

    def add_site(self, xy):
        """A joint or an attachment point: a component's label must be nearer its own than this."""
        self.sites.append(self.to_pt(xy))

    def add_segment(self, a, b, tag=None):
        self.segments.append((self.to_pt(a), self.to_pt(b), tag))
        self._segment_cache.clear()

    def add_polyline(self, pts, tag=None):
        for a, b in zip(pts[:-1], pts[1:]):
            self.add_segment(a, b, tag)

    def text_size(self, text, fontsize, weight="normal"):
        """The size (points) of the box of ``text`` (its lines as matplotlib lays them out), with
        the rounded white background box (pad 0.12 em each side) and a little air."""
        w, h = self.measure(text, fontsize, weight)
        pad = 2 * 0.12 * fontsize + 1.5
        return w * self.scale + pad, h * self.scale + pad

    def _segment_arrays(self, ignore_tags):
        """Ends ``p``, ``q`` (m, 2) of the segments not tagged ``ignore_tags``, their bounding
        boxes ``lo``, ``hi`` and each one's penalty over a box's area (a stroke's the higher);
        kept until a segment is added (the labels are placed after all are)."""
        if ignore_tags not in self._segment_cache:
            kept = [(p, q, tag) for p, q, tag in self.segments if tag is None or tag not in ignore_tags]
            p = np.array([s[0] for s in kept], dtype=float).reshape(-1, 2)
            q = np.array([s[1] for s in kept], dtype=float).reshape(-1, 2)
            weight = np.array([_ON_LINE + _ON_STROKE if is_stroke(s[2]) else _ON_LINE for s in kept], dtype=float)
            self._segment_cache[ignore_tags] = (p, q, np.minimum(p, q), np.maximum(p, q), weight)
        return self._segment_cache[ignore_tags]

    def penalties(self, x0, y0, x1, y1, ignore_tags=(), own=None):
        """What every candidate box costs whatever the other labels do: outside the frame, over
        markers, crossed by segments (except those tagged ``ignore_tags``; links and springs the
        most) and, with ``own`` (:meth:`own_of`), nearer another site than its own."""
        fx0, fy0, fx1, fy1 = self.frame
        area = (x1 - x0) * (y1 - y0)
        out = (np.maximum(0.0, fx0 - x0) + np.maximum(0.0, x1 - fx1) + np.maximum(0.0, fy0 - y0)
               + np.maximum(0.0, y1 - fy1))
        terms = [(_OUT * out)[:, None]]
        if self.markers:
            terms.append(_ON_MARKER * overlaps(x0, y0, x1, y1, self.markers))
        p, q, lo, hi, weight = self._segment_arrays(ignore_tags)
        if len(p):
            # only segments that reach the box around all candidates can hit one; the others
            # would add zero columns (x + 0.0 == x: the sums are unchanged)
            near = ~((hi[:, 0] < x0.min() - 1.0) | (lo[:, 0] > x1.max() + 1.0)
                     | (hi[:, 1] < y0.min() - 1.0) | (lo[:, 1] > y1.max() + 1.0))
            if near.any():
                hit = segments_meet_boxes(p[near], q[near], x0, y0, x1, y1)
                terms.append(np.where(hit, weight[near][None, :] * area[:, None], 0.0))
        if own is not None:
            terms.append(self._nearer(x0, y0, x1, y1, area, own)[:, None])
        # cumulative sum: the same left-to-right additions as a scalar loop over the obstacles
        return np.cumsum(np.hstack(terms), axis=1)[:, -1]

    def own_of(self, own):
        """``(polyline, others)`` in display points of a label that belongs to the data points
        ``own`` (a joint or an attachment point; a spring's zig-zag, its ends its sites): the
        polyline and the sites that are not its own."""
        line = np.array([self.to_pt(p) for p in own], dtype=float).reshape(-1, 2)
        ends = line[[0, -1]]
        others = [s for s in self.sites
                  if float(np.min((ends[:, 0] - s[0]) ** 2 + (ends[:, 1] - s[1]) ** 2)) > LABEL_SAME_POINT ** 2]
        return line, np.array(others, dtype=float).reshape(-1, 2)

    @staticmethod
    def _nearer(x0, y0, x1, y1, area, own):
        """A box not nearer its own polyline than every other site by ``LABEL_OWN_MARGIN``: ``_NEARER``
        times its area plus ``_SHORT`` times its width per point of the shortfall (n,)."""
        line, others = own
        if not len(others):
            return np.zeros(len(x0))
        d_own = polyline_distance(x0, y0, x1, y1, line)
        d_other = point_distances(x0, y0, x1, y1, others).min(axis=1)
        short = d_own + LABEL_OWN_MARGIN - d_other
        return np.where(short > 0, _NEARER * area + _SHORT * short * (x1 - x0), 0.0)

    def candidates(self, label):
        """The :class:`Candidates` of a queued label (:class:`.panel.Pending`): the boxes around
        each of its anchors, with their penalties (:meth:`penalties`); far, also those of its
        text on two or three lines (:func:`line_variants`), each line a little less preferred."""
        texts = line_variants(label.text) if self.far else [label.text]
        own = self.own_of(label.own) if label.own is not None else None
        ox, oy, fx, fy = self.offsets.T
        rank = np.arange(len(ox), dtype=float)
        rows = []
        for v, text in enumerate(texts):
            w, h = self.text_size(text, label.size, label.weight)
            for i, a in enumerate(label.anchors):
                ax_, ay_ = self.to_pt(a)
                x0, y0 = ax_ + ox - fx * w, ay_ + oy - fy * h
                # the preference among clean boxes: one line, near the anchor, in the directions'
                # order, the first anchor first
                preference = LABEL_RANK_STEP * w * h * rank + _MORE_LINES * w * h * v + 0.5 * i
                # scored anchor by anchor: the segments near one anchor's boxes are few
                penalty = self.penalties(x0, y0, x0 + w, y0 + h, label.ignore, own)
                rows.append((x0, y0, x0 + w, y0 + h, np.full(len(ox), v), np.full(len(ox), i),
                             np.full(len(ox), ax_), np.full(len(ox), ay_), penalty, preference))
        x0, y0, x1, y1, variant, index, ax_, ay_, penalty, preference = (np.concatenate(col) for col in zip(*rows))
        return Candidates(texts, x0, y0, x1, y1, variant, index, ax_, ay_, penalty, preference, self.far)

    def place_all(self, labels):
        """Place the queued ``labels`` (:class:`.panel.Pending`, in order of priority); for each,
        in that order, ``(text, anchor, offset)``: its text (on one line or more), the anchor
        (data) its box is at, and the offset (points) of the box's centre from it.

        Most constrained first: each time, of the labels not placed yet, the one with the
        fewest clean boxes left (:meth:`Candidates.clean`; labels with none last, ties in order
        of priority) takes its best box, which the others' boxes then avoid (and, far, its
        leader theirs).  The same labels, drawn the same, get the same boxes."""
        cands = [self.candidates(q) for q in labels]
        left = list(range(len(labels)))
        spots = [None] * len(labels)
        while left:
            counts = {j: int(np.count_nonzero(cands[j].clean())) for j in left}
            j = min(left, key=lambda j: (counts[j] == 0, counts[j], j))
            left.remove(j)
            c = cands[j]
            k = c.best()
            box = (float(c.x0[k]), float(c.y0[k]), float(c.x1[k]), float(c.y1[k]))
            self.boxes.append(box)
            anchor_pt = (float(c.ax[k]), float(c.ay[k]))
            leader = None
            if self.far:
                end = entry_points(anchor_pt[0], anchor_pt[1], *(np.array([v]) for v in box))[0]
                leader = (anchor_pt[0], anchor_pt[1], float(end[0]), float(end[1]))
                self.leaders.append(leader)
            for o in left:
                cands[o].avoid(box, leader)
            cx, cy = (box[0] + box[2]) / 2, (box[1] + box[3]) / 2
            spots[j] = (c.texts[int(c.variant[k])], labels[j].anchors[int(c.index[k])],
                        (cx - anchor_pt[0], cy - anchor_pt[1]))
        return spots


def line_variants(text, most=3):
    """``text`` on one line, then on two, ... up to ``most`` lines, broken between its parts where
    its longest line is shortest (in characters; the first such break).  The parts are separated
    by double spaces (name and coordinates, value, length, "(fixed)"), which a break replaces;
    a point's coordinates alone, "(x, y)", break after the comma instead."""
    sep, newline = (", ", ",\n") if text.startswith("(") and "  " not in text else ("  ", "\n")
    parts = text.split(sep)
    variants = [text]
    for n in range(2, min(most, len(parts)) + 1):
        best = None
        for cuts in itertools.combinations(range(1, len(parts)), n - 1):
            lines = [sep.join(parts[a:b]) for a, b in zip((0,) + cuts, cuts + (len(parts),))]
            longest = max(len(line) for line in lines)
            if best is None or longest < best[0]:
                best = (longest, newline.join(lines))
        variants.append(best[1])
    return variants


class Candidates:
    """The candidate boxes of one label (arrays (n,)): ``x0, y0, x1, y1``, the ``variant`` of its
    ``texts`` each holds, the ``index`` of the anchor it is around and that anchor ``ax, ay``
    (points), the ``penalty`` of the box (its own, then what the labels placed since add) and its
    ``preference`` (lines, rank, anchor)."""

    def __init__(self, texts, x0, y0, x1, y1, variant, index, ax, ay, penalty, preference, far):
        self.texts = texts
        self.x0, self.y0, self.x1, self.y1 = x0, y0, x1, y1
        self.variant, self.index, self.ax, self.ay = variant, index, ax, ay
        self.area = (x1 - x0) * (y1 - y0)
        self.penalty, self.preference, self.far = penalty, preference, far

    def clean(self):
        """Which boxes have no fault: a penalty below ``_CLEAN`` of their area (no earlier label,
        link, spring, other site or leader in the way; a construction line across it at most)."""
        return self.penalty < _CLEAN * self.area

    def best(self):
        """The index of the best box: the first whose score (penalty and preference) is within
        ``LABEL_TIE`` of the least."""
        score = self.penalty + self.preference
        return int(np.flatnonzero(score <= score.min() + LABEL_TIE)[0])

    def avoid(self, box, leader):
        """Add the penalty of a label placed at ``box`` (and ``leader``, far) to every box."""
        self.penalty = self.penalty + _ON_LABEL * overlaps(self.x0, self.y0, self.x1, self.y1, [box])[:, 0]
        if self.far and leader is not None:
            ends = entry_points(self.ax, self.ay, self.x0, self.y0, self.x1, self.y1)
            starts = np.stack([self.ax, self.ay], axis=1)
            cross = segments_cross(starts, ends, np.array([leader[:2]]), np.array([leader[2:]]))[:, 0]
            self.penalty = self.penalty + np.where(cross, _CROSSING * self.area, 0.0)


def box_of(placer, pts):
    """The box ``(x0, y0, x1, y1)`` in display points of the data points ``pts``."""
    arr = np.array([placer.to_pt(p) for p in pts])
    return (arr[:, 0].min(), arr[:, 1].min(), arr[:, 0].max(), arr[:, 1].max())
