"""Tests for schemas.yaml_loader: the core-schema safe YAML loader and dumper."""

from __future__ import annotations

import math
import os

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from compliance_synth.schemas import yaml_loader, yaml_writer
from compliance_synth.schemas.yaml_writer import dump_yaml
from compliance_synth.schemas.yaml_loader import (
                                                  MAX_BYTES,
                                                  MAX_DEPTH,
                                                  YamlLoadError,
                                                  load_yaml_bytes,
                                                  load_yaml_file,
                                                  )

# --------------------------------------------------------------------------
# Helpers
# --------------------------------------------------------------------------

_PARSERS = ["python"]
if getattr(yaml, "CSafeLoader", None) is not None:
    _PARSERS.insert(0, "libyaml")


@pytest.fixture(params=_PARSERS)
def load(request, monkeypatch):
    """``load_yaml_bytes`` for str input, run with each available parser."""
    loader = yaml.CSafeLoader if request.param == "libyaml" else yaml.SafeLoader
    monkeypatch.setattr(yaml_loader, "_LOADER", loader)

    def _load(text, **kwargs):
        data = text.encode("utf-8") if isinstance(text, str) else text
        return load_yaml_bytes(data, **kwargs)

    return _load


def same(a, b) -> bool:
    """Strict equality: same types, floats bit-for-bit (nan, -0.0), dict order."""
    if type(a) is not type(b):
        return False
    if isinstance(a, float):
        return repr(a) == repr(b)
    if isinstance(a, dict):
        return len(a) == len(b) and all(
            same(ka, kb) and same(va, vb)
            for (ka, va), (kb, vb) in zip(a.items(), b.items())
        )
    if isinstance(a, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    return a == b


def roundtrip(obj):
    return load_yaml_bytes(dump_yaml(obj).encode("utf-8"))


def test_error_is_a_value_error():
    assert issubclass(YamlLoadError, ValueError)
    assert MAX_BYTES == 1_000_000
    assert MAX_DEPTH == 64


# --------------------------------------------------------------------------
# Core-schema scalars
# --------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text, expected",
    [
        ("0", 0),
        ("17", 17),
        ("017", 17),
        ("-5", -5),
        ("+5", 5),
        ("-0", 0),
        ("0o17", 15),
        ("0o0", 0),
        ("0x1F", 31),
        ("0xff", 255),
        ("123456789012345678901234567890", 123456789012345678901234567890),
    ],
)
def test_ints(load, text, expected):
    assert same(load(f"v: {text}")["v"], expected)


@pytest.mark.parametrize(
    "text, expected",
    [
        ("1.5", 1.5),
        ("-1.5", -1.5),
        ("+1.5", 1.5),
        ("1e-3", 0.001),
        ("1E+5", 1e5),
        ("1e5", 1e5),
        ("2.5e-3", 0.0025),
        ("5.", 5.0),
        (".5", 0.5),
        ("-.5", -0.5),
        ("0.0", 0.0),
        ("-0.0", -0.0),
        ("01.5", 1.5),
        ("1.0e-05", 1e-05),
        ("1e400", math.inf),
        ("-1e400", -math.inf),
        ("5e-324", 5e-324),
    ],
)
def test_floats(load, text, expected):
    assert same(load(f"v: {text}")["v"], expected)


@pytest.mark.parametrize("text", [".inf", "+.inf", ".Inf", ".INF"])
def test_positive_infinity(load, text):
    assert load(f"v: {text}")["v"] == math.inf


@pytest.mark.parametrize("text", ["-.inf", "-.Inf", "-.INF"])
def test_negative_infinity(load, text):
    assert load(f"v: {text}")["v"] == -math.inf


@pytest.mark.parametrize("text", [".nan", ".NaN", ".NAN"])
def test_nan(load, text):
    value = load(f"v: {text}")["v"]
    assert isinstance(value, float) and math.isnan(value)


@pytest.mark.parametrize("text", ["null", "Null", "NULL", "~", ""])
def test_null(load, text):
    assert load(f"v: {text}") == {"v": None}


def test_empty_values_are_null(load):
    assert load("a:\nb: [1, ]\nc:\n-\n") == {"a": None, "b": [1], "c": [None]}


