"""The spec file (docs/formats.md, "Spec file"): pydantic models and the loader.

A spec names a behaviour (exactly one of ``compliance`` / ``stiffness``), up to two fixed
components, optional explicit construction choices, a seed and units.  The mechanism kind
comes from the command (``csynth serial|parallel``) or from ``mechanism:`` (batch).
"""
from __future__ import annotations

import dataclasses
from typing import Annotated, ClassVar, Literal, Optional, Union

from pydantic import (BeforeValidator, Field, PrivateAttr, ValidationError, WithJsonSchema, field_validator,
                      model_validator)

from compliance_synth.behaviour.duality import KINDS
from compliance_synth.behaviour.principal import matrix_from_principal
from compliance_synth.behaviour.units import FORCES, LENGTHS, check_unit
from compliance_synth.design.options import (COMPONENTS, DEFAULT_COMPONENTS, MAX_SAMPLES, OBJECTIVES, PARALLEL_ONLY,
                                             SpecBlock, SynthesisOptions, check_fixed_names)
from compliance_synth.errors import SpecError
from compliance_synth.geometry.segments import segments_touch
from compliance_synth.geometry.workspace import box, disk, polygon

from .common import Direction as NonZero, matrix_rows, pair
from .common import Matrix, Number, Point, SchemaError, Strict, format_validation_error, one_line
from .yaml_loader import YamlLoadError, load_yaml_file

__all__ = ["Line", "Units", "SerialSpec", "ParallelSpec", "SPEC_MODELS", "load_spec", "validate_spec", "spec_mechanism"]


class Line(Strict):
    """A line through ``point`` along ``direction`` (any non-zero vector)."""

    point: Point
    direction: NonZero


class Direction(Strict):
    direction: NonZero


class FixedPrismatic(Strict):
    """A fixed prismatic joint: its slot's type (``types``) and its direction of translation."""

    type: Literal["prismatic"]
    direction: NonZero


def _fixed_joint(value):
    """A fixed joint: a revolute joint's position ``[x, y]``, or ``{type: prismatic, direction}``."""
    if isinstance(value, dict):
        if "type" not in value:
            raise ValueError("expected a position [x, y] (a revolute joint) or {type: prismatic, direction: [dx, dy]}")
        if value["type"] not in ("prismatic", "revolute"):
            raise ValueError(f"type: expected prismatic (a fixed revolute joint is its position [x, y]), got "
                             f"{value['type']!r}")
        if value.get("type") == "revolute":
            raise ValueError("a fixed revolute joint is its position [x, y]")
        try:
            return FixedPrismatic.model_validate(value).model_dump()
        except ValidationError as exc:
            raise ValueError(one_line(format_validation_error(exc))) from None
    return pair(value)


