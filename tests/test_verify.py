"""`csynth verify`: exact verdicts, tampering, diagnosis, and Props. 1/2 against Props. 3/4."""
from __future__ import annotations

import json
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from compliance_synth.cli.main import app
from compliance_synth.cli.pipeline import synthesize_spec
from compliance_synth.behaviour.frames import normalization
from compliance_synth.geometry.screws import twist_from_point, wrench_from_line
from compliance_synth.behaviour.achieved import achieved_exact
from compliance_synth.behaviour.propositions import geometric_condition
from compliance_synth.verification import verify
from compliance_synth.schemas.mechanism import validate_mechanism
from compliance_synth.schemas.yaml_loader import load_yaml_bytes
from compliance_synth.schemas.yaml_writer import dump_yaml

from population import envelope_case

ROOT = Path(__file__).resolve().parent.parent


def _psd_exact(A):
    """All principal minors of a symmetric 3×3 rational matrix are ≥ 0."""
    minors = [A[0][0], A[1][1], A[2][2],
              A[0][0] * A[1][1] - A[0][1] * A[1][0], A[0][0] * A[2][2] - A[0][2] * A[2][0],
              A[1][1] * A[2][2] - A[1][2] * A[2][1]]
    det = (A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) - A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0])
           + A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]))
    return all(m >= 0 for m in minors) and det >= 0


def exact_verdict(kind, target, written, values, tau):
    """ε ≤ τ  ⟺  τM − Δ ⪰ 0 and τM + Δ ⪰ 0, decided in rational arithmetic."""
    from compliance_synth.behaviour.duality import KINDS

    P = achieved_exact(KINDS[kind], written, values)
    M = [[Fraction(float(x)) for x in row] for row in target]
    t = Fraction(tau)
    D = [[P[i][j] - M[i][j] for j in range(3)] for i in range(3)]
    lo = [[t * M[i][j] - D[i][j] for j in range(3)] for i in range(3)]
    hi = [[t * M[i][j] + D[i][j] for j in range(3)] for i in range(3)]
    return _psd_exact(lo) and _psd_exact(hi)


def _written(tmp_path, kind, seed):
    rng = np.random.default_rng(seed)
    C, fixed = envelope_case(rng, kind, ["free", "one", "two", "ill"][seed % 4])
    from compliance_synth import stiffness_from_compliance

    spec = {"mechanism": kind, ("compliance" if kind == "serial" else "stiffness"):
            (C if kind == "serial" else stiffness_from_compliance(C)).tolist(), "seed": seed}
    if fixed:
        spec["fixed"] = {k: (list(v) if kind == "serial" else {"point": list(v["point"]),
                         "direction": list(v["direction"])}) for k, v in fixed.items()}
    path = tmp_path / f"spec{seed}.yaml"
    path.write_text(dump_yaml(spec))
    out = synthesize_spec(path, kind, svg=False)
    assert out.exit_code == 0, out.message
    return load_yaml_bytes(out.mechanism_text.encode())


def _judge(doc):
    mech = validate_mechanism(doc, "m.yaml")
    W = mech.geometry
    rep = verify(mech.mechanism, mech.target.matrix, mech.target.form, W, mech.values)
    return mech, W, rep


