"""``csynth batch`` (README, "Batch jobs in CI"): outputs, failures, reports, --jobs, usage errors, examples."""
from __future__ import annotations

import json
import os
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np
import pytest
from typer.testing import CliRunner

from compliance_synth.cli.batch import run_in_processes
from compliance_synth.cli.main import app
from compliance_synth.verification import verify
from compliance_synth.schemas.mechanism import load_mechanism
from compliance_synth.schemas.yaml_loader import load_yaml_file

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _compliance(rng, kappa, centre, ell_scale=1.0):
    """A compliance with intrinsic condition number ``kappa`` and its centre at ``centre``; its ℓ."""
    th = rng.uniform(0, np.pi)
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    C0 = np.zeros((3, 3))
    C0[:2, :2] = ell_scale**2 * R @ np.diag([1.0, 1.0 / kappa]) @ R.T
    C0[2, 2] = 1.0
    T = np.array([[1, 0, centre[1]], [0, 1, -centre[0]], [0, 0, 1.0]])  # moves the centre there
    return T @ C0 @ T.T, ell_scale * np.sqrt(1 + 1 / kappa)


def _rows(M):
    return "".join(f"  - [{', '.join(repr(float(x)) for x in row)}]\n" for row in M)


def _around(rng, centre, ell):
    phi = rng.uniform(0, 2 * np.pi)
    p = np.asarray(centre) + rng.uniform(0.3, 1.2) * ell * np.array([np.cos(phi), np.sin(phi)])
    return f"[{float(p[0])!r}, {float(p[1])!r}]"


def _valid_specs(folder: Path) -> list[Path]:
    """Eight valid specs, both kinds and both forms, some fixed, some nested, one ``.yml``."""
    rng = np.random.default_rng(20190645)
    layout = [("serial", "compliance", 0, "serial-free.yaml"),
              ("serial", "compliance", 2, "serial-two-fixed.yaml"),
              ("serial", "stiffness", 1, "sub/serial-from-stiffness.yml"),
              ("serial", "compliance", 0, "sub/deeper/serial-seeded.yaml"),
              ("parallel", "stiffness", 0, "parallel-free.yaml"),
              ("parallel", "stiffness", 1, "sub/parallel-one-fixed.yaml"),
              ("parallel", "compliance", 2, "sub/parallel-from-compliance.yaml"),
              ("parallel", "stiffness", 0, "sub/deeper/parallel-mm.yaml")]
    paths = []
    for k, (kind, form, nfix, name) in enumerate(layout):
        centre = rng.uniform(-2, 2, size=2)
        C, ell = _compliance(rng, 10 ** rng.uniform(0, 0.6), centre)
        M = C if form == "compliance" else np.linalg.inv(C)
        M = 0.5 * (M + M.T)
        text = f"# generated case {k}\nmechanism: {kind}\n{form}:\n{_rows(M)}"
        if nfix:
            names = ["J1", "J5"] if kind == "serial" else ["S1", "S5"]
            text += "fixed:\n"
            for nm in names[:nfix]:
                if kind == "serial":
                    text += f"  {nm}: {_around(rng, centre, ell)}\n"
                else:
                    d = [float(x) for x in rng.normal(size=2)]
                    text += f"  {nm}: {{point: {_around(rng, centre, ell)}, direction: [{d[0]!r}, {d[1]!r}]}}\n"
        if "seeded" in name:
            text += "seed: 12\n"
        text += "units: {length: mm, force: N}\n" if name.endswith("-mm.yaml") else ""
        path = folder / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
        paths.append(path)
    return paths


PAPER_C = "compliance:\n  - [0.58, 0.46, -0.32]\n  - [0.46, 0.52, -0.34]\n  - [-0.32, -0.34, 0.28]\n"
BROKEN = {
    "broken/yaml-error.yaml": "mechanism: serial\ncompliance: [[1, 0, 0], [0, 1, 0]\n",
    "broken/schema-error.yaml": "mechanism: parallel\nstiffnes: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n",
    "broken/no-mechanism.yml": PAPER_C,
    "not-positive-definite.yaml": "mechanism: serial\ncompliance: [[1, 0, 0], [0, -1, 0], [0, 0, 1]]\n",
    # Sec. 6.1 with l34 moved from x = 1 to x = 3: every choice is made, and it gives J1 and J4
    # negative compliances (-0.37, -0.82; Prop. 1 (ii) fails), so a valid spec has no admissible
    # mechanism (exit 3)
    "sub/no-admissible-mechanism.yaml": "mechanism: serial\n" + PAPER_C +
        "fixed: {J1: [-2.0, -2.0], J5: [2.0, -2.0]}\n"
        "construction:\n"
        "  l12: {point: [-2, -2], direction: [1, 1]}\n"
        "  l34: {point: [3, 0], direction: [0, 1]}\n"
        "  l23: {point: [0, -0.5], direction: [1, 0]}\n"
        "  J5: [2.0, -2.0]\n",
}


