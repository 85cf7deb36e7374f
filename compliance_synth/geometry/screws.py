"""Planar screw primitives on homogeneous 3-vectors (paper Sec. 2, Eqs. 1-7).

Conventions (Huang & Schimmels 2019, doi:10.1016/j.mechmachtheory.2019.01.012):

* a point ``(x, y)`` is the unit twist ``t = [y, -x, 1]`` (Eq. 1 with u = r x k);
* a line through ``p`` with unit direction ``n`` is the unit wrench
  ``w = [nx, ny, px*ny - py*nx]`` (Eq. 4);
* ``w . t`` is the signed distance from the point of ``t`` to the line of ``w`` when both
  are unit screws (Eq. 6); zero means incidence (Eq. 7);
* ``t_i x t_j`` is the line through two points (Eq. 13) and ``w_i x w_j`` the point where
  two lines meet (Eq. 22).  A twist whose third component is zero is a point at infinity,
  a wrench whose first two components are zero is the line at infinity.

Every function broadcasts over leading dimensions: points ``(..., 2)``, screws ``(..., 3)``.
"""
from __future__ import annotations

import numpy as np

from compliance_synth.numerics.linalg3 import norm

__all__ = [
    "twist_from_point",
    "point_from_twist",
    "wrench_from_line",
    "line_from_wrench",
    "twist_at_infinity",
    "join",
    "meet",
    "unit_twist",
    "unit_wrench",
    "incidence",
]


def twist_from_point(point):
    """Unit twist ``[y, -x, 1]`` of a revolute joint at ``point`` (Eq. 1).

    Parameters
    ----------
    point : array_like, shape (..., 2)
        Positions ``(x, y)``.

    Returns
    -------
    ndarray, shape (..., 3)
        The unit twists (third component 1).

    Examples
    --------
    >>> twist_from_point([-2.0, -2.0]).tolist()
    [-2.0, 2.0, 1.0]
    """
    p = np.asarray(point, dtype=float)
    return np.stack([p[..., 1], -p[..., 0], np.ones_like(p[..., 0])], axis=-1)


