"""Safe YAML reading and writing for csynth input and mechanism files.

This module reads YAML with the **YAML 1.2 core schema** and nothing else.
PyYAML's own loaders implement YAML 1.1, and two things about them are a
poor fit for numerical input files:

* The YAML 1.1 resolver reads plain scalars unexpectedly: ``1e-3`` is a
  *string* (its float pattern needs a dot), while ``yes``, ``no``, ``on``
  and ``off`` are booleans, ``1:30`` is the sexagesimal integer 90,
  ``017`` is octal 15 and ``2001-12-14`` is a date.
* ``yaml.safe_load`` expands aliases into *shared references*, so a
  "billion laughs" document of nested aliases expands into a huge object
  graph, and one edited list silently changes another.

So the loader uses only PyYAML's parser (the libyaml C parser if it is
available, else the pure-Python one) and builds the Python objects itself
from the event stream with an explicit stack -- no PyYAML composer,
resolver or constructor is involved.  While it reads events it refuses:

* anchors and aliases (before anything is built, so an expansion bomb
  costs nothing);
* explicit tags of any kind (``!!python/object``, ``!foo``, ``!!str``,
  ``!``) -- nothing is ever constructed from a tag;
* more than one document, and an empty stream;
* nesting deeper than :data:`MAX_DEPTH` (checked on the event stream, so a
  100000-deep ``[[[[...`` fails at once instead of recursing);
* input longer than :data:`MAX_BYTES`, input that is not UTF-8, and
  non-printable characters such as NUL bytes;
* duplicate mapping keys, and mapping keys that are null, lists or dicts.

Plain scalars are resolved as the core schema says:

============  ===========================================================
``None``      ``null``, ``Null``, ``NULL``, ``~`` and the empty scalar
``bool``      ``true``, ``True``, ``TRUE``, ``false``, ``False``, ``FALSE``
``int``       ``[-+]?[0-9]+`` (so ``017`` is 17), ``0o[0-7]+``,
              ``0x[0-9a-fA-F]+``; of any size
``float``     ``[-+]?(\\.[0-9]+|[0-9]+(\\.[0-9]*)?)([eE][-+]?[0-9]+)?``,
              ``[-+]?\\.(inf|Inf|INF)``, ``\\.(nan|NaN|NAN)``; a literal
              that overflows (``1e400``) becomes ``inf``
``str``       everything else, e.g. ``yes``, ``1_000``, ``0b101``,
              ``2001-12-14``; quoted and block scalars are always strings
============  ===========================================================

Values that are read but are not sensible (``inf``, ``nan``, huge ints)
are left for the caller's validation to reject.

:func:`dump_yaml` writes the matching output: deterministic, block-style
mappings in insertion order, short lists of numbers in flow style, floats
written with ``repr`` so they read back exactly, strings quoted whenever
they would read back as something else (under this loader *or* a YAML 1.1
reader), and never an alias.

Every failure is a :class:`YamlLoadError` whose message is a single,
human-readable line without a file name; the caller adds ``"file: "``.
"""

from __future__ import annotations

import os
import sys
import re
from typing import Any

import yaml
from yaml.nodes import ScalarNode, SequenceNode

__all__ = [
    "MAX_BYTES",
    "MAX_DEPTH",
    "YamlLoadError",
    "dump_yaml",
    "load_yaml_bytes",
    "load_yaml_file",
]

#: Largest input, in bytes, that :func:`load_yaml_bytes` accepts by default.
MAX_BYTES = 1_000_000

#: Deepest nesting of lists and mappings (the root container is depth 1).
MAX_DEPTH = 64

# The parser only: the C one when PyYAML was built with libyaml.  Tests
# may swap it for ``yaml.SafeLoader`` to exercise the pure-Python parser.
_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class YamlLoadError(ValueError):
    """The input is not YAML this project accepts.

    The message is one human-readable line, with a line and column where
    one is known, and without a file name (the caller prefixes it).
    """


# --------------------------------------------------------------------------
# Core-schema resolution of plain scalars
# --------------------------------------------------------------------------

_TAG_NULL = "tag:yaml.org,2002:null"
_TAG_BOOL = "tag:yaml.org,2002:bool"
_TAG_INT = "tag:yaml.org,2002:int"
_TAG_FLOAT = "tag:yaml.org,2002:float"
_TAG_STR = "tag:yaml.org,2002:str"
_TAG_SEQ = "tag:yaml.org,2002:seq"
_TAG_MAP = "tag:yaml.org,2002:map"

