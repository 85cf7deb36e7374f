"""Physical conflicts of a mechanism as written: components closer than a clearance,
crossing springs and crossing links.

A serial chain's links are the segments between consecutive joints J1–J2, …, J(n−1)–Jn (the
ground symbol sits at J1, the end effector after Jn; neither is a segment).  A spring is the
segment between its two attachment points as written (its axis is an infinite line in the
algebra; the physical spring is not).  Two segments *cross* when they have a point in common other
than an endpoint they share — a proper crossing, an endpoint on the other segment, or a collinear
overlap of positive length (two consecutive links folded back onto each other); consecutive links,
which share a joint, do not cross otherwise.  The tests on the written numbers are exact
(orientation signs of the given floats via fractions); distances are Euclidean, in the file's length
units.  The sampler's bulk filter (:func:`segment_pairs_meet`, :func:`near_pairs`) is conservative:
it counts segments within :data:`~compliance_synth.tolerances.CROSSING_MARGIN` of meeting as crossing and points within a
relative :data:`~compliance_synth.tolerances.CLEARANCE_MARGIN` of the clearance as too close, so that what it accepts passes the
exact test after the numbers are rounded to the file's floats.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from compliance_synth.behaviour.duality import LINES, POINTS
from compliance_synth.geometry.segments import meeting_point, orientation, segments_conflict, segments_touch  # noqa: F401 (re-exported)
from compliance_synth.tolerances import CLEARANCE_MARGIN

__all__ = ["DEFAULT_CLEARANCE", "Conflict", "clearance_of", "orientation", "segments_touch", "segments_conflict",
           "find_conflicts", "conflict_text", "mechanism_conflicts", "judged_layout", "with_conflict_warnings", "segment_pairs_meet",
           "near_pairs"]

# The default min_clearance, in characteristic lengths: two joints, or two springs' attachment
# points, closer than this are warned of (the spec's ``min_clearance:`` overrides it, in length units).
# The same fraction of ℓ as the near-coincidence of fixed components (tolerances.NEAR_COINCIDENT).
DEFAULT_CLEARANCE = 0.05


def _overlap_length(a, b, c, d) -> float:
    """The length of the stretch two collinear segments share."""
    a, b, c, d = (np.asarray(p, float) for p in (a, b, c, d))
    e = (b - a) if np.any(b != a) else (d - c)
    length = float(np.sqrt(e[0] * e[0] + e[1] * e[1]))
    u = e / length
    t = [float((p - a)[0] * u[0] + (p - a)[1] * u[1]) for p in (a, b, c, d)]
    return max(0.0, min(max(t[0], t[1]), max(t[2], t[3])) - max(min(t[0], t[1]), min(t[2], t[3])))


# ---------------------------------------------------------------------------------------------
# The conflicts of a mechanism as written

@dataclass(frozen=True)
class Conflict:
    """One conflict: ``what`` is ``"joints"`` or ``"attachments"`` (closer than the clearance,
    ``distance`` apart), ``"links"`` or ``"springs"`` (``how`` ``"cross"`` at ``point``, or
    ``"overlap"`` along ``distance``); ``components``: the two joints or springs, or the two links'
    joints ``(J1, J2, J3, J4)``."""

    what: str
    components: tuple
    distance: float | None = None
    how: str | None = None
    point: tuple | None = None


def _distance(p, q) -> float:
    dx, dy = float(p[0]) - float(q[0]), float(p[1]) - float(q[1])
    return float(np.sqrt(dx * dx + dy * dy))


def find_conflicts(element, names, geometry, attachments, clearance):
    """The conflicts of a mechanism as written, in name order.

    Parameters
    ----------
    element : Geometry
        :data:`~compliance_synth.behaviour.duality.POINTS` (serial: ``geometry``, array_like, shape (n, 2),
        the joint positions, the chain in name order) or :data:`~compliance_synth.behaviour.duality.LINES`
        (parallel: ``attachments``, array_like, shape (n, 2, 2), or None when the file has none).
    names : sequence of str, length n
        The components' names.
    geometry, attachments : array_like or None
        As above; the one the element does not read is ignored.
    clearance : float
        The least distance between two joints, or two springs' attachment points (length units).

    Returns
    -------
    list of Conflict
        Clearance conflicts first (the closest pair of points per pair of components), then crossings.
    """
    names = list(names)
    shape = _WRITTEN[element](names, geometry, attachments)
    if shape is None:
        return []
    groups, segments, segment_names = shape
    near, crossing = _WORDS[element]
    out = []
    for i, j in itertools.combinations(range(len(groups)), 2):
        d = min(_distance(p, q) for p in groups[i] for q in groups[j])
        if d < clearance:
            out.append(Conflict(near, (names[i], names[j]), d))
    for i, j in itertools.combinations(range(len(segments)), 2):
        how = segments_conflict(*segments[i], *segments[j])
        if how is None:
            continue
        who = segment_names[i] + segment_names[j]
        if how == "cross":
            out.append(Conflict(crossing, who, how=how, point=meeting_point(*segments[i], *segments[j])))
        else:
            out.append(Conflict(crossing, who, _overlap_length(*segments[i], *segments[j]), how))
    return out


def _chain_shape(names, geometry, attachments):
    """A chain as written: each joint's point, the links between consecutive joints, and each
    link's two joints."""
    pts = [tuple(map(float, p)) for p in np.asarray(geometry, float)]
    segments = [(pts[i], pts[i + 1]) for i in range(len(pts) - 1)]
    return [[p] for p in pts], segments, [(names[i], names[i + 1]) for i in range(len(segments))]


