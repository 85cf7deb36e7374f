"""A 6×6 spec to its spatial mechanism documents (``csynth serial|parallel`` on a spatial spec):
read and validate the spec's keys for space, run the sampler
(:func:`compliance_synth.spatial.synthesis6.synthesize6`), write each design as a spatial mechanism
file's text (docs/formats.md, "Spatial mechanism files") and verify it as written
(:func:`~compliance_synth.service.verify6.verify_spatial`), and draw it when asked
(:mod:`compliance_synth.diagram.spatial`: a 3-D view and three projections).  No printing, no exits,
nothing written.
"""
from __future__ import annotations

from dataclasses import dataclass

from compliance_synth.errors import CsynthError, InternalError, SpecError
from compliance_synth.schemas.behaviour_spec import load_behaviour
from compliance_synth.schemas.common import SchemaError
from compliance_synth.schemas.spatial_mechanism import validate_spatial_mechanism
from compliance_synth.schemas.spatial_spec import fixed_entries6, spec_options6
from compliance_synth.schemas.spec import spec_mechanism
from compliance_synth.schemas.yaml_writer import dump_yaml
from compliance_synth.spatial.synthesis6 import DEFAULT_COMPONENTS6, synthesize6
from compliance_synth.spatial.target6 import target6

from .spatial_files import elements_document, one_drawing
from .verify6 import verify_spatial

__all__ = ["is_spatial_spec", "synthesize_spatial", "design_texts", "SpatialSynthesis", "SPATIAL_SPEC_KEYS", "NOT_YET_SPATIAL"]

# the keys a 6×6 spec may give to synthesis (docs/formats.md, "Spatial specs")
SPATIAL_SPEC_KEYS = ("mechanism", "compliance", "stiffness", "rank", "units", "seed", "components", "types",
                     "objective", "samples", "fixed")
# planar keys that a 6×6 spec may not give yet
NOT_YET_SPATIAL = ("workspace", "construction", "min_clearance", "avoid_crossings", "min_spring_length")


@dataclass(frozen=True)
class SpatialReport:
    """Design 1's verification as written: ε, τ, the smallest value, the degeneracy."""

    epsilon: float
    tolerance: float
    min_value: float
    degeneracy: float


@dataclass(frozen=True)
class SpatialSynthesis:
    """``kind``, ``seed``, the designs' file texts (best first), design 1's ``report`` (its
    ``verification`` a :class:`SpatialReport`) and the sampler's ``detail`` words."""

    kind: str
    seed: int
    texts: list
    report: object
    detail: str


@dataclass(frozen=True)
class _Written:
    verification: SpatialReport


def is_spatial_spec(data) -> bool:
    """Whether a loaded spec document gives a 6×6 matrix (6 rows) as its compliance or stiffness."""
    if not isinstance(data, dict):
        return False
    return any(isinstance(data.get(form), list) and len(data[form]) == 6 for form in ("compliance", "stiffness"))


def _options(data, source, kind, components):
    """The sampler's options of a 6×6 spec, each checked (SchemaError naming the file and field)."""
    for key in data:
        if key in NOT_YET_SPATIAL:
            raise SchemaError(f"{source}: {key}: not yet supported for 6×6 specs")
        if key not in SPATIAL_SPEC_KEYS:
            raise SchemaError(f"{source}: {str(key)[:40]}: unknown key for a 6×6 spec (known: "
                              f"{', '.join(SPATIAL_SPEC_KEYS)})")
    kind = spec_mechanism(data, source, kind)
    model = spec_options6(data, source, kind)  # seed, components, types, objective, samples, rank, units
    seed, types, fixed = model.seed, model.types, data.get("fixed")
    n = components if components is not None else model.components
    if n is None:  # with k fixed components six free ones by default
        n = len(types) if types is not None else DEFAULT_COMPONENTS6 + (len(fixed) if isinstance(fixed, dict) else 0)
    fixed = None if fixed is None else fixed_entries6(fixed, source, kind, n)
    objective, samples = model.objective, model.samples
    return kind, {"components": n, "types": types, "objective": objective, "samples": samples, "fixed": fixed}, seed


def _drawing(mech):
    """The SVG text of a spatial mechanism's drawing."""
    from compliance_synth.diagram import render  # matplotlib: only when a diagram is drawn

    return render(mech, "svg")


def design_texts(given, form, kind, target, elements, units, rank, fixed, source, svg):
    """``(file text, SVG text or None, verify report)`` of one spatial design: its document
    (``spatial_files.elements_document``), verified as written (an InternalError if the exact check
    disagrees with the sampler's), drawn when ``svg``."""
    doc = elements_document(given, form, kind, target, elements, units, rank, fixed=fixed)
    text = dump_yaml(doc)
    written = validate_spatial_mechanism(doc, source)
    report = verify_spatial(written)
    if not report["realized"]:  # the sampler checked ε in floats: the exact check must agree
        raise InternalError(f"{source}: the written design does not verify: {'; '.join(report['reasons'])}")
    return text, _drawing(written) if svg else None, report


def synthesize_spatial(source, data, kind, seed=None, designs=1, components=None, rounding=None,
                       units=None, svg=False, view="construction") -> SpatialSynthesis:
    """Synthesize one 6×6 spec (module docstring).

    Parameters
    ----------
    source : str
        The spec's name (prefixed to every message).
    data : dict
        Its loaded document (:func:`is_spatial_spec`).
    kind : "serial", "parallel" or None (batch: the spec's ``mechanism:``)
    seed : int or None
        ``--seed`` (None: the spec's, else 0).
    designs : int
    components : int or None
        ``--components``.
    rounding, units
        ``--round`` and ``--units``: not yet supported for 6×6 specs (exit 2 when given).
    svg : bool
        Whether to draw each design (its SVG text beside its file's text in ``texts``).
    view : str
        ``--svg-view``: a spatial mechanism has one drawing, so only ``"construction"`` (exit 2 else).

    Raises
    ------
    CsynthError
        An invalid spec (exit 2) or no admissible mechanism (exit 3), naming the file.
    """
    for given, option in ((rounding, "--round"), (units, "--units")):
        if given is not None:
            raise SpecError(f"{source}: {option} is not yet supported for 6×6 specs")
    if svg and view != "construction":
        raise SpecError(f"{source}: {one_drawing('--svg-view', view)}")
    spec = load_behaviour(source, data)
    kind, options, spec_seed = _options(data, source, kind, components)
    seed = seed if seed is not None else (spec_seed if spec_seed is not None else 0)
    try:
        target = target6(spec.matrix, spec.form, spec.rank)
        result = synthesize6(target, kind, seed=seed, designs=designs, **options)
    except CsynthError as exc:
        raise type(exc)(f"{source}: {exc}") from None
    texts, reports = [], []
    for design in result.designs:
        text, drawing, report = design_texts(spec.matrix, spec.form, kind, target, design.elements, spec.units,
                                             spec.rank, options["fixed"], source, svg)
        texts.append((text, drawing))
        reports.append(report)
    first, best = reports[0], result.designs[0]
    verification = SpatialReport(first["epsilon"], first["tolerance"], first["smallest_value"], first["degeneracy"])
    reach = "n/a" if best.reach is None else f"{best.reach:.3g} ℓ₆"
    screws = f", {result.screws} screw element(s) (O3)" if result.screws else ""
    detail = (f"degeneracy {first['degeneracy']:.3g} (bar 1e-3), largest reach {reach}, {result.admissible} of "
              f"{result.candidates} candidates admissible{screws}")
    return SpatialSynthesis(kind, seed, texts, _Written(verification), detail)
