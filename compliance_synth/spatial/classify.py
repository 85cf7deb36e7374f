"""Which spatial elements realize a 6×6 target: ρ, tr QK, the eigenvalues of LᵀQL, j*, ε_min
(docs/definitions.md, "What is realizable (O1–O4)").

A target has up to two **sides**: its stiffness K with springs (parallel) and its compliance C with
joints (serial); the given form is one, the other exists when the target is positive definite
(its factor ``L⁻ᵀ`` from the given one's Cholesky factor L: ``M⁻¹ = L⁻ᵀ L⁻¹``).  On a side
``M = F Fᵀ`` let ``S = FᵀQF``:

- ``tr(QM) = tr S`` and ``ρ = tr S / ‖S‖_*`` (O4; the eigenvalues of the non-symmetric ``MQ`` are
  those of the symmetric S, by the portable Jacobi method);
- realizable by line elements (line and torsional springs; revolute and prismatic joints) iff
  ``|ρ| ≤ τ_ρ = 100 u γ₆`` (O1, O4);
- ``j*``, the fewest screw elements (screw springs; helical joints) among six (O3), for a positive
  definite target;
- ``ε_min = |ρ|`` and the nearest line-element target ``M̂ = F (I + E*) Fᵀ``,
  ``E* = −ρ V sgn(Λ) Vᵀ`` (O2).

The other side's τ_ρ is the given one's: a rounding ``δM`` of the given entries whitens to the same
``L⁻¹ δM L⁻ᵀ`` on both sides (``δ(M⁻¹) = −M⁻¹ δM M⁻¹``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from compliance_synth.numerics.jacobi import eigh_jacobi
from compliance_synth.numerics.linalg3 import U
from compliance_synth.numerics.linalgn import matmul_n, transpose
from compliance_synth.spatial.screws6 import trace_q
from compliance_synth.spatial.target6 import Target6
from compliance_synth.tolerances import RHO_ROUNDING_FACTOR

__all__ = ["Side", "Classification", "sides", "other_side", "q_matrix", "classify_side", "classify6", "verdicts",
           "screws_needed", "screws_needed_n"]

# what realizes each side with line elements, and with screw elements (definitions' table)
_ELEMENTS = {"parallel": ("line and torsional springs", "screw springs"),
             "serial": ("revolute and prismatic joints", "helical joints")}


@dataclass(frozen=True, eq=False)
class Side:
    """One side of a target: ``kind`` "parallel" (K, springs) or "serial" (C, joints).

    ``matrix = factor factorᵀ``; ``factor_pinv`` whitens (``F⁺``); ``given`` whether it is the
    target's own form (else the inverse of a positive definite one)."""

    kind: str
    matrix: np.ndarray
    factor: np.ndarray
    factor_pinv: np.ndarray
    given: bool

    @property
    def form(self):
        return "stiffness" if self.kind == "parallel" else "compliance"


@dataclass(frozen=True, eq=False)
class Classification:
    """The classification of one side (module docstring).

    Attributes
    ----------
    kind : "parallel" or "serial"
    line_elements, screw_elements : what realizes it (words)
    trace_q : tr(QM) (O1), in the side's units
    rho : ρ (O4), dimensionless
    rho_tolerance : τ_ρ
    eigenvalues : the eigenvalues of MQ (those of FᵀQF), descending
    realizable : |ρ| ≤ τ_ρ: line elements realize it (O1)
    screws_needed : j* (O3; positive definite targets; None otherwise)
    epsilon_min : |ρ| (O2)
    nearest : the nearest line-element target M̂ (O2), None when realizable
    """

    kind: str
    line_elements: str
    screw_elements: str
    trace_q: float
    rho: float
    rho_tolerance: float
    eigenvalues: np.ndarray
    realizable: bool
    screws_needed: int | None
    epsilon_min: float
    nearest: np.ndarray | None


def sides(target: Target6) -> dict:
    """``{"parallel": Side or None, "serial": Side or None}`` of a target (module docstring)."""
    own = "parallel" if target.form == "stiffness" else "serial"
    other = "serial" if own == "parallel" else "parallel"
    out = {own: Side(own, target.matrix, target.factor, target.factor_pinv, True), other: None}
    if target.positive_definite:
        out[other] = Side(other, *other_side(target.factor, target.factor_pinv), False)
    return out


def other_side(factor, factor_pinv):
    """``(matrix, factor, factor_pinv)`` of a positive definite target's other form, from its own
    factor L (stacks): ``M⁻¹ = L⁻ᵀ L⁻¹`` (its symmetric part), factor ``L⁻ᵀ``, whitening ``Lᵀ``."""
    G = transpose(factor_pinv)  # L⁻ᵀ: M⁻¹ = L⁻ᵀ L⁻¹
    M_inv = matmul_n(G, factor_pinv)
    return 0.5 * (M_inv + transpose(M_inv)), G, transpose(factor)


