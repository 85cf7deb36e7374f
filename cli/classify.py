"""``csynth classify``: print what a spec's behaviour is and which element types realize it."""
from __future__ import annotations

import json

import typer

from compliance_synth.errors import CsynthError
from compliance_synth.service.classify import classify_spec


def _g(x, digits=6):
    return "n/a" if x is None else f"{x:.{digits}g}"


def classify_command(spec, as_json: bool) -> int:
    """Classify one spec; exit 0, or 2 (one line on stderr naming the file and field) for a bad one."""
    try:
        doc = classify_spec(spec)
    except CsynthError as exc:
        text = str(exc)
        typer.echo(text if text.startswith(str(spec)) else f"{spec}: {text}", err=True)
        return exc.exit_code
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
    return 0
