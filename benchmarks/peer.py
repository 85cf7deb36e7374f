"""The peer: a general-purpose nonlinear least-squares fit of a five-component mechanism.

This is what a careful user without csynth would write with scipy: fit the free geometry and
the values so that ``Σ v_i e_i e_iᵀ`` matches the target, starting once from a reasonable guess.

Set-up, in good faith:

* **Frame.** The fit runs in the centre frame with lengths in ℓ — a similarity (translate the
  compliance / stiffness centre to the origin, divide lengths by ℓ), with centre and ℓ from
  :func:`compliance_synth.behaviour.frames.normalization`.  Values are divided by their total (serial:
  ``Σ c_i = c33 = c_φ``; parallel: ``Σ k_i = tr K_top``), so residuals and unknowns are O(1).
  This is *not* csynth's whitening (which also makes D isotropic): an anisotropic behaviour stays
  anisotropic, as it would for any user who knows about centres and characteristic lengths.
* **Unknowns.** Serial: the position (x, y) of every free joint; parallel: every free spring line
  as angle θ and signed offset d from the centre (w = [cos θ, sin θ, d]); plus the logarithm of
  all five values (so values stay > 0).  Fixed components keep their given geometry exactly.
* **Residual.** The 6 independent entries of ``Σ v_i e_i e_iᵀ − M`` (upper triangle) in that
  frame, with an analytic Jacobian.
* **Solver.** ``scipy.optimize.least_squares(method="trf", xtol=ftol=gtol=1e-15,
  max_nfev=2000)``; one start drawn around the centre at scale ℓ (joints N(0, ℓ²) per
  coordinate; lines with uniform angle and N(0, ℓ²) offset) with equal values; no restarts.
* **Output.** The solution mapped back to the given frame (fixed components written as given),
  to be judged exactly as csynth's output is (``benchmarks/judge.py``).
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares

from compliance_synth.behaviour.frames import normalization

__all__ = ["peer_serial", "peer_parallel", "SOLVER_OPTIONS"]

SOLVER_OPTIONS = dict(method="trf", xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=2000)
_IU = np.triu_indices(3)  # the 6 independent entries


def _fit(M_n, fixed_e, free_elem, free_derivs, x0_geom, n_free):
    """Common least-squares core.

    M_n : (3, 3) normalized target; fixed_e : (k, 3) fixed elements (already in the fit frame)
    free_elem(g) -> (n_free, 3) elements from the geometry parameters g (n_free, 2)
    free_derivs(g) -> (n_free, 2, 3) derivatives of each element w.r.t. its two parameters
    Returns (elements (5, 3) with fixed first, values (5,), least_squares result).
    """
    k = fixed_e.shape[0]

    def unpack(x):
        g = x[: 2 * n_free].reshape(n_free, 2)
        s = x[2 * n_free:]
        return g, s

    def elements(g):
        return np.concatenate([fixed_e, free_elem(g)], axis=0)

    def fun(x):
        g, s = unpack(x)
        E = elements(g)
        v = np.exp(s)
        R = np.einsum("i,ia,ib->ab", v, E, E) - M_n
        return R[_IU]

    def jac(x):
        g, s = unpack(x)
        E = elements(g)
        v = np.exp(s)
        J = np.zeros((6, x.size))
        dE = free_derivs(g)  # (n_free, 2, 3)
        for j in range(n_free):
            i = k + j
            for p in range(2):
                d = dE[j, p]
                G = v[i] * (np.outer(d, E[i]) + np.outer(E[i], d))
                J[:, 2 * j + p] = G[_IU]
        for i in range(5):
            J[:, 2 * n_free + i] = (v[i] * np.outer(E[i], E[i]))[_IU]
        return J

    x0 = np.concatenate([x0_geom.reshape(-1), np.full(5, np.log(1.0 / 5.0))])
    sol = least_squares(fun, x0, jac=jac, **SOLVER_OPTIONS)
    g, s = unpack(sol.x)
    return elements(g), np.exp(s), sol


def peer_serial(C, fixed=None, seed=0):
    """Fit a five-joint chain to the compliance ``C``.

    fixed : {"J1": (x, y), ...} as for :func:`compliance_synth.synthesize_serial`.
    Returns (positions (5, 2) rows J1..J5 in the given frame, compliances (5,), info dict).
    """
    C = np.asarray(C, float)
    fixed = dict(fixed or {})
    rng = np.random.default_rng(seed)
    n = normalization(C, "compliance")
    c = np.asarray(n.centre, float)
    ell = float(n.ell)
    # Similarity to the centre frame, lengths in ℓ: t = T Λ t̃ with
    # T = [[1, 0, c_y], [0, 1, -c_x], [0, 0, 1]], Λ = diag(ℓ, ℓ, 1).
    T_inv = np.array([[1.0, 0.0, -c[1]], [0.0, 1.0, c[0]], [0.0, 0.0, 1.0]])
    L_inv = np.diag([1.0 / ell, 1.0 / ell, 1.0])
    X = L_inv @ T_inv
    Ct = X @ C @ X.T
    Ct = 0.5 * (Ct + Ct.T)
    scale = Ct[2, 2]  # Σ c_i (the twists' third components are 1)
    M_n = Ct / scale

    names = [f"J{i}" for i in range(1, 6)]
    fixed_names = [nm for nm in names if nm in fixed]
    free_names = [nm for nm in names if nm not in fixed]
    fixed_pts = np.array([(np.asarray(fixed[nm], float) - c) / ell for nm in fixed_names]).reshape(-1, 2)
    fixed_e = np.stack([fixed_pts[:, 1], -fixed_pts[:, 0], np.ones(len(fixed_names))], axis=-1)
    nf = len(free_names)

    def free_elem(g):
        return np.stack([g[:, 1], -g[:, 0], np.ones(nf)], axis=-1)

    dx = np.array([0.0, -1.0, 0.0])
    dy = np.array([1.0, 0.0, 0.0])

    def free_derivs(g):
        return np.broadcast_to(np.stack([dx, dy]), (nf, 2, 3))

    x0 = rng.standard_normal((nf, 2))  # around the centre at scale ℓ
    E, v, sol = _fit(M_n, fixed_e, free_elem, free_derivs, x0, nf)
    # Back to the given frame, rows in name order; fixed joints written exactly as given.
    pts_fit = np.stack([-E[:, 1], E[:, 0]], axis=-1)  # (5, 2), slots: fixed then free
    positions = np.empty((5, 2))
    values = np.empty(5)
    for slot, nm in enumerate(fixed_names + free_names):
        i = names.index(nm)
        positions[i] = np.asarray(fixed[nm], float) if nm in fixed else c + ell * pts_fit[slot]
        values[i] = v[slot] * scale
    return positions, values, {"nfev": sol.nfev, "status": sol.status, "cost": sol.cost}


def peer_parallel(K, fixed=None, seed=0):
    """Fit a five-spring suspension to the stiffness ``K``.

    fixed : {"S1": {"point": (x, y), "direction": (dx, dy)}, ...} as for
    :func:`compliance_synth.synthesize_parallel`.
    Returns (rows (5, 4) = (px, py, dx, dy) per spring S1..S5 in the given frame,
    stiffnesses (5,), info dict).
    """
    K = np.asarray(K, float)
    fixed = dict(fixed or {})
    rng = np.random.default_rng(seed)
    n = normalization(K, "stiffness")
    c = np.asarray(n.centre, float)
    ell = float(n.ell)
    # w = [n, p × n]; with p = c + ℓ p̃: w = T Λ w̃, T = [[1,0,0],[0,1,0],[-c_y, c_x, 1]],
    # Λ = diag(1, 1, ℓ).
    T_inv = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [c[1], -c[0], 1.0]])
    L_inv = np.diag([1.0, 1.0, 1.0 / ell])
    X = L_inv @ T_inv
    Kt = X @ K @ X.T
    Kt = 0.5 * (Kt + Kt.T)
    scale = Kt[0, 0] + Kt[1, 1]  # Σ k_i (unit wrenches, |n| = 1)
    M_n = Kt / scale

    names = [f"S{i}" for i in range(1, 6)]
    fixed_names = [nm for nm in names if nm in fixed]
    free_names = [nm for nm in names if nm not in fixed]
    rows = []
    for nm in fixed_names:
        p = (np.asarray(fixed[nm]["point"], float) - c) / ell
        d = np.asarray(fixed[nm]["direction"], float)
        d = d / np.hypot(d[0], d[1])
        rows.append([d[0], d[1], p[0] * d[1] - p[1] * d[0]])
    fixed_e = np.array(rows, float).reshape(-1, 3)
    nf = len(free_names)

    def free_elem(g):
        th, off = g[:, 0], g[:, 1]
        return np.stack([np.cos(th), np.sin(th), off], axis=-1)

    def free_derivs(g):
        th = g[:, 0]
        out = np.zeros((nf, 2, 3))
        out[:, 0, 0], out[:, 0, 1] = -np.sin(th), np.cos(th)
        out[:, 1, 2] = 1.0
        return out

    x0 = np.stack([rng.uniform(0.0, np.pi, nf), rng.standard_normal(nf)], axis=-1)
    E, v, sol = _fit(M_n, fixed_e, free_elem, free_derivs, x0, nf)
    written = np.empty((5, 4))
    values = np.empty(5)
    for slot, nm in enumerate(fixed_names + free_names):
        i = names.index(nm)
        if nm in fixed:
            written[i, :2] = np.asarray(fixed[nm]["point"], float)
            written[i, 2:] = np.asarray(fixed[nm]["direction"], float)
        else:
            nx, ny, off = E[slot]
            # the foot of the perpendicular from the centre: p̃ = off · (n_y, −n_x)
            written[i, :2] = c + ell * off * np.array([ny, -nx])
            written[i, 2:] = (nx, ny)
        values[i] = v[slot] * scale
    return written, values, {"nfev": sol.nfev, "status": sol.status, "cost": sol.cost}
