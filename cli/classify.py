"""``csynth classify``: print what a spec's behaviour is and which element types realize it."""
from __future__ import annotations

import json

import typer

from compliance_synth.errors import CsynthError
from compliance_synth.schemas.atomic import OutputError
from compliance_synth.service.classify import classify_spec
from compliance_synth.service.spatial_files import write_spec_mechanism


def _g(x, digits=6):
    return "n/a" if x is None else f"{x:.{digits}g}"


def classify_command(spec, as_json: bool, write_mechanism=None) -> int:
    """Classify one spec; exit 0, or 2 (one line on stderr naming the file and field) for a bad one.
    ``write_mechanism``: also write the 6×6 spec's spatial mechanism file there (exit 3 when no
    construction realizes it)."""
    try:
        doc = classify_spec(spec)
        written = None if write_mechanism is None else write_spec_mechanism(spec, write_mechanism)
    except (CsynthError, OutputError) as exc:
        text = " ".join(str(exc).split())
        typer.echo(text if text.startswith(str(spec)) else f"{spec}: {text}", err=True)
        return getattr(exc, "exit_code", 2)
    if as_json:
        typer.echo(json.dumps(doc, indent=2, allow_nan=False))
        return 0
    n = doc["dimension"]
    head = f"{spec}: {n}×{n} {doc['form']}, "
    if doc["positive_definite"]:
        head += "positive definite"
    else:
        head += f"positive semidefinite of rank {doc['rank']}"
    typer.echo(f"{head} (τ = {doc['tolerance']:.2e})")
    if doc["centre"] is not None:
        centre = ", ".join(f"{v:.6g}" for v in doc["centre"])
        sub = "₆" if n == 6 else ""
        typer.echo(f"  centre ({centre}); ℓ{sub} = {_g(doc['characteristic_length'])}; κ{sub} = {_g(doc['kappa'], 4)}")
    if doc["direction"] is not None:
        typer.echo(f"  {doc['direction']}")
    for kind in ("parallel", "serial"):
        side = doc[kind]
        if side is None:
            continue
        what = "stiffness" if kind == "parallel" else "compliance"
        typer.echo(f"  {what}: ρ = {side['rho']:.3e} (τ_ρ = {side['rho_tolerance']:.1e}); "
                   f"by {side['elements']}: {'yes' if side['realizable'] else 'no'}; "
                   f"{side['screw_elements']} needed j* = {'n/a' if side['screws_needed'] is None else side['screws_needed']}; "
                   f"ε_min = {side['epsilon_min']:.3e}")
    typer.echo("  realized by: " + "; ".join(doc["realized_by"]))
    if written is not None:
        items = written.get("springs", written.get("joints"))
        screws = sum(i["type"] in ("screw", "helical") for i in items)
        typer.echo(f"  wrote {write_mechanism} ({written['mechanism']}, {len(items)} elements, {screws} of them screw "
                   "elements)")
    return 0
