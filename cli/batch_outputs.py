"""``csynth batch``'s outputs about the run: the progress bar, the summary on stderr (counts, then
every failure's message) and the JSON and JUnit reports."""
from __future__ import annotations

import sys
from contextlib import contextmanager

import typer

__all__ = ["STATUSES", "progress", "summary", "report", "junit"]


@contextmanager
def progress(total, quiet=False):
    """A rich progress bar on stderr when it is a terminal (and not ``-q``); otherwise nothing until the summary.

    Parameters
    ----------
    total : int
        The specs planned.
    quiet : bool

    Yields
    ------
    callable
        ``advance()``, called once per spec finished.
    """
    if quiet or not sys.stderr.isatty():
        yield lambda: None
        return
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    with Progress(TextColumn("synthesizing"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                  console=Console(stderr=True), transient=True) as progress:
        task = progress.add_task("synthesizing", total=total)
        yield lambda: progress.advance(task)


STATUSES = ("realized", "not realized", "invalid", "skipped", "io error", "timeout", "internal error")
# JUnit: the user's specs that fail are <failure>; csynth's own faults, outputs that could not be
# written and specs stopped by --timeout are <error>.
_ERRORS = ("io error", "timeout", "internal error")


def summary(results, elapsed, jobs, quiet=False):
    """The counts as a table, then every failure's message exactly as the single command prints it.

    Parameters
    ----------
    results : list of (Outcome, float or None, list of Path)
        Per finished spec: its outcome, seconds and the files written.
    elapsed : float
        Seconds.
    jobs : int
    quiet : bool
        The failures only (no header, no table).

    Returns
    -------
    None
        Printed on stderr.
    """
    outcomes = [o for o, _, _ in results]
    if not quiet:
        _counts(outcomes, elapsed, jobs)
    failed = [o for o in outcomes if o.exit_code]
    if failed:
        typer.echo(f"{len(failed)} failed:", err=True)
        for o in failed:  # plain echo: rich would wrap long lines and read [..] as markup
            for line in o.message.splitlines() or [o.spec]:
                typer.echo(line, err=True)


def _counts(outcomes, elapsed, jobs):
    """The header line, the table of counts by status and the skipped specs' lines."""
    from rich import box
    from rich.console import Console
    from rich.table import Table

    tty = sys.stderr.isatty()
    console = Console(stderr=True, highlight=False, soft_wrap=True)
    n = len(outcomes)
    console.print(f"csynth batch: {n} spec{'s' if n != 1 else ''} in {elapsed:.1f} s "
                  f"({jobs} job{'s' if jobs > 1 else ''})", markup=False)
    table = Table(box=box.ROUNDED if tty else box.ASCII)
    statuses = list(STATUSES[:3]) + [s for s in STATUSES[3:] if any(o.status == s for o in outcomes)]
    for status in statuses:
        table.add_column(status, justify="right")
    table.add_row(*(str(sum(o.status == s for o in outcomes)) for s in statuses))
    console.print(table)
    skipped = [o for o in outcomes if o.status == "skipped"]
    for o in skipped:
        typer.echo(o.message, err=True)


def report(results, elapsed, extra=None):
    """The JSON report.

    Parameters
    ----------
    results : list of (Outcome, float or None, list of Path)
        Per finished spec: its outcome, seconds and the files written.
    elapsed : float
    extra : dict or None
        ``interrupted`` and ``specs_planned`` when SIGINT stopped the batch: then ``specs`` and
        ``results`` are the specs finished so far.

    Returns
    -------
    dict
        Counts by status, ``seconds`` and one entry per spec (README, "Batch jobs in CI").
    """
    outcomes = [o for o, _, _ in results]
    counts = {s.replace(" ", "_"): sum(o.status == s for o in outcomes) for s in STATUSES}
    return {
        "specs": len(outcomes),
        **counts,
        "interrupted": False,
        **(extra or {}),
        "seconds": elapsed,
        "results": [{"path": o.spec, "kind": o.kind, "status": o.status, "exit_code": o.exit_code,
                     "message": o.message, "warnings": list(o.warnings or []),
                     "error": o.epsilon, "tolerance": o.tolerance,
                     "min_value": o.min_value, "outputs": [str(p) for p in files], "seconds": seconds}
                    for o, seconds, files in results],
    }


def junit(results, elapsed, extra=None):
    """The JUnit XML: a user's spec that fails is a ``<failure>``, csynth's own faults, unwritable outputs and timeouts are ``<error>``.

    Parameters
    ----------
    results, elapsed, extra
        As for :func:`report`.

    Returns
    -------
    str
        The document, with its XML declaration and a final newline.
    """
    from xml.etree import ElementTree as ET

    errors = sum(1 for o, _, _ in results if o.status in _ERRORS)  # not the spec's fault
    failures = sum(1 for o, _, _ in results if o.exit_code) - errors
    skipped = sum(1 for o, _, _ in results if o.status == "skipped")
    suite = ET.Element("testsuite", name="csynth batch", tests=str(len(results)), failures=str(failures),
                       errors=str(errors), skipped=str(skipped), time=f"{elapsed:.3f}")
    if extra:
        props = ET.SubElement(suite, "properties")
        ET.SubElement(props, "property", name="interrupted", value="true")
        ET.SubElement(props, "property", name="specs_planned", value=str(extra["specs_planned"]))
        ET.SubElement(suite, "system-err").text = (f"interrupted: {len(results)} of {extra['specs_planned']} "
                                                   "specs written")
    for o, seconds, _ in results:
        case = ET.SubElement(suite, "testcase", classname=f"csynth.{o.kind or 'spec'}", name=o.spec,
                             file=o.spec, time=f"{seconds or 0.0:.3f}")
        if o.status == "skipped":
            ET.SubElement(case, "skipped", message=o.message)
        elif o.status in _ERRORS:
            ET.SubElement(case, "error", message=o.message, type=o.status).text = o.message
        elif o.exit_code:
            ET.SubElement(case, "failure", message=o.message, type=o.status).text = o.message
        else:
            ET.SubElement(case, "system-out").text = (f"realized: error {o.epsilon:.3e} <= tolerance "
                                                      f"{o.tolerance:.3e}, min value {o.min_value:.6g}"
                                                      + "".join(f"\nwarning: {w}" for w in o.warnings or []))
            if o.warnings:
                props = ET.SubElement(case, "properties")
                for w in o.warnings:
                    ET.SubElement(props, "property", name="warning", value=w)
    suites = ET.Element("testsuites")
    suites.append(suite)
    ET.indent(suites)
    return ET.tostring(suites, encoding="unicode", xml_declaration=True) + "\n"