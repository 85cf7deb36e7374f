"""Exact predicates on segments of the plane given by floats: orientation signs via fractions.

Shared by the spec's polygon self-intersection test (``schemas/spec.py``) and the physical
conflicts of a mechanism (:mod:`compliance_synth.design.conflicts`).  No numpy: validating a spec does
not load it.
"""
from __future__ import annotations

from fractions import Fraction

__all__ = ["orientation", "segments_touch", "segments_conflict", "meeting_point"]


def orientation(p, q, r) -> int:
    """The sign of the turn p → q → r, exact for the given floats.

    Parameters
    ----------
    p, q, r : sequence of float, length 2
        Points ``(x, y)``.

    Returns
    -------
    int
        +1 for a left turn, −1 for a right turn, 0 when the three are collinear.

    Examples
    --------
    >>> orientation((0, 0), (1, 0), (1, 1)), orientation((0, 0), (1, 0), (2, 0))
    (1, 0)
    >>> orientation((0.1, 0.1), (0.2, 0.3), (0.3, 0.5))  # collinear in decimal, not as floats
    1
    """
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
    """Whether the closed segments ``a b`` and ``c d`` have a point in common (exact).

    Parameters
    ----------
    a, b, c, d : sequence of float, length 2
        The segments' endpoints.

    Returns
    -------
    bool

    Examples
    --------
    >>> segments_touch((0, 0), (2, 2), (0, 2), (2, 0)), segments_touch((0, 0), (1, 0), (1, 0), (1, 5))
    (True, True)
    >>> segments_touch((0, 0), (1, 0), (0, 1), (1, 1))
    False
    """
    if _boxes_apart(a, b, c, d):
        return False
    o1, o2, o3, o4 = orientation(a, b, c), orientation(a, b, d), orientation(c, d, a), orientation(c, d, b)
    return ((o1 * o2 < 0 and o3 * o4 < 0) or (o1 == 0 and _within_box(a, b, c)) or (o2 == 0 and _within_box(a, b, d))
            or (o3 == 0 and _within_box(c, d, a)) or (o4 == 0 and _within_box(c, d, b)))


def segments_conflict(a, b, c, d):
    """How the segments ``a b`` and ``c d`` conflict (exact).

    Parameters
    ----------
    a, b, c, d : sequence of float, length 2
        The segments' endpoints.

    Returns
    -------
    {"overlap", "cross"} or None
        ``"overlap"``: collinear, sharing a stretch of positive length; ``"cross"``: a common point
        other than a shared endpoint; None: no conflict (disjoint, or meeting only at a shared
        endpoint; a segment of length 0 at a shared endpoint is not judged here).

    Examples
    --------
    >>> segments_conflict((0, 0), (2, 0), (1, 0), (3, 0)), segments_conflict((0, 0), (2, 2), (0, 2), (2, 0))
    ('overlap', 'cross')
    >>> segments_conflict((0, 0), (1, 0), (1, 0), (1, 1)) is None
    True
    """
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
    """Where the segments of a ``"cross"`` conflict meet.

    Parameters
    ----------
    a, b, c, d : sequence of float, length 2
        The endpoints of two segments that :func:`segments_conflict` calls ``"cross"``.

    Returns
    -------
    tuple of float, length 2
        The intersection ``(x, y)`` (computed exactly, then rounded); for parallel segments, an end
        of one lying on the other.

    Examples
    --------
    >>> meeting_point((0, 0), (2, 2), (0, 2), (2, 0))
    (1.0, 1.0)
    """
    a, b, c, d = ([Fraction(x) for x in p] for p in (a, b, c, d))
    ex, ey, fx, fy = b[0] - a[0], b[1] - a[1], d[0] - c[0], d[1] - c[1]
    den = ex * fy - ey * fx
    if den == 0:  # a zero-length segment, or parallel ones touching at an end
        for p, (q, r) in ((c, (a, b)), (d, (a, b)), (a, (c, d)), (b, (c, d))):
            if orientation(q, r, p) == 0 and _within_box(q, r, p):
                return float(p[0]), float(p[1])
    t = ((c[0] - a[0]) * fy - (c[1] - a[1]) * fx) / den
    return float(a[0] + t * ex), float(a[1] + t * ey)