@pytest.mark.parametrize(
    "text, expected",
    [
        ("true", True),
        ("True", True),
        ("TRUE", True),
        ("false", False),
        ("False", False),
        ("FALSE", False),
    ],
)
def test_bools(load, text, expected):
    assert load(f"v: {text}")["v"] is expected


@pytest.mark.parametrize(
    "text",
    [
        "yes", "no", "on", "off", "Yes", "NO", "y", "n",
        "1:30", "1_000", "0b101", "2001-12-14", "2001-12-14T21:59:43Z",
        "0O17", "0X1F", "-0x1F", "+0o7", "0o8", "0xg",
        "1e", "e3", "1.2.3", "inf", "nan", "-inf", "+.nan", "-.nan", ".infinity",
        "tRUE", "nULL", "None", "=", "<<", "1,000", "1 000", "0x", "+", "-1-", ".",
        "12abc", "héllo", "1e-3x",
    ],
)
def test_everything_else_is_a_string(load, text):
    assert same(load(f"v: {text}")["v"], text)


@pytest.mark.parametrize(
    "text, expected",
    [
        ("'1'", "1"),
        ('"1e-3"', "1e-3"),
        ("'true'", "true"),
        ("'null'", "null"),
        ("''", ""),
        ('"~"', "~"),
        ("'.inf'", ".inf"),
        ('"0x1F"', "0x1F"),
        ("|\n  17\n", "17\n"),
        (">-\n  1.5\n", "1.5"),
    ],
)
def test_quoted_and_block_scalars_are_strings(load, text, expected):
    assert same(load(f"v: {text}")["v"], expected)


def test_keys_resolve_like_values(load):
    assert load("2: a\n1.5: b\ntrue: c\nyes: d\n'2': e\n") == {
        2: "a", 1.5: "b", True: "c", "yes": "d", "2": "e",
    }


def test_huge_int_is_read_exactly(load):
    digits = "9" * 1000
    assert load(f"v: {digits}")["v"] == int(digits)


def test_int_too_long_for_python_is_refused_cleanly(load):
    with pytest.raises(YamlLoadError, match=r"integer with 50000 digits is too long"):
        load("v: " + "1" * 50000)


# --------------------------------------------------------------------------
# Structure
# --------------------------------------------------------------------------


def test_mappings_and_sequences(load):
    text = "z: 1\na:\n  - x\n  - [1, 2.5]\n  - {k: v}\nm: {q: null}\n"
    result = load(text)
    assert result == {"z": 1, "a": ["x", [1, 2.5], {"k": "v"}], "m": {"q": None}}
    assert list(result) == ["z", "a", "m"]
    assert type(result) is dict and type(result["a"]) is list


@pytest.mark.parametrize(
    "text, expected",
    [("42", 42), ("hello", "hello"), ("[1, 2]", [1, 2]), ("- a\n", ["a"]),
     ("---\n", None), ("--- 3\n...\n", 3), ("{}", {}), ("[]", [])],
)
def test_root_may_be_any_type(load, text, expected):
    assert same(load(text), expected)


def test_byte_order_mark_and_comments_are_fine(load):
    assert load("\ufeff# comment\na: 1  # trailing\n") == {"a": 1}


def test_complex_key_syntax_with_scalar_key_is_fine(load):
    assert load("? a\n: 1\n") == {"a": 1}


def test_directive_is_fine(load):
    assert load("%YAML 1.1\n---\na: 1\n") == {"a": 1}


# --------------------------------------------------------------------------
# Refused: anchors, aliases, tags
# --------------------------------------------------------------------------


def test_alias_refused(load):
    with pytest.raises(YamlLoadError, match=r"anchor '&x' is not allowed.*line 1, column 4"):
        load("a: &x 1\nb: *x\n")


def test_unused_anchor_refused(load):
    with pytest.raises(YamlLoadError, match=r"anchor '&x' is not allowed"):
        load("a: &x [1, 2]\n")


def test_bare_alias_refused(load):
    # An alias to an undefined anchor: refused either by us or by the parser.
    with pytest.raises(YamlLoadError, match=r"alias|anchor"):
        load("a: *x\n")


