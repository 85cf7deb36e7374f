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

import itertools

import numpy as np

__all__ = [
    "PAIRINGS",
    "TRIPLES",
    "co_elements",
    "pairing_values",
    "values_by_pairing",
    "values_by_solve",
    "whitened_residual",
    "values_and_residual",
    "degeneracy",
    "leverages",
    "equality_ratios",
]

TRIPLES = np.array(list(itertools.combinations(range(5), 3)))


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


def pairing_values(M, E):
    """Every Eq. 25/26 ratio and its conditioning.

    Returns
    -------
    values : (..., 5, 3)   v_r for r = 1..5 and the three pairings of the other four
    quality : (..., 5, 3)  |f̂_ijᵀ ê_r| |f̂_pqᵀ ê_r| with every vector scaled to norm 1:
                           near 0 where the ratio is nearly 0/0 (three elements nearly
                           dependent), so the best-conditioned pairing has the largest one.
    """
    M = np.asarray(M, float)
    E = np.asarray(E, float)
    F = co_elements(E)
    P = PAIRINGS
    r = np.arange(5)[:, None]
    f_a = F[..., P[..., 0], P[..., 1], :]  # (..., 5, 3, 3)
    f_b = F[..., P[..., 2], P[..., 3], :]
    e_r = E[..., r, :]  # (..., 5, 1, 3)
    num = np.einsum("...i,...ij,...j->...", f_a, M[..., None, None, :, :], f_b)
    da = np.einsum("...i,...i->...", f_a, e_r)
    db = np.einsum("...i,...i->...", f_b, e_r)
    with np.errstate(divide="ignore", invalid="ignore"):
        values = num / (da * db)
        norm = (np.linalg.norm(f_a, axis=-1) * np.linalg.norm(f_b, axis=-1)
                * np.linalg.norm(e_r, axis=-1) ** 2)
        quality = np.abs(da * db) / norm
    return values, np.nan_to_num(quality)


def values_by_pairing(M, E):
    """Eq. 25/26 with the best-conditioned pairing for each element, ``(..., 5)``."""
    values, quality = pairing_values(M, E)
    best = np.argmax(quality, axis=-1)
    return np.take_along_axis(values, best[..., None], axis=-1)[..., 0]


def _whiten(M, E):
    """``u_i = L⁻¹ e_i`` with ``M = L Lᵀ`` (closed-form 3×3 Cholesky and forward substitution)."""
    from .sampler import _cholesky3, _solve_lower3

    return _solve_lower3(_cholesky3(M)[..., None, :, :], E)


def values_by_solve(M, E):
    """Least-squares values: minimise ``‖L⁻¹(Σ v_i e_i e_iᵀ − M)L⁻ᵀ‖_F`` (``M = L Lᵀ``).

    Meant for ``M`` in the whitened frame (well conditioned).  Exact whenever the elements
    realize ``M``, and defined even where some Eq. 25/26 pairings are 0/0 (a degenerate
    configuration whose 6×5 system still has full column rank, like the paper's Sec. 6.2).
    """
    return _values_from_whitened(_whiten(np.asarray(M, float), np.asarray(E, float)))


_IU = np.triu_indices(3)
_WEIGHT = np.where(_IU[0] == _IU[1], 1.0, np.sqrt(2.0))


def _values_from_whitened(U):
    iu, weight = _IU, _WEIGHT
    Phi = (U[..., :, iu[0]] * U[..., :, iu[1]] * weight)  # (..., 5, 6)
    Phi = np.swapaxes(Phi, -1, -2)  # (..., 6, 5)
    rhs = np.broadcast_to(np.eye(3)[iu] * weight, Phi.shape[:-1])
    Q, R = np.linalg.qr(Phi)
    qtb = np.einsum("...ji,...j->...i", Q, rhs)
    with np.errstate(all="ignore"):
        return np.linalg.solve(R, qtb[..., None])[..., 0]


def whitened_residual(M, E, v):
    """``‖L⁻¹(Σ v_i e_i e_iᵀ − M)L⁻ᵀ‖₂`` in double (use the exact ε of ``accuracy`` for verdicts)."""
    return _residual_from_whitened(_whiten(np.asarray(M, float), np.asarray(E, float)), v)


def _residual_from_whitened(U, v):
    S = np.einsum("...k,...ki,...kj->...ij", v, U, U) - np.eye(3)
    return np.max(np.abs(np.linalg.eigvalsh(S)), axis=-1)


def values_and_residual(M, E):
    """:func:`values_by_solve` and the :func:`whitened_residual` of those values, whitening once."""
    U = _whiten(np.asarray(M, float), np.asarray(E, float))
    v = _values_from_whitened(U)
    return v, _residual_from_whitened(U, v)


def degeneracy(E_unit):
    """Smallest ``|det[e_i e_j e_k]|`` over the ten triples of unit elements (DESIGN.md).

    Pass unit elements of the whitened frame: twice the smallest triangle area in ℓ² for
    joints, or the smallest triple product of unit wrenches in ℓ for springs.  Zero for
    three collinear joints, two coincident joints, three concurrent or parallel axes.

    Returns ``(value, triple_index)`` with shapes ``(...)``.
    """
    T = np.asarray(E_unit, float)[..., TRIPLES, :]  # (..., 10, 3, 3)
    dets = np.abs(np.linalg.det(T))
    k = np.argmin(dets, axis=-1)
    return np.take_along_axis(dets, k[..., None], axis=-1)[..., 0], k


def leverages(M, E, v):
    """``v_i e_iᵀ M⁻¹ e_i``: each component's share of the behaviour (they sum to 3 when realized)."""
    U = _whiten(np.asarray(M, float), np.asarray(E, float))
    return v * np.einsum("...i,...i->...", U, U)


def equality_ratios(M, E, r=4):
    """The two sides of the equality condition (Eq. 20 / 23) for ``(i,j,p,q,r) = (1,2,3,4,5)``:

    ``f12ᵀ M f34 / ((f12ᵀ e5)(f34ᵀ e5))`` and ``f13ᵀ M f24 / ((f13ᵀ e5)(f24ᵀ e5))`` (Eq. 17),
    returned as the first two pairings of :func:`pairing_values` for element ``r``.
    """
    values, quality = pairing_values(M, E)
    return values[..., r, :], quality[..., r, :]
