"""The paper's Section 6 examples, to the digits of paper/NOTES.md."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from compliance_synth.cli.main import app
from compliance_synth import (compliance_from_stiffness, stiffness_from_compliance,
                              synthesize_parallel, synthesize_serial)
from compliance_synth.behaviour.frames import normalization
from compliance_synth.verification import verify
from compliance_synth.schemas.mechanism import load_mechanism
from compliance_synth.schemas.spec import construction_dict, fixed_dict, load_spec

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
C_EXACT = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
K_EXACT = [[6, -4, 2], [-4, 12, 10], [2, 10, 18]]


def test_centre_and_conversions():
    for M, form in ((C_EXACT, "compliance"), (K_EXACT, "stiffness")):
        n = normalization(M, form)
        np.testing.assert_allclose(n.centre, [17 / 14, -8 / 7], rtol=0, atol=1e-14)
    np.testing.assert_allclose(stiffness_from_compliance(C_EXACT), K_EXACT, rtol=0, atol=1e-12)
    np.testing.assert_allclose(compliance_from_stiffness(K_EXACT), C_EXACT, rtol=0, atol=1e-14)


def test_serial_61_from_explicit_choices():
    spec = load_spec(EXAMPLES / "paper-serial.yaml", "serial")
    r = synthesize_serial(spec.compliance, fixed=fixed_dict(spec), construction=construction_dict(spec))
    expected = [[-2, -2], [-0.5, -0.5], [1, -0.5], [1, -52 / 17], [2, -2]]
    np.testing.assert_allclose(r.positions, expected, rtol=0, atol=1e-14)
    np.testing.assert_allclose(r.compliances, [0.0022222, 0.0088889, 0.1667433, 0.0221456, 0.0800000],
                               rtol=0, atol=5e-8)
    assert r.positions[0].tolist() == [-2.0, -2.0] and r.positions[4].tolist() == [2.0, -2.0]
    assert r.warnings == ()


def test_serial_61_construction_points():
    from compliance_synth.design.record import construction_record

    spec = load_spec(EXAMPLES / "paper-serial.yaml", "serial")
    r = synthesize_serial(spec.compliance, fixed=fixed_dict(spec), construction=construction_dict(spec))
    rec = construction_record(r)
    pts = rec["points"]
    np.testing.assert_allclose(pts["T12"], [1.484848, -1.575758], atol=1e-6)
    np.testing.assert_allclose(pts["T34"], [3, -2.333333], atol=1e-6)
    np.testing.assert_allclose(pts["T23"], [1.611111, -2.333333], atol=1e-6)
    np.testing.assert_allclose(pts["P"], [0.833333, -3.000000], atol=1e-6)


def test_parallel_62_from_explicit_choices():
    spec = load_spec(EXAMPLES / "paper-parallel.yaml", "parallel")
    r = synthesize_parallel(spec.stiffness, fixed=fixed_dict(spec), construction=construction_dict(spec))
    np.testing.assert_allclose(r.stiffnesses, [4.6666667, 1.6666667, 3.1428571, 6.7460317, 1.7777778],
                               rtol=0, atol=5e-8)
    np.testing.assert_allclose(r.stiffnesses, [14 / 3, 5 / 3, 22 / 7, 425 / 63, 16 / 9], rtol=1e-13)
    w = r.elements * np.sign(r.elements[:, [1, 1, 1, 0, 0]].sum(axis=1, keepdims=True))
    expected = [[0, 1, 1], [0.4472136, -0.8944272, 0], [0, 1, 2], [0.7592566, -0.6507914, 0.2169305], [1, 0, 0.5]]
    for got, want in zip(r.elements, expected):
        sign = np.sign(np.dot(got, want))
        np.testing.assert_allclose(sign * got, want, atol=5e-8)
    # S2, S4, S5 concurrent and S1 ∥ S3 (NOTES.md): written with a degeneracy warning
    assert r.degeneracy < 1e-12
    assert any("degenerate" in w for w in r.warnings)


@pytest.mark.parametrize("kind", ["serial", "parallel"])
def test_paper_examples_through_the_cli(kind, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = CliRunner().invoke(app, [kind, str(EXAMPLES / f"paper-{kind}.yaml")])
    assert res.exit_code == 0, res.output
    mech = load_mechanism(tmp_path / f"paper-{kind}.mechanism.yaml")
    report = verify(mech.mechanism, mech.target.matrix, mech.target.form, mech.geometry, mech.values)
    assert report["realized"] and report["epsilon"] < 1e-14
    assert (tmp_path / f"paper-{kind}.svg").read_text().startswith("<?xml")
    if kind == "serial":
        np.testing.assert_allclose(mech.values,
                                   [0.0022222, 0.0088889, 0.1667433, 0.0221456, 0.08], atol=5e-8)
    else:
        np.testing.assert_allclose(mech.values,
                                   [4.6666667, 1.6666667, 3.1428571, 6.7460317, 1.7777778], atol=5e-8)
        assert mech.warnings


def test_serial_61_geometry_only_verifies(tmp_path):
    doc = tmp_path / "geometry.yaml"
    doc.write_text(
        "mechanism: serial\n"
        "target: {compliance: [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]}\n"
        "joints:\n"
        "  - {name: J1, position: [-2, -2]}\n"
        "  - {name: J2, position: [-0.5, -0.5]}\n"
        "  - {name: J3, position: [1, -0.5]}\n"
        f"  - {{name: J4, position: [1, {-52 / 17!r}]}}\n"
        "  - {name: J5, position: [2, -2]}\n")
    res = CliRunner().invoke(app, ["verify", str(doc)])
    assert res.exit_code == 0, res.output
    assert "0.16674" in res.output


def test_rounded_J4_is_judged_not_realized(tmp_path):
    """NOTES.md: J4 rounded to 6 digits already gives ε = 2.7e-7 > τ."""
    P = [[-2, -2], [-0.5, -0.5], [1, -0.5], [1, -3.058824], [2, -2]]
    rep = verify("serial", C_EXACT, "compliance", P)
    assert not rep["realized"]
    assert rep["epsilon"] > 1e-8  # least-squares values; NOTES quotes 2.7e-7 for Eq. 25 values


def test_random_points_do_not_verify(tmp_path):
    rng = np.random.default_rng(7)
    rep = verify("serial", C_EXACT, "compliance", rng.normal(size=(5, 2)))
    assert not rep["realized"] and rep["diagnosis"]
