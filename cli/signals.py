"""Signals that end csynth: turned into an exception, so that ``finally`` clauses run.

The default action of SIGTERM, SIGHUP and the other catchable terminating signals ends a process
at once: a temporary file being written stays behind, and batch's worker processes are never
told.  :func:`install` makes each such signal (whose handler is still the default: a signal the
caller ignores, as ``nohup`` does SIGHUP, stays ignored) raise :class:`Terminated` in the main
thread; once the cleanup has run, :func:`die` ends the process by that same signal, so that the
caller sees the status it expects (143 in a shell for SIGTERM).  SIGINT keeps Python's
KeyboardInterrupt (exit 130); SIGKILL cannot be caught (stale temporaries are removed by the next
write into the folder, ``schemas/atomic.py``).
"""
from __future__ import annotations

import os
import signal
import sys
from contextlib import contextmanager

# Never caught here: SIGINT (KeyboardInterrupt), the faults of the process itself, job control,
# and the signals whose default is to be ignored.
_KEEP = {"SIGINT", "SIGKILL", "SIGSTOP", "SIGSEGV", "SIGBUS", "SIGFPE", "SIGILL", "SIGABRT", "SIGCHLD",
         "SIGCONT", "SIGURG", "SIGWINCH", "SIGTSTP", "SIGTTIN", "SIGTTOU", "SIGPIPE", "SIGXFSZ"}


class Terminated(BaseException):
    """A terminating signal arrived (not an ``Exception``: no ``except Exception`` swallows it).

    Parameters
    ----------
    signum : int
        The signal's number, kept as ``signum`` (:func:`die` ends the process by it).

    Examples
    --------
    >>> exc = Terminated(signal.SIGTERM)
    >>> isinstance(exc, Exception), exc.signum == signal.SIGTERM
    (False, True)
    """

    def __init__(self, signum: int):
        super().__init__(f"terminated by signal {signum}")
        self.signum = signum


_first = []
_deferring = [0]
_pending = []  # the exception a signal raises once the deferred section ends


@contextmanager
def deferred():
    """A section no signal interrupts (batch: a spec's files and their record, both or neither).

    A signal's exception (:class:`Terminated`, or batch's KeyboardInterrupt) handed to
    :func:`raise_or_defer` inside the section is raised when the outermost section ends (the first
    one only; sections nest).

    Yields
    ------
    None

    Raises
    ------
    BaseException
        The first exception deferred inside the section, when the outermost section ends.

    Examples
    --------
    >>> try:
    ...     with deferred():
    ...         raise_or_defer(Terminated(15))
    ...         print("the section finishes")
    ... except Terminated as exc:
    ...     print("then", exc)
    the section finishes
    then terminated by signal 15
    """
    _deferring[0] += 1
    try:
        yield
    finally:
        _deferring[0] -= 1
        if not _deferring[0] and _pending:
            exc = _pending[0]
            _pending.clear()
            raise exc


def raise_or_defer(exc: BaseException) -> None:
    """Raise ``exc`` from a signal handler now, or at the end of the current :func:`deferred` section.

    Parameters
    ----------
    exc : BaseException
        The exception the signal stands for.  Inside a section only the first one is kept.

    Raises
    ------
    BaseException
        ``exc``, at once outside a :func:`deferred` section.
    """
    if _deferring[0]:
        if not _pending:
            _pending.append(exc)
        return
    raise exc


def _raise(signum, frame):
    if _first:  # a second signal during the cleanup: let the cleanup finish, then die by the first
        return
    _first.append(signum)
    raise_or_defer(Terminated(signum))


def terminating_signals():
    """The signals :func:`install` turns into :class:`Terminated`.

    Every valid signal of the platform but SIGINT, the faults of the process itself, job control and
    the signals whose default is to be ignored (``_KEEP``).

    Returns
    -------
    list of signal.Signals or int
        Ascending (real-time signals as plain numbers).

    Examples
    --------
    >>> signal.SIGTERM in terminating_signals(), signal.SIGINT in terminating_signals()
    (True, False)
    """
    keep = {getattr(signal, name) for name in _KEEP if hasattr(signal, name)}
    return [s for s in sorted(signal.valid_signals()) if s not in keep]


def install() -> None:
    """Make every catchable terminating signal still at its default raise :class:`Terminated`."""
    for signum in terminating_signals():
        try:
            if signal.getsignal(signum) == signal.SIG_DFL:
                signal.signal(signum, _raise)
        except (OSError, ValueError, RuntimeError):  # not settable here, or not the main thread
            pass


def die(signum: int) -> None:
    """End this process by ``signum``'s default action (after the cleanup has run).

    Standard output and error are flushed, the signal's default handler restored and the signal
    unblocked and sent to this process; should the process survive it, it exits with status
    ``128 + signum`` (a shell's convention) without further cleanup.

    Parameters
    ----------
    signum : int
        The signal that arrived first (:attr:`Terminated.signum`).
    """
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except Exception:
            pass
    try:
        signal.signal(signum, signal.SIG_DFL)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signum})
        os.kill(os.getpid(), signum)
    except (OSError, ValueError):
        pass
    os._exit(128 + signum)
