"""The exported JSON Schemas are current, and the models accept/reject what docs/formats.md says."""
from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from typer.testing import CliRunner

from compliance_synth.cli.main import app
from compliance_synth.schemas.export import json_schemas
from compliance_synth.schemas.spec import validate_spec
from conftest import pinned_bytes

SCHEMAS = Path(__file__).resolve().parent.parent / "schemas"


@pytest.mark.parametrize("key", ["spec", "mechanism", "spatial_mechanism"])
@pinned_bytes
def test_committed_schema_files_are_current(key):
    committed = json.loads((SCHEMAS / f"{key}.schema.json").read_text())
    assert committed == json_schemas()[key], "stale: run `make schemas`"


def test_schema_command_prints_both():
    res = CliRunner().invoke(app, ["schema"])
    assert res.exit_code == 0
    assert set(json.loads(res.output)) == {"spec", "mechanism", "spatial_mechanism"}


def test_schema_command_writes_files(tmp_path):
    res = CliRunner().invoke(app, ["schema", "--out", str(tmp_path)])
    assert res.exit_code == 0
    for key in ("spec", "mechanism", "spatial_mechanism"):
        assert json.loads((tmp_path / f"{key}.schema.json").read_text()) == json_schemas()[key]


def test_schema_command_makes_its_folder_and_refuses_a_file(tmp_path):
    res = CliRunner().invoke(app, ["schema", "--out", str(tmp_path / "new" / "schemas")])
    assert res.exit_code == 0, res.output
    assert sorted(os.listdir(tmp_path / "new" / "schemas")) == ["mechanism.schema.json", "spatial_mechanism.schema.json",
                                                                   "spec.schema.json"]
    (tmp_path / "plain").write_text("a file\n")
    for out in (tmp_path / "plain", tmp_path / "plain" / "below"):
        res = CliRunner().invoke(app, ["schema", "--out", str(out)])
        assert res.exit_code == 2 and len(res.stderr.splitlines()) == 1, res.output
    assert (tmp_path / "plain").read_text() == "a file\n"


def test_schema_names_the_components_that_can_be_fixed():
    # editors validating against the JSON Schema flag `fixed: {J9: ...}` as csynth does (the
    # models check the names against `components:`; the schema allows the largest n, 8)
    kinds = [k for k in json_schemas()["spec"]["anyOf"] if not k["title"].endswith("6")]  # planar: 3×3
    assert len(kinds) == 2
    for kind in kinds:
        fixed = kind["properties"]["fixed"]
        prefix = fixed["propertyNames"]["enum"][0][0]
        assert fixed["propertyNames"] == {"enum": [f"{prefix}{i}" for i in range(1, 9)]}
        assert fixed["maxProperties"] == 7
    assert {kind["properties"]["fixed"]["propertyNames"]["enum"][0] for kind in kinds} == {"J1", "S1"}


GOOD = {"compliance": [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]}


@pytest.mark.parametrize("patch, field", [
    ({"compliance": [[1, 0, 0], [0, 1, 0], [0, 0, True]]}, "compliance"),
    ({"compliance": [[1, 0, 0], [0, 1, 0], [0, 0, "1"]]}, "compliance"),
    ({"seed": -1}, "seed"),
    ({"seed": 1.0}, "seed"),
    ({"seed": True}, "seed"),
    ({"colour": "red"}, "colour"),
    ({"fixed": {"J7": [0, 0]}}, "fixed"),
    ({"fixed": {f"J{i}": [i, i * i] for i in range(1, 6)}}, "fixed"),  # all five: one must stay free
    ({"fixed": {"J5": [0, 0]}, "components": 4}, "fixed"),  # J1..J4 only
    ({"components": 9}, "components"),
    ({"components": 2}, "components"),
    ({"units": {"length": "m"}}, "units.force"),
])
def test_spec_model_rejects(patch, field):
    from compliance_synth.schemas.common import SchemaError

    with pytest.raises(SchemaError, match=rf"spec.yaml: {field}"):
        validate_spec({**GOOD, **patch}, "serial", "spec.yaml")


def test_unknown_joint_message():
    from compliance_synth.schemas.common import SchemaError

    with pytest.raises(SchemaError, match=r"^spec.yaml: fixed.J7: unknown joint \(expected J1..J5\)$"):
        validate_spec({**GOOD, "fixed": {"J7": [0, 0]}}, "serial", "spec.yaml")


def test_mechanism_kind_must_match():
    from compliance_synth.schemas.common import SchemaError

    with pytest.raises(SchemaError, match="mechanism: this spec is for 'parallel', not 'serial'"):
        validate_spec({**GOOD, "mechanism": "parallel"}, "serial", "spec.yaml")