@pytest.mark.timeout(10)
def test_billion_laughs_refused_cheaply(load):
    lines = ['a0: &a0 ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    for i in range(1, 10):
        refs = ",".join([f"*a{i - 1}"] * 9)
        lines.append(f"a{i}: &a{i} [{refs}]")
    with pytest.raises(YamlLoadError, match=r"anchor '&a0' is not allowed"):
        load("\n".join(lines) + "\n")


@pytest.mark.parametrize(
    "text, shown",
    [
        ("!!python/object/apply:os.system ['echo x']", "!!python/object/apply:os.system"),
        ("!!python/object:builtins.object {}", "!!python/object:builtins.object"),
        ("!!python/name:os.system", "!!python/name:os.system"),
        ("a: !foo 1", "!foo"),
        ("a: !!str 1", "!!str"),
        ("a: !!int '1'", "!!int"),
        ("a: !!map {}", "!!map"),
        ("a: !!seq []", "!!seq"),
        ("a: ! 1", "!"),
        ("a: !<tag:example.com,2000:x> 1", "tag:example.com,2000:x"),
        ("%TAG !e! tag:example.com,2000:\n---\na: !e!x 1", "tag:example.com,2000:x"),
        ("- !!binary aGVsbG8=", "!!binary"),
        ("a: !!set {x}", "!!set"),
        ("!!str key: 1", "!!str"),
    ],
)
def test_tags_refused(load, text, shown):
    with pytest.raises(YamlLoadError, match=r"explicit tag '(.*)' is not allowed") as info:
        load(text)
    assert f"'{shown}'" in str(info.value)


def test_python_tag_never_executes(load, monkeypatch):
    calls = []
    monkeypatch.setattr(os, "system", lambda *a: calls.append(a) or 0)
    with pytest.raises(YamlLoadError, match="explicit tag"):
        load("!!python/object/apply:os.system ['echo x']")
    assert calls == []


# --------------------------------------------------------------------------
# Refused: documents
# --------------------------------------------------------------------------


@pytest.mark.parametrize("text", ["a: 1\n---\nb: 2\n", "---\na\n---\nb\n", "1\n--- \n"])
def test_multiple_documents_refused(load, text):
    with pytest.raises(YamlLoadError, match=r"more than one document"):
        load(text)


@pytest.mark.parametrize("text", ["", "\n\n", "# only a comment\n", "\ufeff", "   \n"])
def test_empty_stream_refused(load, text):
    with pytest.raises(YamlLoadError, match=r"^empty document$"):
        load(text)


# --------------------------------------------------------------------------
# Refused: depth
# --------------------------------------------------------------------------


def test_depth_limit_is_exact(load):
    ok = "[" * MAX_DEPTH + "]" * MAX_DEPTH
    value = load(ok)
    for _ in range(MAX_DEPTH - 1):
        value = value[0]
    assert value == []
    too_deep = "[" * (MAX_DEPTH + 1) + "]" * (MAX_DEPTH + 1)
    with pytest.raises(YamlLoadError, match=r"nesting deeper than 64"):
        load(too_deep)


def test_depth_limit_block_mappings(load):
    def nest(n):
        return "".join("  " * i + f"k{i}:\n" for i in range(n)) + "  " * n + "leaf\n"

    value = load(nest(MAX_DEPTH))  # exactly MAX_DEPTH mappings
    for i in range(MAX_DEPTH):
        value = value[f"k{i}"]
    assert value == "leaf"
    with pytest.raises(YamlLoadError, match=r"nesting deeper than 64"):
        load(nest(MAX_DEPTH + 1))


@pytest.mark.timeout(10)
@pytest.mark.parametrize(
    "text",
    [
        "[" * 100_000 + "]" * 100_000,
        "[" * 100_000,
        "{a: " * 100_000 + "1" + "}" * 100_000,
        "- " * 100_000 + "x\n",
    ],
    ids=["flow-seq", "unclosed-flow-seq", "flow-map", "block-seq"],
)
def test_very_deep_nesting_refused_quickly(load, text):
    # libyaml may stop first with its own nesting limit; either is fine,
    # as long as it is a YamlLoadError and not a RecursionError or a hang.
    with pytest.raises(YamlLoadError, match=r"nesting"):
        load(text)


# --------------------------------------------------------------------------
# Refused: size, encoding, binary
# --------------------------------------------------------------------------


def test_too_large_refused():
    data = b"a: " + b"x" * (2 * 1024 * 1024) + b"\n"
    with pytest.raises(YamlLoadError, match=r"input too large: \d+ bytes \(the limit is 1000000\)"):
        load_yaml_bytes(data)


def test_max_bytes_limit_is_exact():
    data = b"a: 1234\n"
    assert load_yaml_bytes(data, max_bytes=len(data)) == {"a": 1234}
    with pytest.raises(YamlLoadError, match=r"too large"):
        load_yaml_bytes(data, max_bytes=len(data) - 1)


def test_too_large_file_refused(tmp_path):
    path = tmp_path / "big.yaml"
    path.write_bytes(b"a: [" + b"1, " * 700_000 + b"1]\n")  # about 2 MB
    with pytest.raises(YamlLoadError, match=r"file too large: more than 1000000 bytes"):
        load_yaml_file(path)


@pytest.mark.parametrize(
    "data",
    [b"a: \xff\n", b"a: caf\xe9\n", b"\xc3", b"a: \xed\xa0\x80\n", "a: 1\n".encode("utf-16")],
    ids=["ff", "latin1", "truncated", "surrogate", "utf16"],
)
def test_invalid_utf8_refused(load, data):
    with pytest.raises(YamlLoadError, match=r"^not UTF-8 text"):
        load(data)


@pytest.mark.parametrize(
    "data, where",
    [
        (b"a: 1\x00\n", "U+0000 at line 1, column 5"),
        (b"a: 1\nb: \x07\n", "U+0007 at line 2, column 4"),
        (b"\x1b[31m: x\n", "U+001B at line 1, column 1"),
        (b"a: '\x7f'\n", "U+007F at line 1, column 5"),
        ("a: '\ufffe'\n".encode("utf-8"), "U+FFFE at line 1, column 5"),
    ],
)
def test_binary_content_refused(load, data, where):
    with pytest.raises(YamlLoadError, match=r"non-printable character") as info:
        load(data)
    assert where in str(info.value)


def test_str_input_is_a_type_error():
    with pytest.raises(TypeError):
        load_yaml_bytes("a: 1")  # type: ignore[arg-type]


# --------------------------------------------------------------------------
# Refused: keys
# --------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text, match",
    [
        ("x: 1\nx: 2\n", r"^duplicate key 'x' at line 2, column 1$"),
        ("{x: 1, x: 2}", r"^duplicate key 'x'"),
        ("a:\n  x: 1\n  y: 2\n  x: 3\n", r"^duplicate key 'x' at line 4"),
        ("x: 1\n'x': 2\n", r"^duplicate key 'x'"),
        ("1: a\n01: b\n", r"^duplicate key 1\b"),
        ("1: a\ntrue: b\n", r"^duplicate key True"),
        ("- {a: 1}\n- {a: 1, b: 2, a: 3}\n", r"^duplicate key 'a'"),
    ],
)
def test_duplicate_keys_refused(load, text, match):
    with pytest.raises(YamlLoadError, match=match):
        load(text)


