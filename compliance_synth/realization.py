"""Realization conditions and component values, once for both mechanisms (Secs. 3, 4).

Everything here works on homogeneous elements ``E`` of shape ``(..., 5, 3)`` (joint twists
of a serial mechanism or spring wrenches of a parallel one) and the matrix ``M`` they
decompose (``C`` or ``K``): ``M = Σ v_i e_i e_iᵀ`` (Eqs. 8, 10, 14, 49).  The co-element
``f_ij = e_i × e_j`` is the line through two joints (Eq. 13) or the point where two axes
meet (Eq. 22).  For a permutation ``(i, j, p, q, r)``

    v_r = (f_ijᵀ M f_pq) / ((f_ijᵀ e_r)(f_pqᵀ e_r))               (Eq. 25 / Eq. 26)

is the value of element ``r`` *at the scale of* ``e_r``; the equality of two such ratios for
different pairings is the realization equality (Eq. 20 / Eq. 23), and their signs the
inequalities (Eq. 21 / Eq. 24).  Differences to the paper: the ratios are written scale-free
(any scaling of ``f_ij`` cancels), so no unit normalization is needed.
"""
from __future__ import annotations

import functools
import itertools

import numpy as np

from .linalg3 import cholesky3, lstsq_columns, solve_lower3

__all__ = [
    "PAIRINGS",
    "TRIPLES",
    "triples",
    "co_elements",
    "pairing_terms",
    "values_by_solve",
    "whitened_deviation",
    "whitened_residual",
    "values_and_residual",
    "triple_dets",
    "degeneracy",
    "leverages",
    "sym_vec",
    "sym_unvec",
    "design_matrix",
]

@functools.lru_cache(maxsize=None)
def triples(n: int = 5):
    """Index triples ``(i, j, k)`` of ``n`` components, ``(C(n, 3), 3)`` in lexicographic order."""
    t = np.array(list(itertools.combinations(range(n), 3))).reshape(-1, 3)
    t.setflags(write=False)
    return t


TRIPLES = triples(5)


def _pairings():
    """For each r, the three ways to split the other four indices into two pairs."""
    rows = []
    for r in range(5):
        i, j, p, q = [k for k in range(5) if k != r]
        rows.append([(i, j, p, q), (i, p, j, q), (i, q, j, p)])
    return np.array(rows)  # (5, 3, 4)


PAIRINGS = _pairings()


def co_elements(E):
    """All joins ``f_ij = e_i × e_j``, shape ``(..., 5, 5, 3)``."""
    return np.cross(E[..., :, None, :], E[..., None, :, :])


def pairing_terms(M, E):
    """The parts of every Eq. 25/26 ratio: ``v_r = num / (d_a d_b)`` with ``num = f_aᵀ M f_b``,
    ``d_a = f_aᵀ e_r``, ``d_b = f_bᵀ e_r`` for ``f_a = f_ij``, ``f_b = f_pq`` (the three pairings
    of the other four elements, :data:`PAIRINGS`).

    Returns ``values, f_a, f_b, d_a, d_b`` with shapes ``(..., 5, 3)`` (``f``: ``(..., 5, 3, 3)``).
    """
    M = np.asarray(M, float)
    E = np.asarray(E, float)
    F = co_elements(E)
    P = PAIRINGS
    f_a = F[..., P[..., 0], P[..., 1], :]  # (..., 5, 3, 3)
    f_b = F[..., P[..., 2], P[..., 3], :]
    e_r = E[..., np.arange(5)[:, None], :]  # (..., 5, 1, 3)
    num = np.einsum("...i,...ij,...j->...", f_a, M[..., None, None, :, :], f_b)
    d_a = np.einsum("...i,...i->...", f_a, e_r)
    d_b = np.einsum("...i,...i->...", f_b, e_r)
    with np.errstate(divide="ignore", invalid="ignore"):
        values = num / (d_a * d_b)
    return values, f_a, f_b, d_a, d_b


def _whiten(M, E):
    """``u_i = L⁻¹ e_i`` with ``M = L Lᵀ`` (closed-form 3×3 Cholesky and forward substitution)."""
    return solve_lower3(cholesky3(M)[..., None, :, :], E)


def values_by_solve(M, E):
    """Least-squares values: minimise ``‖L⁻¹(Σ v_i e_i e_iᵀ − M)L⁻ᵀ‖_F`` (``M = L Lᵀ``).

    Meant for ``M`` in the whitened frame (well conditioned).  Exact whenever the elements
    realize ``M``, and defined even where some Eq. 25/26 pairings are 0/0 (a degenerate
    configuration whose 6×5 system still has full column rank, like the paper's Sec. 6.2).
    """
    return _values_from_whitened(_whiten(np.asarray(M, float), np.asarray(E, float)))


_IU = np.triu_indices(3)
_WEIGHT = np.where(_IU[0] == _IU[1], 1.0, np.sqrt(2.0))


def sym_vec(X):
    """Isometric vectorization of symmetric 3×3 matrices ``(..., 3, 3)`` -> ``(..., 6)``
    (off-diagonal entries times √2, so the Frobenius norm is the Euclidean norm)."""
    return X[..., _IU[0], _IU[1]] * _WEIGHT


