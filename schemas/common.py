"""Field types shared by the spec and mechanism models, and error formatting.

Numbers are strict: YAML ints and floats only (no strings, no booleans), finite, and ints
must fit a float.  Every model forbids unknown keys.
"""
from __future__ import annotations

import math
import re
from typing import Annotated

from pydantic import AfterValidator, BaseModel, BeforeValidator, ConfigDict, ValidationError, WithJsonSchema

from compliance_synth.errors import CsynthError

from .yaml_loader import Underflow

__all__ = ["Number", "number", "Point", "Row", "Matrix", "matrix_rows", "Strict", "SchemaError", "format_validation_error", "one_line"]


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


def number(value):
    """A finite YAML number as a float, or ValueError: :data:`Number`'s check, for validators of
    other shapes (the spatial file's 3-vectors and 6×6 matrices)."""
    return _number(value)


def _pair(value):
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ValueError("expected a pair [x, y]")
    return [_number(v) for v in value]


def pair(value):
    """A pair of numbers ``[x, y]`` as floats, or ValueError ("expected a pair [x, y]"): :data:`Point`'s
    check, for a validator that takes a pair among other forms."""
    return _pair(value)


def _row(value):
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise ValueError("expected a row of 3 numbers")
    return [_number(v) for v in value]


def matrix_rows(value):
    """A 3×3 matrix as three rows of three numbers (lists of float), or ValueError naming the row:
    the validator of :data:`Matrix`, and of the spec's given matrix."""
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


def _nonzero(d):
    if d[0] == 0 and d[1] == 0:
        raise ValueError("direction must be a non-zero vector")
    return d


# A line's direction: any non-zero vector (spec lines, construction choices, spring axes).
Direction = Annotated[Point, AfterValidator(_nonzero)]
Row = Annotated[list[float], BeforeValidator(_row)]
Matrix = Annotated[list[list[float]], BeforeValidator(matrix_rows), WithJsonSchema(
    {"type": "array", "minItems": 3, "maxItems": 3,
     "items": {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3}})]


class Strict(BaseModel):
    """Base model: unknown keys are errors."""

    # defer_build: a model's validator is built on its first use, not at import (a command uses a
    # few of the models; building all of them cost ~0.2 s of every process's start-up)
    model_config = ConfigDict(extra="forbid", strict=False, defer_build=True)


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


def _models_in(annotation):
    """The Strict models an annotation can hold (through Optional, unions, lists, dicts, Annotated)."""
    import typing

    if isinstance(annotation, type) and issubclass(annotation, Strict):
        return [annotation]
    out = []
    for arg in typing.get_args(annotation):
        out += _models_in(arg)
    return out


def _keys_at(model, path) -> set[str]:
    """The keys a mapping at ``path`` (an error location without its last segment) may have,
    following the model's fields; a dict key or a list index passes on to the values' models."""
    current = [model] if model is not None else []
    for seg in path:
        if not isinstance(seg, str) or not any(seg in _fields(m) for m in current):
            continue  # a dict key (J1, S2) or a list index: the same models hold the values
        current = [sub for m in current if seg in _fields(m) for sub in _models_in(_fields(m)[seg].annotation)]
    return {key for m in current for key in _fields(m)}


def _fields(model) -> dict:
    return {f.alias or name: f for name, f in model.model_fields.items()}


def _strict_models():
    seen, todo = {}, [Strict]
    while todo:
        for sub in todo.pop().__subclasses__():
            seen.setdefault(sub.__name__, sub)
            todo.append(sub)
    return seen


def _suggestion(exc: ValidationError, loc, missing_here) -> str:
    """`` (did you mean `name`?)`` for a misspelt key, from the keys valid where it stands."""
    import difflib

    key = loc[-1]
    if not isinstance(key, str):
        return ""
    model = _strict_models().get(exc.title)
    path = [p for p in _clean(loc[:-1])]
    valid = _keys_at(model, path) if model is not None else set()
    candidates = list(missing_here) + sorted(valid - set(missing_here))
    match = difflib.get_close_matches(key, candidates, n=1, cutoff=0.6)
    if not match:  # a case or separator slip: `Compliance`, `min-spring-length`
        folded = {c.lower().replace("-", "_"): c for c in candidates}
        hit = folded.get(key.lower().replace("-", "_"))
        match = [hit] if hit else []
    return f" (did you mean `{match[0]}`?)" if match else ""


def format_validation_error(exc: ValidationError) -> list[str]:
    """``field.path: message`` lines, one per problem of a pydantic validation error.

    The errors of a union (one per branch tried) become one line listing the accepted forms.  An
    unknown key names the closest valid key of its mapping ("did you mean"); a required key that
    such a suggestion names is not reported again as missing.

    Parameters
    ----------
    exc : pydantic.ValidationError
        From validating a spec or mechanism model.

    Returns
    -------
    list of str
        The lines, in pydantic's order of the errors.

    Examples
    --------
    >>> from schemas.spec import Workspace
    >>> try:
    ...     Workspace.model_validate({"disc": {"centre": [0, 0], "radius": 1}})
    ... except ValidationError as exc:
    ...     print(format_validation_error(exc))
    ['disc: unknown key (did you mean `disk`?)']
    """
    errors = exc.errors(include_url=False)
    missing = {}  # parent location -> the keys missing there
    for err in errors:
        loc = _clean(list(err["loc"]))
        if err["type"] == "missing" and loc and isinstance(loc[-1], str):
            missing.setdefault(tuple(loc[:-1]), []).append(loc[-1])
    hints, suggested = {}, set()
    for k, err in enumerate(errors):
        if err["type"] == "extra_forbidden":
            parent = tuple(_clean(list(err["loc"])[:-1]))
            hints[k] = _suggestion(exc, list(err["loc"]), missing.get(parent, []))
            if hints[k]:
                suggested.add((parent, hints[k].split("`")[1]))
    lines, unions = [], {}
    for k, err in enumerate(errors):
        loc = list(err["loc"])
        if err["type"] == "missing" and (tuple(_clean(loc[:-1])), loc[-1]) in suggested:
            continue
        scan = loc[:-1] if err["type"] == "extra_forbidden" else loc  # a key `Compliance` is no branch
        branch = next((i for i, p in enumerate(scan) if isinstance(p, str) and _BRANCH.fullmatch(p)
                       and not p.startswith(("function-before[_number", "list[float]", "list[list[float]]",
                                             "function-before[matrix_rows", "function-before[_row"))), None)
        msg = err["msg"]
        if msg.startswith("Value error, "):
            msg = msg[len("Value error, "):]
        if err["type"] == "extra_forbidden":
            msg = "unknown key" + hints[k]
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
    """Several problems as one line: the first, then how many more and where.

    Parameters
    ----------
    lines : list of str
        ``field.path: message`` lines (:func:`format_validation_error`).

    Returns
    -------
    str
        The first line alone, or followed by ``(and k more problems: field, field, field, ...)``
        (at most three fields named); ``"invalid"`` for no lines.

    Examples
    --------
    >>> one_line(["a: not a number", "b.c: missing", "d: missing"])
    'a: not a number (and 2 more problems: b.c, d)'
    >>> one_line([])
    'invalid'
    """
    if len(lines) <= 1:
        return lines[0] if lines else "invalid"
    more = [ln.split(": ", 1)[0] + (" " + ln[ln.index("(did you mean"):] if "(did you mean" in ln else "")
            for ln in lines[1:]]
    shown = ", ".join(more[:3]) + (", ..." if len(more) > 3 else "")
    return f"{lines[0]} (and {len(more)} more problem{'s' if len(more) > 1 else ''}: {shown})"
