"""A validated 6×6 target (docs/definitions.md, "Spatial behaviours (6×6): definitions").

:func:`target6` checks a 6×6 compliance or stiffness — finite, in csynth's range, symmetric within
τ, positive definite, or positive semidefinite of a declared rank — and computes its factor
(``M = F Fᵀ``: the Cholesky factor L, or ``D⁻¹ V_r √Λ_r`` at rank r), ``F⁺``, γ₆ (γ_r), τ, and for a
positive definite target the blocks of its compliance: D₆, the centre p₀, ℓ₆ and κ₆.  Elementwise
arithmetic, the portable Cholesky and Jacobi methods: the same bits on every CPU.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from compliance_synth.errors import NumericallySingularError, SpecError
from compliance_synth.numerics.jacobi import eigh3, eigh_jacobi, svd_jacobi
from compliance_synth.numerics.linalg3 import U, matmul, power_of_two_scale, spd_inverse3
from compliance_synth.numerics.linalgn import cholesky_n, congruence_n, lower_inverse_n, matmul_n, sym_norm_n, transpose
from compliance_synth.tolerances import ENTRY_RANGE, KAPPA_LIMIT, TAU_FLOOR, TAU_LIMIT

__all__ = ["Target6", "target6", "equilibration6", "conditioning", "epsilon6", "FORMS6"]

FORMS6 = ("compliance", "stiffness")


@dataclass(frozen=True, eq=False)
class Target6:
    """A validated 6×6 target.

    Attributes
    ----------
    matrix : (6, 6) its symmetric part, in ``form``
    form : "compliance" or "stiffness"
    rank : 1..6 (6: positive definite)
    factor : (6, r) ``F`` with ``matrix = F Fᵀ`` (the lower Cholesky factor L at rank 6)
    factor_pinv : (r, 6) ``F⁺`` (``L⁻¹`` at rank 6)
    gamma : γ₆ (γ_r), the input conditioning
    tau : ``max(1e-9, 100 u γ)``
    eigen_ratio : ``λ_{r+1}/λ₁`` of the unit-free form at a declared rank r < 6 (0 at rank 6)
    smallest_ratio : ``λ₆/λ₁`` of the unit-free form ``D M D`` (PSD: ≥ −τ)
    compliance : (6, 6) the compliance (``matrix`` or its inverse) when positive definite, else None
    D6, centre, ell, kappa : D₆, p₀, ℓ₆, κ₆ (positive definite only; None otherwise)
    """

    matrix: np.ndarray
    form: str
    rank: int
    factor: np.ndarray
    factor_pinv: np.ndarray
    gamma: float
    tau: float
    eigen_ratio: float
    smallest_ratio: float
    compliance: np.ndarray | None = None
    D6: np.ndarray | None = None
    centre: np.ndarray | None = None
    ell: float | None = None
    kappa: float | None = None

    @property
    def positive_definite(self) -> bool:
        return self.rank == 6


def equilibration6(M):
    """``d``: powers of two with ``d_i² M_ii`` in [0.5, 2) for each non-zero diagonal entry (1 for a
    zero one): ``D M D`` is unit-free and exact (definitions: "Declared rank")."""
    diag = np.abs(np.diagonal(np.asarray(M, float)))
    e = np.where(diag > 0, np.frexp(np.where(diag > 0, diag, 1.0))[1], 1)
    return np.ldexp(1.0, -((e - 1) // 2 + ((e - 1) % 2)))  # 2^(-ceil((e-1)/2))


def conditioning(F_pinv, M):
    """``γ = ‖ |F⁺| |M| |F⁺ᵀ| ‖₂`` (definitions: ε, γ₆, τ)."""
    A = np.abs(F_pinv)
    return float(sym_norm_n(congruence_n(A, np.abs(M))))


def epsilon6(target: Target6, achieved) -> float:
    """``ε = ‖F⁺ (M̂ − M) F⁺ᵀ‖₂`` of an achieved matrix in the target's form (definitions; the
    difference formed in floats)."""
    delta = np.asarray(achieved, float) - target.matrix
    E = congruence_n(target.factor_pinv, 0.5 * (delta + delta.T))
    return float(sym_norm_n(E))


def _not_pd(field, lam_ratio):
    return SpecError(f"matrix is not positive definite: the smallest eigenvalue of its unit-free form is "
                     f"{lam_ratio:.3g} of the largest (declare `rank:` for a positive semidefinite target)", field)


def target6(M, form: str, rank: int | None = None, field: str | None = None) -> Target6:
    """Validate a 6×6 compliance or stiffness (definitions: "Spatial behaviours").

    Parameters
    ----------
    M : array_like (6, 6)
    form : {"compliance", "stiffness"}
    rank : int or None
        A declared rank 1..6; None: positive definite (6).
    field : str or None
        The spec field errors name (default ``form``).

    Raises
    ------
    SpecError
        Not finite, out of range, not symmetric within τ, not positive definite (no rank declared),
        not positive semidefinite or not of the declared rank; NumericallySingularError for τ > 1e-2
        or κ₆ > 1e10.

    Examples
    --------
    >>> t = target6(np.diag([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]), "stiffness")
    >>> t.rank, t.tau, round(t.ell, 6)
    (6, 1e-09, 1.724231)
    """
    if form not in FORMS6:
        raise ValueError(f"form must be one of {FORMS6}, got {form!r}")
    field = field or form
    M = np.asarray(M, float)
    if M.shape != (6, 6):
        raise SpecError(f"expected a 6×6 matrix, got shape {M.shape}", field)
    if not np.all(np.isfinite(M)):
        raise SpecError("matrix entries must be finite", field)
    diag = np.abs(np.diagonal(M))
    if np.any(np.abs(M) > ENTRY_RANGE[1]) or np.any((diag < ENTRY_RANGE[0]) & (diag != 0)):
        raise SpecError(f"matrix entries beyond {ENTRY_RANGE[1]:.0e} in magnitude, or diagonal entries below "
                        f"{ENTRY_RANGE[0]:.0e}, are outside the range csynth computes in: choose other units", field)
    if rank is not None and not (isinstance(rank, int) and 1 <= rank <= 6):
        raise SpecError(f"a 6×6 target's rank is 1 to 6, got {rank!r}", "rank")
    scaled, _ = power_of_two_scale(M, (-1, -2))
    asym = float(np.max(np.abs(scaled - scaled.T)))
    S = 0.5 * (M + M.T)
    d = equilibration6(S)
    A = S * d[:, None] * d[None, :]  # D M D, exact
    w, V = eigh_jacobi(A)
    lam, vec = w[::-1], V[:, ::-1]  # descending
    top = float(lam[0])
    if not top > 0:
        raise SpecError("matrix is not positive semidefinite: its largest eigenvalue is not positive", field)
    smallest = float(lam[-1] / top)
    r = 6 if rank is None else rank
    if r == 6:
        Lp = cholesky_n(A)
        if not np.all(np.isfinite(Lp)):
            raise _not_pd(field, smallest)
        Lp_inv = lower_inverse_n(Lp)
        F = Lp / d[:, None]  # L = D⁻¹ L'
        F_pinv = Lp_inv * d[None, :]  # L⁻¹ = L'⁻¹ D
        gamma = conditioning(Lp_inv, A)  # unchanged by the diagonal congruence
        ratio = 0.0
    else:
        root = np.sqrt(np.maximum(lam[:r], 0.0))
        F = vec[:, :r] * root / d[:, None]
        F_pinv = vec[:, :r].T * d[None, :] / np.where(root > 0, root, 1.0)[:, None]
        gamma = conditioning(vec[:, :r].T / np.where(root > 0, root, 1.0)[:, None], A)
        ratio = float(lam[r] / top)
    tau = max(TAU_FLOOR, 100.0 * U * gamma)
    if asym > tau:
        raise SpecError(f"matrix is not symmetric: entries differ by {asym:.3g} of the largest (at most τ = "
                        f"{tau:.1e})", field)
    if not tau <= TAU_LIMIT:
        raise NumericallySingularError(f"numerically singular in this frame (τ = {tau:.2e} > {TAU_LIMIT:.0e}): "
                                       "give it in or near its centre frame, or check that it is not singular", field)
    if r < 6:
        if smallest < -tau:
            raise SpecError(f"matrix is not positive semidefinite: an eigenvalue of its unit-free form is "
                            f"{smallest:.3g} of the largest", field)
        if ratio > tau:
            raise SpecError(f"declared rank {r}, but eigenvalue {r + 1} of its unit-free form is {ratio:.3g} of the "
                            f"largest (rank {r} needs at most τ = {tau:.1e})", field)
        if not lam[r - 1] > tau * top:
            raise SpecError(f"declared rank {r}, but eigenvalue {r} of its unit-free form is "
                            f"{float(lam[r - 1] / top):.3g} of the largest: a lower rank", field)
        return Target6(S, form, r, F, F_pinv, gamma, tau, max(ratio, 0.0), smallest)
    C = S if form == "compliance" else matmul_n(transpose(F_pinv), F_pinv)  # K⁻¹ = L⁻ᵀ L⁻¹
    C = 0.5 * (C + C.T)
    D6, centre, ell, kappa = compliance_blocks(C)
    if not kappa <= KAPPA_LIMIT:
        raise NumericallySingularError(f"numerically singular: κ₆ = {kappa:.3g} exceeds the supported limit "
                                       f"{KAPPA_LIMIT:.0e}", field)
    return Target6(S, form, 6, F, F_pinv, gamma, tau, ratio, smallest, C, D6, centre, ell, kappa)


def compliance_blocks(C):
    """``(D₆, p₀, ℓ₆, κ₆)`` of a positive definite 6×6 compliance (definitions: D₆, centre, ℓ₆, κ₆).

    D₆ = ``L₂L₂ᵀ``, L₂ the trailing 3×3 block of the Cholesky factor of C reordered ``[ω; v]``;
    p₀ the axial vector of the skew part of ``C_vω C_ωω⁻¹``.

    >>> D6, p0, ell, kappa = compliance_blocks(np.diag([4.0, 4.0, 4.0, 1.0, 1.0, 1.0]))
    >>> D6.diagonal().tolist(), p0.tolist(), ell, kappa
    ([4.0, 4.0, 4.0], [0.0, 0.0, 0.0], 2.0, 1.0)
    """
    C = np.asarray(C, float)
    order = [3, 4, 5, 0, 1, 2]
    P = C[np.ix_(order, order)]
    dd = equilibration6(P)
    L = cholesky_n(P * dd[:, None] * dd[None, :]) / dd[:, None]
    L2 = L[3:, 3:]
    D6 = L2[:, 0, None] * L2[None, :, 0] + L2[:, 1, None] * L2[None, :, 1] + L2[:, 2, None] * L2[None, :, 2]
    Cww = C[3:, 3:]
    X = matmul(C[:3, 3:], spd_inverse3(Cww))
    K = 0.5 * (X - X.T)
    centre = np.array([K[2, 1], K[0, 2], K[1, 0]])
    wd, _ = eigh3(D6)
    ww, _ = eigh3(Cww)
    ell = math.sqrt(float(D6[0, 0] + D6[1, 1] + D6[2, 2]) / float(Cww[0, 0] + Cww[1, 1] + Cww[2, 2]))
    kappa = max(float(wd[2] / wd[0]), float(ww[2] / ww[0]))
    if not (wd[0] > 0 and ww[0] > 0):
        kappa = math.inf
    return D6, centre, ell, kappa


def singular_values(A):
    """The singular values of a small matrix, descending (one-sided Jacobi)."""
    return svd_jacobi(A)[1]
