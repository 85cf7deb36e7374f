"""Targets for the workspace tests (certificates and the polygon construction): compliances with
their centre near the origin, and the moments a chain's joints must have (Eq. 8)."""
from __future__ import annotations

import numpy as np


def compliance_near_origin(rng, spread):
    """A compliance with centre near the origin, D with axes up to ``spread``², c_φ = 1."""
    a, b = spread * rng.uniform(0.3, 1.0, 2)
    g = rng.standard_normal(2)
    c, s = g / np.sqrt(g @ g)
    R = np.array([[c, -s], [s, c]])
    S = R @ np.diag([a * a, b * b]) @ R.T  # the joints' weighted covariance
    D = np.array([[S[1, 1], -S[0, 1]], [-S[1, 0], S[0, 0]]])  # D = R₉₀ᵀ Σ R₉₀ c_φ
    x, y = rng.uniform(-0.3, 0.3, 2)
    T = np.array([[1.0, 0.0, y], [0.0, 1.0, -x], [0.0, 0.0, 1.0]])
    C0 = np.zeros((3, 3))
    C0[:2, :2], C0[2, 2] = D, 1.0
    return T @ C0 @ T.T


def joint_moments(C):
    """E[1, x, y, x², xy, y²] under the compliance weights, from C's entries (t = [y, −x, 1], Eq. 8)."""
    c = C[2, 2]
    return np.array([1.0, -C[1, 2] / c, C[0, 2] / c, C[1, 1] / c, -C[0, 1] / c, C[0, 0] / c])
