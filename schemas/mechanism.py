"""The mechanism file (docs/formats.md, "Mechanism file"): its model and its reader.

Synthesis writes it (:mod:`.document`); ``verify`` and ``draw`` read it.  The reader validates a
file with :class:`MechanismFile` and returns the engine's one model of a mechanism, a
:class:`~compliance_synth.design.mechanism.Mechanism`: nothing past this module sees the file's model.
Floats are written with full precision (``repr``) so a round trip is exact, and ``achieved`` is
always recomputed from the numbers as written.
"""
from __future__ import annotations

import dataclasses
from typing import Annotated, Literal, Optional

import numpy as np
from pydantic import BeforeValidator, Field, ValidationError, create_model, model_validator

from compliance_synth.behaviour.duality import KINDS, LINES, POINTS
from compliance_synth.behaviour.kernel import ranked_behaviour
from compliance_synth.behaviour.target import target_of
from compliance_synth.design import components
from compliance_synth.design.mechanism import Mechanism
from compliance_synth.design.options import SynthesisOptions
from compliance_synth.errors import SpecError

from .common import Direction as NonZero
from .common import Matrix, Number, Point, SchemaError, Strict, format_validation_error, one_line
from .document import TYPED_FORMAT
from .spatial_mechanism import validate_spatial_mechanism
from .spec import (MAX_COMPONENTS, MIN_COMPONENTS, SETTINGS_AS_GIVEN, ParallelSpec, PrincipalForm, SerialSpec,
                   Units, Workspace)
from .yaml_loader import YamlLoadError, load_yaml_file

__all__ = ["MechanismFile", "load_mechanism", "load_any_mechanism", "validate_mechanism", "mechanism_of"]


class Target(Strict):
    compliance: Optional[Matrix] = None
    stiffness: Optional[Matrix] = None
    # what csynth computed of the target when it wrote the file (docs/definitions.md); read as
    # information only: verify computes them again from the matrix
    centre: Optional[Point] = Field(default=None, description="the compliance / stiffness centre (Eqs. 54, 60), "
                                    "in length units")
    characteristic_length: Optional[Number] = Field(default=None, description="ℓ = sqrt(tr D / c_φ): the unit "
                                                    "of the sensitivities and of distances in ℓ")
    kappa: Optional[Number] = Field(default=None, description="κ = λ_max(D) / λ_min(D), the intrinsic condition number")
    principal: Optional[PrincipalForm] = Field(default=None, description="the principal form the spec gave "
                                               "(centre, translational, angle, rotational) that the matrix was "
                                               "computed from; information: verify warns when they differ")
    rank: Optional[int] = Field(default=None, ge=1, le=3, strict=True,
                                description="the target's rank (absent: 3, positive definite); 1 or 2: rigid "
                                "(compliance) or free (stiffness) in the direction named, given in the "
                                "mechanism's own form (docs/definitions.md)")
    direction: Optional[str] = Field(default=None, max_length=200,
                                     description="with rank 1 or 2: its rigid or free direction in words "
                                     "(information: verify computes it again from the matrix)")

    @model_validator(mode="after")
    def _one(self):
        if (self.compliance is None) == (self.stiffness is None):
            raise ValueError("give exactly one of compliance / stiffness")
        if self.rank in (1, 2):
            given = [k for k in ("centre", "characteristic_length", "kappa") if getattr(self, k) is not None]
            if given:
                raise ValueError(f"rank: a target of rank {self.rank} has no {', '.join(given)} (they need a "
                                 "positive definite target)")
        elif self.direction is not None:
            raise ValueError("direction: only a target of rank 1 or 2 has one (give rank:)")
        return self

    @property
    def form(self):
        return "compliance" if self.compliance is not None else "stiffness"

    @property
    def matrix(self):
        return self.compliance if self.compliance is not None else self.stiffness


def _format_version(v):
    """A written ``format``: an integer as YAML reads it (no boolean, no string, no float)."""
    if isinstance(v, bool) or not isinstance(v, int):
        raise ValueError("format: expected the integer 1 or 2")
    return v


