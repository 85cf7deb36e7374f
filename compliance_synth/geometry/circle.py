"""Chains whose joints lie on one circle: a constructed realization for a disk workspace.

For every serial realization ``C = Σ cᵢ tᵢtᵢᵀ`` the weights ``wᵢ = cᵢ / c_φ`` are a probability
measure on the joints with mean ``p₀`` (the compliance centre) and covariance ``S = R₉₀ D R₉₀ᵀ / c_φ``
(``tr S = ℓ²``); conversely any such measure is a realization (Eq. 8).  On the circle of radius
``ρ = R_min = √(|p₀ − c|² + ℓ²)`` about a disk's centre ``c`` the measure's moment matrix in the
circle's units, ``M = E[φφᵀ]`` with ``φ = (1, u_x, u_y)`` and ``u = (p − c)/ρ``, is positive definite
(``D ≻ 0``) with ``M_xx + M_yy = M_11``.  A chain of ``n`` joints on that circle is then built exactly:

- ``n − 3`` seeded atoms ``uⱼ`` with masses ``fⱼ / (φⱼᵀ M⁻¹ φⱼ)``, ``Σ fⱼ < 1`` (a point's Christoffel
  bound: what remains, ``M'``, stays positive definite);
- the canonical representation of ``M'`` through one more seeded atom ``u₀``: its mass
  ``w₀ = 1/(φ₀ᵀ M'⁻¹ φ₀)`` leaves ``M'' = M' − w₀φ₀φ₀ᵀ`` of rank two, whose kernel ``k = M'⁻¹φ₀`` is the
  line ``k·φ = 0``; it meets the circle at the last two atoms, and ``M''`` is a non-negative
  combination of their ``φφᵀ`` (the circle's quadratic vanishes on ``M''``).

Six joints on one circle (a conic) leave their six ``tᵢtᵢᵀ`` linearly dependent and the
compliances undetermined, so a chain of six puts one seeded joint inside, at ``u_q`` with mass ``ε``:
the remaining five then lie on the circle of radius ``ρ r'``, ``r'² = (1 − ε|u_q|²)/(1 − ε)``, with ``ε``
small enough that ``ρ r'`` stays within the disk's radius ``R`` (``R > R_min`` needed).

Every mass is positive, every joint lies within ``ρ`` (``ρ r'`` for six) of ``c``.  Elementwise real arithmetic only (the closed-form 3×3 Cholesky of :mod:`linalg3`, square
roots; no trigonometry, no LAPACK): the same bits on every CPU.
"""
from __future__ import annotations

import numpy as np

from compliance_synth.numerics.linalg3 import cholesky3, lower_inverse3, matvec

__all__ = ["circle_chains", "tangent_suspensions"]