def point_from_twist(twist):
    """Centre ``(x, y)`` of a twist of any non-zero scale (Eq. 2).

    Parameters
    ----------
    twist : array_like, shape (..., 3)
        Homogeneous twists; the scale cancels.

    Returns
    -------
    ndarray, shape (..., 2)
        ``(-t₁ / t₃, t₀ / t₃)``: inf or NaN for a point at infinity (``t₃ = 0``), without a
        floating-point warning.

    Examples
    --------
    >>> point_from_twist([-4.0, -2.0, 2.0]).tolist()
    [1.0, -2.0]
    """
    t = np.asarray(twist, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.stack([-t[..., 1] / t[..., 2], t[..., 0] / t[..., 2]], axis=-1)


def twist_at_infinity(direction):
    """The point at infinity in ``direction`` (a twist with third component 0).

    Parameters
    ----------
    direction : array_like, shape (..., 2)
        Directions ``(dx, dy)``, of any length.

    Returns
    -------
    ndarray, shape (..., 3)
        ``[dy, -dx, 0]``: the twist of :func:`twist_from_point` without its finite part.

    Examples
    --------
    >>> twist_at_infinity([1.0, 0.0]).tolist()
    [0.0, -1.0, 0.0]
    """
    d = np.asarray(direction, dtype=float)
    return np.stack([d[..., 1], -d[..., 0], np.zeros_like(d[..., 0])], axis=-1)


def wrench_from_line(point, direction):
    """Unit wrench of the line through ``point`` along ``direction`` (Eq. 4).

    Parameters
    ----------
    point : array_like, shape (..., 2)
        A point ``p`` on each line.
    direction : array_like, shape (..., 2)
        Non-zero directions (normalized here, without overflow or underflow for any finite
        size); broadcast against ``point``.

    Returns
    -------
    ndarray, shape (..., 3)
        ``[nx, ny, px*ny - py*nx]`` with ``n`` the unit direction.

    Examples
    --------
    >>> wrench_from_line([0.0, -0.5], [2.0, 0.0]).tolist()
    [1.0, 0.0, 0.5]
    """
    p = np.asarray(point, dtype=float)
    direction = np.asarray(direction, dtype=float)  # (not ``d``: that is the paper's moment, Eq. 4)
    # scaled by the larger component first, so that directions like (1e-300, 0) or (1e308, 1e308)
    # neither underflow nor overflow when squared
    with np.errstate(invalid="ignore", divide="ignore"):
        big = np.max(np.abs(direction), axis=-1, keepdims=True)
        direction = direction / big
        n = direction / np.hypot(direction[..., :1], direction[..., 1:2])
    moment = p[..., 0] * n[..., 1] - p[..., 1] * n[..., 0]
    return np.concatenate([n, moment[..., None]], axis=-1)


def line_from_wrench(wrench):
    """Foot point (closest to the origin, Eq. 5) and unit direction of a wrench's axis.

    Parameters
    ----------
    wrench : array_like, shape (..., 3)
        Homogeneous wrenches; the scale cancels, the sign sets the direction.

    Returns
    -------
    point : ndarray, shape (..., 2)
        The foot of the perpendicular from the origin on the axis.
    direction : ndarray, shape (..., 2)
        The unit direction ``n``.  Both are inf/NaN for the line at infinity (``n = 0``).

    Examples
    --------
    >>> p, n = line_from_wrench([2.0, 0.0, 2.0])
    >>> p.tolist(), n.tolist()
    ([0.0, -1.0], [1.0, 0.0])
    """
    w = np.asarray(wrench, dtype=float)
    length = norm(w[..., :2], keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        n = w[..., :2] / length
        d = w[..., 2] / length[..., 0]
    # Eq. 5: r = -d S n with S = [[0, -1], [1, 0]], i.e. r = d * (n_y, -n_x).
    point = np.stack([d * n[..., 1], -d * n[..., 0]], axis=-1)
    return point, n


def join(a, b):
    """The line through two points, or the point where two lines meet (Eqs. 13, 22).

    The cross product ``a × b`` of homogeneous 3-vectors: of two twists, the wrench of the line
    through their points; of two wrenches, the twist of the point where their lines meet (a point
    at infinity for parallel lines).  :data:`meet` is the same function.

    Parameters
    ----------
    a, b : array_like, shape (..., 3)
        Two twists or two wrenches, broadcast against each other.

    Returns
    -------
    ndarray, shape (..., 3)
        Homogeneous: its scale is arbitrary; it is zero when ``a`` and ``b`` coincide (up to scale).

    Examples
    --------
    The line through (-2, -2) and (2, -2) is y = -2:

    >>> unit_wrench(join(twist_from_point([-2.0, -2.0]), twist_from_point([2.0, -2.0]))).tolist()
    [1.0, 0.0, 2.0]
    >>> point_from_twist(meet(wrench_from_line([0.0, 0.0], [1.0, 0.0]),
    ...                       wrench_from_line([1.0, 0.0], [0.0, 1.0]))).tolist()
    [1.0, 0.0]
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    # the cross product, written out: the same products and differences as np.cross (so the
    # same floats) without its axis bookkeeping, which costs ten times the arithmetic on 3-vectors
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


meet = join  # the same operation read on the dual elements (Eq. 22)


def unit_twist(twist):
    """Scale a twist to third component 1 (a unit twist, Eq. 30).

    Parameters
    ----------
    twist : array_like, shape (..., 3)

    Returns
    -------
    ndarray, shape (..., 3)
        ``t / t₃``: inf or NaN for a point at infinity, without a floating-point warning.

    Examples
    --------
    >>> unit_twist([2.0, -4.0, 2.0]).tolist()
    [1.0, -2.0, 1.0]
    """
    t = np.asarray(twist, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return t / t[..., 2:3]


def unit_wrench(wrench):
    """Scale a wrench to ``|n| = 1`` (a unit wrench, Eq. 38).

    Parameters
    ----------
    wrench : array_like, shape (..., 3)

    Returns
    -------
    ndarray, shape (..., 3)
        ``w / |w[:2]|``: inf or NaN for the line at infinity, without a floating-point warning.

    Examples
    --------
    >>> unit_wrench([3.0, 4.0, 10.0]).tolist()
    [0.6, 0.8, 2.0]
    """
    w = np.asarray(wrench, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return w / norm(w[..., :2], keepdims=True)


def incidence(twist, wrench):
    """Reciprocal product ``w · t`` (Eq. 6): the signed distance for unit screws.

    Zero means the point of ``t`` lies on the line of ``w`` (Eq. 7), at any scale.

    Parameters
    ----------
    twist : array_like, shape (..., 3)
    wrench : array_like, shape (..., 3)
        Broadcast against ``twist``.

    Returns
    -------
    ndarray, shape (...)
        For unit screws, the distance of the point from the line, positive to the left of the
        line's direction.

    Examples
    --------
    The point (1, 2) is 2 to the left of the x axis directed along +x:

    >>> float(incidence(twist_from_point([1.0, 2.0]), wrench_from_line([0.0, 0.0], [1.0, 0.0])))
    2.0
    """
    return np.einsum("...i,...i->...", np.asarray(twist, float), np.asarray(wrench, float))
