"""`csynth verify` diagnosis: the equality of Prop. 1/2 judged against τ, degenerate
configurations, units in the report, the target checked like a spec's, spring attachments,
the quality block and how values ≤ 0 are named."""
from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from compliance_synth.cli.main import app
from compliance_synth.geometry.screws import twist_from_point, wrench_from_line
from compliance_synth.verification import verify
from compliance_synth.schemas.yaml_loader import load_yaml_bytes
from compliance_synth.schemas.yaml_writer import dump_yaml

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
C = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
K = [[6.0, -4.0, 2.0], [-4.0, 12.0, 10.0], [2.0, 10.0, 18.0]]
J61 = [(-2.0, -2.0), (-0.5, -0.5), (1.0, -0.5), (1.0, -52 / 17), (2.0, -2.0)]  # Sec. 6.1 (NOTES.md)
C61 = [0.0022222222222222222, 0.008888888888888889, 0.16674329501915707, 0.022145593869731802, 0.08]


def serial_text(points, values=None, target=C, units=None):
    out = "mechanism: serial\n"
    if units:
        out += f"units: {{length: {units[0]}, force: {units[1]}}}\n"
    out += f"target: {{compliance: {json.dumps(target)}}}\njoints:\n"
    for i, (x, y) in enumerate(points):
        v = f", compliance: {values[i]!r}" if values is not None else ""
        out += f"  - {{name: J{i + 1}, position: [{x!r}, {y!r}]{v}}}\n"
    return out


def paper_parallel():
    return load_yaml_bytes((DOCS / "paper-parallel.mechanism.yaml").read_bytes())


