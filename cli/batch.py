"""``csynth batch``: many specs over worker processes, with JSON and JUnit reports (DESIGN.md "CLI").

Every spec goes through :func:`compliance_synth.cli.pipeline.synthesize_spec`, the path of ``csynth serial|parallel``,
with the seed from the spec itself: a spec's outputs and its failure message are the single
command's, and the bytes do not depend on ``--jobs``. Workers only compute; this process writes each
spec's files (atomically) as soon as it finishes, so an interrupted batch leaves complete files only.
"""
from __future__ import annotations

import json
import os
import sys
import tempfile
import time
from collections import deque
from contextlib import contextmanager
from pathlib import Path

import typer

SUFFIXES = (".yaml", ".yml")
MECHANISM_SUFFIX = ".mechanism.yaml"  # csynth's own outputs in an input folder are not specs


def collect(inputs, out: Path, exclude=()):
    """``[(spec path, output stem)]``: a file gives its stem, a folder every ``*.yaml`` / ``*.yml``
    below it (sorted) with its path relative to the folder. Hidden files and folders (``.git``,
    ``.github``, ``.venv``) and the output folder itself are not searched, nor files whose path
    relative to the folder, or whose name, matches an ``exclude`` glob (``--exclude``)."""
    import fnmatch

    skip = out.resolve()
    found = []
    reached = {}  # real path of a spec -> (argument, path) that reached it first
    for arg in map(Path, inputs):
        if arg.is_dir():
            specs = []
            for root, dirs, files in os.walk(arg):
                dirs[:] = [d for d in dirs if not d.startswith(".") and Path(root, d).resolve() != skip]
                specs += [Path(root, f) for f in files if f.endswith(SUFFIXES) and not f.startswith(".")
                          and not f.endswith(MECHANISM_SUFFIX)]
            specs = [p for p in specs if not any(fnmatch.fnmatch(p.relative_to(arg).as_posix(), pat)
                                                 or fnmatch.fnmatch(p.name, pat) for pat in exclude)]
            mine = [(p, p.relative_to(arg).with_suffix("")) for p in sorted(specs)]
        elif arg.is_file():
            mine = [(arg, Path(arg.stem))]
        else:
            raise FileNotFoundError(f"{arg}: no such file or folder")
        # One spec reached by two arguments (a folder and a file or sub-folder in it) would be
        # synthesized twice under two names: a mistake, refused.  Within one folder, a symlinked
        # copy is a spec of its own name and is kept.
        for p, _ in mine:
            key = os.path.realpath(p)
            first = reached.setdefault(key, (arg, p))
            if first[0] != arg:
                raise UsageError(f"{p}: reached by the arguments {first[0]} and {arg}; give each spec once")
        found += mine
    return found


def outputs_of(out: Path, stem: Path, no_svg: bool) -> list[Path]:
    """The files batch writes for one spec: the mechanism file, then the diagram."""
    return [out / f"{stem}.mechanism.yaml"] + ([] if no_svg else [out / f"{stem}.svg"])


class UsageError(Exception):
    """The batch cannot start (exit 2); raised before anything is written."""


def plan(inputs, out: Path, no_svg: bool, report, junit, exclude=()):
    """The specs and their output stems, after the checks that make a batch a usage error."""
    try:
        items = collect(inputs, out, exclude)
    except FileNotFoundError as exc:
        raise UsageError(str(exc)) from None
    if not items:
        raise UsageError(f"{', '.join(map(str, inputs))}: no specs found (*.yaml / *.yml)")
    # Every file written must be distinct from every other and from every input (realpath:
    # symlinks and ./.. aliases name the same file).
    inputs_of = {os.path.realpath(spec): spec for spec, _ in items}
    owner = {}
    for name, p in (("report", report), ("junit", junit)):
        if p is None:
            continue
        key = os.path.realpath(p)
        if key in owner:
            raise UsageError(f"{p}: --{name} is the same file as {owner[key]}")
        if key in inputs_of:
            raise UsageError(f"{p}: --{name} would overwrite the input spec {inputs_of[key]}")
        owner[key] = f"--{name}"
    for spec, stem in items:
        for path in outputs_of(out, stem, no_svg):
            key = os.path.realpath(path)
            if key in owner:
                raise UsageError(f"{spec}: would write {path}, as {owner[key]} does")
            if key in inputs_of:
                raise UsageError(f"{spec}: would write {path}, which is the input spec {inputs_of[key]}")
            owner[key] = str(spec)
    out_key = os.path.realpath(out)
    for name, path in (("report", report), ("junit", junit)):
        if path is None:
            continue
        if path.is_dir():
            raise UsageError(f"{path}: --{name} is a folder, not a file")
        key = os.path.realpath(path)
        if out_key == key:
            raise UsageError(f"{path}: --{name} is the output folder, not a file")
        if out_key.startswith(key.rstrip(os.sep) + os.sep):
            raise UsageError(f"{path}: --{name} is a folder above the output folder {out}, not a file")
    _make_folders([out, *(p.parent for p in (report, junit) if p)])
    return items