_NULL_RE = re.compile(r"null|Null|NULL|~|")
_BOOL_RE = re.compile(r"true|True|TRUE|false|False|FALSE")
_INT_DEC_RE = re.compile(r"[-+]?[0-9]+")
_INT_OCT_RE = re.compile(r"0o[0-7]+")
_INT_HEX_RE = re.compile(r"0x[0-9a-fA-F]+")
_FLOAT_RE = re.compile(r"[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?")
_INF_RE = re.compile(r"[-+]?\.(inf|Inf|INF)")
_NAN_RE = re.compile(r"\.(nan|NaN|NAN)")

# Characters YAML allows in a stream (the libyaml / PyYAML reader's set).
_NONPRINTABLE_RE = re.compile(
    "[^\t\n\r\x20-\x7e\x85\xa0-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]"
)


def _core_tag(value: str) -> str:
    """Return the core-schema tag of the plain scalar ``value``."""
    if _NULL_RE.fullmatch(value):
        return _TAG_NULL
    if _BOOL_RE.fullmatch(value):
        return _TAG_BOOL
    if (
        _INT_DEC_RE.fullmatch(value)
        or _INT_OCT_RE.fullmatch(value)
        or _INT_HEX_RE.fullmatch(value)
    ):
        return _TAG_INT
    if (
        _FLOAT_RE.fullmatch(value)
        or _INF_RE.fullmatch(value)
        or _NAN_RE.fullmatch(value)
    ):
        return _TAG_FLOAT
    return _TAG_STR


def _plain_value(value: str, mark) -> object:
    """Convert the plain scalar ``value`` to a Python object (core schema).

    Parameters
    ----------
    value : str
        The scalar's text, as the parser delivered it.
    mark : yaml.Mark
        Where the scalar starts, for error messages.

    Raises
    ------
    YamlLoadError
        A decimal integer has more digits than Python will convert
        (``sys.get_int_max_str_digits``).
    """
    tag = _core_tag(value)
    if tag == _TAG_STR:
        return value
    if tag == _TAG_NULL:
        return None
    if tag == _TAG_BOOL:
        return value[0] in "tT"
    if tag == _TAG_INT:
        if value.startswith("0o"):
            return int(value[2:], 8)
        if value.startswith("0x"):
            return int(value[2:], 16)
        try:
            return int(value, 10)
        except ValueError:
            raise YamlLoadError(
                f"integer with {len(value)} digits is too long to read "
                f"at {_where(mark)}"
            ) from None
    # Float: inf / nan spellings first, else Python's own parser (which
    # accepts every form the core-schema pattern does and overflows to inf).
    lowered = value.lower()
    if lowered.endswith(".inf"):
        return float("-inf") if value.startswith("-") else float("inf")
    if lowered == ".nan":
        return float("nan")
    number = float(value)
    if number == 0.0 and any(c in "123456789" for c in lowered.split("e")[0]):
        return Underflow(value)  # a non-zero literal that rounds to zero: the schema refuses it
    return number


class Underflow(float):
    """A float literal whose value is not zero but rounds to 0.0 (e.g. ``1e-400``): it reads as
    0.0 but remembers its text, so that a schema can refuse it instead of silently using 0."""

    def __new__(cls, text: str):
        self = super().__new__(cls, 0.0 if not text.startswith("-") else -0.0)
        self.text = text
        return self


# --------------------------------------------------------------------------
# Loading
# --------------------------------------------------------------------------


def _where(mark) -> str:
    """Format a PyYAML mark (0-based) as ``"line L, column C"`` (1-based)."""
    return f"line {mark.line + 1}, column {mark.column + 1}"


def _one_line(text: str) -> str:
    """Collapse whitespace (including newlines) so ``text`` is one line."""
    return " ".join(str(text).split())


def _show(value: object, limit: int = 60) -> str:
    """``repr`` of a value for a message, shortened to about ``limit`` chars."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _show_tag(tag: str) -> str:
    """Write a resolved tag the way it was most likely spelled."""
    if tag.startswith("tag:yaml.org,2002:"):
        tag = "!!" + tag[len("tag:yaml.org,2002:") :]
    return _show(tag)


def _yaml_error_message(exc: yaml.YAMLError) -> str:
    """One-line message for an error raised by PyYAML's parser."""
    if isinstance(exc, yaml.MarkedYAMLError):
        problem = exc.problem or exc.context or "invalid YAML"
        mark = exc.problem_mark or exc.context_mark
        if mark is not None:
            return f"YAML error at {_where(mark)}: {_one_line(problem)}"
        return f"YAML error: {_one_line(problem)}"
    return f"YAML error: {_one_line(exc)}"


