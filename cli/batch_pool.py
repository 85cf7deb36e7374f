"""``csynth batch``'s worker processes: one spec at a time each, a died worker's spec re-run once,
``--timeout`` enforced, and every worker ended however the batch ends."""
from __future__ import annotations

import os
import sys
import time
from collections import deque

from .batch_work import declared_kind, work as _work
from .pipeline import Outcome

__all__ = ["WORKER_DIED", "TIMEOUT_EXIT", "run_in_processes", "worker_main"]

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

    Parameters
    ----------
    work : list of str
        The specs.
    no_svg : bool
    jobs : int
    done : callable
        ``done(i, outcome, seconds)``, in this process.
    fn : callable
        Picklable by name: :func:`~compliance_synth.cli.batch_work.work`.
    timeout : float or None

    Returns
    -------
    None
    """

    pool = _Pool(fn, no_svg, timeout)
    try:
        alone = pool.run(work, range(len(work)), jobs, done)
        for i in alone:  # the specs whose worker died: once more, one at a time
            if pool.run(work, [i], 1, done):
                done(i, Outcome(work[i], declared_kind(work[i]), "internal error", f"{work[i]}: {WORKER_DIED}",
                                exit_code=2), None)
    finally:
        pool.close()


class _Pool:
    """Worker processes (``python -c …worker_main()``), one task at a time each, over pipes.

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
        proc = subprocess.Popen([sys.executable, "-c", "from compliance_synth.cli.batch_pool import worker_main; "
                                 "worker_main()"], stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env)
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
                    done(i, Outcome(work[i], declared_kind(work[i]), "timeout",
                                    f"{work[i]}: timeout: still running after {self.timeout:g} s (--timeout), "
                                    "stopped", exit_code=TIMEOUT_EXIT), now - started)
        return sorted(died)


TIMEOUT_EXIT = 124  # the report's exit_code of a spec stopped by --timeout (as timeout(1) exits)


def worker_main():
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