@pytest.mark.parametrize("kind", ["serial", "parallel"])
@pytest.mark.parametrize("seed", range(12))
def test_tampering_verdict_matches_exact_computation(tmp_path, kind, seed):
    doc = _written(tmp_path, kind, seed)
    mech, W, rep = _judge(doc)
    assert rep["realized"]
    rng = np.random.default_rng(100 + seed)
    key, vkey = ("joints", "compliance") if kind == "serial" else ("springs", "stiffness")
    ell = rep["characteristic_length"]
    for mode in ("value", "move", "negative"):
        d = json.loads(json.dumps(doc))
        i = int(rng.integers(5))
        comp = d[key][i]
        if mode == "value":
            comp[vkey] *= 1 + 1e-6
        elif mode == "negative":
            comp[vkey] = -comp[vkey]
        else:
            field = "position" if kind == "serial" else "point"
            direction = rng.normal(size=2)
            comp[field] = (np.array(comp[field]) + 1e-6 * ell * direction / np.linalg.norm(direction)).tolist()
        mech2, W2, rep2 = _judge(d)
        exact = exact_verdict(kind, mech2.target.matrix, W2, mech2.values, rep2["tolerance"])
        negative = any(v < 0 for v in mech2.values)
        assert rep2["realized"] == (exact and not negative), (mode, i, rep2["epsilon"], rep2["tolerance"])
        name = rep2["components"][i]["name"]
        diagnosis = rep2["diagnosis"]
        if mode == "negative":
            assert not rep2["realized"]
            ineq = "21" if kind == "serial" else "24"
            # the condition that fails, by name and equation
            assert any(line.startswith(f"{name} = -") and "< 0" in line and f"Eq. {ineq} violated" in line
                       for line in diagnosis), diagnosis
        if not rep2["realized"]:
            assert diagnosis, "a failing verdict must say what does not hold"
            if rep2["epsilon"] > rep2["tolerance"]:  # ε, against τ
                assert any(f"ε = {rep2['epsilon']:.3e}" in line and "τ" in line for line in diagnosis), diagnosis
            if mode == "value":  # the value that differs from the one the geometry implies
                assert rep2["equality"]["holds"]  # the geometry is untouched
                assert any(line.startswith(f"{name}: {vkey} ") and "differs from the value the geometry implies"
                           in line for line in diagnosis), diagnosis
            if mode == "move":  # the moved geometry: either no values realize it, or the values differ
                assert any("equality condition fails" in line or "differs from the value" in line
                           for line in diagnosis), diagnosis
        lev = rep2["components"][i]["leverage"]
        if mode == "value" and 1e-6 * lev > 3 * rep2["tolerance"]:
            # a relative change δ of one value moves ε by about δ times its leverage
            assert not rep2["realized"], f"a 1e-6 change on leverage {lev:.2e} should be caught"


@pytest.mark.parametrize("kind", ["serial", "parallel"])
def test_verdict_does_not_depend_on_units(tmp_path, kind):
    doc = _written(tmp_path, kind, 3)
    key, vkey = ("joints", "compliance") if kind == "serial" else ("springs", "stiffness")
    doc[key][2][vkey] *= 1 + 1e-5
    _, _, base = _judge(doc)
    for s in (1e-3, 7.0, 1e3):
        d = json.loads(json.dumps(doc))
        form = next(iter(d["target"]))
        M = np.array(d["target"][form])
        # lengths ×s: C′ = S C S and K′ = S⁻¹ K S⁻¹ with S = diag(s, s, 1)
        T = np.diag([s, s, 1.0]) if form == "compliance" else np.diag([1 / s, 1 / s, 1.0])
        d["target"][form] = (T @ M @ T).tolist()
        for comp in d[key]:
            for field in ("position", "point"):
                if field in comp:
                    comp[field] = [s * c for c in comp[field]]
            comp.pop("attachments", None)
            if kind == "parallel":  # unit wrenches [n, s m]: k′ = k / s²
                comp[vkey] = comp[vkey] / s ** 2
        d.pop("achieved", None)
        d.pop("construction", None)
        _, _, rep = _judge(d)
        assert rep["realized"] == base["realized"]
        # equal up to the rounding of the rescaled numbers, which is below τ
        assert rep["epsilon"] == pytest.approx(base["epsilon"], abs=max(rep["tolerance"], base["tolerance"]))


def test_propositions_3_and_4_agree_with_1_and_2():
    """The geometric reading of condition (ii) ⟺ the signs of the values (random configurations)."""
    rng = np.random.default_rng(0)
    seen = {True: 0, False: 0}
    for trial in range(3000):
        kind = "serial" if trial % 2 == 0 else "parallel"
        E = (twist_from_point(rng.normal(size=(5, 2))) if kind == "serial"
             else wrench_from_line(rng.normal(size=(5, 2)), rng.normal(size=(5, 2))))
        v = rng.uniform(0.1, 1.0, 5) * np.where(rng.random(5) < 0.3, -1.0, 1.0)
        M = np.einsum("k,ki,kj->ij", v, E, E)
        if np.linalg.eigvalsh(M)[0] <= 0:
            continue
        for pair in ((0, 1), (2, 3)):
            others = [k for k in range(5) if k not in pair]
            algebraic = bool(np.all(v[others] >= 0))
            geometric, text = geometric_condition(kind, M, E, pair)
            assert geometric == algebraic, (kind, pair, v, text)
            seen[algebraic] += 1
    assert seen[True] > 200 and seen[False] > 200


