"""A target behaviour validated and normalized once, for every layer that needs it.

A spec's (or a mechanism file's) matrix is checked by :func:`assess_behaviours` — finite,
symmetric within τ, positive definite, κ and τ within their limits — which also computes its
normalization (centre, ℓ, κ, the whitened frame; Eqs. 27, 54, 60) and τ.  A :class:`Target` keeps
all of it, so synthesis, the verifier, the quality report and the diagram use one normalization
instead of each computing its own (once a spec, not once per layer).

The normalization's maps (``A``, ``A⁻¹``) do not depend on the form the behaviour is given in —
the whitened frame is that of the behaviour — so a target given as a stiffness serves a serial
synthesis, which works on the compliance, through the same maps: only the whitened matrix is
inverted (:meth:`Target.normalization_in`; well conditioned, ≈ diag(c_φ/2, c_φ/2, c_φ)).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from compliance_synth.behaviour.accuracy import tolerance
from compliance_synth.behaviour.duality import FORMS
from compliance_synth.behaviour.frames import (Normalization, inverse_in_frame, normalization,
                                               symmetric_part)
from compliance_synth.errors import NumericallySingularError, SpecError
from compliance_synth.numerics.jacobi import eigh3
from compliance_synth.numerics.linalg3 import cholesky3, congruence, lower_inverse3, spd_inverse3
from compliance_synth.tolerances import ASYMMETRY_NAMED, ENTRY_RANGE, KAPPA_LIMIT, NEARLY_SINGULAR, TAU_LIMIT


__all__ = ["Target", "assess_target", "target_of", "assess_behaviours", "check_behaviour", "as_matrix"]

_FORMS = ("compliance", "stiffness")


@dataclass(frozen=True, eq=False)
class Target:
    """A validated behaviour: its symmetric part, normalization and τ (a single one or a stack).

    Attributes
    ----------
    matrix : (..., 3, 3) the symmetric part of the matrix as given, in ``form``
    form : "compliance" or "stiffness"
    normalization : frames.Normalization of ``matrix`` (its ``whitened`` in ``form``)
    tau : (...) the tolerance τ of ``matrix`` (docs/definitions.md)
    given : the matrix exactly as the user gave it (what a file records), or None when it is ``matrix``
    principal : the principal form the spec gave (``centre``, ``translational``, ``angle``,
        ``rotational``; :mod:`compliance_synth.behaviour.principal`) that ``matrix`` was computed
        from, or None when the spec gave the matrix (a file records it beside the matrix)
    """

    matrix: np.ndarray
    form: str
    normalization: Normalization
    tau: np.ndarray
    given: np.ndarray | None = None
    principal: dict | None = None

    @property
    def as_given(self):
        """The matrix as the user gave it (its symmetric part is :attr:`matrix`)."""
        return self.matrix if self.given is None else self.given

    @property
    def centre(self):
        """The compliance / stiffness centre (Eqs. 54, 60), in length units."""
        return self.normalization.centre

    @property
    def ell(self):
        """The characteristic length ℓ = sqrt(tr D / c_φ)."""
        return self.normalization.ell

    @property
    def kappa(self):
        """The intrinsic condition number κ = λ_max(D) / λ_min(D)."""
        return self.normalization.kappa

    def normalization_in(self, form: str) -> Normalization:
        """The normalization with its whitened matrix in ``form`` (the same maps).

        Parameters
        ----------
        form : {"compliance", "stiffness"}

        Returns
        -------
        Normalization
            This target's own when ``form`` is its form; else with the whitened matrix inverted.
        """
        if form == self.form:
            return self.normalization
        return dataclasses.replace(self.normalization, whitened=symmetric_part(spd_inverse3(self.normalization.whitened)))

    def matrix_in(self, form: str) -> np.ndarray:
        """The behaviour in ``form``, inverted in the whitened frame when it is the other form.

        ``K = Aᵀ (A C Aᵀ)⁻¹ A`` or ``C = A⁻¹ (A⁻ᵀ K A⁻¹)⁻¹ A⁻ᵀ`` (:func:`frames.inverse_in_frame`,
        without normalizing again).

        Parameters
        ----------
        form : {"compliance", "stiffness"}

        Returns
        -------
        ndarray, shape (..., 3, 3)
        """
        return self.matrix if form == self.form else self.inverse(self.matrix, self.form)

    def inverse(self, X, form: str) -> np.ndarray:
        """``X⁻¹`` for a behaviour given as ``form`` near this target, inverted in this target's whitened frame.

        E.g. the matrix a mechanism achieves: inverted where it is well conditioned.  Parameters
        and result as for :func:`frames.inverse_in_frame` (``X`` ``(..., 3, 3)`` given as ``form``;
        its inverse, in the other form), with this target's normalization.
        """
        return inverse_in_frame(self.normalization, X, form)

    def take(self, i):
        """Element ``i`` of a one-dimensional stack, as a single target.

        Parameters
        ----------
        i : int

        Returns
        -------
        Target
        """
        return Target(self.matrix[i], self.form, self.normalization.take(i), np.asarray(self.tau)[i])


def assess_target(M, form: str, field: str | None = None):
    """Validate and normalize a stack of behaviours, element by element.

    Parameters
    ----------
    M : array_like, shape (S, 3, 3)
    form : {"compliance", "stiffness"}
    field : str or None
        The field path errors name (default: ``form``).

    Returns
    -------
    target : Target
        Of the stack (leading shape ``(S,)``); a bad element's matrix is replaced by the identity
        (and normalized as such) so the stack goes on.
    errors : list, length S
        None or the :class:`~compliance_synth.errors.SpecError` of element ``s``
        (:func:`assess_behaviours`).

    Raises
    ------
    ValueError
        An unknown ``form``.
    """
    if form not in _FORMS:
        raise ValueError(f"form must be one of {_FORMS}, got {form!r}")
    sym, errors, n, tau = assess_behaviours(M, form, field)
    bad = np.array([e is not None for e in errors], dtype=bool)
    if bad.any():
        sym[bad] = np.diag([1.0, 1.0, 1.0])
        n = normalization(sym, form)
    return Target(sym, form, n, tau), errors


def target_of(M, form: str, field: str | None = None) -> Target:
    """One validated target.

    Parameters
    ----------
    M : array_like, shape (3, 3), or Target
        A Target is returned as it is.
    form : {"compliance", "stiffness"}
    field : str or None
        The field path an error names (default: ``form``).

    Returns
    -------
    Target
        ``given`` holds ``M`` where it differs from its symmetric part.

    Raises
    ------
    SpecError
        That of :func:`check_behaviour` (not finite, not symmetric within τ, not positive
        definite; :class:`NumericallySingularError` for κ or τ beyond their limits).
    """
    if isinstance(M, Target):
        return M
    M = as_matrix(M, field or form)
    target, errors = assess_target(M[None], form, field)
    if errors[0] is not None:
        raise errors[0]
    one = target.take(0)
    return one if np.array_equal(M, one.matrix) else dataclasses.replace(one, given=M)


# --- the checks a behaviour matrix gets (a spec's, a mechanism file's target, the API's) --------

def assess_behaviours(M, form: str, field: str | None = None):
    """Validate a stack of behaviour matrices at once.

    An element is refused when it is not finite, outside the range csynth computes in
    (``ENTRY_RANGE``), not positive definite (c_φ ≤ 0 or λ_min(D) ≤ 0), κ > ``KAPPA_LIMIT`` or
    τ > ``TAU_LIMIT`` (:class:`NumericallySingularError`), or not symmetric — replacing it by its
    symmetric part changes it by ε (the antisymmetric part whitened by the symmetric part's
    Cholesky factor, ``‖L⁻¹ N L⁻ᵀ‖₂``) beyond τ (docs/definitions.md, "Symmetry and numerical
    singularity": below τ the skew part is rounding, e.g. of ``K = inv(C)``, and the symmetric
    part is used silently).

    Parameters
    ----------
    M : array_like, shape (S, 3, 3)
        Behaviour matrices.
    form : {"compliance", "stiffness"}
        Their form.
    field : str, optional
        The spec field the errors name (default ``form``).

    Returns
    -------
    sym : ndarray, shape (S, 3, 3)
        The symmetric parts (the identity in place of a non-finite element).
    errors : list of SpecError or None, length S
        ``errors[s]`` None, or the :class:`SpecError` (or :class:`NumericallySingularError`) for
        element ``s``; nothing is raised.
    normalization : Normalization
        Of the symmetric parts, stack shape ``(S,)``.
    tau : ndarray, shape (S,)
        The tolerance of each symmetric part (:func:`accuracy.tolerance`; NaN where not judged).

    Examples
    --------
    >>> M = np.stack([np.diag([2.0, 1.0, 0.5]), np.diag([1.0, -1.0, 1.0])])
    >>> sym, errors, n, tau = assess_behaviours(M, "compliance")
    >>> sym.shape, [e is None for e in errors], tau.shape
    ((2, 3, 3), [True, False], (2,))
    """
    field = field or form
    M = np.asarray(M, dtype=float)
    S = M.shape[0]
    finite = np.all(np.isfinite(M), axis=(-1, -2))
    M = np.where(finite[:, None, None], M, np.eye(3))
    sym = symmetric_part(M)
    n = normalization(sym, form)
    with np.errstate(all="ignore"):
        pd = np.isfinite(n.c_phi) & (n.c_phi > 0) & (n.lambda_min > 0) & np.isfinite(n.kappa)
        X = FORMS[form].element_map(n)  # the whitening map of this form's elements
        good = pd & finite & (n.kappa <= KAPPA_LIMIT)
        if np.array_equal(M, np.swapaxes(M, -1, -2)):
            eps_sym = np.zeros(S)  # exactly symmetric (the usual case): no asymmetry to whiten
        else:
            W = congruence(X, sym)
            W = symmetric_part(W)
            W = np.where(good[:, None, None], W, np.eye(3))
            L = cholesky3(W)  # NaN, not an exception, where rounding made W indefinite
            skew = congruence(X, 0.5 * M - 0.5 * np.swapaxes(M, -1, -2))
            Li = lower_inverse3(L)
            A = congruence(Li, skew)  # antisymmetric: its 2-norm is the norm of its three entries
            eps_sym = np.sqrt(A[:, 0, 1] ** 2 + A[:, 0, 2] ** 2 + A[:, 1, 2] ** 2)
    errors = [None] * S
    with np.errstate(invalid="ignore"):
        diag = np.abs(np.diagonal(M, axis1=-2, axis2=-1))
        in_range = (np.all(np.abs(M) <= ENTRY_RANGE[1], axis=(-1, -2))
                    & np.all((diag >= ENTRY_RANGE[0]) | (diag == 0), axis=-1))
    with np.errstate(all="ignore"):
        judged = good & in_range  # τ of the others would over- or underflow; they are refused anyway
        tau = (tolerance(sym, form, n) if judged.all() else
               np.where(judged, tolerance(np.where(judged[:, None, None], sym, np.eye(3)), form), np.nan))
    eps_sym = np.where(np.isfinite(eps_sym), eps_sym, np.inf)
    for s in np.nonzero(~(good & in_range & (tau <= TAU_LIMIT) & (eps_sym <= tau)))[0]:
        if not finite[s]:
            errors[s] = SpecError("matrix entries must be finite", field)
        elif not in_range[s]:
            errors[s] = SpecError(f"matrix entries beyond {ENTRY_RANGE[1]:.0e} in magnitude, or diagonal "
                                  f"entries below {ENTRY_RANGE[0]:.0e}, are outside the range csynth "
                                  "computes in (their sums and products over- or underflow): choose other units", field)
        elif not pd[s] and _asymmetric_pair(M[s], form) is not None:  # a typo in one entry: name the pair
            errors[s] = SpecError(f"matrix is not symmetric: {_asymmetric_pair(M[s], form)}", field)
        elif not pd[s]:
            errors[s] = SpecError(f"matrix is not positive definite: {_indefinite_reason(sym[s], form)}", field)
        elif not n.kappa[s] <= KAPPA_LIMIT:
            errors[s] = NumericallySingularError(
                f"numerically singular: intrinsic condition number κ = {n.kappa[s]:.3g} exceeds "
                f"the supported limit {KAPPA_LIMIT:.0e} (check that it is not singular, e.g. the axes "
                "of a cable suspension through one point)", field)
        elif not tau[s] <= TAU_LIMIT:
            errors[s] = NumericallySingularError(
                f"numerically singular in this frame (τ = {tau[s]:.2e} > {TAU_LIMIT:.0e}: its entries fix "
                "the behaviour only to that relative accuracy): give it in or near its centre frame, or "
                "check that it is not singular (e.g. the axes of a cable suspension through one point)", field)
        else:
            pair = _asymmetric_pair(M[s], form)
            errors[s] = SpecError(f"matrix is not symmetric: {pair + '; ' if pair else ''}its symmetric part differs "
                                  f"from it by ε = {eps_sym[s]:.2e} > τ = {tau[s]:.2e}", field)
    return sym, errors, n, tau


def _asymmetric_pair(M, form):
    """``"C[0][1] = 2 but C[1][0] = 0"`` for the pair of entries (rows and columns from 0) that differ
    most, relative to the larger, when some pair differs by more than :data:`~compliance_synth.tolerances.ASYMMETRY_NAMED`; else None."""
    worst, where = 0.0, None
    for i, j in ((0, 1), (0, 2), (1, 2)):
        a, b = float(M[i, j]), float(M[j, i])
        big = max(abs(a), abs(b))
        if big > 0 and abs(a - b) > ASYMMETRY_NAMED * big and abs(a - b) / big > worst:
            worst, where = abs(a - b) / big, (i, j, a, b)
    if where is None:
        return None
    i, j, a, b = where
    sym = "C" if form == "compliance" else "K"
    return f"{sym}[{i}][{j}] = {a:.6g} but {sym}[{j}][{i}] = {b:.6g} (rows and columns from 0)"


def _indefinite_reason(M, form):
    """Why a symmetric behaviour is not positive definite, in the user's terms: a diagonal entry ≤ 0,
    or the translational block, or the coupling entries too large for the diagonal (the smallest
    eigenvalue of the matrix as given, by the portable Jacobi method, and the likely cause)."""

    sym = "C" if form == "compliance" else "K"
    lam = eigh3(M)[0]
    smallest = f"its smallest eigenvalue is {lam[0]:.3g} (largest {lam[2]:.3g})"
    for i in range(3):
        if not M[i, i] > 0:
            return f"{sym}[{i}][{i}] = {M[i, i]:.6g} ≤ 0, and every diagonal entry must be positive; {smallest}"
    d = 1.0 / np.sqrt(np.diagonal(M))  # the unit-free form of M: unit diagonal (a congruence: same signs)
    unit_smallest = eigh3(M * d[:, None] * d[None, :])[0][0]
    if unit_smallest > -NEARLY_SINGULAR:
        return (f"it is singular or nearly so in its own digits ({smallest}; of its unit-diagonal form "
                f"{unit_smallest:.2g}): rigid or free in a direction, e.g. a cable "
                "suspension whose axes all pass through one point; csynth realizes only positive definite targets")
    if not M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0] > 0:
        return (f"{smallest}: the translational block {sym}[0..1][0..1] is not positive definite ({sym}[0][1]² ≥ "
                f"{sym}[0][0]·{sym}[1][1]); check {sym}[0][1] = {M[0, 1]:.6g}")
    return (f"{smallest}: the coupling entries {sym}[0][2] = {M[0, 2]:.6g} and {sym}[1][2] = {M[1, 2]:.6g} are "
            f"too large for the diagonal (the translational block at the centre, D = A − b bᵀ/{sym}[2][2], is not "
            "positive definite); check their signs and units (a length times the rotational entry: "
            "docs/conventions.md)")


def as_matrix(M, field: str):
    """``M`` as a float (3, 3) array.

    Parameters
    ----------
    M : array_like
    field : str
        The field path an error names.

    Returns
    -------
    ndarray, shape (3, 3)

    Raises
    ------
    SpecError
        Not numbers, or not 3×3.
    """
    try:
        M = np.array(M, dtype=float)
    except (TypeError, ValueError):
        raise SpecError("expected a 3x3 matrix of numbers", field) from None
    if M.shape != (3, 3):
        raise SpecError(f"expected a 3x3 matrix, got shape {M.shape}", field)
    return M


def check_behaviour(M, form: str, field: str | None = None):
    """Validate one behaviour matrix; return its symmetric part as a float (3, 3) array.

    Parameters
    ----------
    M : array_like, shape (3, 3)
    form : {"compliance", "stiffness"}
    field : str or None
        The field path an error names (default: ``form``).

    Returns
    -------
    ndarray, shape (3, 3)

    Raises
    ------
    SpecError
        not 3×3, not finite, outside the entry range, not symmetric, or not positive definite
        (see :func:`assess_behaviours`).
    NumericallySingularError
        κ > ``KAPPA_LIMIT`` or τ > ``TAU_LIMIT``.

    Examples
    --------
    >>> check_behaviour([[2.0, 0.1, 0.0], [0.1, 1.0, 0.0], [0.0, 0.0, 0.5]], "compliance").shape
    (3, 3)
    >>> try:
    ...     check_behaviour(np.diag([1.0, -1.0, 1.0]), "compliance", "spec.compliance")
    ... except SpecError as exc:
    ...     print(exc.field)
    spec.compliance
    """
    field = field or form
    M = as_matrix(M, field)
    sym, errors, _, _ = assess_behaviours(M[None], form, field)
    if errors[0] is not None:
        raise errors[0]
    return sym[0]
