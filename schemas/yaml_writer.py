"""Deterministic YAML writing for csynth mechanism files (reading: :mod:`.yaml_loader`).

:func:`dump_yaml` writes what :func:`~.yaml_loader.load_yaml_bytes` reads back exactly:
block-style mappings in insertion order, short lists of numbers in flow style, floats as the
shortest text that reads back to the same float (with a ``.`` before an exponent, so that YAML 1.1
readers such as ``yaml.safe_load`` read a float too), strings quoted whenever they would read back
as something else under the YAML 1.2 core schema *or* YAML 1.1, and never an alias.

The layout is a small emitter of this module (PyYAML's emitter spends ~50 µs per node, and the
mechanism files are written for every spec); whether a string may be written plain is decided by
PyYAML's own scalar analysis and both resolvers, and strings that may not are double-quoted with
escapes.
"""

from __future__ import annotations

from typing import Any

import yaml
from yaml.nodes import ScalarNode

from .yaml_loader import MAX_DEPTH, TAG_STR, CoreResolver, shown

__all__ = ["dump_yaml"]

#: Lists of at most this many numbers are written in flow style.
_FLOW_MAX_ITEMS = 16


def _plain_data(obj: object, depth: int = 0) -> object:
    """Copy ``obj`` as plain dict/list/str/int/float/bool/None data.

    Tuples become lists, and objects with a ``tolist`` method (NumPy arrays
    and scalars) are converted with it.  Nesting is limited to
    :data:`MAX_DEPTH`, which also stops reference cycles, so everything
    written can be read back by :func:`~.yaml_loader.load_yaml_bytes`.
    """
    if obj is None or type(obj) in (bool, int, float, str):
        return obj
    if isinstance(obj, (bool, int, float, str)):  # subclasses, e.g. IntEnum
        if isinstance(obj, str):
            return str.__str__(obj)  # the text, not an Enum's __str__
        for base in (bool, int, float):
            if isinstance(obj, base):
                return base(obj)
    if hasattr(obj, "tolist") and not isinstance(obj, (dict, list, tuple)):
        return _plain_data(obj.tolist(), depth)
    if isinstance(obj, (dict, list, tuple)):
        if depth >= MAX_DEPTH:
            raise ValueError(f"cannot write YAML nested deeper than {MAX_DEPTH} levels "
                             "(or a reference cycle)")
        if isinstance(obj, dict):
            out: dict = {}
            for key, value in obj.items():
                plain_key = _plain_data(key, MAX_DEPTH)  # keys: scalars only
                if plain_key is None:
                    raise ValueError("cannot write YAML with a None mapping key")
                if plain_key in out:
                    raise ValueError(f"duplicate key {shown(plain_key)}")
                out[plain_key] = _plain_data(value, depth + 1)
            return out
        return [_plain_data(item, depth + 1) for item in obj]
    raise TypeError(f"cannot write {type(obj).__name__} objects as YAML")


def _float_text(value: float) -> str:
    """The shortest text that reads back to ``value``, in a form YAML 1.1 and 1.2 loaders both
    read as a float: always a ``.`` and a signed exponent (``1.0e-09``; PyYAML's YAML 1.1 resolver
    reads ``repr``'s ``1e-09`` as a string)."""
    text = repr(value)
    mantissa, e, exponent = text.partition("e")
    if e and "." not in mantissa:
        text = f"{mantissa}.0e{exponent}"
    return text


def dump_yaml(obj: Any) -> str:
    """Write ``obj`` as deterministic YAML text.

    Parameters
    ----------
    obj : object
        Nested dicts and lists (tuples, NumPy arrays and scalars are
        converted) of str, int, float, bool and None.

    Returns
    -------
    str
        YAML text: mappings in block style and insertion order, lists of up
        to 16 numbers in flow style (so a matrix is a block list of flow
        rows), floats written with ``repr`` (with a ``.`` before an exponent), strings quoted where
        they would otherwise read back as another type, unicode written as is, no anchors or
        aliases, no line folding.  ``load_yaml_bytes(dump_yaml(x).encode()) == x``.

    Raises
    ------
    TypeError
        ``obj`` contains an object of another type.
    ValueError
        ``obj`` is nested deeper than :data:`MAX_DEPTH`, contains a
        reference cycle, or has a None (or, after conversion, duplicate)
        mapping key.

    Examples
    --------
    >>> print(dump_yaml({"name": "yes", "k": [[1.0, 1e-05], [0.5, 2]]}), end="")
    name: "yes"
    k:
    - [1.0, 1.0e-05]
    - [0.5, 2]
    """
    data = _plain_data(obj)
    text = _inline(data)
    if text is not None:  # a scalar, an empty container or a short list of numbers
        return text + "\n"
    lines: list[str] = []
    _emit(data, lines, "", "")
    return "\n".join(lines) + "\n"


