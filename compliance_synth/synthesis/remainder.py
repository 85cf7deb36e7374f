"""Values of fixed components and the remainder the free ones realize, for any number of them.

Work in the frame of :mod:`sampler`: with ``M_w = L Lᵀ`` a realization ``M_w = Σ v_i e_i e_iᵀ`` is
``Σ x_i x_iᵀ = I`` with ``x_i = sqrt(v_i) L⁻¹ e_i`` (Eqs. 8, 10 in the whitened frame).  Fixed
elements give directions ``u_i = L⁻¹ e_i`` and take values ``v_i``; what is left,
``R = I − Σ v_i u_i u_iᵀ``, must be positive semidefinite of rank at most ``m``, the number of
free elements, and is then realized by ``m`` free rows ``x`` with ``Σ x xᵀ = R``:

* ``m ≥ 3`` — ``R`` positive definite: fixed values small enough (:func:`pd_values`, a Gershgorin
  bound on the Gram matrix of the unit ``u``); the free rows are ``chol(R) q`` for any ``m × 3`` ``q``
  with orthonormal columns (in :mod:`sampler`).
* ``m = 2`` — ``R`` of rank two: all fixed values but one small, the last
  ``w = 1 / (uᵀ A⁻¹ u)`` with ``A`` the remainder before it, which leaves ``A − w u uᵀ`` of rank
  two (:func:`rank_two`); its range is realized by any rotation of an orthonormal basis.
* ``m = 1`` — ``R = r rᵀ`` of rank one: a condition on the fixed elements (:func:`rank_one`):
  conjugacy for two fixed (``n = 3``), a closed form for three (``n = 4``), a search on a curve for
  four, in a region for more.

Every function is elementwise over the specs ``S`` and candidates ``N`` (portable bits: no BLAS).
"""
from __future__ import annotations

import numpy as np

from compliance_synth.behaviour.realization import design_matrix, sym_unvec, sym_vec
from compliance_synth.numerics.jacobi import eigh3
from compliance_synth.numerics.linalg3 import (cholesky3, dot, lstsq_columns, matvec, norm, quiet, solve_lower3,
                                               spd_inverse3)
from compliance_synth.tolerances import CONJUGATE_TOL

__all__ = ["pd_values", "rank_two", "rank_one", "conjugate_pair", "four_component_condition", "FIXED_SHARE",
           "cone_matrix", "cone_directions_at", "last_row_margins", "orthonormal_pair"]

# Fixed-component values are drawn as this fraction range of the largest value that keeps the
# remainder positive definite: away from 0 (the fixed component must carry load) and from the
# bound (the remainder would be nearly singular, pushing free joints to infinity).
FIXED_SHARE = (0.05, 0.9)


def _share(uniforms):
    lo, hi = FIXED_SHARE
    return lo + (hi - lo) * uniforms


@quiet
def _gershgorin_bound(u, u2, mask=None):
    """``1 / (1 + max_i Σ_{j≠i} |ρ_ij|)`` over the fixed directions ``u`` ``(S, k, 3)`` (``ρ`` their
    cosines; ``mask`` ``(S, N, k)`` which of them count): at most ``1 / λ_max`` of their Gram matrix,
    so values ``share · bound / |u_i|²`` with ``share < 1`` keep ``I − Σ v u uᵀ`` positive definite."""
    rho = np.abs(np.einsum("ski,sli->skl", u, u)) / np.sqrt(u2[:, :, None] * u2[:, None, :])
    k = u.shape[1]
    rho = np.where(np.eye(k, dtype=bool), 0.0, rho)
    if mask is None:
        return 1.0 / (1.0 + rho.sum(-1).max(-1))  # (S,)
    m = mask.astype(float)
    rows = np.einsum("skl,snl->snk", rho, m)  # Σ over the counted j of |ρ_ij|
    rows = np.where(mask, rows, 0.0)
    return 1.0 / (1.0 + rows.max(-1))  # (S, N)


