"""The ``fixed`` entries of a 6×6 spec (docs/formats.md, "Spatial specs"): by name, a line spring
``S1: {point: [x, y, z], direction: [dx, dy, dz]}`` (parallel) or a revolute joint
``J1: {point: [x, y, z], axis: [ax, ay, az]}`` (serial), any non-zero direction or axis.  Fixed screw
springs and helical joints (``pitch``) are not yet taken.
"""
from __future__ import annotations

import re
from typing import Optional

from pydantic import Field, ValidationError

from .common import Number, SchemaError, Strict, format_validation_error, one_line
from .spatial_mechanism import Direction3, Vector3

__all__ = ["FixedSpring6", "FixedJoint6", "fixed_entries6"]


class FixedSpring6(Strict):
    """A fixed line spring of a 6×6 parallel spec: its axis."""

    point: Vector3 = Field(description="a point on the spring's axis")
    direction: Direction3 = Field(description="the axis' direction, any non-zero vector (written made unit)")
    pitch: Optional[Number] = Field(default=None, description="not yet taken (fixed screw springs)")


class FixedJoint6(Strict):
    """A fixed revolute joint of a 6×6 serial spec: its axis."""

    point: Vector3 = Field(description="a point on the joint's axis")
    axis: Direction3 = Field(description="the axis' direction, any non-zero vector (written made unit)")
    pitch: Optional[Number] = Field(default=None, description="not yet taken (fixed helical joints)")


def fixed_entries6(fixed, source: str, kind: str, n: int) -> dict:
    """``{slot (0-based): (point, axis)}`` of a 6×6 spec's ``fixed`` mapping for ``n`` components.

    Raises
    ------
    SchemaError
        Not a mapping, a name other than S1..Sn (parallel) or J1..Jn (serial), or a bad entry:
        ``<source>: fixed.S1.direction: ...`` (one line).
    """
    if not isinstance(fixed, dict):
        raise SchemaError(f"{source}: fixed: expected a mapping of component names to axes")
    prefix, noun, model, line_key = (("S", "spring", FixedSpring6, "direction") if kind == "parallel" else
                                     ("J", "joint", FixedJoint6, "axis"))
    out = {}
    for name, value in fixed.items():
        label = str(name)[:40]
        match = re.fullmatch(rf"{prefix}([1-9][0-9]?)", name) if isinstance(name, str) else None
        if match is None or int(match.group(1)) > n:
            raise SchemaError(f"{source}: fixed.{label}: unknown {noun} (expected {prefix}1..{prefix}{n}: components "
                              f"is {n})")
        if not isinstance(value, dict):
            raise SchemaError(f"{source}: fixed.{name}: expected a mapping {{point: [x, y, z], {line_key}: "
                              f"[{line_key[0]}x, {line_key[0]}y, {line_key[0]}z]}}")
        try:
            entry = model.model_validate(value)
        except ValidationError as exc:
            lines = [f"fixed.{name}.{ln}" for ln in format_validation_error(exc)]
            raise SchemaError(f"{source}: {one_line(lines)}") from None
        if entry.pitch is not None:
            what = "screw springs" if kind == "parallel" else "helical joints"
            raise SchemaError(f"{source}: fixed.{name}.pitch: fixed {what} are not yet supported for 6×6 specs (a "
                              f"fixed {'line spring' if kind == 'parallel' else 'revolute joint'} is point and "
                              f"{line_key})")
        out[int(match.group(1)) - 1] = (tuple(entry.point), tuple(getattr(entry, line_key)))
    return out
