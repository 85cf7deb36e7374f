"""Verify points at the culprit: the suspects of a diagnosis and ``--refit``.

The full counts (500 cases per kind) are measured by ``benchmarks/culprit.py``
(docs/culprit-rates.txt); here the same cases, sized for the suite."""
from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from compliance_synth.cli.main import app
from compliance_synth.schemas.yaml_loader import load_yaml_bytes
from compliance_synth.schemas.yaml_writer import dump_yaml
from compliance_synth.verification import verify

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
C = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
J61 = [(-2.0, -2.0), (-0.5, -0.5), (1.0, -0.5), (1.0, -52 / 17), (2.0, -2.0)]  # Sec. 6.1
C61 = [0.0022222222222222222, 0.008888888888888889, 0.16674329501915707, 0.022145593869731802, 0.08]


def _benchmark():
    spec = importlib.util.spec_from_file_location("culprit_benchmark", ROOT / "benchmarks" / "culprit.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _moved_paper(tmp_path, dx=0.05, dy=0.0, j=2, key="position", name="paper-serial"):
    doc = load_yaml_bytes((DOCS / f"{name}.mechanism.yaml").read_bytes())
    items = doc["joints"] if "joints" in doc else doc["springs"]
    items[j][key] = [items[j][key][0] + dx, items[j][key][1] + dy]
    path = tmp_path / "moved.mechanism.yaml"
    path.write_text(dump_yaml(doc), encoding="utf-8")
    return path


@pytest.mark.parametrize("kind,turn", [("serial", False), ("parallel", False), ("parallel", True)])
def test_the_displaced_component_is_named_first_and_refit_realizes(tmp_path, kind, turn):
    """The acceptance on 20 seeded cases per kind (n = 3..8 in turn; the benchmark: 500)."""
    bench = _benchmark()
    outcomes, seed = [], 0
    while len(outcomes) < 20:
        out = bench.case(kind, 3 + len(outcomes) % 6, seed, tmp_path, turn)
        seed += 1
        if out is not None and not out["still_realized"]:
            outcomes.append(out)
    for key in ("first", "displacement", "refit"):
        assert sum(o[key] for o in outcomes) >= 19, (key, [o for o in outcomes if not o[key]])


def test_suspects_rank_the_moved_joint_first_with_its_displacement():
    moved = [list(p) for p in J61]
    moved[2][0] += 0.01
    rep = verify("serial", C, "compliance", moved, C61, units={"length": "mm", "force": "N"})
    top = rep["suspects"][0]
    assert (top["name"], top["kind"]) == ("J3", "position")
    assert np.allclose(top["displacement"], [0.01, 0.0], rtol=0, atol=1e-12)
    assert top["epsilon_after"] <= rep["tolerance"] < rep["suspects"][1]["epsilon_after"]
    assert top["distance_ell"] == pytest.approx(top["distance"] / rep["characteristic_length"])
    line = next(ln for ln in rep["diagnosis"] if ln.startswith("J3 appears moved"))
    assert line.startswith("J3 appears moved by (0.0100, 0.0000) mm [0.00933 ℓ; ℓ = 1.071 mm] from a realizing")
    assert "\n" not in line and "--refit J3" in line


def test_a_retyped_value_is_named_as_a_value():
    values = list(C61)
    values[3] *= 1.01
    rep = verify("serial", C, "compliance", J61, values)
    top = rep["suspects"][0]
    assert (top["name"], top["kind"]) == ("J4", "value")
    assert top["displacement"] == pytest.approx(values[3] - C61[3], rel=1e-9)
    assert top["realizing"] == pytest.approx(C61[3], rel=1e-12) and top["distance"] is None
    assert any(ln.startswith("J4's compliance appears changed by +0.0002215") for ln in rep["diagnosis"])


def test_realized_and_geometry_only_files_have_no_suspects():
    assert verify("serial", C, "compliance", J61, C61)["suspects"] == []
    moved = [list(p) for p in J61]
    moved[2][0] += 0.01
    assert verify("serial", C, "compliance", moved)["suspects"] == []  # no values to hold


def test_verify_json_carries_suspects_and_the_diagnosis_line(tmp_path):
    path = _moved_paper(tmp_path)
    res = CliRunner().invoke(app, ["verify", str(path), "--json"])
    assert res.exit_code == 1
    rep = json.loads(res.stdout)
    assert isinstance(rep["diagnosis"], list) and rep["suspects"][0]["name"] == "J3"
    assert set(rep["suspects"][0]) == {"name", "kind", "displacement", "rotation", "distance", "distance_ell",
                                       "relative_change", "epsilon_after", "realizing"}
    assert any(ln.startswith("J3 appears moved by (0.0500, 0.0000) m [0.0467 ℓ; ℓ = 1.071 m]")
               for ln in rep["diagnosis"])


def test_refit_of_the_component_writes_a_realizing_file(tmp_path):
    path = _moved_paper(tmp_path)
    runner = CliRunner()
    res = runner.invoke(app, ["verify", str(path), "--refit", "J3"])
    assert res.exit_code == 0, res.output
    out = tmp_path / "moved.refit.mechanism.yaml"  # the default: beside the input, never the input
    assert out.is_file() and res.stdout.splitlines()[-1].startswith(
        f"{path}: refit (J3 moved by (-0.0500, 0.0000) m [0.0467 ℓ; ℓ = 1.071 m], values refit): realized")
    assert runner.invoke(app, ["verify", str(out), "-q"]).exit_code == 0
    doc = load_yaml_bytes(out.read_bytes())
    assert doc["joints"][2]["position"] == pytest.approx([1.0, -0.5], abs=1e-14)
    assert "construction" not in doc and doc["achieved"]["error"] <= doc["achieved"]["tolerance"]
    res = runner.invoke(app, ["verify", str(path), "--refit", "J3", "-o", str(path), "--json"])  # -o: may overwrite
    assert res.exit_code == 0 and json.loads(res.stdout)["refit"]["written"] == str(path)
    assert runner.invoke(app, ["verify", str(path), "-q"]).exit_code == 0


def test_refit_of_a_spring_moves_its_attachments_onto_the_axis(tmp_path):
    path = _moved_paper(tmp_path, 0.02, 0.01, 1, "point", "paper-parallel")
    out = tmp_path / "r.yaml"
    res = CliRunner().invoke(app, ["verify", str(path), "--refit", "S2", "-o", str(out), "--json"])
    assert res.exit_code == 0, res.output
    refit = json.loads(res.stdout)["refit"]
    assert refit["moved"]["name"] == "S2" and np.allclose(refit["moved"]["displacement"], [0.02, 0.01], atol=1e-12)
    assert CliRunner().invoke(app, ["verify", str(out), "-q"]).exit_code == 0


def test_refit_values(tmp_path):
    doc = load_yaml_bytes((DOCS / "paper-serial.mechanism.yaml").read_bytes())
    doc["joints"][3]["compliance"] *= 1.01
    path = tmp_path / "v.mechanism.yaml"
    path.write_text(dump_yaml(doc), encoding="utf-8")
    runner = CliRunner()
    res = runner.invoke(app, ["verify", str(path), "--refit", "values", "-o", "-"])
    assert res.exit_code == 0, res.output
    written = load_yaml_bytes(res.stdout.encode())
    assert written["joints"][3]["compliance"] == pytest.approx(0.022145593869731847, rel=1e-12)
    assert "construction" in written  # the geometry is the file's: its construction stays
    # a moved joint: refitting the values alone cannot realize it — exit 3, nothing written
    moved = _moved_paper(tmp_path)
    res = runner.invoke(app, ["verify", str(moved), "--refit", "values", "-o", str(tmp_path / "no.yaml")])
    assert res.exit_code == 3 and not (tmp_path / "no.yaml").exists()
    assert "no admissible refit" in res.stderr and res.stderr.count("\n") == 1


def test_refit_usage_errors(tmp_path):
    path = _moved_paper(tmp_path)
    runner = CliRunner()
    for args in (["--refit", "J9"], ["--refit", "J3", str(path)], ["-o", str(tmp_path / "x.yaml")],
                 ["--refit", "J3", "--json", "-o", "-"]):
        res = runner.invoke(app, ["verify", str(path), *args])
        assert res.exit_code == 2, (args, res.output)
        assert res.stderr.count("\n") == 1
    doc = load_yaml_bytes(path.read_bytes())
    for j in doc["joints"]:
        del j["compliance"]
    bare = tmp_path / "bare.yaml"
    bare.write_text(dump_yaml(doc), encoding="utf-8")
    res = runner.invoke(app, ["verify", str(bare), "--refit", "J3", "-q"])
    assert res.exit_code == 3 and "no values to hold" in res.stderr


def test_suspects_are_documented():
    doc = (DOCS / "verify-json.md").read_text(encoding="utf-8")
    row = next(ln for ln in doc.splitlines() if ln.startswith("| `suspects`"))
    for key in ("name", "kind", "displacement", "rotation", "distance", "distance_ell", "relative_change",
                "epsilon_after", "realizing"):
        assert f"`{key}`" in row
    assert "| `refit`" in doc
