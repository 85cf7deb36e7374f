"""Seeded random behaviours covering the supported envelope (DESIGN.md)."""
from __future__ import annotations

import numpy as np


def compliance_with(rng, kappa, origin_distance, length_scale=1.0, value_scale=1.0):
    """A compliance with intrinsic condition number ``kappa`` whose centre lies
    ``origin_distance`` characteristic lengths from the frame origin, in random units.

    Returns (C, centre, ell).
    """
    th = rng.uniform(0, np.pi)
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    lam = np.array([1.0, 1.0 / kappa])
    D = R @ np.diag(lam) @ R.T
    c_phi = rng.uniform(0.5, 2.0)
    ell = np.sqrt(lam.sum() / c_phi)
    C = np.zeros((3, 3))
    C[:2, :2] = D
    C[2, 2] = c_phi
    u = rng.normal(size=2)
    centre = u / np.linalg.norm(u) * origin_distance * ell
    T = np.array([[1, 0, centre[1]], [0, 1, -centre[0]], [0, 0, 1.0]])  # moves the centre to `centre`
    C = T @ C @ T.T
    S = np.diag([length_scale, length_scale, 1.0])
    C = value_scale * S @ C @ S
    return 0.5 * (C + C.T), centre * length_scale, ell * length_scale


def envelope_case(rng, kind, klass):
    """(C, fixed) for one class of the envelope; ``fixed`` in the kind's API form."""
    s = 10 ** rng.uniform(-3, 3)
    a = 10 ** rng.uniform(-3, 3)
    if klass in ("free", "one", "two", "centre"):
        kappa, reach = 10 ** rng.uniform(0, 6), 3.0
    elif klass == "ill":
        kappa, reach = 10 ** rng.uniform(4, 6), 3.0
    else:  # "far"
        kappa, reach = 10 ** rng.uniform(0, 2), 30.0
    C, centre, ell = compliance_with(rng, kappa, rng.uniform(0, 5), s, a)
    nfix = {"free": 0, "one": 1, "two": 2, "ill": int(rng.integers(0, 3)), "far": int(rng.integers(1, 3)),
            "centre": int(rng.integers(1, 3))}[klass]
    names = rng.permutation(5)[:nfix] + 1
    fixed = {}
    for k, i in enumerate(names):
        r = rng.uniform(0, reach) * ell
        phi = rng.uniform(0, 2 * np.pi)
        p = centre + r * np.array([np.cos(phi), np.sin(phi)])
        if klass == "centre" and k == 0:
            p = centre.copy()
        if kind == "serial":
            fixed[f"J{i}"] = (float(p[0]), float(p[1]))
        else:
            d = rng.normal(size=2)
            fixed[f"S{i}"] = {"point": (float(p[0]), float(p[1])), "direction": (float(d[0]), float(d[1]))}
    return C, fixed


CLASSES = ("free", "one", "two", "ill", "far", "centre")


# --- Extra envelope classes (test_population.py): near-coincident fixed pairs and two fixed
# components far away on the same side of the centre.

EXTRA_CLASSES = ("near", "far_side")


def _whitening(C):
    """(A, A⁻¹) of the whitened frame of compliance ``C`` (DESIGN.md), numpy only."""
    A_ = np.asarray(C, float)[:2, :2]
    b = np.asarray(C, float)[:2, 2]
    c33 = float(C[2][2])
    D = A_ - np.outer(b, b) / c33
    centre = np.array([-b[1], b[0]]) / c33
    lam, V = np.linalg.eigh(D)
    H = np.sqrt(c33 / 2.0) * (V / np.sqrt(lam)) @ V.T  # sqrt(c_φ/2) D^(-1/2)
    tau = np.array([-centre[1], centre[0]])
    A = np.eye(3)
    A[:2, :2], A[:2, 2] = H, H @ tau
    return A, np.linalg.inv(A), centre


def extra_case(rng, kind, klass):
    """(C, fixed) for an extra class: ``near`` — two fixed components whose whitened gap is
    10^U(-6, -1) (both sides of the 0.05 waiver bar); ``far_side`` — κ ≤ 1e2, two fixed components
    10–30 ℓ from the centre within ±0.2 rad of the same bearing."""
    s = 10 ** rng.uniform(-3, 3)
    a = 10 ** rng.uniform(-3, 3)
    if klass == "near":
        kappa = 10 ** rng.uniform(0, 6)
    else:
        kappa = 10 ** rng.uniform(0, 2)
    C, centre, ell = compliance_with(rng, kappa, rng.uniform(0, 5), s, a)
    A, A_inv, _ = _whitening(C)
    names = rng.permutation(5)[:2] + 1
    fixed = {}
    if klass == "near":
        r = rng.uniform(0, 3) * ell
        phi = rng.uniform(0, 2 * np.pi)
        p1 = centre + r * np.array([np.cos(phi), np.sin(phi)])
        gap = 10 ** rng.uniform(-6, -1)
        g = rng.normal(size=3)
        if kind == "serial":
            t1 = A @ np.array([p1[1], -p1[0], 1.0])
            g[2] = 0.0
            t2 = A_inv @ (t1 + gap * g / np.linalg.norm(g))
            p2 = np.array([-t2[1], t2[0]]) / t2[2]
            pts = [p1, p2]
            for nm, p in zip(names, pts):
                fixed[f"J{nm}"] = (float(p[0]), float(p[1]))
        else:
            d1 = rng.normal(size=2)
            n1 = d1 / np.linalg.norm(d1)
            w1 = np.array([n1[0], n1[1], p1[0] * n1[1] - p1[1] * n1[0]])
            ww = A_inv.T @ w1
            ww /= np.linalg.norm(ww[:2])
            ww2 = ww + gap * g / np.linalg.norm(g)
            w2 = A.T @ ww2
            n2 = w2[:2] / np.linalg.norm(w2[:2])
            m2 = w2[2] / np.linalg.norm(w2[:2])
            # the point of the second axis nearest to the first one's point
            foot = m2 * np.array([n2[1], -n2[0]])
            p2 = foot + np.dot(p1 - foot, n2) * n2
            for nm, (p, d) in zip(names, ((p1, d1), (p2, n2 * rng.uniform(0.5, 2.0)))):
                fixed[f"S{nm}"] = {"point": (float(p[0]), float(p[1])), "direction": (float(d[0]), float(d[1]))}
    else:
        phi = rng.uniform(0, 2 * np.pi)
        for k, nm in enumerate(names):
            bearing = phi + (0.0 if k == 0 else rng.uniform(-0.2, 0.2))
            radial = np.array([np.cos(bearing), np.sin(bearing)])
            p = centre + rng.uniform(10, 30) * ell * radial
            if kind == "serial":
                fixed[f"J{nm}"] = (float(p[0]), float(p[1]))
            else:
                turn = rng.uniform(-0.3, 0.3)  # nearly tangent: the axis stays far from the centre
                d = np.array([-radial[1], radial[0]]) * np.cos(turn) + radial * np.sin(turn)
                fixed[f"S{nm}"] = {"point": (float(p[0]), float(p[1])), "direction": (float(d[0]), float(d[1]))}
    return C, fixed
