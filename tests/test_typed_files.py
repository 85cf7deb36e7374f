"""Prismatic joints and torsional springs in mechanism files (docs/formats.md, "Prismatic joints and
torsional springs"), through the CLI: hand-written files realize their targets and are refused when
tampered with (a direction rotated, a value changed, a type switched: exit 1, the verify contract of
docs/verify-json.md), malformed ones are exit 2; a typed spec synthesizes a file (``format: 2``, an
SVG with a slider / a spiral) that ``verify`` accepts, its ε recomputed here from the file's numbers
alone; the near-translational stage (a revolute joint at the compliance centre and two prismatic
joints)."""
from __future__ import annotations

import json
from fractions import Fraction
from pathlib import Path

import jsonschema
import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from compliance_synth.cli.main import app
from compliance_synth.schemas.mechanism import load_mechanism

ROOT = Path(__file__).resolve().parents[1]
MECH_SCHEMA = json.loads((ROOT / "schemas" / "mechanism.schema.json").read_text())

# C = 0.01 x̂x̂ᵀ + 0.005 ŷŷᵀ + 1e-6 t tᵀ with t the twist of a revolute joint at (30, 20): the
# near-translational stage, realized exactly by J1 there and two prismatic joints along x and y.
HAND_SERIAL = """\
mechanism: serial
units: {length: mm, force: N}
target:
  compliance:
  - [0.0104, -0.0006, 2.0e-05]
  - [-0.0006, 0.0059, -3.0e-05]
  - [2.0e-05, -3.0e-05, 1.0e-06]
joints:
- {name: J1, position: [30.0, 20.0], compliance: 1.0e-06}
- {name: J2, type: prismatic, direction: [1.0, 0.0], compliance: 0.01}
- {name: J3, type: prismatic, direction: [0.0, 2.0], compliance: 0.005}
"""

# K = 2 w₁w₁ᵀ + 5 e₃e₃ᵀ + 3 w₃w₃ᵀ: a line spring along x through (0, 1), a torsional spring, a
# line spring along y through (2, 0).
HAND_PARALLEL = """\
mechanism: parallel
target:
  stiffness:
  - [2.0, 0.0, -2.0]
  - [0.0, 3.0, 6.0]
  - [-2.0, 6.0, 19.0]
springs:
- {name: S1, point: [0.0, 1.0], direction: [1.0, 0.0], stiffness: 2.0}
- {name: S2, type: torsional, stiffness: 5.0}
- {name: S3, point: [2.0, 0.0], direction: [0.0, 1.0], stiffness: 3.0}
"""

HAND = {"serial": HAND_SERIAL, "parallel": HAND_PARALLEL}


def _verify(path):
    res = CliRunner().invoke(app, ["verify", str(path), "--json"])
    return res.exit_code, json.loads(res.stdout) if res.stdout.strip() else None, res


