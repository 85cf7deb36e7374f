"""Realization error ε, input conditioning γ and the tolerance τ (DESIGN.md "Definitions").

``ε = ‖L⁻¹ (M̂ − M) L⁻ᵀ‖₂`` for the target ``M = L Lᵀ``: the largest relative deviation of the
achieved ``M̂`` in any direction; invariant under frame, units and any affine map.  For a
target given in the other form (a serial mechanism's compliance against a stiffness target,
or a parallel mechanism's stiffness against a compliance target) ``ε = max |e/(1+e)|`` over the
eigenvalues ``e`` of ``M P − I`` with ``P`` the achieved matrix in its own form.

The difference ``M̂ − M`` (or ``M P − I``) is formed exactly with :class:`fractions.Fraction`
from the floats, after an exact congruence by a float translation to the centre (any
congruence leaves ε unchanged); only then is the result rounded and whitened in double.
"""
from __future__ import annotations

from fractions import Fraction

import numpy as np

from .frames import normalization

__all__ = ["U", "gamma", "tolerance", "exact_error", "element_outer_exact"]

U = 2.0 ** -53  # unit roundoff of IEEE double


def _cholesky_normalized(M, form, n=None):
    """A Cholesky factor of ``M`` computed through its whitened frame (stable for any frame)."""
    n = normalization(M, form) if n is None else n
    X = n.twist_map if form == "compliance" else n.wrench_map
    X_inv = n.twist_map_inv if form == "compliance" else n.wrench_map_inv
    Mw = X @ M @ np.swapaxes(X, -1, -2)
    F = X_inv @ np.linalg.cholesky(0.5 * (Mw + np.swapaxes(Mw, -1, -2)))  # M = F Fᵀ
    # The Cholesky factor is the triangular one with F = L Q: Fᵀ = Qᵀ Lᵀ is a QR decomposition.
    _, R = np.linalg.qr(np.swapaxes(F, -1, -2))
    L = np.swapaxes(R, -1, -2)
    return L * np.sign(np.diagonal(L, axis1=-2, axis2=-1))[..., None, :]


def gamma(M, form, n=None):
    """Input conditioning ``γ(M) = ‖ |L⁻¹| |M| |L⁻ᵀ| ‖₂`` (DESIGN.md), shape ``(...)``.

    ``n``: the normalization of ``M`` when already computed.
    """
    M = np.asarray(M, float)
    L = _cholesky_normalized(M, form, n)
    Li = np.abs(np.linalg.inv(L))
    G = Li @ np.abs(M) @ np.swapaxes(Li, -1, -2)
    # G is symmetric and non-negative: its 2-norm is its largest eigenvalue
    return np.linalg.eigvalsh(0.5 * (G + np.swapaxes(G, -1, -2)))[..., -1]


def tolerance(M, form, n=None):
    """``τ = max(1e-9, 100 u γ(M))``: the finest realization judgeable for this spec."""
    return np.maximum(1e-9, 100.0 * U * gamma(M, form, n))


def element_outer_exact(kind_element, e):
    """``e eᵀ`` as Fractions for a unit element given by the floats written in a file.

    A point is ``e = (x, y)``: its twist ``[y, −x, 1]`` is exact.  A line is
    ``e = (px, py, dx, dy)``: its unit wrench is ``w/|d|`` with ``w = [dx, dy, px dy − py dx]``
    formed exactly, so ``ŵŵᵀ = w wᵀ / (dᵀ d)`` is exact in rationals.
    """
    q = [Fraction(float(x)) for x in e]
    if kind_element == "point":
        w = [q[1], -q[0], Fraction(1)]
        return [[a * b for b in w] for a in w]
    px, py, dx, dy = q
    w = [dx, dy, px * dy - py * dx]
    nn = dx * dx + dy * dy
    return [[a * b / nn for b in w] for a in w]


def _mat_mul(A, B):
    return [[sum(A[i][k] * B[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def _transpose(A):
    return [list(r) for r in zip(*A)]


def exact_error(target, target_form, achieved_exact, achieved_form):
    """ε of an exactly known achieved matrix (Fractions, 3×3 lists) against a float target.

    Parameters
    ----------
    target : (3, 3) floats, in ``target_form`` ("compliance" or "stiffness")
    achieved_exact : 3×3 nested lists of Fraction, in ``achieved_form``
    """
    M = np.asarray(target, float)
    n = normalization(M, target_form)
    # Exact congruence by the float translation to the centre (twists: T; wrenches: T⁻ᵀ).
    xc, yc = (Fraction(float(c)) for c in n.centre)
    T = [[1, 0, -yc], [0, 1, xc], [0, 0, 1]]
    Tinv_t = [[1, 0, 0], [0, 1, 0], [yc, -xc, 1]]  # (T⁻¹)ᵀ
    X_t = T if target_form == "compliance" else Tinv_t
    X_a = T if achieved_form == "compliance" else Tinv_t
    Mq = [[Fraction(float(x)) for x in row] for row in M]
    Mn = _mat_mul(_mat_mul(X_t, Mq), _transpose(X_t))
    Pn = _mat_mul(_mat_mul(X_a, achieved_exact), _transpose(X_a))
    Mn_f = np.array([[float(x) for x in row] for row in Mn])
    L = np.linalg.cholesky(Mn_f)
    if target_form == achieved_form:
        Delta = np.array([[float(Pn[i][j] - Mn[i][j]) for j in range(3)] for i in range(3)])
        Li = np.linalg.inv(L)
        W = Li @ Delta @ Li.T
        return float(np.max(np.abs(np.linalg.eigvalsh(0.5 * (W + W.T)))))
    prod = _mat_mul(Mn, Pn)
    E = np.array([[float(prod[i][j] - (1 if i == j else 0)) for j in range(3)] for i in range(3)])
    S = np.linalg.solve(L, E @ L)  # L⁻¹ (M P − I) L = Lᵀ P L − I, symmetric
    e = np.linalg.eigvalsh(0.5 * (S + S.T))
    with np.errstate(divide="ignore"):
        return float(np.max(np.abs(e / (1.0 + e))))
