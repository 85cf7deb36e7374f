"""``csynth verify``: read a mechanism file, run the engine's check, print the report."""
from __future__ import annotations

import functools
import json
import math
from dataclasses import replace

import typer

from compliance_synth.behaviour.deviation import bound_text, worst_text
from compliance_synth.errors import CsynthError
from compliance_synth.schemas.atomic import OutputError, write_atomically
from compliance_synth.schemas.mechanism import load_any_mechanism, load_mechanism
from compliance_synth.service.refit import refit_mechanism, refit_spatial
from compliance_synth.service.verify import verification_report_of
from compliance_synth.service.verify6 import verify_spatial
from compliance_synth.spatial.mechanism6 import SpatialMechanism
from compliance_synth.tolerances import REACH_LIMIT
from compliance_synth.verification.diagnosis import displacement_text
from compliance_synth.verification.report import RefitRecord, json_safe, report_json

from .output_names import stem_of


def verify_files(paths, tol, as_json, round_digits=3, quiet=False, within=None) -> int:
    """Verify each file in turn (one result each); the exit status is the highest of the files'
    (2 over 1 over 0).  ``--json`` prints one object for one file, a list for several, one entry
    each; a file that cannot be read or is invalid gets its one line on stderr and the entry
    ``{file, error, exit_code}``.  ``within``
    ``(P, A)`` (``--within``): a file's status is 0 when its deviation is within P % (and A°),
    1 otherwise.

    Parameters
    ----------
    paths : sequence of str or Path
        Mechanism files (``-``: stdin).
    tol : float or None
        ``--tol``: the tolerance on ε instead of τ.
    as_json : bool
    round_digits : int
    quiet : bool
    within : (float, float or None) or None

    Returns
    -------
    int
        The exit status, the highest of the files' (2 over 1 over 0).
    """

    reports, worst = [], 0
    for path in paths:
        code, mech, report = _verify_one(path, tol, round_digits, within)
        worst = max(worst, code)
        if mech is None:  # unreadable or invalid: its line is on stderr, its entry says so
            reports.append(report)
            continue
        if isinstance(mech, SpatialMechanism):  # a spatial file's report is its own (docs/verify-json.md)
            reports.append(json_safe(report))
            if not as_json and not quiet:
                _print_spatial(report)
            continue
        reports.append(report_json(report))
        if not as_json and not quiet:
            _print(report, mech)
            if within is not None:
                _print_within(report)
    if as_json:  # one object for one file, a list for several: one entry each, in order
        payload = reports if len(paths) > 1 else reports[0]
        typer.echo(json.dumps(payload, indent=2, allow_nan=False))
    return worst


def _verify_one(path, tol, round_digits, within=None, spatial=True):
    """``(exit code, mechanism, report)``: the report a
    :class:`~compliance_synth.verification.report.VerificationReport`; an error is printed here
    (one line) and gives the mechanism None and the entry ``{file, error, exit_code}``."""

    try:
        mech, report = _verify_report(path, tol, round_digits, within, spatial)
    except CsynthError as exc:
        lines = [line if line.startswith(str(path)) else f"{path}: {line}" for line in str(exc).splitlines()]
        for line in lines:
            typer.echo(line, err=True)
        return exc.exit_code, None, _unreadable(path, lines, exc.exit_code)
    except (ValueError, FloatingPointError, ZeroDivisionError, ArithmeticError) as exc:
        # Not expected: degenerate geometry is judged (exit 1) and the target is validated on
        # loading; kept so that no numerical surprise ever becomes a traceback.
        line = f"{path}: the mechanism cannot be judged numerically ({type(exc).__name__}: {exc})"
        typer.echo(line, err=True)
        return 2, None, _unreadable(path, [line], 2)
    if isinstance(mech, SpatialMechanism):
        return (0 if report["realized"] else 1), mech, report
    report = replace(report, file=str(path), units=dict(mech.units) if mech.units else None)
    if within is not None:
        return (0 if report.within.holds else 1), mech, report
    return (0 if report.realized else 1), mech, report


def _unreadable(path, lines, code):
    """The ``--json`` entry of a file that could not be read or judged: ``{file, error, exit_code}``."""
    prefix = f"{path}: "
    return {"file": str(path), "error": " ".join(ln.removeprefix(prefix) for ln in lines), "exit_code": code}