def run(tmp_path, text, *extra, name="m.yaml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path, CliRunner().invoke(app, ["verify", str(path), *extra])


def clean(res):
    assert res.exception is None or isinstance(res.exception, SystemExit), repr(res.exception)
    assert "Traceback" not in res.output
    assert "cannot be judged" not in res.output


# ---------------------------------------------------------------------------------------------
# 1. the equality (Eq. 20/23) from well-conditioned pairings, judged against τ

def test_degenerate_paper_parallel_mechanism_has_a_holding_equality(tmp_path):
    """Sec. 6.2 has S2, S4, S5 concurrent (NOTES.md): some Eq. 26 pairings are 0/0 and are
    skipped; the equality read from well-conditioned ones holds, as ε ≈ 1e-15 says it must."""
    res = CliRunner().invoke(app, ["verify", str(DOCS / "paper-parallel.mechanism.yaml"), "--json"])
    assert res.exit_code == 0, res.output
    rep = json.loads(res.output)
    eq = rep["equality"]
    assert eq["holds"] and eq["error"] <= rep["tolerance"]
    assert eq["relative_difference"] <= eq["tolerance"]
    assert eq["lhs"] == pytest.approx(eq["rhs"], rel=1e-12)
    assert eq["degenerate_pairings"], "the 0/0 pairings are named"
    assert {"element": "S5", "pairing": ["S1S3", "S2S4"]} in eq["degenerate_pairings"]
    text = CliRunner().invoke(app, ["verify", str(DOCS / "paper-parallel.mechanism.yaml")]).output
    assert "FAILS" not in text


def test_rounded_J4_fails_the_equality_of_proposition_3(tmp_path):
    """J4 = (1, -3.058824) (6 digits): ε ≈ 4e-8 > τ.  The equality now fails — with a tolerance
    from τ, not 1e-6 — and the diagnosis names Proposition 3 (i)."""
    P = [p if i != 3 else (1.0, -3.058824) for i, p in enumerate(J61)]
    _, res = run(tmp_path, serial_text(P))
    assert res.exit_code == 1, res.output
    diagnosis = [ln for ln in res.output.splitlines() if ln.startswith("- ")]
    assert any("Proposition 3 (i)" in ln and "equality condition fails" in ln for ln in diagnosis), diagnosis
    rep = verify("serial", C, "compliance", P)
    eq = rep["equality"]
    assert not eq["holds"] and eq["error"] > rep["tolerance"]
    # the smallest ε any values reach is the ε of the values computed (those reaching it)
    assert rep["epsilon"] == pytest.approx(eq["error"], rel=1e-2)
    # a looser --tol moves both verdicts together
    loose = verify("serial", C, "compliance", P, tol=1e-6)
    assert loose["realized"] and loose["equality"]["holds"]
    assert loose["equality"]["tolerance"] == pytest.approx(1e3 * eq["tolerance"])


def test_exact_geometry_passes_the_equality():
    rep = verify("serial", C, "compliance", J61)
    assert rep["realized"] and rep["equality"]["holds"]
    assert rep["equality"]["error"] < 1e-14


def test_parallel_equality_failure_names_proposition_4():
    doc = paper_parallel()
    rows = [[*s["point"], *s["direction"]] for s in doc["springs"]]
    # S1 turned by 1e-8 rad (moving it along x would keep K realizable: S1 ∥ S3 and S2, S4, S5
    # concurrent make the realizable set depend on S1 only through that direction): ε ≈ 1e-8 > τ,
    # far below the sides' relative difference a fixed 1e-6 would notice
    rows[0][2] += 1e-8
    rep = verify("parallel", K, "stiffness", rows)
    assert not rep["realized"] and not rep["equality"]["holds"]
    assert rep["equality"]["relative_difference"] < 1e-6 and rep["epsilon"] > rep["tolerance"]
    assert any("Proposition 4 (i)" in ln for ln in rep["diagnosis"]), rep["diagnosis"]


@pytest.mark.parametrize("kind", ["serial", "parallel"])
def test_equality_verdict_agrees_with_epsilon_near_tau(kind):
    """ε_min = |lhs − rhs| / ‖LᵀGL‖_* is exact: on targets moved off a realizable one by
    10^-10.5 .. 10^-7.5, "the equality holds" ⟺ the computed values give ε ≤ τ."""
    rng = np.random.default_rng(11)
    seen = {True: 0, False: 0}
    for _ in range(60):
        P, D = rng.normal(size=(5, 2)), rng.normal(size=(5, 2))
        E = twist_from_point(P) if kind == "serial" else wrench_from_line(P, D)
        M = np.einsum("k,ki,kj->ij", rng.uniform(0.1, 1, 5), E, E)
        X = rng.normal(size=(3, 3))
        X = X + X.T
        L = np.linalg.cholesky(M)
        M = M + 10 ** rng.uniform(-10.5, -7.5) * L @ X @ L.T / np.abs(np.linalg.eigvalsh(X)).max()
        rep = verify(kind, M, "compliance" if kind == "serial" else "stiffness",
                     P if kind == "serial" else np.hstack([P, D]))
        assert rep["equality"]["holds"] == (rep["epsilon"] <= rep["tolerance"])
        assert rep["epsilon"] == pytest.approx(rep["equality"]["error"], rel=1e-2)
        seen[rep["equality"]["holds"]] += 1
    assert seen[True] > 5 and seen[False] > 5


# ---------------------------------------------------------------------------------------------
# 2. degenerate configurations: exit 1 with the degeneracy named, never an exception

DEGENERATE = {
    "J4 = J3": (serial_text([p if i != 3 else J61[2] for i, p in enumerate(J61)]),
                ["J3 and J4 coincide", "not determined"]),
    "all on y = 0": (serial_text([(-2.0, 0.0), (-1.0, 0.0), (0.0, 0.0), (1.0, 0.0), (2.0, 0.0)]),
                     ["J1, J2, J3, J4 and J5 are collinear", "not determined"]),
    "all at the origin": (serial_text([(0.0, 0.0)] * 5), ["J1, J2, J3, J4 and J5 coincide", "not determined"]),
    "J5 on J1 with values": (serial_text([p if i != 4 else J61[0] for i, p in enumerate(J61)], C61),
                             ["J1 and J5 coincide", "ε ="]),
    "J4 at 1e300": (serial_text([p if i != 3 else (1e300, -2.0) for i, p in enumerate(J61)]),
                    ["J4 lies", "at infinity"]),
    "J4 at 1e300 with values": (serial_text([p if i != 3 else (1e300, -2.0) for i, p in enumerate(J61)], C61),
                                ["J4 lies", "ε = inf"]),
}


@pytest.mark.parametrize("case", sorted(DEGENERATE))
def test_degenerate_configuration_is_not_realized_and_named(tmp_path, case):
    text, expected = DEGENERATE[case]
    _, res = run(tmp_path, text)
    clean(res)
    assert res.exit_code == 1, res.output
    assert "Singular matrix" not in res.output and "too large" not in res.output
    diagnosis = [ln for ln in res.output.splitlines() if ln.startswith("- ")]
    for want in expected:
        assert any(want in ln for ln in diagnosis), (want, diagnosis)
    _, res = run(tmp_path, text, "--json")
    clean(res)
    assert res.exit_code == 1
    rep = json.loads(res.output)  # non-finite numbers are null, never NaN/Infinity
    assert rep["realized"] is False and rep["diagnosis"]


@pytest.mark.parametrize("move", ["same axis", "four concurrent"])
def test_degenerate_parallel_configuration_is_named(tmp_path, move):
    doc = paper_parallel()
    for s in doc["springs"]:
        s.pop("stiffness")
        s.pop("attachments")
    doc.pop("quality"), doc.pop("achieved"), doc.pop("construction")
    if move == "same axis":
        doc["springs"][3]["point"], doc["springs"][3]["direction"] = doc["springs"][1]["point"], doc["springs"][1]["direction"]
        want = "S2 and S4 lie on the same axis"
    else:  # S1 through (0.25, -0.5), where S2, S4 and S5 meet
        doc["springs"][0]["point"] = [0.25, -0.5]
        want = "S1, S2, S4 and S5 are concurrent at (0.25, -0.5)"
    _, res = run(tmp_path, dump_yaml(doc))
    clean(res)
    assert res.exit_code == 1, res.output
    assert any(want in ln for ln in res.output.splitlines() if ln.startswith("- ")), res.output


# ---------------------------------------------------------------------------------------------
# 3. the printed report is plain text: units and file names survive

@pytest.mark.parametrize("units, kind, shown", [
    (("m", "N"), "serial", "[rad/(N·m)]"),
    (("µm", "mN"), "serial", "[rad/(mN·µm)]"),
    (("µm", "mN"), "parallel", "[mN/µm]"),
])
def test_units_appear_in_the_table(tmp_path, units, kind, shown):
    if kind == "serial":
        text = serial_text(J61, C61, units=units)
    else:
        doc = paper_parallel()
        doc["units"] = {"length": units[0], "force": units[1]}
        text = dump_yaml(doc)
    _, res = run(tmp_path, text)
    assert res.exit_code == 0, res.output
    table = res.output.split("equality (")[0]
    assert shown in table, res.output


def test_file_names_are_printed_verbatim(tmp_path):
    path, res = run(tmp_path, serial_text(J61, C61), name="m[bold]x :smile:.yaml")
    assert res.exit_code == 0
    assert res.output.startswith(f"{path}: REALIZED"), res.output


# ---------------------------------------------------------------------------------------------
# 4. the target is checked like a spec's matrix

@pytest.mark.parametrize("matrix, contains", [
    ([[0.58, 0.46, -0.32], [0.47, 0.52, -0.34], [-0.32, -0.34, 0.28]], "matrix is not symmetric"),
    ([[1e13, 0, 0], [0, 1, 0], [0, 0, 1]], "numerically singular"),
    ([[1, 2, 0], [2, 1, 0], [0, 0, 1]], "not positive definite"),
])
def test_target_is_validated_like_a_spec(tmp_path, matrix, contains):
    path, res = run(tmp_path, serial_text(J61, C61, target=matrix))
    clean(res)
    assert res.exit_code == 2, res.output
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"{path}: target.compliance: "), lines
    assert contains in lines[0]
    spec = tmp_path / "spec.yaml"
    spec.write_text(dump_yaml({"compliance": matrix}))
    out = CliRunner().invoke(app, ["serial", str(spec), "--no-svg", "-o", str(tmp_path / "o.yaml")])
    assert out.exit_code == 2
    # the same message, up to the file and the field path
    assert out.output.strip().split(": compliance: ", 1)[1] == lines[0].split(": target.compliance: ", 1)[1]


