"""The rule of which element mixes realize which behaviours, one target per cell through the CLI:
spec (``types``, ``rank``) → file → verify.  Realized (exit 0, and verify exit 0 on the written file)
iff the rule says so; otherwise exit 3 naming a mix that works (or that none does), or exit 2 when
the spec asks for fewer components than it may have (three at rank 3, the rank below)."""
from __future__ import annotations

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from compliance_synth.behaviour.mixes import families, realizes
from compliance_synth.cli.main import app
from test_rank_deficient import FAMILIES, MIXES


def _pd(rng):
    a, b = rng.uniform(1.0, 5.0, 2)
    x, y = rng.uniform(-2.0, 2.0, 2)
    T = np.array([[1.0, 0.0, y], [0.0, 1.0, -x], [0.0, 0.0, 1.0]])
    return T @ np.diag([a, b, rng.uniform(0.3, 3.0)]) @ T.T


CELLS = {**{name: (m, r, args, draw) for name, (m, r, args, draw) in FAMILIES.items()},
         "serial-pd": ("serial", 3, {}, _pd), "parallel-pd": ("parallel", 3, {}, lambda rng: np.linalg.inv(_pd(rng)))}


@pytest.mark.parametrize("name", sorted(CELLS))
def test_one_target_per_cell_through_the_cli(name, tmp_path):
    mechanism, rank, args, draw = CELLS[name]
    M = draw(np.random.default_rng(sum(map(ord, name)) + 7))
    form = "compliance" if mechanism == "serial" else "stiffness"
    letters = ("R", "P") if mechanism == "serial" else ("L", "T")
    runner = CliRunner()
    for f, k in MIXES:
        spec = {"mechanism": mechanism, form: M.tolist(), "types": [letters[0]] * f + [letters[1]] * k, "seed": 1}
        if rank < 3:
            spec["rank"] = rank
        path = tmp_path / f"{name}-{f}-{k}.yaml"
        path.write_text(yaml.safe_dump(spec))
        out = tmp_path / f"{name}-{f}-{k}.mechanism.yaml"
        res = runner.invoke(app, [mechanism, str(path), "-o", str(out), "--no-svg"])
        if realizes(families(mechanism, rank, **args), f, k):
            assert res.exit_code == 0, (f, k, res.output)
            assert runner.invoke(app, ["verify", str(out)]).exit_code == 0, (f, k)
        elif f + k < (3 if rank == 3 else rank):
            assert res.exit_code == 2 and "components" in res.output, (f, k, res.output)
        else:
            assert res.exit_code == 3, (f, k, res.output)
            assert "the nearest mix that does" in res.output or "no mix realizes it" in res.output, res.output
            assert not out.exists()
