"""Independent numpy checks shared by the spatial tests: ε of a 6×6 target and a random rotation."""
from __future__ import annotations

import numpy as np


def np_epsilon(M, M_hat):
    """ε = ‖L⁻¹(M̂ − M)L⁻ᵀ‖₂ in numpy (docs/definitions.md, spatial)."""
    L = np.linalg.cholesky(M)
    X = np.linalg.solve(L, np.linalg.solve(L, M_hat - M).T)
    return float(np.linalg.norm(0.5 * (X + X.T), 2))


def random_rotation(rng):
    """A uniformly random proper rotation (QR of a Gaussian matrix, signs fixed)."""
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    return q * np.sign(np.diag(r))
