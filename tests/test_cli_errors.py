"""Every bad input, through the CLI (README, "Use").

For each: exit code 2, one line on stderr per error, each naming the spec file and the field
path (``spec.yaml: fixed.J7: unknown joint (expected J1..J5)``), no traceback, nothing on stdout,
and no file written in the working folder (the test runs with the working folder = tmp_path,
which holds only the spec).  Then the outputs: a missing or read-only output folder is exit 2
and an earlier file of the same name is left intact.

The installed Typer (0.29) vendors its own Click; its ``CliRunner`` keeps stdout and stderr
apart (``result.stdout`` / ``result.stderr``) and has no ``mix_stderr`` argument.
"""
from __future__ import annotations

import os
import shutil
import stat
import subprocess
import sys
from types import SimpleNamespace

import pytest
from typer.testing import CliRunner

from compliance_synth.cli.main import app

C_GOOD = "compliance:\n  - [0.58, 0.46, -0.32]\n  - [0.46, 0.52, -0.34]\n  - [-0.32, -0.34, 0.28]\n"
K_GOOD = "stiffness:\n  - [6, -4, 2]\n  - [-4, 12, 10]\n  - [2, 10, 18]\n"


def matrix(form, rows):
    return f"{form}: [{', '.join('[' + ', '.join(r) + ']' for r in rows)}]\n"


def compliance(*rows):
    return matrix("compliance", rows)


def stiffness(*rows):
    return matrix("stiffness", rows)


I3 = (("1", "0", "0"), ("0", "1", "0"), ("0", "0", "1"))


def with_entry(value, form=compliance):
    """The identity with its (2, 2) entry replaced by ``value`` (as YAML text)."""
    return form(("1", "0", "0"), ("0", value, "0"), ("0", "0", "1"))