def _make_folders(folders):
    """Create the output folders and check each is writable; on failure remove the ones made here
    (nothing is left behind by a usage error)."""
    made = []
    for folder in dict.fromkeys(folders):
        missing = [p for p in (folder, *folder.parents) if not p.exists()]  # deepest first
        made += missing
        try:
            folder.mkdir(parents=True, exist_ok=True)
            with tempfile.TemporaryFile(dir=folder):
                pass
        except OSError as exc:
            for p in made:
                try:
                    p.rmdir()
                except OSError:
                    pass
            raise UsageError(f"{folder}: output folder not writable: {exc.strerror or exc}") from None


def run_batch(inputs, out: Path, jobs, no_svg, report, junit, exclude=()) -> int:
    from .pipeline import OutputError, write_atomically

    try:
        items = plan(inputs, out, no_svg, report, junit, exclude)
    except UsageError as exc:
        typer.echo(str(exc), err=True)
        return 2
    jobs = min(jobs or _cpus(), len(items))
    results = [None] * len(items)  # per spec: (outcome, seconds, files written)
    start = time.perf_counter()
    try:
        with _progress(len(items)) as advance:
            def done(i, outcome, seconds):
                results[i] = (outcome, seconds, _write(outcome, outputs_of(out, items[i][1], no_svg)))
                advance()

            work = [str(spec) for spec, _ in items]
            if jobs == 1:  # in this process: no start-up cost, and a debugger works
                for i, spec in enumerate(work):
                    done(i, *_work(spec, no_svg))
            else:
                run_in_processes(work, no_svg, jobs, done)
    except KeyboardInterrupt:
        finished = sum(r is not None for r in results)
        typer.echo(f"interrupted: {finished} of {len(items)} specs finished (their outputs are in {out}); "
                   "no report written", err=True)
        return 130
    elapsed = time.perf_counter() - start

    _summary(results, elapsed, jobs)
    try:
        if report is not None:
            write_atomically({report: json.dumps(_report(results, elapsed), indent=2) + "\n"})
        if junit is not None:
            write_atomically({junit: _junit(results, elapsed)})
    except OutputError as exc:
        typer.echo(str(exc), err=True)
        return 2
    return 1 if any(o.exit_code for o, _, _ in results) else 0


def _write(outcome, files):
    """Write a realized spec's files; the list written (none for a failure, which a write error becomes)."""
    from .pipeline import OutputError, write_atomically

    texts, outcome.mechanism_text, outcome.svg_text = (outcome.mechanism_text, outcome.svg_text), None, None
    if outcome.exit_code or outcome.status == "skipped":
        return []
    try:
        files[0].parent.mkdir(parents=True, exist_ok=True)
        write_atomically(dict(zip(files, texts)))
    except OutputError as exc:
        outcome.message = str(exc)
    except OSError as exc:
        outcome.message = f"{files[0].parent}: cannot write: {exc.strerror or exc}"
    else:
        return files
    outcome.status, outcome.exit_code = "invalid", 2
    return []


def _cpus() -> int:
    try:
        return len(os.sched_getaffinity(0))  # the CPUs this process may use (containers, taskset)
    except AttributeError:
        return os.cpu_count() or 1