@quiet
def pd_values(u, uniforms):
    """Values of ``k`` fixed directions that keep the remainder ``I − Σ v_i u_i u_iᵀ`` positive
    definite (``m ≥ 3``, module docstring).

    Each value is a share in :data:`FIXED_SHARE` of ``bound / |u_i|²``: ``bound = 1`` for one
    direction, ``1 / (1 + |cos|)`` for two, the Gershgorin bound on their Gram matrix for more.

    Parameters
    ----------
    u : ndarray, shape (S, k, 3)
        The fixed directions ``L⁻¹ e_i`` of each spec.
    uniforms : ndarray, shape (S, N, ≥ k)
        Uniform draws in [0, 1), one per fixed direction and candidate.

    Returns
    -------
    ndarray, shape (S, N, k)
        The values.

    Examples
    --------
    >>> u = np.array([[[1.0, 0.0, 0.0], [0.0, 2.0, 0.0]]])
    >>> pd_values(u, np.full((1, 1, 2), 0.5)).tolist()  # share 0.475 of 1 / |u|²
    [[[0.475, 0.11875]]]
    """
    k = u.shape[1]
    u2 = np.einsum("ski,ski->sk", u, u)
    if k == 1:
        bound = np.ones((u.shape[0], 1))
    elif k == 2:
        rho = np.einsum("si,si->s", u[:, 0], u[:, 1]) / np.sqrt(u2[:, 0] * u2[:, 1])
        bound = np.repeat((1.0 / (1.0 + np.abs(rho)))[:, None], 2, axis=1)
    else:
        bound = np.repeat(_gershgorin_bound(u, u2)[:, None], k, axis=1)
    return _share(uniforms[..., :k]) * bound[:, None, :] / u2[:, None, :]


def _remainder(v, u):
    """``I − Σ v_i u_i u_iᵀ`` ``(S, N, 3, 3)`` for values ``(S, N, k)`` on directions ``(S, k, 3)``."""
    R = np.broadcast_to(np.eye(3), v.shape[:2] + (3, 3)).copy()
    if v.shape[-1]:
        R -= np.einsum("snk,ski,skj->snij", v, u, u)
    return R


def _last_index(uniforms, k):
    """Which fixed element takes the closing value, per candidate ``(S, N)``."""
    return np.minimum((uniforms * k).astype(int), k - 1)


@quiet
def orthonormal_pair(z):
    """Two unit vectors ``(…, 3)`` completing the unit ``z`` to an orthonormal basis (no branches on
    the data beyond the choice of the coordinate axis least aligned with ``z``)."""
    axis = np.argmin(np.abs(z), axis=-1)
    a = np.zeros(z.shape)
    np.put_along_axis(a, axis[..., None], 1.0, axis=-1)
    b1 = a - np.take_along_axis(z, axis[..., None], axis=-1) * z
    b1 = b1 / norm(b1, keepdims=True)
    return b1, np.cross(z, b1)