FixedJoint = Annotated[Union[list[float], dict], BeforeValidator(_fixed_joint), WithJsonSchema(
    {"oneOf": [{"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2},
               {"type": "object", "required": ["type", "direction"], "additionalProperties": False,
                "properties": {"type": {"const": "prismatic"},
                               "direction": {"type": "array", "items": {"type": "number"}, "minItems": 2,
                                             "maxItems": 2}}}]})]


class AtX(Strict):
    x: Number


class AtY(Strict):
    y: Number


class BoxRegion(Strict):
    min: Point
    max: Point

    @model_validator(mode="after")
    def _ordered(self):
        if not (self.min[0] < self.max[0] and self.min[1] < self.max[1]):
            raise ValueError("box: min must be below and left of max")
        return self


class DiskRegion(Strict):
    centre: Point
    radius: Number

    @field_validator("radius")
    @classmethod
    def _positive(cls, r):
        if not r > 0:
            raise ValueError("radius must be positive")
        return r


def _crossing_edges(xy):
    """The first two non-adjacent edges of the closed polygon ``xy`` that cross or touch, as
    ``((i, i+1), (j, j+1))`` vertex indices, or None for a simple polygon (exact orientation
    tests on the given floats: :func:`compliance_synth.geometry.segments.segments_touch`)."""

    given = [(float(x), float(y)) for x, y in xy]
    # a repeated vertex (a polygon given closed, last = first) is one vertex: its zero-length
    # edge crosses nothing; indices stay those of the vertices as given
    keep = [k for k in range(len(given)) if given[k] != given[k - 1]] or [0]
    pts = [given[k] for k in keep]
    n = len(pts)
    # Each edge's bounding box: two edges whose boxes are apart neither cross nor touch, and skip
    # the exact tests (most pairs; a 256-vertex polygon has 32,000 pairs).
    boxes = [(min(pts[k][0], pts[(k + 1) % n][0]), max(pts[k][0], pts[(k + 1) % n][0]),
              min(pts[k][1], pts[(k + 1) % n][1]), max(pts[k][1], pts[(k + 1) % n][1])) for k in range(n)]
    for i in range(n):
        bi = boxes[i]
        for j in range(i + 1, n):
            if j == i + 1 or (i == 0 and j == n - 1):
                continue  # adjacent edges share a vertex
            bj = boxes[j]
            if bj[0] > bi[1] or bi[0] > bj[1] or bj[2] > bi[3] or bi[2] > bj[3]:
                continue
            if segments_touch(pts[i], pts[(i + 1) % n], pts[j], pts[(j + 1) % n]):
                return (keep[i], keep[(i + 1) % n]), (keep[j], keep[(j + 1) % n])
    return None


class Workspace(Strict):
    """Exactly one of ``box``, ``disk``, ``polygon`` (vertices in order, at least three)."""

    box: Optional[BoxRegion] = None
    disk: Optional[DiskRegion] = None
    polygon: Optional[list[Point]] = Field(default=None, min_length=3, max_length=256)

    @model_validator(mode="after")
    def _one(self):
        given = [k for k in ("box", "disk", "polygon") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError("give exactly one of box / disk / polygon")
        if self.polygon is not None:
            xy = self.polygon
            crossing = _crossing_edges(xy)
            if crossing is not None:
                (a, b), (c, d) = crossing
                raise ValueError(f"polygon is self-intersecting: edge {a}–{b} crosses edge {c}–{d} "
                                 "(vertices numbered from 0, in the order given; a simple polygon is needed)")
            area = 0.5 * sum(xy[i][0] * xy[(i + 1) % len(xy)][1] - xy[(i + 1) % len(xy)][0] * xy[i][1]
                             for i in range(len(xy)))
            if area == 0:
                raise ValueError("polygon has zero area")
        return self

    def region(self):
        """The engine's :class:`~compliance_synth.geometry.workspace.Workspace`, carrying this plain data as
        its ``spec`` (what a mechanism file records)."""
        if self.box is not None:
            region = box(self.box.min, self.box.max)
        elif self.disk is not None:
            region = disk(self.disk.centre, self.disk.radius)
        else:
            region = polygon(self.polygon)
        return dataclasses.replace(region, spec=self.model_dump(exclude_none=True))


class PrincipalForm(Strict):
    """A behaviour by its principal values at its centre (``compliance_synth.behaviour.principal``): the
    translational ones along ``angle`` (degrees) and perpendicular to it, and the rotational one."""

    centre: Point
    translational: Point
    angle: Number
    rotational: Number

    @model_validator(mode="after")
    def _positive(self):
        if not (self.translational[0] > 0 and self.translational[1] > 0 and self.rotational > 0):
            raise ValueError("principal values must be positive (translational and rotational)")
        return self


class GivenMatrix(list):
    """A target matrix (rows of floats) that remembers the principal form it was computed from
    (``given``; None when the spec gave the matrix itself)."""

    given = None


def _matrix_or_principal(value):
    """The matrix a spec's ``compliance:`` / ``stiffness:`` holds: three rows as given, or computed from
    a principal form (a mapping; the form is kept on the result as ``given``)."""
    from pydantic import ValidationError


    if not isinstance(value, dict):
        return GivenMatrix(matrix_rows(value))
    try:
        form = PrincipalForm.model_validate(value)
    except ValidationError as exc:
        raise ValueError(one_line(format_validation_error(exc))) from None
    return form  # made a matrix by the spec (it knows which form: compliance or stiffness)


_PRINCIPAL_SCHEMA = {"type": "object", "required": ["centre", "translational", "angle", "rotational"],
                     "properties": {"centre": {"type": "array", "items": {"type": "number"}},
                                    "translational": {"type": "array", "items": {"type": "number"}},
                                    "angle": {"type": "number"}, "rotational": {"type": "number"}},
                     "additionalProperties": False}
TargetMatrix = Annotated[object, BeforeValidator(_matrix_or_principal), WithJsonSchema(
    {"anyOf": [{"type": "array", "minItems": 3, "maxItems": 3,
                "items": {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3}},
               _PRINCIPAL_SCHEMA]})]


class Units(Strict):
    """The spec's units, from a fixed table checked by dimension (``compliance_synth.behaviour.units``:
    length m, cm, mm, µm/um, nm, in, ft; force N, kN, mN, µN/uN, lbf, kgf): csynth computes in
    the units the numbers are written in; the mechanism file and the reports carry the names."""

    length: str = Field(min_length=1, max_length=32, json_schema_extra={"enum": list(LENGTHS)})
    force: str = Field(min_length=1, max_length=32, json_schema_extra={"enum": list(FORCES)})

    @field_validator("length")
    @classmethod
    def _length(cls, name):
        return check_unit("length", name)

    @field_validator("force")
    @classmethod
    def _force(cls, name):
        return check_unit("force", name)


class SerialConstruction(Strict):
    """Explicit choices of Secs. 5.1/5.3 by role name."""

    l12: Optional[Line] = None
    l34: Optional[Line] = None
    l23: Optional[Line] = None
    l14: Optional[Direction] = None
    J5: Optional[Point] = None


class ParallelConstruction(Strict):
    """Explicit choices of Sec. 5.2 by role name."""

    T12: Optional[Point] = None
    T34: Optional[Point] = None
    T23: Optional[Point] = None
    l5: Optional[Line] = None
    T14: Optional[Union[AtX, AtY, Point]] = None


# The number of components a spec may ask for (``components:``; the engine's rule); five by default.
MIN_COMPONENTS, MAX_COMPONENTS = COMPONENTS[0], COMPONENTS[-1]


class _Spec(Strict):
    compliance: Optional[TargetMatrix] = None
    stiffness: Optional[TargetMatrix] = None
    seed: Optional[int] = Field(default=None, ge=0, strict=True)
    units: Optional[Units] = None
    workspace: Optional[Workspace] = None
    # the range and the names are the engine's checks (compliance_synth.design.options), with its messages;
    # the JSON Schema states them for editors
    objective: Optional[Annotated[str, Field(json_schema_extra={"enum": list(OBJECTIVES)})]] = None
    samples: Optional[Annotated[int, Field(strict=True, json_schema_extra={"minimum": 1, "maximum": MAX_SAMPLES})]] = None
    components: Optional[int] = Field(default=None, ge=1, le=MAX_COMPONENTS, strict=True,
                                      description="number of joints or springs, 3 to 8 (default 5); "
                                                  "as few as the rank with rank: 1 or 2")
    rank: Optional[int] = Field(default=None, ge=1, le=3, strict=True)  # described in schemas/export.py
    min_clearance: Optional[Number] = None
    avoid_crossings: Optional[bool] = Field(default=None, strict=True)
    types: Optional[list[str]] = None  # described in schemas/export.py
    _options = PrivateAttr(default=None)

    @model_validator(mode="after")
    def _one_matrix(self):
        if (self.compliance is None) == (self.stiffness is None):
            raise ValueError("give exactly one of compliance / stiffness")
        for form in ("compliance", "stiffness"):  # a principal form becomes its matrix, remembered
            given = getattr(self, form)
            if isinstance(given, PrincipalForm):
                matrix = GivenMatrix(matrix_from_principal(form, given.centre, given.translational, given.angle,
                                                           given.rotational))
                matrix.given = given.model_dump()
                setattr(self, form, matrix)
        own = {"serial": "compliance", "parallel": "stiffness"}.get(getattr(self, "kind_name", None))
        if self.rank in (1, 2) and own is not None and self.form != own:
            raise SpecError(f"a target of rank {self.rank} is given as the {own} of a {self.kind_name} mechanism "
                            f"(a {'rigid' if own == 'compliance' else 'free'} direction has no finite "
                            f"{self.form})", "rank")
        # every option checked by the engine's own rules (a SpecError is a ValueError naming its field)
        self._options = spec_options(self)
        return self

    @property
    def form(self) -> str:
        return "compliance" if self.compliance is not None else "stiffness"

    @property
    def n(self) -> int:
        """The number of components (``components:``; else the number of ``types``; else 5)."""
        if self.components is not None:
            return self.components
        return len(self.types) if self.types is not None else DEFAULT_COMPONENTS

    @property
    def matrix(self):
        return self.compliance if self.compliance is not None else self.stiffness


def _fixed_names(prefix):
    """JSON Schema of the names under ``fixed`` (the models check them in ``_check_names``)."""
    return {"propertyNames": {"enum": [f"{prefix}{i}" for i in range(1, MAX_COMPONENTS + 1)]},
            "maxProperties": MAX_COMPONENTS - 1}


class SerialSpec(_Spec):
    kind_name: ClassVar[str] = "serial"
    mechanism: Optional[Literal["serial"]] = None
    fixed: Optional[dict[str, FixedJoint]] = Field(default=None, json_schema_extra=_fixed_names("J"))
    construction: Optional[SerialConstruction] = None


class ParallelSpec(_Spec):
    kind_name: ClassVar[str] = "parallel"
    mechanism: Optional[Literal["parallel"]] = None
    fixed: Optional[dict[str, Line]] = Field(default=None, json_schema_extra=_fixed_names("S"))
    construction: Optional[ParallelConstruction] = None
    min_spring_length: Optional[Number] = None


SPEC_MODELS = {"serial": SerialSpec, "parallel": ParallelSpec}



def spec_mechanism(data, source, kind):
    """The mechanism a spec is synthesized as: ``kind`` (the command's) checked against the spec's own
    ``mechanism:`` key, or that key when ``kind`` is None (batch).

    Raises
    ------
    SchemaError
        The key malformed, missing in a batch spec, or naming the other kind.
    """
    declared = data.get("mechanism")
    if "mechanism" in data and declared not in ("serial", "parallel"):
        raise SchemaError(f"{source}: mechanism: expected serial or parallel, got {str(declared)[:40]!r}")
    if kind is None:
        if declared is None:
            raise SchemaError(f"{source}: mechanism: required (serial or parallel) for batch specs")
        kind = declared
    elif "mechanism" in data and declared != kind:
        raise SchemaError(f"{source}: mechanism: this spec is for {declared!r}, not {kind!r}")
    return kind


def validate_spec(data, kind: str | None, source: str, components: int | None = None):
    """Validate a loaded spec document.

    Parameters
    ----------
    data : object
        The loaded YAML document.
    kind : {"serial", "parallel"} or None
        The command's kind; None (batch) means the spec must name its ``mechanism:``.
    source : str
        The file's name, prefixed to every message.
    components : int or None
        ``--components``: overrides the spec's ``components:``.

    Returns
    -------
    SerialSpec or ParallelSpec

    Raises
    ------
    SchemaError
        With the message ``"<source>: <field>: <message>"`` (one line per problem).

    Examples
    --------
    >>> C = [[2, 0, 0], [0, 1, 0], [0, 0, 0.5]]
    >>> validate_spec({"mechanism": "serial", "compliance": C}, None, "a.yaml").kind_name
    'serial'
    >>> try:
    ...     validate_spec({"compliance": C, "seed": -1}, "serial", "a.yaml")
    ... except SchemaError as exc:
    ...     print(exc)
    a.yaml: seed: Input should be greater than or equal to 0
    """
    if not isinstance(data, dict):
        raise SchemaError(f"{source}: expected a mapping of spec keys at the top level")
    kind = spec_mechanism(data, source, kind)
    if kind == "serial" and "min_spring_length" in data:  # the engine's own rule and words (options.py)
        raise SchemaError(f"{source}: min_spring_length: {PARALLEL_ONLY}")
    if components is not None:
        data = {**data, "components": components}
    n = data.get("components")
    types = data.get("types")
    if n is None and isinstance(types, list):  # components defaults to the number of types
        n = len(types)
    n = n if isinstance(n, int) and not isinstance(n, bool) and MIN_COMPONENTS <= n <= MAX_COMPONENTS else 5
    fixed = data.get("fixed")
    if isinstance(fixed, dict):  # the names first: a misnamed entry is named before its value is read

        try:
            check_fixed_names(KINDS[kind], [nm for nm in fixed if nm not in KINDS[kind].names_of(n)], n)
        except SpecError as exc:
            raise SchemaError(f"{source}: {exc}") from None
    try:
        return SPEC_MODELS[kind].model_validate(data)
    except ValidationError as exc:
        raise SchemaError(f"{source}: {one_line(format_validation_error(exc))}") from None


def load_spec(path, kind: str | None, components: int | None = None, data=None):
    """Read, parse and validate a spec file.

    Parameters
    ----------
    path : str or Path
        ``-`` reads stdin.
    kind : {"serial", "parallel"} or None
        As for :func:`validate_spec`.
    components : int or None
    data : optional
        The document, if already read (``csynth batch``); None: read from ``path``.

    Returns
    -------
    SerialSpec or ParallelSpec

    Raises
    ------
    SchemaError
        Unreadable, not YAML csynth accepts, a mechanism file rather than a spec, or invalid.
    """
    source = str(path)
    try:
        data = load_yaml_file(path) if data is None else data
    except YamlLoadError as exc:
        raise SchemaError(f"{source}: {exc}") from None
    if isinstance(data, dict) and "compliance" not in data and "stiffness" not in data:
        found = next((k for k in ("joints", "springs", "target", "achieved") if k in data), None)
        if found:
            raise SchemaError(f"{source}: this is a mechanism file (it has `{found}:`), not a spec: "
                              "`csynth verify` checks it and `csynth draw` draws it")
    return validate_spec(data, kind, source, components)


def construction_dict(spec) -> dict | None:
    """The explicit choices as plain data for the engine, marked validated
    (:class:`~compliance_synth.design.options.SpecBlock`); None when absent."""

    if spec.construction is None:
        return None
    return SpecBlock(spec.construction.model_dump(exclude_none=True))


# The options a spec gives that are not passed as written (made from other keys, or converted).
_MADE_OPTIONS = ("kind", "components", "fixed", "construction", "seed", "workspace", "types", "designs")


def plain_options(model_fields) -> tuple:
    """The options (:class:`~compliance_synth.design.options.SynthesisOptions` fields) a model has that
    pass as written: a spec key of the same name, its value unchanged (``samples``, ``objective``,
    ``min_clearance``, …) — so that a new option needs only its field here and in the options."""
    return tuple(f.name for f in dataclasses.fields(SynthesisOptions)
                 if f.name in model_fields and f.name not in _MADE_OPTIONS)


# The options a file records as the spec gave them, beyond those written from what was used
# (components, objective, samples, min_spring_length, workspace, construction) or elsewhere (rank in
# the target): min_clearance, avoid_crossings and any option the spec passes as written — so a new
# option needs no change here (plain_options).
SETTINGS_AS_GIVEN = tuple(name for name in plain_options({**SerialSpec.model_fields, **ParallelSpec.model_fields})
                          if name not in ("objective", "samples", "min_spring_length", "rank"))


def spec_options(spec):
    """The :class:`~compliance_synth.design.options.SynthesisOptions` of a spec (its seed, or 0), made
    — and so validated by the engine's rules — while the spec's model is validated."""

    return SynthesisOptions(
        KINDS[spec.kind_name], components=spec.n, fixed=fixed_dict(spec), construction=construction_dict(spec),
        seed=spec.seed if spec.seed is not None else 0,
        workspace=spec.workspace.region() if spec.workspace is not None else None,
        types=tuple(spec.types) if spec.types is not None else None,
        **{name: getattr(spec, name) for name in plain_options(type(spec).model_fields)})


def synthesis_options(spec, seed: int | None = None, designs: int = 1):
    """The spec's :class:`~compliance_synth.design.options.SynthesisOptions` with the seed used (``--seed``
    or the spec's, else 0) and ``--designs``."""
    options = spec._options
    seed = options.seed if seed is None else seed
    if (seed, designs) == (options.seed, options.designs):
        return options
    return dataclasses.replace(options, seed=seed, designs=designs)


def fixed_dict(spec) -> dict:
    """The fixed components as plain data for the engine (``{name: [x, y]}`` or ``{name: {point,
    direction}}``), marked validated (:class:`~compliance_synth.design.options.SpecBlock`)."""

    return SpecBlock({name: (v.model_dump() if hasattr(v, "model_dump") else dict(v) if isinstance(v, dict)
                             else list(v)) for name, v in (spec.fixed or {}).items()})
