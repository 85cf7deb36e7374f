"""The screws of spatial elements, ``Q``, rigid motions and unit changes (docs/definitions.md,
"Spatial behaviours (6×6): definitions").

Twists ``[v; ω]``, wrenches ``[f; m]`` (m about the origin); ``xᵀQx = 2 f·m`` (or ``2 v·ω``) is
zero for lines (revolute joints, line springs) and their limits at infinity (prismatic joints,
torsional springs), ``2h`` for a unit screw of pitch h.  Elementwise arithmetic only.
"""
from __future__ import annotations

import numpy as np

__all__ = ["Q6", "cross", "unit", "line_spring", "torsional_spring", "screw_spring", "revolute_joint",
           "prismatic_joint", "helical_joint", "q_form", "trace_q", "twist_motion", "wrench_motion",
           "unit_change"]

# Q = [[0, I₃], [I₃, 0]] (definitions: the reciprocal product of screws)
Q6 = np.block([[np.zeros((3, 3)), np.eye(3)], [np.eye(3), np.zeros((3, 3))]])


def cross(a, b):
    """``a × b`` of 3-vector stacks, elementwise."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def unit(a):
    """``a / |a|`` (the norm summed in a fixed order)."""
    a = np.asarray(a, float)
    return a / np.sqrt(a[..., 0] * a[..., 0] + a[..., 1] * a[..., 1] + a[..., 2] * a[..., 2])[..., None]


def line_spring(n, r):
    """The wrench ``[n; r × n]`` of a line spring along ``n`` (made unit) through ``r`` (definitions' table).

    >>> line_spring([0, 0, 2.0], [1.0, 0, 0]).tolist()
    [0.0, 0.0, 1.0, 0.0, -1.0, 0.0]
    """
    n = unit(n)
    return np.concatenate([n, cross(r, n)], axis=-1)


def torsional_spring(u):
    """The wrench ``[0; u]`` of a torsional spring about ``u`` (a line at infinity)."""
    u = unit(u)
    return np.concatenate([np.zeros(u.shape), u], axis=-1)


def screw_spring(n, r, h):
    """The wrench ``[n; r × n + h n]`` of a screw spring of pitch ``h`` (``wᵀQw = 2h``)."""
    n = unit(n)
    return np.concatenate([n, cross(r, n) + np.asarray(h, float)[..., None] * n], axis=-1)


def revolute_joint(u, r):
    """The twist ``[r × u; u]`` of a revolute joint, axis ``u`` (made unit) through ``r``."""
    u = unit(u)
    return np.concatenate([cross(r, u), u], axis=-1)


def prismatic_joint(u):
    """The twist ``[u; 0]`` of a prismatic joint along ``u``."""
    u = unit(u)
    return np.concatenate([u, np.zeros(u.shape)], axis=-1)


def helical_joint(u, r, h):
    """The twist ``[r × u + h u; u]`` of a helical joint of pitch ``h``."""
    u = unit(u)
    return np.concatenate([cross(r, u) + np.asarray(h, float)[..., None] * u, u], axis=-1)


def q_form(x):
    """``xᵀQx = 2 (x₀x₃ + x₁x₄ + x₂x₅)`` of screw stacks (0 for lines; O1)."""
    x = np.asarray(x, float)
    return 2.0 * (x[..., 0] * x[..., 3] + x[..., 1] * x[..., 4] + x[..., 2] * x[..., 5])


def trace_q(M):
    """``tr(QM) = 2 (M₀₃ + M₁₄ + M₂₅)`` of 6×6 stacks (O1, O4: zero iff line elements realize M ⪰ 0)."""
    M = np.asarray(M, float)
    return 2.0 * (M[..., 0, 3] + M[..., 1, 4] + M[..., 2, 5])


def _skew(p):
    p = np.asarray(p, float)
    z = np.zeros(p.shape[:-1])
    return np.stack([np.stack([z, -p[..., 2], p[..., 1]], -1), np.stack([p[..., 2], z, -p[..., 0]], -1),
                     np.stack([-p[..., 1], p[..., 0], z], -1)], -2)


def _rot_times(A, R):
    out = A[..., :, 0, None] * R[..., None, 0, :]
    for k in (1, 2):
        out = out + A[..., :, k, None] * R[..., None, k, :]
    return out


def twist_motion(R, p):
    """The 6×6 map of twists under the rigid motion ``x ↦ R x + p``: ``[[R, [p]ₓR], [0, R]]``
    (``ω' = Rω``, ``v' = Rv + p × Rω``); ``C' = X C Xᵀ`` (definitions: rigid motions)."""
    R = np.asarray(R, float)
    X = np.zeros(R.shape[:-2] + (6, 6))
    X[..., :3, :3] = R
    X[..., 3:, 3:] = R
    X[..., :3, 3:] = _rot_times(_skew(p), R)
    return X


def wrench_motion(R, p):
    """The 6×6 map of wrenches under ``x ↦ R x + p``: ``[[R, 0], [[p]ₓR, R]] = X⁻ᵀ``
    (``f' = Rf``, ``m' = Rm + p × Rf``); ``K' = Y K Yᵀ``."""
    R = np.asarray(R, float)
    Y = np.zeros(R.shape[:-2] + (6, 6))
    Y[..., :3, :3] = R
    Y[..., 3:, 3:] = R
    Y[..., 3:, :3] = _rot_times(_skew(p), R)
    return Y


def unit_change(length, form):
    """The diagonal ``d`` of a change of the length unit (numbers of lengths × ``length``): a
    twist's v and a wrench's m scale by it, so ``C' = α diag(d) C diag(d)`` with
    ``d = (s, s, s, 1, 1, 1)`` and ``K' = α diag(d) K diag(d)`` with ``d = (1, 1, 1, s, s, s)``
    (α the change of the value unit).  ``diag(d) Q diag(d) = s Q``: ρ is unchanged (O4)."""
    s = float(length)
    return np.array([s, s, s, 1.0, 1.0, 1.0]) if form == "compliance" else np.array([1.0, 1.0, 1.0, s, s, s])
