"""Propositions 3/4 (ii) (the geometric condition, Figs. 6 and 8) and the Section 4.4 region of
the centre, in the plane of the mechanism."""
from __future__ import annotations

import itertools

import numpy as np

from compliance_synth.behaviour.duality import KINDS, PARALLEL, SERIAL
from compliance_synth.geometry.regions import condition_ii
from compliance_synth.geometry.regions import side as _side
from compliance_synth.geometry.screws import join, meet, point_from_twist
from compliance_synth.numerics.linalg3 import matvec, norm
from compliance_synth.tolerances import HOMOGENEOUS_ZERO, PARALLEL_MEET

__all__ = ["centre_region", "geometric_condition"]


def _in_triangle(p, a, b, c):
    """Whether plane point ``p`` lies in the closed triangle ``abc`` (either orientation)."""
    def cross(o, u, w):
        return (u[0] - o[0]) * (w[1] - o[1]) - (u[1] - o[1]) * (w[0] - o[0])

    s = [cross(a, b, p), cross(b, c, p), cross(c, a, p)]
    return all(x >= 0 for x in s) or all(x <= 0 for x in s)


def centre_region(kind, elements, centre):
    """Section 4.4: where the centre must lie for positive values.

    Serial: the centre lies in the convex hull of the joints; parallel: in the union of the
    triangles formed by any three axes.

    Parameters
    ----------
    kind : duality.ElementKind
    elements : array_like, shape (n, 3)
        Unit twists (serial) or unit wrenches (parallel).
    centre : array_like, shape (2,)

    Returns
    -------
    holds : bool
    description : str
        The requirement in words.

    Examples
    --------
    >>> from compliance_synth.behaviour.duality import KINDS
    >>> from compliance_synth.geometry.screws import twist_from_point
    >>> joints = twist_from_point(np.array([[0., 0.], [2., 0.], [0., 2.], [2., 2.], [1., 3.]]))
    >>> centre_region(KINDS["serial"], joints, [1.0, 1.0])
    (True, 'inside the convex hull of the joints')
    >>> centre_region(KINDS["serial"], joints, [5.0, 1.0])[0]
    False
    """
    return _CENTRE_REGION[kind](np.asarray(elements, float), centre)


def _in_joint_hull(E, centre):
    """Serial: the centre in the convex hull of the joints ``E`` ``(n, 3)`` (in some triangle of three)."""
    pts = point_from_twist(E)
    inside = any(_in_triangle(centre, *pts[list(t)]) for t in itertools.combinations(range(len(E)), 3))
    return inside, "inside the convex hull of the joints"


def _in_axis_triangles(E, centre):
    """Parallel: the centre in a triangle formed by three of the axes ``E`` ``(n, 3)``."""
    tri_found = False
    for t in itertools.combinations(range(len(E)), 3):
        corners = []
        for a, b in ((t[0], t[1]), (t[1], t[2]), (t[0], t[2])):
            x = meet(E[a], E[b])
            if not abs(x[2]) >= PARALLEL_MEET * norm(x):  # parallel (or identical) axes
                break
            corners.append(point_from_twist(x))
        else:
            if _in_triangle(centre, *corners):
                tri_found = True
                break
    return tri_found, "inside the union of the triangles formed by three spring axes"


_CENTRE_REGION = {SERIAL: _in_joint_hull, PARALLEL: _in_axis_triangles}


def geometric_condition(mechanism, M, E, pair, names=None):
    """Condition (ii) of Proposition 3 (serial) or 4 (parallel) for the pair ``(i, j)``.

    Serial: the line l_ij through J_i, J_j and the twist T_ij = C·w_ij; with the other three
    joints J_p J_q J_r: (a) l_ij misses triangle J_pJ_qJ_r ⇒ T_ij must lie inside it (Fig. 6a);
    (b) l_ij crosses it, leaving J_odd alone on one side ⇒ T_ij must lie outside the triangle in
    the area bounded by lines J_odd J_a and J_odd J_b (Fig. 6b).  Parallel: the point T_ij = w_i ×
    w_j and the line w_ij = K·t_ij; the triangle of the other three axes has vertices T_qr, …:
    (a) T_ij inside it ⇒ w_ij must not cross it (Fig. 8a); (b) outside ⇒ w_ij must cross it
    separating exactly the vertices Proposition 4 names (Fig. 8b).

    Parameters
    ----------
    mechanism : {"serial", "parallel"}
    M : array_like, shape (3, 3)
        The target in the mechanism's own form (C for serial, K for parallel).
    E : array_like, shape (5, 3)
        The elements (twists of the joints, wrenches of the axes).
    pair : tuple of int
        ``(i, j)``, 0-based.
    names : list of str, optional
        The components' names (default J1…J5 / S1…S5).

    Returns
    -------
    holds : bool
        Equivalent to the three other values being ≥ 0 (for a positive-definite target), which
        the tests check against Eq. 25/26; decided by :func:`compliance_synth.geometry.regions.condition_ii`,
        the sign rule the diagram uses too.  Where the Proposition does not apply (J_i = J_j, or
        the other three joints collinear; parallel or identical axes) False, and the text says why.
    text : str
    """
    with np.errstate(all="ignore"):  # components far away: overflow is judged explicitly
        return _geometric_condition(mechanism, M, E, pair, names)


