"""Small linear algebra over stacks ``(..., 3, 3)`` in elementwise operations only: products,
norms, Cholesky factor, substitutions, inverses, a small least-squares solve, the extreme
eigenvalues of symmetric 3×3 matrices (the full eigen-decomposition and the singular value
decomposition of small matrices, for the verifier's diagnosis, are in :mod:`jacobi`).

The engine's one rule for portable results (README, "Same bits on every machine"): numpy's
``@``, ``dot`` and ``linalg`` run BLAS/LAPACK kernels that OpenBLAS picks by CPU at run time
(and whose last bits differ between them); elementwise ``+ − × ÷ sqrt``, default ``einsum`` and
sums do not.  So every product, solve and eigenvalue the engine needs is written here, in a
fixed order of operations, and broadcasts over any leading shape; a singular element gives
non-finite numbers, never an exception.  On matrices this small numpy's ``linalg`` also spends
most of its time on per-call overhead.
"""
from __future__ import annotations

import contextvars
import functools

import numpy as np

from compliance_synth.tolerances import EIGEN_BRACKET_MARGIN, NNLS_DROP, NNLS_TOL

U = 2.0 ** -53  # unit roundoff of IEEE double

# Inside a quiet function already (this thread or task): its errstate holds for the nested calls,
# so they skip entering it again (np.errstate costs microseconds; these functions call each other
# in inner loops, tens of thousands of times per verification).
_QUIET = contextvars.ContextVar("csynth_linalg3_quiet", default=False)


def quiet(function):
    """No floating-point warnings: a singular or overflowing element gives inf/NaN, which the
    callers judge (a candidate discarded, a check failed) — never a warning on a user's stderr."""
    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        if _QUIET.get():
            return function(*args, **kwargs)
        token = _QUIET.set(True)
        try:
            with np.errstate(all="ignore"):
                return function(*args, **kwargs)
        finally:
            _QUIET.reset(token)

    return wrapper

__all__ = ["cholesky3", "solve_lower3", "lower_inverse3", "lstsq_columns", "dot", "norm", "matmul", "matvec",
           "congruence", "det3", "spd_inverse3", "eigvalsh_extremes3", "sym_norm3", "quiet", "power_of_two_scale",
           "nonnegative_least_squares"]


def power_of_two_scale(X, axes):
    """``(X 2^-k, k)`` with the largest ``|entry|`` over ``axes`` in [0.5, 1) (exact), so that
    squares and products neither overflow nor underflow whatever the units (0 for a zero or
    non-finite element)."""
    big = np.max(np.abs(X), axis=axes)
    shift = np.where(np.isfinite(big) & (big > 0), np.frexp(big)[1], 0)
    return np.ldexp(X, -np.expand_dims(shift, axes)), shift


@quiet
def cholesky3(M):
    """Closed-form lower Cholesky factor of SPD 3×3 matrices.

    Parameters
    ----------
    M : ndarray, shape (..., 3, 3)
        Symmetric positive definite matrices (only the lower triangle is read).

    Returns
    -------
    ndarray, shape (..., 3, 3)
        ``L`` lower triangular with ``L Lᵀ = M``; NaN entries where an element is not positive
        definite (no exception, no warning).

    Examples
    --------
    >>> cholesky3(np.array([[4.0, 2, 0], [2, 5, 0], [0, 0, 9]])).tolist()
    [[2.0, 0.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 3.0]]
    """
    L = np.zeros(M.shape)
    l00 = np.sqrt(M[..., 0, 0])
    l10 = M[..., 1, 0] / l00
    l20 = M[..., 2, 0] / l00
    l11 = np.sqrt(M[..., 1, 1] - l10 * l10)
    l21 = (M[..., 2, 1] - l20 * l10) / l11
    l22 = np.sqrt(M[..., 2, 2] - l20 * l20 - l21 * l21)
    L[..., 0, 0], L[..., 1, 0], L[..., 2, 0] = l00, l10, l20
    L[..., 1, 1], L[..., 2, 1], L[..., 2, 2] = l11, l21, l22
    return L


