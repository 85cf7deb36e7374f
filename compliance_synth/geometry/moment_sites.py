"""Chains in a polygon workspace from the moments of the target: a constructed realization.

For every serial realization ``C = Σ cᵢ tᵢtᵢᵀ`` (Eq. 8, ``t = [y, −x, 1]``) the weights
``wᵢ = cᵢ / c_φ`` are a probability measure on the joints with mean ``p₀`` (the compliance centre)
and covariance ``Σ = R₉₀ D R₉₀ᵀ / c_φ``; conversely any such atomic measure with ``n`` atoms is an
``n``-joint realization.  In the centred, scaled coordinates ``u = (p − p₀)/ℓ`` the target is the
moment vector ``b = E[1, u_x, u_y, u_x², u_x u_y, u_y²] = (1, 0, 0, Σ_xx, Σ_xy, Σ_yy)/ℓ²`` (trace
one), equivalently the 3×3 moment matrix ``M = E[φφᵀ]``, ``φ = (1, u_x, u_y)``.

Two constructions, both judged afterwards as drawn candidates are (``choice.on_polygon``):

- **The site LP** (:func:`site_lp`): non-negative weights on candidate sites in the workspace
  (:func:`candidate_sites`: its vertices, points along its edges, an interior grid) whose six
  moments are ``b`` — a dense tableau simplex (phase 1 with artificial variables, Dantzig's rule
  with Bland's after a degenerate pivot; row operations elementwise).  A basic solution has at most
  six sites with positive weight.  For ``n ≥ 6`` joints (:func:`lp_chains`) a non-degenerate basic
  solution (six positive weights, a simplicial cone with ``b`` inside it) plus ``n − 6`` further
  sites leaves ``b`` inside the cone of the ``n`` sites, so the small LP "maximize the least weight
  ``t``" over them has ``t > 0``: every compliance positive.  Basic solutions of seeded random
  costs give the variety the judge chooses from.
- **The Christoffel completion** (:func:`completion_chains`, any ``n``, the only route for
  ``n < 6``: a basic solution of the site LP has six atoms, and the measures of fewer atoms are not
  at sites): ``n − 3`` seeded atoms at sites, each with a share of its Christoffel bound
  ``1/(φᵀM⁻¹φ)`` (``Σ`` shares ``< 1``: the rest ``M'`` stays positive definite), then the
  three-atom representations of ``M'``: an atom ``φ₀`` with mass ``1/(φ₀ᵀM'⁻¹φ₀)`` leaves a rank-two
  remainder carried by the line ``(M'⁻¹φ₀)·φ = 0``, on which a two-atom measure with mean ``μ`` and
  variance ``σ²`` fits a segment ``[lo, hi] ∋ μ`` exactly when ``(μ − lo)(hi − μ) ≥ σ²``
  (``s₁ ∈ [lo, μ − σ²/(hi − μ)]``, ``s₂ = μ + σ²/(μ − s₁)``).  Every site is tried as ``φ₀`` against
  the line's chord in the workspace; a seeded one of those that fit is kept.  For ``n = 3`` this
  search is exhaustive over the sites (every three-atom measure arises so, ``φ₀`` any of its atoms).

Portable: elementwise arithmetic, sums over the six rows (or three) in a fixed order, the closed-form
3×3 inverse of :mod:`linalg3`; no BLAS, no LAPACK, no
trigonometry; the spec's seeded generator is the only randomness.  The same bits on every CPU.
"""
from __future__ import annotations

import numpy as np

from compliance_synth.numerics.linalg3 import quiet, spd_inverse3
from compliance_synth.tolerances import (SITE_LP_COST_TOL, SITE_LP_DRIVE_OUT, SITE_LP_FEASIBLE, SITE_LP_PIVOT_TOL,
                                         SITE_LP_WEIGHT_FLOOR)

__all__ = ["candidate_sites", "moment_rows", "target_moments", "site_lp", "lp_chains", "completion_chains",
           "SITE_EDGE_POINTS", "SITE_GRID"]

