"""Field types shared by the spec and mechanism models, and error formatting.

Numbers are strict: YAML ints and floats only (no strings, no booleans), finite, and ints
must fit a float.  Every model forbids unknown keys.
"""
from __future__ import annotations

import math
import re
from typing import Annotated

from pydantic import BaseModel, BeforeValidator, ConfigDict, ValidationError, WithJsonSchema

from compliance_synth.errors import CsynthError

from .yaml_loader import Underflow

__all__ = ["Number", "Point", "Row", "Matrix", "Strict", "SchemaError", "format_validation_error", "one_line"]


def _number(value):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"expected a number, got {type(value).__name__} {value!r:.40}")
    if isinstance(value, Underflow):
        raise ValueError(f"{value.text} is not zero but rounds to 0 in double precision "
                         "(smaller than 5e-324): write 0 or use other units")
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


# Accepted forms of the models that appear as union members or nested mappings, as a user
# writes them (pydantic names the branch by its class, which means nothing to a user).
FORMS = {
    "Line": "{point: [x, y], direction: [dx, dy]}",
    "AtX": "{x: number}",
    "AtY": "{y: number}",
    "Direction": "{direction: [dx, dy]}",
    "BoxRegion": "{box: [[xmin, ymin], [xmax, ymax]]}",
    "DiskRegion": "{disk: {centre: [x, y], radius: r}}",
    "Units": "{length: ..., force: ...}",
}
_BRANCH = re.compile(r"[A-Z][A-Za-z]+|function-[a-z]+\[.*\]|list\[.*\]")


def _form(segment: str) -> str:
    if segment in FORMS:
        return FORMS[segment]
    if "_pair" in segment:
        return "[x, y]"
    return segment


def format_validation_error(exc: ValidationError) -> list[str]:
    """``field.path: message`` lines, one per problem; the errors of a union (one per branch
    tried) become one line listing the accepted forms."""
    lines, unions = [], {}
    for err in exc.errors(include_url=False):
        loc = list(err["loc"])
        branch = next((i for i, p in enumerate(loc) if isinstance(p, str) and _BRANCH.fullmatch(p)
                       and not p.startswith(("function-before[_number", "list[float]", "list[list[float]]",
                                             "function-before[_matrix", "function-before[_row"))), None)
        msg = err["msg"]
        if msg.startswith("Value error, "):
            msg = msg[len("Value error, "):]
        if err["type"] == "extra_forbidden":
            msg = "unknown key"
        elif err["type"] == "missing":
            msg = "required key missing"
        elif err["type"] in ("model_type", "model_attributes_type", "dict_type"):
            cls = (err.get("ctx") or {}).get("class_name")
            msg = f"expected a mapping {FORMS[cls]}" if cls in FORMS else "expected a mapping"
        elif msg == "Keys should be strings":
            msg = "unknown key (keys are names)"
        if branch is not None:
            where = _loc(_clean(loc[:branch]))
            unions.setdefault(where, []).append(_form(loc[branch]))
            continue
        where = _loc(_clean(loc))
        lines.append(f"{where}: {msg}" if where else msg)
    for where, forms in unions.items():
        forms = list(dict.fromkeys(forms))
        accepted = ", ".join(forms[:-1]) + f" or {forms[-1]}" if len(forms) > 1 else forms[0]
        lines.append(f"{where}: expected {accepted}")
    return lines


def _clean(loc):
    """The field path without pydantic's validator and type segments."""
    return [p for p in loc if not (isinstance(p, str) and (p.startswith("function-") or p in (
        "list[float]", "list[list[float]]")))]


def one_line(lines: list[str]) -> str:
    """Several problems as one line: the first, then how many more and where."""
    if len(lines) <= 1:
        return lines[0] if lines else "invalid"
    more = [ln.split(": ", 1)[0] for ln in lines[1:]]
    shown = ", ".join(more[:3]) + (", ..." if len(more) > 3 else "")
    return f"{lines[0]} (and {len(more)} more problem{'s' if len(more) > 1 else ''}: {shown})"