def _outputs(out: Path, folder: Path, spec: Path):
    stem = spec.relative_to(folder).with_suffix("")
    return out / f"{stem}.mechanism.yaml", out / f"{stem}.svg"


def _single_command_message(spec: Path, kind: str, tmp: Path) -> tuple[int, str]:
    res = CliRunner().invoke(app, [kind, str(spec), "-o", str(tmp / "single.mechanism.yaml"), "--no-svg"])
    return res.exit_code, res.stderr.strip()


@pytest.fixture(scope="module")
def mixed(tmp_path_factory):
    """A folder of eight valid and five broken specs, run with --jobs 1 and --jobs 2."""
    root = tmp_path_factory.mktemp("batch")
    specs = root / "specs"
    valid = _valid_specs(specs)
    broken = []
    for name, text in BROKEN.items():
        (specs / name).parent.mkdir(parents=True, exist_ok=True)
        (specs / name).write_text(text)
        broken.append(specs / name)
    runs = {}
    for jobs in (1, 2):
        out = root / f"out{jobs}"
        args = ["batch", str(specs), "--out", str(out), "--jobs", str(jobs),
                "--report", str(out / "report.json"), "--junit", str(out / "junit.xml")]
        runs[jobs] = (out, CliRunner().invoke(app, args))
    return specs, valid, broken, runs


def test_failures_do_not_stop_the_batch(mixed):
    specs, valid, broken, runs = mixed
    out, res = runs[1]
    assert res.exit_code == 1, res.output
    for spec in valid:
        mech_path, svg_path = _outputs(out, specs, spec)
        mech = load_mechanism(mech_path)
        report = verify(mech.mechanism, mech.target.matrix, mech.target.form, mech.geometry, mech.values)
        assert report["realized"], spec
        assert svg_path.read_text().startswith("<?xml")
    for spec in broken:
        assert not any(p.exists() for p in _outputs(out, specs, spec)), spec
    written = sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file())
    assert len(written) == 2 * len(valid) + 2  # mechanism and SVG per valid spec, the two reports


def test_failure_messages_are_the_single_commands(mixed, tmp_path):
    specs, valid, broken, runs = mixed
    out, res = runs[1]
    report = {r["path"]: r for r in json.loads((out / "report.json").read_text())["results"]}
    for spec in broken:
        entry = report[str(spec)]
        if spec.name == "no-mechanism.yml":  # the single commands take the kind from the command
            assert entry["message"] == f"{spec}: mechanism: required (serial or parallel) for batch specs"
        else:
            kind = "parallel" if "parallel" in spec.read_text() else "serial"
            code, message = _single_command_message(spec, kind, tmp_path)
            assert entry["message"] == message and entry["exit_code"] == code
        assert set(entry["message"].splitlines()) <= set(res.stderr.splitlines())
    assert report[str(specs / "sub/no-admissible-mechanism.yaml")]["status"] == "not realized"
    assert report[str(specs / "sub/no-admissible-mechanism.yaml")]["exit_code"] == 3
    assert report[str(specs / "not-positive-definite.yaml")]["kind"] == "serial"


def test_junit_and_report_agree(mixed):
    specs, valid, broken, runs = mixed
    out, _ = runs[1]
    suite = ET.parse(out / "junit.xml").getroot().find("testsuite")
    cases = {c.get("name"): c for c in suite.iter("testcase")}
    assert set(cases) == {str(p) for p in valid + broken}
    failed = {name for name, c in cases.items() if c.find("failure") is not None}
    assert failed == {str(p) for p in broken}
    assert suite.get("tests") == str(len(valid) + len(broken)) and suite.get("failures") == str(len(broken))

    report = json.loads((out / "report.json").read_text())
    assert (report["specs"], report["realized"], report["not_realized"], report["invalid"]) == \
        (len(valid) + len(broken), len(valid), 1, len(broken) - 1)
    for entry in report["results"]:
        case = cases[entry["path"]]
        if entry["status"] == "realized":
            mech_path, _ = _outputs(out, specs, Path(entry["path"]))
            achieved = load_mechanism(mech_path).extra["achieved"]  # the file's block as read
            assert entry["error"] == achieved["error"] <= entry["tolerance"] == achieved["tolerance"]
            assert entry["min_value"] == achieved["min_value"] > 0
            assert entry["kind"] == load_mechanism(mech_path).mechanism
            assert entry["outputs"] == [str(p) for p in _outputs(out, specs, Path(entry["path"]))]
        else:
            assert case.find("failure").get("message") == entry["message"] == case.find("failure").text
            assert entry["error"] is None and entry["outputs"] == []
        assert entry["seconds"] >= 0


