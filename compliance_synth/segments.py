"""Exact predicates on segments of the plane given by floats: orientation signs via fractions.

Shared by the spec's polygon self-intersection test (``schemas/spec.py``) and the physical
conflicts of a mechanism (:mod:`compliance_synth.conflicts`).  No numpy: validating a spec does
not load it.
"""
from __future__ import annotations

from fractions import Fraction

__all__ = ["orientation", "segments_touch", "segments_conflict", "meeting_point"]


def orientation(p, q, r) -> int:
    """The sign of the turn p → q → r (+1 left, −1 right, 0 collinear), exact for the given floats."""
    p, q, r = ([Fraction(c) for c in x] for x in (p, q, r))
    v = (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    return (v > 0) - (v < 0)


def _within_box(p, q, r) -> bool:
    """``r`` lies in the bounding box of ``p q`` (on the segment, when the three are collinear)."""
    return min(p[0], q[0]) <= r[0] <= max(p[0], q[0]) and min(p[1], q[1]) <= r[1] <= max(p[1], q[1])


def _boxes_apart(a, b, c, d) -> bool:
    """The bounding boxes of ``a b`` and ``c d`` are disjoint (float comparisons are exact)."""
    return (max(a[0], b[0]) < min(c[0], d[0]) or max(c[0], d[0]) < min(a[0], b[0])
            or max(a[1], b[1]) < min(c[1], d[1]) or max(c[1], d[1]) < min(a[1], b[1]))


def segments_touch(a, b, c, d) -> bool:
    """The closed segments ``a b`` and ``c d`` have a point in common (exact)."""
    if _boxes_apart(a, b, c, d):
        return False
    o1, o2, o3, o4 = orientation(a, b, c), orientation(a, b, d), orientation(c, d, a), orientation(c, d, b)
    return ((o1 * o2 < 0 and o3 * o4 < 0) or (o1 == 0 and _within_box(a, b, c)) or (o2 == 0 and _within_box(a, b, d))
            or (o3 == 0 and _within_box(c, d, a)) or (o4 == 0 and _within_box(c, d, b)))


def segments_conflict(a, b, c, d):
    """How the segments ``a b`` and ``c d`` conflict: ``"overlap"`` (collinear, sharing a stretch of
    positive length), ``"cross"`` (another common point than a shared endpoint) or None (exact)."""
    a, b, c, d = (tuple(float(x) for x in p) for p in (a, b, c, d))
    shared = [(p, q) for p, q in ((a, c), (a, d), (b, c), (b, d)) if p == q]
    collinear = orientation(a, b, c) == 0 and orientation(a, b, d) == 0
    if shared:
        if a == b or c == d:  # a segment of length 0 (two coincident points: a clearance conflict)
            return None
        if len(shared) > 1:  # the same segment twice
            return "overlap"
        s = shared[0][0]
        u = b if s == a else a  # the far ends, seen from the shared endpoint
        w = d if s == c else c
        same_way = (Fraction(u[0]) - Fraction(s[0])) * (Fraction(w[0]) - Fraction(s[0])) + (
            Fraction(u[1]) - Fraction(s[1])) * (Fraction(w[1]) - Fraction(s[1])) > 0
        return "overlap" if collinear and same_way else None
    if not segments_touch(a, b, c, d):
        return None
    return "overlap" if collinear and a != b and c != d else "cross"


def meeting_point(a, b, c, d):
    """Where the segments of a ``"cross"`` conflict meet (an end lying on the other, when parallel)."""
    a, b, c, d = ([Fraction(x) for x in p] for p in (a, b, c, d))
    ex, ey, fx, fy = b[0] - a[0], b[1] - a[1], d[0] - c[0], d[1] - c[1]
    den = ex * fy - ey * fx
    if den == 0:  # a zero-length segment, or parallel ones touching at an end
        for p, (q, r) in ((c, (a, b)), (d, (a, b)), (a, (c, d)), (b, (c, d))):
            if orientation(q, r, p) == 0 and _within_box(q, r, p):
                return float(p[0]), float(p[1])
    t = ((c[0] - a[0]) * fy - (c[1] - a[1]) * fx) / den
    return float(a[0] + t * ex), float(a[1] + t * ey)
