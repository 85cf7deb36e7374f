"""Realization conditions and component values, once for both mechanisms (Secs. 3, 4).

Everything here works on homogeneous elements ``E`` of shape ``(..., 5, 3)`` (joint twists
of a serial mechanism or spring wrenches of a parallel one) and the matrix ``M`` they
decompose (``C`` or ``K``): ``M = Σ v_i e_i e_iᵀ`` (Eqs. 8, 10, 14, 49).  The co-element
``f_ij = e_i × e_j`` is the line through two joints (Eq. 13) or the point where two axes
meet (Eq. 22).  For a permutation ``(i, j, p, q, r)``

    v_r = (f_ijᵀ M f_pq) / ((f_ijᵀ e_r)(f_pqᵀ e_r))               (Eq. 25 / Eq. 26)

is the value of element ``r`` *at the scale of* ``e_r``; the equality of two such ratios for
different pairings is the realization equality (Eq. 20 / Eq. 23), and their signs the
inequalities (Eq. 21 / Eq. 24).  Differences to the paper: the ratios are written scale-free
(any scaling of ``f_ij`` cancels), so no unit normalization is needed.

The examples use the paper's Sec. 6.1: its compliance ``C`` and five joints ``E``.
"""
from __future__ import annotations

import functools
import itertools

import numpy as np

from compliance_synth.numerics.linalg3 import cholesky3, lstsq_columns, nonnegative_least_squares, solve_lower3

__all__ = [
    "PAIRINGS",
    "TRIPLES",
    "triples",
    "co_elements",
    "pairing_terms",
    "values_by_solve",
    "whitened_deviation",
    "whitened_residual",
    "values_and_residual",
    "triple_dets",
    "degeneracy",
    "leverages",
    "sym_vec",
    "sym_unvec",
    "design_matrix",
    "nonnegative_values",
]

@functools.lru_cache(maxsize=None)
def triples(n: int = 5):
    """Index triples ``(i, j, k)``, ``i < j < k``, of ``n`` components in lexicographic order.

    Parameters
    ----------
    n : int
        The number of components (cached per ``n``).

    Returns
    -------
    ndarray of int, shape (C(n, 3), 3)
        Read-only; :data:`TRIPLES` is ``triples(5)``.

    Examples
    --------
    >>> triples(4).tolist()
    [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]]
    """
    t = np.array(list(itertools.combinations(range(n), 3))).reshape(-1, 3)
    t.setflags(write=False)
    return t


TRIPLES = triples(5)


def _pairings():
    """For each r, the three ways to split the other four indices into two pairs."""
    rows = []
    for r in range(5):
        i, j, p, q = [k for k in range(5) if k != r]
        rows.append([(i, j, p, q), (i, p, j, q), (i, q, j, p)])
    return np.array(rows)  # (5, 3, 4)


PAIRINGS = _pairings()


def co_elements(E):
    """All joins ``f_ij = e_i × e_j`` (Eqs. 13, 22): lines through two joints, points where two
    axes meet.

    Parameters
    ----------
    E : ndarray, shape (..., n, 3)
        Homogeneous elements.

    Returns
    -------
    ndarray, shape (..., n, n, 3)
        ``[..., i, j, :]`` is ``e_i × e_j`` (zero on the diagonal, ``f_ji = −f_ij``).

    Examples
    --------
    >>> from compliance_synth.geometry.screws import twist_from_point
    >>> C = np.array([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])
    >>> E = twist_from_point([[-2, -2], [-0.5, -0.5], [1, -0.5], [1, -52 / 17], [2, -2]])
    >>> co_elements(E).shape
    (5, 5, 3)
    """
    return np.cross(E[..., :, None, :], E[..., None, :, :])