def test_outputs_are_byte_identical_for_any_jobs(mixed):
    specs, valid, broken, runs = mixed
    (out1, res1), (out2, res2) = runs[1], runs[2]
    assert res2.exit_code == 1, res2.output

    def files(out):
        return {p.relative_to(out): p.read_bytes() for p in out.rglob("*")
                if p.is_file() and p.suffix in (".yaml", ".svg")}

    assert files(out1) == files(out2) and len(files(out1)) == 2 * len(valid)

    def untimed(out):
        report = json.loads((out / "report.json").read_text())
        report.pop("seconds")
        for entry in report["results"]:
            entry.pop("seconds")
            entry["outputs"] = [Path(p).relative_to(out) for p in entry["outputs"]]
        return report

    assert untimed(out1) == untimed(out2)


@pytest.mark.parametrize("names", [["a/x.yaml", "a/x.yml"], ["one/x.yaml", "two/x.yaml"]])
def test_colliding_outputs_are_a_usage_error(tmp_path, names):
    for name in names:
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text("mechanism: serial\n" + PAPER_C)
    out = tmp_path / "out"
    # a folder whose specs collide, or two file arguments with the same stem
    args = [str(tmp_path / "a")] if names[0].startswith("a/") else [str(tmp_path / n) for n in names]
    res = CliRunner().invoke(app, ["batch", *args, "--out", str(out), "--report", str(out / "r.json")])
    assert res.exit_code == 2
    assert "would write" in res.stderr and len(res.stderr.splitlines()) == 1
    assert not out.exists()


def test_a_report_over_an_output_is_a_usage_error(tmp_path):
    (tmp_path / "x.yaml").write_text("mechanism: serial\n" + PAPER_C)
    res = CliRunner().invoke(app, ["batch", str(tmp_path / "x.yaml"), "--out", str(tmp_path / "o"),
                                   "--junit", str(tmp_path / "o" / "x.svg")])
    assert res.exit_code == 2 and "as --junit does" in res.stderr
    assert not (tmp_path / "o").exists()


def test_no_specs_found(tmp_path):
    (tmp_path / "specs").mkdir()
    (tmp_path / "specs" / "notes.txt").write_text("not a spec")
    (tmp_path / "specs" / ".hidden").mkdir()
    (tmp_path / "specs" / ".hidden" / "x.yaml").write_text("mechanism: serial\n" + PAPER_C)
    res = CliRunner().invoke(app, ["batch", str(tmp_path / "specs"), "--out", str(tmp_path / "out")])
    assert res.exit_code == 2 and "no specs found" in res.stderr
    res = CliRunner().invoke(app, ["batch", str(tmp_path / "missing"), "--out", str(tmp_path / "out")])
    assert res.exit_code == 2 and "no such file or folder" in res.stderr
    assert not (tmp_path / "out").exists()


def test_unwritable_output_folder(tmp_path):
    (tmp_path / "x.yaml").write_text("mechanism: serial\n" + PAPER_C)
    (tmp_path / "file").write_text("")
    res = CliRunner().invoke(app, ["batch", str(tmp_path / "x.yaml"), "--out", str(tmp_path / "file" / "out")])
    assert res.exit_code == 2 and "output folder not writable" in res.stderr
    if os.geteuid() != 0:  # root writes anywhere
        locked = tmp_path / "locked"
        locked.mkdir(mode=0o500)
        res = CliRunner().invoke(app, ["batch", str(tmp_path / "x.yaml"), "--out", str(locked)])
        assert res.exit_code == 2 and "output folder not writable" in res.stderr


