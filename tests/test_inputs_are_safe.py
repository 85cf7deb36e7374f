"""Outputs never replace inputs, and bad documents get one clear line.

Every case: exit 2, one line on stderr naming the file and the field or option, no traceback,
and the input files unchanged byte for byte.
"""
from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from compliance_synth.cli.main import app

RUNNER = CliRunner()
SPEC = ("mechanism: serial\ncompliance:\n  - [0.58, 0.46, -0.32]\n  - [0.46, 0.52, -0.34]\n"
        "  - [-0.32, -0.34, 0.28]\n")
PARALLEL = "mechanism: parallel\nstiffness: [[6, -4, 2], [-4, 12, 10], [2, 10, 18]]\n"
ROOT = Path(__file__).resolve().parent.parent


def one_line_exit_2(r, starts):
    assert r.exit_code == 2, r.output
    lines = r.stderr.splitlines()
    assert len(lines) == 1, lines
    assert lines[0].startswith(starts), lines[0]
    assert "Traceback" not in r.output


@pytest.fixture
def work(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.yaml").write_text(SPEC)
    return tmp_path


@pytest.mark.timeout(30)
@pytest.mark.parametrize("args", [["-o", "s.yaml"], ["--svg", "s.yaml"], ["-o", "./s.yaml", "--no-svg"],
                                  ["-o", "sub/../s.yaml"]])
def test_synthesis_never_writes_over_its_spec(work, args):
    (work / "sub").mkdir()
    r = RUNNER.invoke(app, ["serial", "s.yaml", *args])
    role = "the mechanism file (-o)" if args[0] == "-o" else "the diagram (--svg)"
    one_line_exit_2(r, f"{Path(args[1])}: {role} would be the same file as the spec")
    assert (work / "s.yaml").read_text() == SPEC
    assert sorted(p.name for p in work.iterdir()) == ["s.yaml", "sub"]


@pytest.mark.timeout(30)
def test_a_clash_with_an_implicit_design_output_names_both_roles(work):
    # -o m.yaml --designs 2 also writes m-2.yaml: a --svg of that name is named as what it clashes with
    r = RUNNER.invoke(app, ["serial", "s.yaml", "-o", "m.yaml", "--svg", "m-2.yaml", "--designs", "2"])
    one_line_exit_2(r, "m-2.yaml: design 2's mechanism file would be the same file as the diagram (--svg)")
    assert sorted(p.name for p in work.iterdir()) == ["s.yaml"]


@pytest.mark.timeout(30)
def test_draw_never_writes_over_its_mechanism(work):
    assert RUNNER.invoke(app, ["serial", "s.yaml", "--no-svg"]).exit_code == 0
    before = (work / "s.mechanism.yaml").read_bytes()
    r = RUNNER.invoke(app, ["draw", "s.mechanism.yaml", "-o", "s.mechanism.yaml"])
    one_line_exit_2(r, "s.mechanism.yaml: the same file as s.mechanism.yaml")
    assert (work / "s.mechanism.yaml").read_bytes() == before


@pytest.mark.timeout(30)
@pytest.mark.parametrize("args, starts", [
    (["--report", "specs/a.yaml"], "specs/a.yaml: --report would overwrite the input spec"),
    (["--junit", "specs/a.yaml"], "specs/a.yaml: --junit would overwrite the input spec"),
    (["--report", "x.json", "--junit", "x.json"], "x.json: --junit is the same file as --report"),
])
def test_batch_reports_never_replace_inputs_or_each_other(work, args, starts):
    (work / "specs").mkdir()
    (work / "specs" / "a.yaml").write_text(SPEC)
    r = RUNNER.invoke(app, ["batch", "specs", "--out", "out", "--no-svg", *args])
    one_line_exit_2(r, starts)
    assert (work / "specs" / "a.yaml").read_text() == SPEC
    assert not (work / "out").exists() or not any((work / "out").iterdir())


@pytest.mark.timeout(60)
def test_batch_skips_earlier_mechanism_files_in_an_input_folder(work):
    (work / "specs").mkdir()
    (work / "specs" / "a.yaml").write_text(SPEC)
    assert RUNNER.invoke(app, ["batch", "specs", "--out", "specs", "--no-svg"]).exit_code == 0
    assert (work / "specs" / "a.mechanism.yaml").exists()
    # a second run over the same folder: the mechanism file it wrote is not a spec
    r = RUNNER.invoke(app, ["batch", "specs", "--out", "out", "--no-svg", "--report", "r.json"])
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in (work / "out").iterdir()) == ["a.mechanism.yaml"]


@pytest.mark.timeout(30)
@pytest.mark.parametrize("extra, starts", [
    ("construction:\n  T14: {x: 1, y: 2}\n",
     "construction.T14: expected {x: number}, {y: number} or [x, y]"),
    ("fixed: {S1: [0, 0]}\n", "fixed.S1: expected a mapping {point: [x, y], direction: [dx, dy]}"),
])
def test_union_and_mapping_errors_speak_the_file_format(work, extra, starts):
    (work / "p.yaml").write_text(PARALLEL + extra)
    r = RUNNER.invoke(app, ["parallel", "p.yaml", "--no-svg"])
    one_line_exit_2(r, f"p.yaml: {starts}")
    assert "AtX" not in r.stderr and "Line" not in r.stderr


@pytest.mark.timeout(60)
@pytest.mark.parametrize("command", [["serial", "m.yaml"], ["batch", "m.yaml", "--out", "out"]])
def test_an_unknown_mechanism_kind_is_named_the_same_way_everywhere(work, command):
    (work / "m.yaml").write_text(SPEC.replace("mechanism: serial", "mechanism: spiral"))
    r = RUNNER.invoke(app, [*command, "--no-svg"])
    if command[0] == "batch":
        assert r.exit_code == 1
        assert "m.yaml: mechanism: expected serial or parallel, got 'spiral'" in r.output
    else:
        one_line_exit_2(r, "m.yaml: mechanism: expected serial or parallel, got 'spiral'")


@pytest.mark.timeout(60)
def test_thousands_of_problems_are_still_one_line(work):
    (work / "k.yaml").write_text(SPEC + "".join(f"key{i}: {i}\n" for i in range(20000)))
    r = RUNNER.invoke(app, ["serial", "k.yaml", "--no-svg"])
    one_line_exit_2(r, "k.yaml: key0: unknown key (and 19999 more problems: key1, key2, key3, ...)")


@pytest.mark.timeout(30)
def test_designs_of_a_fully_chosen_construction_are_refused(work):
    spec = ROOT / "examples" / "paper-serial.yaml"
    r = RUNNER.invoke(app, ["serial", str(spec), "--designs", "2", "-o", "d.mechanism.yaml", "--no-svg"])
    one_line_exit_2(r, f"{spec}: designs: 2 designs asked, but the construction fixes every choice")
    assert not (work / "d.mechanism.yaml").exists() and not (work / "d-2.mechanism.yaml").exists()


@pytest.mark.timeout(30)
def test_a_failed_second_rename_leaves_no_new_file_either(work, monkeypatch, second_rename_fails):
    """First run, nothing earlier to restore: when the diagram cannot be renamed into place, the
    mechanism already renamed is removed again (all or nothing), exit 2, one line."""
    r = RUNNER.invoke(app, ["serial", "s.yaml"])
    monkeypatch.undo()
    one_line_exit_2(r, "s.svg: cannot write: Invalid cross-device link")
    assert sorted(p.name for p in work.iterdir()) == ["s.yaml"]