def _work(spec: str, no_svg: bool):
    """One spec, as ``csynth serial|parallel`` runs it: ``(Outcome, seconds)``."""
    from .pipeline import Outcome, synthesize_spec

    start = time.perf_counter()
    skipped = _not_a_spec(spec)
    if skipped:
        return Outcome(spec, None, "skipped", f"{spec}: skipped: {skipped}"), time.perf_counter() - start
    outcome = synthesize_spec(spec, None, svg=not no_svg)
    if outcome.kind is None:  # failed before the kind was taken from the spec: name it if it can be read
        outcome.kind = _declared_kind(spec)
    return outcome, time.perf_counter() - start


def _not_a_spec(spec) -> str | None:
    """Why a YAML file found by batch is not a spec (a mechanism file, anything without
    ``compliance:`` or ``stiffness:``), or None: such files are skipped and listed, not failed.
    A file that cannot be read or parsed is not skipped: it fails as an invalid spec."""
    from compliance_synth.schemas.yaml_loader import load_yaml_file

    try:
        data = load_yaml_file(spec)
    except Exception:
        return None
    if not isinstance(data, dict) or "compliance" in data or "stiffness" in data:
        return None
    if any(k in data for k in ("joints", "springs", "target")):
        return "a mechanism file, not a spec"
    # a spec with a slip in its matrix key (`stiffnes:`) is a spec that fails, with its suggestion
    import difflib

    keys = [k for k in data if isinstance(k, str)]
    if any(k in _SPEC_KEYS for k in keys) or any(
            difflib.get_close_matches(k.lower(), ("compliance", "stiffness"), n=1, cutoff=0.75) for k in keys):
        return None
    return "not a spec (no compliance: or stiffness:)"


_SPEC_KEYS = {"mechanism", "compliance", "stiffness", "fixed", "construction", "seed", "units", "workspace",
              "objective", "samples", "min_spring_length"}


def _declared_kind(spec):
    from compliance_synth.schemas.yaml_loader import load_yaml_file

    try:
        kind = load_yaml_file(spec).get("mechanism")
    except Exception:
        return None
    return kind if kind in ("serial", "parallel") else None


def _init_worker():
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the whole process group: the parent decides
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")  # parallelism is the processes; 3x3 algebra gains nothing from threads


def run_in_processes(work, no_svg, jobs, done, fn=_work):
    """Run ``fn(work[i], no_svg)`` over ``jobs`` fresh processes, calling ``done(i, *result)`` as each ends.

    At most ``jobs`` specs are in flight, so when a worker dies (a crash, the OOM killer) the
    broken pool loses only those; each is then re-run alone, and the one whose process dies again
    is reported as an internal error while the batch goes on.
    """
    from .pipeline import Outcome

    lost, todo = _pool_run(fn, work, no_svg, range(len(work)), jobs, done)
    while lost or todo:
        for i in lost:
            if _pool_run(fn, work, no_svg, [i], 1, done)[0]:
                done(i, Outcome(work[i], _declared_kind(work[i]), "internal error",
                                f"{work[i]}: internal error: the worker process died", exit_code=2), None)
        lost, todo = _pool_run(fn, work, no_svg, todo, jobs, done) if todo else ([], [])


def _pool_run(fn, work, no_svg, indices, jobs, done):
    """One pool until it is done or broken: ``(indices lost to a dying worker, indices not started)``."""
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    from .pipeline import Outcome

    # spawn, not fork: a forked child would inherit the progress bar's thread and its locks
    pool = ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("spawn"), initializer=_init_worker)
    todo, running, lost = deque(indices), {}, []
    try:
        while running or (todo and not lost):
            while todo and not lost and len(running) < jobs:
                i = todo.popleft()
                try:
                    running[pool.submit(fn, work[i], no_svg)] = i
                except BrokenProcessPool:  # broke while idle: re-run this one alone too
                    lost.append(i)
            finished, _ = wait(running, return_when=FIRST_COMPLETED)
            for future in finished:
                i = running.pop(future)
                try:
                    result = future.result()
                except BrokenProcessPool:
                    lost.append(i)
                    continue
                except Exception as exc:  # e.g. a result that cannot be sent back: still one line
                    result = (Outcome(work[i], None, "internal error", f"{work[i]}: internal error: "
                                      f"{type(exc).__name__}: {exc}", exit_code=2), None)
                done(i, *result)
    except BaseException:  # Ctrl-C: stop now, do not wait for the specs in flight
        for process in (getattr(pool, "_processes", None) or {}).values():  # no public API before 3.14
            process.terminate()
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown()
    return sorted(lost), list(todo)