@quiet
def rank_two(u, gaussians, uniforms):
    """Fixed values and two free rows for ``m = 2`` (module docstring).

    All fixed values but one are drawn small (:func:`pd_values`' bound); the last, chosen by
    ``uniforms[..., k]``, is ``w = 1 / (uᵀ A⁻¹ u)``, which leaves ``A − w u uᵀ`` of rank two.

    Parameters
    ----------
    u : ndarray, shape (S, k, 3)
        The fixed directions ``L⁻¹ e_i``, ``k ≥ 1``.
    gaussians : ndarray, shape (S, N, ≥ 2, ≥ 2)
        Standard normal draws; the first 2×2 block draws the rotation of the two rows.
    uniforms : ndarray, shape (S, N, ≥ k + 1)
        Uniform draws: the first ``k`` the shares, the next which value closes.

    Returns
    -------
    v : ndarray, shape (S, N, k)
        The fixed values.
    x : ndarray, shape (S, N, 2, 3)
        The free rows, with ``Σ v_i u_i u_iᵀ + Σ x xᵀ = I``.  Candidates whose ``A`` is not
        positive definite (it always is) or whose last direction is degenerate come out
        non-finite.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> u = np.array([[[1.0, 0.2, 0.0], [0.1, 1.0, 0.3], [0.2, 0.0, 1.0]]])
    >>> v, x = rank_two(u, rng.standard_normal((1, 4, 2, 2)), rng.uniform(size=(1, 4, 4)))
    >>> R = np.eye(3) - np.einsum("snk,ski,skj->snij", v, u, u) - np.einsum("snmi,snmj->snij", x, x)
    >>> v.shape, x.shape, bool(np.abs(R).max() < 1e-12)
    ((1, 4, 3), (1, 4, 2, 3), True)
    """
    S, N = uniforms.shape[:2]
    k = u.shape[1]
    u2 = np.einsum("ski,ski->sk", u, u)
    last = _last_index(uniforms[..., k], k)  # (S, N)
    others = np.arange(k) != last[..., None]  # (S, N, k)
    bound = _gershgorin_bound(u, u2, others) if k > 1 else np.ones((S, N))
    v = np.where(others, _share(uniforms[..., :k]) * bound[..., None] / u2[:, None, :], 0.0)
    A = _remainder(v, u)
    LA = cholesky3(A)
    uj = np.take_along_axis(np.broadcast_to(u[:, None], (S, N, k, 3)), last[..., None, None], axis=2)[:, :, 0]
    z = solve_lower3(LA, uj)
    z2 = dot(z, z)
    v = np.where(others, v, (1.0 / z2)[..., None])
    b1, b2 = orthonormal_pair(z / np.sqrt(z2)[..., None])
    f1, f2 = matvec(LA, b1), matvec(LA, b2)  # A − w u uᵀ = f1 f1ᵀ + f2 f2ᵀ
    g = gaussians[..., :2, :2]
    c0 = g[..., 0] / norm(g[..., 0], keepdims=True)  # columns of a 2×2 orthogonal matrix
    c1 = g[..., 1] - dot(g[..., 1], c0)[..., None] * c0
    c1 = c1 / norm(c1, keepdims=True)
    x = f1[..., None, :] * c0[..., None] + f2[..., None, :] * c1[..., None]  # rows (S, N, 2, 3)
    return v, x



@quiet
def conjugate_pair(u):
    """Three components, two fixed (``n = 3``, ``k = 2``): the rank-one condition is conjugacy.

    ``M = E diag(v) Eᵀ`` with ``E`` square, so the whitened directions must be orthogonal
    (``e₁ᵀ M⁻¹ e₂ = 0``), their values are ``1 / |u_i|²`` and the free row is the unit cross
    product.

    Parameters
    ----------
    u : ndarray, shape (S, 2, 3)
        The two fixed directions ``L⁻¹ e_i``.

    Returns
    -------
    v : ndarray, shape (S, 2)
        The fixed values; NaN where ``|cos| > CONJUGATE_TOL``.
    r : ndarray, shape (S, 3)
        The free row (unit length).
    cos : ndarray, shape (S,)
        The cosine of the two directions.

    Examples
    --------
    >>> v, r, cos = conjugate_pair(np.array([[[1.0, 0.0, 0.0], [0.0, 2.0, 0.0]]]))
    >>> v.tolist(), r.tolist(), cos.tolist()
    ([[1.0, 0.25]], [[0.0, 0.0, 1.0]], [0.0])
    """
    u2 = np.einsum("ski,ski->sk", u, u)
    unit = u / np.sqrt(u2)[..., None]
    cos = dot(unit[:, 0], unit[:, 1])
    ok = np.abs(cos) <= CONJUGATE_TOL
    r = np.cross(unit[:, 0], unit[:, 1])
    r = r / norm(r, keepdims=True)
    return np.where(ok[:, None], 1.0 / u2, np.nan), r, cos