def _verify_report(path, tol, round_digits, within=None, spatial=True):
    """The loaded mechanism and its typed report with the file layer's blocks (a spatial file's:
    its report dict, unless ``spatial`` is false, when it is refused as :func:`load_mechanism` does)."""

    mech = load_any_mechanism(path) if spatial else load_mechanism(path)
    if isinstance(mech, SpatialMechanism):
        if within is not None:
            raise CsynthError(f"{path}: --within: not for spatial mechanism files yet (the deviation is planar)",
                              "within")
        return mech, verify_spatial(mech, tol)
    return mech, verification_report_of(mech, tol=tol, round_digits=round_digits, within=within)


def _print_spatial(report, err=False):
    """The human report of a spatial file: the verdict with ε and τ, the degeneracy and reach, then
    one line per element; when not realized, the values refit for its geometry and their ε."""
    echo = functools.partial(typer.echo, err=err)
    verdict = "REALIZED" if report["realized"] else "NOT REALIZED"
    n = len(report["elements"])
    what = "joints" if report["mechanism"] == "serial" else "springs"
    eps, tau = report["epsilon"], report["tolerance"]
    rel = "≤" if eps is not None and eps <= tau else ">"
    name = "τ" if report["tolerance_source"] == "tau" else "--tol"
    echo(f"{report['file']}: {verdict} (spatial {report['mechanism']}, {n} {what}, target {report['form']} "
         f"of rank {report['rank']}): ε = {_num(eps, '.3e')} {rel} {name} = {tau:.3e}")
    for reason in report["reasons"]:
        if not reason.startswith("ε ="):
            echo(f"  {reason}")
    reach = report["largest_reach"]
    echo(f"  degeneracy {_num(report['degeneracy'], '.3e')}; largest reach "
         f"{_num(reach, '.4g')}{' ℓ₆' if reach is not None else ''} (limit {report['reach_limit']:.0e})")
    for e in report["elements"]:
        pitch = "" if e["pitch"] is None else f", pitch {e['pitch']:.6g}"
        reach = "" if e["reach"] is None else f", reach {e['reach']:.4g} ℓ₆"
        off = "" if e["attachment_offset"] is None else f", attachments {e['attachment_offset']:.2e} off the axis"
        echo(f"  {e['name']}: {e['type']} {_num(e['value'], '.10g')}{pitch}{reach}{off}")
    if not report["realized"]:  # what values alone would do for this geometry (--refit values)
        refit = report["refit_epsilon"]
        if refit is None:
            echo("  refit values: none can be computed for this geometry")
        else:
            values = ", ".join(f"{e['name']} {e['refit_value']:.10g}" for e in report["elements"])
            rel = "≤" if refit <= tau else ">"
            echo(f"  refit values (non-negative least squares for the geometry as written): ε = {refit:.3e} {rel} "
                 f"{name} = {tau:.3e}: {values}")


def _print_within(report):
    """The ``--within`` verdict: ``within 1 % (worst: centre shift 0.08 % of ℓ …)`` or ``NOT within``."""

    w = report.within
    bound = bound_text(w.percent, w.angle)
    verdict = "within" if w.holds else "NOT within"
    if report.deviation is None:
        typer.echo(f"{report.file}: NOT within {bound}: the achieved matrix is not representable")
        return
    unit = (report.units or {}).get("length")
    why = ""
    if not w.holds and w.worst["value"] <= w.worst["bound"]:
        why = " (a value is negative or attachments are off their axes)"
    typer.echo(f"{report.file}: {verdict} {bound}{why} — worst: "
               f"{worst_text(w.as_dict(), report.deviation.as_dict(), report.characteristic_length, unit)}")
    note = report.deviation.note
    if note:
        typer.echo(f"{report.file}: {note}")


def _num(x, fmt):
    """``x`` formatted, or ``n/a`` for a quantity that is not defined (null in the JSON)."""
    return "n/a" if x is None else format(x, fmt)


def _principal_line(form, which, units):
    """``target in principal form: centre (x, y); translational a along θ°, b across; rotational r``."""
    a, b = form["translational"]
    x, y = form["centre"]
    if units:
        f, l = units["force"], units["length"]
        tu, ru = (f"{l}/{f}", f"rad/({f}·{l})") if which == "compliance" else (f"{f}/{l}", f"{f}·{l}/rad")
        tu, ru = f" {tu}", f" {ru}"
    else:
        tu = ru = ""
    return (f"target in principal form ({which}): centre ({x:.10g}, {y:.10g}); translational {a:.10g}{tu} along "
            f"{form['angle']:.10g}°, {b:.10g}{tu} across; rotational {form['rotational']:.10g}{ru}")


