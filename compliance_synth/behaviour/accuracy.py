"""Realization error ε, input conditioning γ and the tolerance τ (``docs/definitions.md``).

``ε = ‖L⁻¹ (M̂ − M) L⁻ᵀ‖₂`` for the target ``M = L Lᵀ``: the largest relative deviation of the
achieved ``M̂`` in any direction; invariant under frame, units and any affine map.  For a
target given in the other form (a serial mechanism's compliance against a stiffness target,
or a parallel mechanism's stiffness against a compliance target) ``ε = max |e/(1+e)|`` over the
eigenvalues ``e`` of ``M P − I`` with ``P`` the achieved matrix in its own form.

The difference ``M̂ − M`` (or ``M P − I``) is formed exactly from the floats — every float is
an integer over a power of two, so the sums and products are Python-integer matrices over one
common denominator (:class:`ExactMatrix`) — after an exact congruence by a float translation to
the centre (any congruence leaves ε unchanged); only then is each entry rounded once and the
result whitened in double.
"""
from __future__ import annotations

import math
from fractions import Fraction
from typing import NamedTuple

import numpy as np

from compliance_synth.behaviour.duality import FORMS, LINES, POINTS
from compliance_synth.behaviour.frames import normalization, ordinary, prescaled
from compliance_synth.behaviour.frames import symmetric_part as _sym
from compliance_synth.numerics.linalg3 import (cholesky3, congruence, dot, eigvalsh_extremes3, lower_inverse3, matmul,
                                               sym_norm3)
from compliance_synth.tolerances import TAU_FLOOR

__all__ = ["U", "tolerance", "exact_error", "element_outer_integer", "ExactMatrix",
           "exact_matrix", "weighted_sum_exact", "typed_outer_integer"]

U = 2.0 ** -53  # unit roundoff of IEEE double


def _cholesky_normalized(M, form, n=None):
    """The Cholesky factor ``L`` of ``M`` (lower, positive diagonal) computed through its
    whitened frame, stable for any frame: ``M = F Fᵀ`` with ``F = X⁻¹ chol(X M Xᵀ)``, and ``L``
    is the triangular factor of ``F = L Q``, i.e. ``Lᵀ`` is the R of a QR decomposition of
    ``Fᵀ``, here by modified Gram-Schmidt on the three rows of ``F`` (whose R factor is
    backward stable, as Householder's; Björck & Paige 1992), in closed form over the stack."""
    n = normalization(M, form) if n is None else n
    X_inv = FORMS[form].element_map_inv(n)  # a compliance moves as twists, a stiffness as wrenches
    F = matmul(X_inv, cholesky3(n.whitened))  # n.whitened = X M Xᵀ, computed at the centre
    f0, f1, f2 = F[..., 0, :], F[..., 1, :], F[..., 2, :]
    r00 = np.sqrt(dot(f0, f0))
    q0 = f0 / r00[..., None]
    r01 = dot(q0, f1)
    v1 = f1 - r01[..., None] * q0
    r11 = np.sqrt(dot(v1, v1))
    q1 = v1 / r11[..., None]
    r02 = dot(q0, f2)
    v2 = f2 - r02[..., None] * q0
    r12 = dot(q1, v2)
    v2 = v2 - r12[..., None] * q1
    r22 = np.sqrt(dot(v2, v2))
    L = np.zeros(F.shape)
    L[..., 0, 0], L[..., 1, 0], L[..., 2, 0] = r00, r01, r02
    L[..., 1, 1], L[..., 2, 1], L[..., 2, 2] = r11, r12, r22
    return L


def _conditioning_matrix(M, form, n=None):
    """``G = |L⁻¹| |M| |L⁻ᵀ|`` (symmetric, non-negative), whose 2-norm is γ."""
    M = np.asarray(M, float)
    if not ordinary(M):
        # γ is unchanged by a diagonal congruence and a scalar factor (L → D L cancels in
        # |L⁻¹| |M| |L⁻ᵀ|): compute it in units where the entries are near 1
        M, n = prescaled(M)[0], None
    with np.errstate(all="ignore"):
        Li = np.abs(lower_inverse3(_cholesky_normalized(M, form, n)))
        return _sym(congruence(Li, np.abs(M)))


# the γ below which 100 u γ cannot exceed τ's floor
_GAMMA_FLOOR = TAU_FLOOR / (100.0 * U)