# Sites along the boundary (besides the vertices), shared among the edges in proportion to their
# length (at least one per edge): the measures at the limit of what a workspace holds put their
# atoms on its boundary (a target whose spread fills a box needs joints at its corners and sides),
# so the boundary is sampled ~16 times more finely than the interior — 512 points give a box's side
# 128, a spacing of 1/129 of it.
SITE_EDGE_POINTS = 512
# Interior grid points per axis of the bounding box (those inside kept): interior atoms serve
# targets of small spread and the extra joints of long chains; a 32 × 32 grid keeps the LP at
# about 1,300 columns for a box (cost: well under a second for every batch).
SITE_GRID = 32
# Feasibility, pivoting and zero weights: compliance_synth.tolerances (SITE_LP_*).
LP_FEASIBLE = SITE_LP_FEASIBLE
_COST_TOL = SITE_LP_COST_TOL
_PIVOT_TOL = SITE_LP_PIVOT_TOL
_MAX_PIVOTS = 5000
_WEIGHT_FLOOR = SITE_LP_WEIGHT_FLOOR


def candidate_sites(workspace):
    """Sites in the polygon ``workspace``: its vertices, :data:`SITE_EDGE_POINTS` points along its
    edges and the :data:`SITE_GRID`² grid of its bounding box, those ``workspace.contains`` keeps.

    Returns
    -------
    ndarray, shape (N, 2)
        Vertices first, then edge points (edge by edge), then grid points (row by row).
    """
    V = np.asarray(workspace.vertices, float)
    a, b = V, np.roll(V, -1, axis=0)
    e = b - a
    length = np.sqrt(e[:, 0] * e[:, 0] + e[:, 1] * e[:, 1])
    total = float(np.sum(length))
    per = np.maximum(1, np.floor(SITE_EDGE_POINTS * length / total + 0.5)).astype(int) if total > 0 else \
        np.ones(len(V), int)
    edge = [a[i] + (np.arange(1, per[i] + 1) / (per[i] + 1))[:, None] * e[i] for i in range(len(V))]
    lo, hi = V.min(axis=0), V.max(axis=0)
    t = (np.arange(SITE_GRID) + 0.5) / SITE_GRID
    gx, gy = np.meshgrid(lo[0] + t * (hi[0] - lo[0]), lo[1] + t * (hi[1] - lo[1]))
    grid = np.stack([gx.reshape(-1), gy.reshape(-1)], axis=-1)
    sites = np.concatenate([V] + edge + [grid])
    return sites[workspace.contains(sites)]


def target_moments(D, c_phi, ell):
    """``b = (1, 0, 0, Σ_xx, Σ_xy, Σ_yy)/ℓ²`` (module docstring), ``Σ = R₉₀ D R₉₀ᵀ / c_φ``."""
    D = np.asarray(D, float)
    e2 = float(ell) * float(ell) * float(c_phi)
    return np.array([1.0, 0.0, 0.0, D[1, 1] / e2, -0.5 * (D[0, 1] + D[1, 0]) / e2, D[0, 0] / e2])


def moment_rows(sites, p0, ell):
    """The LP's rows ``(6, N)``: ``1, u_x, u_y, u_x², u_x u_y, u_y²`` at ``u = (p − p₀)/ℓ``."""
    u = (np.asarray(sites, float) - np.asarray(p0, float)) / float(ell)
    x, y = u[:, 0], u[:, 1]
    return np.stack([np.ones_like(x), x, y, x * x, x * y, y * y])