def _print(report, mech, err=False):
    from rich.console import Console
    from rich.table import Table
    from rich.text import Text

    # Everything printed is plain text: file names, units and the diagnosis come from the user or
    # are derived from the file, so no rich markup ("[rad/(N·m)]" is not a style tag), no emoji
    # codes and no highlighting.
    console = Console(highlight=False, soft_wrap=True, markup=False, emoji=False, stderr=err)
    units = report.units
    kind = mech.kind
    vunit = f"[{kind.value_unit(units['force'], units['length'])}]" if units else ""
    verdict = "REALIZED" if report.realized else "NOT REALIZED"
    eps, tau = report.epsilon, report.tolerance
    why = ""
    if not report.realized and eps is not None and eps <= tau:  # realized but for these
        reasons = [f"{c.name} < 0" for c in report.components if c.status == "negative"]
        reasons += [f"{a.spring}'s attachments fail" for a in report.attachments if not a.holds]
        far = [f"{d.components[0]} {_num(d.distance, '.3g')} ℓ" for d in report.degeneracies
               if d.kind == "far"]
        if far:
            reasons.append(", ".join(far) + f" from the centre, beyond the reach limit Λ = {REACH_LIMIT:.0e} ℓ")
        why = " but " + ", ".join(reasons)
    console.print(f"{report.file}: {verdict} — {mech.mechanism} mechanism, "
                  f"ε = {_num(eps, '.3e')} {'≤' if eps is not None and eps <= tau else '>'} "
                  f"τ = {tau:.3e}{why}  (values: {report.value_source})")
    for stale in report.stale or []:  # derived fields the file records, not what its matrix gives
        console.print(f"{report.file}: warning: {stale.text}")
    if isinstance(report.types, list):  # a prismatic joint or a torsional spring: each component's type
        vunit = ""  # the values' units differ by type (Eqs. 1, 4): each is named with its type
        force, length = (units["force"], units["length"]) if units else (None, None)
        unit_of = {"prismatic": f"{length}/{force}", "torsional": f"{force}·{length}/rad"}
        console.print("types: " + ", ".join(
            f"{c.name} {t}" + (f" [{unit_of.get(t) or kind.value_unit(force, length)}]" if units else "")
            for c, t in zip(report.components, report.types)))
    if report.target_form is not None:  # a target of rank 3 (below it, the kernel's words instead)
        console.print(_principal_line(report.target_form, mech.target.form, units))
    table = Table(show_edge=False, pad_edge=False)
    word = kind.value_name
    for col in ("name", f"{word}\n{vunit}" if vunit else word, "from geometry", "Eq. 25/26 pairing",
                "leverage", "status"):
        table.add_column(Text(col), justify="left" if col in ("name", "status") else "right")
    for c in report.components:
        computed = "n/a" if c.computed != c.computed else f"{c.computed:.10g}"  # NaN: not defined (rank < 3)
        table.add_row(*(Text(x) for x in (c.name, f"{c.value:.10g}", computed,
                                          _num(c.pairing, ".10g"), f"{c.leverage:.4f}", c.status)))
    console.print(table)
    if isinstance(report.rank, int):  # a target of rank 1 or 2: judged in its range, no centre
        _print_ranked(console, report)
    else:
        _print_checks(console, report, mech)
    for line in report.diagnosis:
        console.print(f"- {line}")
    if report.suspects:
        console.print("suspects (ε left when each alone is undone, the other numbers as written): " + ", ".join(
            f"{s.name} {s.kind} {s.epsilon_after:.2e}" for s in report.suspects[:4]))


def _print_ranked(console, report):
    """The lines of a rank-deficient target's report: its direction and whether the kernel is
    kept, the degeneracy over r-subsets, the attachments, and what does not apply."""
    k = report.kernel
    worst = max(k.out_of_range.values(), default=0.0)
    console.print(f"rank {report.rank}: {k.text}; kernel {'kept' if k.kept else 'NOT kept'} (largest part "
                  f"out of range {worst:.3g}, tolerance {k.tolerance:g})")
    console.print(f"degeneracy {report.degeneracy:.4g} over {report.rank}-subsets (smallest at "
                  f"{'/'.join(report.degenerate_triple)}){' — DEGENERATE' if report.degenerate else ''}")
    if report.attachments:
        bad = [a.spring for a in report.attachments if not a.holds]
        console.print("attachments: " + (f"FAIL for {', '.join(bad)} (see below)" if bad else
                                         f"{', '.join(a.spring for a in report.attachments)} on their axes"))
    console.print("equality, inequalities, centre region, suspects, quality: n/a — "
                  + report.not_applicable["centre_region"])