@pytest.mark.parametrize(
    "text",
    ["? [a, b]\n: 1\n", "? {a: 1}\n: 2\n", "{[a]: 1}", "[{[a]: 1}]", "? - a\n: 1\n"],
)
def test_non_scalar_keys_refused(load, text):
    with pytest.raises(YamlLoadError, match=r"mapping keys must be scalars"):
        load(text)


@pytest.mark.parametrize("text", ["~: 1\n", "null: 1\n", "? \n: 1\n", "a: 1\nNULL: 2\n"])
def test_null_keys_refused(load, text):
    with pytest.raises(YamlLoadError, match=r"null mapping key"):
        load(text)


# --------------------------------------------------------------------------
# PyYAML errors become one-line messages
# --------------------------------------------------------------------------


def test_yaml_error_message_has_line_and_column(load):
    with pytest.raises(
        YamlLoadError,
        match=r"^YAML error at line 3, column 5: mapping values are not allowed",
    ):
        load("a: 1\nb: 2\nc: d: e\n")


@pytest.mark.parametrize(
    "text",
    [
        "a: 'unclosed\n",
        'a: "unclosed\n',
        "[1, 2\n",
        "{a: 1\n",
        "a:\n\t- 1\n",
        "a: 1\n b: 2\n",
        "- a\nb: 1\n",
        "a: @x\n",
        "a: `x\n",
        "%YAML 2.0\n---\na\n",
        "]\n",
        "a: |\n  x\n bad: [\n",
        "key: 'a' trailing\n",
    ],
)
def test_yaml_errors_are_one_line(load, text):
    with pytest.raises(YamlLoadError, match=r"^YAML error") as info:
        load(text)
    message = str(info.value)
    assert "\n" not in message and "\r" not in message
    assert message.strip() == message