# (id, command, spec text, field path the message must name (None: about the file itself),
#  words the message must contain, number of error lines)
SPEC_CASES = [
    # files
    ("empty file", "serial", "", None, ["empty"], 1),
    ("only a comment", "serial", "# nothing here\n", None, ["empty"], 1),
    ("YAML syntax error", "serial", "compliance: [[1, 0, 0\nseed: 1\n", None, ["line"], 1),
    ("tab indentation", "serial", "compliance:\n\t- [1, 0, 0]\n", None, ["line"], 1),
    ("not UTF-8", "serial", b"compliance: \xff\xfe\n", None, [], 1),
    ("top level is a list", "serial", "- 1\n- 2\n", None, ["mapping"], 1),
    ("duplicate key", "serial", C_GOOD + C_GOOD, None, ["duplicate", "compliance"], 1),
    ("anchor", "serial", "x: &a 1\n" + C_GOOD, None, ["anchor"], 1),
    ("tag", "serial", "compliance: !!python/object:os.system [[1]]\n", None, ["tag"], 1),
    ("two documents", "serial", C_GOOD + "---\n" + C_GOOD, None, ["document"], 1),
    # keys
    ("misspelled key", "serial", C_GOOD.replace("compliance", "complience"), "complience", [], None),
    ("unknown key", "serial", C_GOOD + "colour: red\n", "colour", ["unknown"], 1),
    ("unknown nested key", "serial", C_GOOD + "units: {length: m, force: N, time: s}\n", "units.time",
     ["unknown"], 1),
    ("two errors, one line", "serial", C_GOOD + "colour: red\nseed: -1\n", None, ["and 1 more problem"], 1),
    # shapes
    ("2x3 matrix", "serial", compliance(("1", "0", "0"), ("0", "1", "0")), "compliance", [], 1),
    ("row of 4", "serial", compliance(("1", "0", "0", "0"), ("0", "1", "0"), ("0", "0", "1")), "compliance",
     ["row 1"], 1),
    ("row of 2", "serial", compliance(("1", "0", "0"), ("0", "1"), ("0", "0", "1")), "compliance", ["row 2"], 1),
    ("4x3 matrix", "serial", compliance(*I3, ("0", "0", "0")), "compliance", [], 1),
    ("scalar matrix", "serial", "compliance: 3\n", "compliance", [], 1),
    ("mapping matrix", "serial", "compliance: {a: 1}\n", "compliance", [], 1),
    # numbers
    ("non-numeric entry", "serial", with_entry("abc"), "compliance", ["row 2"], 1),
    ("NaN entry", "serial", with_entry(".nan"), "compliance", ["finite"], 1),
    ("inf entry", "serial", with_entry(".inf"), "compliance", ["finite"], 1),
    ("-inf entry", "serial", with_entry("-.inf"), "compliance", ["finite"], 1),
    ("overflowing float", "serial", with_entry("1e400"), "compliance", ["finite"], 1),
    ("integer too large", "serial", with_entry("1" + "0" * 400), "compliance", [], 1),
    ("quoted number", "serial", with_entry('"1.0"'), "compliance", [], 1),
    ("single-quoted number", "serial", with_entry("'1'"), "compliance", [], 1),
    ("boolean true", "serial", with_entry("true"), "compliance", [], 1),
    ("boolean false", "serial", with_entry("false"), "compliance", [], 1),
    ("null entry", "serial", with_entry("null"), "compliance", [], 1),
    ("sexagesimal is a string", "serial", with_entry("1:30"), "compliance", [], 1),
    ("yes is a string", "serial", with_entry("yes"), "compliance", [], 1),
    # which matrix
    ("both compliance and stiffness", "serial", C_GOOD + K_GOOD, None, ["compliance", "stiffness"], 1),
    ("neither compliance nor stiffness", "serial", "seed: 1\n", None, ["compliance", "stiffness"], 1),
    ("both, parallel", "parallel", K_GOOD + C_GOOD, None, ["compliance", "stiffness"], 1),
    # matrix properties
    ("not symmetric", "serial", compliance(("1", "0.1", "0"), ("0", "1", "0"), ("0", "0", "1")), "compliance",
     ["symmetric"], 1),
    ("not positive definite", "serial", with_entry("-1"), "compliance", ["positive definite"], 1),
    ("indefinite D", "serial", compliance(("1", "2", "0"), ("2", "1", "0"), ("0", "0", "1")), "compliance",
     ["positive definite"], 1),
    ("zero matrix", "serial", compliance(("0", "0", "0"), ("0", "0", "0"), ("0", "0", "0")), "compliance",
     ["positive definite"], 1),
    ("numerically singular", "serial", with_entry("1e-11"), "compliance", ["numerically singular"], 1),
    ("numerically singular, offset frame", "serial",
     compliance(("1.00000000001", "0", "-3"), ("0", "1", "0"), ("-3", "0", "9")), "compliance",
     ["numerically singular"], 1),
    ("stiffness given to serial: not positive definite", "serial", with_entry("-1", stiffness), "stiffness",
     ["positive definite"], 1),
    ("compliance given to parallel: not symmetric", "parallel",
     compliance(("1", "0", "0.5"), ("0", "1", "0"), ("0", "0", "1")), "compliance", ["symmetric"], 1),
    ("parallel: numerically singular", "parallel", with_entry("1e12", stiffness), "stiffness",
     ["numerically singular"], 1),
    # fixed joints
    ("unknown joint J7", "serial", C_GOOD + "fixed:\n  J7: [0, 0]\n", "fixed.J7", ["unknown joint"], 1),
    ("unknown joint J0", "serial", C_GOOD + "fixed: {J0: [0, 0]}\n", "fixed.J0", ["unknown joint"], 1),
    ("lower-case joint", "serial", C_GOOD + "fixed: {j1: [0, 0]}\n", "fixed.j1", ["unknown joint"], 1),
    ("spring name for a serial spec", "serial", C_GOOD + "fixed: {S1: [0, 0]}\n", "fixed.S1", ["unknown joint"], 1),
    ("five fixed joints of five", "serial",
     C_GOOD + "fixed: {J1: [0, 0], J2: [1, 0], J3: [0, 1], J4: [2, 1], J5: [1, 3]}\n", "fixed",
     ["at most 4 of the 5", "one must stay free"], 1),
    ("joint beyond components", "serial", C_GOOD + "components: 4\nfixed: {J5: [0, 0]}\n", "fixed.J5",
     ["expected J1..J4"], 1),
    ("components 9", "serial", C_GOOD + "components: 9\n", "components", [], 1),
    ("coincident fixed joints", "serial", C_GOOD + "fixed: {J1: [1, -1], J5: [1.0, -1.0]}\n", "fixed",
     ["J1", "J5"], 1),
    ("fixed position of 3", "serial", C_GOOD + "fixed: {J1: [1, -1, 0]}\n", "fixed.J1", [], 1),
    ("fixed position NaN", "serial", C_GOOD + "fixed: {J1: [.nan, 0]}\n", "fixed.J1", ["finite"], 1),
    ("fixed position string", "serial", C_GOOD + "fixed: {J1: ['1', 0]}\n", "fixed.J1", [], 1),
    ("fixed is a list", "serial", C_GOOD + "fixed: [[0, 0]]\n", "fixed", [], 1),
    # mechanism kind
    ("parallel spec to csynth serial", "serial", "mechanism: parallel\n" + C_GOOD, "mechanism", ["parallel"], 1),
    ("serial spec to csynth parallel", "parallel", "mechanism: serial\n" + K_GOOD, "mechanism", ["serial"], 1),
    ("unknown mechanism kind", "serial", "mechanism: spherical\n" + C_GOOD, "mechanism", [], 1),
    ("mechanism kind a number", "serial", "mechanism: 3\n" + C_GOOD, "mechanism", [], 1),
    # seed in the spec
    ("negative seed", "serial", C_GOOD + "seed: -1\n", "seed", [], 1),
    ("float seed", "serial", C_GOOD + "seed: 1.5\n", "seed", [], 1),
    ("integral float seed", "serial", C_GOOD + "seed: 1.0\n", "seed", [], 1),
    ("boolean seed", "serial", C_GOOD + "seed: true\n", "seed", [], 1),
    ("string seed", "serial", C_GOOD + "seed: '3'\n", "seed", [], 1),
    # fixed springs
    ("zero direction", "parallel", K_GOOD + "fixed: {S1: {point: [0, 0], direction: [0, 0]}}\n",
     "fixed.S1.direction", ["non-zero"], 1),
    ("zero direction, -0.0", "parallel", K_GOOD + "fixed: {S1: {point: [0, 0], direction: [-0.0, 0.0]}}\n",
     "fixed.S1.direction", ["non-zero"], 1),
    ("same axis twice", "parallel",
     K_GOOD + "fixed: {S1: {point: [0, 0], direction: [1, 0]}, S2: {point: [0, 0], direction: [1, 0]}}\n",
     "fixed", ["S1", "S2"], 1),
    ("same axis, opposite direction", "parallel",
     K_GOOD + "fixed: {S1: {point: [0, 0], direction: [1, 0]}, S2: {point: [0, 0], direction: [-2, 0]}}\n",
     "fixed", ["S1", "S2"], 1),
    ("same axis, another point on it", "parallel",
     K_GOOD + "fixed: {S1: {point: [0, 0], direction: [1, 1]}, S4: {point: [3, 3], direction: [2, 2]}}\n",
     "fixed", ["S1", "S4"], 1),
    ("same axis, another point, opposite direction", "parallel",
     K_GOOD + "fixed: {S2: {point: [1, -1], direction: [0.5, 2]}, S3: {point: [0, -5], direction: [-1, -4]}}\n",
     "fixed", ["S2", "S3"], 1),
    ("unknown spring S6", "parallel", K_GOOD + "fixed: {S6: {point: [0, 0], direction: [1, 0]}}\n", "fixed.S6",
     ["unknown spring"], 1),
    ("unknown spring S0", "parallel", K_GOOD + "fixed: {S0: {point: [0, 0], direction: [1, 0]}}\n", "fixed.S0",
     ["unknown spring"], 1),
    ("joint name for a parallel spec", "parallel", K_GOOD + "fixed: {J1: {point: [0, 0], direction: [1, 0]}}\n",
     "fixed.J1", ["unknown spring"], 1),
    ("four fixed springs of four", "parallel",
     K_GOOD + "components: 4\nfixed: {S1: {point: [0, 0], direction: [1, 0]}, S2: {point: [0, 0], direction: [0, 1]},"
     " S3: {point: [1, 1], direction: [1, 1]}, S4: {point: [2, 1], direction: [1, 3]}}\n", "fixed",
     ["at most 3 of the 4"], 1),
    ("missing point", "parallel", K_GOOD + "fixed: {S1: {direction: [1, 0]}}\n", "fixed.S1.point", [], 1),
    ("missing direction", "parallel", K_GOOD + "fixed: {S1: {point: [1, 0]}}\n", "fixed.S1.direction", [], 1),
    ("spring given as a position", "parallel", K_GOOD + "fixed: {S1: [1, 0]}\n", "fixed.S1", [], 1),
    ("unknown axis key", "parallel",
     K_GOOD + "fixed: {S1: {point: [1, 0], direction: [1, 0], angle: 3}}\n", "fixed.S1.angle", ["unknown"], 1),
    ("direction NaN", "parallel", K_GOOD + "fixed: {S1: {point: [1, 0], direction: [.nan, 1]}}\n",
     "fixed.S1.direction", ["finite"], 1),
]


