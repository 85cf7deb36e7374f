"""Degeneracies named by component (coincident, collinear, concurrent or parallel, far away) and the
springs' attachments checked against their axes, within the incidence tolerance of the whitened
frame (``docs/definitions.md``)."""
from __future__ import annotations

import itertools

import numpy as np

from compliance_synth.behaviour.duality import KINDS, LINES, POINTS
from compliance_synth.geometry.screws import join, meet, point_from_twist, wrench_from_line
from compliance_synth.numerics.linalg3 import U, dot, matvec, norm
from compliance_synth.tolerances import INCIDENCE_TOL, REACH_LIMIT

from .report import AttachmentCheck, Degeneracy

__all__ = ["join_names", "degeneracies", "far_distances", "attachment_checks"]


def join_names(names, ks):
    """The components ``ks`` named in a sentence, in index order.

    Parameters
    ----------
    names : list of str
    ks : iterable of int
        At least one index.

    Returns
    -------
    str
        ``"J1, J2 and J3"``.

    Examples
    --------
    >>> join_names(["J1", "J2", "J3", "J4", "J5"], [3, 0, 1])
    'J1, J2 and J4'
    """
    ks = sorted(ks)
    return ", ".join(names[k] for k in ks[:-1]) + " and " + names[ks[-1]] if len(ks) > 1 else names[ks[0]]


def far_distances(kind, Us):
    """Whitened distance (ℓ) of each joint / axis from the centre.

    Parameters
    ----------
    kind : duality.ElementKind
    Us : ndarray, shape (n, 3)
        Whitened unit screws (points: third component 1; lines: |n| = 1).

    Returns
    -------
    ndarray, shape (n,)
        ``|(x, y)|`` of a joint, ``|c|`` of an axis; ``inf`` where not finite.
    """
    with np.errstate(all="ignore"):
        far = kind.element.reach(Us)  # whitened distance of a joint / an axis from the centre
    return np.where(np.isnan(far), np.inf, far)


def _coincident(kind, Us, finite, slack):
    """Groups (lists of indices, in order of their first member) of coincident components."""
    group = list(range(len(Us)))

    def root(i):
        while group[i] != i:
            i = group[i]
        return i

    for i, j in itertools.combinations(range(len(Us)), 2):
        if not (finite[i] and finite[j]):
            continue
        if _DISTANCE[kind.element](Us[i], Us[j]) <= slack(i, j):
            group[root(j)] = root(i)
    groups = {}
    for i in range(len(Us)):
        groups.setdefault(root(i), []).append(i)
    return list(groups.values())


def _point_distance(a, b):
    """Whitened distance of two unit twists ``(3,)``."""
    return norm(a - b)


def _line_distance(a, b):
    """Whitened distance of two unit wrenches ``(3,)``, a line's wrench being defined up to sign."""
    return min(norm(a - b), norm(a + b))


def _joints_coincide(names, E, members):
    x, y = point_from_twist(E[members[0]])
    return (f"{join_names(names, members)} coincide at ({x:.6g}, {y:.6g}): joints at one "
            f"point act as one (degeneracy 0)")


def _axes_coincide(names, E, members):
    return f"{join_names(names, members)} lie on the same axis: springs on one line act as one (degeneracy 0)"


def _coincident_text(kind, names, E, members):
    return _COINCIDE_TEXT[kind.element](names, E, members)


def _collinear_joints(Us, reps, slack, a, b):
    """The joints ``reps`` on the line through joints ``a`` and ``b``."""
    f = join(Us[a], Us[b])  # the line through the two joints
    f = f / norm(f[:2])  # the unit line through the two joints (Eq. 13)
    return [k for k in reps if abs(dot(f, Us[k])) <= slack(a, b, k)], "collinear", None


