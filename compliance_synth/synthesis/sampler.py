"""Seeded samplers that draw admissible mechanisms in the whitened frame, in bulk.

Every choice the paper leaves "judicious" is made here, for many candidates at once, and
the best-spread admissible candidate is kept (:func:`score`).

*Free synthesis* draws directly inside the admissible set.  In the whitened frame, with
``M_w = L Lᵀ`` (Cholesky), ``M_w = Σ v_i e_i e_iᵀ`` with ``v_i > 0`` holds exactly when the
vectors ``u_i = sqrt(v_i) L⁻¹ e_i`` form a tight frame, ``Σ u_i u_iᵀ = I``, i.e. are the rows
of a 5×3 matrix with orthonormal columns.  So a candidate is: values ``v_a`` for the fixed
elements small enough that ``R = I − Σ v_a (L⁻¹e_a)(L⁻¹e_a)ᵀ`` stays positive definite (the
remainder construction of :mod:`remainder`), and a random ``(5−k)×3`` matrix ``Q`` with orthonormal
columns; the free elements are ``e_i = L chol(R) q_i`` with value 1.  Every draw satisfies
Propositions 1/2 (equality and all five inequalities), with or without fixed components,
wherever they are, so no draw is rejected for admissibility; only spread is judged.

*Construction completion* runs the paper's construction (:mod:`construction`) on the
choices the user gave and random draws for the rest, and keeps admissible candidates.
"""
from __future__ import annotations

import numpy as np

from compliance_synth.behaviour.duality import ElementKind
from compliance_synth.behaviour.realization import triple_dets, values_by_solve, whitened_residual
from compliance_synth.geometry.construction import construct
from compliance_synth.numerics.linalg3 import cholesky3, matmul, matvec, norm, quiet, solve_lower3
from compliance_synth.synthesis import remainder
from compliance_synth.tolerances import DEGENERACY_MIN  # named with its reason in tolerances; importable from here

__all__ = ["DEGENERACY_MIN", "free_candidates", "score", "orthonormal_columns"]


def orthonormal_columns(G):
    """Orthonormalize the three columns of ``G`` ``(..., m, 3)`` (m ≥ 3) by Cholesky QR, twice.

    ``Q = G L⁻ᵀ`` with ``GᵀG = L Lᵀ``; the second pass brings ``QᵀQ`` to ``I`` within a few
    units of roundoff (one pass leaves an error growing with cond(G)²).

    Parameters
    ----------
    G : ndarray, shape (..., m, 3)
        Matrices of full column rank (Gaussian draws, in the sampler).

    Returns
    -------
    ndarray, shape (..., m, 3)
        ``Q`` with ``QᵀQ = I`` spanning the same columns (non-finite for rank-deficient ``G``,
        without a floating-point warning).

    Examples
    --------
    >>> Q = orthonormal_columns(np.random.default_rng(0).standard_normal((5, 3)))
    >>> Q.shape, bool(np.allclose(Q.T @ Q, np.eye(3), rtol=0, atol=1e-14))
    ((5, 3), True)
    """
    return np.moveaxis(_orthonormal_components(np.moveaxis(G, -1, 0)), 0, -1)


def _orthonormal_components(g):
    """:func:`orthonormal_columns` on component-major data ``g`` ``(3, ..., m)``: the three
    columns are contiguous arrays, so the Gram entries are contiguous dot products (several
    times faster than a batched 5×3 Gram matrix per candidate)."""
    q0, q1, q2 = (np.ascontiguousarray(c) for c in g)
    with np.errstate(invalid="ignore", divide="ignore"):
        for _ in range(2):
            dot = lambda a, b: np.einsum("...m,...m->...", a, b)[..., None]  # noqa: E731
            l00 = np.sqrt(dot(q0, q0))
            l10 = dot(q1, q0) / l00
            l20 = dot(q2, q0) / l00
            l11 = np.sqrt(dot(q1, q1) - l10 * l10)
            l21 = (dot(q2, q1) - l20 * l10) / l11
            l22 = np.sqrt(dot(q2, q2) - l20 * l20 - l21 * l21)
            q0 = q0 / l00
            q1 = (q1 - l10 * q0) / l11
            q2 = (q2 - l20 * q0 - l21 * q1) / l22
    return np.stack([q0, q1, q2])