class _Tableau:
    """A dense simplex tableau ``[A | b]`` (``m`` rows) and its cost row, with the basis; every
    operation is a row operation (elementwise, the rows in a fixed order)."""

    def __init__(self, A, b):
        m, N = A.shape
        sign = np.where(b < 0, -1.0, 1.0)
        self.m, self.N = m, N
        T = np.zeros((m + 1, N + m + 1))
        T[:m, :N] = A * sign[:, None]
        T[:m, N:N + m] = np.eye(m)
        T[:m, -1] = b * sign
        cost = np.zeros(N + m + 1)
        for i in range(m):  # phase 1: minimize the sum of artificials, reduced costs −Σ rows
            cost = cost - T[i]
        cost[N:N + m] = 0.0
        T[m] = cost
        self.T = T
        self.basis = np.arange(N, N + m)
        self.allowed = np.ones(N + m, bool)
        self.allowed[N:] = False  # artificials never re-enter

    def pivot(self, i, j):
        T = self.T
        T[i] = T[i] / T[i, j]
        for r in range(T.shape[0]):
            if r != i and T[r, j] != 0.0:
                T[r] = T[r] - T[r, j] * T[i]
        T[:, j] = 0.0
        T[i, j] = 1.0
        self.basis[i] = j

    def run(self):
        """Pivot to optimality: ``"optimal"``, ``"unbounded"`` or ``"stalled"``."""
        T, m = self.T, self.m
        bland = False
        for _ in range(_MAX_PIVOTS):
            r = np.where(self.allowed, T[m, :-1], 0.0)
            neg = np.nonzero(r < -_COST_TOL)[0]
            if neg.size == 0:
                return "optimal"
            j = int(neg[0]) if bland else int(np.argmin(r))  # Dantzig's rule, Bland's after a degenerate step
            col = T[:m, j]
            pos = col > _PIVOT_TOL
            if not pos.any():
                return "unbounded"
            with np.errstate(divide="ignore", invalid="ignore"):
                ratio = np.where(pos, np.maximum(T[:m, -1], 0.0) / col, np.inf)
            best = float(np.min(ratio))
            ties = np.nonzero(ratio <= best)[0]
            i = int(ties[np.argmin(self.basis[ties])])  # the lowest basic index leaves (Bland)
            bland = best <= 0.0
            self.pivot(i, j)
        return "stalled"

    def drive_out_artificials(self):
        """After phase 1: artificials left in the basis (at level zero) swapped for a site, or their
        row dropped (a redundant row: the sites' moments dependent)."""
        keep = []
        for i in range(self.m):
            if self.basis[i] >= self.N:
                row = np.abs(self.T[i, :self.N])
                j = int(np.argmax(row))
                if row[j] > SITE_LP_DRIVE_OUT:
                    self.pivot(i, j)
                    keep.append(i)
            else:
                keep.append(i)
        rows = keep + [self.m]
        self.T = self.T[rows]
        self.basis = self.basis[keep]
        self.m = len(keep)

    def set_cost(self, c):
        """Phase 2 with costs ``c`` ``(N,)`` on the sites: the reduced-cost row ``c − c_Bᵀ B⁻¹ A``."""
        T, m = self.T, self.m
        row = np.zeros(T.shape[1])
        row[:self.N] = c
        for i in range(m):
            cb = row[self.basis[i]]
            if cb != 0.0:
                row = row - cb * T[i]
        T[m] = row

    def solution(self):
        x = np.zeros(self.N)
        for i in range(self.m):
            if self.basis[i] < self.N:
                x[self.basis[i]] = max(self.T[i, -1], 0.0)
        return x


@quiet
def site_lp(A, b):
    """Phase 1 of the site LP ``A w = b``, ``w ≥ 0``: the tableau at a basic feasible solution, or None
    when the sites hold no such measure (the sum of artificials above :data:`LP_FEASIBLE`)."""
    tab = _Tableau(A, b)
    status = tab.run()
    if status != "optimal" or not -tab.T[tab.m, -1] <= LP_FEASIBLE:
        return None
    tab.allowed = np.ones(tab.N + tab.m, bool)
    tab.allowed[tab.N:] = False
    tab.drive_out_artificials()
    return tab


def _basic_solution(tab, cost):
    """The basic solution of the LP minimizing ``cost`` from a copy of the feasible tableau."""
    t = _Tableau.__new__(_Tableau)
    t.T, t.basis, t.m, t.N, t.allowed = tab.T.copy(), tab.basis.copy(), tab.m, tab.N, tab.allowed
    t.set_cost(cost)
    if t.run() != "optimal":
        return None
    return t.solution()


@quiet
def maximin(A, b):
    """Weights ``w`` on the columns of ``A`` ``(6, n)`` with ``A w = b`` maximizing ``t = min w``:
    ``w = u + t``, ``u, t ≥ 0``; returns ``(w, t)`` or ``(None, 0)`` when no non-negative ``w`` exists."""
    n = A.shape[1]
    ones = A[:, 0].copy()
    for j in range(1, n):  # A·1, the columns summed left to right
        ones = ones + A[:, j]
    tab = site_lp(np.concatenate([A, ones[:, None]], axis=1), b)
    if tab is None:
        return None, 0.0
    cost = np.zeros(n + 1)
    cost[n] = -1.0
    x = _basic_solution(tab, cost)
    if x is None:
        return None, 0.0
    w = x[:n] + x[n]
    return w, float(x[n])