@quiet
def solve_lower3(L, b):
    """``L⁻¹ b`` by forward substitution for lower-triangular 3×3 stacks.

    Parameters
    ----------
    L : ndarray, shape (..., 3, 3)
        Lower-triangular matrices (the upper triangle is not read).
    b : ndarray, shape (..., 3)
        Right-hand sides.

    Returns
    -------
    ndarray, shape (..., 3)
        ``x`` with ``L x = b``; non-finite where a diagonal entry is zero.

    Examples
    --------
    >>> L = np.array([[2.0, 0, 0], [1, 2, 0], [0, 0, 3]])
    >>> solve_lower3(L, np.array([2.0, 5.0, 9.0])).tolist()
    [1.0, 2.0, 3.0]
    """
    x0 = b[..., 0] / L[..., 0, 0]
    x1 = (b[..., 1] - L[..., 1, 0] * x0) / L[..., 1, 1]
    x2 = (b[..., 2] - L[..., 2, 0] * x0 - L[..., 2, 1] * x1) / L[..., 2, 2]
    return np.stack([x0, x1, x2], axis=-1)


@quiet
def lower_inverse3(L):
    """Inverse of lower-triangular 3×3 matrices in closed form.

    Forward substitution on the unit columns: never a product of three diagonal entries, which
    would underflow (or overflow) in extreme units.

    Parameters
    ----------
    L : ndarray, shape (..., 3, 3)
        Lower-triangular matrices (the upper triangle is not read).

    Returns
    -------
    ndarray, shape (..., 3, 3)
        ``L⁻¹``, lower triangular; non-finite where a diagonal entry is zero.

    Examples
    --------
    >>> lower_inverse3(np.array([[2.0, 0, 0], [1, 2, 0], [0, 0, 4]])).tolist()
    [[0.5, 0.0, 0.0], [-0.25, 0.5, 0.0], [-0.0, -0.0, 0.25]]
    """
    l00, l10, l11 = L[..., 0, 0], L[..., 1, 0], L[..., 1, 1]
    l20, l21, l22 = L[..., 2, 0], L[..., 2, 1], L[..., 2, 2]
    Li = np.zeros(L.shape)
    i00, i11, i22 = 1.0 / l00, 1.0 / l11, 1.0 / l22
    # forward substitution on the unit columns: never a product of three diagonal entries,
    # which underflows (or overflows) in extreme units
    i10 = -(l10 * i00) / l11
    Li[..., 0, 0], Li[..., 1, 1], Li[..., 2, 2] = i00, i11, i22
    Li[..., 1, 0] = i10
    Li[..., 2, 1] = -(l21 * i11) / l22
    Li[..., 2, 0] = -(l20 * i00 + l21 * i10) / l22
    return Li


@quiet
def lstsq_columns(A, b):
    """Least-squares solutions ``x`` of ``A x ≈ b`` for small stacks of full column rank.

    Modified Gram-Schmidt on the augmented matrix ``[A b]`` and back substitution (backward stable
    for least squares; Björck 1967), in elementwise operations over the stack only: no LAPACK call,
    so the bits do not depend on the BLAS kernel, and a rank-deficient element gives non-finite
    values instead of an exception (the caller discards it like any inadmissible candidate).

    Parameters
    ----------
    A : array_like, shape (..., m, k)
        Design matrices, ``m ≥ k``.
    b : array_like, shape (..., m)
        Right-hand sides.

    Returns
    -------
    ndarray, shape (..., k)
        The least-squares solutions; non-finite for a rank-deficient element.

    Examples
    --------
    >>> A = np.array([[1.0, 0.0], [0.0, 2.0], [0.0, 0.0]])
    >>> lstsq_columns(A, np.array([1.0, 4.0, 5.0])).tolist()
    [1.0, 2.0]
    """
    A = np.asarray(A, float)
    k = A.shape[-1]
    Q = np.concatenate([A, np.asarray(b, float)[..., :, None]], axis=-1)  # (..., m, k + 1), a copy
    # Each column scaled by a power of two to a largest entry in [0.5, 1) (exact): the squares
    # below then neither overflow nor underflow whatever the units.
    Q, shift = power_of_two_scale(Q, -2)
    R = np.zeros(A.shape[:-2] + (k, k + 1))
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


