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
        elif not_regular(arg):
            raise UsageError(f"{arg}: not a regular file ({not_regular(arg)}); give a spec file or a folder")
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


def run_batch(inputs, out: Path, jobs, no_svg, report, junit, exclude=(), timeout=None, quiet=False) -> int:
    import gc
    import signal

    gc.enable()  # main() turns it off for a single command's run; a batch runs long

    from .pipeline import OutputError, Outcome, write_atomically
    from .signals import deferred, raise_or_defer

    if timeout is not None and not (timeout > 0 and timeout != float("inf")):
        typer.echo(f"--timeout: must be a positive number of seconds, got {timeout:g}", err=True)
        return 2
    try:
        items = plan(inputs, out, no_svg, report, junit, exclude)
    except UsageError as exc:
        typer.echo(str(exc), err=True)
        return 2
    results = [None] * len(items)  # per spec: (outcome, seconds, files written)
    work, todo = [str(spec) for spec, _ in items], []
    for i, (spec, _) in enumerate(items):
        odd = not_regular(spec)  # a FIFO, socket or device in a folder: listed, never opened
        if odd:
            results[i] = (Outcome(work[i], None, "skipped", f"{spec}: skipped: not a regular file ({odd})"), 0.0, [])
        else:
            todo.append(i)
    jobs = max(1, min(jobs or _cpus(), len(todo)))
    start = time.perf_counter()
    interrupted = False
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
        elapsed = time.perf_counter() - start
        finished = [r for r in results if r is not None]
        if interrupted:
            typer.echo(f"interrupted: {len(finished)} of {len(items)} specs written", err=True)
        else:
            _summary(finished, elapsed, jobs, quiet)
        extra = {"interrupted": True, "specs_planned": len(items)} if interrupted else {}
        try:
            if report is not None:
                write_atomically({report: json.dumps(_report(finished, elapsed, extra), indent=2) + "\n"})
            if junit is not None:
                write_atomically({junit: _junit(finished, elapsed, extra)})
        except OutputError as exc:
            typer.echo(str(exc), err=True)
            return 130 if interrupted else 2
        if interrupted:
            return 130
        return 1 if any(o.exit_code for o, _, _ in finished) else 0
    finally:
        if _main_thread():
            signal.signal(signal.SIGINT, sigint)


def _main_thread():
    import threading

    return threading.current_thread() is threading.main_thread()


def not_regular(path) -> str | None:
    """What a path that exists but is not a regular file is (``"a FIFO"``, ``"a socket"``, ``"a
    character device"`` …), found with ``stat`` (which never opens it); None for a regular file
    or a path that cannot be stat'ed (reading it then gives the error)."""
    import stat

    try:
        mode = os.stat(path).st_mode
    except OSError:
        return None
    if stat.S_ISREG(mode):
        return None
    for test, what in ((stat.S_ISFIFO, "a FIFO"), (stat.S_ISSOCK, "a socket"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISDIR, "a folder")):
        if test(mode):
            return what
    return "not a regular file"


def _write(outcome, files):
    """Write a realized spec's files; the list written (none for a failure; a write error makes
    the spec an ``io error``: its input was fine, its output could not be written)."""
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
    outcome.status, outcome.exit_code = "io error", 2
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
    odd = not_regular(spec)
    if odd:
        return Outcome(spec, None, "skipped", f"{spec}: skipped: not a regular file ({odd})"), 0.0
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

    if not_regular(spec):  # never opened here: a FIFO would block this process
        return None
    try:
        kind = load_yaml_file(spec).get("mechanism")
    except Exception:
        return None
    return kind if kind in ("serial", "parallel") else None


WORKER_DIED = "internal error: the worker process died"


def run_in_processes(work, no_svg, jobs, done, fn=_work, timeout=None):
    """Run ``fn(work[i], no_svg)`` over ``jobs`` worker processes, calling ``done(i, *result)`` as each ends.

    Each worker runs one spec at a time, so a worker that dies (a crash, the out-of-memory killer)
    loses only its own spec: that spec is re-run once, alone, after the others; if its worker dies
    again it is reported as an internal error.  A spec still running after ``timeout`` seconds has
    its worker killed and the status ``timeout`` (not re-run).  However this function ends —
    normally, by an exception, by KeyboardInterrupt or :class:`~compliance_synth.cli.signals.Terminated`
    — every worker has been killed and reaped when it returns; a worker whose parent dies without
    that (SIGKILL) is killed by the kernel (Linux parent-death signal) or ends itself within 0.25 s.
    """
    from .pipeline import Outcome

    pool = _Pool(fn, no_svg, timeout)
    try:
        alone = pool.run(work, range(len(work)), jobs, done)
        for i in alone:  # the specs whose worker died: once more, one at a time
            if pool.run(work, [i], 1, done):
                done(i, Outcome(work[i], _declared_kind(work[i]), "internal error", f"{work[i]}: {WORKER_DIED}",
                                exit_code=2), None)
    finally:
        pool.close()