@quiet
def score(kind: ElementKind, E_unit, free_mask, waived_triples=None):
    """Spread of candidates (larger is better) and their degeneracy, in the whitened frame.

    ``degeneracy / R^p`` with ``R = max(1, largest distance of a free element from the
    centre)`` and ``p = 2`` for joints (a triangle area) or ``1`` for springs
    (:meth:`duality.Geometry.reach_p`): compact, well-spread mechanisms win over ones with a
    component far away.

    Parameters
    ----------
    kind : duality.ElementKind
        :data:`~duality.SERIAL` or :data:`~duality.PARALLEL`.
    E_unit : ndarray, shape (..., n, 3)
        Unit elements in the whitened frame.
    free_mask : array_like of bool, shape (n,)
        Which components are free (the spread counts only theirs).
    waived_triples : array_like of bool, shape (..., T), optional
        Triples (in :func:`realization.triple_dets` order) left out of the degeneracy.

    Returns
    -------
    score : ndarray, shape (...)
        -1 for an unusable (NaN) candidate.
    degeneracy : ndarray, shape (...)
        The smallest triple determinant (0 for NaN).

    Examples
    --------
    >>> from compliance_synth.behaviour.duality import SERIAL
    >>> rng = np.random.default_rng(1)
    >>> E, v = free_candidates(np.eye(3)[None], np.zeros((1, 0, 3)), rng.standard_normal((1, 6, 5, 3)),
    ...                        rng.uniform(size=(1, 6, 2)))
    >>> spread, degeneracy = score(SERIAL, SERIAL.unit(E), np.ones(5, dtype=bool))
    >>> spread.shape, bool(np.all(spread > 0) and np.all(degeneracy >= spread))
    ((1, 6), True)
    """
    dets = triple_dets(E_unit)
    if waived_triples is not None:
        dets = np.where(waived_triples, np.inf, dets)
    deg = np.min(dets, axis=-1)
    reach2 = np.max(np.where(free_mask, kind.element.reach_p(E_unit), 0.0), axis=-1)  # R^p
    s = deg / np.maximum(1.0, reach2)
    return np.where(s == s, s, -1.0), np.where(deg == deg, deg, 0.0)  # NaN: unusable candidate


def free_candidates(M_w, fixed_w, gaussians, uniforms):
    """Admissible candidates by the tight-frame parametrization (module docstring).

    With ``n − k ≥ 3`` free elements the remainder is positive definite and every draw is
    admissible; with two or one (:mod:`remainder`) some draws are not (non-finite or
    non-positive values), which the caller rejects.

    Parameters
    ----------
    M_w : ndarray, shape (S, 3, 3)
        The targets in their whitened frames.
    fixed_w : ndarray, shape (S, k, 3)
        The fixed elements in the whitened frames, ``0 ≤ k ≤ n − 1``.
    gaussians : ndarray, shape (S, N, n, 3)
        Standard normal draws (``n`` components, ``N`` candidates per spec).
    uniforms : ndarray, shape (S, N, max(2, k + 1))
        Uniform draws in [0, 1).

    Returns
    -------
    E : ndarray, shape (S, N, n, 3)
        The elements, fixed ones first (slots ``0..k-1``), free ones at the scale of value 1.
    v : ndarray, shape (S, N, n)
        Their values, ``M_w = Σ v_i e_i e_iᵀ`` (Eq. 8 / Eq. 10).

    Examples
    --------
    >>> rng = np.random.default_rng(1)
    >>> E, v = free_candidates(np.eye(3)[None], np.zeros((1, 0, 3)), rng.standard_normal((1, 6, 5, 3)),
    ...                        rng.uniform(size=(1, 6, 2)))
    >>> M = np.einsum("snk,snki,snkj->snij", v, E, E)
    >>> E.shape, v.shape, bool(np.allclose(M, np.eye(3), rtol=0, atol=1e-13))
    ((1, 6, 5, 3), (1, 6, 5), True)
    """
    S, N, n = gaussians.shape[:3]
    k = fixed_w.shape[1]
    m = n - k
    L = cholesky3(M_w)  # (S, 3, 3)
    if m < 3:
        u = solve_lower3(L[:, None], fixed_w)  # (S, k, 3)
        draw = remainder.rank_two if m == 2 else remainder.rank_one
        v_fixed, x = draw(u, gaussians, uniforms)  # (S, N, k), (S, N, m, 3)
        E = np.empty((S, N, n, 3))
        E[:, :, :k] = fixed_w[:, None]
        E[:, :, k:] = matvec(L[:, None, None], x)
        return E, np.concatenate([v_fixed, np.ones((S, N, m))], axis=2)
    v_fixed = np.zeros((S, N, k))
    LR = L[:, None]  # (S, 1, 3, 3): the same for every candidate without fixed elements
    if k:
        u = solve_lower3(L[:, None], fixed_w)  # (S, k, 3)
        v_fixed = remainder.pd_values(u, uniforms)
        R = np.broadcast_to(np.eye(3), (S, N, 3, 3)).copy()
        R -= np.einsum("snk,ski,skj->snij", v_fixed, u, u)
        LR = matmul(L[:, None], cholesky3(R))  # (S, N, 3, 3)
    # Component-major from here on: E is returned as a (S, N, n, 3) view of (3, S, N, n) storage,
    # so the per-component work downstream (unit, triple determinants) runs on contiguous arrays.
    q = _orthonormal_components(np.moveaxis(gaussians[..., :m, :], -1, 0))  # (3, S, N, m)
    LR = LR[..., None]  # (S, N or 1, 3, 3, 1)
    Es = np.empty((3, S, N, n))
    Es[..., :k] = np.moveaxis(fixed_w, -1, 0)[:, :, None, :]
    for i in range(3):
        Es[i, ..., k:] = LR[..., i, 0, :] * q[0] + LR[..., i, 1, :] * q[1] + LR[..., i, 2, :] * q[2]
    v = np.concatenate([v_fixed, np.ones((S, N, m))], axis=2)
    return np.moveaxis(Es, 0, -1), v


