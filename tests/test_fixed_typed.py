"""Fixed components in a typed synthesis (``types`` with ``fixed``): a fixed revolute joint's position,
a fixed prismatic joint's direction (``{type: prismatic, direction}``) or a fixed line spring's axis
kept exactly, each fixed value drawn below its Christoffel bound so that the free slots realize a
full-rank remainder with the typed tight frame (compliance_synth.synthesis.typed).  Judged from the
written file: the matrix recomputed from its numbers (Eqs. 1, 4, 8, 10), the fixed geometry as given,
``csynth verify`` exit 0; and the exit codes of what it does not take."""
from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from compliance_synth.cli.main import app

PAPER_C = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
PAPER_K = [[6, -4, 2], [-4, 12, 10], [2, 10, 18]]


def _elements(doc):
    """The written elements and values as exact fractions (Eq. 1: [y, −x, 1] or [n̂; 0]; Eq. 4:
    [n; p × n] or [0, 0, 1])."""
    E, V = [], []
    if doc["mechanism"] == "serial":
        for j in doc["joints"]:
            if j.get("type") == "prismatic":
                dx, dy = (Fraction(c) for c in j["direction"])
                E.append([dx, dy, Fraction(0)])
            else:
                x, y = (Fraction(c) for c in j["position"])
                E.append([y, -x, Fraction(1)])
            V.append(Fraction(j["compliance"]))
    else:
        for s in doc["springs"]:
            if s.get("type") == "torsional":
                E.append([Fraction(0), Fraction(0), Fraction(1)])
            else:
                (px, py), (dx, dy) = ([Fraction(c) for c in s["point"]], [Fraction(c) for c in s["direction"]])
                E.append([dx, dy, px * dy - py * dx])
            V.append(Fraction(s["stiffness"]))
    return E, V


def _relative_error(doc, target):
    """‖M̂ − M‖_F / ‖M‖_F with M̂ recomputed exactly from the file's numbers."""
    E, V = _elements(doc)
    M = np.array([[float(sum(v * e[i] * e[j] for v, e in zip(V, E))) for j in range(3)] for i in range(3)])
    T = np.array(target, float)
    return float(np.linalg.norm(M - T) / np.linalg.norm(T))


def _run(tmp_path, kind, text, seed=0):
    spec = tmp_path / f"s{seed}.yaml"
    spec.write_text(text, encoding="utf-8")
    out = tmp_path / f"s{seed}.mechanism.yaml"
    res = CliRunner().invoke(app, [kind, str(spec), "-o", str(out), "--no-svg", "-q", "--seed", str(seed)])
    return res, out


def _targets(rng, count):
    """Random positive definite compliances: centre within 2, D's axes 0.5..5, ℓ about 0.5..2."""
    out = []
    for _ in range(count):
        a, b = rng.uniform(0.5, 5.0, 2)
        g = rng.standard_normal(2)
        c, s = g / np.hypot(*g)
        R = np.array([[c, -s], [s, c]])
        D = R @ np.diag([a, b]) @ R.T
        c_phi = rng.uniform(0.5, 2.0) ** -2 * (a + b) / 2
        x, y = rng.uniform(-2.0, 2.0, 2)
        T = np.array([[1.0, 0.0, y], [0.0, 1.0, -x], [0.0, 0.0, 1.0]])
        C0 = np.zeros((3, 3))
        C0[:2, :2], C0[2, 2] = D, c_phi
        out.append(T @ C0 @ T.T)
    return out


def _flow(M):
    return "[" + ", ".join("[" + ", ".join(repr(float(x)) for x in row) + "]" for row in M) + "]"


def test_a_fixed_prismatic_and_revolute_joint_are_kept_and_the_file_verifies(tmp_path):
    res, out = _run(tmp_path, "serial", f"compliance: {PAPER_C}\ntypes: [R, R, P, R, P]\n"
                    "fixed:\n  J3: {type: prismatic, direction: [1, 0.2]}\n  J1: [-2, -2]\n")
    assert res.exit_code == 0, res.output
    doc = yaml.safe_load(out.read_text())
    j1, j3 = doc["joints"][0], doc["joints"][2]
    assert j1["fixed"] and j1["position"] == [-2.0, -2.0] and j1.get("type", "revolute") == "revolute"
    assert j3["fixed"] and j3["type"] == "prismatic"
    d = np.array(j3["direction"])
    assert abs(d[0] * 0.2 - d[1]) < 1e-15 and d[0] > 0  # along (1, 0.2), as given
    assert [j["fixed"] for j in doc["joints"]] == [True, False, True, False, False]
    assert all(j["compliance"] > 0 for j in doc["joints"])
    assert _relative_error(doc, PAPER_C) < 1e-13
    check = CliRunner().invoke(app, ["verify", str(out)])
    assert check.exit_code == 0, check.output


def test_a_fixed_line_spring_with_a_torsional_slot(tmp_path):
    res, out = _run(tmp_path, "parallel", f"stiffness: {PAPER_K}\ntypes: [L, L, T, L, L]\n"
                    "fixed:\n  S1: {point: [0, 0], direction: [1, 0]}\n  S4: {point: [1, 1], direction: [0, 1]}\n")
    assert res.exit_code == 0, res.output
    doc = yaml.safe_load(out.read_text())
    s1, s3, s4 = doc["springs"][0], doc["springs"][2], doc["springs"][3]
    assert s1["fixed"] and s1["point"] == [0.0, 0.0] and s1["direction"] == [1.0, 0.0]
    assert s4["fixed"] and s4["point"] == [1.0, 1.0] and s4["direction"] == [0.0, 1.0]
    assert s3["type"] == "torsional" and not s3["fixed"]
    assert _relative_error(doc, PAPER_K) < 1e-13
    assert CliRunner().invoke(app, ["verify", str(out)]).exit_code == 0