def tolerance(M, form, n=None):
    """``τ = max(1e-9, 100 u γ(M))``: the finest realization judgeable for this spec.

    ``γ(M) = ‖G‖₂`` with ``G = |L⁻¹| |M| |L⁻ᵀ|`` (``M = L Lᵀ``) is the input conditioning:
    rounding the spec's entries to floats changes the behaviour by about ``u γ``.  ``G`` is
    symmetric and non-negative, so its 2-norm is its largest eigenvalue; where the largest row
    sum of ``G`` (an upper bound of it) keeps ``100 u γ`` below the floor, τ is the floor
    exactly and the eigenvalue is not computed.

    Parameters
    ----------
    M : array_like, shape (..., 3, 3)
        Symmetric positive definite targets.
    form : {"compliance", "stiffness"}
        The form of ``M``.
    n : frames.Normalization, optional
        The normalization of ``M`` when already computed (a normalization, not a count).

    Returns
    -------
    ndarray, shape (...)
        τ, at least :data:`~compliance_synth.tolerances.TAU_FLOOR`.

    Examples
    --------
    >>> K = np.array([[6.0, -4.0, 2.0], [-4.0, 12.0, 10.0], [2.0, 10.0, 18.0]])
    >>> float(tolerance(K, "stiffness")), tolerance(np.stack([K, K]), "stiffness").shape
    (1e-09, (2,))
    """
    G = _conditioning_matrix(M, form, n)
    rows = G[..., 0] + G[..., 1] + G[..., 2]
    bound = np.maximum(np.maximum(rows[..., 0], rows[..., 1]), rows[..., 2])
    need = ~(bound <= _GAMMA_FLOOR)  # NaN too: computed (and non-finite) like the rest
    g = np.zeros(bound.shape)
    if np.any(need):
        g[need] = eigvalsh_extremes3(G[need], sides=(1,))
    return np.maximum(TAU_FLOOR, 100.0 * U * g)


class ExactMatrix(NamedTuple):
    """A 3×3 rational matrix ``num / den`` with Python-integer entries (exact, no gcds).

    Attributes
    ----------
    num : list of list of int
        The 3×3 numerators.
    den : int
        The common denominator, positive.

    Examples
    --------
    >>> X = ExactMatrix([[1, 0, 0], [0, 2, 0], [0, 0, 3]], 4)
    >>> X.to_float().diagonal().tolist(), X.fractions()[1][1]
    ([0.25, 0.5, 0.75], Fraction(1, 2))
    """

    num: list
    den: int

    def fractions(self):
        """The entries as fractions, reduced.

        Returns
        -------
        list of list of fractions.Fraction
            3×3.
        """
        return [[Fraction(x, self.den) for x in row] for row in self.num]

    def to_float(self):
        """Each entry correctly rounded to double (int / int true division rounds correctly).

        Returns
        -------
        ndarray, shape (3, 3)
        """
        return np.array([[x / self.den for x in row] for row in self.num])


def dyadic(values):
    """Floats as integers over one power of two: ``(ints, k)`` with ``values[i] = ints[i] / 2**k``.

    Parameters
    ----------
    values : iterable of float
        Finite floats (at least one).

    Returns
    -------
    ints : list of int
    k : int
        The smallest common exponent (``k ≥ 0``).

    Examples
    --------
    >>> dyadic([0.5, 3.0, 0.25])
    ([2, 12, 1], 2)
    """
    parts = [float(x).as_integer_ratio() for x in values]
    k = max(q.bit_length() - 1 for _, q in parts)
    return [p << (k - (q.bit_length() - 1)) for p, q in parts], k


def exact_matrix(M):
    """A float 3×3 matrix as an :class:`ExactMatrix` (exactly: over one power of two).

    Parameters
    ----------
    M : array_like, shape (3, 3)
        Finite floats.

    Returns
    -------
    ExactMatrix

    Examples
    --------
    >>> exact_matrix(0.5 * np.eye(3))
    ExactMatrix(num=[[1, 0, 0], [0, 1, 0], [0, 0, 1]], den=2)
    """
    ints, k = dyadic([x for row in np.asarray(M, float) for x in row])
    return ExactMatrix([ints[0:3], ints[3:6], ints[6:9]], 1 << k)