# ``format: 1`` (every file before the element types; the same as absent) or ``2``.
FormatVersion = Annotated[Literal[1, 2], BeforeValidator(_format_version)]


class Joint(Strict):
    name: str
    type: Optional[Literal["revolute", "prismatic"]] = Field(
        default=None, description="revolute (absent) or prismatic: a translation along `direction`")
    position: Optional[Point] = Field(default=None, description="a revolute joint's position (required); a "
                                      "prismatic joint's drawing position only (optional)")
    direction: Optional[NonZero] = Field(default=None, description="a prismatic joint's direction of "
                                         "translation (required for it, refused for a revolute joint)")
    compliance: Optional[Number] = Field(default=None, description="rad/(force·length) for a revolute joint, "
                                         "length/force for a prismatic one")
    fixed: Optional[bool] = Field(default=None, strict=True)

    @model_validator(mode="after")
    def _typed(self):
        if self.type == "prismatic":
            if self.direction is None:
                raise ValueError(f"{self.name}: a prismatic joint needs its direction")
        else:
            if self.position is None:
                raise ValueError(f"{self.name}: position: required key missing")
            if self.direction is not None:
                raise ValueError(f"{self.name}: a revolute joint has no direction (type: prismatic has one)")
        return self

    @property
    def at_infinity(self):
        return self.type == "prismatic"


class Spring(Strict):
    name: str
    type: Optional[Literal["line", "torsional"]] = Field(
        default=None, description="line (absent) or torsional: a pure couple, no axis")
    point: Optional[Point] = Field(default=None, description="a point on a line spring's axis (required); a "
                                   "torsional spring's drawing point only (optional)")
    direction: Optional[NonZero] = None
    stiffness: Optional[Number] = Field(default=None, description="force/length for a line spring, "
                                        "force·length/rad for a torsional one")
    fixed: Optional[bool] = Field(default=None, strict=True)
    attachments: Optional[list[Point]] = Field(default=None, min_length=2, max_length=2)

    @model_validator(mode="after")
    def _typed(self):
        if self.type == "torsional":
            if self.direction is not None or self.attachments is not None:
                raise ValueError(f"{self.name}: a torsional spring has no axis: no direction, no attachments")
        else:
            for key in ("point", "direction"):
                if getattr(self, key) is None:
                    raise ValueError(f"{self.name}: {key}: required key missing")
        return self

    @property
    def at_infinity(self):
        return self.type == "torsional"


class Achieved(Strict):
    matrix: Optional[Matrix] = None
    error: Optional[Number] = None
    tolerance: Optional[Number] = None
    min_value: Optional[Number] = None
    degeneracy: Optional[Number] = None
    warnings: Optional[list[str]] = None


class Rounding(Strict):
    digits: int = Field(ge=1, le=17, strict=True)
    values: list[Number]
    error: Number


class Quality(Strict):
    enclosing_radius: Optional[Number] = None
    value_ratio: Optional[Number] = None
    margin: Optional[Number] = None
    sensitivity: Optional[dict[str, Number]] = None
    rounding: Optional[Rounding] = None


class DeviationCentre(Strict):
    target: Point
    achieved: Point
    shift: Point = Field(description="achieved minus target centre, in length units")
    distance: Number
    distance_ell: Number = Field(description="the shift's length over the target's ℓ")


class PrincipalPair(Strict):
    """The two principal translational compliances (eigenvalues of D at the centre), major first."""

    target: list[Number] = Field(min_length=2, max_length=2)
    achieved: list[Number] = Field(min_length=2, max_length=2)
    relative_error: list[Number] = Field(min_length=2, max_length=2)


class Principal(Strict):
    target: Number
    achieved: Number
    relative_error: Number


class PrincipalDirection(Strict):
    target: Point = Field(description="the unit major eigenvector of the target's D")
    achieved: Point
    rotation: Number = Field(description="achieved minus target, degrees, in (-90, 90]")


