"""``csynth batch``: many specs over worker processes, with JSON and JUnit reports.

Every spec goes through :func:`compliance_synth.cli.pipeline.synthesize_spec`, the path of ``csynth serial|parallel``,
with the seed from the spec itself: a spec's outputs and its failure message are the single
command's, and the bytes do not depend on ``--jobs``. Workers only compute; this process writes each
spec's files (atomically) as soon as it finishes, so an interrupted batch leaves complete files only.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import typer

from compliance_synth.schemas.atomic import OutputError, write_atomically

from .batch_outputs import (interrupted_line, junit as _junit, progress as _progress, quiet_when_unread,
                            report as _report, summary as _summary)
from .batch_plan import UsageError, not_regular, outputs_of, plan
from .batch_pool import run_in_processes
# underscored where run_batch's parameters and locals take the plain names (report, junit, ...)
from .batch_work import cpus as _cpus, work as _work, write as _write
from .pipeline import Outcome
from .signals import Terminated, deferred, raise_or_defer


def run_batch(inputs, out: Path, jobs, no_svg, report, junit, exclude=(), timeout=None, quiet=False) -> int:
    """``csynth batch``: plan, run every spec, write each one's files as it ends, then the summary
    and the reports.

    Parameters
    ----------
    inputs : sequence of str or Path
        Spec files and folders.
    out : Path
        The output folder.
    jobs : int or None
        Worker processes (None: the CPUs available).
    no_svg : bool
    report, junit : Path or None
        The JSON and JUnit reports to write.
    exclude : sequence of str
        Globs of files to skip in the folders.
    timeout : float or None
        Seconds after which a spec still running is stopped.
    quiet : bool
        The failures only.

    Returns
    -------
    int
        The exit status: 0, 1 when a spec failed, 2 for a usage error or a report that could not be
        written, 130 when SIGINT stopped the batch before every spec was written.  Standard output
        or error closed by its reader changes none of it (the messages fall silent).

    Raises
    ------
    Terminated
        SIGTERM, SIGHUP or another terminating signal arrived: once the reports of the specs
        finished are written (marked interrupted while specs remained), for ``main`` to end the
        process by that signal.
    """
    with quiet_when_unread():
        return _run_batch(inputs, out, jobs, no_svg, report, junit, exclude, timeout, quiet)


def _run_batch(inputs, out, jobs, no_svg, report, junit, exclude, timeout, quiet):
    """:func:`run_batch`, its standard streams already quiet when unread."""
    import gc
    import signal

    gc.enable()  # main() turns it off for a single command's run; a batch runs long


    if timeout is not None and not (timeout > 0 and timeout != float("inf")):
        typer.echo(f"--timeout: must be a positive number of seconds, got {timeout:g}", err=True)
        return 2
    try:
        items = plan(inputs, out, no_svg, report, junit, exclude)
    except UsageError as exc:
        typer.echo(str(exc), err=True)
        return 2
    work, results, todo = _regular(items)
    jobs = max(1, min(jobs or _cpus(), len(todo)))
    start = time.perf_counter()
    interrupted, stop = False, None  # stop: the terminating signal that ended the batch (Terminated)
    armed = [True]  # SIGINT interrupts the batch until every spec is written, never after

    def on_sigint(signum, frame):
        if armed[0]:
            armed[0] = False
            raise_or_defer(KeyboardInterrupt())

    sigint = signal.getsignal(signal.SIGINT)
    if _main_thread():
        signal.signal(signal.SIGINT, on_sigint)
    try:
        try:
            with _progress(len(items), quiet) as advance:
                def done(i, outcome, seconds):
                    with deferred():  # the files and their record: both or neither
                        results[todo[i]] = (outcome, seconds, _write(outcome, outputs_of(out, items[todo[i]][1],
                                                                                          no_svg)))
                    advance()

                mine = [work[i] for i in todo]
                if jobs == 1 and timeout is None:  # in this process: no start-up cost, and a debugger works
                    for i, spec in enumerate(mine):
                        done(i, *_work(spec, no_svg))
                else:
                    run_in_processes(mine, no_svg, jobs, done, timeout=timeout)
            armed[0] = False
        except KeyboardInterrupt:
            armed[0] = False
            interrupted = any(r is None for r in results)  # if every spec was written, the batch is complete
        except Terminated as exc:  # SIGTERM, SIGHUP …: the same reports, then the signal's own end
            armed[0] = False
            stop, interrupted = exc, any(r is None for r in results)
        args = (results, len(items), time.perf_counter() - start, jobs, quiet, report, junit, interrupted)
        try:
            code = _finish(*args, signum=stop and stop.signum)
        except Terminated as exc:  # during the summary or reports: written again, whole (a second signal is ignored)
            stop = stop or exc
            code = _finish(*args, signum=stop.signum, summary=False)
        if stop is not None:
            raise stop
        return code
    finally:
        if _main_thread():
            signal.signal(signal.SIGINT, sigint)


def _regular(items):
    """The specs as strings, the results so far (a FIFO, socket or device in a folder: skipped,
    listed, never opened; None for the others) and the indices still to run."""

    results = [None] * len(items)  # per spec: (outcome, seconds, files written)
    work, todo = [str(spec) for spec, _ in items], []
    for i, (spec, _) in enumerate(items):
        odd = not_regular(spec)
        if odd:
            results[i] = (Outcome(work[i], None, "skipped", f"{spec}: skipped: not a regular file ({odd})"), 0.0, [])
        else:
            todo.append(i)
    return work, results, todo


def _finish(results, planned, elapsed, jobs, quiet, report, junit, interrupted, signum=None, summary=True):
    """The summary (or the line of an interrupted batch), the reports, and the exit status.

    ``signum``: the terminating signal that stopped the batch (its name goes into the reports of
    an interrupted batch); ``summary`` False: the reports only (they are written again after a
    signal interrupted the first attempt)."""

    finished = [r for r in results if r is not None]
    extra = {"interrupted": True, "specs_planned": planned} if interrupted else {}
    if interrupted and signum is not None:
        extra["signal"] = signal_name(signum)
    if summary and interrupted:
        typer.echo(interrupted_line(len(finished), extra), err=True)
    elif summary:
        _summary(finished, elapsed, jobs, quiet)
    try:
        if report is not None and _may_wait(report, signum):
            write_atomically({report: json.dumps(_report(finished, elapsed, extra), indent=2) + "\n"})
        if junit is not None and _may_wait(junit, signum):
            write_atomically({junit: _junit(finished, elapsed, extra)})
    except OutputError as exc:
        typer.echo(str(exc), err=True)
        return 130 if interrupted else 2
    if interrupted:
        return 130
    return 1 if any(o.exit_code for o, _, _ in finished) else 0


def _may_wait(path, signum) -> bool:
    """Whether a report may be written: always, but after a terminating signal when it is a FIFO,
    socket or device (found with ``stat``): opening one waits for a reader, and once the signal
    has arrived no second one could end that wait.  Such a report is said to be left out."""
    what = not_regular(path) if signum is not None else None
    if what is None or what == "a folder":
        return True
    typer.echo(f"{path}: not written after {signal_name(signum)}: not a regular file ({what})", err=True)
    return False


def signal_name(signum) -> str:
    """``SIGTERM`` for 15 (the number as text for one without a name)."""
    import signal

    try:
        return signal.Signals(signum).name
    except ValueError:
        return str(signum)


def _main_thread():
    import threading

    return threading.current_thread() is threading.main_thread()