# --------------------------------------------------------------------------
# load_yaml_file
# --------------------------------------------------------------------------


def test_load_file(tmp_path):
    path = tmp_path / "in.yaml"
    path.write_bytes("name: tést\nk: [1e-3, 017]\n".encode("utf-8"))
    assert load_yaml_file(path) == {"name": "tést", "k": [0.001, 17]}
    assert load_yaml_file(str(path)) == {"name": "tést", "k": [0.001, 17]}


def test_load_missing_file(tmp_path):
    with pytest.raises(YamlLoadError, match=r"^cannot read file: No such file or directory$"):
        load_yaml_file(tmp_path / "missing.yaml")


def test_load_directory(tmp_path):
    with pytest.raises(YamlLoadError, match=r"^cannot read file: "):
        load_yaml_file(tmp_path)


@pytest.mark.timeout(10)
def test_load_special_files_refused_without_blocking(tmp_path):
    """A FIFO (nobody writing), a socket or a device is refused at once."""
    import socket

    specials = []
    if hasattr(os, "mkfifo"):
        os.mkfifo(tmp_path / "fifo.yaml")
        specials.append((tmp_path / "fifo.yaml", "a FIFO"))
    if hasattr(socket, "AF_UNIX"):
        server = socket.socket(socket.AF_UNIX)
        server.bind(str(tmp_path / "sock.yaml"))
        specials.append((tmp_path / "sock.yaml", "a socket"))
    if os.path.exists("/dev/null"):
        specials.append(("/dev/null", "a device"))
    for path, kind in specials:
        with pytest.raises(YamlLoadError, match=rf"^cannot read file: not a regular file \({kind}; "):
            load_yaml_file(path)
    if hasattr(socket, "AF_UNIX"):
        server.close()