def _print_checks(console, report, mech):
    """The lines of a positive definite target's report after the components: the equality, the
    inequalities, the degeneracy and centre region, attachments, conflicts and quality."""
    kind = mech.kind
    eq = report.equality
    eqn = kind.equality_eq
    verdict_eq = "holds" if eq.holds else "FAILS"
    if eq.lhs is not None:
        console.print(f"equality (Eq. {eqn}, {eq.element}: {' vs '.join('|'.join(p) for p in eq.pairings)}): "
                      f"{eq.lhs:.10g} vs {eq.rhs:.10g} (relative difference "
                      f"{eq.relative_difference:.2e}, ε ≤ τ allows {eq.tolerance:.2e}; smallest ε of "
                      f"any values {eq.error:.3e}) — {verdict_eq}")
    else:
        none = ("Eq. 25/26 pairings are the paper's, of revolute joints / line springs"
                if isinstance(report.types, list)
                else "no two Eq. 25/26 pairings are defined" if len(report.components) == 5
                else f"Eq. 25/26 pairings are the paper's, for five components (this one has {len(report.components)})")
        console.print(f"equality (Eq. {eqn}): {none}"
                      f"{'' if report.values_determined else ' (the values are not determined)'}; "
                      f"smallest ε of any values {_num(eq.error, '.3e')} — {verdict_eq}")
    ineq = ", ".join(f"{i.element} {i.value:.4g}{'' if i.holds else ' FAILS'}" for i in report.inequalities)
    not_applicable = report.not_applicable if isinstance(report.not_applicable, dict) else {}
    if "inequalities" in not_applicable:  # a prismatic joint or a torsional spring: say why not
        ineq = "n/a: " + not_applicable["inequalities"]
    console.print(f"inequalities (Eq. {mech.kind.sign_eq}): {ineq}")
    region = report.centre_region
    where = ("" if region.holds is None else "is " if region.holds else "is NOT ") + region.requirement
    console.print(f"degeneracy {report.degeneracy:.4g} (smallest at {'/'.join(report.degenerate_triple)})"
                  f"{' — DEGENERATE' if report.degenerate else ''}; "
                  f"centre ({report.centre[0]:.6g}, {report.centre[1]:.6g}) {where}")
    if report.realized:  # a failing verdict lists them in the diagnosis
        for d in report.degeneracies:
            console.print(f"degenerate: {d.text}")
    if report.attachments:
        bad = [a.spring for a in report.attachments if not a.holds]
        console.print("attachments: " + (f"FAIL for {', '.join(bad)} (see below)" if bad else
                                         f"{', '.join(a.spring for a in report.attachments)} on their axes"))
    for c in report.conflicts or []:  # physical conflicts as written (compliance_synth.design.conflicts)
        console.print(f"conflict: {c.text}")
    q = report.quality
    if q:
        sens = q.sensitivity or {}
        rounding = q.rounding or {}
        console.print(f"quality: enclosing radius {_num(q.enclosing_radius, '.6g')}, value ratio "
                      f"{_num(q.value_ratio, '.4g')}, margin (smallest leverage) {_num(q.margin, '.4g')}; "
                      "sensitivity per ℓ: " + ", ".join(f"{k} {v:.3g}" for k, v in sens.items())
                      + f"; values rounded to {rounding.get('digits', 'n/a')} digits give ε = "
                      + _num(rounding.get("error"), ".3e"))