# --- Products, norms, inverses and extreme eigenvalues in elementwise operations -------------
# numpy's ``@``, ``dot`` and ``linalg`` go through BLAS/LAPACK kernels chosen at run time by the
# CPU (OpenBLAS's Haswell, SkylakeX, Sandybridge ... kernels), which change last bits; sums of
# elementwise products in a fixed order do not (README, "Same bits on every machine").


@quiet
def dot(a, b):
    """``Σ_k a[..., k] b[..., k]`` over the last axis, summed left to right.

    Parameters
    ----------
    a, b : array_like, shape (..., k)
        Vectors (leading shapes broadcast).

    Returns
    -------
    ndarray, shape (...)
        The inner products.

    Examples
    --------
    >>> dot([1.0, 2.0, 3.0], [4.0, 5.0, 6.0]).item()
    32.0
    """
    a, b = np.asarray(a, float), np.asarray(b, float)
    acc = a[..., 0] * b[..., 0]
    for k in range(1, a.shape[-1]):
        acc = acc + a[..., k] * b[..., k]
    return acc


@quiet
def norm(a, keepdims=False):
    """Euclidean norm over the last axis (``sqrt`` of :func:`dot`; no BLAS ``nrm2``).

    Parameters
    ----------
    a : array_like, shape (..., k)
        Vectors.
    keepdims : bool, optional
        Keep the reduced axis with length 1.

    Returns
    -------
    ndarray, shape (...) or (..., 1)
        The norms.

    Examples
    --------
    >>> norm([[3.0, 4.0], [0.0, 2.0]]).tolist(), norm([3.0, 4.0], keepdims=True).shape
    ([5.0, 2.0], (1,))
    """
    out = np.sqrt(dot(a, a))
    return out[..., None] if keepdims else out


@quiet
def matmul(A, B):
    """``A @ B`` for stacks, summed over ``k`` left to right.

    Parameters
    ----------
    A : array_like, shape (..., m, k)
    B : array_like, shape (..., k, n)
        Leading shapes broadcast.

    Returns
    -------
    ndarray, shape (..., m, n)
        The products.

    Examples
    --------
    >>> matmul([[1.0, 2.0], [3.0, 4.0]], [[0.0, 1.0], [1.0, 0.0]]).tolist()
    [[2.0, 1.0], [4.0, 3.0]]
    """
    A, B = np.asarray(A, float), np.asarray(B, float)
    acc = A[..., :, 0, None] * B[..., None, 0, :]
    for k in range(1, A.shape[-1]):
        acc = acc + A[..., :, k, None] * B[..., None, k, :]
    return acc


@quiet
def matvec(A, x):
    """``A @ x`` for stacks of matrices and vectors, summed left to right.

    Parameters
    ----------
    A : array_like, shape (..., m, k)
    x : array_like, shape (..., k)
        Leading shapes broadcast.

    Returns
    -------
    ndarray, shape (..., m)
        The products.

    Examples
    --------
    >>> matvec([[1.0, 2.0], [3.0, 4.0]], [1.0, -1.0]).tolist()
    [-1.0, -1.0]
    """
    A, x = np.asarray(A, float), np.asarray(x, float)
    acc = A[..., :, 0] * x[..., None, 0]
    for k in range(1, A.shape[-1]):
        acc = acc + A[..., :, k] * x[..., None, k]
    return acc


@quiet
def congruence(X, M):
    """``X M Xᵀ`` over stacks (:func:`matmul` twice).

    Parameters
    ----------
    X : array_like, shape (..., m, k)
    M : array_like, shape (..., k, k)
        Leading shapes broadcast.

    Returns
    -------
    ndarray, shape (..., m, m)
        The congruent matrices.

    Examples
    --------
    >>> congruence([[1.0, 1.0]], [[2.0, 0.0], [0.0, 3.0]]).tolist()
    [[5.0]]
    """
    return matmul(matmul(X, M), np.swapaxes(X, -1, -2))


@quiet
def det3(M):
    """Determinants of 3×3 stacks, expanded along the first row.

    Parameters
    ----------
    M : array_like, shape (..., 3, 3)

    Returns
    -------
    ndarray, shape (...)
        The determinants.

    Examples
    --------
    >>> det3([[2.0, 0, 0], [0, 3, 0], [1, 0, 4]]).item()
    24.0
    """
    M = np.asarray(M, float)
    return (M[..., 0, 0] * (M[..., 1, 1] * M[..., 2, 2] - M[..., 1, 2] * M[..., 2, 1])
            - M[..., 0, 1] * (M[..., 1, 0] * M[..., 2, 2] - M[..., 1, 2] * M[..., 2, 0])
            + M[..., 0, 2] * (M[..., 1, 0] * M[..., 2, 1] - M[..., 1, 1] * M[..., 2, 0]))


