"""From a spec file to the mechanism document and its diagram (no printing, no exits).

Shared by the single commands and by ``csynth batch`` workers, so every path gives the same
bytes and the same one-line messages.
"""
from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass
from pathlib import Path


@dataclass
class Outcome:
    """What one spec produced: texts to write, or the error that stopped it."""

    spec: str
    kind: str | None
    status: str  # "realized" | "not realized" | "invalid" | "internal error"
    message: str = ""
    mechanism_text: str | None = None
    svg_text: str | None = None
    epsilon: float | None = None
    tolerance: float | None = None
    min_value: float | None = None
    exit_code: int = 0
    extra_designs: list = None  # [(mechanism text, svg text)] for designs 2..N
    seed: int | None = None
    detail: str = ""  # what `--verbose` shows of the sampler's choices


def synthesize_spec(path, kind: str | None, seed: int | None = None, svg: bool = True,
                    designs: int = 1, round_digits: int = 3) -> Outcome:
    """Run one spec; CsynthError subclasses become an Outcome with the message and exit code."""
    from compliance_synth.errors import CsynthError, InternalError

    source = str(path)
    try:
        return _synthesize(source, kind, seed, svg, designs, round_digits)
    except InternalError as exc:  # a defect of csynth, never filed as the user's fault
        return Outcome(source, kind, "internal error", f"{source}: {exc}", exit_code=exc.exit_code)
    except CsynthError as exc:
        lines = str(exc)
        if not lines.startswith(source + ":"):
            lines = f"{source}: {lines}"
        status = "not realized" if exc.exit_code == 3 else "invalid"
        return Outcome(source, kind, status, lines, exit_code=exc.exit_code)
    except Exception as exc:  # a defect: still one line, never a traceback
        return Outcome(source, kind, "internal error",
                       f"{source}: internal error: {type(exc).__name__}: {exc}", exit_code=2)


def _synthesize(source, kind, seed, svg, designs, round_digits):
    from compliance_synth import (compliance_from_stiffness, stiffness_from_compliance,
                                  synthesize_parallel, synthesize_serial)
    from compliance_synth.frames import check_behaviour
    from compliance_synth.schemas.spec import construction_dict, fixed_dict, load_spec, synthesis_options

    spec = load_spec(source, kind)
    kind = kind or spec.mechanism
    matrix = check_behaviour(spec.matrix, spec.form, spec.form)
    own = "compliance" if kind == "serial" else "stiffness"
    if spec.form != own:
        matrix = compliance_from_stiffness(matrix) if own == "compliance" else stiffness_from_compliance(matrix)
    seed = seed if seed is not None else (spec.seed if spec.seed is not None else 0)
    synth = synthesize_serial if kind == "serial" else synthesize_parallel
    result = synth(matrix, fixed=fixed_dict(spec), seed=seed, construction=construction_dict(spec),
                   designs=designs, **synthesis_options(spec))
    singles = [result] if designs == 1 else [result.take(i) for i in range(designs)]
    if designs > 1 and not all(r.ok for r in singles):
        from compliance_synth.errors import NoMechanismError

        found = sum(bool(r.ok) for r in singles)
        raise NoMechanismError(f"only {found} admissible distinct designs found, {designs} asked")
    made = [_document(source, spec, kind, r, seed, svg, round_digits) for r in singles]
    text, svg_text, report = made[0]
    roles = (report.get("roles") or {})
    detail = (f"degeneracy {report['degeneracy']:.3g} (bar 1e-3), smallest value {report['min_value']:.4g}"
              + (f", paper roles {', '.join(f'{k}={v}' for k, v in roles.items())}" if roles else ""))
    return Outcome(source, kind, "realized", "", text, svg_text, report["epsilon"],
                   report["tolerance"], report["min_value"],
                   extra_designs=[(t, g) for t, g, _ in made[1:]], seed=seed, detail=detail)


