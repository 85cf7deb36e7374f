"""A spec file to its mechanism documents and diagrams (``csynth serial``, ``parallel`` and every
``batch`` worker): read and validate the spec, synthesize, round (``--round``), and make each
design's file text, diagram and report.  No printing, no exits, nothing written.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from compliance_synth.behaviour.deviation import bound_text, worst_text
from compliance_synth.behaviour.target import target_of
from compliance_synth.design.conversion import converted_mechanism
from compliance_synth.design.mechanism import from_synthesis
from compliance_synth.errors import NoMechanismError, SpecError
from compliance_synth.schemas.common import SchemaError
from compliance_synth.schemas.spec import load_spec, synthesis_options
from compliance_synth.schemas.yaml_loader import YamlLoadError, load_yaml_file

from . import api
from .documents import mechanism_texts
from .synthesize6 import is_spatial_spec, synthesize_spatial

__all__ = ["SpecSynthesis", "synthesize_file"]


@dataclass(frozen=True)
class SpecSynthesis:
    """What one spec produced (its designs realized; any failure raised instead).

    Attributes
    ----------
    kind : {"serial", "parallel"}
    seed : int
        The seed used (``--seed``, else the spec's, else 0).
    texts : list of (str, str or None)
        Per design (1..N): its mechanism file's text and its diagram's SVG (None without one).
    report : WrittenReport
        Design 1's verification as written (:func:`~compliance_synth.service.documents.mechanism_texts`).
    warnings : list of str
        Design 1's file warnings, and a shortfall of designs if fewer were admissible than asked.
    detail : str
        What ``--verbose`` shows of the sampler's choices.
    within : dict or None
        ``--round``: the rounded design's verdict and its words (``holds``, ``worst``, ``text``).
    space : {"planar", "spatial"}
        A spatial (6×6) spec's designs are spatial mechanism files, drawn by
        :mod:`compliance_synth.diagram.spatial` (one view: ``svg_view`` other than construction is exit 2).
    """

    kind: str
    seed: int
    texts: list
    report: object
    warnings: list
    detail: str
    within: dict | None = None
    space: str = "planar"


def synthesize_file(source, kind, seed, svg, designs, round_digits, components=None, svg_view="construction",
                    rounding=None, data=None, units=None) -> SpecSynthesis:
    """Synthesize one spec file (``csynth serial|parallel``, a ``batch`` worker).

    Parameters
    ----------
    source : str
        The spec's path (``-``: stdin).
    kind : {"serial", "parallel"} or None
        The command's kind; None (batch): the spec's ``mechanism:``.
    seed : int or None
        ``--seed`` (None: the spec's, else 0).
    svg : bool
        Whether to draw each design's diagram.
    designs : int
        ``--designs``.
    round_digits : int
        Significant digits of the quality report's rounding check.
    components : int or None
        ``--components``.
    svg_view : {"construction", "build", "both"}
    rounding : dict or None
        ``{"positions": D, "values": N, "percent": P, "angle": A}`` (``--round``, ``--within``).
    data : optional
        The spec's document, if already read (batch reads it to tell specs from other files).
    units : (str, str) or None
        ``--units LENGTH,FORCE``: every design converted to them before it is written, verified and
        drawn (:mod:`compliance_synth.design.conversion`); the spec must name its own units.

    Returns
    -------
    SpecSynthesis

    Raises
    ------
    CsynthError
        The spec is invalid (exit 2) or no admissible design was found (NoMechanismError, exit 3).
    """
    if data is None:
        try:
            data = load_yaml_file(source)
        except YamlLoadError as exc:
            raise SchemaError(f"{source}: {exc}") from None
    if is_spatial_spec(data):  # a 6×6 matrix: the spatial sampler and its drawings (one view)
        made = synthesize_spatial(source, data, kind, seed, designs, components, rounding, units, svg, svg_view)
        return SpecSynthesis(made.kind, made.seed, made.texts, made.report, [], made.detail, space="spatial")
    spec = load_spec(source, kind, components, data)
    kind = kind or spec.mechanism
    # validated and normalized once, for every layer below (a rank-1 or -2 target: by its rank test)
    target = target_of(spec.matrix, spec.form) if spec.rank in (None, 3) else spec.matrix
    if getattr(spec.matrix, "given", None) is not None and spec.rank in (None, 3):  # a principal form: kept
        target = dataclasses.replace(target, principal=spec.matrix.given)
    seed = seed if seed is not None else (spec.seed if spec.seed is not None else 0)
    synth = getattr(api, f"synthesize_{kind}")  # imports its kind's engine module only
    options = synthesis_options(spec, seed, designs)
    result = synth(target, options=options)
    singles = [result] if designs == 1 else [result.take(i) for i in range(designs) if result.ok[i]]
    shortfall = []
    if designs > 1 and len(singles) < designs:
        if not singles:
            raise NoMechanismError(f"no admissible distinct design found, {designs} asked: raise samples: "
                                   "(the sampler's candidate budget) to search further")
        # the designs found are written (numbered 1..k), with a warning that says how to find more
        shortfall = [f"only {len(singles)} of the {designs} designs asked are admissible and distinct: "
                     f"wrote {len(singles)}; raise samples: (the sampler's candidate budget) to search further"]
    spec_units = spec.units.model_dump() if spec.units is not None else None
    mechs = [from_synthesis(r, target, options, spec_units) for r in singles]  # the options as its settings
    if units is not None:
        mechs = [_converted(m, units) for m in mechs]
    if rounding is not None:
        mechs = [_rounded(m, rounding, m.settings.workspace, k, len(mechs)) for k, m in enumerate(mechs, start=1)]
    made = [mechanism_texts(m, svg, round_digits, view=svg_view, rounding=rounding) for m in mechs]
    report = made[0][2]
    roles = report.roles or {}
    checked = report.verification
    detail = (f"degeneracy {checked.degeneracy:.3g} (bar 1e-3), smallest value {checked.min_value:.4g}"
              + (f", paper roles {', '.join(f'{k}={v}' for k, v in roles.items())}" if roles else ""))
    return SpecSynthesis(kind, seed, [(t, g) for t, g, _ in made], report, list(mechs[0].warnings) + shortfall,
                         detail, _within_words(report, mechs[0].target, mechs[0].units) if rounding is not None
                         else None)


def _converted(mech, units):
    """``--units``: the design written in other units; the spec must name its own."""
    if mech.units is None:
        raise SpecError("--units converts from the spec's own units: give them in the spec "
                        "(units: {length: ..., force: ...})", "units")
    return converted_mechanism(mech, *units)


def _rounded(mech, rounding, workspace, k, count):
    """Design ``k`` rounded (``--round``); NoMechanismError (exit 3) naming the worst quantity and
    the first finer roundings that meet the bound when it is not within ``--within``."""
    from compliance_synth.design.rounding import finer_roundings, round_mechanism, rounding_words  # --round only

    if mech.rank < 3:  # the deviation is measured at the compliance centre and in ℓ: neither exists
        raise SpecError(f"--round is not supported for a target of rank {mech.rank} (its deviation is measured at "
                        "the centre and in ℓ, which it does not have)", "rank")
    args = (rounding.get("positions"), rounding.get("values"), workspace, rounding.get("percent", 1.0),
            rounding.get("angle"))
    turn = {"directions": rounding.get("directions")}
    rounded = round_mechanism(mech, *args, **turn)
    if rounded.within["holds"]:
        return rounded.mechanism
    bound = bound_text(rounding.get("percent", 1.0), rounding.get("angle"))
    unit = (mech.units or {}).get("length")
    finer = finer_roundings(mech, *args, **turn)
    tried = ", ".join(([] if args[0] is None else ["positions D/2 … D/16"])
                      + ([] if turn["directions"] is None else ["directions A/2 … A/16"])
                      + ([] if args[1] is None else ["values N+1 … N+4"]))
    hint = ("; finer rounding that meets it: " + ", or ".join(rounding_words(f) for f in finer)
            if finer else f"; no finer rounding tried ({tried}) meets it")
    design = f"design {k}: " if count > 1 else ""
    raise NoMechanismError(f"{design}the rounded design ({rounding_words(rounding)}) is not within {bound}: "
                           f"worst: {worst_text(rounded.within, rounded.deviation, mech.ell, unit)}{hint}; "
                           "nothing written")


def _within_words(report, target, units):
    """The rounded design's verdict for the result line: ``{"holds", "worst", "text"}``."""
    block = report.deviation
    unit = (units or {}).get("length")
    return {**block["within"], "text": worst_text(block["within"], block, float(target.ell), unit)}
