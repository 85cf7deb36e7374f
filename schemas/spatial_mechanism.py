"""The spatial mechanism file (docs/formats.md, "Spatial mechanism files"): its model and its reader.

A file with ``space: spatial``: a 6×6 target and joints (serial) or springs (parallel) in space,
each with its type, point, axis or direction, pitch (helical joints, screw springs) and value.  The
reader validates it with :class:`SpatialMechanismFile` and returns the engine's
:class:`~compliance_synth.spatial.mechanism6.SpatialMechanism`: nothing past this module sees the
file's model.
"""
from __future__ import annotations

from typing import Annotated, Literal, Optional

import numpy as np
from pydantic import BeforeValidator, Field, ValidationError, WithJsonSchema, model_validator

from compliance_synth.errors import SpecError
from compliance_synth.spatial.lines import Element6
from compliance_synth.spatial.mechanism6 import SpatialMechanism
from compliance_synth.spatial.screws6 import unit
from compliance_synth.spatial.target6 import target6

from .common import Number, SchemaError, number, Strict, format_validation_error, one_line
from .spec import Units

__all__ = ["SpatialMechanismFile", "validate_spatial_mechanism", "MAX_ELEMENTS6"]

MAX_ELEMENTS6 = 12  # the degeneracy's subsets (C(12, 6) = 924) bound the count


def _vector(value):
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise ValueError("expected three numbers [x, y, z]")
    return [number(v) for v in value]


def _nonzero3(value):
    v = _vector(value)
    if v[0] == 0 and v[1] == 0 and v[2] == 0:
        raise ValueError("must be a non-zero vector")
    return v


_VEC_SCHEMA = {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3}
Vector3 = Annotated[list[float], BeforeValidator(_vector), WithJsonSchema(_VEC_SCHEMA)]
Direction3 = Annotated[list[float], BeforeValidator(_nonzero3), WithJsonSchema(_VEC_SCHEMA)]


def _matrix6(value):
    if not isinstance(value, (list, tuple)) or len(value) != 6:
        raise ValueError("expected a 6x6 matrix (six rows of six numbers)")
    out = []
    for i, row in enumerate(value):
        if not isinstance(row, (list, tuple)) or len(row) != 6:
            raise ValueError(f"row {i + 1}: expected a row of 6 numbers")
        try:
            out.append([number(v) for v in row])
        except ValueError as exc:
            raise ValueError(f"row {i + 1}: {exc}") from None
    return out


Matrix6 = Annotated[list[list[float]], BeforeValidator(_matrix6), WithJsonSchema(
    {"type": "array", "minItems": 6, "maxItems": 6,
     "items": {"type": "array", "items": {"type": "number"}, "minItems": 6, "maxItems": 6}})]


class SpatialTarget(Strict):
    compliance: Optional[Matrix6] = Field(default=None, description="the target compliance C (6x6, twists "
                                          "[v; ω]); exactly one of compliance / stiffness")
    stiffness: Optional[Matrix6] = Field(default=None, description="the target stiffness K (6x6, wrenches "
                                         "[f; m]); exactly one of compliance / stiffness")
    rank: Optional[int] = Field(default=None, ge=1, le=6, strict=True,
                                description="a declared rank 1..6 (absent: positive definite)")

    @model_validator(mode="after")
    def _one(self):
        if (self.compliance is None) == (self.stiffness is None):
            raise ValueError("give exactly one of compliance / stiffness")
        return self

    @property
    def form(self):
        return "compliance" if self.compliance is not None else "stiffness"

    @property
    def matrix(self):
        return self.compliance if self.compliance is not None else self.stiffness


def _located_and_pitched(element, at_infinity, pitched, noun):
    """A joint's or spring's ``point`` present unless it is the type ``at_infinity``, and ``pitch``
    exactly for the type ``pitched`` (ValueError naming the element and the key)."""
    if element.type != at_infinity and element.point is None:
        raise ValueError(f"{element.name}: point: required key missing")
    if (element.type == pitched) != (element.pitch is not None):
        raise ValueError(f"{element.name}: pitch: " + ("required key missing" if element.type == pitched else
                                                       f"only a {pitched} {noun} has one, not a {element.type} {noun}"))


class SpatialJoint(Strict):
    name: str = Field(max_length=40)
    type: Literal["revolute", "prismatic", "helical"]
    point: Optional[Vector3] = Field(default=None, description="a point on the axis (revolute, helical; "
                                     "not for prismatic)")
    axis: Direction3 = Field(description="the axis (revolute, helical) or the direction of translation "
                             "(prismatic); made unit")
    pitch: Optional[Number] = Field(default=None, description="helical only: h, length per radian")
    compliance: Number = Field(description="c of C = Σ c t tᵀ (t the unit twist)")
    fixed: Optional[bool] = Field(default=None, strict=True, description="a component the spec fixed (its "
                                  "axis as given); informative only")

    @model_validator(mode="after")
    def _typed(self):
        if self.type == "prismatic" and self.point is not None:
            raise ValueError(f"{self.name}: point: a prismatic joint has no axis position (no point)")
        _located_and_pitched(self, "prismatic", "helical", "joint")
        return self