def _concurrent_axes(Us, reps, slack, a, b):
    """The axes ``reps`` through the point where axes ``a`` and ``b`` meet (or parallel to them)."""
    f = join(Us[a], Us[b])  # where the two axes meet
    if abs(f[2]) <= INCIDENCE_TOL:  # parallel axes meet at infinity
        members = [k for k in reps if abs(Us[a][0] * Us[k][1] - Us[a][1] * Us[k][0]) <= INCIDENCE_TOL]
        return members, "parallel", None
    t = f / f[2]  # the unit twist where the two axes meet (Eq. 22)
    members = [k for k in reps if abs(dot(Us[k], t)) <= slack(a, b, k) * max(1.0, norm(t))]
    return members, "concurrent", (a, b)


_DISTANCE = {POINTS: _point_distance, LINES: _line_distance}
_COINCIDE_TEXT = {POINTS: _joints_coincide, LINES: _axes_coincide}
_THROUGH_PAIR = {POINTS: _collinear_joints, LINES: _concurrent_axes}


def _aligned(kind, Us, reps, slack):
    """Three or more distinct components on one line (joints) or through one point (axes):
    ``(what, members, where)`` with ``what`` collinear / parallel / concurrent."""
    found = []
    for a, b in itertools.combinations(reps, 2):
        members, what, where = _THROUGH_PAIR[kind.element](Us, reps, slack, a, b)
        if len(members) >= 3 and not any(set(members) <= set(s) for _, s, _ in found):
            found = [x for x in found if not set(x[1]) < set(members)]
            found.append((what, members, where))
    return found


_ALIGNED_TEXT = {
    "collinear": "{} are collinear (degeneracy 0; Proposition 3 assumes no three joints collinear)",
    "parallel": "{} are parallel (they meet at infinity; degeneracy 0, a singular mechanism, Sec. 5.3)",
}


def _aligned_text(what, listed, E, where):
    if what in _ALIGNED_TEXT:
        return _ALIGNED_TEXT[what].format(listed)
    with np.errstate(all="ignore"):
        x, y = point_from_twist(meet(E[where[0]], E[where[1]]))
    at = f" at ({x:.6g}, {y:.6g})" if np.isfinite(x) and np.isfinite(y) else ""
    return f"{listed} are concurrent{at} (degeneracy 0; a singular mechanism, Sec. 5.3)"


def _far_text(kind, name, distance):
    at = f"lies {distance:.3g} ℓ" if np.isfinite(distance) else "lies infinitely far"
    return (f"{name} {at} from the {kind.form} centre (whitened): beyond the reach limit Λ = "
            f"{REACH_LIMIT:.0e} ℓ of a mechanism one can build, in effect a {kind.element.name} at infinity")


def degeneracies(kind, names, Us, E, far_distance):
    """Coincident, collinear (joints) / concurrent or parallel (axes) and far components.

    Parameters
    ----------
    kind : duality.ElementKind
    names : list of str, length n
    Us : ndarray, shape (n, 3)
        Whitened unit screws (points: third component 1; lines: |n| = 1).
    E : ndarray, shape (n, 3)
        The elements as written (for the coordinates the texts quote).
    far_distance : ndarray, shape (n,)
        :func:`far_distances`: beyond the reach limit :data:`tolerances.REACH_LIMIT` a component is
        named (kind ``far``, with its ``distance``; the file is then not realized) and not compared
        with the others.

    Returns
    -------
    list of Degeneracy
        ``kind``, ``components``, ``text`` (one line); ``far`` entries also ``distance``, in ℓ,
        None when infinite.
    """
    finite = np.all(np.isfinite(Us), axis=-1) & (far_distance <= REACH_LIMIT)
    size = np.where(finite, norm(np.where(finite[:, None], Us, 0.0)), np.inf)

    def slack(*ks):  # rounding of the whitened coordinates of components far from the centre
        return INCIDENCE_TOL + 16 * U * sum(size[k] for k in ks)

    out = []
    groups = _coincident(kind, Us, finite, slack)
    for members in groups:
        if len(members) > 1:
            out.append(Degeneracy("coincident", [names[k] for k in members],
                                  _coincident_text(kind, names, E, members)))
    reps = [m[0] for m in groups if finite[m[0]]]
    mates = {m[0]: m for m in groups}
    for what, members, where in _aligned(kind, Us, reps, slack):
        everyone = sorted(k for m in members for k in mates[m])
        out.append(Degeneracy(what, [names[k] for k in everyone],
                              _aligned_text(what, join_names(names, everyone), E, where)))
    for i in range(len(far_distance)):
        if far_distance[i] > REACH_LIMIT:
            d = float(far_distance[i])
            out.append(Degeneracy("far", [names[i]], _far_text(kind, names[i], d),
                                  d if np.isfinite(d) else None))
    return out