def q_matrix(F):
    """``S = FᵀQF = F_topᵀ F_bottom + F_bottomᵀ F_top`` (r × r, symmetric; O1, O4; stacks)."""
    top, bottom = F[..., :3, :], F[..., 3:, :]
    A = matmul_n(transpose(top), bottom)
    return A + transpose(A)


def screws_needed(sigma, eigenvalues, nuclear, tol):
    """j* of O3: the fewest j with ``(σ − λ₁ − … − λⱼ)/‖S‖_* ≤ τ_ρ`` (σ > 0; mirrored for σ < 0).

    >>> screws_needed(6 * 0.3, [1.3] * 3 + [-0.7] * 3, 6.0, 1e-14)  # c = 0.3, √(ab) = 1: r = 0.3
    2
    """
    lam = sorted((float(x) for x in eigenvalues), reverse=sigma > 0)
    if abs(sigma) <= tol * nuclear:
        return 0
    total = 0.0
    for j, value in enumerate(lam, start=1):
        total += value
        if (sigma - total if sigma > 0 else total - sigma) <= tol * nuclear:
            return j
    return None


def classify_side(side: Side, target: Target6) -> Classification:
    """ρ, tr QM, the eigenvalues, the verdict, j*, ε_min and M̂ of one side (O1–O4)."""
    S, w, V, lam, sigma, rho, tol, realizable, j = verdicts(side.factor, side.matrix, side.given, target.gamma,
                                                            target.positive_definite)
    sigma, rho, tol, realizable = float(sigma), float(rho), float(tol), bool(realizable)
    j = None if j < 0 else int(j)
    nearest = None
    if not realizable:
        signs = np.where(w > 0, 1.0, np.where(w < 0, -1.0, 0.0))
        E = -rho * matmul_n(V * signs[None, :], V.T)
        inner = np.eye(S.shape[0]) + E
        nearest = matmul_n(matmul_n(side.factor, inner), side.factor.T)
        nearest = 0.5 * (nearest + nearest.T)
    line, screw = _ELEMENTS[side.kind]
    return Classification(side.kind, line, screw, sigma, rho, tol, lam, realizable, j, abs(rho), nearest)


def verdicts(factor, matrix, given, gamma, positive_definite):
    """The numbers of :func:`classify_side` for stacks of one side's ``factor`` and ``matrix``
    (``given``: the target's own form; ``gamma`` γ): ``(S, w, V, λ descending, σ, ρ, τ_ρ, realizable,
    j*)``, j* −1 where :func:`classify_side` says None.  One matrix takes the Jacobi method's
    scalar path, a stack its stacked path: the same bits."""
    S = q_matrix(factor)
    w, V = eigh_jacobi(S)
    lam = w[..., ::-1]
    nuclear = np.zeros(lam.shape[:-1])
    for k in range(lam.shape[-1]):  # a fixed order
        nuclear = nuclear + np.abs(lam[..., k])
    if given:
        sigma = trace_q(matrix)
    else:
        sigma = np.zeros(lam.shape[:-1])
        for i in range(S.shape[-1]):
            sigma = sigma + S[..., i, i]
    with np.errstate(all="ignore"):
        rho = np.where(nuclear > 0, sigma / np.where(nuclear > 0, nuclear, 1.0), 0.0)
    tol = RHO_ROUNDING_FACTOR * U * np.asarray(gamma, float)
    realizable = np.abs(rho) <= tol
    if positive_definite:
        j = screws_needed_n(sigma, lam, nuclear, tol)
    else:
        j = np.where(realizable, 0, -1)
    return S, w, V, lam, sigma, rho, tol, realizable, j


def screws_needed_n(sigma, lam, nuclear, tol):
    """:func:`screws_needed` of stacks (λ descending), −1 for None."""
    bound = tol * nuclear
    seq = np.where((sigma > 0)[..., None], lam, lam[..., ::-1])
    j = np.where(np.abs(sigma) <= bound, 0, -1)
    total = np.zeros(np.shape(sigma))
    for k in range(seq.shape[-1]):
        total = total + seq[..., k]
        close = np.where(sigma > 0, sigma - total, total - sigma) <= bound
        j = np.where((j < 0) & close, k + 1, j)
    return j


def classify6(target: Target6) -> dict:
    """``{"parallel": Classification or None, "serial": Classification or None}`` (O1–O4)."""
    return {kind: (None if side is None else classify_side(side, target)) for kind, side in sides(target).items()}
