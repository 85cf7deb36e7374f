"""Safe YAML reading for csynth input and mechanism files (writing: :mod:`.yaml_writer`).

Files are read with the **YAML 1.2 core schema** on PyYAML's own machinery: its parser (libyaml's
C parser when PyYAML was built with it, else the pure-Python one), its composer and a constructor
and resolver of this module.  PyYAML's own loaders implement YAML 1.1, a poor fit for numbers:
``1e-3`` is a string there, ``yes``/``no``/``on``/``off`` are booleans, ``1:30`` is 90, ``017`` is
15, and aliases expand into shared references (a "billion laughs" document is a huge graph).

What this module adds to PyYAML, and why:

* anchors, aliases and explicit tags of any kind (``!!python/object``, ``!foo``, ``!!str``, ``!``)
  are refused on the event stream, before their node is composed: nothing is ever expanded or
  constructed from a tag (libyaml's composer is C code that no override reaches, so the composer
  used is PyYAML's Python one, on the chosen parser's events);
* nesting deeper than :data:`MAX_DEPTH` is refused on the event stream too, so a 100000-deep
  ``[[[[...`` fails at once instead of recursing;
* one document only; an empty stream is an error;
* input longer than :data:`MAX_BYTES`, input that is not UTF-8 (PyYAML would read UTF-16 with a
  byte-order mark) and non-printable characters such as NUL are refused with a byte offset or a
  line and column, the same message whichever parser runs;
* duplicate mapping keys, and keys that are null, lists or mappings, are refused in
  ``construct_mapping``;
* a file that is not a regular file (a FIFO, socket or device) is refused without blocking.

Plain scalars resolve as the core schema says (quoted and block scalars are always strings):

============  ===========================================================
``None``      ``null``, ``Null``, ``NULL``, ``~`` and the empty scalar
``bool``      ``true``, ``True``, ``TRUE``, ``false``, ``False``, ``FALSE``
``int``       ``[-+]?[0-9]+`` (so ``017`` is 17), ``0o[0-7]+``, ``0x[0-9a-fA-F]+``; of any size
``float``     ``[-+]?(\\.[0-9]+|[0-9]+(\\.[0-9]*)?)([eE][-+]?[0-9]+)?``,
              ``[-+]?\\.(inf|Inf|INF)``, ``\\.(nan|NaN|NAN)``; ``1e400`` becomes ``inf``
``str``       everything else, e.g. ``yes``, ``1_000``, ``0b101``, ``2001-12-14``
============  ===========================================================

Values that are read but are not sensible (``inf``, ``nan``, huge ints) are left for the caller's
validation to reject.  Every failure is a :class:`YamlLoadError` whose message is a single line
without a file name; the caller adds ``"file: "``.
"""

from __future__ import annotations

import os
import re
import stat
import sys

import yaml
from yaml.composer import Composer
from yaml.constructor import BaseConstructor
from yaml.events import AliasEvent, ScalarEvent, SequenceStartEvent, StreamEndEvent
from yaml.nodes import ScalarNode
from yaml.resolver import BaseResolver

__all__ = ["MAX_BYTES", "MAX_DEPTH", "TAG_STR", "YamlLoadError", "load_yaml_bytes", "load_yaml_file", "shown"]

#: Largest input, in bytes, that :func:`load_yaml_bytes` accepts by default.
MAX_BYTES = 1_000_000

#: Deepest nesting of lists and mappings (the root container is depth 1).
MAX_DEPTH = 64


class _PythonParser(yaml.reader.Reader, yaml.scanner.Scanner, yaml.parser.Parser):
    """PyYAML's pure-Python parser, alone."""

    def __init__(self, stream) -> None:
        yaml.reader.Reader.__init__(self, stream)
        yaml.scanner.Scanner.__init__(self)
        yaml.parser.Parser.__init__(self)


