"""Eigen-decomposition and singular values of small stacks by Jacobi rotations, portable.

The verifier's diagnosis (rank of the design matrix, minimum-norm and minimax values, the normal
of the realizable set) needs full decompositions, not only the extreme eigenvalues of
:mod:`linalg3`.  Jacobi's method is a fixed sequence of plane rotations, each from ``+ − × ÷ sqrt``
(the rotation's tangent ``t = sgn(θ) / (|θ| + sqrt(θ² + 1))``: no trigonometry), with a stopping
rule judged per element of the stack: the same bits on every CPU (README, "Same bits on every
machine"), and an element's result does not depend on the rest of the stack (a further sweep over
a converged element rotates by exactly the identity).
"""
from __future__ import annotations

import math

import numpy as np

from compliance_synth.numerics.linalg3 import U, dot, matvec, power_of_two_scale, quiet

__all__ = ["eigh3", "eigh_jacobi", "svd_jacobi", "numerical_rank", "lstsq_min_norm"]

_JACOBI_SWEEPS = 12  # 3×3: quadratic convergence, 4 or 5 sweeps in practice
_SVD_SWEEPS = 30  # one-sided, ≤ 8 columns: 6 to 8 sweeps in practice
_EIGH_SWEEPS = 30  # two-sided, n ≤ 12: 6 to 9 sweeps in practice
_HUGE_ANGLE = 2.0 ** 500  # beyond, θ² would overflow: t = 1 / (2θ) to working accuracy
_add = np.add.reduce  # np.sum without its wrapper (called in the inner loop)


def _rotation_tangent(theta):
    """The smaller root ``t`` of ``t² + 2θt − 1 = 0`` (``sgn(0) = +1``): the tangent of the
    rotation (of at most 45°) that annihilates an off-diagonal entry."""
    big = np.abs(theta) > _HUGE_ANGLE
    safe = np.where(big, 1.0, theta)
    sign = np.where(np.signbit(safe), -1.0, 1.0)
    return np.where(big, 0.5 / theta, sign / (np.abs(safe) + np.sqrt(safe * safe + 1.0)))


def _rotation_tangent_one(theta):
    """:func:`_rotation_tangent` of one Python float: the same IEEE operations, without numpy's
    per-call cost (the scalar Jacobi path calls it once a rotation)."""
    if abs(theta) > _HUGE_ANGLE:
        return 0.5 / theta
    sign = -1.0 if math.copysign(1.0, theta) < 0 else 1.0
    return sign / (abs(theta) + math.sqrt(theta * theta + 1.0))


@quiet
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
    A, shift = power_of_two_scale(S, (-1, -2))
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


