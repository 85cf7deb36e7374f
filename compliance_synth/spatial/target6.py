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

__all__ = ["Target6", "Targets6", "target6", "targets6", "equilibration6", "conditioning", "conditioning_n",
           "epsilon6", "compliance_blocks", "compliance_blocks_n", "FORMS6"]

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
    zero one): ``D M D`` is unit-free and exact (definitions: "Declared rank"); stacks ``(..., 6, 6)``."""
    diag = np.abs(np.diagonal(np.asarray(M, float), axis1=-2, axis2=-1))
    e = np.where(diag > 0, np.frexp(np.where(diag > 0, diag, 1.0))[1], 1)
    return np.ldexp(1.0, -((e - 1) // 2 + ((e - 1) % 2)))  # 2^(-ceil((e-1)/2))


def conditioning(F_pinv, M):
    """``γ = ‖ |F⁺| |M| |F⁺ᵀ| ‖₂`` (definitions: ε, γ₆, τ)."""
    return float(conditioning_n(F_pinv, M))


def conditioning_n(F_pinv, M):
    """:func:`conditioning` of stacks (an array)."""
    return sym_norm_n(congruence_n(np.abs(F_pinv), np.abs(M)))


def epsilon6(target: Target6, achieved) -> float:
    """``ε = ‖F⁺ (M̂ − M) F⁺ᵀ‖₂`` of an achieved matrix in the target's form (definitions; the
    difference formed in floats)."""
    delta = np.asarray(achieved, float) - target.matrix
    E = congruence_n(target.factor_pinv, 0.5 * (delta + delta.T))
    return float(sym_norm_n(E))


def _not_pd(field, lam_ratio):
    return SpecError(f"matrix is not positive definite: the smallest eigenvalue of its unit-free form is "
                     f"{lam_ratio:.3g} of the largest (declare `rank:` for a positive semidefinite target)", field)


@dataclass(frozen=True, eq=False)
class Targets6:
    """:func:`targets6` of a stack: each :class:`Target6` field as an array over the leading axes
    (``ok`` where valid; the other entries of a failed element are placeholders), and ``errors``:
    one :class:`~compliance_synth.errors.CsynthError` or None per element (flat, C order)."""

    ok: np.ndarray
    errors: list
    matrix: np.ndarray
    form: str
    rank: int
    factor: np.ndarray
    factor_pinv: np.ndarray
    gamma: np.ndarray
    tau: np.ndarray
    eigen_ratio: np.ndarray
    smallest_ratio: np.ndarray
    compliance: np.ndarray | None = None
    D6: np.ndarray | None = None
    centre: np.ndarray | None = None
    ell: np.ndarray | None = None
    kappa: np.ndarray | None = None

    def target(self, i) -> Target6:
        """Element ``i`` (a flat index) as a :class:`Target6` (valid elements only)."""
        lead = self.ok.shape
        k = tuple(np.unravel_index(i, lead)) if lead else ()
        pick = (lambda a: None if a is None else a[k])
        return Target6(pick(self.matrix), self.form, self.rank, pick(self.factor), pick(self.factor_pinv),
                       float(pick(self.gamma)), float(pick(self.tau)), float(pick(self.eigen_ratio)),
                       float(pick(self.smallest_ratio)), pick(self.compliance), pick(self.D6), pick(self.centre),
                       None if self.ell is None else float(pick(self.ell)),
                       None if self.kappa is None else float(pick(self.kappa)))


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
    M = np.asarray(M, float)
    if form in FORMS6 and M.shape != (6, 6):
        raise SpecError(f"expected a 6×6 matrix, got shape {M.shape}", field or form)
    stack = targets6(M, form, rank, field)
    if stack.errors[0] is not None:
        raise stack.errors[0]
    return stack.target(0)


def targets6(M, form: str, rank: int | None = None, field: str | None = None) -> Targets6:
    """:func:`target6` of a stack ``(..., 6, 6)``, one numpy pass: each element validated and
    factored by the same operations as alone (a single matrix, shape (6, 6), takes the Jacobi
    method's scalar path, a stack its stacked path: the same bits), its error (the words
    :func:`target6` raises) collected instead of raised.  A ``rank`` out of range or a ``form`` not
    known raises for the whole stack."""
    if form not in FORMS6:
        raise ValueError(f"form must be one of {FORMS6}, got {form!r}")
    field = field or form
    M = np.asarray(M, float)
    if M.shape[-2:] != (6, 6):
        raise SpecError(f"expected a 6×6 matrix, got shape {M.shape}", field)
    lead = M.shape[:-2]
    count = int(np.prod(lead, dtype=int))
    errors = [None] * count
    flat = (lambda a: np.reshape(a, (count,) + np.shape(a)[len(lead):]))

    def fail(mask, make):
        for i in np.flatnonzero(flat(mask)):
            if errors[i] is None:
                errors[i] = make(int(i))

    eye = np.eye(6)
    finite = np.all(np.isfinite(M), axis=(-1, -2))
    fail(~finite, lambda i: SpecError("matrix entries must be finite", field))
    M = np.where(finite[..., None, None], M, eye)
    diag = np.abs(np.diagonal(M, axis1=-2, axis2=-1))
    wild = np.any(np.abs(M) > ENTRY_RANGE[1], axis=(-1, -2)) | np.any((diag < ENTRY_RANGE[0]) & (diag != 0), axis=-1)
    fail(wild, lambda i: SpecError(f"matrix entries beyond {ENTRY_RANGE[1]:.0e} in magnitude, or diagonal entries "
                                   f"below {ENTRY_RANGE[0]:.0e}, are outside the range csynth computes in: choose "
                                   "other units", field))
    if rank is not None and not (isinstance(rank, int) and 1 <= rank <= 6):  # after the entries' own words
        raise next((e for e in errors if e is not None and not lead), None) or SpecError(
            f"a 6×6 target's rank is 1 to 6, got {rank!r}", "rank")
    good = finite & ~wild
    M = np.where(good[..., None, None], M, eye)
    scaled, _ = power_of_two_scale(M, (-1, -2))
    asym = np.max(np.abs(scaled - transpose(scaled)), axis=(-1, -2))
    S = 0.5 * (M + transpose(M))
    d = equilibration6(S)
    A = S * d[..., :, None] * d[..., None, :]  # D M D, exact
    w, V = eigh_jacobi(A)
    lam, vec = w[..., ::-1], V[..., ::-1]  # descending
    top = lam[..., 0]
    positive = top > 0
    fail(~positive, lambda i: SpecError("matrix is not positive semidefinite: its largest eigenvalue is not "
                                        "positive", field))
    good = good & positive
    with np.errstate(all="ignore"):
        smallest = lam[..., -1] / top
    r = 6 if rank is None else rank
    if r == 6:
        Lp = cholesky_n(A)
        pd = np.all(np.isfinite(Lp), axis=(-1, -2))
        fail(good & ~pd, lambda i: _not_pd(field, float(flat(smallest)[i])))
        good = good & pd
        Lp = np.where(good[..., None, None], Lp, eye)
        A = np.where(good[..., None, None], A, eye)
        Lp_inv = lower_inverse_n(Lp)
        F = Lp / d[..., :, None]  # L = D⁻¹ L'
        F_pinv = Lp_inv * d[..., None, :]  # L⁻¹ = L'⁻¹ D
        gamma = conditioning_n(Lp_inv, A)  # unchanged by the diagonal congruence
        ratio = np.zeros(lead)
    else:
        root = np.sqrt(np.maximum(lam[..., :r], 0.0))
        F = vec[..., :, :r] * root[..., None, :] / d[..., :, None]
        inv_root = np.where(root > 0, root, 1.0)[..., :, None]
        F_pinv = transpose(vec[..., :, :r]) * d[..., None, :] / inv_root
        gamma = conditioning_n(transpose(vec[..., :, :r]) / inv_root, A)
        with np.errstate(all="ignore"):
            ratio = lam[..., r] / top
    tau = np.maximum(TAU_FLOOR, 100.0 * U * gamma)
    fail(good & (asym > tau), lambda i: SpecError(
        f"matrix is not symmetric: entries differ by {float(flat(asym)[i]):.3g} of the largest (at most τ = "
        f"{float(flat(tau)[i]):.1e})", field))
    good = good & ~(asym > tau)
    singular = ~(tau <= TAU_LIMIT)
    fail(good & singular, lambda i: NumericallySingularError(
        f"numerically singular in this frame (τ = {float(flat(tau)[i]):.2e} > {TAU_LIMIT:.0e}): give it in or near "
        "its centre frame, or check that it is not singular", field))
    good = good & ~singular
    if r < 6:
        bad = good & (smallest < -tau)
        fail(bad, lambda i: SpecError(f"matrix is not positive semidefinite: an eigenvalue of its unit-free form is "
                                      f"{float(flat(smallest)[i]):.3g} of the largest", field))
        good = good & ~bad
        bad = good & (ratio > tau)
        fail(bad, lambda i: SpecError(f"declared rank {r}, but eigenvalue {r + 1} of its unit-free form is "
                                      f"{float(flat(ratio)[i]):.3g} of the largest (rank {r} needs at most τ = "
                                      f"{float(flat(tau)[i]):.1e})", field))
        good = good & ~bad
        with np.errstate(all="ignore"):
            low = lam[..., r - 1] / top
        bad = good & ~(lam[..., r - 1] > tau * top)
        fail(bad, lambda i: SpecError(f"declared rank {r}, but eigenvalue {r} of its unit-free form is "
                                      f"{float(flat(low)[i]):.3g} of the largest: a lower rank", field))
        good = good & ~bad
        return Targets6(good, errors, S, form, r, F, F_pinv, gamma, tau, np.maximum(ratio, 0.0), smallest)
    C = S if form == "compliance" else matmul_n(transpose(F_pinv), F_pinv)  # K⁻¹ = L⁻ᵀ L⁻¹
    C = 0.5 * (C + transpose(C))
    D6, centre, ell, kappa = compliance_blocks_n(C)
    big = ~(kappa <= KAPPA_LIMIT)
    fail(good & big, lambda i: NumericallySingularError(
        f"numerically singular: κ₆ = {float(flat(kappa)[i]):.3g} exceeds the supported limit {KAPPA_LIMIT:.0e}", field))
    good = good & ~big
    return Targets6(good, errors, S, form, 6, F, F_pinv, gamma, tau, ratio, smallest, C, D6, centre, ell, kappa)


def compliance_blocks(C):
    """``(D₆, p₀, ℓ₆, κ₆)`` of a positive definite 6×6 compliance (definitions: D₆, centre, ℓ₆, κ₆).

    D₆ = ``L₂L₂ᵀ``, L₂ the trailing 3×3 block of the Cholesky factor of C reordered ``[ω; v]``;
    p₀ the axial vector of the skew part of ``C_vω C_ωω⁻¹``.

    >>> D6, p0, ell, kappa = compliance_blocks(np.diag([4.0, 4.0, 4.0, 1.0, 1.0, 1.0]))
    >>> D6.diagonal().tolist(), p0.tolist(), ell, kappa
    ([4.0, 4.0, 4.0], [0.0, 0.0, 0.0], 2.0, 1.0)
    """
    D6, centre, ell, kappa = compliance_blocks_n(np.asarray(C, float))
    return D6, centre, float(ell), float(kappa)


def compliance_blocks_n(C):
    """:func:`compliance_blocks` of stacks ``(..., 6, 6)`` (ℓ₆ and κ₆ arrays)."""
    C = np.asarray(C, float)
    order = [3, 4, 5, 0, 1, 2]
    P = C[..., order, :][..., :, order]
    dd = equilibration6(P)
    L = cholesky_n(P * dd[..., :, None] * dd[..., None, :]) / dd[..., :, None]
    L2 = L[..., 3:, 3:]
    D6 = (L2[..., :, 0, None] * L2[..., None, :, 0] + L2[..., :, 1, None] * L2[..., None, :, 1]
          + L2[..., :, 2, None] * L2[..., None, :, 2])
    Cww = C[..., 3:, 3:]
    X = matmul(C[..., :3, 3:], spd_inverse3(Cww))
    K = 0.5 * (X - transpose(X))
    centre = np.stack([K[..., 2, 1], K[..., 0, 2], K[..., 1, 0]], axis=-1)
    wd, _ = eigh3(D6)
    ww, _ = eigh3(Cww)
    with np.errstate(all="ignore"):
        ell = np.sqrt((D6[..., 0, 0] + D6[..., 1, 1] + D6[..., 2, 2]) / (Cww[..., 0, 0] + Cww[..., 1, 1] + Cww[..., 2, 2]))
        kappa = np.maximum(wd[..., 2] / wd[..., 0], ww[..., 2] / ww[..., 0])
    kappa = np.where((wd[..., 0] > 0) & (ww[..., 0] > 0), kappa, np.inf)
    return D6, centre, ell, kappa


def singular_values(A):
    """The singular values of a small matrix, descending (one-sided Jacobi)."""
    return svd_jacobi(A)[1]
