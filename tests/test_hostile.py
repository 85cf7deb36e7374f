"""Hostile input through the CLI never crashes, hangs, executes or loses data.

Every case runs ``csynth serial``, ``csynth parallel`` or ``csynth verify`` in-process through
``typer.testing.CliRunner`` (this typer vendors click 8.2's runner: ``result.stderr`` and
``result.stdout`` are always captured separately, ``result.output`` is the two interleaved;
there is no ``mix_stderr`` switch).  Each case is its own test, ``@pytest.mark.timeout(20)``
being only a guard against hangs: the refusals themselves are expected in milliseconds.

Contracts checked (docs/formats.md, and README, "Use"): a refused input exits 2 with one stderr line per
problem, each naming the file (and the field path where there is one), never a traceback or
an "internal error", stdout empty, nothing written; outputs are written to a temporary name in
the target folder and renamed, so an earlier output is replaced only by a complete new one.
"""
from __future__ import annotations

import errno
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from compliance_synth.cli.main import app
from compliance_synth import tolerances
from compliance_synth.behaviour.frames import normalization
from compliance_synth.schemas.mechanism import load_mechanism
from compliance_synth.schemas.yaml_loader import load_yaml_bytes
from compliance_synth.schemas.yaml_writer import dump_yaml

from population import compliance_with

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
RUNNER = CliRunner()

C_TEXT = ("compliance:\n"
          "  - [0.58, 0.46, -0.32]\n"
          "  - [0.46, 0.52, -0.34]\n"
          "  - [-0.32, -0.34, 0.28]\n")
K_TEXT = ("stiffness:\n"
          "  - [6, -4, 2]\n"
          "  - [-4, 12, 10]\n"
          "  - [2, 10, 18]\n")
C_PAPER = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
K_PAPER = [[6.0, -4.0, 2.0], [-4.0, 12.0, 10.0], [2.0, 10.0, 18.0]]
COMMANDS = ("serial", "parallel", "verify")


# --------------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------------

@pytest.fixture
def work(tmp_path, monkeypatch):
    """An empty current directory (default outputs land here)."""
    monkeypatch.chdir(tmp_path)
    return tmp_path


def invoke(*args):
    return RUNNER.invoke(app, [str(a) for a in args])


def run(command, path, *extra):
    """Run one command on ``path``; synthesis writes to explicit names in the same folder."""
    path = Path(path)
    if command == "verify":
        return invoke("verify", path, *extra)
    out = path.parent / "out.mechanism.yaml"
    svg = path.parent / "out.svg"
    return invoke(command, path, "-o", out, "--svg", svg, *extra)


def clean(result):
    """No crash: the command ended by SystemExit (or returned), no traceback anywhere."""
    assert result.exception is None or isinstance(result.exception, SystemExit), (
        f"crashed: {result.exception!r}\n{result.output}")
    assert "Traceback" not in result.output
    assert "internal error" not in result.output, result.output


def refused(result, source, field=None, code=2, contains=None):
    """Exit ``code``; every stderr line names ``source``; one of them names ``field``."""
    clean(result)
    assert result.exit_code == code, (result.exit_code, result.stdout, result.stderr)
    assert result.stdout == "", result.stdout
    lines = result.stderr.splitlines()
    assert lines, "no message on stderr"
    for line in lines:
        assert line.startswith(f"{source}: "), f"line does not name the file: {line!r}"
    if field is not None:
        hits = [ln for ln in lines if ln.startswith(f"{source}: {field}")]
        assert hits, f"no stderr line names the field {field!r}: {lines}"
    if contains is not None:
        assert any(contains in ln for ln in lines), (contains, lines)
    return lines


def files_in(folder):
    return sorted(p.name for p in Path(folder).iterdir())


def no_temp_files(folder):
    left = [n for n in files_in(folder) if n.endswith(".tmp") or n.startswith(".")]
    assert not left, f"temporary files left behind: {left}"


@pytest.fixture(scope="module")
def mechanism_files(tmp_path_factory):
    """Real mechanism files written by ``csynth serial|parallel`` on the paper's examples."""
    folder = tmp_path_factory.mktemp("mechanisms")
    out = {}
    for kind in ("serial", "parallel"):
        target = folder / f"{kind}.mechanism.yaml"
        r = invoke(kind, EXAMPLES / f"paper-{kind}.yaml", "-o", target, "--no-svg")
        assert r.exit_code == 0, r.output
        out[kind] = target.read_text()
    return out


def mechanism_doc(mechanism_files, kind):
    return load_yaml_bytes(mechanism_files[kind].encode())


def hostile_file(work, command, data: bytes):
    """Write ``data`` where ``command`` will read it."""
    name = "mech.yaml" if command == "verify" else "spec.yaml"
    path = work / name
    path.write_bytes(data)
    return path


def assert_nothing_written(work, *inputs):
    assert files_in(work) == sorted(Path(p).name for p in inputs), files_in(work)


@pytest.fixture(scope="module", autouse=True)
def _warm_imports():
    """Import the heavy modules once, so timings below measure the refusal, not imports."""
    import compliance_synth.synthesis.core  # noqa: F401
    import compliance_synth.schemas.mechanism  # noqa: F401
    import compliance_synth.schemas.spec  # noqa: F401
    RUNNER.invoke(app, ["verify", str(ROOT / "does-not-exist.yaml")])