def _decode(data: bytes) -> str:
    """Decode UTF-8 strictly and refuse non-printable characters.

    Raises
    ------
    YamlLoadError
        The bytes are not UTF-8, or the text contains a character YAML
        does not allow in a stream (NUL and other control characters).
    """
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise YamlLoadError(
            f"not UTF-8 text (invalid byte 0x{data[exc.start]:02x} "
            f"at byte offset {exc.start})"
        ) from None
    if text.startswith("\ufeff"):
        text = text[1:]
    bad = _NONPRINTABLE_RE.search(text)
    if bad is not None:
        pos = bad.start()
        line = text.count("\n", 0, pos) + 1
        column = pos - text.rfind("\n", 0, pos)
        raise YamlLoadError(
            f"binary content: non-printable character U+{ord(bad.group()):04X} "
            f"at line {line}, column {column}"
        )
    return text


class _Mapping:
    """A mapping under construction: the dict and the key awaiting a value."""

    __slots__ = ("items", "key", "has_key")

    def __init__(self) -> None:
        self.items: dict = {}
        self.key: object = None
        self.has_key = False


def _build(text: str) -> object:
    """Build the single document of ``text`` from PyYAML parser events.

    The tree is built with an explicit stack, checking depth, anchors,
    aliases, tags, keys and the number of documents as events arrive.
    """
    stack: list = []  # of list | _Mapping
    documents = 0
    root: object = None
    have_root = False

    def add(value: object, event) -> None:
        """Attach a finished value to the innermost open container."""
        nonlocal root, have_root
        if not stack:
            root, have_root = value, True
            return
        top = stack[-1]
        if isinstance(top, list):
            top.append(value)
        elif not top.has_key:
            # ``value`` is a key: only scalars reach here (containers are
            # refused when they start), so it is hashable.
            if value is None:
                raise YamlLoadError(
                    f"null mapping key at {_where(event.start_mark)}"
                )
            if value in top.items:
                raise YamlLoadError(
                    f"duplicate key {_show(value)} at {_where(event.start_mark)}"
                )
            top.key, top.has_key = value, True
        else:
            top.items[top.key] = value
            top.key, top.has_key = None, False

    events = yaml.parse(text, Loader=_LOADER)
    try:
        for event in events:
            if isinstance(event, yaml.AliasEvent):
                raise YamlLoadError(
                    f"alias {_show('*' + str(event.anchor))} is not allowed "
                    f"(anchors and aliases are not supported) "
                    f"at {_where(event.start_mark)}"
                )
            if isinstance(event, yaml.NodeEvent):
                if event.anchor is not None:
                    raise YamlLoadError(
                        f"anchor {_show('&' + str(event.anchor))} is not allowed "
                        f"(anchors and aliases are not supported) "
                        f"at {_where(event.start_mark)}"
                    )
                if event.tag is not None:
                    raise YamlLoadError(
                        f"explicit tag {_show_tag(event.tag)} is not allowed "
                        f"at {_where(event.start_mark)}"
                    )

            if isinstance(event, yaml.ScalarEvent):
                if event.style:  # quoted or block scalar
                    add(event.value, event)
                else:
                    add(_plain_value(event.value, event.start_mark), event)
            elif isinstance(event, yaml.CollectionStartEvent):
                if stack and isinstance(stack[-1], _Mapping) and not stack[-1].has_key:
                    raise YamlLoadError(
                        "mapping keys must be scalars, not lists or mappings, "
                        f"at {_where(event.start_mark)}"
                    )
                if len(stack) >= MAX_DEPTH:
                    raise YamlLoadError(
                        f"nesting deeper than {MAX_DEPTH} levels "
                        f"at {_where(event.start_mark)}"
                    )
                is_seq = isinstance(event, yaml.SequenceStartEvent)
                stack.append([] if is_seq else _Mapping())
            elif isinstance(event, yaml.CollectionEndEvent):
                top = stack.pop()
                add(top if isinstance(top, list) else top.items, event)
            elif isinstance(event, yaml.DocumentStartEvent):
                documents += 1
                if documents > 1:
                    raise YamlLoadError(
                        "more than one document (a second '---') "
                        f"at {_where(event.start_mark)}"
                    )
    except yaml.YAMLError as exc:
        raise YamlLoadError(_yaml_error_message(exc)) from None
    finally:
        events.close()

    if not have_root:
        raise YamlLoadError("empty document")
    return root


