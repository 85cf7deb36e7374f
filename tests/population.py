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
    return value_scale * S @ C @ S, centre * length_scale, ell * length_scale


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