# --------------------------------------------------------------------------------------------
# YAML: tags, anchors and aliases, depth, documents, encoding, size
# --------------------------------------------------------------------------------------------

TAG_DOCS = {
    "apply-top": b'!!python/object/apply:os.system ["touch pwned"]\n',
    "apply-value": b'compliance: !!python/object/apply:os.system ["touch pwned"]\n',
    "apply-entry": (C_TEXT.replace("0.58", '!!python/object/apply:os.system ["touch pwned"]')).encode(),
    "apply-mapping": b"compliance: !!python/object/apply:os.system {args: [touch pwned]}\n",
    "new": b'!!python/object/new:os.system ["touch pwned"]\n',
    "name": b"compliance: !!python/name:os.system\n",
    "subprocess": (b'!!python/object/apply:subprocess.check_call [["touch", "pwned"]]\n'),
    "float-tag": C_TEXT.replace("0.58", '!!float "0.58"').encode(),
    "local-tag": C_TEXT.replace("0.58", "!x 0.58").encode(),
    "verbatim": C_TEXT.replace("0.58", "!<tag:yaml.org,2002:float> 0.58").encode(),
}


@pytest.mark.timeout(20)
@pytest.mark.parametrize("doc", list(TAG_DOCS))
@pytest.mark.parametrize("command", COMMANDS)
def test_tags_are_refused_and_never_executed(work, command, doc):
    path = hostile_file(work, command, TAG_DOCS[doc])
    r = run(command, path)
    refused(r, path, contains="tag")
    assert not (work / "pwned").exists(), "a YAML tag executed a command"
    assert_nothing_written(work, path)


BILLION_LAUGHS = b"""a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]
b: &b [*a,*a,*a,*a,*a,*a,*a,*a,*a]
c: &c [*b,*b,*b,*b,*b,*b,*b,*b,*b]
d: &d [*c,*c,*c,*c,*c,*c,*c,*c,*c]
e: &e [*d,*d,*d,*d,*d,*d,*d,*d,*d]
f: &f [*e,*e,*e,*e,*e,*e,*e,*e,*e]
g: &g [*f,*f,*f,*f,*f,*f,*f,*f,*f]
h: &h [*g,*g,*g,*g,*g,*g,*g,*g,*g]
i: &i [*h,*h,*h,*h,*h,*h,*h,*h,*h]
compliance: *i
"""


@pytest.mark.timeout(20)
@pytest.mark.parametrize("command", COMMANDS)
def test_billion_laughs_is_refused_at_once(work, command):
    path = hostile_file(work, command, BILLION_LAUGHS)
    t0 = time.perf_counter()
    r = run(command, path)
    elapsed = time.perf_counter() - t0
    refused(r, path, contains="anchor")
    # refused before anything is expanded (well under 0.1 s here); an expanded bomb (10⁹ items) would take
    # minutes and gigabytes. The bound is loose so that a loaded CI machine never trips it.
    assert elapsed < 5.0, f"an expansion bomb took {elapsed:.2f} s to refuse"
    assert_nothing_written(work, path)


@pytest.mark.timeout(20)
@pytest.mark.parametrize("command", COMMANDS)
def test_a_single_alias_is_refused(work, command):
    # harmless-looking reuse of a row: still refused (an edited alias changes both places)
    text = ("compliance:\n  - &r [0.5, 0.0, 0.0]\n  - [0.0, 0.5, 0.0]\n  - [0.0, 0.0, 1.0]\n"
            "stiffness: *r\n")
    path = hostile_file(work, command, text.encode())
    refused(run(command, path), path, contains="anchor")


@pytest.mark.timeout(20)
@pytest.mark.parametrize("command", COMMANDS)
def test_alias_as_mapping_key_is_refused(work, command):
    path = hostile_file(work, command, b"? &k compliance\n: 1\n*k : 2\n")
    refused(run(command, path), path)


@pytest.mark.timeout(20)
@pytest.mark.parametrize("shape", ["list", "flow-map", "block-list", "in-spec"])
@pytest.mark.parametrize("command", COMMANDS)
def test_100000_deep_nesting_is_refused_without_recursion(work, command, shape):
    n = 100_000
    data = {
        "list": b"[" * n + b"]" * n,
        "flow-map": b"{a: " * n + b"1" + b"}" * n,
        "block-list": b"".join(b"  " * i + b"-\n" for i in range(2000)) + b"  " * 2000 + b"- 1\n",
        "in-spec": C_TEXT.encode() + b"fixed:\n  J1: " + b"[" * n + b"]" * n + b"\n",
    }[shape]
    path = hostile_file(work, command, data)
    t0 = time.perf_counter()
    r = run(command, path)
    refused(r, path)
    assert time.perf_counter() - t0 < 10.0  # no recursion, no quadratic scan: ~0.1 s here
    assert_nothing_written(work, path)


@pytest.mark.timeout(20)
@pytest.mark.parametrize("variant", ["two-specs", "empty-second", "end-marker-then-doc"])
@pytest.mark.parametrize("command", COMMANDS)
def test_multi_document_stream_is_refused(work, command, variant, mechanism_files):
    first = mechanism_files["serial"] if command == "verify" else C_TEXT
    data = {
        "two-specs": first + "---\n" + first,
        "empty-second": first + "---\n",
        "end-marker-then-doc": first + "...\n---\n" + first,
    }[variant]
    path = hostile_file(work, command, data.encode())
    refused(run(command, path), path, contains="document")
    assert_nothing_written(work, path)