def _as_exact(A):
    if isinstance(A, ExactMatrix):
        return A
    rows = [[Fraction(x) for x in row] for row in A]  # Fractions (or ints) from a caller
    den = 1
    for row in rows:
        for x in row:
            den = den * x.denominator // math.gcd(den, x.denominator)
    return ExactMatrix([[x.numerator * (den // x.denominator) for x in row] for row in rows], den)


def element_outer_integer(kind_element, e):
    """The outer product ``e eᵀ = W / d`` of a unit element given by the floats written in a file.

    A point is ``e = (x, y)``: its twist ``[y, −x, 1]`` is exact.  A line is
    ``e = (px, py, dx, dy)``: its unit wrench is ``w/|d|`` with ``w = [dx, dy, px dy − py dx]``
    formed exactly, so ``ŵŵᵀ = w wᵀ / (dᵀ d)`` is exact in rationals.

    Parameters
    ----------
    kind_element : duality.POINTS or duality.LINES
    e : array_like, shape (2,) or (4,)
        The written row: ``(x, y)`` or ``(px, py, dx, dy)``.

    Returns
    -------
    W : list of list of int, 3×3
    d : int, positive

    Examples
    --------
    The point (0.5, -1) is ``[-1, -0.5, 1] = [-2, -1, 2] / 2``; the line through (0, 1) along
    (3, 4) is ``[3, 4, -3] / 5``:

    >>> from compliance_synth.behaviour.duality import LINES, POINTS
    >>> element_outer_integer(POINTS, [0.5, -1.0])
    ([[4, 2, -4], [2, 1, -2], [-4, -2, 4]], 4)
    >>> element_outer_integer(LINES, [0.0, 1.0, 3.0, 4.0])
    ([[9, 12, -9], [12, 16, -12], [-9, -12, 9]], 25)
    """
    w, d = _INTEGER_SCREW[kind_element](e)
    return [[a * b for b in w] for a in w], d


def _point_integer(e):
    """A written point: its twist ``[y, −x, 1] · 2^k`` in integers and ``d = 2^(2k)``."""
    (x, y), k = dyadic(e)
    return [y, -x, 1 << k], 1 << (2 * k)


def _line_integer(e):
    """A written axis: ``w = [dx, dy, px dy − py dx] · 2^(2k)`` in integers and ``d = |w[:2]|²``."""
    (px, py, dx, dy), k = dyadic(e)
    return [dx << k, dy << k, px * dy - py * dx], (dx * dx + dy * dy) << (2 * k)


def _direction_integer(e):
    """A written prismatic direction ``(nx, ny)``: the twist ``[nx, ny, 0]`` (Eq. 1, a point at
    infinity) in integers and ``d = |n|²``, so its unit outer product is exact."""
    (dx, dy), _ = dyadic(e)
    return [dx, dy, 0], dx * dx + dy * dy


def _couple_integer(e):
    """A torsional spring: the wrench ``[0, 0, 1]`` (Eq. 4, the line at infinity); its row is ignored."""
    return [0, 0, 1], 1


_INTEGER_SCREW = {POINTS: _point_integer, LINES: _line_integer}
# The written rows of the element types at infinity (a prismatic joint's direction; a torsional
# spring, none).
_TYPED_SCREW = {"prismatic": _direction_integer, "torsional": _couple_integer}


def typed_outer_integer(kind_element, e, type=None):
    """:func:`element_outer_integer` of a component of any type: ``type`` ``"prismatic"`` (``e``
    its written direction) or ``"torsional"`` (``e`` ignored); None, ``"revolute"`` or ``"line"``:
    :func:`element_outer_integer` itself.

    Examples
    --------
    >>> from compliance_synth.behaviour.duality import LINES, POINTS
    >>> typed_outer_integer(POINTS, [3.0, 4.0], "prismatic")
    ([[9, 12, 0], [12, 16, 0], [0, 0, 0]], 25)
    >>> typed_outer_integer(LINES, [float("nan")] * 4, "torsional")
    ([[0, 0, 0], [0, 0, 0], [0, 0, 1]], 1)
    """
    if type in _TYPED_SCREW:
        w, d = _TYPED_SCREW[type](e)
        return [[a * b for b in w] for a in w], d
    return element_outer_integer(kind_element, e)


def weighted_sum_exact(kind_element, elements, values, types=None):
    """``Σ v_i e_i e_iᵀ`` exactly, as an :class:`ExactMatrix` (Eq. 8 / Eq. 10).

    Parameters
    ----------
    kind_element : duality.POINTS or duality.LINES
    elements : array_like, shape (n, 2) or (n, 4)
        The written rows (:func:`element_outer_integer`).
    values : array_like, shape (n,)
    types : sequence of str, optional
        Per row its component type (:func:`typed_outer_integer`); None: every row revolute / line.

    Returns
    -------
    ExactMatrix

    Examples
    --------
    The paper's Sec. 6.1 joints and values give its compliance (to the values' rounding):

    >>> from compliance_synth.behaviour.duality import POINTS
    >>> J = [[-2, -2], [-0.5, -0.5], [1, -0.5], [1, -52 / 17], [2, -2]]
    >>> c = [2 / 900, 8 / 900, 0.16674329501915702, 0.022145593869731774, 0.08]
    >>> weighted_sum_exact(POINTS, J, c).to_float().round(6).tolist()
    [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
    """
    terms = []
    types = [None] * len(values) if types is None else list(types)
    for e, v, ty in zip(elements, values, types):
        W, d = typed_outer_integer(kind_element, e, ty)
        p, q = float(v).as_integer_ratio()
        terms.append(([[p * x for x in row] for row in W], d * q))
    den = 1
    for _, d in terms:
        den = den * d // math.gcd(den, d)
    num = [[0] * 3 for _ in range(3)]
    for W, d in terms:
        f = den // d
        for i in range(3):
            for j in range(3):
                num[i][j] += W[i][j] * f
    return ExactMatrix(num, den)


def _mat_mul(A, B):
    return [[sum(A[i][k] * B[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def _transpose(A):
    return [list(r) for r in zip(*A)]


def _congruence_exact(X, A: ExactMatrix, x_den: int) -> ExactMatrix:
    """``(X/x) A (X/x)ᵀ`` for an integer matrix ``X``."""
    return ExactMatrix(_mat_mul(_mat_mul(X, A.num), _transpose(X)), A.den * x_den * x_den)


def exact_error(target, target_form, achieved_exact, achieved_form, n=None):
    """The realization error ε of an exactly known achieved matrix against a float target.

    ``ε = ‖L⁻¹ (M̂ − M) L⁻ᵀ‖₂`` when both are in the same form, ``max |e/(1+e)|`` over the
    eigenvalues ``e`` of ``M P − I`` otherwise (module docstring).

    Parameters
    ----------
    target : array_like, shape (3, 3)
        The target ``M`` (floats), in ``target_form``.
    target_form : {"compliance", "stiffness"}
    achieved_exact : ExactMatrix or list of list of Fraction
        The achieved matrix, 3×3, exactly, in ``achieved_form``.
    achieved_form : {"compliance", "stiffness"}
    n : frames.Normalization, optional
        The normalization of ``target`` in ``target_form`` when already computed (only its
        centre is used).

    Returns
    -------
    float
        ε.

    Examples
    --------
    The paper's Sec. 6.1 mechanism against its compliance, and against the stiffness
    ``K = C⁻¹`` of Sec. 6.2:

    >>> from compliance_synth.behaviour.duality import POINTS
    >>> J = [[-2, -2], [-0.5, -0.5], [1, -0.5], [1, -52 / 17], [2, -2]]
    >>> c = [2 / 900, 8 / 900, 0.16674329501915702, 0.022145593869731774, 0.08]
    >>> achieved = weighted_sum_exact(POINTS, J, c)
    >>> C = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
    >>> K = [[6, -4, 2], [-4, 12, 10], [2, 10, 18]]
    >>> exact_error(C, "compliance", achieved, "compliance") < 1e-14
    True
    >>> exact_error(K, "stiffness", achieved, "compliance") < 1e-14
    True
    """
    M = np.asarray(target, float)
    n = normalization(M, target_form) if n is None else n  # only its centre is used
    # Exact congruence by the float translation to the centre (twists: T; wrenches: T⁻ᵀ),
    # both as integer matrices over 2^k.
    (xc, yc), k = dyadic(n.centre)
    one = 1 << k
    T = [[one, 0, -yc], [0, one, xc], [0, 0, one]]
    Tinv_t = [[one, 0, 0], [0, one, 0], [yc, -xc, one]]  # (T⁻¹)ᵀ
    by_form = {"compliance": T, "stiffness": Tinv_t}
    X_t, X_a = by_form[target_form], by_form[achieved_form]
    Mn = _congruence_exact(X_t, exact_matrix(M), one)
    Pn = _congruence_exact(X_a, _as_exact(achieved_exact), one)
    L = cholesky3(Mn.to_float())
    Li = lower_inverse3(L)
    if target_form == achieved_form:
        # Δ = Pn − Mn over the common denominator, each entry rounded once
        den = Pn.den * Mn.den
        Delta = ExactMatrix([[Pn.num[i][j] * Mn.den - Mn.num[i][j] * Pn.den for j in range(3)]
                             for i in range(3)], den).to_float()
        return float(sym_norm3(_sym(congruence(Li, Delta))))
    prod = _mat_mul(Mn.num, Pn.num)
    den = Mn.den * Pn.den
    E = ExactMatrix([[prod[i][j] - (den if i == j else 0) for j in range(3)] for i in range(3)], den).to_float()
    S = matmul(Li, matmul(E, L))  # L⁻¹ (M P − I) L = Lᵀ P L − I, symmetric
    e = np.array(eigvalsh_extremes3(_sym(S)))  # e/(1+e) is monotone: its extremes are at e's
    with np.errstate(divide="ignore"):
        return float(np.max(np.abs(e / (1.0 + e))))
