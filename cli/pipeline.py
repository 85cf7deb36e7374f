"""From a spec file to the mechanism document and its diagram (no printing, no exits).

Shared by the single commands and by ``csynth batch`` workers, so every path gives the same
bytes and the same one-line messages.
"""
from __future__ import annotations

from dataclasses import dataclass

from compliance_synth.schemas.files import OutputError, same_file, write_atomically  # noqa: F401 (re-exported)


@dataclass
class Outcome:
    """What one spec produced: texts to write, or the error that stopped it.

    Attributes
    ----------
    spec : str
        The spec's path as given.
    kind : {"serial", "parallel"} or None
    status : str
        ``"realized"``, ``"not realized"``, ``"invalid"``, ``"skipped"``, ``"io error"``,
        ``"timeout"`` or ``"internal error"``.
    message : str
        The one-line message (``"<spec>: ..."``) of a spec that did not produce its files.
    mechanism_text, svg_text : str or None
        The files' texts (design 1).
    epsilon, tolerance, min_value : float or None
        ε, τ and the smallest value of design 1.
    exit_code : int
        0, or the error's exit status (2; 3 for no mechanism).
    extra_designs : list of tuple or None
        ``[(mechanism text, svg text)]`` for designs 2..N.
    seed : int or None
    warnings : list of str or None
        The mechanism file's warnings (``achieved.warnings``), shown to the user.
    detail : str
        What ``--verbose`` shows of the sampler's choices.
    within : dict or None
        ``--round``: the rounded design's verdict (:func:`deviation.judge`) and its words.
    """

    spec: str
    kind: str | None
    status: str  # "realized" | "not realized" | "invalid" | "skipped" | "io error" | "timeout" | "internal error"
    message: str = ""
    mechanism_text: str | None = None
    svg_text: str | None = None
    epsilon: float | None = None
    tolerance: float | None = None
    min_value: float | None = None
    exit_code: int = 0
    extra_designs: list = None  # [(mechanism text, svg text)] for designs 2..N
    seed: int | None = None
    warnings: list = None  # the mechanism file's warnings (achieved.warnings), shown to the user
    detail: str = ""  # what `--verbose` shows of the sampler's choices
    within: dict | None = None  # --round: the rounded design's verdict (deviation.judge) and its words


def synthesize_spec(path, kind: str | None, seed: int | None = None, svg: bool = True,
                    designs: int = 1, round_digits: int = 3, components: int | None = None,
                    svg_view: str = "construction", rounding: dict | None = None, data=None) -> Outcome:
    """Run one spec; CsynthError subclasses become an Outcome with the message and exit code.

    Parameters
    ----------
    path : str or Path
        The spec (``-``: stdin).
    kind : {"serial", "parallel"} or None
        The command's kind; None (batch): the spec's ``mechanism:``.
    seed : int or None
        ``--seed`` (None: the spec's, else 0).
    svg : bool
        Whether to draw the diagram.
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

    Returns
    -------
    Outcome
        The texts to write, or the status and one-line message that stopped it (never raises a
        CsynthError).
    """
    from compliance_synth.errors import CsynthError, InternalError

    source = str(path)
    try:
        return _synthesize(source, kind, seed, svg, designs, round_digits, components, svg_view, rounding, data)
    except InternalError as exc:  # a defect of csynth, never filed as the user's fault
        return Outcome(source, kind, "internal error", f"{source}: {exc}", exit_code=exc.exit_code)
    except CsynthError as exc:
        lines = str(exc)
        if not lines.startswith(source + ":"):
            lines = f"{source}: {lines}"
        status = "not realized" if exc.exit_code == 3 else "invalid"
        return Outcome(source, kind, status, lines, exit_code=exc.exit_code)
    except Exception as exc:  # a defect: still one line, never a traceback
        return Outcome(source, kind, "internal error",
                       f"{source}: internal error: {type(exc).__name__}: {exc}", exit_code=2)