@pytest.mark.timeout(20)
@pytest.mark.parametrize("variant", ["latin1", "utf16", "lone-surrogate", "overlong", "truncated"])
@pytest.mark.parametrize("command", COMMANDS)
def test_non_utf8_bytes_are_refused(work, command, variant):
    base = C_TEXT.encode()
    data = {
        "latin1": base + "units: {length: µm, force: N}\n".encode("latin-1"),
        "utf16": C_TEXT.encode("utf-16"),
        "lone-surrogate": base + b"units: {length: \xed\xa0\x80, force: N}\n",
        "overlong": base + b"units: {length: \xc0\xaf, force: N}\n",
        "truncated": base + b"units: {length: \xe2\x82, force: N}\n",
    }[variant]
    path = hostile_file(work, command, data)
    refused(run(command, path), path)
    assert_nothing_written(work, path)


@pytest.mark.timeout(20)
@pytest.mark.parametrize("variant", ["all-bytes", "random", "nul-in-spec", "escape-seqs", "elf"])
@pytest.mark.parametrize("command", COMMANDS)
def test_binary_garbage_is_refused(work, command, variant):
    rng = np.random.default_rng(7)
    data = {
        "all-bytes": bytes(range(256)) * 8,
        "random": rng.integers(0, 256, 65536, dtype=np.uint8).tobytes(),
        "nul-in-spec": C_TEXT.encode().replace(b"0.58", b"0.5\x008"),
        "escape-seqs": C_TEXT.encode() + b"units: {length: \x1b[2J\x1b]0;owned\x07, force: N}\n",
        "elf": b"\x7fELF\x02\x01\x01" + bytes(64),
    }[variant]
    path = hostile_file(work, command, data)
    lines = refused(run(command, path), path)
    assert "\x1b" not in "".join(lines), "terminal escape sequences echoed to stderr"
    assert_nothing_written(work, path)


@pytest.mark.timeout(20)
@pytest.mark.parametrize("variant", ["comment-padding", "one-long-line", "huge-list"])
@pytest.mark.parametrize("command", COMMANDS)
def test_2mb_file_is_refused(work, command, variant):
    size = 2 * 1024 * 1024
    base = C_TEXT.encode()
    data = {
        "comment-padding": base + b"#" + b" " * size + b"\n",
        "one-long-line": base + b"units: {length: '" + b"m" * size + b"', force: N}\n",
        "huge-list": base + b"seed: [" + b"0, " * (size // 3) + b"0]\n",
    }[variant]
    path = hostile_file(work, command, data)
    t0 = time.perf_counter()
    refused(run(command, path), path, contains="large")
    assert time.perf_counter() - t0 < 10.0  # refused by its size, before parsing: ~0.1 s here
    assert_nothing_written(work, path)


@pytest.mark.timeout(20)
@pytest.mark.parametrize("command", COMMANDS)
def test_endless_device_is_refused(work, command):
    if not Path("/dev/zero").exists():
        pytest.skip("no /dev/zero")
    r = invoke(command, "/dev/zero", *(["--no-svg", "-o", work / "o.yaml"] if command != "verify" else []))
    refused(r, "/dev/zero")
    assert files_in(work) == []


CLI_SCRIPT = "import sys; from compliance_synth.cli.main import main; sys.argv[0] = 'csynth'; main()"


@pytest.mark.timeout(60)
@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
@pytest.mark.parametrize("command", ["serial", "verify"])
def test_a_fifo_is_refused_not_waited_on(work, command):
    """A FIFO as the spec or the mechanism file, with nobody writing to it, is exit 2
    "not a regular file" instead of a process blocked forever (``-`` is the way to stream).  A
    real process, so that a hang fails this test (timeout) instead of freezing the suite."""
    fifo = work / "f.yaml"
    os.mkfifo(fifo)
    p = subprocess.run([sys.executable, "-c", CLI_SCRIPT, command, str(fifo)], capture_output=True, text=True,
                       timeout=30, stdin=subprocess.DEVNULL, env=dict(os.environ, PYTHONPATH=str(ROOT)))
    assert p.returncode == 2, p.stderr
    lines = p.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"{fifo}: ") and "not a regular file" in lines[0], lines


@pytest.mark.timeout(20)
@pytest.mark.parametrize("data", [b"", b"\n", b"# only a comment\n", b"---\n", b"~\n", b"[]\n", b"42\n",
                                  b"'compliance'\n", b"- compliance\n", b"\xef\xbb\xbf"])
@pytest.mark.parametrize("command", COMMANDS)
def test_empty_and_non_mapping_documents_are_refused(work, command, data):
    path = hostile_file(work, command, data)
    refused(run(command, path), path)
    assert_nothing_written(work, path)


@pytest.mark.timeout(20)
@pytest.mark.parametrize("command", COMMANDS)
def test_missing_file_and_folder_as_input(work, command):
    (work / "adir").mkdir()
    for target in (work / "missing.yaml", work / "adir"):
        r = run(command, target) if command == "verify" else invoke(command, target, "--no-svg",
                                                                    "-o", work / "o.yaml")
        refused(r, target)
    assert files_in(work) == ["adir"]


# --------------------------------------------------------------------------------------------
# Numbers: NaN, inf, overflow, huge ints, booleans and strings where numbers belong
# --------------------------------------------------------------------------------------------