class _ScalarAnalysis(yaml.emitter.Emitter):
    """Only for :meth:`analyze_scalar` (no stream)."""

    def __init__(self):  # noqa: D107 - only what analyze_scalar reads
        self.allow_unicode = True


_ANALYSIS = _ScalarAnalysis()
_CORE = CoreResolver()
_YAML11 = yaml.resolver.Resolver()
_ESCAPES = {"\0": "\\0", "\a": "\\a", "\b": "\\b", "\t": "\\t", "\n": "\\n", "\v": "\\v",
            "\f": "\\f", "\r": "\\r", "\x1b": "\\e", '"': '\\"', "\\": "\\\\",
            "\x85": "\\N", "\u2028": "\\L", "\u2029": "\\P"}


def _printable(ch: str) -> bool:
    o = ord(ch)
    return (0x20 <= o <= 0x7E or o == 0x85 or 0xA0 <= o <= 0xD7FF or 0xE000 <= o <= 0xFFFD
            or 0x10000 <= o <= 0x10FFFF) and o != 0xFEFF


def _quoted(text: str) -> str:
    out = []
    for ch in text:
        if ch in _ESCAPES:
            out.append(_ESCAPES[ch])
        elif _printable(ch):
            out.append(ch)
        elif ord(ch) <= 0xFF:
            out.append(f"\\x{ord(ch):02X}")
        elif ord(ch) <= 0xFFFF:
            out.append(f"\\u{ord(ch):04X}")
        else:
            out.append(f"\\U{ord(ch):08X}")
    return '"' + "".join(out) + '"'


def _reads_as_str(text: str) -> bool:
    """Whether the plain scalar ``text`` reads as a string under YAML 1.2 core and YAML 1.1."""
    implicit = (True, False)
    return (_CORE.resolve(ScalarNode, text, implicit) == TAG_STR
            and _YAML11.resolve(ScalarNode, text, implicit) == TAG_STR)


def _scalar(value, key: bool = False) -> str:
    if value is None:
        return "null"
    if value is True or value is False:
        return "true" if value else "false"
    if type(value) is int:
        return str(value)
    if type(value) is float:
        if value != value:
            return ".nan"
        if value in (float("inf"), float("-inf")):
            return ".inf" if value > 0 else "-.inf"
        return _float_text(value)
    text = value
    if text and _reads_as_str(text):
        analysis = _ANALYSIS.analyze_scalar(text)
        if analysis.allow_block_plain and not analysis.multiline and not (key and len(text) > 128):
            return text
    return _quoted(text)


def _inline(value) -> str | None:
    """The one-line text of a scalar, an empty container or a short list of numbers; else None."""
    if isinstance(value, dict):
        return None if value else "{}"
    if isinstance(value, list):
        if not value:
            return "[]"
        if len(value) <= _FLOW_MAX_ITEMS and all(type(x) in (int, float) for x in value):
            return "[" + ", ".join(_scalar(x) for x in value) + "]"
        return None
    return _scalar(value)


def _emit(data, lines: list, first: str, indent: str) -> None:
    """Block-style lines of a non-empty container; ``first`` prefixes the first line (a list
    item's dash), ``indent`` the others."""
    if isinstance(data, dict):
        prefix = first
        for key, value in data.items():
            head = prefix + _scalar(key, key=True) + ":"
            prefix = indent
            text = _inline(value)
            if text is not None:
                lines.append(head + " " + text)
            elif isinstance(value, dict):
                lines.append(head)
                _emit(value, lines, indent + "  ", indent + "  ")
            else:  # a block list: its dashes at the key's indentation
                lines.append(head)
                _emit(value, lines, indent, indent)
        return
    prefix = first
    for item in data:
        text = _inline(item)
        if text is not None:
            lines.append(prefix + "- " + text)
        else:
            _emit(item, lines, prefix + "- ", indent + "  ")
        prefix = indent
