"""A target behaviour validated and normalized once, for every layer that needs it.

A spec's (or a mechanism file's) matrix is checked by :func:`frames.assess_behaviours` — finite,
symmetric within τ, positive definite, κ and τ within their limits — which also computes its
normalization (centre, ℓ, κ, the whitened frame; Eqs. 27, 54, 60) and τ.  A :class:`Target` keeps
all of it, so synthesis, the verifier, the quality report and the diagram use one normalization
instead of each computing its own (issue 18: the same target was normalized nine times a spec).

The normalization's maps (``A``, ``A⁻¹``) do not depend on the form the behaviour is given in —
the whitened frame is that of the behaviour — so a target given as a stiffness serves a serial
synthesis, which works on the compliance, through the same maps: only the whitened matrix is
inverted (:meth:`Target.normalization_in`; well conditioned, ≈ diag(c_φ/2, c_φ/2, c_φ)).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .frames import Normalization, as_matrix, assess_behaviours, inverse_in_frame, symmetric_part
from .linalg3 import spd_inverse3

__all__ = ["Target", "assess_target", "target_of"]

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
    """

    matrix: np.ndarray
    form: str
    normalization: Normalization
    tau: np.ndarray
    given: np.ndarray | None = None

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
        (:func:`frames.assess_behaviours`).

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
        from .frames import normalization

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
        That of :func:`frames.check_behaviour` (not finite, not symmetric within τ, not positive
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