BAD_NUMBERS = {
    "nan": ".nan",
    "NaN": ".NaN",
    "inf": ".inf",
    "-inf": "-.Inf",
    "1e400": "1e400",
    "-1e400": "-1e400",
    "10**400": "1" + "0" * 400,
    "-10**400": "-1" + "0" * 400,
    "hex-huge": "0x" + "f" * 300,
    "true": "true",
    "False": "False",
    "null": "null",
    "quoted": "'0.58'",
    "double-quoted": '"0.58"',
    "sexagesimal": "1:30",
    "yes": "yes",
    "on": "on",
    "1_000": "1_000",
    "binary-literal": "0b101",
    "date": "2001-12-14",
    "list": "[0.58]",
    "mapping": "{x: 0.58}",
}

# (field path as the message names it, spec text with the slot written as {v})
SPEC_SLOTS = {
    "serial": [
        ("compliance", C_TEXT.replace("0.58", "{v}")),
        ("compliance", C_TEXT.replace("0.28", "{v}")),
        ("fixed.J1", C_TEXT + "fixed: {{J1: [{v}, -2.0]}}\n"),
        ("fixed.J5", C_TEXT + "fixed: {{J1: [-2.0, -2.0], J5: [2.0, {v}]}}\n"),
        ("construction.l12.point", C_TEXT + "construction: {{l12: {{point: [{v}, 0], direction: [1, 1]}}}}\n"),
        ("construction.l34.direction", C_TEXT + "construction: {{l34: {{point: [1, 0], direction: [{v}, 1]}}}}\n"),
        ("construction.J5", C_TEXT + "construction: {{J5: [2.0, {v}]}}\n"),
    ],
    "parallel": [
        ("stiffness", K_TEXT.replace("12", "{v}")),
        ("compliance", C_TEXT.replace("0.52", "{v}")),
        ("fixed.S1.point", K_TEXT + "fixed: {{S1: {{point: [{v}, 0], direction: [1, 0]}}}}\n"),
        ("fixed.S2.direction", K_TEXT + "fixed: {{S2: {{point: [0, 0], direction: [1, {v}]}}}}\n"),
        ("construction.T12", K_TEXT + "construction: {{T12: [1, {v}]}}\n"),
        ("construction.l5.point", K_TEXT + "construction: {{l5: {{point: [{v}, -0.5], direction: [1, 0]}}}}\n"),
    ],
}


def _covered(slot, label):
    """Which (slot, bad number) pairs run: every third, rotating, so that every slot meets a third of
    the bad numbers and every bad number meets slots of both kinds in specs and in mechanism files
    (one reader refuses them all alike; the full product, 457 cases, with ``CSYNTH_LARGE=1``)."""
    return os.environ.get("CSYNTH_LARGE") == "1" or (slot + list(BAD_NUMBERS).index(label)) % 3 == 0


def _spec_cases():
    slots = [(kind, field, template) for kind, kinds_slots in SPEC_SLOTS.items() for field, template in kinds_slots]
    for k, (kind, field, template) in enumerate(slots):
        for label in BAD_NUMBERS:
            if _covered(k, label):
                yield pytest.param(kind, field, template, label, id=f"{kind}-{field}-{label}")


@pytest.mark.timeout(20)
@pytest.mark.parametrize("kind, field, template, label", list(_spec_cases()))
def test_bad_number_in_spec_is_rejected_with_field_path(work, kind, field, template, label):
    path = work / "spec.yaml"
    path.write_text(template.format(v=BAD_NUMBERS[label]))
    lines = refused(run(kind, path), path, field=field)
    assert len(lines) == 1, f"expected one problem on one line, got {lines}"
    assert_nothing_written(work, path)


def _mechanism_slots():
    """(kind, field path, setter on the loaded document)."""
    def joint(i, key, j=None):
        def s(doc, v):
            if j is None:
                doc["joints"][i][key] = v
            else:
                doc["joints"][i][key][j] = v
        return s

    def spring(i, key, j=None):
        def s(doc, v):
            if j is None:
                doc["springs"][i][key] = v
            else:
                doc["springs"][i][key][j] = v
        return s

    def target(form, i, j):
        def s(doc, v):
            doc["target"][form][i][j] = v
        return s

    def achieved(key):
        def s(doc, v):
            doc["achieved"][key] = v
        return s

    return [
        ("serial", "joints[1].compliance", joint(1, "compliance")),
        ("serial", "joints[2].position", joint(2, "position", 0)),
        ("serial", "target.compliance", target("compliance", 1, 1)),
        ("serial", "achieved.error", achieved("error")),
        ("parallel", "springs[0].stiffness", spring(0, "stiffness")),
        ("parallel", "springs[3].direction", spring(3, "direction", 1)),
        ("parallel", "springs[4].point", spring(4, "point", 0)),
        ("parallel", "target.stiffness", target("stiffness", 2, 2)),
    ]


def _mechanism_cases():
    for k, (kind, field, setter) in enumerate(_mechanism_slots()):
        for label in BAD_NUMBERS:
            if label == "null" and field.split(".")[-1] in ("compliance", "stiffness", "error"):
                continue  # an optional key: null is the same as leaving it out
            if not (_covered(k, label) or label == "null"):  # null: only a few slots take it at all
                continue
            yield pytest.param(kind, field, setter, label, id=f"{kind}-{field}-{label}")


_MARK = "__SLOT__"