def _setpriv_works():
    """As root, ``setpriv`` can drop CAP_DAC_OVERRIDE so that permission bits bind again."""
    if os.geteuid() != 0 or shutil.which("setpriv") is None:
        return False
    probe = subprocess.run(["setpriv", "--bounding-set=-dac_override,-dac_read_search", "true"],
                           capture_output=True)
    return probe.returncode == 0


def _invoke_honouring_permissions(args, cwd, path):
    """Run the CLI so that the permission bits of ``path`` bind: in-process when they already do,
    as root in a subprocess (the console entry point) without CAP_DAC_OVERRIDE; else skip."""
    if not os.access(path, os.W_OK if os.path.isdir(path) else os.R_OK):
        return CliRunner().invoke(app, args)
    if not _setpriv_works():
        pytest.skip("running as root: permission bits do not bind and setpriv is not available")
    cmd = ["setpriv", "--bounding-set=-dac_override,-dac_read_search", sys.executable, "-c",
           "import sys; from compliance_synth.cli.main import main; sys.argv[0] = 'csynth'; main()", *args]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, env=env, timeout=120)
    return SimpleNamespace(exit_code=proc.returncode, stdout=proc.stdout, stderr=proc.stderr)


def _field_of(line, source):
    """The field path of an error line ``<source>: <field>: <message>``."""
    rest = line[len(source) + 2:]
    return rest.split(": ", 1)[0] if ": " in rest else None