def pairing_terms(M, E):
    """The parts of every Eq. 25/26 ratio: ``v_r = num / (d_a d_b)`` with ``num = f_aᵀ M f_b``,
    ``d_a = f_aᵀ e_r``, ``d_b = f_bᵀ e_r`` for ``f_a = f_ij``, ``f_b = f_pq`` (the three pairings
    of the other four elements, :data:`PAIRINGS`).

    Parameters
    ----------
    M : array_like, shape (..., 3, 3)
        The target (C for joint twists, K for spring wrenches), in the frame of ``E``.
    E : array_like, shape (..., 5, 3)
        Five homogeneous elements; broadcast against ``M``.

    Returns
    -------
    values : ndarray, shape (..., 5, 3)
        ``v_r`` by each of the three pairings (equal for a realizing set, Eq. 20 / Eq. 23); inf
        or NaN where a pairing is 0/0, without a floating-point warning.
    f_a, f_b : ndarray, shape (..., 5, 3, 3)
        The two co-elements of each pairing.
    d_a, d_b : ndarray, shape (..., 5, 3)
        Their incidences with ``e_r``.

    Examples
    --------
    >>> from compliance_synth.geometry.screws import twist_from_point
    >>> C = np.array([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])
    >>> E = twist_from_point([[-2, -2], [-0.5, -0.5], [1, -0.5], [1, -52 / 17], [2, -2]])
    >>> values = pairing_terms(C, E)[0]
    >>> values.shape, values[2].round(7).tolist()
    ((5, 3), [0.1667433, 0.1667433, 0.1667433])
    """
    M = np.asarray(M, float)
    E = np.asarray(E, float)
    F = co_elements(E)
    P = PAIRINGS
    f_a = F[..., P[..., 0], P[..., 1], :]  # (..., 5, 3, 3)
    f_b = F[..., P[..., 2], P[..., 3], :]
    e_r = E[..., np.arange(5)[:, None], :]  # (..., 5, 1, 3)
    num = np.einsum("...i,...ij,...j->...", f_a, M[..., None, None, :, :], f_b)
    d_a = np.einsum("...i,...i->...", f_a, e_r)
    d_b = np.einsum("...i,...i->...", f_b, e_r)
    with np.errstate(divide="ignore", invalid="ignore"):
        values = num / (d_a * d_b)
    return values, f_a, f_b, d_a, d_b


def _whiten(M, E):
    """``u_i = L⁻¹ e_i`` with ``M = L Lᵀ`` (closed-form 3×3 Cholesky and forward substitution)."""
    return solve_lower3(cholesky3(M)[..., None, :, :], E)


def values_by_solve(M, E):
    """Least-squares values: minimise ``‖L⁻¹(Σ v_i e_i e_iᵀ − M)L⁻ᵀ‖_F`` (``M = L Lᵀ``).

    Meant for ``M`` in the whitened frame (well conditioned).  Exact whenever the elements
    realize ``M`` (Eq. 8 / Eq. 10), and defined even where some Eq. 25/26 pairings are 0/0 (a
    degenerate configuration whose 6×5 system still has full column rank, like the paper's
    Sec. 6.2).

    Parameters
    ----------
    M : array_like, shape (..., 3, 3)
        Symmetric positive definite target.
    E : array_like, shape (..., n, 3)
        Homogeneous elements (``n ≤ 6``); broadcast against ``M``.

    Returns
    -------
    ndarray, shape (..., n)
        The values at the scale of each ``e_i``; non-finite for a singular system (never an
        exception).

    Examples
    --------
    >>> from compliance_synth.geometry.screws import twist_from_point
    >>> C = np.array([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])
    >>> E = twist_from_point([[-2, -2], [-0.5, -0.5], [1, -0.5], [1, -52 / 17], [2, -2]])
    >>> values_by_solve(C, E).round(7).tolist()
    [0.0022222, 0.0088889, 0.1667433, 0.0221456, 0.08]
    """
    return _values_from_whitened(_whiten(np.asarray(M, float), np.asarray(E, float)))


_IU = np.triu_indices(3)
_WEIGHT = np.where(_IU[0] == _IU[1], 1.0, np.sqrt(2.0))


@functools.lru_cache(maxsize=None)
def _upper(size):
    """The upper triangle's indices of a ``size × size`` matrix (row by row) and their weights (1 on
    the diagonal, √2 off it); 3: :data:`_IU`, :data:`_WEIGHT`."""
    if size == 3:
        return _IU, _WEIGHT
    iu = np.triu_indices(size)
    return iu, np.where(iu[0] == iu[1], 1.0, np.sqrt(2.0))