@pytest.mark.timeout(20)
@pytest.mark.parametrize("kind, field, setter, label", list(_mechanism_cases()))
def test_bad_number_in_mechanism_is_rejected_with_field_path(work, mechanism_files, kind, field,
                                                             setter, label):
    doc = mechanism_doc(mechanism_files, kind)
    setter(doc, _MARK)
    text = dump_yaml(doc).replace(_MARK, BAD_NUMBERS[label])
    path = work / "mech.yaml"
    path.write_text(text)
    lines = refused(run("verify", path), path, field=field)
    assert len(lines) == 1, f"expected one problem on one line, got {lines}"


@pytest.mark.timeout(20)
@pytest.mark.parametrize("value", ["-1", "3.0", "1e3", "true", "'3'", "1:30", "yes", ".nan", "[1]"])
@pytest.mark.parametrize("kind", ["serial", "parallel"])
def test_bad_seed_in_spec_is_rejected(work, kind, value):
    path = work / "spec.yaml"
    path.write_text((C_TEXT if kind == "serial" else K_TEXT) + f"seed: {value}\n")
    lines = refused(run(kind, path), path, field="seed")
    assert len(lines) == 1


@pytest.mark.timeout(20)
@pytest.mark.parametrize("value", [str(2 ** 63), str(2 ** 64), "1" + "0" * 400])
@pytest.mark.parametrize("kind", ["serial", "parallel"])
def test_huge_seed_in_spec_is_accepted_or_rejected_cleanly(work, kind, value):
    """A seed is "a non-negative integer": a huge one is either used or refused naming
    ``seed`` -- never an internal error (numpy's generators take any non-negative int)."""
    path = work / "spec.yaml"
    path.write_text((C_TEXT if kind == "serial" else K_TEXT) + f"seed: {value}\n")
    r = run(kind, path)
    clean(r)
    if r.exit_code == 0:
        assert load_mechanism(work / "out.mechanism.yaml").settings.seed == int(value)
    else:
        refused(r, path, field="seed")


@pytest.mark.timeout(20)
@pytest.mark.parametrize("value", [str(2 ** 63), str(2 ** 64), "1" + "0" * 400])
def test_huge_seed_option_is_accepted_or_rejected_cleanly(work, value):
    path = work / "spec.yaml"
    path.write_text(C_TEXT)
    r = run("serial", path, "--seed", value)
    clean(r)
    assert r.exit_code in (0, 2), r.output
    if r.exit_code == 2:
        assert "seed" in r.stderr


@pytest.mark.timeout(20)
@pytest.mark.parametrize("tol", ["nan", "-1", "-inf", "abc", "1e400x"])
def test_bad_tolerance_option_is_refused(work, mechanism_files, tol):
    path = work / "mech.yaml"
    path.write_text(mechanism_files["serial"])
    r = invoke("verify", path, "--tol", tol)
    clean(r)
    assert r.exit_code == 2, r.output


# --------------------------------------------------------------------------------------------
# Units: a behaviour in µm is fine; κ beyond the limit is numerically singular
# --------------------------------------------------------------------------------------------

def _micrometre_compliance():
    S = np.diag([1e-6, 1e-6, 1.0])
    return S @ np.array(C_PAPER) @ S


@pytest.mark.timeout(20)
@pytest.mark.parametrize("kind", ["serial", "parallel"])
@pytest.mark.parametrize("form", ["compliance", "stiffness"])
def test_micrometre_spec_with_small_kappa_is_fine(work, kind, form):
    C = _micrometre_compliance()
    if form == "compliance":
        M = C
    else:  # the stiffness of the same behaviour in µm: K' = S⁻¹ K S⁻¹
        Si = np.diag([1e6, 1e6, 1.0])
        M = Si @ np.array(K_PAPER) @ Si
    n = normalization(M, form)
    assert np.linalg.cond(M) > 1e12, "the raw matrix should look hopeless"
    assert n.kappa < 10  # intrinsically benign (the paper's behaviour: κ ≈ 2.8)
    path = work / "um.yaml"
    path.write_text(dump_yaml({form: M.tolist(), "units": {"length": "µm", "force": "N"}}))
    r = run(kind, path)
    clean(r)
    assert r.exit_code == 0, r.output
    v = invoke("verify", work / "out.mechanism.yaml")
    assert v.exit_code == 0, v.output
    mech = load_mechanism(work / "out.mechanism.yaml")
    assert mech.units["length"] == "µm"
    assert np.all(mech.values > 0)


@pytest.mark.timeout(20)
@pytest.mark.parametrize("kind", ["serial", "parallel"])
def test_micrometre_spec_with_kappa_2_is_fine(work, kind):
    rng = np.random.default_rng(2)
    C, centre, ell = compliance_with(rng, 2.0, 1.0, length_scale=1e-6)
    assert np.linalg.cond(C) > 1e12
    path = work / "um.yaml"
    path.write_text(dump_yaml({"compliance": C.tolist()}))
    r = run(kind, path)
    clean(r)
    assert r.exit_code == 0, r.output
    assert invoke("verify", work / "out.mechanism.yaml").exit_code == 0