def load_yaml_bytes(data: bytes, *, max_bytes: int = MAX_BYTES) -> object:
    """Read one YAML document from bytes with the core schema.

    Parameters
    ----------
    data : bytes
        UTF-8 encoded YAML text (a leading byte-order mark is allowed).
    max_bytes : int, optional
        Refuse input longer than this many bytes (default :data:`MAX_BYTES`).

    Returns
    -------
    object
        The document's root: a dict, list, str, int, float, bool or None,
        with dicts and lists nested inside.  The caller validates it.

    Raises
    ------
    YamlLoadError
        For any input that is too large, not UTF-8, binary, not valid YAML,
        or uses a refused feature (see the module docstring).

    Examples
    --------
    >>> load_yaml_bytes(b"k: [017, 1e-3, yes, 0x1F, ~]")
    {'k': [17, 0.001, 'yes', 31, None]}
    """
    if not isinstance(data, (bytes, bytearray, memoryview)):
        raise TypeError(f"expected bytes, got {type(data).__name__}")
    if len(data) > max_bytes:
        raise YamlLoadError(
            f"input too large: {len(data)} bytes (the limit is {max_bytes})"
        )
    return _build(_decode(bytes(data)))


def load_yaml_file(path: str | os.PathLike, *, max_bytes: int = MAX_BYTES) -> object:
    """Read one YAML document from a file; see :func:`load_yaml_bytes`.

    Parameters
    ----------
    path : str or os.PathLike
        The file to read; ``-`` reads standard input.
    max_bytes : int, optional
        Refuse files longer than this many bytes (default :data:`MAX_BYTES`).
        At most ``max_bytes + 1`` bytes are ever read.

    Raises
    ------
    YamlLoadError
        ``"cannot read file: <reason>"`` when the file cannot be read, and
        everything :func:`load_yaml_bytes` raises.
    """
    try:
        if str(path) == "-":  # standard input, the way to stream a file
            data = sys.stdin.buffer.read(max_bytes + 1)
        else:
            with open(path, "rb") as handle:
                data = handle.read(max_bytes + 1)
    except OSError as exc:
        raise YamlLoadError(
            f"cannot read file: {_one_line(exc.strerror or exc)}"
        ) from None
    if len(data) > max_bytes:
        raise YamlLoadError(
            f"file too large: more than {max_bytes} bytes"
        )
    return load_yaml_bytes(data, max_bytes=max_bytes)


# --------------------------------------------------------------------------
# Dumping
# --------------------------------------------------------------------------

#: Lists of at most this many numbers are written in flow style.
_FLOW_MAX_ITEMS = 16

_YAML11_RESOLVER = yaml.resolver.Resolver()
_UNICODE_BREAKS_RE = re.compile("[\x85\u2028\u2029]")


class _DumpResolver(yaml.resolver.BaseResolver):
    """Tell the serializer which plain scalars need quoting.

    A string is written plain only if it reads back as a string both under
    the core schema (this module's loader) and under YAML 1.1 (other
    tools), so ``'1e-3'``, ``'yes'``, ``'017'``, ``''`` and ``'null'`` are
    quoted.
    """

    def resolve(self, kind, value, implicit):
        if kind is ScalarNode:
            if not implicit[0]:
                return _TAG_STR
            tag = _core_tag(value)
            if tag == _TAG_STR:
                other = _YAML11_RESOLVER.resolve(ScalarNode, value, (True, False))
                if other != _TAG_STR:
                    return other
            return tag
        if kind is SequenceNode:
            return _TAG_SEQ
        return _TAG_MAP


