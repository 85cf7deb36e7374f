"""``--units LENGTH,FORCE`` (compliance_synth.design.conversion): every number written converted by its
unit — exactly the decimal product rounded once — and the converted file realizes its converted
target (verified again, through the CLI); bad --units are exit 2 with one line."""
from __future__ import annotations

import json
from decimal import Decimal
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from compliance_synth.behaviour.units import FORCES, LENGTHS
from compliance_synth.cli.main import app

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
# Examples with units, each with a conversion that changes both units where it can.
CASES = [("compliant-wrist", "mm", "N"), ("paper-serial", "mm", "kN"), ("paper-parallel", "in", "lbf"),
         ("mems-stage-um", "nm", "µN"), ("flexure-stage-mm", "m", "N"), ("gripper-pad", "um", "kgf")]


# Typed and rank-deficient specs (mm, N) with what their verdict names: the examples with types or a
# rank, and hand-written ones for the other families (rank 1 of each kind, a force line, a guide with a
# torsional spring, lines through the centre with one).
RANKED = ["xy-stage", "virtual-pivot", "leaf-spring-guide", "rotation-stiff-stage"]
HAND = {
    "force-line": ("serial", "compliance: [[0.2, -0.2, 0.02], [-0.2, 0.4, -0.02], [0.02, -0.02, 0.002]]\n"
                   "rank: 2\ntypes: [R, P, R]\n"),
    "rotation": ("serial", "compliance: [[0.025, -0.015, 0.005], [-0.015, 0.009, -0.003], [0.005, -0.003, 0.001]]\n"
                 "rank: 1\ncomponents: 1\n"),
    "translation": ("serial", "compliance: [[0.009, 0.003, 0], [0.003, 0.001, 0], [0, 0, 0]]\nrank: 1\ntypes: [P]\n"),
    "line": ("parallel", "stiffness: [[50, 0, -100], [0, 0, 0], [-100, 0, 200]]\nrank: 1\ncomponents: 1\n"),
    "torsion": ("parallel", "stiffness: [[0, 0, 0], [0, 0, 0], [0, 0, 3000]]\nrank: 1\ntypes: [T]\n"),
    "guide-torsional": ("parallel", "stiffness: [[0, 0, 0], [0, 200, 0], [0, 0, 40000]]\nrank: 2\ntypes: [L, L, T]\n"),
    "lines-torsional": ("parallel", "stiffness: [[100, 0, 0], [0, 200, 0], [0, 0, 5000]]\ntypes: [L, T, L]\n"),
}
# A value's dimension L^a F^b by its component type: (a, b).
VALUE_DIMENSION = {"revolute": (-1, -1), "prismatic": (1, -1), "line": (-1, 1), "torsional": (1, 1)}


def _run(tmp_path, name, *extra):
    return _run_spec(tmp_path, EXAMPLES / f"{name}.yaml", *extra)


def _run_spec(tmp_path, spec, *extra):
    kind = yaml.safe_load(spec.read_text())["mechanism"]
    out = tmp_path / f"{spec.stem}{'-converted' if extra else ''}.yaml"
    res = CliRunner().invoke(app, [kind, str(spec), "-o", str(out), "--no-svg", *extra])
    return res, out


def _times(x, factor):
    return float(Decimal(repr(float(x))) * factor)


def _factors(a, length, force):
    """(s_L, s_F): new units per old one, exact decimals, from file ``a``'s units."""
    return (Decimal(LENGTHS[a["units"]["length"]]) / Decimal(LENGTHS[length]),
            Decimal(FORCES[a["units"]["force"]]) / Decimal(FORCES[force]))


def _check_converted(a, b, length, force):
    """Every number of file ``b`` is file ``a``'s times its unit's factor, exactly (each entry's
    shortest repr times the exact decimal factor, rounded once); directions and words kept but for
    the lengths they name."""
    assert (b["units"]["length"], b["units"]["force"]) == (length, force)
    sL, sF = _factors(a, length, force)
    serial = a["mechanism"] == "serial"
    for ca, cb in zip(a["joints" if serial else "springs"], b["joints" if serial else "springs"]):
        kind = ca.get("type", "revolute" if serial else "line")
        assert cb.get("type", "revolute" if serial else "line") == kind
        where = "position" if serial else "point"
        assert cb[where] == [_times(x, sL) for x in ca[where]]
        value = "compliance" if serial else "stiffness"
        dl, df = VALUE_DIMENSION[kind]
        assert cb[value] == _times(ca[value], sL ** dl * sF ** df), (kind, ca[value], cb[value])
        assert cb.get("direction") == ca.get("direction")  # unitless (a prismatic joint's, a line spring's)
        if ca.get("attachments") is not None:
            assert cb["attachments"] == [[_times(x, sL) for x in p] for p in ca["attachments"]]
    form = "compliance" if "compliance" in a["target"] else "stiffness"  # either form, either kind
    # by how many of the entry's indices are the rotation's: translational, coupling, rotational block
    block = ((sL / sF, 1 / sF, 1 / (sF * sL)) if form == "compliance" else (sF / sL, sF, sF * sL))
    for i in range(3):
        for j in range(3):
            assert b["target"][form][i][j] == _times(a["target"][form][i][j], block[(i == 2) + (j == 2)])
    assert b["target"].get("rank") == a["target"].get("rank")
    assert b["achieved"]["error"] <= b["achieved"]["tolerance"]  # the file carries its own ε and τ