@pytest.mark.timeout(20)
@pytest.mark.parametrize("factor", [1.5, 10.0, 1e4])
@pytest.mark.parametrize("kind", ["serial", "parallel"])
@pytest.mark.parametrize("form", ["compliance", "stiffness"])
def test_kappa_beyond_limit_is_numerically_singular(work, kind, form, factor):
    rng = np.random.default_rng(int(factor))
    kappa = tolerances.KAPPA_LIMIT * factor
    C, _, _ = compliance_with(rng, kappa, 0.0, length_scale=1e-3)
    if form == "stiffness":
        # built exactly in stiffness form (the centre is at the origin: K = diag-block inverse)
        D = C[:2, :2]
        M = np.zeros((3, 3))
        M[:2, :2] = np.linalg.inv(D)
        M[2, 2] = 1.0 / C[2, 2]
        M = 0.5 * (M + M.T)
    else:
        M = C
    assert normalization(M, form).kappa > tolerances.KAPPA_LIMIT
    path = work / "k.yaml"
    path.write_text(dump_yaml({form: M.tolist()}))
    lines = refused(run(kind, path), path, field=form, contains="numerically singular")
    assert len(lines) == 1
    assert_nothing_written(work, path)


# --------------------------------------------------------------------------------------------
# Valid but absurd geometry: never an internal error, a traceback or warning noise
# --------------------------------------------------------------------------------------------

@pytest.mark.timeout(20)
@pytest.mark.parametrize("kind, fixed", [
    ("serial", "{J1: [1e200, 0]}"),
    ("serial", "{J1: [1e300, 1e300]}"),
    ("serial", "{J1: [1e308, 0]}"),
    ("serial", "{J1: [-1.7976931348623157e308, 1.7976931348623157e308]}"),
    ("serial", "{J1: [5e-324, 0], J5: [1e300, 5e-324]}"),
    ("serial", "{J1: [1e150, 0], J5: [-1e150, 0]}"),
    ("parallel", "{S1: {point: [1e300, 1e300], direction: [1e-300, 1]}}"),
    ("parallel", "{S1: {point: [1e200, 0], direction: [0, 1]}}"),
    ("parallel", "{S1: {point: [1e308, -1e308], direction: [1, 1]}}"),
])
def test_far_fixed_component_never_an_internal_error(work, kind, fixed):
    """A fixed joint or spring 1e200 m away is valid (finite) input far outside the envelope:
    realized or exit 3 with a reason, never "internal error"."""
    path = work / "spec.yaml"
    path.write_text((C_TEXT if kind == "serial" else K_TEXT) + f"fixed: {fixed}\n")
    r = run(kind, path)
    clean(r)
    assert r.exit_code in (0, 3), r.output
    if r.exit_code == 3:
        refused(r, path, code=3)


@pytest.mark.timeout(20)
@pytest.mark.parametrize("scale", ["1e-300", "1e-200", "5e-324", "1e200", "1e300", "1.7976931348623157e308"])
def test_fixed_spring_direction_is_any_non_zero_vector(work, scale):
    """docs/formats.md: a spring axis direction is "any non-zero vector".  The axis through the
    origin along (1, 1) is realized for the paper's stiffness (it passes 1.6 ℓ from the
    centre, inside the envelope); the same axis written with a tiny or huge direction vector
    must give the same mechanism."""
    ref = work / "ref.yaml"
    ref.write_text(K_TEXT + "fixed: {S1: {point: [0, 0], direction: [1, 1]}}\n")
    r0 = invoke("parallel", ref, "-o", work / "ref.mechanism.yaml", "--no-svg")
    assert r0.exit_code == 0, r0.output
    path = work / "spec.yaml"
    path.write_text(K_TEXT + f"fixed: {{S1: {{point: [0, 0], direction: [{scale}, {scale}]}}}}\n")
    r = run("parallel", path)
    clean(r)
    assert r.exit_code == 0, r.output
    a = load_mechanism(work / "ref.mechanism.yaml")
    b = load_mechanism(work / "out.mechanism.yaml")
    np.testing.assert_allclose(b.values, a.values, rtol=1e-9)


REAL_PROCESS_SCRIPT = """
import sys
from compliance_synth.cli.main import main
sys.argv = ["csynth", "serial", sys.argv[1], "-o", sys.argv[2], "--no-svg"]
main()
"""


@pytest.mark.timeout(60)
@pytest.mark.parametrize("spec_text", [
    C_TEXT + "fixed: {J1: [1e308, 0]}\n",                                    # far fixed joint
    "compliance: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 3.1481817113766174e-262]]\n",
], ids=["far-fixed-joint", "tiny-c_phi"])
def test_stderr_is_one_line_per_problem_in_a_real_process(work, spec_text):
    """In a real process (pytest's warning capture cannot hide anything there): success prints
    nothing on stderr, a refusal exactly one line naming the file -- no numpy RuntimeWarnings
    with source lines."""
    path = work / "spec.yaml"
    path.write_text(spec_text)
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    env.pop("PYTHONWARNINGS", None)
    p = subprocess.run([sys.executable, "-c", REAL_PROCESS_SCRIPT, str(path), str(work / "o.yaml")],
                       capture_output=True, text=True, env=env, timeout=50)
    assert "Traceback" not in p.stderr
    lines = p.stderr.splitlines()
    assert p.returncode in (0, 2, 3), p.stderr
    if p.returncode == 0:
        assert lines == [], lines
    else:
        assert len(lines) == 1 and lines[0].startswith(f"{path}: "), lines


# --------------------------------------------------------------------------------------------
# Output safety
# --------------------------------------------------------------------------------------------

EARLIER_MECH = "earlier mechanism file\n"
EARLIER_SVG = "<svg>earlier</svg>\n"