def circle_chains(p0, D, c_phi, centre, n, rng, count, radius=None):
    """``count`` chains of ``n`` joints on the circle of radius R_min about ``centre`` realizing the
    compliance with centre ``p0``, block ``D`` and ``c_φ`` (module docstring).

    Parameters
    ----------
    p0 : array_like, shape (2,)
        The compliance centre, length units.
    D : array_like, shape (2, 2)
        The translational block at the centre.
    c_phi : float
    centre : array_like, shape (2,)
        The disk's centre ``c``.
    n : int
        Joints, 3 to 8.
    rng : numpy.random.Generator
        Draws the seeded atoms (normal pairs: uniform directions) and mass fractions.
    count : int
    radius : float, optional
        The disk's radius ``R`` (six joints: the room for one inside; None: ``ρ``, none inside).

    Returns
    -------
    offsets : ndarray, shape (count, n, 2)
        ``p − p₀`` of the joints (non-finite for a draw that failed).
    radial : ndarray, shape (count, n, 2)
        ``(p − c)/ρ``: unit vectors (but for the joint inside and the five on the circle of
        radius ``ρ r'``).
    weights : ndarray, shape (count, n)
        ``cᵢ / c_φ``, summing to 1.
    rho : float
        R_min.

    Examples
    --------
    >>> d, u, w, rho = circle_chains((0.0, 0.0), np.eye(2), 2.0, (0.0, 0.0), 4, np.random.default_rng(0), 2)
    >>> S = np.einsum("cn,cni,cnj->cij", w, d, d)
    >>> bool(np.allclose(S, 0.5 * np.eye(2), atol=1e-14)), bool(np.allclose(np.sum(w * d[..., 0], -1), 0, atol=1e-14))
    (True, True)
    """
    p0, c = np.asarray(p0, float), np.asarray(centre, float)
    D = np.asarray(D, float)
    g = p0 - c  # p₀ − c
    S = np.array([[D[1, 1], -D[0, 1]], [-D[1, 0], D[0, 0]]]) / float(c_phi)  # R₉₀ D R₉₀ᵀ / c_φ
    S = 0.5 * (S + S.T)
    rho2 = S[0, 0] + S[1, 1] + g[0] * g[0] + g[1] * g[1]
    rho = float(np.sqrt(rho2))
    m = g / rho
    M2 = (S + g[:, None] * g[None, :]) / rho2
    M = np.array([[1.0, m[0], m[1]], [m[0], M2[0, 0], M2[0, 1]], [m[1], M2[1, 0], M2[1, 1]]])
    M = np.broadcast_to(M, (count, 3, 3))
    inner = 1 if n == 6 else 0
    with np.errstate(all="ignore"):
        if inner:
            lam2 = (float(radius) / rho) ** 2 if radius is not None else 1.0
            q = rng.standard_normal((count, 2))
            q = q / np.sqrt(np.sum(q * q, axis=-1, keepdims=True)) * (0.9 * rng.random((count, 1)))
            fq = np.concatenate([np.ones((count, 1)), q], axis=-1)
            y = matvec(lower_inverse3(cholesky3(M)), fq)
            q2 = np.sum(q * q, axis=-1)
            # at most half its Christoffel bound, and r'² = (1 − ε|q|²)/(1 − ε) ≤ 1 + (λ² − 1)/2
            half = 0.5 * (lam2 - 1.0)
            eps = np.minimum(0.5 / np.sum(y * y, axis=-1), half / (1.0 + half - q2))
            Mq = M - eps[:, None, None] * fq[:, :, None] * fq[:, None, :]
            r = np.sqrt((Mq[:, 1, 1] + Mq[:, 2, 2]) / Mq[:, 0, 0])  # r'
            P = np.stack([np.ones(count), 1.0 / r, 1.0 / r], axis=-1)
            radial, weights = _on_unit_circle(Mq * P[:, :, None] * P[:, None, :], n - 1, rng)
            radial = np.concatenate([q[:, None], radial * r[:, None, None]], axis=1)
            weights = np.concatenate([eps[:, None], weights], axis=-1)
        else:
            radial, weights = _on_unit_circle(M, n, rng)
        offsets = rho * radial - g  # p − p₀ = (p − c) − (p₀ − c)
    return offsets, radial, weights, rho


