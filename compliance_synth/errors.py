"""Domain exceptions.  The CLI prints their message on one line and exits with ``exit_code``."""
from __future__ import annotations

__all__ = ["CsynthError", "SpecError", "NumericallySingularError", "NoMechanismError"]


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
