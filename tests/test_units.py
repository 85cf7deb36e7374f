"""The unit table (compliance_synth.behaviour.units): every unit's exact decimal factor agrees with pint's
(the tests' oracle; csynth never imports pint), and names are checked by dimension."""
from __future__ import annotations

from decimal import Decimal

import pint
import pytest
from typer.testing import CliRunner

from compliance_synth.cli.main import app
from compliance_synth.behaviour.units import FORCES, LENGTHS, check_unit

PINT = {"m": "meter", "cm": "centimeter", "mm": "millimeter", "µm": "micrometer", "μm": "micrometer",
        "um": "micrometer", "nm": "nanometer", "in": "inch", "ft": "foot",
        "N": "newton", "kN": "kilonewton", "mN": "millinewton", "µN": "micronewton", "μN": "micronewton",
        "uN": "micronewton", "lbf": "pound_force", "kgf": "kilogram_force"}


@pytest.mark.parametrize("name, si", [*((n, "meter") for n in LENGTHS), *((n, "newton") for n in FORCES)])
def test_every_factor_agrees_with_pint(name, si):
    ureg = pint.UnitRegistry()
    factor = Decimal(LENGTHS.get(name) or FORCES[name])
    assert float(factor) == pytest.approx(ureg.Quantity(1, PINT[name]).to(si).magnitude, rel=1e-15)


@pytest.mark.parametrize("dimension, name, words", [
    ("force", "kg", "kg is a mass, not a force"), ("force", "mm", "mm is a length, not a force"),
    ("length", "N", "N is a force, not a length"), ("length", "furlong", "unknown length unit 'furlong'"),
    ("force", "s", "s is a time, not a force"),
])
def test_names_are_checked_by_dimension(dimension, name, words):
    with pytest.raises(ValueError, match=words):
        check_unit(dimension, name)


def test_a_spec_with_a_mass_for_a_force_is_exit_2(tmp_path):
    (tmp_path / "s.yaml").write_text("compliance: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\nunits: {length: mm, force: kg}\n")
    res = CliRunner().invoke(app, ["serial", str(tmp_path / "s.yaml"), "-o", str(tmp_path / "m.yaml"), "--no-svg"])
    assert res.exit_code == 2 and "units.force: kg is a mass, not a force" in res.stderr
    assert not (tmp_path / "m.yaml").exists()
