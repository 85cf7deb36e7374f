"""Targets written the way designers think (compliance_synth.behaviour.principal): principal values at a
centre, turned by an angle in degrees; the same bits on every CPU (no library trigonometry)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from typer.testing import CliRunner

from compliance_synth.cli.main import app
from compliance_synth.behaviour.frames import normalization
from compliance_synth.behaviour.principal import compliance_from_principal, cos_sin_degrees, stiffness_from_principal


@pytest.mark.parametrize("theta", [0.0, 90.0, 180.0, 270.0, -90.0, 360.0, 450.0, -720.0, 1e6 * 90.0])
def test_multiples_of_90_degrees_are_exact(theta):
    c, s = cos_sin_degrees(theta)
    k = round(theta / 90.0) % 4
    assert (c, s) == [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)][k]


def test_other_angles_to_the_last_digit():
    """Within a unit in the last place of an extended-precision reference (x87 long double)."""
    rng = np.random.default_rng(31)
    pi = np.longdouble("3.14159265358979323846264338327950288")
    for theta in np.concatenate([rng.uniform(-720, 720, 2000), [30.0, 45.0, 60.0, 1e-300, 44.999999]]):
        c, s = cos_sin_degrees(float(theta))
        r = np.fmod(np.longdouble(theta), np.longdouble(360)) * pi / np.longdouble(180)
        assert abs(c - np.cos(r)) <= 2.3e-16 and abs(s - np.sin(r)) <= 2.3e-16, theta


def test_the_compliance_form_is_its_formula():
    """C = T C₀ Tᵀ (docs/conventions.md); its centre, D and c_φ come back (the worked example)."""
    C = np.array(compliance_from_principal((10.0, -5.0), (0.02, 0.005), math.degrees(math.atan2(4, 3)), 1e-4))
    np.testing.assert_allclose(C, [[0.0129, 0.0122, -0.0005], [0.0122, 0.0246, -0.001], [-0.0005, -0.001, 1e-4]],
                               rtol=0, atol=1e-17)
    n = normalization(C, "compliance")
    np.testing.assert_allclose(n.centre, [10.0, -5.0], rtol=1e-13)
    np.testing.assert_allclose(np.linalg.eigvalsh(n.D), [0.005, 0.02], rtol=1e-12)
    # at 0°, exactly: D = diag(a, b) and b = c_φ (y, −x)
    assert compliance_from_principal((10.0, -5.0), (0.02, 0.005), 0.0, 1e-4) == [
        [0.02 + 1e-4 * 25, 0.0 + 1e-4 * 50, -5.0 * 1e-4], [1e-4 * 50, 0.005 + 1e-4 * 100, -1e-4 * 10],
        [-5.0 * 1e-4, -1e-4 * 10, 1e-4]]


def test_the_stiffness_form_is_the_inverse_of_the_reciprocal_compliance():
    rng = np.random.default_rng(32)
    for _ in range(50):
        centre = rng.normal(size=2) * 10
        a, b, r = 10 ** rng.uniform(-2, 2, 3)
        theta = float(rng.uniform(-180, 180))
        K = np.array(stiffness_from_principal(centre, (a, b), theta, r))
        C = np.array(compliance_from_principal(centre, (1 / a, 1 / b), theta, 1 / r))
        np.testing.assert_allclose(K @ C, np.eye(3), atol=1e-9 * np.linalg.cond(K))


def test_a_spec_may_give_its_target_in_principal_form(tmp_path):
    (tmp_path / "p.yaml").write_text(
        "units: {length: mm, force: N}\n"
        "compliance: {centre: [10, -5], translational: [0.02, 0.005], angle: 53.13010235415598, rotational: 0.0001}\n")
    res = CliRunner().invoke(app, ["serial", str(tmp_path / "p.yaml"), "-o", str(tmp_path / "m.yaml"), "--no-svg"])
    assert res.exit_code == 0, res.stderr
    (tmp_path / "q.yaml").write_text("compliance: {centre: [0, 0], translational: [1, -1], angle: 0, rotational: 1}\n")
    res = CliRunner().invoke(app, ["serial", str(tmp_path / "q.yaml"), "-o", str(tmp_path / "n.yaml"), "--no-svg"])
    assert res.exit_code == 2 and "principal values must be positive" in res.stderr


def test_atan2_degrees_against_an_extended_precision_reference():
    from compliance_synth.behaviour.principal import atan2_degrees

    rng = np.random.default_rng(32)
    pi = np.longdouble("3.14159265358979323846264338327950288")
    for x, y in np.concatenate([rng.standard_normal((2000, 2)), [[1.0, 1.0], [-1.0, 1e-300], [3.0, -4.0]]]):
        ref = np.arctan2(np.longdouble(y), np.longdouble(x)) * np.longdouble(180) / pi
        assert abs(atan2_degrees(float(y), float(x)) - float(ref)) <= 1e-13, (x, y)


@pytest.mark.parametrize("form", ["compliance", "stiffness"])
def test_verify_prints_the_form_back_and_the_file_records_it(tmp_path, form):
    """A spec in principal form: the file's target holds the matrix and the form as given; verify
    (--json target_form) gives the form back to 1e-12, the larger translational value first."""
    import json

    import yaml

    given = {"centre": [12.5, -3.0], "translational": [0.02, 0.05], "angle": 25.0, "rotational": 4e-4}
    if form == "stiffness":
        given = {"centre": [12.5, -3.0], "translational": [50.0, 20.0], "angle": 25.0, "rotational": 2500.0}
    spec = tmp_path / "s.yaml"
    kind = "serial" if form == "compliance" else "parallel"
    spec.write_text(yaml.safe_dump({"mechanism": kind, form: given}))
    runner = CliRunner()
    assert runner.invoke(app, [kind, str(spec), "-o", str(tmp_path / "m.yaml"), "--no-svg"]).exit_code == 0
    doc = yaml.safe_load((tmp_path / "m.yaml").read_text())
    assert doc["target"]["principal"] == given and len(doc["target"][form]) == 3
    res = runner.invoke(app, ["verify", "--json", str(tmp_path / "m.yaml")])
    back = json.loads(res.stdout)["target_form"]
    a, b = sorted(given["translational"], reverse=True)
    angle = given["angle"] + (90.0 if given["translational"][0] < given["translational"][1] else 0.0)
    angle = angle - 180.0 if angle > 90.0 else angle
    want = [*given["centre"], a, b, angle, given["rotational"]]
    got = [*back["centre"], *back["translational"], back["angle"], back["rotational"]]
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
    text = runner.invoke(app, ["verify", str(tmp_path / "m.yaml")]).stdout
    assert f"target in principal form ({form}): centre (12.5, -3)" in text and "stale" not in text
    # a hand edit of the recorded form (not of the matrix): a warning, the verdict the matrix's
    edited = (tmp_path / "m.yaml").read_text().replace("angle: 25.0", "angle: 26.0")
    (tmp_path / "e.yaml").write_text(edited)
    res = runner.invoke(app, ["verify", str(tmp_path / "e.yaml")])
    assert res.exit_code == 0 and "warning: stale principal form" in res.stdout
