"""The names of the files a command writes beside its input or output: a mechanism file's stem
(its diagram and refit take it) and design k's name (``--designs``)."""
from __future__ import annotations

from pathlib import Path

__all__ = ["stem_of", "numbered"]


def stem_of(name: str) -> str:
    """A mechanism file's name without ``.mechanism.yaml`` / ``.yaml`` / ``.yml`` (other names as they
    are): the stem its diagram takes.

    >>> stem_of("a.mechanism.yaml"), stem_of("b.yml"), stem_of("c.txt")
    ('a', 'b', 'c.txt')
    """
    for suffix in (".mechanism.yaml", ".yaml", ".yml"):
        if name.endswith(suffix):
            return name[: -len(suffix)]
    return name


def numbered(path: Path, k: int) -> Path:
    """``name.mechanism.yaml`` -> ``name-k.mechanism.yaml`` (design k of --designs).

    >>> numbered(Path("out/a.mechanism.yaml"), 2).as_posix(), numbered(Path("a.svg"), 3).as_posix()
    ('out/a-2.mechanism.yaml', 'a-3.svg')
    """
    name = path.name
    for suffix in (".mechanism.yaml", ".yaml", ".yml", ".svg"):
        if name.endswith(suffix):
            return path.with_name(f"{name[: -len(suffix)]}-{k}{suffix}")
    return path.with_name(f"{name}-{k}")