@contextmanager
def _progress(total):
    """A rich progress bar on stderr when it is a terminal; otherwise nothing until the summary."""
    if not sys.stderr.isatty():
        yield lambda: None
        return
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    with Progress(TextColumn("synthesizing"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                  console=Console(stderr=True), transient=True) as progress:
        task = progress.add_task("synthesizing", total=total)
        yield lambda: progress.advance(task)


def _summary(results, elapsed, jobs):
    """The counts as a table, then every failure's message exactly as the single command prints it."""
    from rich import box
    from rich.console import Console
    from rich.table import Table

    outcomes = [o for o, _, _ in results]
    tty = sys.stderr.isatty()
    console = Console(stderr=True, highlight=False, soft_wrap=True)
    n = len(outcomes)
    console.print(f"csynth batch: {n} spec{'s' if n != 1 else ''} in {elapsed:.1f} s "
                  f"({jobs} job{'s' if jobs > 1 else ''})", markup=False)
    table = Table(box=box.ROUNDED if tty else box.ASCII)
    statuses = ["realized", "not realized", "invalid"]
    statuses += [s for s in ("skipped", "internal error") if any(o.status == s for o in outcomes)]
    for status in statuses:
        table.add_column(status, justify="right")
    table.add_row(*(str(sum(o.status == s for o in outcomes)) for s in statuses))
    console.print(table)
    skipped = [o for o in outcomes if o.status == "skipped"]
    for o in skipped:
        typer.echo(o.message, err=True)
    failed = [o for o in outcomes if o.exit_code]
    if failed:
        typer.echo(f"{len(failed)} failed:", err=True)
        for o in failed:  # plain echo: rich would wrap long lines and read [..] as markup
            for line in o.message.splitlines() or [o.spec]:
                typer.echo(line, err=True)


def _report(results, elapsed):
    outcomes = [o for o, _, _ in results]
    return {
        "specs": len(outcomes),
        "realized": sum(o.status == "realized" for o in outcomes),
        "not_realized": sum(o.status == "not realized" for o in outcomes),
        "invalid": sum(o.status == "invalid" for o in outcomes),
        "internal_error": sum(o.status == "internal error" for o in outcomes),
        "skipped": sum(o.status == "skipped" for o in outcomes),
        "seconds": elapsed,
        "results": [{"path": o.spec, "kind": o.kind, "status": o.status, "exit_code": o.exit_code,
                     "message": o.message, "warnings": list(o.warnings or []),
                     "error": o.epsilon, "tolerance": o.tolerance,
                     "min_value": o.min_value, "outputs": [str(p) for p in files], "seconds": seconds}
                    for o, seconds, files in results],
    }


def _junit(results, elapsed):
    from xml.etree import ElementTree as ET

    errors = sum(1 for o, _, _ in results if o.status == "internal error")  # csynth's fault, not the spec's
    failures = sum(1 for o, _, _ in results if o.exit_code) - errors
    skipped = sum(1 for o, _, _ in results if o.status == "skipped")
    suite = ET.Element("testsuite", name="csynth batch", tests=str(len(results)), failures=str(failures),
                       errors=str(errors), skipped=str(skipped), time=f"{elapsed:.3f}")
    for o, seconds, _ in results:
        case = ET.SubElement(suite, "testcase", classname=f"csynth.{o.kind or 'spec'}", name=o.spec,
                             file=o.spec, time=f"{seconds or 0.0:.3f}")
        if o.status == "skipped":
            ET.SubElement(case, "skipped", message=o.message)
        elif o.status == "internal error":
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
