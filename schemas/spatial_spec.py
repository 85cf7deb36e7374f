"""The keys of a 6×6 spec (docs/formats.md, "Spatial specs"): the models :class:`SerialSpec6` /
:class:`ParallelSpec6` of its options (the JSON Schema's 6×6 specs; the matrix itself is checked by
``schemas.behaviour_spec.load_behaviour``), and its ``fixed`` entries by name: a line spring
``S1: {point: [x, y, z], direction: [dx, dy, dz]}`` (parallel) or a revolute joint
``J1: {point: [x, y, z], axis: [ax, ay, az]}`` (serial), any non-zero direction or axis.  Fixed screw
springs and helical joints (``pitch``) are not yet taken.
"""
from __future__ import annotations

import re
from typing import Annotated, ClassVar, Literal, Optional

from pydantic import Field, ValidationError, WithJsonSchema

from .common import Number, SchemaError, Strict, format_validation_error, one_line
from .spatial_mechanism import Direction3, Vector3
from .spec import Units

# the engine's ranges (compliance_synth.spatial.synthesis6: COMPONENTS6, MAX_SAMPLES6, OBJECTIVES6,
# LETTERS6), stated here for the JSON Schema; the engine checks them again with its own messages
_MAX_COMPONENTS6, _MAX_SAMPLES6 = 12, 4096
_MATRIX6_SCHEMA = {"type": "array", "minItems": 6, "maxItems": 6,
                   "items": {"type": "array", "items": {"type": "number"}, "minItems": 6, "maxItems": 6}}
# the matrix is read by load_behaviour (its messages); the model only describes it
Matrix6 = Annotated[object, WithJsonSchema(_MATRIX6_SCHEMA)]

__all__ = ["FixedSpring6", "FixedJoint6", "fixed_entries6", "SerialSpec6", "ParallelSpec6", "SPEC6_MODELS",
           "spec_options6"]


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


def fixed_entries6(fixed, source: str | None, kind: str, n: int) -> dict:
    """``{slot (0-based): (point, axis)}`` of a 6×6 spec's ``fixed`` mapping for ``n`` components.

    Raises
    ------
    SchemaError
        Not a mapping, a name other than S1..Sn (parallel) or J1..Jn (serial), or a bad entry:
        ``<source>: fixed.S1.direction: ...`` (one line).
    """
    head = f"{source}: " if source else ""  # None: the API's plain data (no file)
    if not isinstance(fixed, dict):
        raise SchemaError(f"{head}fixed: expected a mapping of component names to axes")
    prefix, noun, model, line_key = (("S", "spring", FixedSpring6, "direction") if kind == "parallel" else
                                     ("J", "joint", FixedJoint6, "axis"))
    out = {}
    for name, value in fixed.items():
        label = str(name)[:40]
        match = re.fullmatch(rf"{prefix}([1-9][0-9]?)", name) if isinstance(name, str) else None
        if match is None or int(match.group(1)) > n:
            raise SchemaError(f"{head}fixed.{label}: unknown {noun} (expected {prefix}1..{prefix}{n}: components "
                              f"is {n})")
        if not isinstance(value, dict):
            raise SchemaError(f"{head}fixed.{name}: expected a mapping {{point: [x, y, z], {line_key}: "
                              f"[{line_key[0]}x, {line_key[0]}y, {line_key[0]}z]}}")
        try:
            entry = model.model_validate(value)
        except ValidationError as exc:
            lines = [f"fixed.{name}.{ln}" for ln in format_validation_error(exc)]
            raise SchemaError(f"{head}{one_line(lines)}") from None
        if entry.pitch is not None:
            what = "screw springs" if kind == "parallel" else "helical joints"
            raise SchemaError(f"{head}fixed.{name}.pitch: fixed {what} are not yet supported for 6×6 specs (a "
                              f"fixed {'line spring' if kind == 'parallel' else 'revolute joint'} is point and "
                              f"{line_key})")
        out[int(match.group(1)) - 1] = (tuple(entry.point), tuple(getattr(entry, line_key)))
    return out


def _names6(prefix):
    return {"propertyNames": {"enum": [f"{prefix}{i}" for i in range(1, _MAX_COMPONENTS6 + 1)]}}


class _Spec6(Strict):
    """The options of a 6×6 spec (docs/formats.md, "Spatial specs")."""

    compliance: Optional[Matrix6] = Field(default=None, description="a 6×6 compliance (twists [v; ω])")
    stiffness: Optional[Matrix6] = Field(default=None, description="a 6×6 stiffness (wrenches [f; m])")
    rank: Optional[int] = Field(default=None, ge=1, le=6, strict=True,
                                description="the target's rank (default 6, positive definite)")
    units: Optional[Units] = None
    seed: Optional[int] = Field(default=None, ge=0, strict=True, description="the sampler's seed (default 0)")
    components: Optional[int] = Field(default=None, ge=1, le=_MAX_COMPONENTS6, strict=True,
                                      description="joints or springs, from the rank to 12 (default 6, or 6 + "
                                                  "the fixed ones, or the number of types)")
    # the letters and the names are the engine's checks (synthesis6), with its messages; the JSON
    # Schema states them for editors
    objective: Optional[Annotated[str, Field(json_schema_extra={"enum": ["spread", "compact"]})]] = Field(
        default=None, description="spread (default: the degeneracy over the reach) or compact (the smallest "
                                  "largest reach)")
    samples: Optional[int] = Field(default=None, ge=1, le=_MAX_SAMPLES6, strict=True,
                                   description="candidates per round (default 64)")


class SerialSpec6(_Spec6):
    """A 6×6 serial spec: joints in space."""

    kind_name: ClassVar[str] = "serial"
    mechanism: Optional[Literal["serial"]] = None
    types: Optional[list[Annotated[str, Field(json_schema_extra={"enum": ["R", "P", "H"]})]]] = Field(
        default=None, description="one letter a joint: R (revolute), P (prismatic), H (helical)")
    fixed: Optional[dict[str, FixedJoint6]] = Field(default=None, json_schema_extra=_names6("J"),
                                                    description="revolute joints already placed, by name")


class ParallelSpec6(_Spec6):
    """A 6×6 parallel spec: springs in space."""

    kind_name: ClassVar[str] = "parallel"
    mechanism: Optional[Literal["parallel"]] = None
    types: Optional[list[Annotated[str, Field(json_schema_extra={"enum": ["L", "T", "S"]})]]] = Field(
        default=None, description="one letter a spring: L (line), T (torsional), S (screw)")
    fixed: Optional[dict[str, FixedSpring6]] = Field(default=None, json_schema_extra=_names6("S"),
                                                     description="line springs already placed, by name")


SPEC6_MODELS = {"serial": SerialSpec6, "parallel": ParallelSpec6}


def spec_options6(data: dict, source: str, kind: str):
    """A 6×6 spec's options validated by its model (:data:`SPEC6_MODELS`; the matrix and ``fixed``
    are read elsewhere): the model, or a SchemaError ``<source>: field: problem`` (one line)."""
    plain = {k: v for k, v in data.items() if k not in ("compliance", "stiffness", "fixed", "mechanism")}
    try:
        return SPEC6_MODELS[kind].model_validate(plain)
    except ValidationError as exc:
        raise SchemaError(f"{source}: {one_line(format_validation_error(exc))}") from None