def test_load_file_errors_have_no_path_prefix(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_bytes(b"a: 1\na: 2\n")
    with pytest.raises(YamlLoadError) as info:
        load_yaml_file(path)
    assert str(tmp_path) not in str(info.value)
    assert str(info.value).startswith("duplicate key 'a'")


# --------------------------------------------------------------------------
# dump_yaml
# --------------------------------------------------------------------------


def test_dump_layout():
    data = {
        "name": "serial",
        "stiffness": [[1.0, 0.5, 0.0], [0.5, 2.0, 1e-05], [0.0, 1e-05, 3.0]],
        "point": [1.0, 2.0],
        "nested": {"count": 3, "ok": True, "note": None},
        "tags": ["a", "b"],
        "empty_list": [],
        "empty_map": {},
    }
    assert dump_yaml(data) == (
        "name: serial\n"
        "stiffness:\n"
        "- [1.0, 0.5, 0.0]\n"
        "- [0.5, 2.0, 1.0e-05]\n"
        "- [0.0, 1.0e-05, 3.0]\n"
        "point: [1.0, 2.0]\n"
        "nested:\n"
        "  count: 3\n"
        "  ok: true\n"
        "  note: null\n"
        "tags:\n"
        "- a\n"
        "- b\n"
        "empty_list: []\n"
        "empty_map: {}\n"
    )


def test_dump_keeps_insertion_order():
    data = {"z": 1, "a": 2, "m": 3}
    assert [line.split(":")[0] for line in dump_yaml(data).splitlines()] == ["z", "a", "m"]


def test_dump_long_number_lists_are_block_style():
    text = dump_yaml({"v": list(range(17))})
    assert text.startswith("v:\n- 0\n- 1\n")
    assert "[" not in dump_yaml({"v": [True, False]})


@pytest.mark.parametrize(
    "value",
    [1e-300, 5e-324, -0.0, 0.0, 1e16, 123456789.123456789, 0.1, 1 / 3, 1e-05, 2.5e-08,
     1.7976931348623157e308, -2.2250738585072014e-308, 1e22, 100.0, math.pi,
     math.inf, -math.inf, math.nan],
)
def test_dump_floats_round_trip_exactly(value):
    text = dump_yaml({"v": value, "l": [value]})
    back = load_yaml_bytes(text.encode())
    assert same(back, {"v": value, "l": [value]}), text


def test_dump_float_text_is_repr():
    """repr, with a ``.`` before an exponent so that YAML 1.1 loaders read a float too."""
    assert dump_yaml([1e-05, 1e16, -0.0, 0.1, 2.5e-07]) == "[1.0e-05, 1.0e+16, -0.0, 0.1, 2.5e-07]\n"
    assert dump_yaml([math.inf, -math.inf, math.nan]) == "[.inf, -.inf, .nan]\n"


@pytest.mark.parametrize(
    "text",
    ["1e-3", "017", "0x1F", "0o7", "true", "False", "null", "~", "", ".inf", ".NaN",
     "5.", "yes", "no", "on", "off", "1:30", "1_000", "0b101", "2001-12-14", "=", "<<",
     "-", "- a", "a: b", "#x", "x #y", " lead", "trail ", "'q'", '"q"', "@x", "`x",
     "a\nb", "\t", "multi\nline\n", "\x00", "\x85", "\u2028", "\ufeff", "%x", "!x",
     "&x", "*x", "[x]", "{x}", "?", ":", "...", "---"],
)
def test_dump_quotes_strings_that_would_change(text):
    dumped = dump_yaml({"v": text, text: 1, "l": [text]})
    assert same(load_yaml_bytes(dumped.encode()), {"v": text, text: 1, "l": [text]}), dumped


def test_dump_quotes_for_yaml11_readers_too():
    text = dump_yaml({"a": "yes", "b": "1:30", "c": "1e-3", "d": "2001-12-14"})
    assert yaml.safe_load(text) == {"a": "yes", "b": "1:30", "c": "1e-3", "d": "2001-12-14"}


def test_dump_unicode_written_as_is():
    text = dump_yaml({"name": "héllo wörld ∑ 日本"})
    assert text == "name: héllo wörld ∑ 日本\n"


def test_dump_never_writes_aliases():
    shared = [1.0, 2.0]
    inner = {"x": 1}
    text = dump_yaml({"a": shared, "b": shared, "c": inner, "d": inner})
    assert "&" not in text and "*" not in text
    back = roundtrip({"a": shared, "b": shared, "c": inner, "d": inner})
    assert back == {"a": [1.0, 2.0], "b": [1.0, 2.0], "c": {"x": 1}, "d": {"x": 1}}
    assert back["a"] is not back["b"]


def test_dump_is_deterministic():
    data = {"b": [1.5, 2], "a": {"y": "s", "x": None}}
    assert dump_yaml(data) == dump_yaml(dict(data))


def test_dump_scalar_roots():
    for value in [42, "x", None, True, 1.5, [], {}]:
        assert same(roundtrip(value), value)


def test_dump_converts_tuples_and_numpy():
    np = pytest.importorskip("numpy")
    data = {
        "t": (1, 2.5),
        "m": np.array([[1.0, 2.0], [3.0, 4.0]]),
        "f": np.float64(0.1),
        "i": np.int64(7),
        "b": np.bool_(True),
    }
    assert dump_yaml(data) == (
        "t: [1, 2.5]\nm:\n- [1.0, 2.0]\n- [3.0, 4.0]\nf: 0.1\ni: 7\nb: true\n"
    )


def test_dump_refuses_unsupported_types():
    with pytest.raises(TypeError, match=r"cannot write set"):
        dump_yaml({"s": {1, 2}})
    with pytest.raises(TypeError, match=r"cannot write object"):
        dump_yaml([object()])


def test_dump_refuses_cycles_and_too_deep():
    cyclic: list = []
    cyclic.append(cyclic)
    with pytest.raises(ValueError, match=r"deeper than 64"):
        dump_yaml(cyclic)
    deep: list = []
    for _ in range(MAX_DEPTH):
        deep = [deep]
    with pytest.raises(ValueError, match=r"deeper than 64"):
        dump_yaml(deep)
    ok: list = []
    for _ in range(MAX_DEPTH - 1):
        ok = [ok]
    assert roundtrip(ok) == ok


def test_dump_refuses_none_key():
    with pytest.raises(ValueError, match=r"None mapping key"):
        dump_yaml({None: 1})


# --------------------------------------------------------------------------
# Round-trip property
# --------------------------------------------------------------------------

_scalars = (
    st.none()
    | st.booleans()
    | st.integers()
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=30)
)
_keys = st.text(max_size=20) | st.integers() | st.booleans() | st.floats(allow_nan=False)
_data = st.recursive(
    _scalars,
    lambda children: st.lists(children, max_size=6)
    | st.dictionaries(_keys, children, max_size=6),
    max_leaves=25,
)


