"""Targets of rank 1 or 2: rigid or free in a direction (docs/definitions.md, "Rank-deficient targets").

A compliance of rank r < 3 is rigid along its kernel (a force line, or rotation when ``c_φ = 0``); a
stiffness of rank r < 3 is free along its kernel (a rotation about a virtual pivot, or a
translation).  Such a target is given only in the mechanism's own form (a rigid direction has no
finite stiffness) and judged in the coordinates of its range:

- **rank test**: the eigenvalues ``λ₁ ≥ λ₂ ≥ λ₃`` of ``D M D``, ``D`` the diagonal scaling by powers of
  two that brings each non-zero diagonal entry into [0.5, 2) (:func:`equilibration`: the test does
  not depend on the units), by the portable Jacobi method
  (:func:`~compliance_synth.numerics.jacobi.eigh3`); rank r is accepted when ``λ_{r+1} ≤ τ_r λ₁`` and
  ``λ_r > τ_r λ₁``;
- **factor** ``M ≈ F Fᵀ`` with ``F = D⁻¹ V_r diag(√λ₁ … √λ_r)`` (3 × r) and
  ``F⁺ = diag(1/√λ) V_rᵀ D``;
- **ε** ``= ‖F⁺ (M̂ − M) F⁺ᵀ‖₂`` (an r × r symmetric matrix: its largest ``|eigenvalue|``), and
  ``τ_r = max(1e-9, 100 u γ_r)`` with ``γ_r = ‖ |F⁺| |M| |F⁺ᵀ| ‖₂``, as ε and τ at rank 3;
- **the kernel kept**: every element lies in range(M), judged by its part out of the range,
  ``‖V_kᵀ ê‖`` with ``ê = D e / ‖D e‖`` (the element in the units of ``D M D``), against the
  incidence tolerance.

Arithmetic, square roots and Jacobi rotations only: the same bits on every CPU.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from compliance_synth.errors import SpecError
from compliance_synth.numerics.jacobi import eigh3
from compliance_synth.numerics.linalg3 import U, power_of_two_scale
from compliance_synth.tolerances import HOMOGENEOUS_ZERO, INCIDENCE_TOL, TAU_FLOOR

__all__ = ["RankedTarget", "ranked_target", "range_error", "difference_error", "out_of_range", "original_kernel",
           "subset_degeneracy", "range_reach", "FORMS_OF"]

# The form a target of rank r < 3 is given in, by mechanism: its own (C for a chain, K for a suspension).
FORMS_OF = {"serial": "compliance", "parallel": "stiffness"}


@dataclass(frozen=True)
class RankedTarget:
    """A target of declared rank r with its factor (module docstring).

    Attributes
    ----------
    M : ndarray, shape (3, 3)
        The target, symmetrized.
    form : {"compliance", "stiffness"}
    rank : int
    F : ndarray, shape (3, r)
        ``M ≈ F Fᵀ``.
    F_pinv : ndarray, shape (r, 3)
        ``F⁺``.
    kernel : ndarray, shape (3, 3 − r)
        Orthonormal kernel vectors (columns) of ``D M D``.
    scaling : ndarray, shape (3,)
        ``d``, the diagonal of ``D`` (:func:`equilibration`).
    ratio : float
        ``λ_{r+1} / λ₁`` (what the rank test judged).
    tau : float
        ``τ_r``.
    """

    M: np.ndarray
    form: str
    rank: int
    F: np.ndarray
    F_pinv: np.ndarray
    kernel: np.ndarray
    scaling: np.ndarray
    ratio: float
    tau: float


def ranked_target(M, form: str, rank: int, field: str | None = None) -> RankedTarget:
    """The target ``M`` of declared rank ``rank`` (1 or 2), after the rank test.

    Raises
    ------
    SpecError
        Not symmetric to within τ_r, an eigenvalue below ``−τ_r λ₁`` (not positive semidefinite),
        or not of the declared rank (naming the eigenvalue ratio), naming ``field``.

    Examples
    --------
    >>> t = ranked_target(np.diag([2.0, 1.0, 0.0]), "compliance", 2)
    >>> t.F.shape, t.kernel[:, 0].tolist(), t.ratio
    ((3, 2), [0.0, 0.0, 1.0], 0.0)
    >>> try:
    ...     ranked_target(np.diag([2.0, 1.0, 0.5]), "compliance", 2, "compliance")
    ... except SpecError as exc:
    ...     print(exc)
    compliance: declared rank 2, but its third eigenvalue is 0.5 of the largest (rank 2 needs at most 1e-09)
    """
    M = np.asarray(M, float)
    if M.shape != (3, 3) or not np.all(np.isfinite(M)):
        raise SpecError("expected a finite 3×3 matrix", field)
    scaled, _ = power_of_two_scale(M, (-1, -2))
    asym = np.max(np.abs(scaled - scaled.T))
    S = 0.5 * (M + M.T)
    d = equilibration(S)
    w, V = eigh3(S * d[:, None] * d[None, :])  # D M D: unit-free (exact scaling by powers of two)
    lam, vec = w[::-1], V[:, ::-1]  # descending
    top = lam[0]
    if not top > 0:
        raise SpecError("a target of rank 1 or 2 needs a positive eigenvalue (it is zero or negative)", field)
    root = np.sqrt(np.maximum(lam[:rank], 0.0))
    F = vec[:, :rank] * root / d[:, None]  # M = D⁻¹ (V Λ Vᵀ) D⁻¹
    F_pinv = vec[:, :rank].T * d[None, :] / np.where(root > 0, root, 1.0)[:, None]  # (a zero one is refused below)
    kernel = vec[:, rank:] * d[:, None]
    kernel = kernel / np.sqrt(np.sum(kernel * kernel, 0))[None, :]
    tau = _tolerance(S, F_pinv)
    ordinal = {1: "second", 2: "third"}[rank]
    if asym > tau:
        raise SpecError(f"not symmetric: entries differ by {asym:.3g} of the largest (at most {tau:.1e})", field)
    ratio = float(lam[rank] / top)
    if lam[-1] < -tau * top:
        raise SpecError(f"not positive semidefinite: an eigenvalue is {lam[-1] / top:.3g} of the largest", field)
    if ratio > tau:
        raise SpecError(f"declared rank {rank}, but its {ordinal} eigenvalue is {ratio:.3g} of the largest "
                        f"(rank {rank} needs at most {tau:.0e})", field)
    if rank == 2 and not lam[1] > tau * top:
        raise SpecError(f"declared rank 2, but its second eigenvalue is {lam[1] / top:.3g} of the largest: "
                        "rank 1", field)
    return RankedTarget(S, form, rank, F, F_pinv, vec[:, rank:], d, max(ratio, 0.0), float(tau))


def equilibration(M):
    """The diagonal scaling ``d`` (3,) by powers of two with ``dᵢ² Mᵢᵢ`` in [0.5, 2) (1 where
    ``Mᵢᵢ = 0``): ``D M D`` does not depend on the units of length and force, up to powers of two."""
    diag = np.array([M[0, 0], M[1, 1], M[2, 2]])
    exponent = np.frexp(np.where(diag > 0, diag, 1.0))[1]
    return np.ldexp(1.0, -(exponent // 2))


def _tolerance(M, F_pinv):
    """``τ_r = max(1e-9, 100 u γ_r)``, ``γ_r = ‖|F⁺| |M| |F⁺ᵀ|‖₂`` (module docstring)."""
    A = np.abs(F_pinv)
    G = _congruence(A, np.abs(M))
    return max(TAU_FLOOR, 100.0 * U * _largest_abs_eig(G))


def _congruence(X, M):
    """``X M Xᵀ`` for ``X`` (r, 3) and ``M`` (3, 3), as sums of products in a fixed order (no BLAS)."""
    r = X.shape[0]
    XM = np.array([[X[i, 0] * M[0, j] + X[i, 1] * M[1, j] + X[i, 2] * M[2, j] for j in range(3)] for i in range(r)])
    return np.array([[XM[i, 0] * X[j, 0] + XM[i, 1] * X[j, 1] + XM[i, 2] * X[j, 2] for j in range(r)]
                     for i in range(r)])


def _largest_abs_eig(G):
    """The largest ``|eigenvalue|`` of a symmetric 1×1 or 2×2 matrix (closed form)."""
    if G.shape == (1, 1):
        return float(abs(G[0, 0]))
    a, b, d = G[0, 0], 0.5 * (G[0, 1] + G[1, 0]), G[1, 1]
    mid, rad = 0.5 * (a + d), np.sqrt(0.25 * (a - d) * (a - d) + b * b)
    return float(max(abs(mid + rad), abs(mid - rad)))


def range_error(target: RankedTarget, achieved) -> float:
    """ε ``= ‖F⁺ (M̂ − M) F⁺ᵀ‖₂`` of an achieved matrix ``M̂`` (3, 3) against the target.

    Examples
    --------
    >>> t = ranked_target(np.diag([2.0, 1.0, 0.0]), "compliance", 2)
    >>> range_error(t, np.diag([2.0, 1.0, 0.0])), range_error(t, np.diag([2.0, 1.1, 0.0]))
    (0.0, 0.10000000000000009)
    """
    return difference_error(target, np.asarray(achieved, float) - target.M)


def difference_error(target: RankedTarget, delta) -> float:
    """ε ``= ‖F⁺ Δ F⁺ᵀ‖₂`` of a difference ``Δ = M̂ − M`` (3, 3) already formed (e.g. exactly from
    a file's numbers, then rounded once: :mod:`compliance_synth.verification.ranked`).

    Examples
    --------
    >>> t = ranked_target(np.diag([2.0, 1.0, 0.0]), "compliance", 2)
    >>> difference_error(t, np.diag([0.0, 0.1, 5.0]))  # the kernel's part is not seen
    0.1
    """
    X = _congruence(target.F_pinv, np.asarray(delta, float))
    return _largest_abs_eig(0.5 * (X + X.T))


def out_of_range(target: RankedTarget, elements) -> np.ndarray:
    """Each element's part out of the target's range: ``‖V_kᵀ ê‖``, ``ê`` the element ``(n, 3)``
    scaled to unit norm (the kernel kept when at most the incidence tolerance).

    Examples
    --------
    >>> t = ranked_target(np.diag([2.0, 1.0, 0.0]), "compliance", 2)
    >>> out_of_range(t, np.array([[1.0, 1.0, 0.0], [0.0, 3.0, 4.0]])).tolist()
    [0.0, 0.8]
    """
    E = np.asarray(elements, float) * target.scaling  # D e: an element of D M D
    unit = E / np.sqrt(E[:, 0] * E[:, 0] + E[:, 1] * E[:, 1] + E[:, 2] * E[:, 2])[:, None]
    K = target.kernel
    parts = [unit[:, 0] * K[0, j] + unit[:, 1] * K[1, j] + unit[:, 2] * K[2, j] for j in range(K.shape[1])]
    return np.sqrt(sum(p * p for p in parts))


def original_kernel(target: RankedTarget) -> np.ndarray:
    """The kernel of ``M`` itself (columns, shape (3, 3 − r), each of norm 1): ``D v`` for each
    kernel vector ``v`` of ``D M D`` (``M D v = D⁻¹ (D M D) v = 0``).

    Examples
    --------
    >>> original_kernel(ranked_target(np.diag([2.0, 1.0, 0.0]), "compliance", 2))[:, 0].tolist()
    [0.0, 0.0, 1.0]
    """
    K = target.kernel * target.scaling[:, None]
    return K / np.sqrt(np.sum(K * K, 0))[None, :]


def subset_degeneracy(w, r):
    """The smallest ``|det|`` over r-subsets of the unit r-vectors ``w`` ``(c, n, r)`` (1 at r = 1:
    every single element spans the range), shape ``(c,)``."""
    n = w.shape[1]
    if r == 1:
        return np.ones(w.shape[0])
    idx = np.array(list(itertools.combinations(range(n), r)))
    if r == 2:
        dets = w[:, idx[:, 0], 0] * w[:, idx[:, 1], 1] - w[:, idx[:, 0], 1] * w[:, idx[:, 1], 0]
    else:
        a, b, c = w[:, idx[:, 0]], w[:, idx[:, 1]], w[:, idx[:, 2]]
        dets = (a[..., 0] * (b[..., 1] * c[..., 2] - b[..., 2] * c[..., 1])
                - a[..., 1] * (b[..., 0] * c[..., 2] - b[..., 2] * c[..., 0])
                + a[..., 2] * (b[..., 0] * c[..., 1] - b[..., 1] * c[..., 0]))
    return np.abs(dets).min(-1)


def range_reach(target: RankedTarget, w, inf):
    """How far each finite element lies, in the range's coordinates ``w`` ``(c, n, r)`` (unit
    r-vectors ``F⁺e``): serial, the tangent of its angle from the direction of ``a = Fᵀe₃`` (the
    compliance centre's); parallel, the tangent of its angle from the plane orthogonal to the
    couple's direction ``F⁺e₃`` (0 without a couple in the range: lines through a virtual pivot).
    0 for elements at infinity (``inf`` ``(n,)`` bool; docs/definitions.md, "The reach limit")."""
    if target.form == "compliance":
        a = target.F[2, :]
        size = np.sqrt(np.sum(a * a))
        if not size > 0:
            return np.zeros(w.shape[:2])
        along = np.abs(np.sum(w * (a / size), -1))
        across = np.sqrt(np.maximum(0.0, 1.0 - along * along))
        return np.where(inf, 0.0, across / np.maximum(along, HOMOGENEOUS_ZERO))
    couple = np.array([0.0, 0.0, 1.0])
    if out_of_range(target, couple[None])[0] > INCIDENCE_TOL:
        return np.zeros(w.shape[:2])
    b = target.F_pinv[:, 2] / np.sqrt(np.sum(target.F_pinv[:, 2] ** 2))
    along = np.abs(np.sum(w * b, -1))
    across = np.sqrt(np.maximum(0.0, 1.0 - along * along))
    return np.where(inf, 0.0, along / np.maximum(across, HOMOGENEOUS_ZERO))