@quiet
def eigh_jacobi(S, sweeps=_EIGH_SWEEPS, vectors=True):
    """Eigenvalues (ascending) and orthonormal eigenvectors of small symmetric n×n stacks.

    :func:`eigh3`'s cyclic Jacobi method for any small n: the
    pairs (p, q), p < q, row by row, each rotation the same ``+ − × ÷ sqrt`` of
    :func:`_rotation_tangent`, applied to whole rows and columns of the stack; an off-diagonal
    entry below ``u·sqrt(|a_pp a_qq|)`` or ``u²`` (of the largest entry, scaled to [0.5, 1)) is set
    to zero without a rotation, and an element stops when a sweep finds nothing to rotate (a
    further sweep over it is exactly the identity).  The same bits on every CPU.

    Parameters
    ----------
    S : array_like, shape (..., n, n)
        Symmetric matrices (the lower triangle is read; the upper is taken as its mirror).
    sweeps : int, optional
    vectors : bool, optional
        False: the eigenvalues only (the same bits; V is None), a quarter of the work less.

    Returns
    -------
    w : ndarray, shape (..., n)
        Eigenvalues, ascending.
    V : ndarray, shape (..., n, n)
        Orthonormal eigenvectors as columns (None without ``vectors``).

    Examples
    --------
    >>> w, V = eigh_jacobi(np.diag([3.0, 1.0, 2.0, 5.0, 4.0, 0.0]))
    >>> w.tolist()
    [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]
    """
    S = np.asarray(S, float)
    n = S.shape[-1]
    A, shift = power_of_two_scale(S, (-1, -2))
    if A.ndim == 2:
        return _eigh_jacobi_one(A, int(shift), sweeps, vectors)
    lower = np.tril(np.ones((n, n), bool), -1)
    A = np.where(lower, A, np.swapaxes(A, -1, -2))  # the lower triangle, mirrored
    A = np.array(A)
    V = np.array(np.broadcast_to(np.eye(n), A.shape))
    for _ in range(sweeps):
        busy = np.zeros(shift.shape, bool)
        for p in range(n - 1):
            for q in range(p + 1, n):
                apq, app, aqq = A[..., p, q].copy(), A[..., p, p].copy(), A[..., q, q].copy()
                negligible = ((np.abs(apq) <= U * np.sqrt(np.abs(app)) * np.sqrt(np.abs(aqq)))
                              | (np.abs(apq) <= U * U))
                rotate = ~negligible
                if not rotate.any():
                    A[..., p, q] = A[..., q, p] = apq * 0.0
                    continue
                busy |= rotate
                t = np.where(rotate, _rotation_tangent((aqq - app) / np.where(rotate, 2.0 * apq, 1.0)), 0.0)
                c = 1.0 / np.sqrt(t * t + 1.0)
                s = t * c
                tau = (s / (1.0 + c))[..., None]
                s = s[..., None]
                tapq = np.where(rotate, t * apq, 0.0)
                rp, rq = A[..., p, :].copy(), A[..., q, :].copy()
                A[..., p, :], A[..., q, :] = rp - s * (rq + tau * rp), rq + s * (rp - tau * rq)
                cp, cq = A[..., :, p].copy(), A[..., :, q].copy()
                A[..., :, p], A[..., :, q] = cp - s * (cq + tau * cp), cq + s * (cp - tau * cq)
                A[..., p, p], A[..., q, q] = app - tapq, aqq + tapq
                A[..., p, q] = A[..., q, p] = apq * 0.0  # annihilated, or negligible (NaN stays NaN)
                if vectors:
                    vp, vq = V[..., :, p].copy(), V[..., :, q].copy()
                    V[..., :, p], V[..., :, q] = vp - s * (vq + tau * vp), vq + s * (vp - tau * vq)
        if not busy.any():
            break
    w = np.diagonal(A, axis1=-2, axis2=-1).copy()
    order = np.argsort(w, axis=-1, kind="stable")
    w = np.take_along_axis(w, order, axis=-1)
    V = np.take_along_axis(V, order[..., None, :], axis=-1) if vectors else None
    return np.ldexp(w, shift[..., None]), V


def _eigh_jacobi_one(A, shift, sweeps, vectors=True):
    """:func:`eigh_jacobi` of one matrix (scaled), in Python floats: the same operations in the same
    order as the stacked path (IEEE double either way), without numpy's per-call cost."""
    n = A.shape[-1]
    a = [[float(A[max(i, j), min(i, j)]) for j in range(n)] for i in range(n)]
    v = [[1.0 if i == j else 0.0 for j in range(n)] for i in range(n)]
    for _ in range(sweeps):
        busy = False
        for p in range(n - 1):
            for q in range(p + 1, n):
                apq, app, aqq = a[p][q], a[p][p], a[q][q]
                if (abs(apq) <= U * math.sqrt(abs(app)) * math.sqrt(abs(aqq))) or abs(apq) <= U * U \
                        or not math.isfinite(apq):
                    a[p][q] = a[q][p] = apq * 0.0
                    continue
                busy = True
                t = _rotation_tangent_one((aqq - app) / (2.0 * apq))
                c = 1.0 / math.sqrt(t * t + 1.0)
                s = t * c
                tau = s / (1.0 + c)
                tapq = t * apq
                rp, rq = a[p], a[q]
                a[p] = [x - s * (y + tau * x) for x, y in zip(rp, rq)]
                a[q] = [y + s * (x - tau * y) for x, y in zip(rp, rq)]
                for row in a:
                    x, y = row[p], row[q]
                    row[p], row[q] = x - s * (y + tau * x), y + s * (x - tau * y)
                a[p][p], a[q][q] = app - tapq, aqq + tapq
                a[p][q] = a[q][p] = apq * 0.0
                if not vectors:
                    continue
                for row in v:
                    x, y = row[p], row[q]
                    row[p], row[q] = x - s * (y + tau * x), y + s * (x - tau * y)
        if not busy:
            break
    w = np.array([a[i][i] for i in range(n)])
    order = np.argsort(w, kind="stable")
    return np.ldexp(w[order], shift), (np.array(v)[:, order] if vectors else None)


@quiet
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
    A, shift = power_of_two_scale(A, (-1, -2))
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


@quiet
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