@quiet
def four_component_condition(u):
    """The closed-form rank-one condition for three fixed directions ``u`` ``(S, 3, 3)`` (``n = 4``).

    With ``G`` the inverse Gram matrix of the unit directions, a realization exists iff
    ``G − diag(w) = p pᵀ`` for some ``w > 0``: iff ``G₁₂ G₁₃ G₂₃ > 0`` and
    ``w_i = G_ii − G_ij G_ik / G_jk > 0`` for each ``i``.

    Parameters
    ----------
    u : ndarray, shape (S, 3, 3)
        The three fixed directions ``L⁻¹ e_i`` (rows).

    Returns
    -------
    w : ndarray, shape (S, 3)
        The values on the unit directions (non-finite where some ``G_jk = 0``).
    p : ndarray, shape (S, 3)
        The free row's coefficients on the unit directions (NaN where ``p_i²`` < 0).
    unit : ndarray, shape (S, 3, 3)
        The unit directions.
    product : ndarray, shape (S,)
        ``G₁₂ G₁₃ G₂₃``.

    Examples
    --------
    >>> w, p, unit, product = four_component_condition(np.array([[[1.0, 0.2, 0.0], [0.1, 1.0, 0.3],
    ...                                                          [0.2, 0.0, 1.0]]]))
    >>> bool(product[0] < 0)  # no realization with these three fixed
    True
    """
    unit = u / norm(u, keepdims=True)
    G = spd_inverse3(np.einsum("ski,sli->skl", unit, unit))
    g01, g02, g12 = G[:, 0, 1], G[:, 0, 2], G[:, 1, 2]
    product = g01 * g02 * g12
    with np.errstate(all="ignore"):
        p2 = np.stack([g01 * g02 / g12, g01 * g12 / g02, g02 * g12 / g01], axis=-1)
        w = np.stack([G[:, 0, 0], G[:, 1, 1], G[:, 2, 2]], axis=-1) - p2
        p = np.sqrt(p2) * np.stack([np.ones_like(g01), np.sign(g01), np.sign(g02)], axis=-1)
    return w, p, unit, product


@quiet
def rank_one(u, gaussians, uniforms):
    """Fixed values and the one free row for ``m = 1`` (module docstring).

    ``k = 2``: conjugacy (:func:`conjugate_pair`), the same for every candidate.
    ``k = 3``: the closed form (:func:`four_component_condition`), the same for every candidate.
    ``k = 4``: the rows ``r = ρ d`` for which ``s(I) − ρ² s(d dᵀ)`` lies in the span of the fixed
    ``s(u uᵀ)`` (``s`` = :func:`realization.sym_vec`) form a cone ``dᵀ Q d = 0``, with ``Q`` the normal
    of that span and ``s(I)``; each candidate meets it on a random great circle (a quadratic,
    solved in homogeneous form) and solves the 6×5 system for the values and ``ρ²``.
    ``k ≥ 5``: ``k − 5`` fixed values drawn small first, then a random direction ``d`` and the
    square 6×6 system.  Infeasible candidates (a value or ``ρ²`` ≤ 0) are returned as drawn and
    rejected by the caller's positivity check; no root is non-finite.

    Parameters
    ----------
    u : ndarray, shape (S, k, 3)
        The fixed directions ``L⁻¹ e_i``, ``k ≥ 2``.
    gaussians : ndarray, shape (S, N, ≥ 2, 3)
        Standard normal draws (``k = 4``: two per candidate span its great circle; ``k ≥ 5``: the
        first is the direction ``d``).
    uniforms : ndarray, shape (S, N, ≥ 1)
        Uniform draws (``k = 4``: which root; ``k ≥ 5``: the first ``k − 5`` the small values).

    Returns
    -------
    v : ndarray, shape (S, N, k)
        The fixed values (broadcast views for ``k ≤ 3``).
    x : ndarray, shape (S, N, 1, 3)
        The free row, with ``Σ v_i u_i u_iᵀ + x xᵀ = I`` where feasible.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> u = rng.standard_normal((1, 4, 3))
    >>> v, x = rank_one(u, rng.standard_normal((1, 8, 2, 3)), rng.uniform(size=(1, 8, 1)))
    >>> R = np.eye(3) - np.einsum("snk,ski,skj->snij", v, u, u) - np.einsum("snmi,snmj->snij", x, x)
    >>> ok = np.isfinite(R).all(axis=(-1, -2))
    >>> v.shape, x.shape, bool(np.abs(R[ok]).max() < 1e-12)
    ((1, 8, 4), (1, 8, 1, 3), True)
    """
    S, N = uniforms.shape[:2]
    k = u.shape[1]
    if k == 2:
        v, r, _ = conjugate_pair(u)
        return np.broadcast_to(v[:, None], (S, N, 2)), np.broadcast_to(r[:, None, None], (S, N, 1, 3))
    if k == 3:
        w, p, unit, product = four_component_condition(u)
        u2 = np.einsum("ski,ski->sk", u, u)
        ok = (product > 0) & np.all(w > 0, axis=-1)
        v = np.where(ok[:, None], w / u2, np.nan)
        r = np.einsum("sk,ski->si", p, unit)
        return np.broadcast_to(v[:, None], (S, N, 3)), np.broadcast_to(r[:, None, None], (S, N, 1, 3))
    if k == 4:
        d = _cone_directions(u, gaussians, uniforms[..., 0])
        v, rho2 = _values_and_reach(u, d, np.broadcast_to(np.eye(3), (S, N, 3, 3)))
        return v, (np.sqrt(rho2)[..., None] * d)[:, :, None]
    pre = k - 5
    v_pre = pd_values(u[:, :pre], uniforms) if pre else np.zeros((S, N, 0))
    A = _remainder(v_pre, u[:, :pre])
    g = gaussians[..., 0, :]
    d = g / norm(g, keepdims=True)
    v, rho2 = _values_and_reach(u[:, pre:], d, A)
    return np.concatenate([v_pre, v], axis=-1), (np.sqrt(rho2)[..., None] * d)[:, :, None]