def _check_rejected(res, folder, before, source, field=None, words=(), lines=1):
    out = res.stdout + res.stderr
    assert "Traceback" not in out, out
    assert res.exit_code == 2, f"exit {res.exit_code}\nstdout: {res.stdout}\nstderr: {res.stderr}"
    assert res.stdout == "", f"stdout: {res.stdout!r}"
    err = res.stderr.splitlines()
    assert err, "nothing on stderr"
    if lines is not None:
        assert len(err) == lines, f"expected {lines} line(s) on stderr, got {len(err)}: {err}"
    for line in err:
        assert line.startswith(f"{source}: "), f"the line does not name the spec file first: {line!r}"
        assert "internal error" not in line, line
    if field is not None:
        assert any(_field_of(line, source) == field for line in err), \
            f"no line names the field {field!r}: {err}"
    text = " ".join(err)
    for w in words:
        assert w.lower() in text.lower(), f"{w!r} not in {err}"
    assert sorted(os.listdir(folder)) == before, f"files written: {sorted(set(os.listdir(folder)) - set(before))}"


@pytest.mark.parametrize("case", SPEC_CASES, ids=[c[0] for c in SPEC_CASES])
def test_bad_spec_is_exit_2_with_one_line_per_error(case, tmp_path, monkeypatch):
    _, command, text, field, words, lines = case
    monkeypatch.chdir(tmp_path)
    spec = tmp_path / "spec.yaml"
    spec.write_bytes(text if isinstance(text, bytes) else text.encode("utf-8"))
    before = sorted(os.listdir(tmp_path))
    res = CliRunner().invoke(app, [command, "spec.yaml"])
    _check_rejected(res, tmp_path, before, "spec.yaml", field, words, lines)