# The parser only (what gives events): the C one when PyYAML was built with libyaml.  Tests may
# swap it for ``yaml.SafeLoader`` (or any loader class) to exercise the pure-Python parser.
_LOADER = yaml.cyaml.CParser if yaml.__with_libyaml__ else _PythonParser


class YamlLoadError(ValueError):
    """The input is not YAML this project accepts.

    The message is one human-readable line, with a line and column where
    one is known, and without a file name (the caller prefixes it).
    """


class Underflow(float):
    """A float literal whose value is not zero but rounds to 0.0 (e.g. ``1e-400``): it reads as
    0.0 but remembers its text, so that a schema can refuse it instead of silently using 0."""

    def __new__(cls, text: str):
        self = super().__new__(cls, 0.0 if not text.startswith("-") else -0.0)
        self.text = text
        return self


# --------------------------------------------------------------------------
# The YAML 1.2 core schema: resolver and constructor
# --------------------------------------------------------------------------

_TAG = "tag:yaml.org,2002:"
# The core schema's tag of a string (the writer quotes a string that would resolve to another).
TAG_STR = _TAG + "str"


class CoreResolver(BaseResolver):
    """PyYAML's resolver with the YAML 1.2 core schema's implicit tags, and no others."""

    yaml_implicit_resolvers: dict = {}


for _name, _pattern, _first in [
    ("null", r"null|Null|NULL|~|", [*"nN~", ""]),
    ("bool", r"true|True|TRUE|false|False|FALSE", list("tTfF")),
    ("int", r"[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+", list("-+0123456789")),
    ("float", r"[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?|[-+]?\.(?:inf|Inf|INF)"
              r"|\.(?:nan|NaN|NAN)", list("-+.0123456789")),
]:
    CoreResolver.add_implicit_resolver(_TAG + _name, re.compile(rf"(?:{_pattern})\Z"), _first)
del _name, _pattern, _first


def _where(mark) -> str:
    """Format a PyYAML mark (0-based) as ``"line L, column C"`` (1-based)."""
    return f"line {mark.line + 1}, column {mark.column + 1}"


def _one_line(text: str) -> str:
    """Collapse whitespace (including newlines) so ``text`` is one line."""
    return " ".join(str(text).split())


def shown(value: object, limit: int = 60) -> str:
    """``repr`` of a value for a message, shortened to about ``limit`` chars."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


class CoreConstructor(BaseConstructor):
    """Plain data from the core schema's tags (the only ones :class:`CoreResolver` gives)."""

    def construct_int(self, node) -> int:
        value = node.value
        if value.startswith(("0o", "0x")):
            return int(value[2:], 8 if value[1] == "o" else 16)
        try:
            return int(value, 10)
        except ValueError:  # more digits than sys.get_int_max_str_digits()
            raise YamlLoadError(f"integer with {len(value)} digits is too long to read "
                                f"at {_where(node.start_mark)}") from None

    def construct_float(self, node) -> float:
        value = node.value
        try:
            number = float(value)  # every form the pattern allows but .inf and .nan; 1e400 is inf
        except ValueError:
            return float(value.replace(".", "", 1))  # '-.Inf' is '-Inf' to Python, '.NaN' 'NaN'
        if number == 0.0 and any(c in "123456789" for c in value.lower().split("e")[0]):
            return Underflow(value)  # a non-zero literal that rounds to zero: the schema refuses it
        return number

    def construct_sequence(self, node, deep=False) -> list:
        constructors = self.yaml_constructors
        return [constructors[child.tag](self, child) for child in node.value]

    def construct_mapping(self, node, deep=False) -> dict:
        """A dict in the file's order; keys must be scalars, not null, and not repeated."""
        items: dict = {}
        constructors = self.yaml_constructors
        for key_node, value_node in node.value:
            if key_node.__class__ is not ScalarNode:
                raise YamlLoadError("mapping keys must be scalars, not lists or mappings, "
                                    f"at {_where(key_node.start_mark)}")
            key = constructors[key_node.tag](self, key_node)
            if key is None or key in items:
                problem = "null mapping key" if key is None else f"duplicate key {shown(key)}"
                raise YamlLoadError(f"{problem} at {_where(key_node.start_mark)}")
            items[key] = constructors[value_node.tag](self, value_node)
        return items

    def construct_object(self, node, deep=False):
        """The node's value: aliases are refused, so each node is constructed once, from its
        core-schema tag, without PyYAML's bookkeeping of shared and recursive nodes."""
        return self.yaml_constructors[node.tag](self, node)


