"""Field types shared by the spec and mechanism models, and error formatting.

Numbers are strict: YAML ints and floats only (no strings, no booleans), finite, and ints
must fit a float.  Every model forbids unknown keys.
"""
from __future__ import annotations

import math
from typing import Annotated

from pydantic import BaseModel, BeforeValidator, ConfigDict, ValidationError, WithJsonSchema

from compliance_synth.errors import CsynthError

__all__ = ["Number", "Point", "Row", "Matrix", "Strict", "SchemaError", "format_validation_error"]


def _number(value):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"expected a number, got {type(value).__name__} {value!r:.40}")
    try:
        f = float(value)
    except OverflowError:
        raise ValueError("integer too large for a floating-point number") from None
    if not math.isfinite(f):
        raise ValueError(f"expected a finite number, got {value!r}")
    return f


Number = Annotated[float, BeforeValidator(_number), WithJsonSchema({"type": "number"})]


def _pair(value):
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ValueError("expected a pair [x, y]")
    return [_number(v) for v in value]


def _row(value):
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise ValueError("expected a row of 3 numbers")
    return [_number(v) for v in value]


def _matrix(value):
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise ValueError("expected a 3x3 matrix (three rows of three numbers)")
    out = []
    for i, row in enumerate(value):
        try:
            out.append(_row(row))
        except ValueError as exc:
            raise ValueError(f"row {i + 1}: {exc}") from None
    return out


_PAIR_SCHEMA = {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}
Point = Annotated[list[float], BeforeValidator(_pair), WithJsonSchema(_PAIR_SCHEMA)]
Row = Annotated[list[float], BeforeValidator(_row)]
Matrix = Annotated[list[list[float]], BeforeValidator(_matrix), WithJsonSchema(
    {"type": "array", "minItems": 3, "maxItems": 3,
     "items": {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3}})]


class Strict(BaseModel):
    """Base model: unknown keys are errors."""

    model_config = ConfigDict(extra="forbid", strict=False)


class SchemaError(CsynthError):
    """A file does not match its schema (exit 2)."""

    exit_code = 2


def _loc(loc) -> str:
    parts = []
    for p in loc:
        if isinstance(p, int):
            parts.append(f"[{p}]")
        else:
            parts.append(("." if parts else "") + str(p))
    return "".join(parts)


def format_validation_error(exc: ValidationError) -> list[str]:
    """One ``field.path: message`` line per pydantic error."""
    lines = []
    for err in exc.errors(include_url=False):
        loc = [p for p in err["loc"] if not (isinstance(p, str) and (p.startswith("function-") or p in (
            "list[float]", "list[list[float]]")))]
        msg = err["msg"]
        if msg.startswith("Value error, "):
            msg = msg[len("Value error, "):]
        if err["type"] == "extra_forbidden":
            msg = "unknown key"
        elif err["type"] == "missing":
            msg = "required key missing"
        where = _loc(loc)
        lines.append(f"{where}: {msg}" if where else msg)
    return lines