def lp_chains(A, b, tab, n, rng, count):
    """Up to ``count`` chains of ``n ≥ 6`` sites (module docstring): the basic solutions of seeded
    random costs, each with ``n − 6`` seeded further sites, then the least weight maximized.

    Returns
    -------
    chains : list of (ndarray (n,) of site indices, ndarray (n,) of weights)
    """
    N = A.shape[1]
    out = []
    for _ in range(count):
        cost = rng.standard_normal(N)
        extra_draw = rng.random(N)
        x = _basic_solution(tab, cost)
        if x is None:
            continue
        support = np.nonzero(x > _WEIGHT_FLOOR)[0]
        if support.size > n:
            continue
        rest = np.setdiff1d(np.arange(N), support)
        order = rest[np.argsort(extra_draw[rest], kind="stable")]
        chosen = np.concatenate([support, order[:n - support.size]])
        w, t = maximin(A[:, chosen], b)
        if w is None or not t > _WEIGHT_FLOOR:
            continue
        out.append((chosen, w))
    return out


@quiet
def completion_chains(sites, p0, ell, b, n, workspace, rng, count, seeds=None):
    """Up to ``count`` chains of ``n ≥ 3`` joints by the Christoffel completion (module docstring).

    Parameters
    ----------
    sites : ndarray, shape (N, 2)
        Candidate sites in the workspace (length units).
    p0, ell : the compliance centre and ℓ.
    b : ndarray, shape (6,)
        The target's scaled moments (:func:`target_moments`).
    n : int
    workspace : Workspace
        A polygon.
    rng : numpy.random.Generator
    count : int
    seeds : ndarray of int, optional
        Sites preferred for the ``n − 3`` seeded atoms (a basic solution's support): half of the
        seeded atoms are drawn from them, the rest from every site.

    Returns
    -------
    chains : list of (ndarray (n, 2) of positions p − p₀, ndarray (n,) of weights)
    """
    u = (np.asarray(sites, float) - np.asarray(p0, float)) / float(ell)
    N = len(u)
    phi = np.concatenate([np.ones((N, 1)), u], axis=-1)
    M = np.array([[b[0], b[1], b[2]], [b[1], b[3], b[4]], [b[2], b[4], b[5]]])
    Minv = spd_inverse3(M)
    bound = 1.0 / _quad(Minv, phi)  # Christoffel bound of every site
    free = n - 3
    out = []
    fixed_line = None
    for _ in range(count):
        pick_pool = rng.random(max(free, 1))[:free]
        pick = rng.random(max(free, 1))[:free]
        frac = rng.random(max(free, 1))[:free]
        choose = rng.random()
        theta = rng.random()
        idx = np.empty(free, int)
        for j in range(free):
            pool = seeds if seeds is not None and len(seeds) and pick_pool[j] < 0.5 else None
            idx[j] = int(pool[int(pick[j] * len(pool))]) if pool is not None else int(pick[j] * N)
        mass = (0.1 + 0.8 * frac) / (free + 1) * bound[idx]
        Mr = M.copy()
        for j in range(free):
            Mr = Mr - mass[j] * phi[idx[j], :, None] * phi[idx[j], None, :]
        if free or fixed_line is None:
            fit = _three_atom_fits(Mr, phi, u, p0, ell, workspace)
            if not free:
                fixed_line = fit
        else:
            fit = fixed_line
        ok = fit[0]
        if not ok.any():
            continue
        cand = np.nonzero(ok)[0]
        k = int(cand[int(choose * cand.size)])
        w0, q1, q2, a1, a2 = fit[1](theta, k)
        pts = np.concatenate([u[idx], u[k][None], q1[None], q2[None]]) * float(ell)
        w = np.concatenate([mass, [w0, a1, a2]])
        if np.all(np.isfinite(pts)) and np.all(w > 0):
            out.append((pts, w))
    return out