def tangent_suspensions(centre, D, c_phi, disk_centre, n, rng, count, radius=None, length=None):
    """``count`` suspensions of ``n`` line springs tangent to the circle of radius
    ``ρ = √(κ_c' / tr B)`` about ``disk_centre`` realizing the stiffness with centre ``centre``
    (translational compliance block ``D``, rotational ``c_φ`` there): the dual of :func:`circle_chains`.

    About the disk's centre ``c`` the target is ``K_c = [[B, Bδ'], [δ'ᵀB, κ_c']]`` (``B = D⁻¹``,
    ``δ' = (δ_y, −δ_x)``, ``δ = c − p₀``, ``κ_c' = 1/c_φ + δ'ᵀBδ'``).  Read as a compliance, ``K_c`` is a
    chain's: ``K_c = Σ cᵢ tᵢtᵢᵀ`` with ``tᵢ = (y, −x, 1)`` for joints at ``(x, y)`` about ``c``, and the
    joints of :func:`circle_chains` lie on the circle of radius ``1/ρ`` (R_min of ``K_c`` about ``c``:
    ``ρ'² = tr B / κ_c'``).  Each such ``tᵢ`` is the wrench of the line of direction ``(y, −x)/|p|`` at
    distance ``1/|p| = ρ`` from ``c`` (stiffness ``cᵢ|p|²``).  So every positive definite target is
    realized by springs whose lines touch that circle, each crossing a disk of radius ``R`` about
    ``c`` over ``2√(R² − ρ²)``: at least ``L`` exactly when ``R ≥ √(L²/4 + ρ²)``, the necessary radius
    of :func:`~compliance_synth.design.options.suspension_radius_needed`, which is therefore exact.

    Six lines touching one circle leave their ``wᵢwᵢᵀ`` dependent (the values undetermined), so six
    springs put a seeded one at distance ``d < ρ`` from ``c`` (direction and ``d/ρ`` uniform in
    ``[0, 0.9)``) with stiffness ``ε`` at most half its Christoffel bound and small enough that the
    rest touches the circle of radius ``ρ'' = √((κ_c' − εd²)/(tr B − ε))`` with ``ρ''² ≤ (ρ² + h²)/2``,
    ``h² = R² − L²/4``: it needs ``radius`` and ``length`` with ``R`` above the bound (else NaN).

    Parameters
    ----------
    centre : array_like, shape (2,)
        The stiffness centre ``p₀``, length units.
    D : array_like, shape (2, 2)
    c_phi : float
    disk_centre : array_like, shape (2,)
    n : int
        Springs, 3 to 8.
    rng : numpy.random.Generator
    count : int
    radius, length : float, optional
        The disk's radius ``R`` and the minimum spring length ``L`` (six springs).

    Returns
    -------
    wrenches : ndarray, shape (count, n, 3)
        In the given frame, ``(u_x, u_y, moment about the origin)`` with ``|u| = 1`` (non-finite for
        a draw that failed).
    values : ndarray, shape (count, n)
        The stiffnesses: ``K = Σ kᵢ wᵢwᵢᵀ``.

    Examples
    --------
    >>> W, k = tangent_suspensions((0.0, 0.0), np.eye(2), 0.5, (0.3, 0.0), 3, np.random.default_rng(0), 2)
    >>> K = np.einsum("cn,cni,cnj->cij", k, W, W)
    >>> bool(np.allclose(K, np.diag([1.0, 1.0, 2.0]), atol=1e-13))
    True
    """
    D = np.asarray(D, float)
    det = D[0, 0] * D[1, 1] - D[0, 1] * D[1, 0]
    B = np.array([[D[1, 1], -D[0, 1]], [-D[1, 0], D[0, 0]]]) / det
    B = 0.5 * (B + B.T)
    cx, cy = float(disk_centre[0]), float(disk_centre[1])
    dx, dy = cx - float(centre[0]), cy - float(centre[1])
    b = np.array([B[0, 0] * dy - B[0, 1] * dx, B[1, 0] * dy - B[1, 1] * dx])  # B δ'
    k33 = 1.0 / float(c_phi) + dy * b[0] - dx * b[1]  # κ_c' = 1/c_φ + δ'ᵀBδ'
    if n != 6:
        W, values = _touching(B, b, k33, n, rng, count)
        return _about_origin(W, cx, cy), values
    groups = 8
    per = -(-count // groups)
    W, values = np.full((groups * per, 6, 3), np.nan), np.full((groups * per, 6), np.nan)
    h2 = np.nan if radius is None or length is None else float(radius) ** 2 - 0.25 * float(length) ** 2
    trB = B[0, 0] + B[1, 1]
    sigma = 0.5 * (k33 / trB + h2)
    Kc = np.array([[B[0, 0], B[0, 1], b[0]], [B[1, 0], B[1, 1], b[1]], [b[0], b[1], k33]])
    Li = lower_inverse3(cholesky3(Kc))
    with np.errstate(all="ignore"):
        for g in range(groups):
            u = rng.standard_normal(2)
            u = u / np.sqrt(u[0] * u[0] + u[1] * u[1])
            d = 0.9 * rng.random() * np.sqrt(k33 / trB)
            w0 = np.array([u[0], u[1], d])
            y = matvec(Li, w0)
            eps = min(0.5 / float(np.sum(y * y)), (sigma * trB - k33) / (sigma - d * d))
            if not eps > 0:
                continue
            B1 = B - eps * u[:, None] * u[None, :]
            Wg, vg = _touching(B1, b - eps * d * u, k33 - eps * d * d, 5, rng, per)
            W[g * per:(g + 1) * per, 0] = w0
            values[g * per:(g + 1) * per, 0] = eps
            W[g * per:(g + 1) * per, 1:] = Wg
            values[g * per:(g + 1) * per, 1:] = vg
    return _about_origin(W[:count], cx, cy), values[:count]


def _touching(B, b, k33, n, rng, count):
    """Lines touching the circle of radius √(κ/tr B) about ``c`` realizing ``[[B, b], [bᵀ, κ]]`` (moments
    about ``c``): ``(wrenches (count, n, 3) about c, stiffnesses (count, n))``."""
    # K_c as a compliance: its centre q with (q_y, −q_x) = b / κ, its block B − b bᵀ/κ
    q = np.array([-b[1], b[0]]) / k33
    Dq = B - b[:, None] * b[None, :] / k33
    d, _, w, _ = circle_chains(q, Dq, k33, (0.0, 0.0), n, rng, count)
    with np.errstate(all="ignore"):
        p = d + q  # the joints about c
        r = np.sqrt(p[..., 0] * p[..., 0] + p[..., 1] * p[..., 1])
        W = np.stack([p[..., 1] / r, -p[..., 0] / r, 1.0 / r], axis=-1)  # unit wrench, moment about c
        return W, k33 * w * r * r


def _about_origin(W, cx, cy):
    """Wrenches with moments about ``c`` given with moments about the origin."""
    return np.stack([W[..., 0], W[..., 1], W[..., 2] - cy * W[..., 0] + cx * W[..., 1]], axis=-1)


def _on_unit_circle(M, n, rng):
    """``n`` atoms on the unit circle with moment matrices ``M`` ``(count, 3, 3)`` (positive definite,
    ``M₂₂ + M₃₃ = M₁₁``): ``n − 3`` seeded ones, then the canonical representation of the rest through
    one more seeded atom (module docstring).  Returns ``(points (count, n, 2), masses (count, n))``."""
    count = M.shape[0]
    free = n - 3
    dirs = rng.standard_normal((count, n - 2, 2))
    frac = rng.random((count, max(free, 1)))[:, :free]
    u = dirs / np.sqrt(np.sum(dirs * dirs, axis=-1, keepdims=True))  # (count, n − 2, 2)
    phi = np.concatenate([np.ones((count, n - 2, 1)), u], axis=-1)
    Li = lower_inverse3(cholesky3(M))
    y = matvec(Li[:, None], phi[:, :free])
    bound = 1.0 / np.sum(y * y, axis=-1)  # the most mass each seeded atom can carry
    mass = (0.1 + 0.8 * frac) / (free + 1) * bound  # Σ f < 1
    Mr = M - np.einsum("cj,cja,cjb->cab", mass, phi[:, :free], phi[:, :free])
    Li = lower_inverse3(cholesky3(Mr))
    f0 = phi[:, free]
    y0 = matvec(Li, f0)
    w0 = 1.0 / np.sum(y0 * y0, axis=-1)
    k = matvec(np.swapaxes(Li, -1, -2), y0)  # M'⁻¹ φ₀: the line k₀ + k₁x + k₂y = 0
    G = k[:, 1] * k[:, 1] + k[:, 2] * k[:, 2]
    root = np.sqrt(G)
    tx, ty = -k[:, 2] / root, k[:, 1] / root  # along the line
    fx, fy = -k[:, 0] * k[:, 1] / G, -k[:, 0] * k[:, 2] / G  # its foot from the circle's centre
    half = np.sqrt(1.0 - k[:, 0] * k[:, 0] / G)
    r1 = np.stack([fx + half * tx, fy + half * ty], axis=-1)
    r2 = np.stack([fx - half * tx, fy - half * ty], axis=-1)
    rest = Mr[:, 0, 0] - w0  # M''₁₁
    first = Mr[:, 0, 1:] - w0[:, None] * u[:, free]
    along = (first[:, 0] * tx + first[:, 1] * ty) / half  # α − β (t·r± = ±half)
    a, b = 0.5 * (rest + along), 0.5 * (rest - along)
    points = np.concatenate([u, r1[:, None], r2[:, None]], axis=1)
    return points, np.concatenate([mass, w0[:, None], a[:, None], b[:, None]], axis=-1)