def attachment_checks(written, attachments, n, names=None):
    """Each spring's attachment points against its axis (parallel files).

    A spring mounted between two points acts along the line through them, so the file realizes
    what it claims only if both points lie on the axis written (``point``, ``direction``) within
    the incidence tolerance (:data:`tolerances.INCIDENCE_TOL` ℓ in the whitened frame, plus the
    rounding of the written coordinates) and are distinct.  The whitened distance of a point from a
    unit line ``w`` is ``wᵀt / |n_w|`` with ``n_w`` the first two components of ``A⁻ᵀ w``.

    Parameters
    ----------
    written : array_like, shape (n, 4)
        Spring rows ``(px, py, dx, dy)``.
    attachments : list or None
        Per spring None or its two attachment points ``[[x, y], [x, y]]``.
    n : frames.Normalization
        The target's normalization (its ``twist_map`` and ``wrench_map``).
    names : list of str, optional

    Returns
    -------
    list of AttachmentCheck
        ``spring``, ``attachments``, ``distances`` (ℓ), ``separation`` (ℓ), ``tolerance`` (ℓ),
        ``holds``, for the springs that have attachments.

    Examples
    --------
    >>> from compliance_synth.behaviour.frames import normalization
    >>> n = normalization(np.eye(3), "stiffness")
    >>> rows = [[0, 0, 1, 0], [0, 0, 0, 1]]  # along x and along y, through the origin
    >>> checks = attachment_checks(rows, [[[-1, 0], [1, 0]], [[0.1, -1], [0.1, 1]]], n)
    >>> [(c.spring, c.holds) for c in checks]
    [('S1', True), ('S2', False)]
    """
    names = list(names or KINDS["parallel"].names_of(len(written)))
    if attachments is None:
        return []
    W = np.asarray(written, float)
    out = []
    for i, att in enumerate(attachments):
        if att is not None:
            out.append(_attachment_check(names[i], W[i], np.asarray(att, float), n))
    return out


def _attachment_check(name, row, a, n):
    A = n.twist_map
    p, d = row[:2], row[2:]
    w = wrench_from_line(p, d)  # unit wrench of the axis (Eq. 4)
    with np.errstate(all="ignore"):
        n_w = float(norm(matvec(n.wrench_map, w)[:2]))
        rel = a - p
        s = np.abs(rel[:, 0] * w[1] - rel[:, 1] * w[0])  # distance in length units (Eq. 6)
        dist = s / n_w
        slack = 8 * U * (norm(a) + norm(p)) / n_w
        gap = a[1] - a[0]
        sep = float(norm(matvec(A[:2, :2], np.array([gap[1], -gap[0]]))))
        sep_slack = 8 * U * float(np.sqrt(np.sum(A[:2, :2] ** 2)) * np.abs(a).sum())  # ‖·‖_F ≥ ‖·‖₂
    on_axis = bool(np.all(dist <= INCIDENCE_TOL + slack))
    apart = bool(sep > INCIDENCE_TOL + sep_slack)
    return AttachmentCheck(name, [[float(c) for c in x] for x in a], [float(x) for x in dist], sep,
                           INCIDENCE_TOL, on_axis and apart)