def sym_vec(X):
    """Isometric vectorization of symmetric matrices (3×3 here; any size, the 6×6 refit's too): the
    upper triangle row by row, off-diagonal entries times √2, so the Frobenius norm is the
    Euclidean norm.

    Parameters
    ----------
    X : ndarray, shape (..., r, r)
        Symmetric matrices (only the upper triangle is read).

    Returns
    -------
    ndarray, shape (..., r (r + 1) / 2)
        ``X00, √2 X01, √2 X02, X11, √2 X12, X22`` for r = 3.

    Examples
    --------
    >>> sym_vec(np.array([[1.0, 2.0, 3.0], [2.0, 4.0, 5.0], [3.0, 5.0, 6.0]])).round(6).tolist()
    [1.0, 2.828427, 4.242641, 4.0, 7.071068, 6.0]
    >>> sym_vec(np.array([[1.0, 2.0], [2.0, 4.0]])).round(6).tolist()
    [1.0, 2.828427, 4.0]
    """
    iu, weight = _upper(X.shape[-1])
    return X[..., iu[0], iu[1]] * weight


def sym_unvec(y):
    """Inverse of :func:`sym_vec`.

    Parameters
    ----------
    y : ndarray, shape (..., 6)

    Returns
    -------
    ndarray, shape (..., 3, 3)
        The symmetric matrices.

    Examples
    --------
    >>> X = np.array([[1.0, 2.0, 3.0], [2.0, 4.0, 5.0], [3.0, 5.0, 6.0]])
    >>> bool(np.allclose(sym_unvec(sym_vec(X)), X, rtol=1e-15))
    True
    """
    X = np.zeros(y.shape[:-1] + (3, 3))
    X[..., _IU[0], _IU[1]] = y / _WEIGHT
    X[..., _IU[1], _IU[0]] = y / _WEIGHT
    return X


def design_matrix(U):
    """Eq. 8 / Eq. 10 as a linear system in the values: the matrix whose columns are
    ``sym_vec(u_i u_iᵀ)``, so that ``design_matrix(U) @ v == sym_vec(Σ v_i u_i u_iᵀ)``.

    Parameters
    ----------
    U : ndarray, shape (..., n, r)
        Elements (in the whitened frame where it is used; r = 3, or the 6×6 refit's r ≤ 6).

    Returns
    -------
    ndarray, shape (..., r (r + 1) / 2, n)

    Examples
    --------
    >>> from compliance_synth.geometry.screws import twist_from_point
    >>> C = np.array([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])
    >>> E = twist_from_point([[-2, -2], [-0.5, -0.5], [1, -0.5], [1, -52 / 17], [2, -2]])
    >>> design_matrix(E).shape
    (6, 5)
    """
    iu, weight = _upper(U.shape[-1])
    return np.swapaxes(U[..., :, iu[0]] * U[..., :, iu[1]] * weight, -1, -2)


def nonnegative_values(U):
    """The values ``v ≥ 0`` that minimize ``‖Σ vᵢ uᵢuᵢᵀ − I‖_F`` for whitened elements ``U`` (the
    target made the identity): non-negative least squares
    (:func:`~compliance_synth.numerics.linalg3.nonnegative_least_squares`, elementwise: the same bits
    on every CPU) on the columns ``sym_vec(ûᵢûᵢᵀ)`` of the elements scaled to norm 1, then back to
    ``uᵢ`` (``vᵢ = v̂ᵢ / |uᵢ|²``).  One algebra for the planar ``--refit`` (r = 3) and the 6×6
    refit (r ≤ 6).

    Parameters
    ----------
    U : ndarray, shape (n, r)
        The elements in the whitened frame (not necessarily of norm 1).

    Returns
    -------
    ndarray, shape (n,)
        The values; non-finite where an element is 0 or its coordinates leave the float range.

    Examples
    --------
    >>> nonnegative_values(np.array([[2.0, 0.0], [0.0, 1.0], [1.0, 1.0]])).tolist()
    [0.25, 1.0, 0.0]
    """
    col = np.sum(U * U, axis=-1)  # |uᵢ|²
    return nonnegative_least_squares(design_matrix(U) / col, sym_vec(np.eye(U.shape[-1]))) / col


