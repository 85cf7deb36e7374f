"""From a spec file to the mechanism document and its diagram (no printing, no exits).

Shared by the single commands and by ``csynth batch`` workers, so every path gives the same
bytes and the same one-line messages.
"""
from __future__ import annotations

from dataclasses import dataclass

from compliance_synth.schemas.files import OutputError, same_file, write_atomically  # noqa: F401 (re-exported)


@dataclass
class Outcome:
    """What one spec produced: texts to write, or the error that stopped it."""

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


def synthesize_spec(path, kind: str | None, seed: int | None = None, svg: bool = True,
                    designs: int = 1, round_digits: int = 3, components: int | None = None,
                    svg_view: str = "construction") -> Outcome:
    """Run one spec; CsynthError subclasses become an Outcome with the message and exit code."""
    from compliance_synth.errors import CsynthError, InternalError

    source = str(path)
    try:
        return _synthesize(source, kind, seed, svg, designs, round_digits, components, svg_view)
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


def _synthesize(source, kind, seed, svg, designs, round_digits, components=None, svg_view="construction"):
    from compliance_synth.mechanism import from_synthesis
    from compliance_synth.schemas.files import mechanism_texts
    from compliance_synth.schemas.spec import (construction_dict, fixed_dict, load_spec, spec_settings,
                                               synthesis_options)
    from compliance_synth.target import target_of

    spec = load_spec(source, kind, components)
    kind = kind or spec.mechanism
    target = target_of(spec.matrix, spec.form)  # validated and normalized once, for every layer below
    seed = seed if seed is not None else (spec.seed if spec.seed is not None else 0)
    if kind == "serial":  # the other kind's modules are not imported
        from compliance_synth import synthesize_serial as synth
    else:
        from compliance_synth import synthesize_parallel as synth
    result = synth(target, fixed=fixed_dict(spec), seed=seed, construction=construction_dict(spec),
                   designs=designs, **synthesis_options(spec))
    singles = [result] if designs == 1 else [result.take(i) for i in range(designs)]
    shortfall = []
    if designs > 1 and not all(r.ok for r in singles):
        from compliance_synth.errors import NoMechanismError

        found = [r for r in singles if r.ok]
        if not found:
            raise NoMechanismError(f"no admissible distinct design found, {designs} asked: raise samples: "
                                   "(the sampler's candidate budget) to search further")
        # the designs found are written (numbered 1..k), with a warning that says how to find more
        shortfall = [f"only {len(found)} of the {designs} designs asked are admissible and distinct: "
                     f"wrote {len(found)}; raise samples: (the sampler's candidate budget) to search further"]
        singles = found
    settings = spec_settings(spec, seed)
    units = spec.units.model_dump() if spec.units is not None else None
    mechs = [from_synthesis(r, target, settings, units) for r in singles]  # warnings: with its conflicts
    made = [mechanism_texts(m, svg, round_digits, view=svg_view) for m in mechs]
    text, svg_text, report = made[0]
    roles = (report.get("roles") or {})
    detail = (f"degeneracy {report['degeneracy']:.3g} (bar 1e-3), smallest value {report['min_value']:.4g}"
              + (f", paper roles {', '.join(f'{k}={v}' for k, v in roles.items())}" if roles else ""))
    return Outcome(source, kind, "realized", "", text, svg_text, report["epsilon"],
                   report["tolerance"], report["min_value"],
                   extra_designs=[(t, g) for t, g, _ in made[1:]], seed=seed, detail=detail,
                   warnings=list(mechs[0].warnings) + shortfall)