# Mixes whose free slots realize any positive definite remainder (Sec. 2.3), with what is fixed.
SERIAL_CASES = [("R, P, R, R", {"J2": "prismatic"}), ("R, R, R, R, P", {"J1": "revolute", "J5": "prismatic"}),
                ("P, R, R, P, R", {"J1": "prismatic", "J4": "prismatic"}), ("R, R, P", {}),
                ("R, P, R, R, R, P", {"J3": "revolute", "J6": "prismatic"})]
PARALLEL_CASES = [("L, L, L, T", {"S1": "line"}), ("T, L, L, L, L", {"S2": "line", "S5": "line"}),
                  ("L, T, L, L", {"S4": "line"})]


def _fixed_text(rng, fixed):
    lines = []
    for name, what in fixed.items():
        x, y, dx, dy = (float(round(v, 3)) for v in rng.uniform(-2, 2, 4))
        lines.append(f"  {name}: " + {"revolute": f"[{x}, {y}]",
                                      "prismatic": f"{{type: prismatic, direction: [{dx}, {dy}]}}",
                                      "line": f"{{point: [{x}, {y}], direction: [{dx}, {dy}]}}"}[what])
    return ("fixed:\n" + "\n".join(lines) + "\n") if lines else ""


@pytest.mark.parametrize("kind", ["serial", "parallel"])
def test_a_seeded_population_with_fixed_typed_components_is_realized(tmp_path, kind):
    """10 targets × each mix: realized, recomputed from the file, the fixed geometry as given."""
    rng = np.random.default_rng(7 if kind == "serial" else 8)
    cases = SERIAL_CASES if kind == "serial" else PARALLEL_CASES
    realized = total = 0
    for t, C in enumerate(_targets(rng, 10)):
        M = C if kind == "serial" else np.linalg.inv(C)
        for types, fixed in cases:
            text = (f"{'compliance' if kind == 'serial' else 'stiffness'}: {_flow(M)}\ntypes: [{types}]\n"
                    + _fixed_text(rng, fixed))
            res, out = _run(tmp_path, kind, text, seed=t)
            total += 1
            assert res.exit_code in (0, 3), res.output
            if res.exit_code:
                continue
            doc = yaml.safe_load(out.read_text())
            items = doc["joints" if kind == "serial" else "springs"]
            assert [i["fixed"] for i in items] == [i["name"] in fixed for i in items]
            assert all(i["compliance" if kind == "serial" else "stiffness"] > 0 for i in items)
            assert _relative_error(doc, M) < 1e-12
            realized += 1
    # the free slots' mix realizes any full-rank remainder: every spec is realized
    assert realized == total, (realized, total)


def test_the_same_seed_gives_the_same_bytes(tmp_path):
    text = f"compliance: {PAPER_C}\ntypes: [R, R, P, R, P]\nfixed:\n  J3: {{type: prismatic, direction: [1, 0.2]}}\n"
    (a, out_a), (b, out_b) = _run(tmp_path / "..", "serial", text, 4), _run(tmp_path, "serial", text, 4)
    assert a.exit_code == b.exit_code == 0
    assert out_a.read_bytes() == out_b.read_bytes()


@pytest.mark.parametrize("kind, text, code, words", [
    ("serial", "types: [R, R, R, R, R]\nfixed: {J2: {type: prismatic, direction: [1, 0]}}\n", 2,
     "fixed.J2: a fixed prismatic joint needs P at its slot in types (types[1] is 'R')"),
    ("serial", "fixed: {J2: {type: prismatic, direction: [1, 0]}}\n", 2,
     "fixed.J2: a fixed prismatic joint needs P at its slot in types (no types given)"),
    ("serial", "types: [R, P, R, R, R]\nfixed: {J2: {type: prismatic, direction: [0, 0]}}\n", 2,
     "fixed.J2: direction: direction must be a non-zero vector"),
    ("serial", "types: [R, P, R, R, R]\nfixed: {J2: {type: prismatc, direction: [1, 0]}}\n", 2,
     "fixed.J2: type: expected prismatic (a fixed revolute joint is its position [x, y]), got 'prismatc'"),
    ("parallel", "types: [L, L, T, L]\nfixed: {S3: {point: [0, 0], direction: [1, 0]}}\n", 2,
     "fixed.S3: types[2] is T: a torsional spring has no geometry to fix"),
    ("serial", "types: [R, R, P, R]\nfixed: {J1: [-2, -2], J2: [0, 1]}\n", 3,
     "not found with J1, J2 fixed: a typed synthesis leaves the free slots a full-rank remainder"),
])
def test_what_a_typed_synthesis_with_fixed_components_refuses(tmp_path, kind, text, code, words):
    matrix = f"compliance: {PAPER_C}\n" if kind == "serial" else f"stiffness: {PAPER_K}\n"
    res, out = _run(tmp_path, kind, matrix + text)
    assert res.exit_code == code, res.output
    assert words in res.stderr and len(res.stderr.strip().splitlines()) == 1, res.stderr
    assert not out.exists()