def _suspension_shape(names, geometry, attachments):
    """A suspension as written: each spring's two attachment points and its segment between them
    (None without attachments: nothing to test)."""
    if attachments is None or any(a is None for a in attachments):
        return None
    segments = [tuple(tuple(map(float, p)) for p in a) for a in np.asarray(attachments, float)]
    return [list(seg) for seg in segments], segments, [(nm,) for nm in names]


# How each element's mechanism is laid out as written, and the words of its two conflicts (points
# too close; segments that meet).
_WRITTEN = {POINTS: _chain_shape, LINES: _suspension_shape}
_WORDS = {POINTS: ("joints", "links"), LINES: ("attachments", "springs")}


def _len(x, unit, ell, after=""):
    """A length in the file's units first (then ``after``), in ℓ in brackets."""
    return f"{x:.3g}{unit}{after} [{x / ell:.3g} ℓ]"


def conflict_text(conflict: Conflict, ell, clearance, length_unit=None, default=False) -> str:
    """The warning of one conflict, distances in the file's length unit first and in ℓ in brackets.

    E.g. ``S3 and S4 attachments 0.8 mm apart [0.011 ℓ], closer than min_clearance 2 mm [0.0274 ℓ]``.

    Parameters
    ----------
    conflict : Conflict
    ell : float
        The target's characteristic length.
    clearance : float
        The clearance used, in length units.
    length_unit : str or None
        The file's length unit (None: no unit written).
    default : bool
        Whether the clearance is the default (``the default min_clearance``: the spec gave none).

    Returns
    -------
    str
    """
    unit = f" {length_unit}" if length_unit else ""
    c = conflict
    if c.what in ("joints", "attachments"):
        noun = " attachments" if c.what == "attachments" else ""
        return (f"{c.components[0]} and {c.components[1]}{noun} {_len(c.distance, unit, ell, ' apart')}, closer "
                f"than {'the default ' if default else ''}min_clearance {_len(clearance, unit, ell)}")
    who = (f"links {c.components[0]}–{c.components[1]} and {c.components[2]}–{c.components[3]}"
           if c.what == "links" else f"springs {c.components[0]} and {c.components[1]}")
    between = "" if c.what == "links" else " (their segments between attachments)"
    if c.how == "cross":
        x, y = (v + 0.0 for v in c.point)
        return f"{who} cross at ({x:.4g}, {y:.4g}){unit}{between}"
    return f"{who} overlap along {_len(c.distance, unit, ell)}: they lie on one line{between}"


def clearance_of(min_clearance, ell):
    """The clearance in length units.

    Parameters
    ----------
    min_clearance : float or None
        The spec's ``min_clearance`` (length units), or None for :data:`DEFAULT_CLEARANCE` ℓ.
    ell : float or ndarray, shape (...)
        The characteristic length ℓ.

    Returns
    -------
    float or ndarray, shape (...)
        ``min_clearance`` as given (broadcast to ``ell``'s shape), or ``DEFAULT_CLEARANCE · ell``.
    """
    return DEFAULT_CLEARANCE * ell if min_clearance is None else min_clearance + 0.0 * ell


def mechanism_conflicts(mech, min_clearance=None):
    """The conflicts of a :class:`~compliance_synth.design.mechanism.Mechanism` as written.

    Parameters
    ----------
    mech : Mechanism
    min_clearance : float or None
        Used when the mechanism's settings give none; with neither, :data:`DEFAULT_CLEARANCE` ℓ.

    Returns
    -------
    conflicts : list of Conflict
        :func:`find_conflicts` of its written numbers.
    texts : list of str
        Their warnings (:func:`conflict_text`), in the file's length unit.  With prismatic joints
        or torsional springs, the revolute joints and line springs are judged (:func:`judged_layout`:
        a prismatic joint or a torsional spring has no place of its own, the build view says so);
        a mechanism of a rank-deficient target is not (its joints lie on one line or point, its axes
        through one point or along one direction, by definition; docs/formats.md).
    clearance : float or None
        The clearance used, in length units (None: a rank-deficient target's without a
        ``min_clearance``).
    """
    given = getattr(mech.settings, "min_clearance", None) if mech.settings is not None else None
    given = min_clearance if given is None else given
    if mech.rank < 3:  # on a force line, through a pivot: its elements meet by design (no ℓ either)
        return [], [], None if given is None else float(given)
    clearance = float(clearance_of(given, mech.ell))
    found = find_conflicts(mech.kind.element, *judged_layout(mech), clearance)
    unit = (mech.units or {}).get("length")
    return found, [conflict_text(c, mech.ell, clearance, unit, given is None) for c in found], clearance


