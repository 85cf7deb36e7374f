"""Small linear algebra over stacks ``(..., 3, 3)`` in elementwise operations only: products,
norms, Cholesky factor, substitutions, inverses, a small least-squares solve, the extreme
eigenvalues and the eigen-decomposition of symmetric 3×3 matrices, and the singular value
decomposition of small matrices (rank, minimum-norm least squares: the verifier's diagnosis).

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

U = 2.0 ** -53  # unit roundoff of IEEE double

# Inside a quiet function already (this thread or task): its errstate holds for the nested calls,
# so they skip entering it again (np.errstate costs microseconds; these functions call each other
# in inner loops, tens of thousands of times per verification).
_QUIET = contextvars.ContextVar("csynth_linalg3_quiet", default=False)


def _quiet(function):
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
           "congruence", "det3", "spd_inverse3", "eigvalsh_extremes3", "sym_norm3", "eigh3", "svd_jacobi",
           "numerical_rank", "lstsq_min_norm"]


@_quiet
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


@_quiet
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


@_quiet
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


@_quiet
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


# --- Products, norms, inverses and extreme eigenvalues in elementwise operations -------------
# numpy's ``@``, ``dot`` and ``linalg`` go through BLAS/LAPACK kernels chosen at run time by the
# CPU (OpenBLAS's Haswell, SkylakeX, Sandybridge ... kernels), which change last bits; sums of
# elementwise products in a fixed order do not (README, "Same bits on every machine").


@_quiet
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


@_quiet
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


@_quiet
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


@_quiet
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


@_quiet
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


@_quiet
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


@_quiet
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


@_quiet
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
    digits of a repeated eigenvalue: :func:`eigh3` (Jacobi) is accurate there.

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
    with np.errstate(all="ignore"):
        # in units where the largest entry is in [0.5, 1) (a power of two: exact), so that the
        # cubic's coefficients neither overflow nor underflow
        big = np.max(np.abs(S), axis=(-1, -2))
        shift = np.where(np.isfinite(big) & (big > 0), np.frexp(big)[1], 0)
        S = np.ldexp(S, -shift[..., None, None])
    a, b, c = S[..., 0, 0], S[..., 1, 1], S[..., 2, 2]
    d, e, f = S[..., 0, 1], S[..., 1, 2], S[..., 0, 2]
    with np.errstate(all="ignore"):
        # p(λ) = λ³ − p1 λ² + p2 λ − p3, with p' = 3λ² − 2 p1 λ + p2 and p'' = 6λ − 2 p1
        p1 = a + b + c
        p2 = (a * b - d * d) + (b * c - e * e) + (a * c - f * f)
        p3 = a * (b * c - e * e) - d * (d * c - e * f) + f * (d * e - b * f)
        m = p1 / 3.0
        frob2 = a * a + b * b + c * c + 2.0 * (d * d + e * e + f * f)
        spread = np.sqrt(np.maximum(frob2 / 3.0 - m * m, 0.0) * 2.0) * (1.0 + 1e-12)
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


@_quiet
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


# --- Eigen-decomposition and singular values by Jacobi rotations ------------------------------
# The verifier's diagnosis (rank of the design matrix, minimum-norm and minimax values, the normal
# of the realizable set) needs full decompositions, not only extreme eigenvalues.  Jacobi's method
# is a fixed sequence of plane rotations, each from ``+ − × ÷ sqrt`` (the rotation's tangent
# ``t = sgn(θ) / (|θ| + sqrt(θ² + 1))``: no trigonometry), with a stopping rule judged per element
# of the stack: the same bits on every CPU, and an element's result does not depend on the rest
# of the stack (a further sweep over a converged element rotates by exactly the identity).

_JACOBI_SWEEPS = 12  # 3×3: quadratic convergence, 4 or 5 sweeps in practice
_SVD_SWEEPS = 30  # one-sided, ≤ 8 columns: 6 to 8 sweeps in practice
_HUGE_ANGLE = 2.0 ** 500  # beyond, θ² would overflow: t = 1 / (2θ) to working accuracy
_add = np.add.reduce  # np.sum without its wrapper (called in the inner loop)


def _power_of_two_scale(X, axes):
    """``(X 2^-k, k)`` with the largest ``|entry|`` over ``axes`` in [0.5, 1) (exact), so that
    squares and products neither overflow nor underflow whatever the units (0 for a zero or
    non-finite element)."""
    big = np.max(np.abs(X), axis=axes)
    shift = np.where(np.isfinite(big) & (big > 0), np.frexp(big)[1], 0)
    return np.ldexp(X, -np.expand_dims(shift, axes)), shift


def _rotation_tangent(theta):
    """The smaller root ``t`` of ``t² + 2θt − 1 = 0`` (``sgn(0) = +1``): the tangent of the
    rotation (of at most 45°) that annihilates an off-diagonal entry."""
    big = np.abs(theta) > _HUGE_ANGLE
    safe = np.where(big, 1.0, theta)
    sign = np.where(np.signbit(safe), -1.0, 1.0)
    return np.where(big, 0.5 / theta, sign / (np.abs(safe) + np.sqrt(safe * safe + 1.0)))


@_quiet
def eigh3(S, sweeps=_JACOBI_SWEEPS):
    """Eigenvalues (ascending) and orthonormal eigenvectors (columns) of symmetric 3×3 stacks.

    Cyclic Jacobi (pairs (1, 2), (1, 3), (2, 3)) on the lower triangle, as ``numpy.linalg.eigh``
    reads it, in units where the largest entry is in [0.5, 1) (a power of two: exact).  An
    off-diagonal entry is set to zero without a rotation when it is below ``u·sqrt(|a_pp a_qq|)``
    (the eigenvalues then keep their relative accuracy) or below ``u²`` of the largest entry;
    each element stops when a whole sweep finds nothing to rotate.  Accurate to a few units of
    roundoff of the largest ``|λ|``; repeated eigenvalues give an orthonormal basis of their
    space.

    Parameters
    ----------
    S : array_like, shape (..., 3, 3)
        Symmetric matrices (only the lower triangle is read).
    sweeps : int, optional
        Most Jacobi sweeps (4 or 5 suffice in practice).

    Returns
    -------
    w : ndarray, shape (..., 3)
        Eigenvalues, ascending; NaN for non-finite input.
    V : ndarray, shape (..., 3, 3)
        Orthonormal eigenvectors as columns: ``S V = V diag(w)``.

    Examples
    --------
    >>> w, V = eigh3(np.array([[2.0, 1, 0], [1, 2, 0], [0, 0, 5]]))
    >>> [round(float(x), 12) for x in w], V.shape
    ([1.0, 3.0, 5.0], (3, 3))
    """
    S = np.asarray(S, float)
    A, shift = _power_of_two_scale(S, (-1, -2))
    d = [A[..., 0, 0], A[..., 1, 1], A[..., 2, 2]]
    off = {(0, 1): A[..., 1, 0], (0, 2): A[..., 2, 0], (1, 2): A[..., 2, 1]}
    one, zero = np.ones(shift.shape), np.zeros(shift.shape)
    V = [[one if r == c else zero for c in range(3)] for r in range(3)]  # V[row][column]
    for _ in range(sweeps):
        busy = np.zeros(shift.shape, bool)
        for p, q in ((0, 1), (0, 2), (1, 2)):
            apq = off[p, q]
            negligible = ((np.abs(apq) <= U * np.sqrt(np.abs(d[p])) * np.sqrt(np.abs(d[q])))
                          | (np.abs(apq) <= U * U))
            rotate = ~negligible
            busy |= rotate
            t = np.where(rotate, _rotation_tangent((d[q] - d[p]) / np.where(rotate, 2.0 * apq, 1.0)), 0.0)
            c = 1.0 / np.sqrt(t * t + 1.0)
            s = t * c
            tau = s / (1.0 + c)
            tapq = np.where(rotate, t * apq, 0.0)
            d[p], d[q] = d[p] - tapq, d[q] + tapq
            off[p, q] = apq * 0.0  # annihilated, or negligible: zero (NaN stays NaN)
            r = 3 - p - q
            rp, rq = tuple(sorted((r, p))), tuple(sorted((r, q)))
            arp, arq = off[rp], off[rq]
            off[rp], off[rq] = arp - s * (arq + tau * arp), arq + s * (arp - tau * arq)
            for row in range(3):
                vp, vq = V[row][p], V[row][q]
                V[row][p], V[row][q] = vp - s * (vq + tau * vp), vq + s * (vp - tau * vq)
        if not busy.any():
            break
    w = np.stack(d, axis=-1)
    vectors = np.stack([np.stack(V[row], axis=-1) for row in range(3)], axis=-2)
    order = np.argsort(w, axis=-1, kind="stable")
    w = np.take_along_axis(w, order, axis=-1)
    vectors = np.take_along_axis(vectors, order[..., None, :], axis=-1)
    return np.ldexp(w, shift[..., None]), vectors


@_quiet
def svd_jacobi(A, sweeps=_SVD_SWEEPS):
    """Singular value decomposition of small stacks by one-sided Jacobi.

    Plane rotations of pairs of columns (Hestenes 1958), in cyclic order, until every pair is
    orthogonal to working accuracy (``|aᵢᵀaⱼ| ≤ u |aᵢ| |aⱼ|``, judged per element of the stack).
    Small singular values are found to high relative accuracy (Demmel & Veselić 1992); no LAPACK
    call.

    Parameters
    ----------
    A : array_like, shape (..., m, n)
        Small matrices (the verifier's have ``n ≤ 8``).
    sweeps : int, optional
        Most sweeps over all column pairs (6 to 8 suffice in practice).

    Returns
    -------
    U : ndarray, shape (..., m, n)
        ``A V = U diag(s)``; the columns of ``U`` are unit vectors where ``s > 0`` and zero where
        ``s = 0``.
    s : ndarray, shape (..., n)
        Singular values, descending.  For ``n > m`` the last ``n − m`` are (numerically) zero and
        their columns of ``V`` span the null space of ``A``.
    V : ndarray, shape (..., n, n)
        Orthogonal.

    Examples
    --------
    >>> U, s, V = svd_jacobi(np.array([[3.0, 0.0], [0.0, -4.0], [0.0, 0.0]]))
    >>> s.tolist(), U.shape, V.shape
    ([4.0, 3.0], (3, 2), (2, 2))
    """
    A = np.asarray(A, float)
    A, shift = _power_of_two_scale(A, (-1, -2))
    n = A.shape[-1]
    X = np.ascontiguousarray(np.swapaxes(A, -1, -2))  # (..., n, m): row j is column j of A
    Vt = np.array(np.broadcast_to(np.eye(n), shift.shape + (n, n)))  # row j: column j of V
    for _ in range(sweeps):
        busy = np.zeros(shift.shape, bool)
        for i in range(n - 1):
            for j in range(i + 1, n):
                ai, aj = X[..., i, :], X[..., j, :]
                # sums over m ≤ 8 entries, left to right (numpy's pairwise sum below 8 terms)
                alpha, beta, gamma = _add(ai * ai, axis=-1), _add(aj * aj, axis=-1), _add(ai * aj, axis=-1)
                rotate = np.abs(gamma) > U * np.sqrt(alpha) * np.sqrt(beta)
                if not rotate.any():
                    continue
                busy |= rotate
                zeta = (beta - alpha) / np.where(rotate, 2.0 * gamma, 1.0)
                t = np.where(rotate, _rotation_tangent(zeta), 0.0)
                c = 1.0 / np.sqrt(t * t + 1.0)
                s = (t * c)[..., None]
                c = c[..., None]
                X[..., i, :], X[..., j, :] = c * ai - s * aj, s * ai + c * aj
                vi, vj = Vt[..., i, :], Vt[..., j, :]
                Vt[..., i, :], Vt[..., j, :] = c * vi - s * vj, s * vi + c * vj
        if not busy.any():
            break
    sv = np.sqrt(_add(X * X, axis=-1))
    order = np.argsort(-sv, axis=-1, kind="stable")
    sv = np.take_along_axis(sv, order, axis=-1)
    B = np.swapaxes(np.take_along_axis(X, order[..., :, None], axis=-2), -1, -2)
    Vm = np.swapaxes(np.take_along_axis(Vt, order[..., :, None], axis=-2), -1, -2)
    Um = np.where(sv[..., None, :] > 0, B / np.where(sv > 0, sv, 1.0)[..., None, :], 0.0)
    return Um, np.ldexp(sv, shift[..., None]), Vm


def numerical_rank(A, rtol, svd=None):
    """The number of singular values of ``A`` above ``rtol`` times the largest (:func:`svd_jacobi`).

    Parameters
    ----------
    A : array_like, shape (..., m, n)
        Small matrices.
    rtol : float
        Relative threshold on the singular values.
    svd : tuple of ndarray, optional
        ``(U, s, V)``, :func:`svd_jacobi` of ``A`` if already computed (``A`` is then not read).

    Returns
    -------
    ndarray of int, shape (...)
        The numerical ranks.

    Examples
    --------
    >>> int(numerical_rank(np.array([[1.0, 2.0], [2.0, 4.0]]), 1e-12))
    1
    """
    _, s, _ = svd_jacobi(A) if svd is None else svd
    return np.sum(s > rtol * s[..., :1], axis=-1)


@_quiet
def lstsq_min_norm(A, b, rcond=None, svd=None):
    """The minimum-norm least-squares solution of ``A x ≈ b`` for small stacks.

    Singular values up to ``rcond`` times the largest are taken as zero (``numpy.linalg.lstsq``'s
    rule): ``x = Σ_{sⱼ kept} (uⱼᵀb / sⱼ) vⱼ`` from :func:`svd_jacobi`, summed in a fixed order.

    Parameters
    ----------
    A : array_like, shape (..., m, n)
        Small matrices, of any rank.
    b : array_like, shape (..., m)
        Right-hand sides.
    rcond : float, optional
        Relative cut-off on the singular values; None: ``u·2·max(m, n)`` (numpy's machine epsilon
        times ``max(m, n)``).
    svd : tuple of ndarray, optional
        ``(U, s, V)``, :func:`svd_jacobi` of ``A`` if already computed.

    Returns
    -------
    ndarray, shape (..., n)
        The minimum-norm least-squares solutions.

    Examples
    --------
    >>> lstsq_min_norm(np.array([[1.0, 1.0], [1.0, 1.0]]), np.array([2.0, 2.0])).round(12).tolist()
    [1.0, 1.0]
    """
    A, b = np.asarray(A, float), np.asarray(b, float)
    m, n = A.shape[-2:]
    rcond = 2.0 * U * max(m, n) if rcond is None else rcond
    Um, s, Vm = svd_jacobi(A) if svd is None else svd
    keep = s > rcond * s[..., :1]
    coef = np.where(keep, dot(np.swapaxes(Um, -1, -2), b[..., None, :]) / np.where(keep, s, 1.0), 0.0)
    return matvec(Vm, coef)