def _quad(Minv, phi):
    """``φᵀ M⁻¹ φ`` for rows ``phi`` ``(N, 3)``, summed in a fixed order."""
    y = phi[:, 0] * Minv[0, 0] + phi[:, 1] * Minv[1, 0] + phi[:, 2] * Minv[2, 0]
    acc = y * phi[:, 0]
    for c in (1, 2):
        y = phi[:, 0] * Minv[0, c] + phi[:, 1] * Minv[1, c] + phi[:, 2] * Minv[2, c]
        acc = acc + y * phi[:, c]
    return acc


def _three_atom_fits(Mr, phi, u, p0, ell, workspace):
    """Which sites, taken as the atom ``φ₀`` of a three-atom representation of ``Mr``, leave a two-atom
    remainder that fits the chord of its line in the workspace; and a function ``(θ, k)`` giving the
    three atoms' data at site ``k`` with ``s₁`` at the fraction ``θ`` of its allowed range."""
    Minv = spd_inverse3(Mr)
    kvec = np.stack([phi[:, 0] * Minv[0, c] + phi[:, 1] * Minv[1, c] + phi[:, 2] * Minv[2, c] for c in range(3)],
                    axis=-1)  # M'⁻¹ φ₀ (symmetric)
    quad = kvec[:, 0] * phi[:, 0] + kvec[:, 1] * phi[:, 1] + kvec[:, 2] * phi[:, 2]
    w0 = 1.0 / quad
    G = kvec[:, 1] * kvec[:, 1] + kvec[:, 2] * kvec[:, 2]
    root = np.sqrt(G)
    tx, ty = -kvec[:, 2] / root, kvec[:, 1] / root  # the line k₀ + k₁x + k₂y = 0: along it
    fx, fy = -kvec[:, 0] * kvec[:, 1] / G, -kvec[:, 0] * kvec[:, 2] / G  # its foot from the origin
    # the remainder M'' = M' − w₀φ₀φ₀ᵀ in the line's coordinate s (q = f + s t): mass, Σ s, Σ s²
    n0 = Mr[0, 0] - w0
    e1x, e1y = Mr[0, 1] - w0 * u[:, 0], Mr[0, 2] - w0 * u[:, 1]
    n1 = e1x * tx + e1y * ty
    sxx, sxy, syy = Mr[1, 1] - w0 * u[:, 0] * u[:, 0], Mr[1, 2] - w0 * u[:, 0] * u[:, 1], Mr[2, 2] - w0 * u[:, 1] * u[:, 1]
    n2 = tx * tx * sxx + 2.0 * tx * ty * sxy + ty * ty * syy
    mu = n1 / n0
    var = n2 / n0 - mu * mu
    foot = np.asarray(p0, float) + float(ell) * np.stack([fx, fy], axis=-1)
    direction = np.stack([tx, ty], axis=-1)
    good = np.isfinite(foot).all(axis=-1) & np.isfinite(direction).all(axis=-1)
    start, end, _ = workspace.chord(np.where(good[:, None], foot, 0.0), np.where(good[:, None], direction, 1.0))
    lo = ((start[:, 0] - foot[:, 0]) * tx + (start[:, 1] - foot[:, 1]) * ty) / float(ell)
    hi = ((end[:, 0] - foot[:, 0]) * tx + (end[:, 1] - foot[:, 1]) * ty) / float(ell)
    lo, hi = np.minimum(lo, hi), np.maximum(lo, hi)
    ok = good & (w0 > 0) & (n0 > 0) & (var > 0) & (lo < mu) & (mu < hi) & ((mu - lo) * (hi - mu) > var)

    def atoms(theta, k):
        top = mu[k] - var[k] / (hi[k] - mu[k])
        s1 = lo[k] + theta * (top - lo[k])
        s2 = mu[k] + var[k] / (mu[k] - s1)
        f = np.array([fx[k], fy[k]])
        t = np.array([tx[k], ty[k]])
        a1 = n0[k] * (s2 - mu[k]) / (s2 - s1)
        a2 = n0[k] * (mu[k] - s1) / (s2 - s1)
        return w0[k], f + s1 * t, f + s2 * t, a1, a2

    return ok, atoms