class RoundingSteps(Strict):
    positions: Optional[Number] = Field(default=None, description="the position grid D, length units")
    values: Optional[int] = Field(default=None, ge=1, le=17, strict=True, description="significant digits N")
    directions: Optional[Number] = Field(default=None, description="the angle step A of prismatic joints' "
                                         "directions, degrees (absent: not rounded)")


class WorstQuantity(Strict):
    quantity: str = Field(max_length=80)
    value: Number
    bound: Number
    unit: str = Field(max_length=20)


class Within(Strict):
    percent: Number
    angle: Optional[Number] = None
    holds: bool = Field(strict=True)
    worst: WorstQuantity


class Deviation(Strict):
    """A rounded design against its target in physical terms, in compliance terms (C = K⁻¹ for a
    stiffness): docs/definitions.md "Deviation"."""

    rounding: Optional[RoundingSteps] = None
    centre: DeviationCentre
    translational: PrincipalPair
    rotational: Principal
    direction: Optional[PrincipalDirection] = None
    note: Optional[str] = Field(default=None, max_length=200)
    within: Optional[Within] = None


class MechanismUnits(Units):
    """The spec's units and, derived from them, the unit of the values."""

    compliance: Optional[str] = Field(default=None, max_length=80, description="unit of the joint compliances")
    stiffness: Optional[str] = Field(default=None, max_length=80, description="unit of the spring stiffnesses")
    prismatic_compliance: Optional[str] = Field(default=None, max_length=80,
                                                description="unit of the prismatic joints' compliances")
    torsional_stiffness: Optional[str] = Field(default=None, max_length=80,
                                               description="unit of the torsional springs' stiffnesses")


class _ExplicitSettings(Strict):
    """What produced the mechanism besides the target and the seed."""

    components: Optional[int] = Field(default=None, ge=1, le=8, strict=True,
                                      description="3 to 8; as few as the rank for a target of rank 1 or 2 "
                                      "(the engine's rule, checked with the target's rank)")
    objective: Optional[Literal["spread", "compact", "balanced", "robust"]] = None
    samples: Optional[int] = Field(default=None, ge=1, strict=True)
    min_spring_length: Optional[Number] = None
    workspace: Optional[dict] = None
    construction: Optional[dict] = None
    min_clearance: Optional[Number] = Field(default=None, description="the clearance conflicts were judged by "
                                            "(length units; absent: 0.05 ℓ)")
    avoid_crossings: Optional[bool] = Field(default=None, strict=True)
    types: Optional[list[Annotated[str, Field(max_length=2)]]] = Field(
        default=None, max_length=8, description="the spec's types, one or two letters a slot (RP, LT: the "
        "choice it allowed; each component's own type is its type)")


_SPEC_FIELDS = {**SerialSpec.model_fields, **ParallelSpec.model_fields}
SynthesisSettings = create_model(
    "SynthesisSettings", __base__=_ExplicitSettings, __doc__=_ExplicitSettings.__doc__,
    **{name: (_SPEC_FIELDS[name].annotation, None) for name in SETTINGS_AS_GIVEN
       if name not in _ExplicitSettings.model_fields})


class ConstructionRecord(Strict):
    roles: Optional[dict[str, str]] = None
    lines: Optional[dict[str, Optional[dict[str, Point]]]] = None
    points: Optional[dict[str, Optional[Point]]] = None
    ratio: Optional[Number] = None
    statement: Optional[str] = Field(default=None, max_length=200,
                                     description="for three or four components: what the construction satisfies")


def _names(items, prefix, what, least=MIN_COMPONENTS):
    """Components named ``J1..Jn`` / ``S1..Sn`` for one n from ``least`` (3; as few as the rank for a
    target of rank 1 or 2) to 8 (five in the paper), sorted."""

    names = [it.name for it in items]
    n = len(names)
    expected = [f"{prefix}{i}" for i in range(1, n + 1)]
    if not least <= n <= MAX_COMPONENTS or sorted(names, key=_number) != expected:
        raise ValueError(f"expected {least} to {MAX_COMPONENTS} {what}s named {prefix}1..{prefix}n "
                         f"(five in the paper), got {names}")
    return sorted(items, key=lambda it: _number(it.name))


