"""``csynth batch``, one spec: what a worker runs for it (the single command's path) and how the
batch writes its files, skips what is not a spec and names the kind of one that failed early."""
from __future__ import annotations

import os
import time

from compliance_synth.schemas.atomic import OutputError, write_atomically
from compliance_synth.schemas.yaml_loader import load_yaml_file

from .batch_plan import not_regular
from .pipeline import Outcome, synthesize_spec

__all__ = ["work", "write", "declared_kind", "cpus"]


def write(outcome, files):
    """Write a realized spec's files.

    A write error makes the spec an ``io error`` (its input was fine, its output could not be
    written): ``outcome`` is updated in place.  The outcome's texts are dropped once written.

    Parameters
    ----------
    outcome : Outcome
    files : list of Path
        :func:`~compliance_synth.cli.batch_plan.outputs_of` of the spec.

    Returns
    -------
    list of Path
        The files written (none for a failure).
    """

    texts, outcome.mechanism_text, outcome.svg_text = (outcome.mechanism_text, outcome.svg_text), None, None
    if outcome.exit_code or outcome.status == "skipped":
        return []
    odd = _special_output(files)
    if odd:
        outcome.message, outcome.status, outcome.exit_code = odd, "io error", 2
        return []
    files = [f for f, text in zip(files, texts) if text is not None]
    try:
        files[0].parent.mkdir(parents=True, exist_ok=True)
        write_atomically({f: text for f, text in zip(files, [t for t in texts if t is not None])})
    except OutputError as exc:
        outcome.message = str(exc)
    except OSError as exc:
        outcome.message = f"{files[0].parent}: cannot write: {exc.strerror or exc}"
    else:
        return files
    outcome.status, outcome.exit_code = "io error", 2
    return []


def _special_output(files):
    """The message for the first output that exists and is neither a regular file nor a folder (a
    FIFO, a socket, a device), or None.  Batch writes inside a section that defers signals: opening
    a FIFO there would wait for a reader with SIGTERM held, so such an output is refused (found
    with ``stat``, never opened)."""
    for path in files:
        what = not_regular(path)
        if what is not None and what != "a folder":
            return f"{path}: cannot write: not a regular file ({what}); batch writes regular files only"
    return None


def cpus() -> int:
    """The CPUs this process may use (containers, taskset).

    Returns
    -------
    int
    """
    try:
        return len(os.sched_getaffinity(0))  # the CPUs this process may use (containers, taskset)
    except AttributeError:
        return os.cpu_count() or 1


def work(spec: str, no_svg: bool):
    """One spec, as ``csynth serial|parallel`` runs it (the seed from the spec itself).

    Parameters
    ----------
    spec : str
        Its path.
    no_svg : bool

    Returns
    -------
    outcome : Outcome
        ``skipped`` for what is not a regular file or not a spec.
    seconds : float
    """

    start = time.perf_counter()
    odd = not_regular(spec)
    if odd:
        return Outcome(spec, None, "skipped", f"{spec}: skipped: not a regular file ({odd})"), 0.0
    skipped, data = _not_a_spec(spec)
    if skipped:
        return Outcome(spec, None, "skipped", f"{spec}: skipped: {skipped}"), time.perf_counter() - start
    outcome = synthesize_spec(spec, None, svg=not no_svg, data=data)  # the document read once
    if outcome.kind is None:  # failed before the kind was taken from the spec: name it if it can be read
        kind = data.get("mechanism") if isinstance(data, dict) else None
        outcome.kind = kind if kind in ("serial", "parallel") else None
    return outcome, time.perf_counter() - start


def _not_a_spec(spec):
    """``(why, data)``: why a YAML file found by batch is not a spec (a mechanism file, anything
    without ``compliance:`` or ``stiffness:``), or None: such files are skipped and listed, not
    failed; and the document read (None where it could not be: the spec's own reading then fails
    it as invalid, with its message)."""

    try:
        data = load_yaml_file(spec)
    except Exception:
        return None, None
    return _why_not_a_spec(data), data


def _why_not_a_spec(data) -> str | None:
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


def declared_kind(spec):
    """The ``mechanism:`` a spec declares, when it can be read.

    Parameters
    ----------
    spec : str

    Returns
    -------
    str or None
        ``"serial"`` or ``"parallel"``; None for anything else (a FIFO is never opened).
    """

    if not_regular(spec):  # never opened here: a FIFO would block this process
        return None
    try:
        kind = load_yaml_file(spec).get("mechanism")
    except Exception:
        return None
    return kind if kind in ("serial", "parallel") else None
