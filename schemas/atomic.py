"""Writing files atomically: every output goes to a hidden temporary beside it and is renamed over
the target, all of a command's files or none; stale temporaries of writers that are gone are
removed; an output that is not a regular file (a FIFO, a device) is written to directly."""
from __future__ import annotations

import os
import re
import stat
import tempfile
from pathlib import Path

from compliance_synth.errors import CsynthError

__all__ = ["OutputError", "same_file", "write_atomically", "existing_mode"]


class OutputError(CsynthError):
    """An output could not be written (exit 2)."""

    exit_code = 2


def same_file(paths, what="each output needs its own path") -> str | None:
    """The message for the first path that names the same file as an earlier one.

    Parameters
    ----------
    paths : iterable of str or Path
    what : str
        The end of the message.

    Returns
    -------
    str or None
        ``"<path>: the same file as <earlier>: <what>"`` (realpath: ``./x``, ``d/../x`` and
        symlinks are the same file), or None when all are distinct.

    Examples
    --------
    >>> same_file(["out/a.yaml", "out/../out/a.yaml"])
    'out/../out/a.yaml: the same file as out/a.yaml: each output needs its own path'
    >>> same_file(["a.yaml", "b.yaml"]) is None
    True
    """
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
    A symlink is written through (its target replaced atomically in the target's folder, the link
    kept); an existing path that is not a regular file (a FIFO, a device, ``/dev/stdout``) is
    written to directly, never renamed over; an existing folder is an :class:`OutputError`.

    Nothing is replaced unless every temporary file was written completely, and the renames are
    all or nothing (:func:`_replace_all`): an earlier file of the same name stays intact when
    anything fails.

    Parameters
    ----------
    files : dict or iterable of (path, str)
        The paths and their texts.

    Returns
    -------
    None

    Raises
    ------
    OutputError
        Two paths naming one file, a folder, or a write that failed (naming the path).
    """
    files = list(files.items()) if isinstance(files, dict) else list(files)
    clash = same_file([target for target, _ in files])
    if clash:
        raise OutputError(clash)
    regular, direct = [], []
    for target, text in files:
        target = Path(target)
        mode = existing_mode(target)
        if mode is not None and stat.S_ISDIR(mode):
            raise OutputError(f"{target}: cannot write: is a folder, not a file")
        if mode is not None and not stat.S_ISREG(mode):
            direct.append((target, text))  # a FIFO, a device, /dev/stdout: written to directly, never renamed over
            continue
        # a symlink is written through: its target is replaced (in the target's folder), the link stays
        regular.append((Path(os.path.realpath(target)) if target.is_symlink() else target, text))
    umask = os.umask(0)
    os.umask(umask)
    temps = []
    try:
        for target, text in direct:
            _write_directly(target, text)
        for target, text in regular:
            target = Path(target)
            folder = target.parent if str(target.parent) else Path(".")
            _remove_stale_temporaries(folder)
            try:
                fd, tmp = tempfile.mkstemp(prefix=_hidden_prefix(folder, target.name, 8 + len(".tmp")),
                                           suffix=".tmp", dir=folder)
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
                binary = isinstance(text, bytes)  # a PNG or PDF diagram
                with (os.fdopen(fd, "wb") if binary else os.fdopen(fd, "w", encoding="utf-8", newline="\n")) as fh:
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


def existing_mode(target) -> int | None:
    """The mode of what an output path names now, symlinks followed (``os.stat``: never opened).

    Parameters
    ----------
    target : str or Path

    Returns
    -------
    int or None
        ``st_mode``; None when nothing is there yet (a dangling symlink included: its target is
        created).

    Raises
    ------
    OutputError
        The path cannot be written whatever the text: a symlink loop, a name beyond the file
        system's limit, a component that is not a folder, no permission to look.

    Examples
    --------
    >>> existing_mode("/no/such/file") is None
    True
    """
    try:
        return os.stat(target).st_mode
    except FileNotFoundError:
        return None
    except OSError as exc:
        raise OutputError(f"{target}: cannot write: {exc.strerror or exc}") from None


# Temporary and backup files are hidden names in the target's folder that carry their writer:
# ``.NAME.<pid>.<host>.<random>.tmp`` and ``.NAME.<pid>.<host>.<k>.bak``, where <host> is 8 hex
# digits of a hash of the host name.  A name near the file system's limit (NAME_MAX, 255 bytes)
# is shortened (``.NAME-PREFIX~.<pid>.<host>.…``) so that any name the folder accepts can be written.
# A later write into the folder removes the ones whose writer (same host, that pid) no longer runs:
# what a SIGKILL left behind; a live writer's are never touched.
_STALE = re.compile(r"\A\..*\.(\d+)\.([0-9a-f]{8})\.[a-z0-9_]+\.(?:tmp|bak)\Z", re.DOTALL)
_cleaned = set()  # folders already searched for stale temporaries by this process


def _host_tag() -> str:
    import hashlib
    import socket

    return hashlib.sha256(socket.gethostname().encode("utf-8", "surrogateescape")).hexdigest()[:8]


def _hidden_prefix(folder, name: str, tail: int) -> str:
    """``.NAME.<pid>.<host>.`` for a hidden file in ``folder`` whose name continues with ``tail``
    more bytes; NAME is cut (and marked ``~``) when the whole would exceed the folder's NAME_MAX."""
    try:
        limit = os.pathconf(folder if str(folder) else ".", "PC_NAME_MAX")
    except (OSError, ValueError):
        limit = 255
    limit = min(limit if limit and limit > 0 else 255, 255)
    writer = f".{os.getpid()}.{_host_tag()}."
    encoded = os.fsencode(name)
    room = limit - 1 - len(writer) - tail
    if len(encoded) > room:
        name = os.fsdecode(encoded[:max(room - 1, 1)]) + "~"  # bytes as the file system sees them
    return f".{name}{writer}"


