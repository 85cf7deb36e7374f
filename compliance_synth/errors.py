"""Domain exceptions.  The CLI prints their message on one line and exits with ``exit_code``."""
from __future__ import annotations

import functools

__all__ = ["CsynthError", "SpecError", "NumericallySingularError", "NoMechanismError", "InternalError",
           "guarded"]


class CsynthError(Exception):
    """Base of every csynth error; ``field`` is the spec field path the message is about."""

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
    """The behaviour's intrinsic condition number is beyond what double precision synthesizes reliably."""


class NoMechanismError(CsynthError):
    """A valid specification for which no admissible mechanism was found (exit 3)."""

    exit_code = 3


class InternalError(CsynthError):
    """A defect of csynth, not of the input: an exception the engine did not expect (exit 2 from a
    single command, the status ``internal error`` in ``batch``).  The original is ``__cause__``."""

    exit_code = 2


def guarded(function):
    """Let a public engine function raise only :class:`CsynthError` subclasses: any other exception
    (a numpy ``LinAlgError``, an ``IndexError`` ...) becomes an :class:`InternalError` naming it."""

    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        try:
            return function(*args, **kwargs)
        except CsynthError:
            raise
        except Exception as exc:
            raise InternalError(f"internal error: {type(exc).__name__}: {exc}") from exc

    return wrapper
