"""``csynth verify``: read a mechanism file, run the engine's check, print the report."""
from __future__ import annotations

import json

import typer


def verify_file(path, tol, as_json, round_digits=3) -> int:
    import numpy as np

    from compliance_synth.errors import CsynthError

    try:
        # Floating-point exceptions in intermediate quantities are judged by explicit checks;
        # numpy's RuntimeWarnings would only be noise on stderr.
        with np.errstate(all="ignore"):
            mech, report = _verify_report(path, tol, round_digits)
    except CsynthError as exc:
        for line in str(exc).splitlines():
            typer.echo(line if line.startswith(str(path)) else f"{path}: {line}", err=True)
        return exc.exit_code
    except (ValueError, FloatingPointError, ZeroDivisionError, ArithmeticError) as exc:
        # e.g. a target that is not positive definite
        typer.echo(f"{path}: target: cannot be judged ({exc})", err=True)
        return 2
    report["file"] = str(path)
    report["units"] = mech.units.model_dump() if mech.units else None
    if as_json:
        typer.echo(json.dumps(report, indent=2, allow_nan=False, default=_nan_safe))
    else:
        _print(report, mech)
    return 0 if report["realized"] else 1


def _verify_report(path, tol, round_digits):
    """The loaded mechanism and the engine's report with its quality block."""
    import numpy as np

    from compliance_synth.errors import CsynthError
    from compliance_synth.verify import verify
    from schemas.mechanism import load_mechanism, written_geometry

    mech = load_mechanism(path)
    if tol is not None and not (tol >= 0):
        raise CsynthError("--tol must be a non-negative number")
    report = verify(mech.mechanism, mech.target.matrix, mech.target.form,
                    written_geometry(mech), mech.values, tol=tol)
    values = np.array([c["value"] for c in report["components"]])
    if np.all(values > 0):
        from compliance_synth.quality import quality_report

        att = ([s.attachments for s in mech.springs] if mech.mechanism == "parallel"
               and all(s.attachments for s in mech.springs) else None)
        report["quality"] = quality_report(mech.mechanism, mech.target.matrix, mech.target.form,
                                           written_geometry(mech), values, att, round_digits)
    else:
        report["quality"] = None
    return mech, report


def _nan_safe(x):
    return None


def _print(report, mech):
    from rich.console import Console
    from rich.table import Table

    console = Console(highlight=False, soft_wrap=True)
    units = report["units"]
    if mech.mechanism == "serial":
        vunit = f" [rad/({units['force']}·{units['length']})]" if units else ""
    else:
        vunit = f" [{units['force']}/{units['length']}]" if units else ""
    verdict = "REALIZED" if report["realized"] else "NOT REALIZED"
    console.print(f"{report['file']}: {verdict} — {mech.mechanism} mechanism, "
                  f"ε = {report['epsilon']:.3e} {'≤' if report['epsilon'] <= report['tolerance'] else '>'} "
                  f"τ = {report['tolerance']:.3e}  (values: {report['value_source']})")
    table = Table(show_edge=False, pad_edge=False)
    word = "compliance" if mech.mechanism == "serial" else "stiffness"
    for col in ("name", f"{word}{vunit}", "from geometry", "Eq. 25/26 pairing", "leverage", "status"):
        table.add_column(col, justify="left" if col in ("name", "status") else "right")
    for c in report["components"]:
        table.add_row(c["name"], f"{c['value']:.10g}", f"{c['computed']:.10g}", f"{c['pairing']:.10g}",
                      f"{c['leverage']:.4f}", c["status"])
    console.print(table)
    eq = report["equality"]
    console.print(f"equality (Eq. {'20' if mech.mechanism == 'serial' else '23'}): {eq['lhs']:.10g} vs "
                  f"{eq['rhs']:.10g} (relative difference {eq['relative_difference']:.2e}) — "
                  f"{'holds' if eq['holds'] else 'FAILS'}")
    ineq = ", ".join(f"{i['element']} {i['value']:.4g}{'' if i['holds'] else ' FAILS'}" for i in report["inequalities"])
    console.print(f"inequalities (Eq. {'21' if mech.mechanism == 'serial' else '24'}): {ineq}")
    console.print(f"degeneracy {report['degeneracy']:.4g} (smallest at {'/'.join(report['degenerate_triple'])})"
                  f"{' — DEGENERATE' if report['degenerate'] else ''}; "
                  f"centre ({report['centre'][0]:.6g}, {report['centre'][1]:.6g}) "
                  f"{'is' if report['centre_region']['holds'] else 'is NOT'} {report['centre_region']['requirement']}")
    q = report.get("quality")
    if q:
        radius = f"{q['enclosing_radius']:.6g}" if q["enclosing_radius"] is not None else "n/a"
        console.print(f"quality: enclosing radius {radius}, value ratio {q['value_ratio']:.4g}, margin "
                      f"(smallest leverage) {q['margin']:.4g}; sensitivity per ℓ: "
                      + ", ".join(f"{k} {v:.3g}" for k, v in q["sensitivity"].items())
                      + f"; values rounded to {q['rounding']['digits']} digits give ε = {q['rounding']['error']:.3e}")
    for line in report["diagnosis"]:
        console.print(f"- {line}")
