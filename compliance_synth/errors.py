"""Domain exceptions.  The CLI prints their message on one line and exits with ``exit_code``."""
from __future__ import annotations

import functools

__all__ = ["CsynthError", "SpecError", "NumericallySingularError", "NoMechanismError", "InternalError",
           "guarded"]


class CsynthError(Exception):
    """Base of every csynth error; ``field`` is the spec field path the message is about.

    Parameters
    ----------
    message : str
        What is wrong, in one line.
    field : str, optional
        The spec field path (e.g. ``"fixed.J1"``); ``str(error)`` is then ``"field: message"``.

    Attributes
    ----------
    exit_code : int
        The CLI's exit status for this error (2; 3 for :class:`NoMechanismError`).
    field : str or None

    Examples
    --------
    >>> str(SpecError("must be symmetric", "compliance")), SpecError("x").exit_code
    ('compliance: must be symmetric', 2)
    """

    exit_code = 2

    def __init__(self, message: str, field: str | None = None):
        super().__init__(message)
        self.field = field

    def __str__(self) -> str:
        message = super().__str__()
        return f"{self.field}: {message}" if self.field else message


class SpecError(CsynthError, ValueError):
    """The input is invalid: wrong shape, not symmetric positive definite, contradictory choices."""

    exit_code = 2


class NumericallySingularError(SpecError):
    """The behaviour is beyond what double precision synthesizes reliably (a :class:`SpecError`, exit 2).

    Its intrinsic condition number κ exceeds ``tolerances.KAPPA_LIMIT``, or its tolerance τ in the
    frame it was given in exceeds ``tolerances.TAU_LIMIT`` (its entries fix the behaviour only to
    that relative accuracy: give it in or near its centre frame).

    Examples
    --------
    >>> import numpy as np
    >>> from compliance_synth.behaviour.target import check_behaviour
    >>> try:
    ...     check_behaviour(np.diag([1.0, 1e-20, 1.0]), "compliance")
    ... except NumericallySingularError as exc:
    ...     print(isinstance(exc, SpecError), str(exc).startswith("compliance: numerically singular"))
    True True
    """


class NoMechanismError(CsynthError):
    """A valid specification for which no admissible mechanism was found (exit 3)."""

    exit_code = 3


class InternalError(CsynthError):
    """A defect of csynth, not of the input: an exception the engine did not expect (exit 2 from a
    single command, the status ``internal error`` in ``batch``).  The original is ``__cause__``."""

    exit_code = 2


def guarded(function):
    """Let a public engine function raise only :class:`CsynthError` subclasses: any other exception
    (a numpy ``LinAlgError``, an ``IndexError`` ...) becomes an :class:`InternalError` naming it.

    Parameters
    ----------
    function : callable
        The function to wrap (a decorator).

    Returns
    -------
    callable
        The wrapped function, with ``function``'s name and docstring.

    Raises
    ------
    InternalError
        From the wrapper, for any exception of ``function`` other than a :class:`CsynthError`
        (the original is its ``__cause__``).

    Examples
    --------
    >>> @guarded
    ... def first(items):
    ...     return items[0]
    >>> first([])
    Traceback (most recent call last):
    ...
    compliance_synth.errors.InternalError: internal error: IndexError: list index out of range
    """

    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        try:
            return function(*args, **kwargs)
        except CsynthError:
            raise
        except Exception as exc:
            raise InternalError(f"internal error: {type(exc).__name__}: {exc}") from exc

    return wrapper
