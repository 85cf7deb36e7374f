"""``csynth batch``: many specs, spread over processes, with JSON and JUnit reports.

Every spec goes through :func:`cli.pipeline.synthesize_spec`, the same path as the single
commands, with the seed from the spec itself, so outputs are byte-identical for any --jobs.
"""
from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

import typer


def collect(inputs):
    """``[(spec path, output stem)]`` for files and folders; folders are searched recursively."""
    found = []
    for arg in inputs:
        arg = Path(arg)
        if arg.is_dir():
            specs = sorted(p for p in arg.rglob("*") if p.suffix in (".yaml", ".yml") and p.is_file())
            for p in specs:
                found.append((p, p.relative_to(arg).with_suffix("")))
        elif arg.is_file():
            found.append((arg, Path(arg.stem)))
        else:
            raise FileNotFoundError(f"{arg}: no such file or folder")
    return found


def _work(item):
    spec, no_svg = item
    from .pipeline import synthesize_spec

    start = time.perf_counter()
    outcome = synthesize_spec(spec, None, svg=not no_svg)
    outcome.seconds = time.perf_counter() - start
    return outcome


def run_batch(inputs, out: Path, jobs, no_svg, report, junit) -> int:
    from .pipeline import OutputError, write_atomically

    try:
        items = collect(inputs)
    except FileNotFoundError as exc:
        typer.echo(str(exc), err=True)
        return 2
    if not items:
        typer.echo("no specs found (*.yaml / *.yml)", err=True)
        return 2
    targets = {}
    for spec, stem in items:
        key = (out / stem).with_suffix(".mechanism.yaml") if False else out / f"{stem}.mechanism.yaml"
        if key in targets:
            typer.echo(f"{spec}: would write {key}, as {targets[key]} does", err=True)
            return 2
        targets[key] = spec
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".csynth-write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        typer.echo(f"{out}: output folder not writable: {exc.strerror or exc}", err=True)
        return 2

    jobs = jobs or os.cpu_count() or 1
    work = [(str(spec), no_svg) for spec, _ in items]
    outcomes = []
    show_progress = sys.stderr.isatty()
    start = time.perf_counter()
    if jobs == 1:
        iterator = map(_work, work)
        pool = None
    else:
        from concurrent.futures import ProcessPoolExecutor

        pool = ProcessPoolExecutor(max_workers=jobs)
        iterator = pool.map(_work, work, chunksize=max(1, len(work) // (jobs * 8)))
    try:
        if show_progress:
            from rich.progress import Progress

            with Progress(transient=True) as progress:
                task = progress.add_task("synthesizing", total=len(work))
                for outcome in iterator:
                    outcomes.append(outcome)
                    progress.advance(task)
        else:
            outcomes = list(iterator)
    finally:
        if pool is not None:
            pool.shutdown()
    elapsed = time.perf_counter() - start

    failures = []
    for (spec, stem), outcome in zip(items, outcomes):
        if outcome.exit_code:
            failures.append(outcome)
            continue
        files = {out / f"{stem}.mechanism.yaml": outcome.mechanism_text}
        if not no_svg:
            files[out / f"{stem}.svg"] = outcome.svg_text
        try:
            for path in files:
                path.parent.mkdir(parents=True, exist_ok=True)
            write_atomically(files)
        except OSError as exc:
            outcome.status, outcome.message, outcome.exit_code = "invalid", f"{spec}: {exc}", 2
            failures.append(outcome)
        except OutputError as exc:
            outcome.status, outcome.message, outcome.exit_code = "invalid", str(exc), 2
            failures.append(outcome)
    for outcome in failures:
        typer.echo(outcome.message.splitlines()[0] if outcome.message else outcome.spec, err=True)
    _summary(outcomes, elapsed)
    try:
        if report is not None:
            write_atomically({report: json.dumps(_report(outcomes, elapsed), indent=2) + "\n"})
        if junit is not None:
            write_atomically({junit: _junit(outcomes, elapsed)})
    except OutputError as exc:
        typer.echo(str(exc), err=True)
        return 2
    return 1 if failures else 0


def _summary(outcomes, elapsed):
    from rich.console import Console
    from rich.table import Table

    counts = {"realized": 0, "not realized": 0, "invalid": 0}
    for o in outcomes:
        counts[o.status] += 1
    console = Console(stderr=True, highlight=False)
    table = Table(title=f"csynth batch: {len(outcomes)} specs in {elapsed:.1f} s", show_edge=False)
    for col in counts:
        table.add_column(col, justify="right")
    table.add_row(*(str(v) for v in counts.values()))
    console.print(table)
    failed = [o for o in outcomes if o.exit_code]
    if failed:
        console.print("failures:")
        for o in failed:
            console.print(f"  {o.status}: {o.message.splitlines()[0] if o.message else o.spec}")


def _report(outcomes, elapsed):
    return {
        "specs": len(outcomes),
        "realized": sum(o.status == "realized" for o in outcomes),
        "not_realized": sum(o.status == "not realized" for o in outcomes),
        "invalid": sum(o.status == "invalid" for o in outcomes),
        "seconds": elapsed,
        "results": [{"path": o.spec, "kind": o.kind, "status": o.status, "message": o.message,
                     "error": o.epsilon, "tolerance": o.tolerance, "min_value": o.min_value,
                     "seconds": getattr(o, "seconds", None)} for o in outcomes],
    }


def _junit(outcomes, elapsed):
    from xml.etree import ElementTree as ET

    failures = sum(1 for o in outcomes if o.exit_code)
    suite = ET.Element("testsuite", name="csynth batch", tests=str(len(outcomes)),
                       failures=str(failures), errors="0", time=f"{elapsed:.3f}")
    for o in outcomes:
        case = ET.SubElement(suite, "testcase", classname=f"csynth.{o.kind or 'spec'}", name=o.spec,
                             time=f"{getattr(o, 'seconds', 0.0):.3f}")
        if o.exit_code:
            fail = ET.SubElement(case, "failure", message=o.message.splitlines()[0] if o.message else "",
                                 type=o.status)
            fail.text = o.message
        else:
            case.set("classname", f"csynth.{o.kind}")
            ET.SubElement(case, "system-out").text = (f"realized: error {o.epsilon:.3e} <= tolerance "
                                                      f"{o.tolerance:.3e}, min value {o.min_value:.6g}")
    suites = ET.Element("testsuites")
    suites.append(suite)
    ET.indent(suites)
    return ET.tostring(suites, encoding="unicode", xml_declaration=True) + "\n"