@pytest.fixture
def earlier(work):
    """A valid spec and earlier outputs of the same names."""
    spec = work / "spec.yaml"
    spec.write_text(C_TEXT)
    mech, svg = work / "out.mechanism.yaml", work / "out.svg"
    mech.write_text(EARLIER_MECH)
    svg.write_text(EARLIER_SVG)
    return spec, mech, svg


def _intact(mech, svg):
    assert mech.read_text() == EARLIER_MECH, "the earlier mechanism file was damaged"
    assert svg.read_text() == EARLIER_SVG, "the earlier diagram was damaged"


@pytest.mark.timeout(20)
def test_outputs_replace_earlier_files_on_success(earlier):
    spec, mech, svg = earlier
    r = run("serial", spec)
    assert r.exit_code == 0, r.output
    load_mechanism(mech)
    assert svg.read_text().lstrip().startswith("<?xml") or "<svg" in svg.read_text()
    no_temp_files(spec.parent)


@pytest.mark.timeout(20)
def test_rename_failure_keeps_earlier_files(earlier, monkeypatch):
    spec, mech, svg = earlier

    def failing_replace(src, dst, *a, **k):
        raise OSError(errno.EIO, "Input/output error")

    monkeypatch.setattr(os, "replace", failing_replace)
    r = run("serial", spec)
    monkeypatch.undo()
    lines = refused(r, mech, code=2, contains="cannot write")
    assert len(lines) == 1
    _intact(mech, svg)
    no_temp_files(spec.parent)


@pytest.mark.timeout(20)
def test_second_rename_failure_leaves_no_temp_and_complete_files(earlier, monkeypatch, second_rename_fails):
    spec, mech, svg = earlier
    calls = second_rename_fails
    r = run("serial", spec)
    monkeypatch.undo()
    clean(r)
    assert r.exit_code == 2
    no_temp_files(spec.parent)
    # all or nothing: the mechanism renamed first is put back, both files are the earlier ones
    assert mech.read_text() == EARLIER_MECH
    assert svg.read_text() == EARLIER_SVG
    assert [Path(c).name for c in calls[:2]] == [mech.name, svg.name]


