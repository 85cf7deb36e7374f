"""The O1 construction: line and torsional springs from a trace-zero K, revolute and prismatic
joints from a trace-zero C (docs/definitions.md, O1), and the degeneracy over r-subsets.

On a side ``M = F Fᵀ`` (6 × r) with ``tr(QM) = 0``: ``P = FᵀQF`` has trace 0; at most r − 1 Givens
rotations make its diagonal zero (:func:`zero_diagonal`); the columns ``x = F u`` of ``F U`` then
satisfy ``M = Σ x xᵀ`` and ``xᵀQx = 0``, each a line: a spring ``k = |f|²`` along ``n = f/|f|``
through ``r = f × m/|f|²`` (``f`` ≈ 0: torsional, ``k = |m|²`` about ``m/|m|``), or a joint
``c = |ω|²``, axis ``ω/|ω|`` through ``ω × v/|ω|²`` (``ω`` ≈ 0: prismatic along v).
Elementwise arithmetic and square roots only: the same bits on every CPU.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from compliance_synth.behaviour.realization import nonnegative_values
from compliance_synth.errors import SpecError
from compliance_synth.numerics.jacobi import eigh_jacobi, svd_jacobi
from compliance_synth.numerics.linalgn import congruence_n, matmul_n, transpose
from compliance_synth.spatial.classify import Side, classify_side, q_matrix, sides
from compliance_synth.spatial.screws6 import (cross, helical_joint, line_spring, prismatic_joint, revolute_joint,
                                              screw_spring, torsional_spring)
from compliance_synth.spatial.target6 import Target6
from compliance_synth.tolerances import SPATIAL_AT_INFINITY

__all__ = ["Element6", "zero_diagonal", "zero_diagonals", "line_elements", "screw_elements", "screw_columns", "column_element",
           "column_arrays", "element_at", "ELEMENT_CODES", "screws_n", "matrix_n", "length_scale",
           "screws_of", "matrix_of", "degeneracy6", "refit_values6", "subset_degeneracy", "abs_det", "reach6",
           "axis_reach"]


@dataclass(frozen=True)
class Element6:
    """One spatial element: ``kind`` line / torsional / screw (springs) or revolute / prismatic /
    helical (joints; the O1 construction makes the first two of each); ``value`` k or c; ``axis`` a
    unit vector; ``point`` on the axis (the O1 construction's: nearest the origin; None for
    torsional and prismatic); ``pitch`` h of a screw spring or helical joint (0 otherwise)."""

    kind: str
    value: float
    axis: tuple
    point: tuple | None
    pitch: float = 0.0


def zero_diagonal(P):
    """``(U, rotations)``: U orthogonal with ``diag(Uᵀ P U)`` zero to rounding, by at most r − 1
    Givens rotations, for a symmetric trace-zero P (O1); :func:`zero_diagonals` of one matrix.

    >>> U, k = zero_diagonal(np.diag([1.0, -1.0]))
    >>> k, [abs(x) for x in (U.T @ np.diag([1.0, -1.0]) @ U).diagonal().round(15).tolist()]
    (1, [0.0, 0.0])
    """
    U, rotations = zero_diagonals(np.asarray(P, float)[None])
    return U[0], int(rotations[0])


def zero_diagonals(P):
    """``(U, rotations)`` for a stack of symmetric trace-zero matrices ``(..., r, r)``: each U
    orthogonal with ``diag(Uᵀ P U)`` zero to rounding, by at most r − 1 Givens rotations (O1).

    Each step takes, per matrix, the not-yet-zero diagonal entry largest in magnitude (the first of
    ties) and the one of the opposite sign largest in magnitude, and rotates in their plane by
    ``t = tan θ = −a/(b + sgn(b)√(b² − ad))`` (the smaller root of ``a + 2bt + dt² = 0``, ``ad < 0``),
    which zeroes the first; a matrix stops when the rest have one sign (the trace's rounding).
    Elementwise arithmetic: each matrix gets the same bits alone or in a stack.
    """
    P = np.array(P, float)
    shape = P.shape
    r = shape[-1]
    P = P.reshape((-1, r, r))
    count = P.shape[0]
    U = np.array(np.broadcast_to(np.eye(r), P.shape))
    done = np.zeros((count, r), bool)
    rotations = np.zeros(count, int)
    active = np.ones(count, bool)
    rows = np.arange(count)
    for _ in range(r - 1):
        d = np.array(np.diagonal(P, axis1=1, axis2=2))
        left = ~done & (d != 0.0)
        active &= left.any(axis=1)
        i = np.argmax(np.where(left, np.abs(d), -1.0), axis=1)
        a = d[rows, i]
        opposite = left & ((d > 0) != (a > 0)[:, None])
        active &= opposite.any(axis=1)
        if not active.any():
            break
        j = np.argmax(np.where(opposite, np.abs(d), -1.0), axis=1)
        dj, b = d[rows, j], P[rows, i, j]
        with np.errstate(invalid="ignore", divide="ignore"):
            root = np.sqrt(np.where(active, b * b - a * dj, 1.0))
            t = np.where(active, -a / np.where(active, b + np.where(b >= 0, root, -root), 1.0), 0.0)
        c = 1.0 / np.sqrt(1.0 + t * t)
        s = (t * c)[:, None]
        c = c[:, None]
        on = active[:, None]
        # new basis e_i' = c e_i + s e_j, e_j' = −s e_i + c e_j: columns, then rows
        ci, cj = P[rows, :, i], P[rows, :, j]
        P[rows, :, i], P[rows, :, j] = np.where(on, c * ci + s * cj, ci), np.where(on, c * cj - s * ci, cj)
        ri, rj = P[rows, i, :], P[rows, j, :]
        P[rows, i, :], P[rows, j, :] = np.where(on, c * ri + s * rj, ri), np.where(on, c * rj - s * ri, rj)
        P[rows, i, i] = np.where(active, 0.0, P[rows, i, i])
        ui, uj = U[rows, :, i], U[rows, :, j]
        U[rows, :, i], U[rows, :, j] = np.where(on, c * ui + s * uj, ui), np.where(on, c * uj - s * ui, uj)
        done[rows, i] |= active
        rotations += active
    return U.reshape(shape), rotations.reshape(shape[:-2])


def length_scale(M, kind):
    """``s`` with ``|f| s`` comparable to ``|m|`` (springs: √(tr K_mm / tr K_ff); joints:
    √(tr C_vv / tr C_ωω)), 0 when the denominator is zero: the "at infinity" test's scale."""
    top = float(M[0, 0] + M[1, 1] + M[2, 2])
    bottom = float(M[3, 3] + M[4, 4] + M[5, 5])
    if kind == "parallel":
        return math.sqrt(bottom / top) if top > 0 else 0.0
    return math.sqrt(top / bottom) if bottom > 0 else 0.0


def line_elements(target: Target6, kind: str = None):
    """The O1 construction on a side of ``target`` (``kind`` "parallel": springs; "serial": joints;
    default the target's own form).

    Returns
    -------
    elements : list of Element6 (at most the rank; zero columns are left out)
    rotations : int, the Givens rotations used (≤ r − 1)

    Raises
    ------
    SpecError
        The side does not exist (a singular target's other form) or is not realizable by line
        elements (|ρ| > τ_ρ: O1, with ρ and ε_min named).
    """
    kind = kind or ("parallel" if target.form == "stiffness" else "serial")
    side: Side = sides(target)[kind]
    if side is None:
        raise SpecError(f"a target of rank {target.rank} has no {'stiffness' if kind == 'parallel' else 'compliance'}")
    verdict = classify_side(side, target)
    if not verdict.realizable:
        raise SpecError(f"not realizable by {verdict.line_elements}: ρ = {verdict.rho:.3e} (|ρ| > τ_ρ = "
                        f"{verdict.rho_tolerance:.1e}); the nearest is ε_min = {verdict.epsilon_min:.3e} away")
    U, rotations = zero_diagonal(q_matrix(side.factor))
    X = matmul_n(side.factor, U)
    scale = length_scale(side.matrix, kind)
    elements = [column_element(X[:, col], kind, scale, False) for col in range(X.shape[1])]
    return [e for e in elements if e is not None], rotations


def column_element(x, kind, scale, screw, at_infinity=False):
    """The element of one column ``x = F u``: a screw spring (helical joint) of pitch
    ``h = (f·m)/|f|²`` when ``screw``, else a line (at infinity when its line part is negligible,
    or when ``at_infinity``: a torsional spring or prismatic joint, its line part dropped)."""
    arrays = column_arrays(np.asarray(x, float)[:, None], kind, np.float64(scale), np.array([bool(screw)]),
                           np.array([bool(at_infinity)]))
    return element_at(kind, *(a[0] for a in arrays))


# the element kinds by column code (column_arrays): none, line, at infinity, screw
ELEMENT_CODES = {"parallel": (None, "line", "torsional", "screw"), "serial": (None, "revolute", "prismatic", "helical")}


def column_arrays(X, kind, scale, screw, at_infinity):
    """:func:`column_element` of the columns of stacks ``X (..., 6, n)`` (``scale`` per stack
    element, ``screw`` and ``at_infinity`` per column): ``(code, value, axis, point, pitch)``, code 0
    for a zero column, 1 a line, 2 at infinity, 3 a screw (:data:`ELEMENT_CODES`); point NaN at
    infinity, pitch 0 but for screws.  Elementwise: the same bits as one column at a time."""
    X = np.asarray(X, float)
    line, moment = (X[..., :3, :], X[..., 3:, :]) if kind == "parallel" else (X[..., 3:, :], X[..., :3, :])
    line, moment = np.swapaxes(line, -1, -2), np.swapaxes(moment, -1, -2)  # (..., n, 3)
    with np.errstate(all="ignore"):
        a = np.sqrt(line[..., 0] * line[..., 0] + line[..., 1] * line[..., 1] + line[..., 2] * line[..., 2])
        b = np.sqrt(moment[..., 0] * moment[..., 0] + moment[..., 1] * moment[..., 1] + moment[..., 2] * moment[..., 2])
        scale = np.asarray(scale, float)[..., None]
        far = at_infinity | (~screw & ((a * scale < SPATIAL_AT_INFINITY * b) | (a == 0.0)))
        code = np.where((a == 0.0) & (b == 0.0), 0, np.where(far, 2, np.where(screw, 3, 1)))
        a2 = a * a
        point = np.where(far[..., None], np.nan, cross(line, moment) / a2[..., None])
        axis = np.where(far[..., None], moment / b[..., None], line / a[..., None])
        value = np.where(far, b * b, a2)
        dot = line[..., 0] * moment[..., 0] + line[..., 1] * moment[..., 1] + line[..., 2] * moment[..., 2]
        pitch = np.where(code == 3, dot / a2, 0.0)
    return code, value, axis, point, pitch


def element_at(kind, code, value, axis, point, pitch):
    """The Element6 of one entry of :func:`column_arrays` (None for code 0)."""
    name = ELEMENT_CODES[kind][int(code)]
    if name is None:
        return None
    at_infinity = int(code) == 2
    return Element6(name, float(value), tuple(float(v) for v in axis),
                    None if at_infinity else tuple(float(v) for v in point), float(pitch) if int(code) == 3 else 0.0)


def screws_n(kind, code, axis, point, pitch):
    """The unit screws of stacks of elements given as :func:`column_arrays` (``(..., n, 6)``): the
    definitions' table, as :func:`screws_of` computes them one by one (axis made unit again)."""
    u = np.asarray(axis, float)
    with np.errstate(all="ignore"):
        u = u / np.sqrt(u[..., 0] * u[..., 0] + u[..., 1] * u[..., 1] + u[..., 2] * u[..., 2])[..., None]
        c = cross(point, u)
        m = np.where((code == 3)[..., None], c + np.asarray(pitch, float)[..., None] * u, c)
    far = (code == 2)[..., None]
    zero = np.zeros(u.shape)
    if kind == "parallel":
        return np.concatenate([np.where(far, zero, u), np.where(far, u, m)], axis=-1)
    return np.concatenate([np.where(far, u, m), np.where(far, zero, u)], axis=-1)


def matrix_n(values, X):
    """``Σ vᵢ xᵢxᵢᵀ`` of stacks (``values (..., n)``, screws ``X (..., n, 6)``), summed in slot order."""
    M = np.zeros(X.shape[:-2] + (6, 6))
    for i in range(X.shape[-2]):
        M = M + values[..., i, None, None] * (X[..., i, :, None] * X[..., i, None, :])
    return M


def screw_elements(target: Target6, kind: str = None, screws: int = None):
    """Six elements of which ``screws`` (default j* of O3) are screw springs (helical joints), the
    rest line and torsional springs (revolute and prismatic joints), realizing a positive definite
    target (O3's sufficiency, constructed).

    In the whitened space (``S = FᵀQF``, σ = tr S > 0; mirrored for σ < 0) the first j − 1 screw
    columns are eigenvectors of S for its largest eigenvalues (each restricted to the complement of
    the previous ones); the j-th mixes the largest and smallest eigenvector of the remaining
    restriction so that its ``uᵀSu`` is σ minus the others (between them by O3: σ ≤ λ₁ + … + λⱼ,
    and σ > λ₁ + … + λⱼ₋₁ at j = j*); the remaining 6 − j columns have trace zero and are made
    zero-diagonal by :func:`zero_diagonal`.  Each column ``x = F u`` is an element (a screw of pitch
    ``(f·m)/|f|²`` through ``f × m/|f|²``).  Portable arithmetic only.

    ``screws`` 0, or None for a target that line elements realize: :func:`line_elements` (any rank).

    Raises
    ------
    SpecError
        The side does not exist, the target needs screw elements and is not positive definite, or
        ``screws`` is fewer than j*.
    """
    kind = kind or ("parallel" if target.form == "stiffness" else "serial")
    side: Side = sides(target)[kind]
    if side is None:
        raise SpecError(f"a target of rank {target.rank} has no {'stiffness' if kind == 'parallel' else 'compliance'}")
    verdict = classify_side(side, target)
    if screws == 0 or (screws is None and verdict.realizable):
        return line_elements(target, kind)[0]
    if not target.positive_definite:
        raise SpecError(f"not realizable by {verdict.line_elements} (ρ = {verdict.rho:.3e}), and screw elements "
                        "are constructed for positive definite targets only")
    need = verdict.screws_needed
    j = need if screws is None else int(screws)
    if j == 0:
        return line_elements(target, kind)[0]
    if need is None or j < need or j > 3:
        raise SpecError(f"{j} {verdict.screw_elements} cannot realize it (j* = {need})")
    F = side.factor
    columns, B = screw_columns(q_matrix(F), j)
    U, _ = zero_diagonal(congruence_n(transpose(B), q_matrix(F)))
    X = matmul_n(F, np.concatenate([columns, matmul_n(B, U)], axis=1))
    scale = length_scale(side.matrix, kind)
    elements = []
    for col in range(6):
        e = column_element(X[:, col], kind, scale, col < j)
        if e is not None:
            elements.append(e)
    return elements


def screw_columns(S, j):
    """``(columns, B)``: O3's j screw columns (6 × j) in the whitened space of ``S = FᵀQF`` and an
    orthonormal basis B (6 × (6 − j)) of their complement, on which ``BᵀSB`` has trace zero to
    rounding when j ≥ j* (the construction of :func:`screw_elements`)."""
    sigma = float(sum(float(S[i, i]) for i in range(S.shape[0])))
    sign = 1.0 if sigma >= 0 else -1.0
    B = np.eye(S.shape[0])
    columns, taken = [], 0.0
    for step in range(j):
        R = congruence_n(transpose(B), S)
        w, V = eigh_jacobi(R)
        order = list(range(len(w)))[::-1] if sign > 0 else list(range(len(w)))  # the largest first (σ > 0)
        top, bottom = order[0], order[-1]
        if step < j - 1:
            columns.append(matmul_n(B, V[:, top:top + 1])[:, 0])
            taken += float(w[top])
            B = matmul_n(B, V[:, order[1:]])
            continue
        d = sigma - taken
        lam_a, lam_b = float(w[top]), float(w[bottom])
        c2 = min(1.0, max(0.0, (d - lam_b) / (lam_a - lam_b))) if lam_a != lam_b else 1.0
        c, s_ = math.sqrt(c2), math.sqrt(1.0 - c2)
        mix = c * V[:, top] + s_ * V[:, bottom]
        rest = -s_ * V[:, top] + c * V[:, bottom]
        columns.append(matmul_n(B, mix[:, None])[:, 0])
        others = [k for k in order[1:-1]]
        B = matmul_n(B, np.concatenate([V[:, others], rest[:, None]], axis=1))
    return np.stack(columns, axis=1), B


# each element kind's column code (ELEMENT_CODES) and whether it is a joint
_KIND_CODES = {"line": (1, False), "torsional": (2, False), "screw": (3, False), "revolute": (1, True),
               "prismatic": (2, True), "helical": (3, True)}


def screws_of(elements):
    """The unit screws of elements (the definitions' table), one row each (screw springs and
    helical joints with their pitch); :func:`screws_n` of their numbers."""
    elements = list(elements)
    if not elements:
        return np.zeros((0, 6))
    codes = [_KIND_CODES.get(e.kind, (2, True)) for e in elements]  # another kind: as a prismatic joint
    code = np.array([c for c, _ in codes])
    joint = np.array([j for _, j in codes])
    axis = np.array([e.axis for e in elements], float)
    point = np.array([(math.nan,) * 3 if e.point is None else e.point for e in elements], float)
    pitch = np.array([e.pitch for e in elements], float)
    springs, joints = screws_n("parallel", code, axis, point, pitch), screws_n("serial", code, axis, point, pitch)
    return np.where(joint[:, None], joints, springs)


def matrix_of(elements):
    """``Σ vᵢ xᵢxᵢᵀ`` of elements (in the order given, each entry summed in that order)."""
    elements = list(elements)
    return matrix_n(np.array([e.value for e in elements], float), screws_of(elements))


def degeneracy6(target: Target6, elements, kind: str = None):
    """The smallest ``|det|`` of r whitened unit screws over the r-subsets of ``elements`` (definitions:
    degeneracy; at most C(12, 6) = 924 subsets), ``|det|`` as the product of the singular values."""
    kind = kind or ("parallel" if target.form == "stiffness" else "serial")
    side = sides(target)[kind]
    X = screws_of(elements)
    Y = matmul_n(side.factor_pinv, X.T).T  # F⁺x, one row each
    return float(subset_degeneracy(Y[None])[0])


def refit_values6(target: Target6, elements, kind: str = None):
    """The values for the elements' geometry as written (``csynth verify --refit values`` of a
    spatial file): ``v ≥ 0`` minimizing the whitened error ``‖F⁺(Σ vᵢ xᵢxᵢᵀ − M)F⁺ᵀ‖_F``, xᵢ the
    unit screws (:func:`screws_of`; the values written are not read), by the planar refit's
    non-negative least squares (:func:`~compliance_synth.behaviour.realization.nonnegative_values`
    on ``F⁺xᵢ``; ``F⁺MF⁺ᵀ = I``): elementwise, the same bits on every CPU.

    Returns
    -------
    ndarray, shape (n,)
        The values, in the side's units; non-finite where an element has no whitened part (F⁺x = 0)
        or its screw leaves the float range.
    """
    kind = kind or ("parallel" if target.form == "stiffness" else "serial")
    side = sides(target)[kind]
    X = screws_of(elements)
    with np.errstate(all="ignore"):
        Y = transpose(matmul_n(side.factor_pinv, transpose(X)))  # F⁺x, one row each
        col = np.sum(Y * Y, axis=-1)
        if not (np.all(np.isfinite(col)) and np.all(col > 0)):  # no values to fit (null in the report)
            return np.full(len(X), np.nan)
        return nonnegative_values(Y) + 0.0


def subset_degeneracy(Y, by="svd"):
    """The smallest ``|det|`` over the r-subsets of the rows of stacks ``Y (..., n, r)``, each row
    made unit first (definitions: degeneracy); 0 when n < r.  ``by="svd"``: ``|det|`` as the
    product of the singular values (the definition; one one-sided Jacobi SVD of the whole stack,
    the same bits as one at a time); ``"elimination"``: as the product of the pivots of Gaussian
    elimination with partial pivoting (:func:`abs_det`; equal to rounding, some 20 times faster:
    the sampler's ranking)."""
    Y = np.asarray(Y, float)
    Y = Y / np.sqrt(np.sum(Y * Y, axis=-1))[..., None]
    n, r = Y.shape[-2:]
    if n < r:  # fewer elements than the rank span no r-space: degenerate
        return np.zeros(Y.shape[:-2])
    subsets = np.array(list(itertools.combinations(range(n), r)))
    if by == "elimination":
        return np.min(abs_det(Y[..., subsets, :]), axis=-1)
    s = svd_jacobi(Y[..., subsets, :])[1]  # (..., subsets, r)
    det = s[..., 0]
    for k in range(1, r):
        det = det * s[..., k]
    return np.min(det, axis=-1)


def abs_det(A):
    """``|det A|`` of square stacks by Gaussian elimination with partial pivoting (the first of
    equal pivots), the product of the pivots' magnitudes in order; elementwise.

    >>> float(abs_det(np.array([[0.0, 2.0], [3.0, 1.0]])))
    6.0
    """
    A = np.array(A, float)
    shape, r = A.shape[:-2], A.shape[-1]
    A = A.reshape((-1, r, r))
    rows = np.arange(A.shape[0])
    det = np.ones(A.shape[0])
    for k in range(r):
        p = k + np.argmax(np.abs(A[:, k:, k]), axis=1)
        top, other = A[rows, k].copy(), A[rows, p].copy()
        A[rows, k], A[rows, p] = other, top
        pivot = A[:, k, k]
        det = det * np.abs(pivot)
        factor = A[:, k + 1:, k] / np.where(pivot != 0.0, pivot, 1.0)[:, None]
        A[:, k + 1:, k:] = A[:, k + 1:, k:] - factor[:, :, None] * A[:, None, k, k:]
    return det.reshape(shape)


def reach6(target: Target6, element: Element6):
    """An element's axis distance from the centre p₀ over ℓ₆ (definitions: reach; positive definite
    targets; None for torsional springs and prismatic joints, which are at infinity by nature)."""
    if element.point is None or not target.positive_definite:
        return None
    return float(axis_reach(np.asarray(element.point), np.asarray(element.axis), target.centre, target.ell))


def axis_reach(points, axes, centre, ell):
    """``|(r − p₀) × u| / ℓ₆`` of stacks of points r and unit axes u (definitions: reach)."""
    c = cross(np.asarray(points, float) - centre, axes)
    return np.sqrt(c[..., 0] * c[..., 0] + c[..., 1] * c[..., 1] + c[..., 2] * c[..., 2]) / ell
