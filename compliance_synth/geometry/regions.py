"""Condition (ii) of Propositions 3 and 4 as one sign rule, for the verifier and the diagram.

The dual reading (Sec. 4): for a pair of elements ``(i, j)`` (joint twists, serial; spring
wrenches, parallel) with co-element ``f`` (the line ``l_ij`` through the two joints; the point
``T_ij`` where the two axes meet), the construction puts ``x = M f`` there (the twist
``T_ij = C w_ij``; the line ``w_ij = K t_ij``).  Since the pair lies on ``f``,
``M f = Σ_m v_m (e_m · f) e_m`` over the other three elements; evaluated on the join ``g_m`` of
the other two (the line through two joints; the vertex where two axes meet),
``g_m · x = v_m (e_m · f)(e_m · g_m)``.  So the signs of the three values, up to the common sign
of ``x``, are those of ``(g_m · x)(e_m · g_m)(e_m · f)``, and condition (ii) -- the three values
``≥ 0`` -- holds iff these signs agree.  The scale and orientation of ``g_m`` cancel, and the
rule reads the same for points and lines: the triangle pictures of Figs. 6 and 8 (``T_ij``
inside or outside the triangle, ``w_ij`` missing it or crossing two named sides) are this rule.

Elementwise arithmetic only (``linalg3.dot``, ``screws.join``): the same answer on every CPU.
"""
from __future__ import annotations

import numpy as np

from compliance_synth.geometry.screws import join
from compliance_synth.numerics.linalg3 import dot

__all__ = ["side", "value_signs", "condition_ii"]


def side(w, t):
    """The side of point ``t`` relative to line ``w``: the sign of the reciprocal product ``w · t``
    (Eq. 6).

    Parameters
    ----------
    w : array_like, shape (3,)
        A line (homogeneous wrench).
    t : array_like, shape (3,)
        A point (homogeneous twist).

    Returns
    -------
    float
        ``1.0`` (left of the line's direction for unit screws), ``-1.0`` or ``0.0`` (on the line).

    Examples
    --------
    ``[0, 1, 0]`` is the y axis directed along +y (``x = 0``); the point (1, 2) is on its right:

    >>> side([0.0, 1.0, 0.0], [2.0, -1.0, 1.0])
    -1.0
    """
    return float(np.sign(dot(w, t)))


def value_signs(others, f, x):
    """The signs of the three other values ``v_m`` of a pair, up to one common sign.

    Parameters
    ----------
    others : array_like, shape (3, 3)
        The other three elements (unit twists of joints, or wrenches of spring axes).
    f : array_like, shape (3,)
        The pair's co-element (the line through its two joints, or the point where its axes meet).
    x : array_like, shape (3,)
        What the construction put there: ``M f`` up to a non-zero factor.

    Returns
    -------
    list of float, or None
        ``sign((g_m · x)(g_m · e_m)(e_m · f))`` for ``m = 0, 1, 2``, ``g_m`` the join of the two
        elements other than ``e_m``.  ``None`` when the three elements are collinear points or
        concurrent lines (some ``g_m · e_m`` is zero): there is no triangle.

    Examples
    --------
    The paper's Sec. 6.1: J3, J4, J5 and the line l12 with T12 = C w12 (:func:`condition_ii`):

    >>> J3, J4, J5 = [-0.5, -1.0, 1.0], [-52 / 17, -1.0, 1.0], [-2.0, -2.0, 1.0]
    >>> value_signs([J3, J4, J5], [1.0, 1.0, 0.0], [-52 / 33, -49 / 33, 1.0])  # agree: (ii) holds
    [-1.0, -1.0, -1.0]
    >>> value_signs([J3, J4, J5], [1.0, 1.0, 0.0], [-2.5, 1.0, 1.0])  # T12 = (-1, -2.5): it fails
    [-1.0, -1.0, 1.0]
    """
    out = []
    for m in range(3):
        a, b = [others[k] for k in range(3) if k != m]
        g = join(a, b)
        on_triangle = side(g, others[m])
        if on_triangle == 0.0:
            return None
        out.append(side(g, x) * on_triangle * side(others[m], f))
    return out


def condition_ii(others, f, x):
    """Condition (ii) of Proposition 3 (serial) or 4 (parallel) for one pair.

    Whether the three other values can all be ``≥ 0``: their signs (:func:`value_signs`) agree; a
    zero agrees with either sign.

    Parameters
    ----------
    others : array_like, shape (3, 3)
        The other three elements (joint twists, or spring wrenches).
    f : array_like, shape (3,)
        The pair's co-element.
    x : array_like, shape (3,)
        ``M f`` up to a non-zero factor.

    Returns
    -------
    bool or None
        ``None`` when the other three elements form no triangle.

    Examples
    --------
    >>> J3, J4, J5 = [-0.5, -1.0, 1.0], [-52 / 17, -1.0, 1.0], [-2.0, -2.0, 1.0]
    >>> l12 = [1.0, 1.0, 0.0]  # the paper's Sec. 6.1: the line y = x through J1 and J2
    >>> condition_ii([J3, J4, J5], l12, [-52 / 33, -49 / 33, 1.0])  # T12 inside △J3J4J5
    True
    >>> condition_ii([J3, J4, J5], l12, [-2.5, 1.0, 1.0])  # T12 = (-1, -2.5): outside it
    False
    """
    signs = value_signs(others, f, x)
    if signs is None:
        return None
    return all(s >= 0 for s in signs) or all(s <= 0 for s in signs)