def _values_from_whitened(U):
    Phi = design_matrix(U)  # (..., 6, 5)
    rhs = np.broadcast_to(sym_vec(np.eye(3)), Phi.shape[:-1])
    return lstsq_columns(Phi, rhs)  # a singular candidate gives non-finite values, never an exception


def whitened_residual(M, E, v):
    """``‖L⁻¹(Σ v_i e_i e_iᵀ − M)L⁻ᵀ‖_F`` in double (``M = L Lᵀ``).

    The Frobenius norm is an upper bound of the 2-norm that ε is (at most √3 times it), so a
    candidate passing it passes ε; cheaper than an eigenvalue problem and free of LAPACK.  Use
    the exact ε of :func:`accuracy.exact_error` for verdicts.

    Parameters
    ----------
    M : array_like, shape (..., 3, 3)
        Symmetric positive definite target.
    E : array_like, shape (..., n, 3)
        Elements; broadcast against ``M``.
    v : ndarray, shape (..., n)
        Their values.

    Returns
    -------
    ndarray, shape (...)
        The residual; inf where it is not finite (a singular candidate, to be discarded).

    Examples
    --------
    >>> from compliance_synth.geometry.screws import twist_from_point
    >>> C = np.array([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])
    >>> E = twist_from_point([[-2, -2], [-0.5, -0.5], [1, -0.5], [1, -52 / 17], [2, -2]])
    >>> bool(whitened_residual(C, E, values_by_solve(C, E)) < 1e-12)
    True
    """
    return _residual_from_whitened(_whiten(np.asarray(M, float), np.asarray(E, float)), v)


def whitened_deviation(U, v):
    """``Σ v_i u_i u_iᵀ − I``: the achieved matrix minus the target in the frame where the target
    is the identity.

    ε in double is a norm of it: its 2-norm is the ε of ``docs/definitions.md`` (the verifier's
    diagnosis), its Frobenius norm the engine's cheaper bound (:func:`whitened_residual`).

    Parameters
    ----------
    U : ndarray, shape (..., n, 3)
        The whitened elements ``u_i = L⁻¹ e_i``.
    v : ndarray, shape (..., n)
        The values on them.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        Symmetric.

    Examples
    --------
    >>> whitened_deviation(np.eye(3)[[0, 1, 2, 0, 1]], np.array([1.0, 1.0, 2.0, 0.0, 0.0])).diagonal().tolist()
    [0.0, 0.0, 1.0]
    """
    return np.einsum("...k,...ki,...kj->...ij", v, U, U) - np.eye(3)


def _residual_from_whitened(U, v):
    S = whitened_deviation(U, v)
    with np.errstate(invalid="ignore", over="ignore"):
        frobenius = np.sqrt(np.einsum("...ij,...ij->...", S, S))
    return np.where(np.isfinite(frobenius), frobenius, np.inf)  # a singular candidate: discarded


def values_and_residual(M, E):
    """:func:`values_by_solve` and the :func:`whitened_residual` of those values, whitening once.

    Parameters
    ----------
    M : array_like, shape (..., 3, 3)
        Symmetric positive definite target.
    E : array_like, shape (..., n, 3)
        Elements; broadcast against ``M``.

    Returns
    -------
    v : ndarray, shape (..., n)
        Least-squares values.
    residual : ndarray, shape (...)
        Their whitened Frobenius residual (inf where not finite).

    Examples
    --------
    >>> from compliance_synth.geometry.screws import twist_from_point
    >>> C = np.array([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])
    >>> E = twist_from_point([[-2, -2], [-0.5, -0.5], [1, -0.5], [1, -52 / 17], [2, -2]])
    >>> v, residual = values_and_residual(C, E)
    >>> v.round(4).tolist(), bool(residual < 1e-12)
    ([0.0022, 0.0089, 0.1667, 0.0221, 0.08], True)
    """
    U = _whiten(np.asarray(M, float), np.asarray(E, float))
    v = _values_from_whitened(U)
    return v, _residual_from_whitened(U, v)