def judged_layout(mech):
    """The names, geometry and attachments :func:`find_conflicts` judges of ``mech``: every component,
    or with prismatic joints or torsional springs the revolute joints (the chain's links then join
    consecutive revolute joints: a prismatic joint in between has no link length) and the line
    springs (their attachment points; None when one has none)."""
    if not getattr(mech, "typed", False):
        return mech.names, mech.geometry, mech.attachments
    keep = [i for i, finite in enumerate(mech.finite) if finite]
    att = mech.attachment_list()
    attachments = None if att is None or any(att[i] is None for i in keep) else np.array([att[i] for i in keep], float)
    return [mech.names[i] for i in keep], np.asarray(mech.geometry, float)[keep], attachments


def with_conflict_warnings(mech, min_clearance=None, replacing=()):
    """``mech`` with the texts of its conflicts after its warnings.

    Parameters
    ----------
    mech : Mechanism
    min_clearance : float or None
        As for :func:`mechanism_conflicts`.
    replacing : iterable of str
        Warnings left out: the conflicts of the geometry it was made from (a refit).

    Returns
    -------
    Mechanism
        ``mech`` itself when nothing changes, else a copy with the warnings replaced.
    """
    import dataclasses

    _, texts, _ = mechanism_conflicts(mech, min_clearance)
    kept = tuple(w for w in mech.warnings if w not in set(replacing))
    if not texts and len(kept) == len(mech.warnings):
        return mech
    return dataclasses.replace(mech, warnings=kept + tuple(texts))


# ---------------------------------------------------------------------------------------------
# The sampler's bulk filter (floats, conservative)

def _cross(ux, uy, vx, vy):
    return ux * vy - uy * vx


def segment_pairs_meet(a, b, c, d, margin):
    """Whether segments meet, or come within about ``margin`` of meeting (conservative).

    Each segment's ends are not strictly on one side of the other's line (beyond ``margin`` times
    its length), and their bounding boxes, grown by ``margin``, overlap.

    Parameters
    ----------
    a, b, c, d : ndarray, shape (..., 2)
        The segments ``a b`` and ``c d``.
    margin : float or ndarray, shape (...)
        A length, broadcasting against ``(...)``.

    Returns
    -------
    ndarray of bool, shape (...)
    """
    e, f = b - a, d - c
    le = np.sqrt(e[..., 0] ** 2 + e[..., 1] ** 2)
    lf = np.sqrt(f[..., 0] ** 2 + f[..., 1] ** 2)

    def side(o, length):
        tol = margin * length
        return (o > tol).astype(np.int8) - (o < -tol).astype(np.int8)

    s1 = side(_cross(e[..., 0], e[..., 1], c[..., 0] - a[..., 0], c[..., 1] - a[..., 1]), le)
    s2 = side(_cross(e[..., 0], e[..., 1], d[..., 0] - a[..., 0], d[..., 1] - a[..., 1]), le)
    s3 = side(_cross(f[..., 0], f[..., 1], a[..., 0] - c[..., 0], a[..., 1] - c[..., 1]), lf)
    s4 = side(_cross(f[..., 0], f[..., 1], b[..., 0] - c[..., 0], b[..., 1] - c[..., 1]), lf)
    grow = np.asarray(margin)[..., None]
    lo1, hi1 = np.minimum(a, b) - grow, np.maximum(a, b) + grow
    lo2, hi2 = np.minimum(c, d), np.maximum(c, d)
    boxes = np.all((lo1 <= hi2) & (lo2 <= hi1), axis=-1)
    return boxes & (s1 * s2 <= 0) & (s3 * s4 <= 0)


def folded_back(a, b, c, margin):
    """Whether consecutive segments ``a b`` and ``b c`` nearly overlap.

    Parameters
    ----------
    a, b, c : ndarray, shape (..., 2)
    margin : float or ndarray, shape (...)
        A relative length: ``c`` within about ``margin`` times the longer segment of the line
        ``a b``.

    Returns
    -------
    ndarray of bool, shape (...)
        True where ``c`` lies that near the line ``a b``, on ``a``'s side of ``b``.
    """
    u, w = a - b, c - b
    lu = np.sqrt(u[..., 0] ** 2 + u[..., 1] ** 2)
    lw = np.sqrt(w[..., 0] ** 2 + w[..., 1] ** 2)
    along = u[..., 0] * w[..., 0] + u[..., 1] * w[..., 1]
    return (np.abs(_cross(u[..., 0], u[..., 1], w[..., 0], w[..., 1])) <= margin * np.maximum(lu, lw)) & (along > 0)


def near_pairs(p, q, clearance):
    """Whether points are closer than the clearance (grown by :data:`~compliance_synth.tolerances.CLEARANCE_MARGIN`).

    Parameters
    ----------
    p, q : ndarray, shape (..., 2)
    clearance : float or ndarray, shape (...)
        In length units.

    Returns
    -------
    ndarray of bool, shape (...)
    """
    d2 = (p[..., 0] - q[..., 0]) ** 2 + (p[..., 1] - q[..., 1]) ** 2
    limit = clearance * (1.0 + CLEARANCE_MARGIN)
    return d2 < limit * limit
