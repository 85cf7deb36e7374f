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


def _run(tmp_path, name, *extra):
    spec = EXAMPLES / f"{name}.yaml"
    kind = yaml.safe_load(spec.read_text())["mechanism"]
    out = tmp_path / f"{name}{'-converted' if extra else ''}.yaml"
    res = CliRunner().invoke(app, [kind, str(spec), "-o", str(out), "--no-svg", *extra])
    return res, out


def _times(x, factor):
    return float(Decimal(repr(float(x))) * factor)


@pytest.mark.parametrize("name,length,force", CASES)
def test_a_converted_file_is_every_number_by_its_unit_and_realizes(tmp_path, name, length, force):
    res, plain = _run(tmp_path, name)
    assert res.exit_code == 0, res.output
    res, converted = _run(tmp_path, name, "--units", f"{length},{force}")
    assert res.exit_code == 0, res.output
    a, b = yaml.safe_load(plain.read_text()), yaml.safe_load(converted.read_text())
    assert (b["units"]["length"], b["units"]["force"]) == (length, force)
    sL = Decimal(LENGTHS[a["units"]["length"]]) / Decimal(LENGTHS[length])
    sF = Decimal(FORCES[a["units"]["force"]]) / Decimal(FORCES[force])
    serial = a["mechanism"] == "serial"
    for ca, cb in zip(a["joints" if serial else "springs"], b["joints" if serial else "springs"]):
        where = "position" if serial else "point"
        assert cb[where] == [_times(x, sL) for x in ca[where]]
        value = "compliance" if serial else "stiffness"
        assert cb[value] == _times(ca[value], 1 / (sF * sL) if serial else sF / sL)
        if not serial:
            assert cb["direction"] == ca["direction"]
            assert cb["attachments"] == [[_times(x, sL) for x in p] for p in ca["attachments"]]
    form = "compliance" if "compliance" in a["target"] else "stiffness"  # either form, either kind
    block = ({(0, 0): sL / sF, (0, 2): 1 / sF, (2, 2): 1 / (sF * sL)} if form == "compliance"
             else {(0, 0): sF / sL, (0, 2): sF, (2, 2): sF * sL})
    assert b["target"][form][0][2] == _times(a["target"][form][0][2], block[0, 2])
    assert b["target"][form][0][0] == _times(a["target"][form][0][0], block[0, 0])
    assert b["target"][form][2][2] == _times(a["target"][form][2][2], block[2, 2])
    rep = CliRunner().invoke(app, ["verify", "--json", str(converted)])
    assert rep.exit_code == 0
    data = json.loads(rep.stdout)
    assert data["realized"] and data["epsilon"] <= data["tolerance"]
    assert b["achieved"]["error"] <= b["achieved"]["tolerance"]  # the file carries its own ε and τ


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