def sym_unvec(y):
    """Inverse of :func:`sym_vec`."""
    X = np.zeros(y.shape[:-1] + (3, 3))
    X[..., _IU[0], _IU[1]] = y / _WEIGHT
    X[..., _IU[1], _IU[0]] = y / _WEIGHT
    return X


def design_matrix(U):
    """Eq. 8 / Eq. 10 as a linear system in the values: the ``(..., 6, 5)`` matrix whose columns
    are ``sym_vec(u_i u_iᵀ)`` for the elements ``U`` ``(..., 5, 3)``."""
    return np.swapaxes(U[..., :, _IU[0]] * U[..., :, _IU[1]] * _WEIGHT, -1, -2)


def _values_from_whitened(U):
    Phi = design_matrix(U)  # (..., 6, 5)
    rhs = np.broadcast_to(sym_vec(np.eye(3)), Phi.shape[:-1])
    return lstsq_columns(Phi, rhs)  # a singular candidate gives non-finite values, never an exception


def whitened_residual(M, E, v):
    """``‖L⁻¹(Σ v_i e_i e_iᵀ − M)L⁻ᵀ‖_F`` in double: the Frobenius norm, an upper bound of the
    2-norm that ε is (at most √3 times it), so a candidate passing it passes ε; cheaper than an
    eigenvalue problem and free of LAPACK.  Use the exact ε of ``accuracy`` for verdicts."""
    return _residual_from_whitened(_whiten(np.asarray(M, float), np.asarray(E, float)), v)


def whitened_deviation(U, v):
    """``Σ v_i u_i u_iᵀ − I``: the achieved matrix minus the target in the frame where the target
    is the identity (``U`` ``(..., 5, 3)`` are ``L⁻¹ e_i``, ``v`` ``(..., 5)`` the values on them).

    ε in double is a norm of it: its 2-norm is the ε of docs/definitions.md (the verifier's diagnosis), its
    Frobenius norm the engine's cheaper bound (:func:`whitened_residual`).

    >>> whitened_deviation(np.eye(3)[[0, 1, 2, 0, 1]], np.array([1.0, 1.0, 2.0, 0.0, 0.0])).diagonal().tolist()
    [0.0, 0.0, 1.0]
    """
    return np.einsum("...k,...ki,...kj->...ij", v, U, U) - np.eye(3)


def _residual_from_whitened(U, v):
    S = whitened_deviation(U, v)
    with np.errstate(invalid="ignore", over="ignore"):
        frobenius = np.sqrt(np.einsum("...ij,...ij->...", S, S))
    return np.where(np.isfinite(frobenius), frobenius, np.inf)  # a singular candidate: discarded


def values_and_residual(M, E):
    """:func:`values_by_solve` and the :func:`whitened_residual` of those values, whitening once."""
    U = _whiten(np.asarray(M, float), np.asarray(E, float))
    v = _values_from_whitened(U)
    return v, _residual_from_whitened(U, v)


def triple_dets(E_unit):
    """``|det[e_i e_j e_k]|`` for every triple of the ``n`` elements ``(..., n, 3)``: ``(..., C(n, 3))``
    (ten for five components), in the order of :func:`triples`.

    Expanded along the first vector of each triple with the 2×2 minors of the other two,
    on component arrays (cheaper than gathering ten 3×3 matrices per candidate).
    """
    x, y, z = E_unit[..., 0], E_unit[..., 1], E_unit[..., 2]
    t = triples(E_unit.shape[-2])
    i, j, k = t[:, 0], t[:, 1], t[:, 2]
    xj, yj, zj, xk, yk, zk = x[..., j], y[..., j], z[..., j], x[..., k], y[..., k], z[..., k]
    det = x[..., i] * (yj * zk - zj * yk) - y[..., i] * (xj * zk - zj * xk) + z[..., i] * (xj * yk - yj * xk)
    return np.abs(det)


def degeneracy(E_unit):
    """Smallest ``|det[e_i e_j e_k]|`` over the ten triples of unit elements (docs/definitions.md, "Degeneracy").

    Pass unit elements of the whitened frame: twice the smallest triangle area in ℓ² for
    joints, or the smallest triple product of unit wrenches in ℓ for springs.  Zero for
    three collinear joints, two coincident joints, three concurrent or parallel axes; a triple
    whose determinant is not finite (a component numerically at infinity) does not count.

    Returns ``(value, triple_index)`` with shapes ``(...)``.
    """
    with np.errstate(invalid="ignore", over="ignore"):
        dets = triple_dets(np.asarray(E_unit, float))
    dets = np.where(np.isfinite(dets), dets, np.inf)
    k = np.argmin(dets, axis=-1)
    return np.take_along_axis(dets, k[..., None], axis=-1)[..., 0], k


def leverages(M, E, v):
    """``v_i e_iᵀ M⁻¹ e_i``: each component's share of the behaviour (they sum to 3 when realized)."""
    U = _whiten(np.asarray(M, float), np.asarray(E, float))
    return v * np.einsum("...i,...i->...", U, U)