def test_target_within_the_symmetry_tolerance_is_symmetrized(tmp_path):
    target = [row[:] for row in C]
    target[0][1] += 1e-14
    _, res = run(tmp_path, serial_text(J61, C61, target=target), "--json")
    assert res.exit_code == 0, res.output


# ---------------------------------------------------------------------------------------------
# 5. a spring's attachments must lie on its axis

def test_attachment_off_the_axis_is_a_failed_condition(tmp_path):
    doc = paper_parallel()
    doc["springs"][4]["attachments"][1] = [1.75, -0.4]  # S5 is the line y = -0.5
    _, res = run(tmp_path, dump_yaml(doc), "--json")
    assert res.exit_code == 1, res.output
    rep = json.loads(res.output)
    assert rep["epsilon"] <= rep["tolerance"]  # K itself is realized by the axes as written
    s5 = next(a for a in rep["attachments"] if a["spring"] == "S5")
    assert not s5["holds"] and s5["distances"][1] > 1e-3 and s5["distances"][0] < 1e-9
    assert all(a["holds"] for a in rep["attachments"] if a["spring"] != "S5")
    assert any(ln.startswith("S5: attachment 2") and "off the axis" in ln and "ℓ" in ln
               for ln in rep["diagnosis"]), rep["diagnosis"]
    _, res = run(tmp_path, dump_yaml(doc))
    assert res.exit_code == 1 and "NOT REALIZED" in res.output