for _name, _construct in [
    ("null", lambda self, node: None),
    ("bool", lambda self, node: node.value[0] in "tT"),
    ("int", CoreConstructor.construct_int),
    ("float", CoreConstructor.construct_float),
    ("str", CoreConstructor.construct_scalar),
    ("seq", CoreConstructor.construct_sequence),
    ("map", CoreConstructor.construct_mapping),
]:
    CoreConstructor.add_constructor(_TAG + _name, _construct)
del _name, _construct


# --------------------------------------------------------------------------
# Loading
# --------------------------------------------------------------------------


class _Loader(Composer, CoreConstructor, CoreResolver):
    """PyYAML's composer on the events of a ``_LOADER`` parser, refusing what it must refuse."""

    def __init__(self, parser) -> None:
        self.check_event, self.peek_event, self.get_event = (
            parser.check_event, parser.peek_event, parser.get_event)
        Composer.__init__(self)
        CoreConstructor.__init__(self)
        CoreResolver.__init__(self)
        self.depth = 0

    def compose_node(self, parent, index):
        """Refuse an alias, an anchor, a tag or one level too many before composing anything;
        else compose the node as PyYAML does (no anchors to record, no path resolvers)."""
        event = self.peek_event()
        if event.anchor is not None or event.tag is not None:  # an alias has an anchor (its name)
            raise YamlLoadError(_refused(event))
        if event.__class__ is ScalarEvent:
            return self.compose_scalar_node(None)
        if self.depth >= MAX_DEPTH:
            raise YamlLoadError(f"nesting deeper than {MAX_DEPTH} levels at {_where(event.start_mark)}")
        self.depth += 1
        if isinstance(event, SequenceStartEvent):
            node = self.compose_sequence_node(None)
        else:
            node = self.compose_mapping_node(None)
        self.depth -= 1
        return node

    def load_single(self) -> object:
        """The stream's one document, constructed; refuse an empty stream or a second document."""
        self.get_event()  # STREAM-START
        if self.check_event(StreamEndEvent):
            raise YamlLoadError("empty document")
        data = self.construct_document(self.compose_document())
        if not self.check_event(StreamEndEvent):
            raise YamlLoadError("more than one document (a second '---') "
                                f"at {_where(self.peek_event().start_mark)}")
        return data


def _refused(event) -> str:
    """Why an alias, an anchor or an explicit tag is refused, and where."""
    where = _where(event.start_mark)
    if isinstance(event, AliasEvent):
        what = f"alias {shown('*' + str(event.anchor))}"
    elif event.anchor is not None:
        what = f"anchor {shown('&' + str(event.anchor))}"
    else:
        tag = "!!" + event.tag[len(_TAG):] if event.tag.startswith(_TAG) else event.tag
        return f"explicit tag {shown(tag)} is not allowed at {where}"
    return f"{what} is not allowed (anchors and aliases are not supported) at {where}"


def _yaml_error_message(exc: yaml.YAMLError) -> str:
    """One-line message for an error raised by PyYAML's parser."""
    if isinstance(exc, yaml.MarkedYAMLError):
        problem = exc.problem or exc.context or "invalid YAML"
        mark = exc.problem_mark or exc.context_mark
        if mark is not None:
            return f"YAML error at {_where(mark)}: {_one_line(problem)}"
        return f"YAML error: {_one_line(problem)}"
    return f"YAML error: {_one_line(exc)}"