def refit_file(path, which, output, tol, as_json, round_digits=3, quiet=False) -> int:
    """``csynth verify MECH --refit values|NAME [-o OUT]``: verify MECH (its report as without
    --refit), then write the refit file (:func:`compliance_synth.service.refit.refit_mechanism`).
    Exit 0 when written (it realizes its target), 3 when no admissible refit (nothing written), 2
    for a bad input or an output that cannot be written.  ``-o -``: the refit YAML on stdout, the
    report and the result line on stderr.

    Parameters
    ----------
    path : str or Path
    which : str
        ``values`` or a component's name.
    output : str, Path or None
        ``-o`` (None: ``<stem>.refit.mechanism.yaml`` beside MECH; ``-``: stdout).
    tol : float or None
    as_json : bool
    round_digits : int
    quiet : bool

    Returns
    -------
    int
        The exit status.
    """
    from pathlib import Path


    to_stdout = output is not None and str(output) == "-"
    if to_stdout and as_json:
        typer.echo("--json and -o - would both write to stdout: give -o a file", err=True)
        return 2
    if output is None:
        stem = "stdin" if str(path) == "-" else stem_of(Path(path).name)
        output = (Path(".") if str(path) == "-" else Path(path).parent) / f"{stem}.refit.mechanism.yaml"
    code, mech, report = _verify_one(path, tol, round_digits)
    if mech is None:  # unreadable or invalid: its line is on stderr; --json prints its entry
        if as_json:
            typer.echo(json.dumps(report, indent=2, allow_nan=False))
        return code
    if isinstance(mech, SpatialMechanism):  # its values refit (docs/verify-json.md, "Spatial files")
        return _refit_spatial_file(path, mech, report, which, output, to_stdout, as_json, quiet)
    if not as_json and not quiet:
        _print(report, mech, err=to_stdout)
    try:
        text, refit, moved = refit_mechanism(mech, which, round_digits)
    except CsynthError as exc:
        message = " ".join(str(exc).split())
        if as_json:
            report = replace(report, refit=RefitRecord(which, None, error=message))
            typer.echo(json.dumps(report_json(report), indent=2, allow_nan=False))
        typer.echo(f"{path}: {message}: nothing written", err=True)
        return exc.exit_code
    if not to_stdout and not _written(output, text):
        return 2
    written = "stdout" if to_stdout else str(output)
    if as_json:
        report = replace(report, refit=RefitRecord(which, written, moved=moved, epsilon=refit.epsilon,
                                                   tolerance=refit.tolerance,
                                                   values=[c.value for c in refit.components]))
        typer.echo(json.dumps(report_json(report), indent=2, allow_nan=False))
    else:
        import sys

        if to_stdout:
            sys.stdout.write(text)
        if not quiet or to_stdout:
            what = "values refit" if moved is None else f"{_moved_text(moved, report)}, values refit"
            typer.echo(f"{path}: refit ({what}): realized (ε = {refit.epsilon:.2e} ≤ τ = "
                       f"{refit.tolerance:.2e}); wrote {written}", err=to_stdout or quiet)
    return 0


def _written(output, text) -> bool:
    """Whether ``text`` was written to ``output`` (atomically); its one-line message on stderr if not."""
    try:
        write_atomically({output: text})
    except OutputError as exc:
        typer.echo(str(exc), err=True)
        return False
    return True


def _refit_spatial_file(path, mech, report, which, output, to_stdout, as_json, quiet):
    """:func:`refit_file` of a spatial file: its report (as without --refit), then its values refit
    (:func:`compliance_synth.service.refit.refit_spatial`) written; the JSON report gains ``refit``."""
    if not as_json and not quiet:
        _print_spatial(report, err=to_stdout)
    try:
        text, refit = refit_spatial(mech, which, "stdout" if to_stdout else output)
    except CsynthError as exc:
        message = " ".join(str(exc).split())
        if as_json:
            entry = dict(report, refit=RefitRecord(which, None, error=message).as_dict())
            typer.echo(json.dumps(json_safe(entry), indent=2, allow_nan=False))
        typer.echo(f"{path}: {message}: nothing written", err=True)
        return exc.exit_code
    if not to_stdout and not _written(output, text):
        return 2
    written = "stdout" if to_stdout else str(output)
    if as_json:
        record = RefitRecord(which, written, moved=None, epsilon=refit["epsilon"], tolerance=refit["tolerance"],
                             values=[e["value"] for e in refit["elements"]])
        typer.echo(json.dumps(json_safe(dict(report, refit=record.as_dict())), indent=2, allow_nan=False))
        return 0
    if to_stdout:
        import sys

        sys.stdout.write(text)
    if not quiet or to_stdout:
        typer.echo(f"{path}: refit (values refit): realized (ε = {refit['epsilon']:.2e} ≤ τ = "
                   f"{refit['tolerance']:.2e}); wrote {written}", err=to_stdout or quiet)
    return 0


def _moved_text(moved, report):
    """``J3 moved by (−1.00, 0.00) mm [0.05 ℓ; ℓ = 20 mm]``: the refit's move (refit minus written)."""

    units = report.units
    length = f" {units['length']}" if units else ""
    ell = report.characteristic_length
    dx, dy = -moved.displacement[0], -moved.displacement[1]
    where = f"[{math.hypot(dx, dy) / ell:.3g} ℓ; ℓ = {ell:.4g}{length}]"
    if moved.rotation is None:
        return f"{moved.name} moved by {displacement_text(dx, dy)}{length} {where}"
    return (f"{moved.name}'s axis shifted by {displacement_text(dx, dy)}{length} {where} and turned by "
            f"{-moved.rotation:.3g}°")