def _document(source, spec, kind, result, seed, svg, round_digits):
    """Mechanism text (achieved and quality recomputed from the written numbers), SVG, report."""
    from compliance_synth.errors import NoMechanismError
    from compliance_synth.quality import quality_report
    from compliance_synth.record import construction_record
    from compliance_synth.verify import verify
    from compliance_synth.schemas.mechanism import mechanism_document, validate_mechanism, written_geometry
    from compliance_synth.schemas.yaml_loader import _plain_data, dump_yaml

    record = construction_record(result)
    attachments = result.attachments if kind == "parallel" else None
    # Build once to get the written numbers, verify them, then build the final document.  The
    # plain data of a document is exactly what reading its text gives (dump_yaml writes floats
    # by repr, which reads back to the same float; tested in test_yaml_loader), so the draft
    # is validated as data, not written and read back.
    draft = mechanism_document(result, spec, kind, {"achieved_matrix": None, "epsilon": 0.0,
                                                    "tolerance": 0.0, "min_value": 0.0,
                                                    "degeneracy": 0.0}, record, seed, attachments)
    mech = validate_mechanism(_plain_data(draft), source)
    written = written_geometry(mech)
    att = [s.attachments for s in mech.springs] if kind == "parallel" else None
    report = verify(kind, spec.matrix, spec.form, written, mech.values, attachments=att)
    if not report["realized"]:
        raise NoMechanismError("internal check failed: the written mechanism does not verify "
                               f"(ε = {report['epsilon']:.3e} > τ = {report['tolerance']:.3e})")
    quality = quality_report(kind, spec.matrix, spec.form, written, mech.values, att, round_digits)
    doc = mechanism_document(result, spec, kind, report, record, seed, attachments, quality)
    report = {**report, "roles": (record or {}).get("roles")}
    plain = _plain_data(doc)
    text = dump_yaml(plain)
    svg_text = None
    if svg:
        from compliance_synth.diagram import render_svg

        svg_text = render_svg(plain)
    return text, svg_text, report


class OutputError(Exception):
    """An output could not be written (exit 2)."""


def same_file(paths, what="each output needs its own path") -> str | None:
    """The message for the first path that names the same file as an earlier one (realpath:
    ``./x``, ``d/../x`` and symlinks are the same file), or None when all are distinct."""
    seen = {}
    for path in paths:
        real = os.path.realpath(path)
        if real in seen:
            return f"{path}: the same file as {seen[real]}: {what}"
        seen[real] = path
    return None


def write_atomically(files) -> None:
    """Write every file (a dict or pairs ``(path, text)``) to a temporary name in its folder,
    then rename them all.  Two paths naming the same file are refused before anything is written.

    Nothing is replaced unless every temporary file was written completely, and the renames are
    all or nothing (:func:`_replace_all`): an earlier file of the same name stays intact when
    anything fails.
    """
    files = list(files.items()) if isinstance(files, dict) else list(files)
    clash = same_file([target for target, _ in files])
    if clash:
        raise OutputError(clash)
    umask = os.umask(0)
    os.umask(umask)
    temps = []
    try:
        for target, text in files:
            target = Path(target)
            folder = target.parent if str(target.parent) else Path(".")
            try:
                fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=folder)
            except OSError as exc:
                raise OutputError(f"{target}: cannot write: {exc.strerror or exc}") from None
            temps.append((tmp, target))
            try:
                # an ordinary file's mode (mkstemp makes 0o600): the replaced file's, else 0o666 & ~umask
                try:
                    mode = os.stat(target).st_mode & 0o7777
                except OSError:
                    mode = 0o666 & ~umask
                os.fchmod(fd, mode)
                with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
                    fh.write(text)
                    fh.flush()
                    os.fsync(fh.fileno())
            except OSError as exc:
                raise OutputError(f"{target}: cannot write: {exc.strerror or exc}") from None
        _replace_all(temps)
        temps = []
    finally:
        for tmp, _ in temps:
            try:
                os.unlink(tmp)
            except OSError:
                pass


def _replace_all(temps) -> None:
    """Rename every temporary file onto its target, all or nothing: an earlier file is kept as a
    hard link first, and if a later rename fails the ones already done are undone (earlier
    files restored, new ones removed) before the error is raised."""
    backups = []
    try:
        for _, target in temps:
            backup = None
            if os.path.lexists(target):
                backup = f"{target.parent / ('.' + target.name)}.{os.getpid()}.{len(backups)}.bak"
                try:
                    os.link(target, backup)
                except OSError:
                    backup = None  # no hard links here: that file cannot be restored
            backups.append(backup)
        for k, (tmp, target) in enumerate(temps):
            try:
                os.replace(tmp, target)
            except OSError as exc:
                for (_, done), backup in zip(temps[:k], backups[:k]):
                    try:
                        if backup is not None:
                            os.replace(backup, done)
                        else:
                            os.unlink(done)
                    except OSError:
                        pass
                raise OutputError(f"{target}: cannot write: {exc.strerror or exc}") from None
    finally:
        for backup in backups:
            if backup is not None:
                try:
                    os.unlink(backup)
                except OSError:
                    pass