def triple_dets(E_unit):
    """``|det[e_i e_j e_k]|`` for every triple of the elements, in the order of :func:`triples`.

    Expanded along the first vector of each triple with the 2×2 minors of the other two,
    on component arrays (cheaper than gathering ten 3×3 matrices per candidate).

    Parameters
    ----------
    E_unit : ndarray, shape (..., n, 3)
        Elements (unit screws where the determinants are compared).

    Returns
    -------
    ndarray, shape (..., C(n, 3))
        Ten determinants for five components.

    Examples
    --------
    >>> from compliance_synth.geometry.screws import twist_from_point
    >>> C = np.array([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])
    >>> E = twist_from_point([[-2, -2], [-0.5, -0.5], [1, -0.5], [1, -52 / 17], [2, -2]])
    >>> triple_dets(E).shape
    (10,)
    """
    x, y, z = E_unit[..., 0], E_unit[..., 1], E_unit[..., 2]
    t = triples(E_unit.shape[-2])
    i, j, k = t[:, 0], t[:, 1], t[:, 2]
    xj, yj, zj, xk, yk, zk = x[..., j], y[..., j], z[..., j], x[..., k], y[..., k], z[..., k]
    det = x[..., i] * (yj * zk - zj * yk) - y[..., i] * (xj * zk - zj * xk) + z[..., i] * (xj * yk - yj * xk)
    return np.abs(det)


def degeneracy(E_unit):
    """Smallest ``|det[e_i e_j e_k]|`` over the triples of unit elements (``docs/definitions.md``).

    Pass unit elements of the whitened frame: twice the smallest triangle area in ℓ² for
    joints, or the smallest triple product of unit wrenches in ℓ for springs.  Zero for
    three collinear joints, two coincident joints, three concurrent or parallel axes; a triple
    whose determinant is not finite (a component numerically at infinity) does not count.

    Parameters
    ----------
    E_unit : array_like, shape (..., n, 3)
        Unit elements.

    Returns
    -------
    value : ndarray, shape (...)
        The smallest determinant (inf when none is finite).
    triple_index : ndarray of int, shape (...)
        Its row in :func:`triples` ``(n)``.

    Examples
    --------
    In the paper's frame (not whitened), J1, J2 and J3 span the smallest triangle, of area 1.125:

    >>> from compliance_synth.geometry.screws import twist_from_point
    >>> C = np.array([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])
    >>> E = twist_from_point([[-2, -2], [-0.5, -0.5], [1, -0.5], [1, -52 / 17], [2, -2]])
    >>> value, k = degeneracy(E)
    >>> float(value), TRIPLES[k].tolist()
    (2.25, [0, 1, 2])
    """
    with np.errstate(invalid="ignore", over="ignore"):
        dets = triple_dets(np.asarray(E_unit, float))
    dets = np.where(np.isfinite(dets), dets, np.inf)
    k = np.argmin(dets, axis=-1)
    return np.take_along_axis(dets, k[..., None], axis=-1)[..., 0], k


def leverages(M, E, v):
    """``v_i e_iᵀ M⁻¹ e_i``: each component's share of the behaviour (they sum to 3 when realized).

    Parameters
    ----------
    M : array_like, shape (..., 3, 3)
        Symmetric positive definite target.
    E : array_like, shape (..., n, 3)
        Elements; broadcast against ``M``.
    v : ndarray, shape (..., n)
        Their values.

    Returns
    -------
    ndarray, shape (..., n)
        The leverages (frame- and unit-free; :mod:`quality`'s margin is the smallest).

    Examples
    --------
    >>> from compliance_synth.geometry.screws import twist_from_point
    >>> C = np.array([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])
    >>> E = twist_from_point([[-2, -2], [-0.5, -0.5], [1, -0.5], [1, -52 / 17], [2, -2]])
    >>> lev = leverages(C, E, values_by_solve(C, E))
    >>> lev.round(4).tolist(), round(float(lev.sum()), 9)
    ([0.3422, 0.2889, 0.9171, 0.6518, 0.8], 3.0)
    """
    U = _whiten(np.asarray(M, float), np.asarray(E, float))
    return v * np.einsum("...i,...i->...", U, U)
