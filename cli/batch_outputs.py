"""``csynth batch``'s outputs about the run: the progress bar, the summary on stderr (counts, then
every failure's message) and the JSON and JUnit reports."""
from __future__ import annotations

import os
import sys
from contextlib import contextmanager

import typer

__all__ = ["STATUSES", "progress", "summary", "report", "junit", "quiet_when_unread", "printable", "name_bytes"]


class _QuietWhenUnread:
    """A standard stream that falls silent once writing to it fails (its reader gone: ``| head -0``,
    a terminal closed): the batch's product is its files and reports, not its messages, so it goes
    on.  The stream's descriptor is pointed at ``/dev/null``, so that what is still buffered (and the
    interpreter's last flush) goes nowhere instead of failing again."""

    def __init__(self, stream):
        self._stream = stream
        self._silent = False

    def write(self, text):
        if not self._silent:
            try:
                return self._stream.write(text)
            except (OSError, ValueError):
                self._silence()
        return len(text)

    def flush(self):
        if not self._silent:
            try:
                self._stream.flush()
            except (OSError, ValueError):
                self._silence()

    def _silence(self):
        import os

        self._silent = True
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            try:
                os.dup2(devnull, self._stream.fileno())
            finally:
                os.close(devnull)
            self._stream.flush()
        except (OSError, ValueError, AttributeError):
            pass  # no descriptor (a test's capture): silent is enough

    def __getattr__(self, name):
        return getattr(self._stream, name)


@contextmanager
def quiet_when_unread():
    """Standard output and error that fall silent, instead of failing, once their reader has gone.

    Yields
    ------
    None
        ``sys.stdout`` and ``sys.stderr`` are restored afterwards.
    """
    streams = sys.stdout, sys.stderr
    sys.stdout, sys.stderr = _QuietWhenUnread(streams[0]), _QuietWhenUnread(streams[1])
    try:
        yield
    finally:
        sys.stdout, sys.stderr = streams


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


_LINES = "\n\t"  # the control characters a message keeps in the reports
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


def printable(text, keep=""):
    """``text`` as valid UTF-8 without control characters, for the reports (JSON and XML parsers
    accept every string).

    A name is the file system's bytes, decoded by ``os.fsdecode`` (a byte that is not UTF-8 is a
    lone surrogate); here such bytes are written ``\\xNN`` (``backslashreplace``), and so are
    control characters (C0 but those in ``keep``, DEL, C1).  ``path_bytes_b64`` keeps the exact
    bytes (:func:`name_bytes`).

    Parameters
    ----------
    text : str
    keep : str
        Control characters kept (a message's newlines and tabs).

    Returns
    -------
    str

    Examples
    --------
    >>> printable("in/bad" + os.fsdecode(b"\\xff") + ".yaml"), printable("ctl\\x01.yaml"), printable("a\\nb", "\\n")
    ('in/bad\\\\xff.yaml', 'ctl\\\\x01.yaml', 'a\\nb')
    """
    text = name_bytes(text).decode("utf-8", "backslashreplace")
    return "".join(c if c in keep or not _control(c) else f"\\x{ord(c):02x}" for c in text)


def _control(c):
    """Whether ``c`` is a control character (C0, DEL or C1)."""
    return ord(c) < 0x20 or 0x7f <= ord(c) <= 0x9f


def name_bytes(text) -> bytes:
    """The bytes a name stands for (``os.fsencode``; a string it cannot encode as UTF-8 with
    ``backslashreplace``)."""
    try:
        return os.fsencode(text)
    except UnicodeEncodeError:
        return str(text).encode("utf-8", "backslashreplace")


def _b64(text) -> str:
    """A name's exact bytes (:func:`name_bytes`) in base64: the reports' ``path_bytes_b64``."""
    import base64

    return base64.b64encode(name_bytes(text)).decode("ascii")


def interrupted_line(finished, extra):
    """``interrupted: N of M specs written`` (``interrupted by SIGTERM: …`` for a terminating signal).

    Parameters
    ----------
    finished : int
    extra : dict
        ``specs_planned`` and, for a signal other than SIGINT, ``signal`` (its name).

    Returns
    -------
    str

    Examples
    --------
    >>> interrupted_line(2, {"specs_planned": 6}), interrupted_line(0, {"specs_planned": 1, "signal": "SIGTERM"})
    ('interrupted: 2 of 6 specs written', 'interrupted by SIGTERM: 0 of 1 specs written')
    """
    by = f" by {extra['signal']}" if extra.get("signal") else ""
    return f"interrupted{by}: {finished} of {extra['specs_planned']} specs written"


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
        "results": [{"path": printable(o.spec), "path_bytes_b64": _b64(o.spec), "kind": o.kind,
                     "space": o.space if o.status == "realized" else None, "status": o.status,
                     "exit_code": o.exit_code, "message": printable(o.message, _LINES),
                     "warnings": [printable(w, _LINES) for w in o.warnings or []],
                     "error": o.epsilon, "tolerance": o.tolerance,
                     "min_value": o.min_value, "outputs": [printable(str(p)) for p in files], "seconds": seconds}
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
        if extra.get("signal"):
            ET.SubElement(props, "property", name="signal", value=extra["signal"])
        ET.SubElement(suite, "system-err").text = interrupted_line(len(results), extra)
    for o, seconds, _ in results:
        name, message, warnings = printable(o.spec), printable(o.message, _LINES), [printable(w, _LINES) for w in
                                                                                    o.warnings or []]
        case = ET.SubElement(suite, "testcase", classname=f"csynth.{o.kind or 'spec'}", name=name,
                             file=name, time=f"{seconds or 0.0:.3f}")
        if o.status == "skipped":
            ET.SubElement(case, "skipped", message=message)
        elif o.status in _ERRORS:
            ET.SubElement(case, "error", message=message, type=o.status).text = message
        elif o.exit_code:
            ET.SubElement(case, "failure", message=message, type=o.status).text = message
        else:
            ET.SubElement(case, "system-out").text = (f"realized: error {o.epsilon:.3e} <= tolerance "
                                                      f"{o.tolerance:.3e}, min value {o.min_value:.6g}"
                                                      + "".join(f"\nwarning: {w}" for w in warnings))
        listed = warnings if o.status == "realized" else []
        if listed or name != o.spec:  # a name written with \xNN: its exact bytes too
            props = ET.SubElement(case, "properties")
            if name != o.spec:
                ET.SubElement(props, "property", name="path_bytes_b64", value=_b64(o.spec))
            for w in listed:
                ET.SubElement(props, "property", name="warning", value=w)
    suites = ET.Element("testsuites")
    suites.append(suite)
    ET.indent(suites)
    return ET.tostring(suites, encoding="unicode", xml_declaration=True) + "\n"