def test_attachments_on_the_axis_pass(tmp_path):
    doc = paper_parallel()
    doc["springs"][4]["attachments"][1] = [3.0, -0.5]  # elsewhere on the axis
    _, res = run(tmp_path, dump_yaml(doc), "--json")
    assert res.exit_code == 0, res.output
    assert len(json.loads(res.output)["attachments"]) == 5


def test_coincident_attachments_fail(tmp_path):
    doc = paper_parallel()
    doc["springs"][2]["attachments"][1] = list(doc["springs"][2]["attachments"][0])
    _, res = run(tmp_path, dump_yaml(doc))
    assert res.exit_code == 1
    assert "S3: its two attachments coincide" in res.output


# ---------------------------------------------------------------------------------------------
# 6. quality with values ≤ 0, and how such values are named

def test_quality_is_reported_with_a_zero_value(tmp_path):
    values = list(C61)
    values[1] = 0.0
    _, res = run(tmp_path, serial_text(J61, values), "--json")
    assert res.exit_code == 1
    rep = json.loads(res.output)
    q = rep["quality"]
    assert q is not None and q["value_ratio"] is None
    assert q["margin"] == pytest.approx(0.0) and set(q["sensitivity"]) == {f"J{i}" for i in range(1, 6)}
    assert q["rounding"]["digits"] == 3 and q["enclosing_radius"] == pytest.approx(2.0)
    assert rep["components"][1]["status"] == "rigid joint"
    assert any(ln.startswith("J2 = 0: a rigid joint") for ln in rep["diagnosis"])
    text = CliRunner().invoke(app, ["verify", str(tmp_path / "m.yaml")]).output
    assert "value ratio n/a" in text


def test_negative_value_is_named_and_not_low_leverage():
    values = list(C61)
    values[4] = -0.8
    rep = verify("serial", C, "compliance", J61, values)
    assert not rep["realized"]
    assert any(ln.startswith("J5 = -0.8 < 0: Eq. 21 violated") for ln in rep["diagnosis"]), rep["diagnosis"]
    assert not any("low-leverage" in ln and "J5" in ln for ln in rep["diagnosis"])


def test_low_leverage_list_has_only_small_positive_leverages():
    values = list(C61)
    values[0] *= 1 + 1e-4
    values[4] = 1e-9  # positive, leverage ~1e-8
    rep = verify("serial", C, "compliance", J61, values)
    line = next(ln for ln in rep["diagnosis"] if "low-leverage" in ln)
    assert "J5" in line
    listed = re.findall(r"(J\d) ([-+0-9.e]+)", line.split(":", 1)[1])
    assert listed and all(0 < float(x) < 1e-3 for _, x in listed)


def test_quality_is_documented():
    doc = (DOCS / "verify-json.md").read_text(encoding="utf-8")
    row = next(ln for ln in doc.splitlines() if ln.startswith("| `quality`"))
    for key in ("enclosing_radius", "value_ratio", "margin", "sensitivity", "rounding"):
        assert f"`{key}`" in row
    for key in ("attachments", "degeneracies", "values_determined"):
        assert f"| `{key}`" in doc