@settings(max_examples=200, derandomize=True, deadline=None)
@given(_data)
def test_dump_load_round_trip(obj):
    text = dump_yaml(obj)
    assert same(load_yaml_bytes(text.encode("utf-8")), obj), text


@settings(max_examples=200, derandomize=True, deadline=None)
@given(st.lists(st.lists(st.floats(), min_size=1, max_size=6), min_size=1, max_size=6))
def test_matrix_round_trip_and_layout(matrix):
    text = dump_yaml({"m": matrix})
    assert same(load_yaml_bytes(text.encode()), {"m": matrix}), text
    assert all(line.startswith(("m:", "- [", "  ")) for line in text.splitlines()), text


def test_written_numbers_read_back_as_the_same_floats_under_pyyaml():
    """PyYAML's YAML 1.1 resolver (``yaml.safe_load``) reads every number csynth writes
    as the same float csynth's YAML 1.2 loader reads (``1.0e-09``, never ``1e-09``)."""
    import math
    from pathlib import Path

    import numpy as np
    import yaml as pyyaml

    from compliance_synth.cli.pipeline import synthesize_spec

    def same(a, b, where):
        if isinstance(b, float):
            assert type(a) is float and (a == b or (math.isnan(a) and math.isnan(b))), where
        elif isinstance(b, dict):
            assert list(a) == list(b), where
            for k in b:
                same(a[k], b[k], f"{where}.{k}")
        elif isinstance(b, list):
            for k, (x, y) in enumerate(zip(a, b, strict=True)):
                same(x, y, f"{where}[{k}]")
        else:
            assert a == b, where

    rng = np.random.default_rng(16)
    values = [float(v) for v in rng.normal(size=500) * 10.0 ** rng.integers(-300, 300, 500)]
    values += [1e-9, 1e-5, 1e20, 5e-324, 1.7976931348623157e308, 1e16, -0.0]
    text = yaml_writer.dump_yaml({"v": values, "m": [values[:3], values[3:6]]})
    same(pyyaml.safe_load(text), yaml_loader.load_yaml_bytes(text.encode()), "values")
    examples = Path(__file__).resolve().parent.parent / "examples"
    for spec in sorted(examples.glob("*.yaml")):
        kind = "parallel" if "parallel:" in spec.read_text() or "mechanism: parallel" in spec.read_text() else None
        outcome = synthesize_spec(spec, kind or yaml_loader.load_yaml_file(spec).get("mechanism") or "serial",
                                  svg=False)
        assert outcome.exit_code == 0, outcome.message
        same(pyyaml.safe_load(outcome.mechanism_text), yaml_loader.load_yaml_bytes(outcome.mechanism_text.encode()),
             spec.name)
