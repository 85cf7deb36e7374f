"""``csynth batch``, before anything runs: the specs an argument list names, the files each writes,
and the checks that make a batch a usage error (exit 2, nothing written)."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["SUFFIXES", "MECHANISM_SUFFIX", "UsageError", "collect", "outputs_of", "plan", "not_regular"]

SUFFIXES = (".yaml", ".yml")
MECHANISM_SUFFIX = ".mechanism.yaml"  # csynth's own outputs in an input folder are not specs


def collect(inputs, out: Path, exclude=()):
    """The specs an argument list names, with their output stems.

    A file gives its stem, a folder every ``*.yaml`` / ``*.yml`` below it (sorted) with its path
    relative to the folder.  Hidden files and folders (``.git``, ``.github``, ``.venv``) and the
    output folder itself are not searched, nor files whose path relative to the folder, or whose
    name, matches an ``exclude`` glob (``--exclude``).

    Parameters
    ----------
    inputs : sequence of str or Path
    out : Path
        The output folder.
    exclude : sequence of str

    Returns
    -------
    list of (Path, Path)
        ``(spec path, output stem)``.

    Raises
    ------
    UsageError
        A path that is not a regular file or folder, or one spec reached by two arguments.
    FileNotFoundError
        A path that does not exist.
    """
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
    """The files batch writes for one spec: the mechanism file, then the diagram.

    Parameters
    ----------
    out : Path
    stem : Path
        The spec's output stem (relative to ``out``).
    no_svg : bool

    Returns
    -------
    list of Path

    Examples
    --------
    >>> [p.as_posix() for p in outputs_of(Path("out"), Path("sub/a"), no_svg=False)]
    ['out/sub/a.mechanism.yaml', 'out/sub/a.svg']
    >>> len(outputs_of(Path("out"), Path("a"), no_svg=True))
    1
    """
    return [out / f"{stem}.mechanism.yaml"] + ([] if no_svg else [out / f"{stem}.svg"])


class UsageError(Exception):
    """The batch cannot start (exit 2); raised before anything is written."""


def plan(inputs, out: Path, no_svg: bool, report, junit, exclude=()):
    """The specs and their output stems, after the checks that make a batch a usage error.

    Every file written must be distinct from every other and from every input; the reports must
    be files, not the output folder or one above it.  The output folders are created (and removed
    again on failure).

    Parameters
    ----------
    inputs : sequence of str or Path
    out : Path
    no_svg : bool
    report, junit : Path or None
    exclude : sequence of str

    Returns
    -------
    list of (Path, Path)
        As :func:`collect`.

    Raises
    ------
    UsageError
        Exit 2, before anything is written.
    """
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


def not_regular(path) -> str | None:
    """What a path that exists but is not a regular file is, found with ``stat`` (which never opens it).

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    str or None
        ``"a FIFO"``, ``"a socket"``, ``"a character device"`` …; None for a regular file or a path
        that cannot be stat'ed (reading it then gives the error).

    Examples
    --------
    >>> not_regular("/"), not_regular("/no/such/path") is None
    ('a folder', True)
    """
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