@quiet
def _values_and_reach(u, d, A):
    """Least-squares ``[s(u uᵀ) … | s(d dᵀ)] x = s(A)``: values ``(S, N, k)`` and ``ρ²`` ``(S, N)``."""
    S, N = d.shape[:2]
    Phi = np.broadcast_to(design_matrix(u)[:, None], (S, N, 6, u.shape[1]))
    col = sym_vec(d[..., :, None] * d[..., None, :])[..., None]
    x = lstsq_columns(np.concatenate([Phi, col], axis=-1), sym_vec(A))
    return x[..., :-1], x[..., -1]


@quiet
def _cone_directions(u, gaussians, choice):
    """Unit directions ``(S, N, 3)`` on the cone ``dᵀ Q d = 0`` of four fixed directions (see
    :func:`rank_one`), one per candidate: a root of ``Q`` on the great circle through two
    Gaussian draws, the first or second root by ``choice`` (uniform); NaN when the circle misses."""
    Q = cone_matrix(u)  # (S, 3, 3)
    a = gaussians[..., 0, :] / norm(gaussians[..., 0, :], keepdims=True)
    b = gaussians[..., 1, :] - dot(gaussians[..., 1, :], a)[..., None] * a
    b = b / norm(b, keepdims=True)
    Qs = Q[:, None]
    qa, qb = matvec(Qs, a), matvec(Qs, b)
    A, B, C = dot(a, qa), dot(a, qb), dot(b, qb)  # A cos² + 2B cos sin + C sin² = 0
    disc = B * B - A * C
    q = -(B + np.where(B < 0, -1.0, 1.0) * np.sqrt(disc))
    first = choice < 0.5  # tan θ = q / C, or = A / q: homogeneous (cos, sin) = (C, q) or (q, A)
    cs = np.where(first, C, q)[..., None] * a + np.where(first, q, A)[..., None] * b
    return np.where((disc >= 0)[..., None], cs / norm(cs, keepdims=True), np.nan)


def cone_matrix(u):
    """``Q`` ``(S, 3, 3)`` of the cone ``dᵀ Q d = 0`` where the last row's direction ``d`` lies for four
    fixed directions ``u`` ``(S, 4, 3)`` (:func:`rank_one`): ``sym_unvec`` of the unit normal of the
    span of their ``s(u uᵀ)`` and ``s(I)``."""
    Phi = design_matrix(u)  # (S, 6, 4)
    basis = np.concatenate([Phi, sym_vec(np.eye(3))[None, :, None] * np.ones((u.shape[0], 1, 1))], axis=-1)
    return sym_unvec(_normal(basis))