def completion_candidates(kind: ElementKind, M_w, given, fixed, rng, count):
    """Candidates of the paper's construction with the missing choices drawn at random.

    Parameters
    ----------
    kind : duality.ElementKind
    M_w : ndarray, shape (3, 3)
        The target in the whitened frame.
    given : dict of str to ndarray, shape (3,)
        Slot of :func:`construction.construct` -> whitened vector, for the choices the user made:
        ``f12``, ``f34``, ``e5``, ``f23`` and one of ``h`` (the element defining ``f14 = p × h``)
        or ``f14``.
    fixed : dict of str to ndarray, shape (3,)
        ``e1`` (J1/S1) and/or ``e5`` (J5/S5) -> the whitened fixed element.
    rng : numpy.random.Generator
        Draws the missing choices.
    count : int
        The number of candidates (1 when nothing is missing).

    Returns
    -------
    E : ndarray, shape (count, 5, 3)
        The elements scaled to norm 1 (a stand-in for a singular candidate, whose ``v`` is NaN).
    v : ndarray, shape (count, 5)
        Least-squares values (:func:`realization.values_by_solve`).
    items : dict of str to ndarray
        The construction items (:func:`construction.construct`), ``(count, 3)`` each.
    residual : ndarray, shape (count,)
        The whitened residual of the values (near 0 unless the construction is degenerate; inf
        for a singular candidate).
    """
    size = (count,)
    pick = lambda role, draw: np.broadcast_to(given[role], (*size, 3)) if role in given else draw()  # noqa: E731
    if "e1" in fixed:
        # Sec. 5.3: l12 passes through the fixed J1 (dually T12 lies on the fixed S1).
        f12 = pick("f12", lambda: np.cross(fixed["e1"], kind.random_elements(rng, size)))
    else:
        f12 = pick("f12", lambda: kind.random_co_elements(rng, size))
    f34 = pick("f34", lambda: kind.random_co_elements(rng, size))
    e5 = pick("e5", lambda: kind.random_elements(rng, size))
    f23 = pick("f23", lambda: kind.random_co_elements(rng, size))
    if "f14" in given:
        f14, h = np.broadcast_to(given["f14"], (*size, 3)), None
    else:
        f14, h = None, fixed["e1"] if "e1" in fixed else None
        h = np.broadcast_to(h, (*size, 3)) if h is not None else pick("h", lambda: kind.random_elements(rng, size))
    # Some draws (or the user's choices) make the construction singular: their NaN / inf
    # elements are expected here and set aside by `finite` below.
    with np.errstate(all="ignore"):
        E, items = (construct(M_w, f12, f34, e5, f23, f14=f14) if f14 is not None
                    else construct(M_w, f12, f34, e5, f23, h=h))
        finite = np.all(np.isfinite(E), axis=(-1, -2)) & np.all(np.abs(E).sum(-1) > 0, axis=-1)
        Es = np.where(finite[:, None, None], E, np.eye(3)[[0, 1, 2, 0, 1]] + 1.0)
        Es = Es / norm(Es, keepdims=True)
        v = values_by_solve(np.broadcast_to(M_w, (count, 3, 3)), Es)
        residual = whitened_residual(np.broadcast_to(M_w, (count, 3, 3)), Es, v)
    v = np.where(finite[:, None], v, np.nan)
    residual = np.where(finite, residual, np.inf)
    return Es, v, items, residual