# Characters YAML allows in a stream (the libyaml / PyYAML reader's set).
_NONPRINTABLE_RE = re.compile("[^\t\n\r\x20-\x7e\x85\xa0-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")


def _decode(data: bytes) -> str:
    """Decode UTF-8 strictly and refuse non-printable characters.

    PyYAML's readers would also take UTF-16, and say where a bad character is in units that
    differ between the C and the Python parser; this message is the same for both.

    Raises
    ------
    YamlLoadError
        The bytes are not UTF-8, or the text contains a character YAML
        does not allow in a stream (NUL and other control characters).
    """
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise YamlLoadError(f"not UTF-8 text (invalid byte 0x{data[exc.start]:02x} "
                            f"at byte offset {exc.start})") from None
    if text.startswith("\ufeff"):
        text = text[1:]
    bad = _NONPRINTABLE_RE.search(text)
    if bad is not None:
        pos = bad.start()
        line = text.count("\n", 0, pos) + 1
        column = pos - text.rfind("\n", 0, pos)
        raise YamlLoadError(f"binary content: non-printable character U+{ord(bad.group()):04X} "
                            f"at line {line}, column {column}")
    return text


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
        raise YamlLoadError(f"input too large: {len(data)} bytes (the limit is {max_bytes})")
    parser = _LOADER(_decode(bytes(data)))
    try:
        return _Loader(parser).load_single()
    except yaml.YAMLError as exc:
        raise YamlLoadError(_yaml_error_message(exc)) from None
    finally:
        parser.dispose()


def _read_regular_file(path, limit: int) -> bytes:
    """At most ``limit`` bytes of a regular file, never blocking on anything else.

    A FIFO, socket or device is refused from ``stat`` before it is opened, and again from
    ``fstat`` after a non-blocking open (in case the name was replaced in between).
    """
    _refuse_special(os.stat(path).st_mode)
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    with open(fd, "rb") as handle:  # a folder: IsADirectoryError, as before
        _refuse_special(os.fstat(fd).st_mode)
        return handle.read(limit)


def _refuse_special(mode: int) -> None:
    """Refuse a FIFO, socket or device (a folder fails on opening, with the system's words)."""
    if stat.S_ISREG(mode) or stat.S_ISDIR(mode):
        return
    kind = "a FIFO" if stat.S_ISFIFO(mode) else "a socket" if stat.S_ISSOCK(mode) else "a device"
    raise YamlLoadError(f"cannot read file: not a regular file ({kind}; to stream a file, "
                        "give - and pipe it to standard input)")


def load_yaml_file(path: str | os.PathLike, *, max_bytes: int = MAX_BYTES) -> object:
    """Read one YAML document from a file; see :func:`load_yaml_bytes`.

    Parameters
    ----------
    path : str or os.PathLike
        The file to read; ``-`` reads standard input (the way to stream a file).
    max_bytes : int, optional
        Refuse files longer than this many bytes (default :data:`MAX_BYTES`).
        At most ``max_bytes + 1`` bytes are ever read.

    Returns
    -------
    object
        The document's root, as :func:`load_yaml_bytes` returns it.

    Raises
    ------
    YamlLoadError
        ``"cannot read file: <reason>"`` when the file cannot be read or is not a regular file
        (a FIFO, socket or device: refused at once, never waited on), and everything
        :func:`load_yaml_bytes` raises.
    """
    try:
        if str(path) == "-":  # standard input, the way to stream a file
            data = sys.stdin.buffer.read(max_bytes + 1)
        else:
            data = _read_regular_file(path, max_bytes + 1)
    except OSError as exc:
        raise YamlLoadError(f"cannot read file: {_one_line(exc.strerror or exc)}") from None
    if len(data) > max_bytes:
        raise YamlLoadError(f"file too large: more than {max_bytes} bytes")
    return load_yaml_bytes(data, max_bytes=max_bytes)
