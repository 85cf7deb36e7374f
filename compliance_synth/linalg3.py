"""Closed-form small linear algebra over stacks ``(..., 3, 3)``: Cholesky factor, forward
substitution, triangular inverse and a small least-squares solve.

On the small matrices of this project numpy's ``linalg`` spends most of its time on per-call
overhead; these are a handful of elementwise operations that broadcast over any leading shape.
"""
from __future__ import annotations

import numpy as np

__all__ = ["cholesky3", "solve_lower3", "lower_inverse3", "lstsq_columns"]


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


def lstsq_columns(A, b):
    """Least-squares solutions ``x`` of ``A x ≈ b`` for small stacks ``A`` ``(..., m, k)``, ``b`` ``(..., m)``.

    Modified Gram-Schmidt on the augmented matrix ``[A b]`` and back substitution (backward stable
    for least squares; Björck 1967), in elementwise operations over the stack only: no LAPACK call,
    so the bits do not depend on the BLAS kernel, and a rank-deficient element gives non-finite
    values instead of an exception (the caller discards it like any inadmissible candidate).

    >>> A = np.array([[1.0, 0.0], [0.0, 2.0], [0.0, 0.0]])
    >>> lstsq_columns(A, np.array([1.0, 4.0, 5.0])).tolist()
    [1.0, 2.0]
    """
    A = np.asarray(A, float)
    k = A.shape[-1]
    Q = np.concatenate([A, np.asarray(b, float)[..., :, None]], axis=-1)  # (..., m, k + 1), a copy
    # Each column scaled by a power of two to a largest entry in [0.5, 1) (exact): the squares
    # below then neither overflow nor underflow whatever the units.
    with np.errstate(all="ignore"):
        big = np.max(np.abs(Q), axis=-2)
        shift = np.where(np.isfinite(big) & (big > 0), np.frexp(big)[1], 0)
    Q = np.ldexp(Q, -shift[..., None, :])
    R = np.zeros(A.shape[:-2] + (k, k + 1))
    with np.errstate(all="ignore"):
        for j in range(k):
            q = Q[..., :, j]
            r = np.sqrt(np.sum(q * q, axis=-1))
            q = q / r[..., None]
            R[..., j, j] = r
            rest = np.sum(q[..., :, None] * Q[..., :, j + 1:], axis=-2)  # (..., k - j)
            R[..., j, j + 1:] = rest
            Q[..., :, j + 1:] -= q[..., :, None] * rest[..., None, :]
        x = np.zeros(A.shape[:-2] + (k,))
        for j in range(k - 1, -1, -1):
            acc = R[..., j, k] - np.sum(R[..., j, j + 1:k] * x[..., j + 1:], axis=-1)
            x[..., j] = acc / R[..., j, j]
        return np.ldexp(x, shift[..., k:k + 1] - shift[..., :k])