@quiet
def last_row_margins(u, d, pre_share=0.5):
    """How far each direction ``d`` of the last row is from admissible: the smallest share of the
    trace (``v_i |u_i|²`` of a fixed element, ``ρ²`` of the free one; they sum to 3) over the
    components, positive exactly where every value is (the geometric search of the last element,
    :func:`choice.search_last`).

    Parameters
    ----------
    u : ndarray, shape (1, k, 3)
        The fixed directions ``L⁻¹ e_i`` of one spec, ``k ≥ 4``.
    d : ndarray, shape (1, N, 3)
        Unit directions of the last row (for ``k = 4`` on the cone of :func:`cone_matrix`).
    pre_share : float
        ``k > 5``: the uniform draw of the ``k − 5`` values drawn first (as :func:`rank_one`).

    Returns
    -------
    ndarray, shape (1, N)
        NaN where the system is singular.
    """
    k = u.shape[1]
    S, N = d.shape[:2]
    if k == 4:
        v, rho2 = _values_and_reach(u, d, np.broadcast_to(np.eye(3), (S, N, 3, 3)))
    else:
        pre = k - 5
        v_pre = pd_values(u[:, :pre], np.full((S, N, max(pre, 1)), pre_share)) if pre else np.zeros((S, N, 0))
        v, rho2 = _values_and_reach(u[:, pre:], d, _remainder(v_pre, u[:, :pre]))
        v = np.concatenate([v_pre, v], axis=-1)
    u2 = np.einsum("ski,ski->sk", u, u)
    return np.minimum(np.min(v * u2[:, None, :], axis=-1), rho2)


@quiet
def cone_directions_at(Q, t, half):
    """Unit directions ``(N, 3)`` on the real cone ``dᵀ Q d = 0`` of one ``Q`` ``(3, 3)``.

    In ``Q``'s eigenvectors (portable Jacobi) the cone is ``y = (c / √|λ_i|, s / √|λ_j|, 1 / √|λ_o|)``
    with ``λ_o`` the eigenvalue of the odd sign and ``(c, s)`` on the unit circle, here
    ``half · ((1 − t²), 2t) / (1 + t²)``: the half circle ``|θ| ≤ π/2`` for ``t`` in [−1, 1] and
    ``half = 1``, the other for ``half = −1`` (arithmetic only: the same bits on every CPU).  ``Q`` is
    orthogonal to ``s(I)``, so ``tr Q = 0``: never definite, the cone is always real (all NaN for
    ``Q = 0``).

    Parameters
    ----------
    Q : ndarray, shape (3, 3)
    t, half : ndarray, shape (N,)

    Returns
    -------
    ndarray, shape (N, 3)
    """

    lam, V = eigh3(Q)
    positive = lam > 0
    if positive.all() or (~positive).all():
        return np.full(np.shape(t) + (3,), np.nan)
    odd = int(np.nonzero(positive)[0][0]) if positive.sum() == 1 else int(np.nonzero(~positive)[0][0])
    i, j = [x for x in range(3) if x != odd]
    y = np.zeros(np.shape(t) + (3,))
    y[..., i] = half * (1.0 - t * t) / (1.0 + t * t) / np.sqrt(abs(lam[i]))
    y[..., j] = half * (2.0 * t) / (1.0 + t * t) / np.sqrt(abs(lam[j]))
    y[..., odd] = 1.0 / np.sqrt(abs(lam[odd]))
    d = y[..., 0:1] * V[:, 0] + y[..., 1:2] * V[:, 1] + y[..., 2:3] * V[:, 2]
    return d / norm(d, keepdims=True)


@quiet
def _normal(basis):
    """A unit vector ``(S, 6)`` orthogonal to the five columns of ``basis`` ``(S, 6, 5)``: modified
    Gram-Schmidt, then the coordinate axis with the largest residual, orthogonalized."""
    cols = []
    for j in range(basis.shape[-1]):
        q = basis[..., j]
        for c in cols:
            q = q - dot(q, c)[..., None] * c
        cols.append(q / norm(q, keepdims=True))
    best, best_norm = None, None
    for a in range(6):
        e = np.zeros(basis.shape[:-2] + (6,))
        e[..., a] = 1.0
        for c in cols:
            e = e - dot(e, c)[..., None] * c
        size = norm(e)
        if best is None:
            best, best_norm = e, size
        else:
            pick = size > best_norm
            best = np.where(pick[..., None], e, best)
            best_norm = np.where(pick, size, best_norm)
    return best / best_norm[..., None]
