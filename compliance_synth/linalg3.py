"""Closed-form 3×3 linear algebra over stacks ``(..., 3, 3)``: Cholesky factor, forward
substitution and triangular inverse.

On the small matrices of this project numpy's ``linalg`` spends most of its time on per-call
overhead; these are a handful of elementwise operations that broadcast over any leading shape.
"""
from __future__ import annotations

import numpy as np

__all__ = ["cholesky3", "solve_lower3", "lower_inverse3"]


def cholesky3(M):
    """Closed-form lower Cholesky factor of SPD 3×3 matrices ``(..., 3, 3)``."""
    L = np.zeros(M.shape)
    with np.errstate(invalid="ignore", divide="ignore"):
        l00 = np.sqrt(M[..., 0, 0])
        l10 = M[..., 1, 0] / l00
        l20 = M[..., 2, 0] / l00
        l11 = np.sqrt(M[..., 1, 1] - l10 * l10)
        l21 = (M[..., 2, 1] - l20 * l10) / l11
        l22 = np.sqrt(M[..., 2, 2] - l20 * l20 - l21 * l21)
    L[..., 0, 0], L[..., 1, 0], L[..., 2, 0] = l00, l10, l20
    L[..., 1, 1], L[..., 2, 1], L[..., 2, 2] = l11, l21, l22
    return L


def solve_lower3(L, b):
    """``L⁻¹ b`` for lower-triangular ``L`` ``(..., 3, 3)`` and ``b`` ``(..., 3)``."""
    x0 = b[..., 0] / L[..., 0, 0]
    x1 = (b[..., 1] - L[..., 1, 0] * x0) / L[..., 1, 1]
    x2 = (b[..., 2] - L[..., 2, 0] * x0 - L[..., 2, 1] * x1) / L[..., 2, 2]
    return np.stack([x0, x1, x2], axis=-1)


def lower_inverse3(L):
    """Inverse of lower-triangular 3×3 matrices ``(..., 3, 3)`` in closed form."""
    l00, l10, l11 = L[..., 0, 0], L[..., 1, 0], L[..., 1, 1]
    l20, l21, l22 = L[..., 2, 0], L[..., 2, 1], L[..., 2, 2]
    Li = np.zeros(L.shape)
    Li[..., 0, 0], Li[..., 1, 1], Li[..., 2, 2] = 1.0 / l00, 1.0 / l11, 1.0 / l22
    Li[..., 1, 0] = -l10 / (l00 * l11)
    Li[..., 2, 1] = -l21 / (l11 * l22)
    Li[..., 2, 0] = (l10 * l21 - l11 * l20) / (l00 * l11 * l22)
    return Li