def test_failing_configuration_is_diagnosed_in_paper_terms(tmp_path):
    C = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
    P = [[-2, -2], [-0.5, -0.5], [1, -0.5], [1, 1.0], [2, -2]]  # J4 moved: Eq. 20 fails
    rep = verify("serial", C, "compliance", P)
    assert not rep["realized"]
    text = " ".join(rep["diagnosis"])
    assert "equality condition fails" in text and "Proposition 3" in text


MALFORMED = {
    "two joints": "mechanism: serial\ntarget: {compliance: [[1,0,0],[0,1,0],[0,0,1]]}\njoints:\n"
                  + "".join(f"  - {{name: J{i}, position: [{i}, 0]}}\n" for i in range(1, 3)),
    "a gap in the names": "mechanism: serial\ntarget: {compliance: [[1,0,0],[0,1,0],[0,0,1]]}\njoints:\n"
                          + "".join(f"  - {{name: J{i}, position: [{i}, 0]}}\n" for i in (1, 2, 3, 5)),
    "kind": "mechanism: spatial\ntarget: {compliance: [[1,0,0],[0,1,0],[0,0,1]]}\njoints: []\n",
    "no target": "mechanism: serial\njoints:\n"
                 + "".join(f"  - {{name: J{i}, position: [{i}, 0]}}\n" for i in range(1, 6)),
    "bad number": "mechanism: serial\ntarget: {compliance: [[1,0,0],[0,1,0],[0,0,.nan]]}\njoints:\n"
                  + "".join(f"  - {{name: J{i}, position: [{i}, 0]}}\n" for i in range(1, 6)),
    "string value": "mechanism: serial\ntarget: {compliance: [[1,0,0],[0,1,0],[0,0,1]]}\njoints:\n"
                    + "".join(f"  - {{name: J{i}, position: [{i}, 0], compliance: '1'}}\n" for i in range(1, 6)),
}


@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_malformed_mechanism_files_exit_2(tmp_path, case):
    path = tmp_path / "m.yaml"
    path.write_text(MALFORMED[case])
    res = CliRunner().invoke(app, ["verify", str(path)])
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output
    assert str(path) in res.output


def test_json_report_structure(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert CliRunner().invoke(app, ["serial", str(ROOT / "examples" / "paper-serial.yaml"), "--no-svg"]).exit_code == 0
    res = CliRunner().invoke(app, ["verify", "paper-serial.mechanism.yaml", "--json"])
    assert res.exit_code == 0
    rep = json.loads(res.output)
    for key in ("realized", "epsilon", "tolerance", "components", "equality", "inequalities",
                "degeneracy", "centre", "centre_region", "diagnosis", "value_source"):
        assert key in rep
    assert [c["name"] for c in rep["components"]] == ["J1", "J2", "J3", "J4", "J5"]


def test_tol_option_tightens_the_verdict(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    CliRunner().invoke(app, ["serial", str(ROOT / "examples" / "paper-serial.yaml"), "--no-svg"])
    assert CliRunner().invoke(app, ["verify", "paper-serial.mechanism.yaml", "--tol", "1e-300"]).exit_code == 1
    assert CliRunner().invoke(app, ["verify", "paper-serial.mechanism.yaml", "--tol", "1e-6"]).exit_code == 0


def test_random_points_do_not_verify_through_the_cli(tmp_path):
    """tests/test_paper.py::test_random_points_do_not_verify, through `csynth verify`: exit 1."""
    rng = np.random.default_rng(7)
    C = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
    doc = {"mechanism": "serial", "target": {"compliance": C},
           "joints": [{"name": f"J{k + 1}", "position": [float(x) for x in p]}
                      for k, p in enumerate(rng.normal(size=(5, 2)))]}
    path = tmp_path / "random.yaml"
    path.write_text(dump_yaml(doc))
    res = CliRunner().invoke(app, ["verify", str(path)])
    assert res.exit_code == 1, res.output
    assert "NOT REALIZED" in res.output and "Traceback" not in res.output