def test_unknown_joint_message_is_exactly_the_documented_one(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "spec.yaml").write_text(C_GOOD + "fixed:\n  J7: [0, 0]\n")
    res = CliRunner().invoke(app, ["serial", "spec.yaml"])
    assert res.exit_code == 2
    assert res.stderr == "spec.yaml: fixed.J7: unknown joint (expected J1..J5)\n"
    assert os.listdir(tmp_path) == ["spec.yaml"]


@pytest.mark.parametrize("command", ["serial", "parallel"])
def test_missing_file(command, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = CliRunner().invoke(app, [command, "spec.yaml"])
    _check_rejected(res, tmp_path, [], "spec.yaml", None, [], 1)


def test_missing_file_in_missing_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = CliRunner().invoke(app, ["serial", "nowhere/spec.yaml"])
    _check_rejected(res, tmp_path, [], "nowhere/spec.yaml", None, [], 1)


def test_spec_is_a_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "spec.yaml").mkdir()
    res = CliRunner().invoke(app, ["serial", "spec.yaml"])
    _check_rejected(res, tmp_path, ["spec.yaml"], "spec.yaml", None, [], 1)


def test_unreadable_file(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    spec = tmp_path / "spec.yaml"
    spec.write_text(C_GOOD)
    spec.chmod(0)
    try:
        res = _invoke_honouring_permissions(["serial", "spec.yaml"], tmp_path, spec)
        _check_rejected(res, tmp_path, ["spec.yaml"], "spec.yaml", None, [], 1)
    finally:
        spec.chmod(stat.S_IRUSR | stat.S_IWUSR)


def test_file_too_large(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "spec.yaml").write_text(C_GOOD + "#" + "x" * 1_100_000 + "\n")
    res = CliRunner().invoke(app, ["serial", "spec.yaml"])
    _check_rejected(res, tmp_path, ["spec.yaml"], "spec.yaml", None, ["large"], 1)


# --seed on the command line: the same contract (one line naming the option, exit 2, nothing written)
@pytest.mark.parametrize("value", ["-1", "1.5", "true", "abc"])
def test_bad_seed_option(value, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "spec.yaml").write_text(C_GOOD)
    res = CliRunner().invoke(app, ["serial", "spec.yaml", "--seed", value])
    out = res.stdout + res.stderr
    assert "Traceback" not in out, out
    assert res.exit_code == 2, out
    err = res.stderr.splitlines()
    assert len(err) == 1, f"expected one line on stderr, got {len(err)}: {err}"
    assert "--seed" in err[0] or "seed" in err[0].split(": ")[:2], err
    assert "internal error" not in err[0], err
    assert sorted(os.listdir(tmp_path)) == ["spec.yaml"]


@pytest.mark.parametrize("where", ["spec", "option"])
@pytest.mark.parametrize("value", [2**63, 2**64, 10**30])
def test_seed_beyond_64_bits_is_realized_or_refused_by_name(where, value, tmp_path, monkeypatch):
    """A non-negative integer seed too large for int64: docs/formats.md allows any non-negative integer,
    so either it is used (exit 0) or refused as invalid input naming the seed — never a crash."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "spec.yaml").write_text(C_GOOD + (f"seed: {value}\n" if where == "spec" else ""))
    args = ["serial", "spec.yaml", "--no-svg"] + (["--seed", str(value)] if where == "option" else [])
    res = CliRunner().invoke(app, args)
    out = res.stdout + res.stderr
    assert "Traceback" not in out and "internal error" not in out, out
    if res.exit_code == 0:
        assert sorted(os.listdir(tmp_path)) == ["spec.mechanism.yaml", "spec.yaml"]
        return
    assert res.exit_code == 2, out
    err = res.stderr.splitlines()
    assert len(err) == 1 and "seed" in err[0], err
    assert sorted(os.listdir(tmp_path)) == ["spec.yaml"]


# ----------------------------------------------------------------------------------------------
# Outputs

def _good_spec(tmp_path):
    (tmp_path / "spec.yaml").write_text(C_GOOD)


def _no_temporaries(*folders):
    for folder in folders:
        left = [n for n in os.listdir(folder) if n.endswith(".tmp")]
        assert not left, f"temporary files left in {folder}: {left}"


def test_output_folder_missing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _good_spec(tmp_path)
    res = CliRunner().invoke(app, ["serial", "spec.yaml", "-o", "missing/spec.mechanism.yaml", "--no-svg"])
    assert "Traceback" not in res.stdout + res.stderr
    assert res.exit_code == 2, res.stdout + res.stderr
    err = res.stderr.splitlines()
    assert len(err) == 1 and "missing/spec.mechanism.yaml" in err[0], err
    assert sorted(os.listdir(tmp_path)) == ["spec.yaml"]


def test_svg_folder_missing_leaves_the_earlier_mechanism_file_intact(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _good_spec(tmp_path)
    earlier = tmp_path / "spec.mechanism.yaml"
    earlier.write_text("earlier mechanism file\n")
    res = CliRunner().invoke(app, ["serial", "spec.yaml", "--svg", "missing/spec.svg"])
    assert "Traceback" not in res.stdout + res.stderr
    assert res.exit_code == 2, res.stdout + res.stderr
    err = res.stderr.splitlines()
    assert len(err) == 1 and "missing/spec.svg" in err[0], err
    assert earlier.read_text() == "earlier mechanism file\n"
    assert sorted(os.listdir(tmp_path)) == ["spec.mechanism.yaml", "spec.yaml"]


@pytest.mark.parametrize("target", ["mechanism", "svg"])
def test_read_only_output_folder_leaves_the_earlier_file_intact(target, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _good_spec(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    earlier = {"mechanism": out / "spec.mechanism.yaml", "svg": out / "spec.svg"}
    for path in earlier.values():
        path.write_text(f"earlier {path.name}\n")
    out.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        args = ["serial", "spec.yaml", "-o", str(earlier["mechanism"]) if target == "mechanism" else "m.yaml",
                "--svg", str(earlier["svg"]) if target == "svg" else "spec.svg"]
        res = _invoke_honouring_permissions(args, tmp_path, out)
        assert "Traceback" not in res.stdout + res.stderr
        assert res.exit_code == 2, res.stdout + res.stderr
        assert len(res.stderr.splitlines()) == 1, res.stderr
        for path in earlier.values():
            assert path.read_text() == f"earlier {path.name}\n"
        assert sorted(os.listdir(tmp_path)) == ["out", "spec.yaml"]
        _no_temporaries(out, tmp_path)
    finally:
        out.chmod(stat.S_IRWXU)


def test_read_only_working_folder_with_default_outputs(tmp_path, monkeypatch):
    _good_spec(tmp_path)
    work = tmp_path / "work"
    work.mkdir()
    (work / "spec.mechanism.yaml").write_text("earlier\n")
    work.chmod(stat.S_IRUSR | stat.S_IXUSR)
    monkeypatch.chdir(work)
    try:
        res = _invoke_honouring_permissions(["serial", str(tmp_path / "spec.yaml")], work, work)
        assert res.exit_code == 2, res.stdout + res.stderr
        assert len(res.stderr.splitlines()) == 1, res.stderr
        assert (work / "spec.mechanism.yaml").read_text() == "earlier\n"
        assert sorted(os.listdir(work)) == ["spec.mechanism.yaml"]
    finally:
        work.chmod(stat.S_IRWXU)


def test_output_parent_is_a_file(tmp_path, monkeypatch):
    """An unwritable output that stays unwritable as root: its 'folder' is a regular file."""
    monkeypatch.chdir(tmp_path)
    _good_spec(tmp_path)
    (tmp_path / "blocker").write_text("a file, not a folder\n")
    earlier = tmp_path / "spec.mechanism.yaml"
    earlier.write_text("earlier\n")
    res = CliRunner().invoke(app, ["serial", "spec.yaml", "-o", "spec.mechanism.yaml", "--svg", "blocker/spec.svg"])
    assert "Traceback" not in res.stdout + res.stderr
    assert res.exit_code == 2, res.stdout + res.stderr
    err = res.stderr.splitlines()
    assert len(err) == 1 and "blocker/spec.svg" in err[0], err
    assert earlier.read_text() == "earlier\n"
    assert (tmp_path / "blocker").read_text() == "a file, not a folder\n"
    assert sorted(os.listdir(tmp_path)) == ["blocker", "spec.mechanism.yaml", "spec.yaml"]


def test_output_is_an_existing_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _good_spec(tmp_path)
    (tmp_path / "spec.mechanism.yaml").mkdir()
    (tmp_path / "spec.mechanism.yaml" / "keep").write_text("keep\n")
    res = CliRunner().invoke(app, ["serial", "spec.yaml", "--no-svg"])
    assert "Traceback" not in res.stdout + res.stderr
    assert res.exit_code == 2, res.stdout + res.stderr
    assert len(res.stderr.splitlines()) == 1, res.stderr
    assert os.listdir(tmp_path / "spec.mechanism.yaml") == ["keep"]
    assert sorted(os.listdir(tmp_path)) == ["spec.mechanism.yaml", "spec.yaml"]


def test_invalid_spec_leaves_earlier_outputs_intact(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "spec.yaml").write_text(C_GOOD + "fixed: {J7: [0, 0]}\n")
    for name in ("spec.mechanism.yaml", "spec.svg"):
        (tmp_path / name).write_text(f"earlier {name}\n")
    res = CliRunner().invoke(app, ["serial", "spec.yaml"])
    assert res.exit_code == 2
    for name in ("spec.mechanism.yaml", "spec.svg"):
        assert (tmp_path / name).read_text() == f"earlier {name}\n"
    assert sorted(os.listdir(tmp_path)) == ["spec.mechanism.yaml", "spec.svg", "spec.yaml"]


def test_a_good_spec_passes_the_same_checks_inverted(tmp_path, monkeypatch):
    """Control: the harness above is not rejecting everything — a good spec is exit 0 and writes."""
    monkeypatch.chdir(tmp_path)
    _good_spec(tmp_path)
    res = CliRunner().invoke(app, ["serial", "spec.yaml", "--no-svg"])
    assert res.exit_code == 0, res.stderr
    assert res.stderr == ""
    assert sorted(os.listdir(tmp_path)) == ["spec.mechanism.yaml", "spec.yaml"]
    (tmp_path / "p.yaml").write_text(K_GOOD + "fixed: {S1: {point: [0, 0], direction: [1, 1]},"
                                     " S4: {point: [3, 3.001], direction: [1, 1]}}\n")
    res = CliRunner().invoke(app, ["parallel", "p.yaml", "--no-svg"])
    assert res.exit_code == 0, res.stderr


@pytest.mark.parametrize("spec, code, ends", [
    # a construction whose completions are all singular (NaN elements inside the construction)
    (C_GOOD + "construction: {l12: {point: [0, 0], direction: [1, 0]}, l34: {point: [0, 0], direction: [1, 0]}}\n",
     3, "singular (the given choices leave the construction"),
    # a polygon given closed (last vertex = first): an edge of length 0
    ("compliance: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n"
     "workspace: {polygon: [[-3, -3], [3, -3], [3, 3], [-3, 3], [-3, -3]]}\n", 0, "wrote spec.mechanism.yaml"),
])
def test_numerical_warnings_never_reach_stderr(tmp_path, spec, code, ends):
    """The whole process, with Python's default warning filters: csynth's own line is all it prints."""
    (tmp_path / "spec.yaml").write_text(spec)
    proc = subprocess.run([sys.executable, "-m", "compliance_synth.cli.main", "serial", "spec.yaml", "--no-svg"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=120,
                          env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)})
    out = (proc.stderr + proc.stdout).splitlines()
    assert proc.returncode == code and len(out) == 1 and ends in out[0], proc.stdout + proc.stderr