def _write(tmp_path, text, name="m.mechanism.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize("kind", ["serial", "parallel"])
def test_hand_written_typed_files_realize_their_targets(tmp_path, kind):
    code, report, res = _verify(_write(tmp_path, HAND[kind]))
    assert code == 0 and report["realized"], res.output
    assert report["epsilon"] <= report["tolerance"] == 1e-9
    assert report["types"] == (["revolute", "prismatic", "prismatic"] if kind == "serial"
                               else ["line", "torsional", "line"])
    assert set(report["not_applicable"]) == {"inequalities", "centre_region", "suspects", "reach"}
    assert report["inequalities"] == [] and report["centre_region"]["holds"] is None
    assert report["centre_region"]["requirement"].startswith("n/a: ")
    assert report["degeneracy"] == pytest.approx(1.0) and not report["degenerate"]
    assert report["equality"]["holds"] and report["values_determined"]


@pytest.mark.parametrize("kind, old, new, words", [
    # a direction rotated by 0.001 rad: no values at this geometry realize it
    ("serial", "direction: [1.0, 0.0]", "direction: [1.0, 0.001]", "no compliance values at this geometry"),
    ("parallel", "direction: [0.0, 1.0]", "direction: [0.001, 1.0]", "no stiffness values at this geometry"),
    # a value changed by 0.2 %: the geometry realizes it with other values
    ("serial", "compliance: 0.005}", "compliance: 0.00501}", "a value is wrong"),
    ("parallel", "stiffness: 5.0}", "stiffness: 5.01}", "a value is wrong"),
    # a type switched: prismatic -> revolute (at a position), revolute -> prismatic, torsional ->
    # line, line -> torsional (then two couples act as one)
    ("serial", "{name: J2, type: prismatic, direction: [1.0, 0.0]", "{name: J2, position: [40.0, 20.0]",
     "differs from the target"),
    ("serial", "{name: J1, position: [30.0, 20.0]", "{name: J1, type: prismatic, direction: [20.0, -30.0]",
     "three of the whitened elements are dependent"),
    ("parallel", "type: torsional, stiffness: 5.0", "point: [0.0, 0.0], direction: [1.0, 1.0], stiffness: 5.0",
     "realization error"),
    ("parallel", "{name: S1, point: [0.0, 1.0], direction: [1.0, 0.0]", "{name: S1, type: torsional",
     "S1 and S2 coincide at infinity"),
])
def test_tampered_typed_files_are_not_realized(tmp_path, kind, old, new, words):
    assert old in HAND[kind]
    code, report, res = _verify(_write(tmp_path, HAND[kind].replace(old, new)))
    assert code == 1 and not report["realized"], res.output
    assert report["epsilon"] > 1e-4 > report["tolerance"]
    assert any(words in d for d in report["diagnosis"]), report["diagnosis"]
    human = CliRunner().invoke(app, ["verify", str(tmp_path / "m.mechanism.yaml")])
    assert human.exit_code == 1 and "NOT REALIZED" in human.stdout


@pytest.mark.parametrize("kind, old, new, words", [
    ("serial", "units:", "format: 1\nunits:", "format: a file with a prismatic joint or a torsional spring (J2, J3)"),
    ("serial", "units:", "format: 3\nunits:", "format"),
    ("serial", "units:", "format: true\nunits:", "format"),
    ("serial", "{name: J2, type: prismatic, direction: [1.0, 0.0]", "{name: J2, type: prismatic",
     "J2: a prismatic joint needs its direction"),
    ("serial", "{name: J1, position: [30.0, 20.0]", "{name: J1, position: [30.0, 20.0], direction: [1.0, 0.0]",
     "J1: a revolute joint has no direction"),
    ("serial", "type: prismatic, direction: [1.0, 0.0]", "type: helical, direction: [1.0, 0.0]", "joints[1].type"),
    ("parallel", "type: torsional,", "type: torsional, attachments: [[0.0, 0.0], [1.0, 0.0]],",
     "S2: a torsional spring has no axis"),
    ("parallel", "{name: S3, point: [2.0, 0.0], direction: [0.0, 1.0]", "{name: S3, point: [2.0, 0.0]",
     "S3: direction: required key missing"),
])
def test_malformed_typed_files_are_invalid(tmp_path, kind, old, new, words):
    assert old in HAND[kind]
    path = _write(tmp_path, HAND[kind].replace(old, new))
    res = CliRunner().invoke(app, ["verify", str(path)])
    assert res.exit_code == 2, res.output
    assert words in res.stderr and len(res.stderr.strip().splitlines()) == 1, res.stderr


def test_format_two_is_accepted_and_untyped_files_may_say_one(tmp_path):
    assert _verify(_write(tmp_path, "format: 2\n" + HAND_SERIAL))[0] == 0
    untyped = (ROOT / "docs" / "paper-serial.mechanism.yaml").read_text()
    assert "format:" not in untyped and "type:" not in untyped  # every untyped file as it always was
    assert _verify(_write(tmp_path, untyped.replace("mechanism: serial", "mechanism: serial\nformat: 1", 1)))[0] == 0


def test_drawing_positions_default_to_the_neighbours_and_the_centre(tmp_path):
    text = HAND_SERIAL.replace("- {name: J3", "- {name: J4, position: [34.0, 28.0], compliance: 1.0e-06}\n- {name: J3")
    mech = load_mechanism(_write(tmp_path, text.replace("J3", "JX").replace("J4", "J3").replace("JX", "J4")))
    assert [c.type for c in mech.components] == ["revolute", "prismatic", "revolute", "prismatic"]
    assert mech.components[1].position == (32.0, 24.0)  # the midpoint of J1 and J3
    assert mech.components[3].position == (34.0, 28.0)  # one neighbour: its position
    par = load_mechanism(_write(tmp_path, HAND_PARALLEL, "p.mechanism.yaml"))
    assert par.components[1].point == pytest.approx(tuple(par.target.centre))


def _epsilon_from_file(doc):
    """ε of a mechanism file recomputed from its numbers alone: Ĉ = Σ v e eᵀ exactly (each outer
    product a ratio of the written floats: a prismatic joint's [n; 0]/|n|, a torsional spring's
    [0, 0, 1], a revolute joint's [y, −x, 1], a line spring's [n; p × n]/|n|), the difference from the
    target exact, then whitened by the target's Cholesky factor in double."""
    kind = doc["mechanism"]
    target = doc["target"].get("compliance") or doc["target"].get("stiffness")
    own = "compliance" if kind == "serial" else "stiffness"
    M_hat = [[Fraction(0)] * 3 for _ in range(3)]
    for c in doc["joints"] if kind == "serial" else doc["springs"]:
        t = c.get("type", "revolute" if kind == "serial" else "line")
        v = Fraction(c[own])
        if t == "revolute":
            x, y = map(Fraction, c["position"])
            e, d = [y, -x, Fraction(1)], Fraction(1)
        elif t == "prismatic":
            nx, ny = map(Fraction, c["direction"])
            e, d = [nx, ny, Fraction(0)], nx * nx + ny * ny
        elif t == "torsional":
            e, d = [Fraction(0), Fraction(0), Fraction(1)], Fraction(1)
        else:
            (px, py), (nx, ny) = map(Fraction, c["point"]), map(Fraction, c["direction"])
            e, d = [nx, ny, px * ny - py * nx], nx * nx + ny * ny
        for i in range(3):
            for j in range(3):
                M_hat[i][j] += v * e[i] * e[j] / d
    if own != ("compliance" if "compliance" in doc["target"] else "stiffness"):
        raise AssertionError("these tests give the target in the mechanism's own form")
    diff = np.array([[float(M_hat[i][j] - Fraction(target[i][j])) for j in range(3)] for i in range(3)])
    L_inv = np.linalg.inv(np.linalg.cholesky(np.array(target, float)))
    return float(np.max(np.abs(np.linalg.eigvalsh(L_inv @ diff @ L_inv.T))))


MIXES = [("serial", "[R, P, P]"), ("serial", "[R, R, P]"), ("serial", "[P, R, R, P]"),
         ("serial", "[R, R, R, P, P]"), ("parallel", "[L, T, L]"), ("parallel", "[L, L, T]"),
         ("parallel", "[T, L, L, L]"), ("parallel", "[L, L, L, L, T]")]
PAPER_C = "[[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]"
PAPER_K = "[[6.0, -4.0, 2.0], [-4.0, 12.0, 10.0], [2.0, 10.0, 18.0]]"


@pytest.mark.parametrize("kind, types", MIXES)
def test_synthesized_typed_specs_write_files_verify_accepts(tmp_path, kind, types):
    form, matrix = ("compliance", PAPER_C) if kind == "serial" else ("stiffness", PAPER_K)
    spec = _write(tmp_path, f"mechanism: {kind}\n{form}: {matrix}\ntypes: {types}\nunits: {{length: mm, force: N}}\n",
                  "s.yaml")
    out = tmp_path / "s.mechanism.yaml"
    res = CliRunner().invoke(app, [kind, str(spec), "-o", str(out), "--svg-view", "both"])
    assert res.exit_code == 0, res.output
    doc = yaml.safe_load(out.read_text())
    jsonschema.Draft202012Validator(MECH_SCHEMA).validate(doc)
    letters = [t.strip() for t in types.strip("[]").split(",")]
    named = {"R": "revolute", "P": "prismatic", "L": "line", "T": "torsional"}
    items = doc["joints"] if kind == "serial" else doc["springs"]
    assert doc["format"] == 2 and [c.get("type", named[x]) for c, x in zip(items, letters)] == [named[x] for x in letters]
    assert all(c.get("type") in (None, "prismatic", "torsional") for c in items)  # the finite types unwritten
    assert doc["units"].get("prismatic_compliance" if kind == "serial" else "torsional_stiffness") == (
        "mm/N" if kind == "serial" else "N·mm/rad")
    eps = _epsilon_from_file(doc)
    assert eps <= doc["achieved"]["tolerance"] == 1e-9 and doc["achieved"]["error"] <= 1e-9
    code, report, res = _verify(out)
    assert code == 0 and report["realized"] and report["epsilon"] <= report["tolerance"], res.output
    assert abs(report["epsilon"] - eps) <= 1e-12
    svg = (tmp_path / "s.svg").read_text()
    symbol = "prismatic joint (slider on its rail)" if kind == "serial" else "torsional spring (a couple)"
    assert symbol in svg
    assert ("mm/N" if kind == "serial" else "N·mm/rad") in svg  # the build view's value, in its unit


def test_the_near_translational_stage_through_the_cli(tmp_path):
    """C = T diag(0.01, 0.005, 1e-6) Tᵀ, centre (30, 20): the revolute joint at the centre (to 1e-9 ℓ),
    two prismatic joints of unit direction; the file realizes its target, recomputed from its
    numbers."""
    x, y = 30.0, 20.0
    T = np.array([[1.0, 0.0, y], [0.0, 1.0, -x], [0.0, 0.0, 1.0]])
    C = T @ np.diag([0.01, 0.005, 1e-6]) @ T.T
    rows = "".join(f"  - [{', '.join(repr(float(v)) for v in row)}]\n" for row in C)
    spec = _write(tmp_path, f"mechanism: serial\ncompliance:\n{rows}types: [R, P, P]\nunits: {{length: mm, force: N}}\n",
                  "stage.yaml")
    out = tmp_path / "stage.mechanism.yaml"
    res = CliRunner().invoke(app, ["serial", str(spec), "-o", str(out)])
    assert res.exit_code == 0, res.output
    doc = yaml.safe_load(out.read_text())
    j1, j2, j3 = doc["joints"]
    ell = doc["target"]["characteristic_length"]
    assert np.hypot(j1["position"][0] - x, j1["position"][1] - y) <= 1e-9 * ell
    assert j1["compliance"] == pytest.approx(1e-6, rel=1e-9)
    for j in (j2, j3):
        assert j["type"] == "prismatic" and np.hypot(*j["direction"]) == pytest.approx(1.0, abs=1e-15)
    assert j2["compliance"] + j3["compliance"] == pytest.approx(0.015, rel=1e-12)  # tr D
    assert _epsilon_from_file(doc) <= doc["achieved"]["tolerance"]
    code, report, res = _verify(out)
    assert code == 0 and report["realized"], res.output


@pytest.mark.parametrize("kind, old, new", [("serial", "compliance: 0.005}", "compliance: 0.00501}"),
                                            ("parallel", "stiffness: 5.0}", "stiffness: 5.01}")])
def test_refit_values_of_a_typed_file_realizes_it_and_a_component_refit_is_refused(tmp_path, kind, old, new):
    path = _write(tmp_path, HAND[kind].replace(old, new))
    out = tmp_path / "refit.mechanism.yaml"
    res = CliRunner().invoke(app, ["verify", str(path), "--refit", "values", "-o", str(out)])
    assert res.exit_code == 0, res.output
    doc = yaml.safe_load(out.read_text())
    assert doc["format"] == 2 and _epsilon_from_file(doc) <= doc["achieved"]["tolerance"]
    assert _verify(out)[0] == 0
    name = "J2" if kind == "serial" else "S1"
    res = CliRunner().invoke(app, ["verify", str(path), "--refit", name, "-o", str(tmp_path / "no.yaml")])
    assert res.exit_code == 3 and "no single-change suspects" in res.stderr
    assert not (tmp_path / "no.yaml").exists()


def test_round_takes_a_typed_spec_and_refuses_a_rank_deficient_one(tmp_path):
    """A typed spec rounds (tests/test_rounding.py checks the numbers); a target of rank 2 is exit 2,
    one line naming ``rank``, nothing written."""
    spec = _write(tmp_path, f"mechanism: serial\ncompliance: {PAPER_C}\ntypes: [R, P, P]\n", "s.yaml")
    res = CliRunner().invoke(app, ["serial", str(spec), "-o", str(tmp_path / "m.yaml"), "--no-svg",
                                   "--round", "positions=0.01,values=3,directions=0.5", "--within", "5%"])
    assert res.exit_code == 0 and "rounded (positions=0.01,values=3,directions=0.5): within 5 %" in res.output, \
        res.output
    ranked = _write(tmp_path, "mechanism: serial\ncompliance: [[0.01, 0.002, 0], [0.002, 0.005, 0], [0, 0, 0]]\n"
                    "rank: 2\ntypes: [P, P, P]\n", "r.yaml")
    res = CliRunner().invoke(app, ["serial", str(ranked), "-o", str(tmp_path / "r.mechanism.yaml"), "--no-svg",
                                   "--round", "positions=0.01"])
    assert res.exit_code == 2 and res.stderr.count("\n") == 1 and "rank: --round is not supported" in res.stderr
    assert not (tmp_path / "r.mechanism.yaml").exists()