def _number(name):
    digits = name[1:]
    return int(digits) if digits.isdigit() else 0


class MechanismFile(Strict):
    """A mechanism file (docs/formats.md), as read and validated by :func:`validate_mechanism`.

    A serial file has ``joints:``, a parallel one ``springs:`` (never both); either every component
    has a value or none does (geometry only).  ``achieved`` and ``quality`` are recomputed from
    the numbers as written (the file's own first comment, :data:`document.COMMENTS`).

    (Its JSON Schema description is set by :func:`schemas.export.json_schemas`, not by this
    docstring.)
    """
    mechanism: Literal["serial", "parallel"]
    format: Optional[FormatVersion] = Field(default=None,
                                            description="the file format: csynth writes 2 when a joint is prismatic "
                                            "or a spring torsional, and nothing otherwise (absent is 1, or 2 "
                                            "when such a component is present)")
    units: Optional[MechanismUnits] = None
    target: Target
    joints: Optional[list[Joint]] = None
    springs: Optional[list[Spring]] = None
    achieved: Optional[Achieved] = None
    deviation: Optional[Deviation] = None
    quality: Optional[Quality] = None
    construction: Optional[ConstructionRecord] = None
    seed: Optional[int] = Field(default=None, ge=0, strict=True)
    settings: Optional[SynthesisSettings] = None
    written_by: Optional[str] = Field(default=None, max_length=80, description="the csynth that wrote the file")

    @property
    def kind(self):
        """The element kind of the file's ``mechanism:`` (duality.SERIAL or duality.PARALLEL)."""
        return KINDS[self.mechanism]

    @model_validator(mode="after")
    def _components(self):
        kind = self.kind
        own, other = kind.components, kind.dual.components  # "joints" / "springs": the list keys
        if getattr(self, other) is not None:
            raise ValueError(f"a {kind.mechanism} mechanism has {own}, not {other}")
        if getattr(self, own) is None:
            raise ValueError(f"{own}: required key missing")
        least = self.target.rank if self.target.rank in (1, 2) else MIN_COMPONENTS
        setattr(self, own, _names(getattr(self, own), kind.prefix, kind.component, least))
        values = [getattr(c, kind.value_name) for c in getattr(self, own)]
        if any(v is None for v in values) and not all(v is None for v in values):
            raise ValueError("give a value for every component or for none (geometry only)")
        typed = [c.name for c in getattr(self, own) if c.at_infinity]
        if typed and self.format is not None and self.format != TYPED_FORMAT:
            raise ValueError(f"format: a file with a prismatic joint or a torsional spring ({', '.join(typed)}) "
                             f"is `format: {TYPED_FORMAT}` (or gives none), not {self.format}")
        if self.target.rank in (1, 2):
            if self.format is not None and self.format != TYPED_FORMAT:
                raise ValueError(f"format: a file with a target of rank {self.target.rank} is "
                                 f"`format: {TYPED_FORMAT}` (or gives none), not {self.format}")
            if self.target.form != kind.form:
                raise ValueError(f"target.rank: a target of rank {self.target.rank} is given in the mechanism's "
                                 f"own form (target.{kind.form} for a {kind.mechanism} mechanism), not as its "
                                 f"{self.target.form}")
        return self

    @property
    def components(self):
        """The joints or the springs, in name order."""
        return getattr(self, self.kind.components)


def _joint(item):
    """A file's joint as the engine's :class:`~compliance_synth.design.components.Joint`."""

    if item.type == "prismatic":  # its drawing position as written, or the Mechanism's default
        return components.Joint.prismatic(item.name, item.direction, item.compliance, bool(item.fixed), item.position)
    return components.Joint(item.name, item.position, item.compliance, bool(item.fixed))


def _spring(item):
    """A file's spring as the engine's :class:`~compliance_synth.design.components.Spring` (its attachment
    points as written, or None)."""

    if item.type == "torsional":  # its drawing point as written, or the Mechanism's default
        return components.Spring.torsional(item.name, item.stiffness, bool(item.fixed), item.point)
    return components.Spring(item.name, item.point, item.direction, item.stiffness, bool(item.fixed), item.attachments)