def _synthesize(source, kind, seed, svg, designs, round_digits, components=None, svg_view="construction",
                rounding=None, data=None):
    from compliance_synth.mechanism import from_synthesis
    from compliance_synth.schemas.files import mechanism_texts
    from compliance_synth.schemas.spec import load_spec, synthesis_options
    from compliance_synth.target import target_of

    spec = load_spec(source, kind, components, data)
    kind = kind or spec.mechanism
    target = target_of(spec.matrix, spec.form)  # validated and normalized once, for every layer below
    seed = seed if seed is not None else (spec.seed if spec.seed is not None else 0)
    import compliance_synth

    synth = getattr(compliance_synth, f"synthesize_{kind}")  # loaded on first use: the other kind's module is not
    options = synthesis_options(spec, seed, designs)
    result = synth(target, options=options)
    singles = [result] if designs == 1 else [result.take(i) for i in range(designs) if result.ok[i]]
    shortfall = []
    if designs > 1 and len(singles) < designs:
        from compliance_synth.errors import NoMechanismError

        found = singles
        if not found:
            raise NoMechanismError(f"no admissible distinct design found, {designs} asked: raise samples: "
                                   "(the sampler's candidate budget) to search further")
        # the designs found are written (numbered 1..k), with a warning that says how to find more
        shortfall = [f"only {len(found)} of the {designs} designs asked are admissible and distinct: "
                     f"wrote {len(found)}; raise samples: (the sampler's candidate budget) to search further"]
        singles = found
    units = spec.units.model_dump() if spec.units is not None else None
    mechs = [from_synthesis(r, target, options, units) for r in singles]  # the options as its settings  # warnings: with its conflicts
    if rounding is not None:
        mechs = [_rounded(m, rounding, options.workspace, k, len(mechs))
                 for k, m in enumerate(mechs, start=1)]
    made = [mechanism_texts(m, svg, round_digits, view=svg_view, rounding=rounding) for m in mechs]
    text, svg_text, report = made[0]
    roles = (report.get("roles") or {})
    detail = (f"degeneracy {report['degeneracy']:.3g} (bar 1e-3), smallest value {report['min_value']:.4g}"
              + (f", paper roles {', '.join(f'{k}={v}' for k, v in roles.items())}" if roles else ""))
    return Outcome(source, kind, "realized", "", text, svg_text, report["epsilon"],
                   report["tolerance"], report["min_value"],
                   extra_designs=[(t, g) for t, g, _ in made[1:]], seed=seed, detail=detail,
                   warnings=list(mechs[0].warnings) + shortfall,
                   within=_within_words(report, target, units) if rounding is not None else None)


def _rounded(mech, rounding, workspace, k, count):
    """Design ``k`` rounded (``--round``); NoMechanismError (exit 3) naming the worst quantity and
    the first finer roundings that meet the bound when it is not within ``--within``."""
    from compliance_synth.errors import NoMechanismError
    from compliance_synth.deviation import bound_text, worst_text
    from compliance_synth.rounding import finer_roundings, round_mechanism, rounding_text

    args = (rounding.get("positions"), rounding.get("values"), workspace, rounding.get("percent", 1.0),
            rounding.get("angle"))
    rounded = round_mechanism(mech, *args)
    if rounded.within["holds"]:
        return rounded.mechanism
    bound = bound_text(rounding.get("percent", 1.0), rounding.get("angle"))
    unit = (mech.units or {}).get("length")
    finer = finer_roundings(mech, *args)
    hint = ("; finer rounding that meets it: " + ", or ".join(rounding_text(f["positions"], f["values"]) for f in finer)
            if finer else "; no finer rounding tried (positions D/2 … D/16, values N+1 … N+4) meets it")
    design = f"design {k}: " if count > 1 else ""
    raise NoMechanismError(f"{design}the rounded design ({rounding_text(args[0], args[1])}) is not within {bound}: "
                           f"worst: {worst_text(rounded.within, rounded.deviation, mech.ell, unit)}{hint}; "
                           "nothing written")


def _within_words(report, target, units):
    """The rounded design's verdict for the result line: ``{"holds", "worst", "text"}``."""
    from compliance_synth.deviation import worst_text

    block = report["deviation"]
    unit = (units or {}).get("length")
    return {**block["within"], "text": worst_text(block["within"], block, float(target.ell), unit)}
