"""Small n×n linear algebra in elementwise operations only.

:mod:`linalg3` writes the 3×3 algebra out in closed form; these are its loops for any small n: a
product, a congruence, the lower Cholesky factor, the inverse of a lower-triangular matrix, the
2-norm of a symmetric matrix (its largest ``|eigenvalue|`` by :func:`jacobi.eigh_jacobi`).  Every
sum runs over its index in increasing order, one term at a time: the same bits on every CPU
(README, "Same bits on every machine"); stacks broadcast over leading axes.
"""
from __future__ import annotations

import numpy as np

from compliance_synth.numerics.jacobi import eigh_jacobi
from compliance_synth.numerics.linalg3 import quiet

__all__ = ["matmul_n", "congruence_n", "cholesky_n", "lower_inverse_n", "sym_norm_n", "transpose"]


def transpose(A):
    """``Aᵀ`` of a stack (a view)."""
    return np.swapaxes(A, -1, -2)


@quiet
def matmul_n(A, B):
    """``A B`` for stacks ``(..., m, k)`` and ``(..., k, n)``, summed over k in increasing order.

    >>> matmul_n(np.eye(2), np.array([[1.0, 2.0], [3.0, 4.0]])).tolist()
    [[1.0, 2.0], [3.0, 4.0]]
    """
    A, B = np.asarray(A, float), np.asarray(B, float)
    total = A[..., :, 0, None] * B[..., None, 0, :]
    for k in range(1, A.shape[-1]):
        total = total + A[..., :, k, None] * B[..., None, k, :]
    return total


def congruence_n(X, M):
    """``X M Xᵀ`` (:func:`matmul_n` twice)."""
    return matmul_n(matmul_n(X, M), transpose(X))


@quiet
def cholesky_n(M):
    """The lower Cholesky factor of symmetric positive definite stacks (the lower triangle read).

    Column by column (Cholesky–Banachiewicz), each inner product summed in increasing order; an
    element that is not positive definite gets NaN in and after the failing column.

    >>> cholesky_n(np.array([[4.0, 2.0], [2.0, 5.0]])).tolist()
    [[2.0, 0.0], [1.0, 2.0]]
    """
    M = np.asarray(M, float)
    n = M.shape[-1]
    L = np.zeros(M.shape)
    for j in range(n):
        acc = M[..., j, j]
        for k in range(j):
            acc = acc - L[..., j, k] * L[..., j, k]
        d = np.sqrt(np.where(acc > 0, acc, np.nan))
        L[..., j, j] = d
        for i in range(j + 1, n):
            acc = M[..., i, j]
            for k in range(j):
                acc = acc - L[..., i, k] * L[..., j, k]
            L[..., i, j] = acc / d
    return L


@quiet
def lower_inverse_n(L):
    """``L⁻¹`` of lower-triangular stacks by forward substitution (sums in increasing order).

    >>> lower_inverse_n(np.array([[2.0, 0.0], [1.0, 4.0]])).tolist()
    [[0.5, 0.0], [-0.125, 0.25]]
    """
    L = np.asarray(L, float)
    n = L.shape[-1]
    X = np.zeros(L.shape)
    for j in range(n):
        X[..., j, j] = 1.0 / L[..., j, j]
        for i in range(j + 1, n):
            acc = L[..., i, j] * X[..., j, j]
            for k in range(j + 1, i):
                acc = acc + L[..., i, k] * X[..., k, j]
            X[..., i, j] = -acc / L[..., i, i]
    return X


def sym_norm_n(S):
    """``‖S‖₂`` of symmetric stacks: the largest ``|eigenvalue|`` (:func:`jacobi.eigh_jacobi`).

    >>> float(sym_norm_n(np.diag([1.0, -3.0, 2.0])))
    3.0
    """
    w, _ = eigh_jacobi(S, vectors=False)
    return np.maximum(np.abs(w[..., 0]), np.abs(w[..., -1]))