_COMPONENT = {POINTS: _joint, LINES: _spring}  # a file's component as the engine's

# The blocks a file carries that the Mechanism keeps verbatim in ``extra`` (information: verify
# and the writer compute them again from the numbers as written).
_EXTRA = ("achieved", "deviation", "quality", "written_by")


def _settings_of(model: MechanismFile):
    """The file's ``seed`` and ``settings`` as the :class:`~compliance_synth.design.options.SynthesisOptions`
    that produced it (validated by the engine's checks: a hand-edited setting that no synthesis
    takes is an error naming ``settings.<key>``); the workspace keeps its plain data as written."""

    given = model.settings.model_dump(exclude_none=True) if model.settings is not None else {}
    given.setdefault("components", len(model.components))
    if model.target.rank in (1, 2):  # as few components as the rank
        given["rank"] = model.target.rank
    if "workspace" in given:
        try:
            given["workspace"] = Workspace.model_validate(given["workspace"]).region()
        except ValueError as exc:
            raise SpecError(one_line(format_validation_error(exc)) if hasattr(exc, "errors") else str(exc),
                            "settings.workspace") from None
    try:
        return SynthesisOptions(model.kind, seed=model.seed, **given)
    except SpecError as exc:
        raise SpecError(str(exc).removeprefix(f"{exc.field}: ") if exc.field else str(exc),
                        f"settings.{exc.field}" if exc.field else "settings") from None


def mechanism_of(model: MechanismFile, target):
    """The :class:`~compliance_synth.design.mechanism.Mechanism` of a validated mechanism file.

    Parameters
    ----------
    model : MechanismFile
        Validated (:func:`validate_mechanism`).
    target : compliance_synth.behaviour.target.Target
        Its target, validated and normalized once.

    Returns
    -------
    Mechanism
        Its components as written (``fixed`` absent: False), the construction record as written,
        the settings as given (null keys left out), the units as read (``length``, ``force`` and the
        file's value units), the warnings of ``achieved``, and in ``extra`` the blocks
        ``achieved``, ``deviation``, ``quality`` and ``written_by`` as read, and ``target``: the
        target's derived fields as recorded (``centre``, ``characteristic_length``, ``kappa``).
    """

    components = tuple(_COMPONENT[model.kind.element](c) for c in model.components)
    record = model.construction.model_dump(exclude_unset=True) if model.construction is not None else None
    settings = None
    if model.seed is not None or model.settings is not None:
        settings = _settings_of(model)
    extra = {}
    for key in _EXTRA:
        value = getattr(model, key)
        if value is not None:
            extra[key] = value if isinstance(value, str) else value.model_dump(exclude_unset=True)
    recorded = {key: getattr(model.target, key) for key in ("centre", "characteristic_length", "kappa", "direction")
                if getattr(model.target, key, None) is not None}
    if model.target.principal is not None:
        recorded["principal"] = model.target.principal.model_dump()
    if recorded:  # the target's derived fields as the file records them (verify warns when stale)
        extra["target"] = recorded
    warnings = (model.achieved.warnings or []) if model.achieved is not None else []
    return Mechanism(model.kind, target, components, construction=record, warnings=tuple(warnings),
                     settings=settings, units=_units_of(model.units),
                     extra=extra)


def _units_of(units):
    """The file's units as read (the typed components' value units only where written)."""
    if units is None:
        return None
    out = units.model_dump()
    for key in ("prismatic_compliance", "torsional_stiffness"):
        if out.get(key) is None:
            out.pop(key, None)
    return out