class _Pool:
    """Worker processes (``python -c …_worker_main()``), one task at a time each, over pipes.

    Plain subprocesses, not multiprocessing: no resource-tracker process, nothing but the workers
    to end, and a worker can be killed (timeout) without breaking the others."""

    def __init__(self, fn, no_svg, timeout):
        self.fn, self.no_svg, self.timeout = fn, no_svg, timeout
        self.idle, self.busy = [], {}  # busy: worker -> (index, start time)

    def _spawn(self):
        import subprocess
        from multiprocessing.connection import Connection

        env = dict(os.environ, CSYNTH_BATCH_PARENT=str(os.getpid()))
        for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
            env.setdefault(var, "1")  # parallelism is the processes; 3x3 algebra gains nothing from threads
        proc = subprocess.Popen([sys.executable, "-c", "from compliance_synth.cli.batch import _worker_main; "
                                 "_worker_main()"], stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env)
        proc.to = Connection(os.dup(proc.stdin.fileno()), readable=False)
        proc.back = Connection(os.dup(proc.stdout.fileno()), writable=False)
        proc.stdin.close()
        proc.stdout.close()
        try:
            proc.to.send(list(sys.path))  # first, so that the worker can unpickle fn
            proc.to.send((self.fn, self.no_svg))
        except OSError:
            pass  # died at once: seen as a death when its first spec is sent
        return proc

    def _end(self, proc):
        for conn in (proc.to, proc.back):
            try:
                conn.close()
            except OSError:
                pass
        try:
            proc.kill()
        except OSError:
            pass
        proc.wait()

    def close(self):
        for proc in self.idle + list(self.busy):
            self._end(proc)
        self.idle, self.busy = [], {}

    def run(self, work, indices, jobs, done):
        """Run these specs; the indices whose worker died, sorted."""
        from multiprocessing.connection import wait

        from .pipeline import Outcome

        todo, died = deque(indices), []
        while todo or self.busy:
            while todo and len(self.busy) < jobs:
                proc = self.idle.pop() if self.idle else self._spawn()
                i = todo.popleft()
                try:
                    proc.to.send((i, work[i]))
                except OSError:  # the worker is gone: so is its spec's run
                    self._end(proc)
                    died.append(i)
                    continue
                self.busy[proc] = (i, None)  # started when the worker says so
            if not self.busy:
                continue
            started = [t for _, t in self.busy.values() if t is not None]
            wait_for = None
            if self.timeout is not None and started:
                wait_for = max(0.0, min(started) + self.timeout - time.monotonic())
            ready = wait([p.back for p in self.busy], wait_for)
            for proc in [p for p in self.busy if p.back in ready]:
                i, _ = self.busy[proc]
                try:
                    message = proc.back.recv()
                except (EOFError, OSError):
                    del self.busy[proc]
                    self._end(proc)
                    died.append(i)
                    continue
                if message[0] == "start":  # the clock of --timeout starts now (after the worker's start-up)
                    self.busy[proc] = (i, time.monotonic())
                    continue
                del self.busy[proc]
                self.idle.append(proc)
                _, ok, result = message
                if not ok:  # fn raised, or its result could not be sent back: still one line
                    result = (Outcome(work[i], None, "internal error", f"{work[i]}: internal error: {result}",
                                      exit_code=2), None)
                done(i, *result)
            if self.timeout is not None:
                now = time.monotonic()
                for proc in [p for p, (_, t) in self.busy.items() if t is not None and now - t >= self.timeout]:
                    i, started = self.busy.pop(proc)
                    self._end(proc)
                    done(i, Outcome(work[i], _declared_kind(work[i]), "timeout",
                                    f"{work[i]}: timeout: still running after {self.timeout:g} s (--timeout), "
                                    "stopped", exit_code=TIMEOUT_EXIT), now - started)
        return sorted(died)


TIMEOUT_EXIT = 124  # the report's exit_code of a spec stopped by --timeout (as timeout(1) exits)


def _worker_main():
    """A batch worker: specs from stdin, results to stdout (pickled, framed), until stdin closes.

    It dies with the batch: a parent-death signal (Linux), and a thread that ends it when its parent
    changes (any system).  SIGINT is ignored: Ctrl-C reaches the whole process group, and the
    batch decides."""
    import pickle
    import signal
    import threading
    from multiprocessing.connection import Connection

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    parent = int(os.environ.get("CSYNTH_BATCH_PARENT", os.getppid()))
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass
    if os.getppid() != parent:  # the batch ended before the line above
        os._exit(1)

    def watch():
        while True:
            time.sleep(0.25)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, daemon=True).start()
    back = Connection(os.dup(1), readable=False)
    tasks = Connection(os.dup(0), writable=False)
    devnull = os.open(os.devnull, os.O_RDONLY)
    os.dup2(devnull, 0)
    os.dup2(2, 1)  # a stray print goes to stderr, never into the results
    try:
        sys.path[:] = tasks.recv()
        fn, no_svg = tasks.recv()
        import compliance_synth.cli.pipeline  # noqa: F401  (start-up, not a spec's time)
        while True:
            i, spec = tasks.recv()
            back.send(("start", i))
            try:
                message = pickle.dumps(("done", True, fn(spec, no_svg)))
            except Exception as exc:
                message = pickle.dumps(("done", False, f"{type(exc).__name__}: {exc}"))
            back.send_bytes(message)
    except (EOFError, OSError):  # the batch closed the pipe: done
        os._exit(0)


@contextmanager
def _progress(total, quiet=False):
    """A rich progress bar on stderr when it is a terminal (and not ``-q``); otherwise nothing until
    the summary."""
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


def _summary(results, elapsed, jobs, quiet=False):
    """The counts as a table, then every failure's message exactly as the single command prints it
    (``-q``: the failures only)."""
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


def _report(results, elapsed, extra=None):
    """The JSON report; ``extra`` (``interrupted``, ``specs_planned``) when SIGINT stopped the
    batch: then ``specs`` and ``results`` are the specs finished so far."""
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


def _junit(results, elapsed, extra=None):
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