@pytest.mark.timeout(20)
@pytest.mark.parametrize("which", [0, 1])
def test_disk_full_while_writing_keeps_earlier_files(earlier, monkeypatch, which):
    """The write itself fails half-way (ENOSPC) on the mechanism file or on the diagram."""
    spec, mech, svg = earlier
    real_fdopen = os.fdopen
    opened = []

    def torn_fdopen(fd, *a, **k):
        fh = real_fdopen(fd, *a, **k)
        opened.append(fh)
        if len(opened) - 1 != which:
            return fh
        real_write = fh.write

        class Torn:
            def __getattr__(self, name):
                return getattr(fh, name)

            def __enter__(self):
                return self

            def __exit__(self, *exc):
                fh.close()
                return False

            def write(self, text):
                real_write(text[: len(text) // 2])
                fh.flush()
                raise OSError(errno.ENOSPC, "No space left on device")

        return Torn()

    monkeypatch.setattr(os, "fdopen", torn_fdopen)
    r = run("serial", spec)
    monkeypatch.undo()
    lines = refused(r, (mech, svg)[which], code=2, contains="No space left")
    assert len(lines) == 1
    _intact(mech, svg)
    no_temp_files(spec.parent)


@pytest.mark.timeout(20)
def test_fsync_failure_keeps_earlier_files(earlier, monkeypatch):
    spec, mech, svg = earlier

    def failing_fsync(fd):
        raise OSError(errno.EIO, "Input/output error")

    monkeypatch.setattr(os, "fsync", failing_fsync)
    r = run("serial", spec)
    monkeypatch.undo()
    refused(r, mech, code=2, contains="cannot write")
    _intact(mech, svg)
    no_temp_files(spec.parent)


@pytest.mark.timeout(20)
def test_interrupt_while_writing_keeps_earlier_files(earlier, monkeypatch):
    """Ctrl-C between writing the two temporary files: nothing replaced, no temp left."""
    spec, mech, svg = earlier
    real = os.fsync
    calls = []

    def interrupted(fd):
        calls.append(fd)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(fd)

    monkeypatch.setattr(os, "fsync", interrupted)
    try:
        r = run("serial", spec)
    except KeyboardInterrupt:
        pass
    else:  # click turns Ctrl-C into "Aborted!" and exit 1
        assert r.exit_code != 0 and "Traceback" not in r.output
    monkeypatch.undo()
    assert len(calls) == 2
    _intact(mech, svg)
    no_temp_files(spec.parent)


@pytest.mark.timeout(20)
@pytest.mark.parametrize("kind", ["serial", "parallel"])
def test_svg_renderer_failure_keeps_earlier_files(earlier, monkeypatch, kind):
    spec, mech, svg = earlier
    if kind == "parallel":
        spec.write_text(K_TEXT)
    import compliance_synth.diagram as diagram

    def broken(*a, **k):
        raise RuntimeError("renderer exploded")

    monkeypatch.setattr(diagram, "render_svg", broken)
    r = run(kind, spec)
    monkeypatch.undo()
    assert r.exception is None or isinstance(r.exception, SystemExit), r.exception
    assert "Traceback" not in r.output
    assert r.exit_code != 0
    assert len(r.stderr.splitlines()) == 1 and r.stderr.startswith(f"{spec}: ")
    _intact(mech, svg)
    no_temp_files(spec.parent)


@pytest.mark.timeout(20)
@pytest.mark.parametrize("spec_text, code", [
    (C_TEXT.replace("0.28", "-0.28"), 2),                        # not positive definite
    (C_TEXT + "fixed: {J1: [-2.0, -2.0], J5: [-2.0, -2.0]}\n", 2),  # coincident fixed joints
    (C_TEXT + "fixed: {J1: [-2.0, -2.0], J5: [2.0, -2.0]}\nconstruction:\n"
     "  l12: {point: [-2, -2], direction: [1, 1]}\n  l34: {point: [1, 0], direction: [0, 1]}\n"
     "  l23: {point: [0, 5], direction: [1, 0]}\n", 3),           # inadmissible explicit choice
])
def test_failed_spec_keeps_earlier_files(earlier, spec_text, code):
    spec, mech, svg = earlier
    spec.write_text(spec_text)
    refused(run("serial", spec), spec, code=code)
    _intact(mech, svg)
    no_temp_files(spec.parent)


@pytest.mark.timeout(20)
@pytest.mark.parametrize("which", ["mechanism", "svg"])
def test_missing_output_folder_is_exit_2_and_keeps_earlier_file(earlier, which):
    spec, mech, svg = earlier
    missing = spec.parent / "no" / "such" / "folder"
    args = ["-o", missing / "m.yaml", "--svg", svg] if which == "mechanism" else \
        ["-o", mech, "--svg", missing / "d.svg"]
    r = invoke("serial", spec, *args)
    lines = refused(r, missing / ("m.yaml" if which == "mechanism" else "d.svg"), code=2,
                    contains="cannot write")
    assert len(lines) == 1
    _intact(mech, svg)
    no_temp_files(spec.parent)
    assert not (spec.parent / "no").exists()


@pytest.mark.timeout(20)
def test_output_folder_under_a_regular_file_is_exit_2(earlier):
    """A folder that cannot exist (its parent is a regular file): works even as root."""
    spec, mech, svg = earlier
    blocker = spec.parent / "plain-file"
    blocker.write_text("not a folder\n")
    r = invoke("serial", spec, "-o", blocker / "m.yaml", "--svg", svg)
    refused(r, blocker / "m.yaml", code=2, contains="cannot write")
    assert blocker.read_text() == "not a folder\n"
    _intact(mech, svg)
    no_temp_files(spec.parent)


@pytest.mark.timeout(20)
def test_read_only_output_folder_is_exit_2(earlier, tmp_path):
    if os.name != "posix" or os.geteuid() == 0:
        pytest.skip("root ignores folder permissions (covered by the regular-file variant)")
    spec, mech, svg = earlier
    ro = spec.parent / "ro"
    ro.mkdir()
    (ro / "m.yaml").write_text(EARLIER_MECH)
    ro.chmod(0o555)
    try:
        r = invoke("serial", spec, "-o", ro / "m.yaml", "--svg", svg)
        refused(r, ro / "m.yaml", code=2, contains="cannot write")
        assert (ro / "m.yaml").read_text() == EARLIER_MECH
        assert files_in(ro) == ["m.yaml"]
        _intact(mech, svg)
    finally:
        ro.chmod(0o755)


@pytest.mark.timeout(20)
def test_output_path_that_is_a_folder_is_exit_2(earlier):
    spec, mech, svg = earlier
    folder = spec.parent / "iam-a-folder"
    folder.mkdir()
    (folder / "keep.txt").write_text("keep\n")
    r = invoke("serial", spec, "-o", folder, "--svg", svg)
    refused(r, folder, code=2, contains="cannot write")
    assert files_in(folder) == ["keep.txt"]
    _intact(mech, svg)
    no_temp_files(spec.parent)


@pytest.mark.timeout(20)
@pytest.mark.parametrize("alias", ["same", "dot", "dotdot"])
def test_mechanism_and_diagram_to_the_same_file_never_lose_the_mechanism(earlier, alias):
    """``-o X --svg X`` (or an alias of X): the diagram must not silently replace the
    mechanism file -- either a usage error (exit 2, nothing written) or the file at -o is
    the mechanism."""
    spec, mech, svg = earlier
    (spec.parent / "sub").mkdir()
    other = {"same": mech, "dot": Path(".") / mech.name,
             "dotdot": Path("sub") / ".." / mech.name}[alias]
    r = invoke("serial", spec, "-o", mech.name, "--svg", other)
    clean(r)
    if r.exit_code == 0:
        load_mechanism(mech)  # the mechanism must be what -o holds
    else:
        assert r.exit_code == 2, r.output
        assert mech.read_text() == EARLIER_MECH
    no_temp_files(spec.parent)


@pytest.mark.timeout(20)
def test_new_outputs_get_ordinary_permissions(work):
    """A written mechanism file is an ordinary file: mode 0o666 & ~umask like any file a
    tool creates (not the 0o600 of a temporary file), so collaborators and CI can read it."""
    spec = work / "spec.yaml"
    spec.write_text(C_TEXT)
    old = os.umask(0o022)
    try:
        r = run("serial", spec)
    finally:
        os.umask(old)
    assert r.exit_code == 0, r.output
    for name in ("out.mechanism.yaml", "out.svg"):
        mode = (work / name).stat().st_mode & 0o777
        assert mode == 0o644, f"{name} has mode {oct(mode)}"