def validate_mechanism(data, source: str):
    """Validate a loaded mechanism document and return its Mechanism.

    The target is checked exactly as a spec's matrix is (``target.check_behaviour``: finite,
    symmetric within τ, positive definite, κ within ``KAPPA_LIMIT`` and τ within ``TAU_LIMIT``), with the
    field path ``target.compliance`` / ``target.stiffness``, and replaced by its symmetric part
    (docs/definitions.md, "Symmetry and numerical singularity").

    Parameters
    ----------
    data : object
        The loaded YAML document.
    source : str
        The file's name, prefixed to every message.

    Returns
    -------
    compliance_synth.design.mechanism.Mechanism
        :func:`mechanism_of` the validated file, its target validated and normalized once.

    Raises
    ------
    SchemaError
        ``data`` is not a mapping, or not a valid mechanism file (the message:
        ``<source>: field.path: problem``, :func:`~schemas.common.one_line`).
    SpecError
        The target's matrix is not a valid behaviour (or :class:`NumericallySingularError`, a
        subclass), the same class and message as for a spec's matrix, the field prefixed by
        ``source``.  All exit 2.
    """

    if not isinstance(data, dict):
        raise SchemaError(f"{source}: expected a mapping of mechanism keys at the top level")
    try:
        mech = MechanismFile.model_validate(data)
    except ValidationError as exc:
        raise SchemaError(f"{source}: {one_line(format_validation_error(exc))}") from None
    form = mech.target.form
    try:
        with np.errstate(all="ignore"):
            if mech.target.rank in (1, 2):  # the rank test (docs/definitions.md), the matrix as written kept
                target = ranked_behaviour(mech.target.matrix, form, mech.target.rank, "target.rank")
            else:
                target = target_of(mech.target.matrix, form, f"target.{form}")  # normalized once, kept
    except SpecError as exc:
        # the same class and message as for a spec's matrix, the field prefixed by the file
        raise type(exc)(exc.args[0], f"{source}: {exc.field}") from None
    # judged as its symmetric part (the file's own matrix is not kept beside it)
    try:
        return mechanism_of(mech, dataclasses.replace(target, given=None))
    except SpecError as exc:  # its settings, checked as a synthesis' options are
        raise SchemaError(f"{source}: {exc}") from None


def load_mechanism(path):
    """Read, parse and validate a mechanism file.

    Parameters
    ----------
    path : str or Path
        ``-`` reads stdin.

    Returns
    -------
    compliance_synth.design.mechanism.Mechanism
        The mechanism as written (:func:`validate_mechanism`).

    Raises
    ------
    SchemaError
        Unreadable, not YAML csynth accepts, a spec rather than a mechanism file, or invalid
        (:func:`validate_mechanism`); exit 2.
    """
    source = str(path)
    data = _read(path)
    if _is_spatial(data):
        raise SchemaError(f"{source}: a spatial mechanism file (`space: spatial`): only `csynth verify` and "
                          "`csynth draw` read it so far (no refit or rounding of spatial mechanisms yet)")
    return validate_mechanism(data, source)


def load_any_mechanism(path):
    """Read a planar or a spatial mechanism file: a
    :class:`~compliance_synth.design.mechanism.Mechanism` as :func:`load_mechanism` gives it, or
    (``space: spatial``) a :class:`~compliance_synth.spatial.mechanism6.SpatialMechanism`
    (:func:`~schemas.spatial_mechanism.validate_spatial_mechanism`).  Errors as :func:`load_mechanism`'s."""
    source = str(path)
    data = _read(path)
    if _is_spatial(data):
        return validate_spatial_mechanism(data, source)
    return validate_mechanism(data, source)


def _is_spatial(data):
    """Whether a loaded document says ``space: spatial``."""
    return isinstance(data, dict) and data.get("space") == "spatial"


def _read(path):
    """The loaded YAML document of a mechanism file, refusing a spec (:func:`load_mechanism`)."""
    source = str(path)
    try:
        data = load_yaml_file(path)
    except YamlLoadError as exc:
        raise SchemaError(f"{source}: {exc}") from None
    if isinstance(data, dict) and "target" not in data:
        found = next((k for k in ("compliance", "stiffness") if k in data), None)
        if found:
            kind = data.get("mechanism") if data.get("mechanism") in KINDS else None
            how = f"`csynth {kind}`" if kind else "`csynth serial` or `csynth parallel`"
            raise SchemaError(f"{source}: this is a spec (it has `{found}:` and no `target:`), not a "
                              f"mechanism file: {how} synthesizes a mechanism from it")
    return data