class _Representer(yaml.representer.BaseRepresenter):
    """Represent plain Python data; lists of numbers go in flow style."""

    def ignore_aliases(self, data):
        return True

    def represent_none(self, data):
        return self.represent_scalar(_TAG_NULL, "null")

    def represent_bool(self, data):
        return self.represent_scalar(_TAG_BOOL, "true" if data else "false")

    def represent_int(self, data):
        return self.represent_scalar(_TAG_INT, str(data))

    def represent_float(self, data):
        if data != data:
            text = ".nan"
        elif data == float("inf"):
            text = ".inf"
        elif data == float("-inf"):
            text = "-.inf"
        else:
            # repr is the shortest text that reads back to the same float,
            # and always matches the core-schema float pattern
            # ('1e-05', '1e+16', '5e-324', '-0.0', '0.1').
            text = _float_text(float(data))
        return self.represent_scalar(_TAG_FLOAT, text)

    def represent_str(self, data):
        # PyYAML's emitter writes NEL, LS and PS raw inside single quotes,
        # where a reader folds NEL into a space; double quotes escape them.
        style = '"' if _UNICODE_BREAKS_RE.search(data) else None
        return self.represent_scalar(_TAG_STR, data, style=style)

    def represent_list(self, data):
        flow = 0 < len(data) <= _FLOW_MAX_ITEMS and all(
            type(item) in (int, float) for item in data
        )
        return self.represent_sequence(_TAG_SEQ, data, flow_style=flow)

    def represent_dict(self, data):
        return self.represent_mapping(_TAG_MAP, data, flow_style=False)


_Representer.add_representer(type(None), _Representer.represent_none)
_Representer.add_representer(bool, _Representer.represent_bool)
_Representer.add_representer(int, _Representer.represent_int)
_Representer.add_representer(float, _Representer.represent_float)
_Representer.add_representer(str, _Representer.represent_str)
_Representer.add_representer(list, _Representer.represent_list)
_Representer.add_representer(dict, _Representer.represent_dict)


class _Dumper(
    yaml.emitter.Emitter,
    yaml.serializer.Serializer,
    _Representer,
    _DumpResolver,
):
    """Pure-Python emitter (same output everywhere) with our rules."""

    def __init__(self, stream, **kwds):
        yaml.emitter.Emitter.__init__(
            self,
            stream,
            canonical=False,
            indent=2,
            width=80,
            allow_unicode=True,
            line_break="\n",
        )
        yaml.serializer.Serializer.__init__(
            self, encoding=None, explicit_start=False, explicit_end=False
        )
        _Representer.__init__(self, default_flow_style=False, sort_keys=False)
        _DumpResolver.__init__(self)


def _plain_data(obj: object, depth: int = 0) -> object:
    """Copy ``obj`` as plain dict/list/str/int/float/bool/None data.

    Tuples become lists, and objects with a ``tolist`` method (NumPy arrays
    and scalars) are converted with it.  Nesting is limited to
    :data:`MAX_DEPTH`, which also stops reference cycles, so everything
    written can be read back by :func:`load_yaml_bytes`.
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
            raise ValueError(
                f"cannot write YAML nested deeper than {MAX_DEPTH} levels "
                "(or a reference cycle)"
            )
        if isinstance(obj, dict):
            out: dict = {}
            for key, value in obj.items():
                plain_key = _plain_data(key, MAX_DEPTH)  # keys: scalars only
                if plain_key is None:
                    raise ValueError("cannot write YAML with a None mapping key")
                if plain_key in out:
                    raise ValueError(f"duplicate key {_show(plain_key)}")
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
        rows), floats written with ``repr`` (with a ``.`` before an exponent), strings quoted where they would
        otherwise read back as another type, unicode written as is, no
        anchors or aliases, no line folding.  ``load_yaml_bytes(dump_yaml(x).encode()) == x``.
        Mappings and lists are laid out by a small emitter of this module (PyYAML's emitter
        spends ~50 µs per node); whether a string may be written plain is PyYAML's own analysis
        plus both resolvers, and strings that may not are written double-quoted with escapes.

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
    if not isinstance(data, (dict, list)):
        return yaml.dump(data, Dumper=_Dumper)  # scalar roots (with PyYAML's "..." end marker)
    text = _inline(data)
    if text is not None:
        return text + "\n"
    lines: list[str] = []
    _emit(data, lines, "", "")
    return "\n".join(lines) + "\n"


class _ScalarAnalysis(yaml.emitter.Emitter):
    """Only for :meth:`analyze_scalar` (no stream)."""

    def __init__(self):  # noqa: D107 - only what analyze_scalar reads
        self.allow_unicode = True


_ANALYSIS = _ScalarAnalysis()
_STR_RESOLVER = _DumpResolver()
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
    if text and _STR_RESOLVER.resolve(ScalarNode, text, (True, False)) == _TAG_STR:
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