class SpatialSpring(Strict):
    name: str = Field(max_length=40)
    type: Literal["line", "torsional", "screw"]
    point: Optional[Vector3] = Field(default=None, description="a point on the axis (line, screw; not for "
                                     "torsional)")
    direction: Direction3 = Field(description="the axis (line, screw) or the axis of the couple (torsional); "
                                  "made unit")
    pitch: Optional[Number] = Field(default=None, description="screw only: h, length per radian")
    stiffness: Number = Field(description="k of K = Σ k w wᵀ (w the unit wrench)")
    fixed: Optional[bool] = Field(default=None, strict=True, description="a component the spec fixed (its "
                                  "axis as given); informative only")
    attachments: Optional[list[Vector3]] = Field(default=None, min_length=2, max_length=2,
                                                 description="line and screw springs: two points on the axis")

    @model_validator(mode="after")
    def _typed(self):
        if self.type == "torsional":
            if self.point is not None or self.attachments is not None:
                raise ValueError(f"{self.name}: a torsional spring has no axis position: no point, no attachments")
        _located_and_pitched(self, "torsional", "screw", "spring")
        return self


class SpatialMechanismFile(Strict):
    """A spatial mechanism file (docs/formats.md, "Spatial mechanism files")."""

    space: Literal["spatial"]
    mechanism: Literal["serial", "parallel"]
    units: Optional[Units] = None
    target: SpatialTarget
    joints: Optional[list[SpatialJoint]] = Field(default=None, min_length=1, max_length=MAX_ELEMENTS6)
    springs: Optional[list[SpatialSpring]] = Field(default=None, min_length=1, max_length=MAX_ELEMENTS6)
    written_by: Optional[str] = Field(default=None, max_length=80, description="the csynth that wrote the file")

    @model_validator(mode="after")
    def _elements(self):
        own, other = ("joints", "springs") if self.mechanism == "serial" else ("springs", "joints")
        if getattr(self, other) is not None:
            raise ValueError(f"a {self.mechanism} mechanism has {own}, not {other}")
        if getattr(self, own) is None:
            raise ValueError(f"{own}: required key missing")
        names = [e.name for e in getattr(self, own)]
        seen = set()
        for name in names:
            if name in seen:
                raise ValueError(f"{own}: the name {name!r} is given twice")
            seen.add(name)
        return self

    @property
    def elements(self):
        return self.joints if self.mechanism == "serial" else self.springs


def _element(item, serial):
    axis = item.axis if serial else item.direction
    a = tuple(float(v) for v in unit(np.array(axis, float)))
    point = None if item.point is None else tuple(item.point)
    value = item.compliance if serial else item.stiffness
    return Element6(item.type, float(value), a, point, float(item.pitch or 0.0))


def validate_spatial_mechanism(data, source: str) -> SpatialMechanism:
    """Validate a loaded spatial mechanism document (``space: spatial``) and return its
    :class:`~compliance_synth.spatial.mechanism6.SpatialMechanism`.

    Raises
    ------
    SchemaError
        Not a valid spatial mechanism file (``<source>: field.path: problem``).
    SpecError
        The target is not a valid 6×6 behaviour (the field ``target.<form>`` prefixed by ``source``).
    """
    try:
        model = SpatialMechanismFile.model_validate(data)
    except ValidationError as exc:
        raise SchemaError(f"{source}: {one_line(format_validation_error(exc))}") from None
    form = model.target.form
    try:
        with np.errstate(all="ignore"):
            target = target6(np.array(model.target.matrix, float), form, model.target.rank, f"target.{form}")
    except SpecError as exc:
        raise type(exc)(exc.args[0], f"{source}: {exc.field}") from None
    serial = model.mechanism == "serial"
    if target.rank < 6 and form != ("compliance" if serial else "stiffness"):
        raise SchemaError(f"{source}: target.rank: a target of rank {target.rank} is given in the mechanism's own "
                          f"form (target.{'compliance' if serial else 'stiffness'} for a {model.mechanism} "
                          f"mechanism)")
    items = model.elements
    attachments = tuple(None if serial or item.attachments is None else tuple(tuple(p) for p in item.attachments)
                        for item in items)
    units = None if model.units is None else model.units.model_dump()
    return SpatialMechanism(model.mechanism, target, tuple(i.name for i in items),
                            tuple(_element(i, serial) for i in items), attachments, units, source,
                            np.array(model.target.matrix, float), tuple(k for k, i in enumerate(items) if i.fixed),
                            tuple(tuple(float(v) for v in (i.axis if serial else i.direction)) for i in items))