def test_a_spec_reached_by_two_arguments_is_a_usage_error(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "specs" / "a").mkdir(parents=True)
    (tmp_path / "specs" / "a" / "x.yaml").write_text("mechanism: serial\n" + PAPER_C)
    for args in (["specs", "specs/a"], ["specs", "specs/a/x.yaml"], ["specs/a", "specs"]):
        res = CliRunner().invoke(app, ["batch", *args, "--out", "out", "--no-svg"])
        assert res.exit_code == 2 and "reached by the arguments" in res.stderr, (args, res.stderr)
        assert not (tmp_path / "out").exists()
    # within one folder, a symlinked copy is a spec of its own name
    (tmp_path / "specs" / "y.yaml").symlink_to("a/x.yaml")
    res = CliRunner().invoke(app, ["batch", "specs", "--out", "out", "--no-svg"])
    assert res.exit_code == 0, res.stderr
    assert (tmp_path / "out" / "y.mechanism.yaml").read_text() == (tmp_path / "out" / "a" / "x.mechanism.yaml").read_text()


@pytest.mark.parametrize("option, path, words", [
    ("--report", "out/deep", "is the output folder"),
    ("--junit", "out/deep", "is the output folder"),
    ("--report", "out", "a folder above the output folder"),
    ("--report", "file/r.json", "output folder not writable"),  # the report's folder cannot exist
])
def test_report_paths_that_cannot_be_files_fail_before_anything_is_written(tmp_path, monkeypatch, option,
                                                                           path, words):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "x.yaml").write_text("mechanism: serial\n" + PAPER_C)
    (tmp_path / "file").write_text("")
    res = CliRunner().invoke(app, ["batch", "x.yaml", "--out", "out/deep", option, path, "--no-svg"])
    assert res.exit_code == 2 and words in res.stderr and len(res.stderr.splitlines()) == 1, res.stderr
    assert sorted(os.listdir(tmp_path)) == ["file", "x.yaml"]  # no output folder left behind


def test_output_folder_inside_the_input_is_not_searched_and_write_errors_fail_one_spec(tmp_path):
    specs = tmp_path / "specs"
    specs.mkdir()
    (specs / "a.yaml").write_text("mechanism: serial\n" + PAPER_C + "seed: 1\n")
    (specs / "b.yaml").write_text("mechanism: serial\n" + PAPER_C + "seed: 2\n")
    out = specs / "out"
    (out / "b.mechanism.yaml").mkdir(parents=True)  # in the way of b's mechanism file
    args = ["batch", str(specs), "--out", str(out), "--jobs", "8", "--report", str(out / "r.json")]
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 1
    report = json.loads((out / "r.json").read_text())
    assert report["specs"] == 2 and report["realized"] == 1
    assert report["results"][1]["message"].startswith(f"{out / 'b.mechanism.yaml'}: cannot write")
    assert (out / "a.mechanism.yaml").is_file() and not (out / "b.svg").exists()
    (out / "b.mechanism.yaml").rmdir()
    args[args.index("--jobs") + 1] = "1"
    res = CliRunner().invoke(app, args)  # a second run does not read its own outputs as specs
    assert res.exit_code == 0 and json.loads((out / "r.json").read_text())["specs"] == 2


def _dies_on_request(spec, no_svg):
    from compliance_synth.cli.pipeline import Outcome

    if "die" in spec:
        os._exit(7)
    return Outcome(spec, "serial", "realized", ""), 0.0


def test_a_dying_worker_fails_only_its_spec():
    work = ["a", "die", "b", "c", "d"]
    seen = {}
    run_in_processes(work, True, 2, lambda i, outcome, seconds: seen.setdefault(i, outcome),
                     fn=_dies_on_request)
    assert sorted(seen) == list(range(len(work)))
    assert [o.exit_code for o in (seen[i] for i in range(len(work)))] == [0, 2, 0, 0, 0]
    assert seen[1].message == "die: internal error: the worker process died"
    assert seen[1].status == "internal error"  # csynth's fault, not filed as an invalid spec