def _verified(path):
    rep = CliRunner().invoke(app, ["verify", "--json", str(path)])
    assert rep.exit_code == 0, rep.output
    data = json.loads(rep.stdout)
    assert data["realized"] and data["epsilon"] <= data["tolerance"]
    return data


@pytest.mark.parametrize("name,length,force", CASES)
def test_a_converted_file_is_every_number_by_its_unit_and_realizes(tmp_path, name, length, force):
    res, plain = _run(tmp_path, name)
    assert res.exit_code == 0, res.output
    res, converted = _run(tmp_path, name, "--units", f"{length},{force}")
    assert res.exit_code == 0, res.output
    _check_converted(yaml.safe_load(plain.read_text()), yaml.safe_load(converted.read_text()), length, force)
    _verified(converted)


def _typed_or_ranked_spec(tmp_path, name):
    if name in HAND:
        kind, body = HAND[name]
        (tmp_path / "specs").mkdir(exist_ok=True)
        spec = tmp_path / "specs" / f"{name}.yaml"
        spec.write_text(f"mechanism: {kind}\nunits: {{length: mm, force: N}}\n{body}seed: 0\n")
        return spec
    return EXAMPLES / f"{name}.yaml"


@pytest.mark.parametrize("name", RANKED + sorted(HAND))
@pytest.mark.parametrize("length,force", [("m", "kN"), ("in", "lbf")])
def test_typed_and_rank_deficient_designs_convert_by_type_and_verify_the_same(tmp_path, name, length, force):
    """A prismatic joint's compliance by length/force, a revolute one's by rad/(force·length), a line
    spring's stiffness by force/length, a torsional one's by force·length/rad; below rank 3 the
    target's entries by block too, and the converted file verifies with the same verdict: realized,
    the same rank, the same kind of rigid or free direction, its point in the new length unit, the
    kernel kept."""
    spec = _typed_or_ranked_spec(tmp_path, name)
    res, plain = _run_spec(tmp_path, spec)
    assert res.exit_code == 0, res.output
    res, converted = _run_spec(tmp_path, spec, "--units", f"{length},{force}")
    assert res.exit_code == 0, res.output
    a, b = yaml.safe_load(plain.read_text()), yaml.safe_load(converted.read_text())
    _check_converted(a, b, length, force)
    before, after = _verified(plain), _verified(converted)
    assert after.get("rank") == before.get("rank") and after["types"] == before["types"]
    if before.get("rank") in (1, 2):
        kb, ka = before["kernel"], after["kernel"]
        assert ka["kind"] == kb["kind"] and ka["kept"] and kb["kept"]
        sL, _ = _factors(a, length, force)
        if kb["point"] is not None:  # the direction's point: a length (from the converted matrix, to roundoff)
            assert ka["point"] == pytest.approx([float(Decimal(repr(x)) * sL) for x in kb["point"]], rel=1e-12,
                                                abs=1e-12 * float(sL) * max(1.0, *map(abs, kb["point"])))
        if kb["direction"] is not None:
            assert ka["direction"] == pytest.approx(kb["direction"], abs=1e-12)


@pytest.mark.parametrize("arg,words", [("mm", "expected LENGTH,FORCE"), ("kg,N", "kg is a mass, not a length"),
                                       ("mm,kg", "kg is a mass, not a force"), ("N,mm", "N is a force, not a length")])
def test_bad_units_are_one_line_exit_2(tmp_path, arg, words):
    res, out = _run(tmp_path, "compliant-wrist", "--units", arg)
    assert res.exit_code == 2 and words in res.output and len(res.output.strip().splitlines()) == 1
    assert not out.exists()


def test_a_spec_without_units_cannot_be_converted(tmp_path):
    spec = tmp_path / "s.yaml"
    spec.write_text("mechanism: serial\ncompliance: [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]\n")
    res = CliRunner().invoke(app, ["serial", str(spec), "-o", str(tmp_path / "m.yaml"), "--units", "mm,N"])
    assert res.exit_code == 2 and "--units converts from the spec's own units" in res.output