def _writer_gone(pid: int) -> bool:
    if pid == os.getpid():
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    except (PermissionError, OSError):
        return False  # exists (another user's) or cannot tell: keep it
    return False


def _remove_stale_temporaries(folder) -> None:
    """Remove csynth's temporary and backup files in ``folder`` whose writer process no longer runs
    on this host (left by a SIGKILL); once per folder and process, never failing the write."""
    key = os.path.realpath(folder if str(folder) else ".")
    if key in _cleaned:
        return
    _cleaned.add(key)
    host = _host_tag()
    try:
        entries = list(os.scandir(key))
    except OSError:
        return
    for entry in entries:
        m = _STALE.match(entry.name)
        if not m or m.group(2) != host:
            continue
        try:
            if entry.is_file(follow_symlinks=False) and _writer_gone(int(m.group(1))):
                os.unlink(entry.path)
        except (OSError, ValueError):
            pass


def _write_directly(target: Path, text: str) -> None:
    """Write to an existing file that is not a regular one (a FIFO, a device) by opening it."""
    try:
        with (open(target, "wb") if isinstance(text, bytes) else open(target, "w", encoding="utf-8", newline="\n")) as fh:
            fh.write(text)
    except OSError as exc:
        raise OutputError(f"{target}: cannot write: {exc.strerror or exc}") from None


def _replace_all(temps) -> None:
    """Rename every temporary file onto its target, all or nothing: an earlier file is kept as a
    hard link first, and if a later rename fails the ones already done are undone (earlier
    files restored, new ones removed) before the error is raised."""
    backups = []
    try:
        for _, target in temps:
            backup = None
            if os.path.lexists(target):
                prefix = _hidden_prefix(target.parent, target.name, len(f"{len(backups)}.bak"))
                backup = str(target.parent / f"{prefix}{len(backups)}.bak")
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