def test_an_internal_error_is_its_own_status_and_a_junit_error(tmp_path, monkeypatch):
    """A defect met while synthesizing one spec is an internal error in the summary, the report
    and JUnit (``<error>``), never "invalid"; the other specs go on."""
    import xml.etree.ElementTree as ET

    import compliance_synth
    from compliance_synth.service import api

    (tmp_path / "in").mkdir()
    for name in ("a", "b"):
        (tmp_path / "in" / f"{name}.yaml").write_text(
            "mechanism: serial\ncompliance: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n" + ("seed: 7\n" if name == "b" else ""))
    real = api.synthesize_serial

    def flaky(C, *, options):
        if options.seed == 7:
            raise compliance_synth.InternalError("internal error: LinAlgError: Singular matrix")
        return real(C, options=options)

    monkeypatch.setattr(api, "synthesize_serial", flaky)
    out = tmp_path / "out"
    res = CliRunner().invoke(app, ["batch", str(tmp_path / "in"), "--out", str(out), "--jobs", "1",
                                   "--report", str(tmp_path / "r.json"), "--junit", str(tmp_path / "j.xml")])
    assert res.exit_code == 1, res.stderr
    assert "internal error" in res.stderr
    report = json.loads((tmp_path / "r.json").read_text())
    assert (report["realized"], report["invalid"], report["internal_error"]) == (1, 0, 1)
    assert [r["status"] for r in report["results"]] == ["realized", "internal error"]
    suite = ET.parse(tmp_path / "j.xml").getroot().find("testsuite")
    assert (suite.get("errors"), suite.get("failures")) == ("1", "0")
    assert [c.find("error") is not None for c in suite.iter("testcase")] == [False, True]


def test_every_shipped_example_synthesizes(tmp_path):
    examples = sorted(EXAMPLES.glob("*.yaml"))
    assert len(examples) >= 12  # the paper's two and at least ten realistic ones
    for path in examples:
        text = path.read_text(encoding="utf-8")
        assert text.startswith("#") and "units:" in text, path  # says what it models, and in which units
    # --no-svg: every example's diagram is drawn by test_diagram's `shipped` fixture, and the batch's
    # SVG writing is exercised by `mixed` above (with --jobs 1 and 2)
    res = CliRunner().invoke(app, ["batch", str(EXAMPLES), "--out", str(tmp_path), "--no-svg", "--report",
                                   str(tmp_path / "report.json")])
    assert res.exit_code == 0, res.stderr
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["realized"] == report["specs"] == len(examples)
    kinds = {(r["kind"], "stiffness" if "stiffness" in load_yaml_file(r["path"]) else "compliance")
             for r in report["results"]}
    assert kinds == {("serial", "compliance"), ("serial", "stiffness"),
                     ("parallel", "compliance"), ("parallel", "stiffness")}


def test_files_that_are_not_specs_are_skipped_and_excluded_files_not_read(tmp_path):
    """A mechanism file or any YAML without compliance/stiffness in a spec folder
    is skipped and listed (report status, JUnit <skipped>), not failed; a spec with a slip in its
    matrix key still fails with its suggestion; --exclude GLOB leaves files out; counts are
    grammatical."""
    import xml.etree.ElementTree as ET

    specs = tmp_path / "in"
    specs.mkdir()
    (specs / "a.yaml").write_text((EXAMPLES / "paper-serial.yaml").read_text())
    (specs / "old.yaml").write_text((EXAMPLES.parent / "docs" / "paper-serial.mechanism.yaml").read_text())
    (specs / "notes.yaml").write_text("title: lab notes\n")
    (specs / "typo.yaml").write_text("mechanism: parallel\nstiffnes: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n")
    out = tmp_path / "out"
    res = CliRunner().invoke(app, ["batch", str(specs), "--out", str(out), "--no-svg", "--jobs", "1",
                                   "--report", str(tmp_path / "r.json"), "--junit", str(tmp_path / "j.xml")])
    assert res.exit_code == 1  # the typo fails; the skipped files do not
    status = {Path(r["path"]).name: r["status"] for r in json.loads((tmp_path / "r.json").read_text())["results"]}
    assert status == {"a.yaml": "realized", "notes.yaml": "skipped", "old.yaml": "skipped", "typo.yaml": "invalid"}
    assert "old.yaml: skipped: a mechanism file, not a spec" in res.stderr
    suite = ET.parse(tmp_path / "j.xml").getroot().find("testsuite")
    assert suite.get("skipped") == "2" and len(suite.findall("testcase/skipped")) == 2
    assert not (out / "old.mechanism.yaml").exists() and not (out / "notes.mechanism.yaml").exists()
    res = CliRunner().invoke(app, ["batch", str(specs), "--out", str(tmp_path / "o2"), "--no-svg", "--jobs", "1",
                                   "--exclude", "typo*", "--exclude", "old.yaml", "--exclude", "notes.yaml"])
    assert res.exit_code == 0 and "csynth batch: 1 spec in " in res.stderr, res.stderr