def _geometric_condition(mechanism, M, E, pair, names):
    names = list(names or KINDS[mechanism].names)
    i, j = pair
    others = [k for k in range(5) if k not in pair]
    E = np.asarray(E, float)
    ij = f"{names[i][1:]}{names[j][1:]}"
    return _CONDITION[KINDS[mechanism]](M, E, i, j, others, names, ij)


def _serial_geometric(M, E, i, j, others, names, ij):
    """Proposition 3 (ii) for joints ``E`` (twists, ``(5, 3)``)."""
    t = E / E[:, 2:3]
    w = join(t[i], t[j])
    if not norm(w[:2]) > 0:
        return False, f"{names[i]} and {names[j]} coincide: l{ij} is undefined (Proposition 3 does not apply)"
    w = w / norm(w[:2])
    T = matvec(M, w)
    if abs(T[2]) < HOMOGENEOUS_ZERO:
        return False, f"T{ij} = C·w{ij} is at infinity (l{ij} passes through the compliance centre)"
    return _serial_condition(names, others, ij, t, w, T / T[2])


def _parallel_geometric(M, E, i, j, others, names, ij):
    """Proposition 4 (ii) for axes ``E`` (wrenches, ``(5, 3)``): lines are elements, points co-elements."""
    w = E / norm(E[:, :2], keepdims=True)
    Tij = meet(w[i], w[j])
    if abs(Tij[2]) < HOMOGENEOUS_ZERO:
        return False, f"S{names[i][1:]} ∥ S{names[j][1:]}: T{ij} is at infinity"
    Tij = Tij / Tij[2]
    return _parallel_condition(names, others, ij, w, Tij, matvec(M, Tij))


_CONDITION = {SERIAL: _serial_geometric, PARALLEL: _parallel_geometric}


def _cannot(names, others, words):
    return f", so {', '.join(names[k] for k in others)} cannot all have positive {words}"


def _serial_condition(names, others, ij, t, w, T):
    """Proposition 3 (ii) from the unit points ``t`` (5, 3), the unit line ``w`` = l_ij and the
    unit point ``T`` = T_ij."""
    sides = [_side(w, t[k]) for k in others]
    tri = "△" + "".join(names[k] for k in others)
    holds = condition_ii(t[others], w, T)  # the sign rule the diagram uses too
    if holds is None:
        return False, f"{tri} is degenerate (collinear joints): Proposition 3 (ii) does not apply"
    if sides[0] == sides[1] == sides[2]:
        where = "inside" if holds else "outside"
        text = (f"l{ij} misses {tri}, so T{ij} = C·w{ij} must lie inside it (Proposition 3 (ii)a); "
                f"it lies {where}")
        if not holds:
            text += _cannot(names, others, "compliances")
        return holds, text
    odd = next(m for m in range(3) if sides[m] != sides[(m + 1) % 3] and sides[m] != sides[(m + 2) % 3])
    a, b = [m for m in range(3) if m != odd]
    J = names[others[odd]]
    text = (f"l{ij} crosses {tri}, so T{ij} = C·w{ij} must lie outside it, in the area bounded by "
            f"lines {J}{names[others[a]]} and {J}{names[others[b]]} (Proposition 3 (ii)b, Fig. 6b); "
            f"it {'does' if holds else 'does not'}")
    if not holds:
        text += _cannot(names, others, "compliances")
    return holds, text


def _parallel_condition(names, others, ij, w, Tij, wij):
    """Proposition 4 (ii) from the axes ``w`` (5, 3) scaled to |n| = 1, the unit point ``Tij`` =
    T_ij and the line ``wij`` = K·t_ij."""
    inside = True
    for k in others:
        q, r = [o for o in others if o != k]
        V = meet(w[q], w[r])
        if abs(V[2]) < HOMOGENEOUS_ZERO:
            return False, f"the triangle of axes {', '.join(names[o] for o in others)} is degenerate"
        V = V / V[2]
        same = _side(w[k], Tij) * _side(w[k], V)  # T_ij and the vertex opposite axis k on one side?
        inside &= same > 0
    # k_k ≥ 0  ⟺  w_ij · V_opp(k) has the sign of (w_k · t_ij)(w_k · V_opp(k)) (regions.condition_ii)
    ok = condition_ii(w[others], Tij, wij) is True
    tri = "the triangle of axes " + ", ".join(names[k] for k in others)
    if inside:
        text = (f"T{ij} lies inside {tri}, so w{ij} = K·t{ij} must not cross it (Proposition 4 (ii)a); "
                f"it {'does not' if ok else 'does'}")
    else:
        text = (f"T{ij} lies outside {tri}, so w{ij} = K·t{ij} must cross it without crossing the "
                f"shaded area of Fig. 8b (Proposition 4 (ii)b); it {'does so' if ok else 'does not'}")
    if not ok:
        text += _cannot(names, others, "stiffnesses")
    return ok, text