@quiet
def spd_inverse3(M):
    """Inverses of SPD 3×3 stacks: ``L⁻ᵀ L⁻¹`` with ``M = L Lᵀ`` (:func:`cholesky3`).

    Parameters
    ----------
    M : array_like, shape (..., 3, 3)
        Symmetric positive definite matrices.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        ``M⁻¹``; NaN where an element is not positive definite.

    Examples
    --------
    >>> spd_inverse3(np.diag([2.0, 4.0, 0.5])).round(12).tolist()
    [[0.5, 0.0, 0.0], [0.0, 0.25, 0.0], [0.0, 0.0, 2.0]]
    """
    Li = lower_inverse3(cholesky3(np.asarray(M, float)))
    return matmul(np.swapaxes(Li, -1, -2), Li)


@quiet
def eigvalsh_extremes3(S, sides=(0, 1)):
    """Smallest and largest eigenvalue of symmetric 3×3 stacks.

    Laguerre's method on the characteristic polynomial ``p(λ) = det(λI − S)``, started outside
    the spectrum at ``m ∓ s√2`` (``m``, ``s`` the mean and standard deviation of the eigenvalues,
    from the trace and the Frobenius norm: no eigenvalue lies beyond).  For a polynomial whose
    roots are all real, Laguerre's iterates move monotonically onto the nearest root, cubically
    near it; each element stops when an iterate no longer moves inwards, so its result does not
    depend on the rest of the stack.  A simple extreme root is accurate to a few units of
    roundoff of the largest ``|λ|``; a repeated one (a double root of the cubic, e.g. a
    deviation whose eigenvalues are ``ε, ε, −ε``) only to about ``√u ≈ 1e-8`` of it, relative,
    as for any root finder on the characteristic polynomial.  That is enough for a norm compared
    with a tolerance (the verdict ε ≤ τ) and the same bits on every machine, but not for the last
    digits of a repeated eigenvalue: :func:`jacobi.eigh3` is accurate there.

    Parameters
    ----------
    S : array_like, shape (..., 3, 3)
        Symmetric matrices.
    sides : tuple of int, optional
        ``(0, 1)`` for both, ``(1,)`` for the largest only, ``(0,)`` the smallest only — each
        side is iterated on its own, so asking for one costs half.

    Returns
    -------
    tuple of ndarray, each shape (...), or ndarray, shape (...)
        ``(λ_min, λ_max)`` for ``sides=(0, 1)``; the one array alone for a single side.
        Non-finite input gives NaN.

    Examples
    --------
    >>> lo, hi = eigvalsh_extremes3(np.array([[2.0, 1, 0], [1, 2, 0], [0, 0, 5]]))
    >>> round(float(lo), 12), round(float(hi), 12)
    (1.0, 5.0)
    >>> round(float(eigvalsh_extremes3(np.diag([1.0, -7.0, 2.0]), sides=(0,))), 12)
    -7.0
    """
    S = np.asarray(S, float)
    # in units where the largest entry is in [0.5, 1) (a power of two: exact), so that the
    # cubic's coefficients neither overflow nor underflow
    S, shift = power_of_two_scale(S, (-1, -2))
    a, b, c = S[..., 0, 0], S[..., 1, 1], S[..., 2, 2]
    d, e, f = S[..., 0, 1], S[..., 1, 2], S[..., 0, 2]
    # p(λ) = λ³ − p1 λ² + p2 λ − p3, with p' = 3λ² − 2 p1 λ + p2 and p'' = 6λ − 2 p1
    p1 = a + b + c
    p2 = (a * b - d * d) + (b * c - e * e) + (a * c - f * f)
    p3 = a * (b * c - e * e) - d * (d * c - e * f) + f * (d * e - b * f)
    m = p1 / 3.0
    frob2 = a * a + b * b + c * c + 2.0 * (d * d + e * e + f * f)
    spread = np.sqrt(np.maximum(frob2 / 3.0 - m * m, 0.0) * 2.0) * (1.0 + EIGEN_BRACKET_MARGIN)
    sign = np.array([-1.0, 1.0])[list(sides)].reshape((len(sides),) + (1,) * np.ndim(m))
    lam = m + sign * spread  # below (side 0) and above (side 1) every eigenvalue
    inward = -sign
    active = np.isfinite(lam)
    lam = np.where(active, lam, np.nan)
    # steps below this are rounding noise (an iterate can creep by ulps for many steps)
    floor = 8.0 * U * (np.abs(m) + spread)
    for _ in range(60):  # cubic convergence: a handful of steps in practice
        p = ((lam - p1) * lam + p2) * lam - p3
        dp = (3.0 * lam - 2.0 * p1) * lam + p2
        ddp = 6.0 * lam - 2.0 * p1
        root = np.sqrt(np.maximum(4.0 * dp * dp - 6.0 * p * ddp, 0.0))
        step = 3.0 * p / (dp + root)  # p' > 0 outside the spectrum: the larger denominator
        moved = active & (-inward * step > 0)
        lam = np.where(moved, lam - step, lam)
        active = moved & (np.abs(step) > floor)
        if not active.any():
            break
    out = tuple(np.ldexp(lam[k], shift) for k in range(len(sides)))
    return out if len(out) > 1 else out[0]


@quiet
def sym_norm3(S):
    """2-norm of symmetric 3×3 stacks: ``max(|λ_min|, |λ_max|)`` (:func:`eigvalsh_extremes3`).

    Parameters
    ----------
    S : array_like, shape (..., 3, 3)
        Symmetric matrices.

    Returns
    -------
    ndarray, shape (...)
        The spectral norms; NaN for non-finite input.

    Examples
    --------
    >>> round(float(sym_norm3(np.diag([1.0, -7.0, 2.0]))), 12)
    7.0
    """
    lo, hi = eigvalsh_extremes3(S)
    return np.maximum(np.abs(lo), np.abs(hi))


def nonnegative_least_squares(A, b, max_iterations=None):
    """``argmin ‖A x − b‖₂`` subject to ``x ≥ 0`` (Lawson & Hanson 1974, Ch. 23), for a small ``A``.

    The active-set method with each passive-set solve by :func:`linalg3.lstsq_columns` (no LAPACK:
    the same bits on every CPU, and so the same vertex where the solution is not unique, as for
    more than six components).  Deterministic: ties go to the lowest index.

    Parameters
    ----------
    A : array_like, shape (m, k)
        The design matrix (one matrix, not a stack).
    b : array_like, shape (m,)
        The right-hand side.
    max_iterations : int, optional
        Most outer iterations (default ``3 k``).

    Returns
    -------
    ndarray, shape (k,)
        The solution, every entry ``≥ 0`` (entries of the active set exactly 0).

    Examples
    --------
    >>> nonnegative_least_squares(np.eye(2), np.array([1.0, -1.0])).tolist()
    [1.0, 0.0]
    >>> nonnegative_least_squares(np.array([[1.0, 1.0], [1.0, 0.0]]), np.array([2.0, 1.0])).round(12).tolist()
    [1.0, 1.0]
    """
    A, b = np.asarray(A, float), np.asarray(b, float)
    k = A.shape[1]
    x = np.zeros(k)
    passive = np.zeros(k, bool)
    scale = float(np.max(np.abs(matvec(A.T, b)))) or 1.0
    tol = NNLS_TOL * scale
    for _ in range(max_iterations or 3 * k):
        w = matvec(A.T, b - matvec(A, x))
        free = np.where(~passive, w, -np.inf)
        if not passive.all() and free.max() <= tol or passive.all():
            break
        passive[int(np.argmax(free))] = True
        for _ in range(3 * k):
            z = np.zeros(k)
            z[passive] = lstsq_columns(A[:, passive], b)
            if np.all(z[passive] > 0):
                x = z
                break
            blocked = passive & (z <= 0)
            alpha = np.min(x[blocked] / (x[blocked] - z[blocked]))
            x = x + alpha * (z - x)
            passive &= x > tol * NNLS_DROP
            x = np.where(passive, x, 0.0)
    return x
