"""Files a user can rely on — readable by any YAML tool, valid against csynth's own JSON
Schemas, complete (centre, ℓ, κ, value units, settings, version), and with every written point in
the workspace as written."""
from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import numpy as np
import pytest
import yaml

from compliance_synth.cli.pipeline import synthesize_spec
from compliance_synth.service.api import workspace_from_spec
from compliance_synth.geometry.workspace import box, disk, polygon
from shipped import PLANAR_EXAMPLES

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = PLANAR_EXAMPLES  # the spatial ones: tests/test_spatial_examples.py
SCHEMAS = {name: json.loads((ROOT / "schemas" / f"{name}.schema.json").read_text()) for name in ("spec", "mechanism")}


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """Every example synthesized once: (spec path, mechanism text)."""
    out = []
    for spec in EXAMPLES:
        o = synthesize_spec(spec, None, svg=False)
        assert o.status == "realized", o.message
        out.append((spec, o.mechanism_text))
    return out


def test_every_example_spec_and_written_file_is_valid_against_the_json_schemas(written):
    """Read by PyYAML (YAML 1.1, what most Python users have): numbers are numbers, and the
    documents validate against schemas/*.schema.json."""
    spec_validator = jsonschema.Draft202012Validator(SCHEMAS["spec"])
    mech_validator = jsonschema.Draft202012Validator(SCHEMAS["mechanism"])
    for spec, text in written:
        spec_validator.validate(yaml.safe_load(spec.read_text()))
        doc = yaml.safe_load(text)
        mech_validator.validate(doc)
        assert isinstance(doc["achieved"]["tolerance"], float) and isinstance(doc["achieved"]["error"], float)
    for committed in (ROOT / "docs").glob("*.mechanism.yaml"):
        mech_validator.validate(yaml.safe_load(committed.read_text()))


def test_a_spec_without_mechanism_key_is_valid_for_the_schema():
    """Either kind's spec: `mechanism:` is optional for `csynth serial|parallel` (README)."""
    v = jsonschema.Draft202012Validator(SCHEMAS["spec"])
    v.validate({"compliance": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]})
    assert not v.is_valid({"compliance": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "samples": "many"})
    props = SCHEMAS["spec"]["anyOf"][0]["properties"]
    assert all("description" in p and "examples" in p for p in props.values()), [k for k, p in props.items()
                                                                               if "description" not in p]


def test_the_file_records_what_its_reader_needs(written):
    """Centre, ℓ, κ (the sensitivities are per ℓ), the unit of the values, the settings used and
    the csynth that wrote it — and they agree with the file's own target."""
    from compliance_synth import __version__
    from compliance_synth.behaviour.frames import normalization
    from compliance_synth.behaviour.kernel import ranked_behaviour

    for spec, text in written:
        doc = yaml.safe_load(text)
        t = doc["target"]
        form = "compliance" if "compliance" in t else "stiffness"
        if "rank" in t:  # a target of rank 1 or 2: its direction in words instead (no centre, ℓ, κ)
            behaviour = ranked_behaviour(np.array(t[form], float), form, t["rank"])
            assert t["direction"] == behaviour.direction.text and "centre" not in t
        else:
            n = normalization(np.array(t[form], float), form)
            assert t["centre"] == [float(c) + 0.0 for c in n.centre]
            assert t["characteristic_length"] == float(n.ell) and t["kappa"] == float(n.kappa)
        assert doc["written_by"] == f"csynth {__version__}"
        assert doc["settings"]["components"] == len(doc.get("joints") or doc.get("springs"))
        assert doc["settings"]["objective"] in ("spread", "compact", "balanced", "robust")
        if "units" in doc:
            unit = doc["units"].get("compliance") or doc["units"].get("stiffness")
            assert doc["units"]["length"] in unit and doc["units"]["force"] in unit


@pytest.mark.parametrize("region", [
    box((-40.0, -40.0), (40.0, 40.0)),
    disk((0.0, 0.0), 2.0),
    polygon([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]]),  # L-shaped
])
def test_inward_moves_only_points_outside_as_written(region):
    rng = np.random.default_rng(0)
    inside = rng.uniform(0.2, 0.8, (50, 2)) * (region.scale if region.kind != "disk" else 1.0)
    inside = inside[region.contains(inside, exact=True)]
    assert (region.inward(inside) == inside).all()  # bit for bit
    edge = {"disk": np.array([[2.0000000000000004, 0.0], [0.0, -2.0000000000000004]]),
            "polygon": (np.array([[-40.00000000000001, 3.0], [40.000000000000014, 40.00000000000001]])
                        if region.scale == 80 else np.array([[1.5, 1 + 5.3e-15], [-5.3e-15, 0.5]]))}[region.kind]
    assert not region.contains(edge, exact=True).any() and region.contains(edge).all()
    moved = region.inward(edge)
    assert region.contains(moved, exact=True).all()
    assert np.max(np.abs(moved - edge)) < 1e-12 * max(region.scale, 1.0)


def test_written_points_lie_in_the_workspace_as_written(tmp_path):
    """Joints and attachment points, read back, pass a plain `min <= x <= max` / polygon test."""
    import sys

    sys.path.insert(0, str(ROOT / "tests"))
    from population import compliance_with
    from compliance_synth import stiffness_from_compliance

    rng = np.random.default_rng(16)
    for t in range(12):
        kind = ("serial", "parallel")[t % 2]
        C, c, ell = compliance_with(rng, 10 ** rng.uniform(0, 2), rng.uniform(0, 3), 10 ** rng.uniform(-2, 2), 1.0)
        r = (2.2 if kind == "serial" else 0.9) * ell
        ws = [{"box": {"min": [float(c[0] - r), float(c[1] - r)], "max": [float(c[0] + r), float(c[1] + r)]}},
              {"polygon": [[float(c[0] - r), float(c[1] - r)], [float(c[0] + r), float(c[1] - r)],
                           [float(c[0] + r), float(c[1])], [float(c[0]), float(c[1])],
                           [float(c[0]), float(c[1] + r)], [float(c[0] - r), float(c[1] + r)]]}][t % 4 // 2]
        M = C if kind == "serial" else stiffness_from_compliance(C)
        spec = tmp_path / f"s{t}.yaml"
        spec.write_text(yaml.safe_dump({"mechanism": kind, ("compliance" if kind == "serial" else "stiffness"):
                                        M.tolist(), "workspace": ws, "seed": t}))
        o = synthesize_spec(spec, None, svg=False)
        if o.status != "realized":
            assert o.exit_code == 3, o.message
            continue
        doc = yaml.safe_load(o.mechanism_text)
        region = workspace_from_spec(doc["settings"]["workspace"])
        pts = [j["position"] for j in doc.get("joints") or []] + [a for s in doc.get("springs") or []
                                                                   for a in s["attachments"]]
        assert region.contains(np.array(pts, float), exact=True).all()


@pytest.mark.parametrize("suffix, magic", [(".svg", b"<?xml"), (".png", b"\x89PNG"), (".pdf", b"%PDF")])
def test_draw_writes_the_format_its_suffix_names(tmp_path, suffix, magic):
    from typer.testing import CliRunner

    from compliance_synth.cli.main import app

    mech = ROOT / "docs" / "paper-parallel.mechanism.yaml"
    out = tmp_path / f"d{suffix}"
    r = CliRunner().invoke(app, ["draw", str(mech), "-o", str(out)])
    assert r.exit_code == 0, r.output
    first = out.read_bytes()
    assert first.startswith(magic)
    CliRunner().invoke(app, ["draw", str(mech), "-o", str(out)])
    assert out.read_bytes() == first  # no dates: the same bytes again
    if suffix == ".svg":  # drawn from the file's Mechanism: the synthesis' own diagram
        assert first == (ROOT / "docs" / "paper-parallel.svg").read_bytes()


def test_draw_refuses_an_unknown_format_and_writes_nothing(tmp_path):
    from typer.testing import CliRunner

    from compliance_synth.cli.main import app

    out = tmp_path / "d.jpg"
    r = CliRunner().invoke(app, ["draw", str(ROOT / "docs" / "paper-serial.mechanism.yaml"), "-o", str(out)])
    assert r.exit_code == 2 and "unknown diagram format '.jpg'" in r.output and not out.exists()


def test_pyyaml_reads_every_number_as_csynth_meant(written):
    """PyYAML (YAML 1.1) and csynth's YAML 1.2 reader give the same document, number for number:
    no float read as a string, none read as another float."""
    from compliance_synth.schemas.yaml_loader import load_yaml_bytes

    def same(a, b, path="$"):
        assert type(a) is type(b), (path, a, b)
        if isinstance(a, dict):
            assert list(a) == list(b), path
            for k in a:
                same(a[k], b[k], f"{path}.{k}")
        elif isinstance(a, list):
            assert len(a) == len(b), path
            for i, (x, y) in enumerate(zip(a, b)):
                same(x, y, f"{path}[{i}]")
        else:
            assert a == b, (path, a, b)

    for _, text in written:
        same(yaml.safe_load(text), load_yaml_bytes(text.encode()))
    for committed in (ROOT / "docs").glob("*.mechanism.yaml"):
        same(yaml.safe_load(committed.read_text()), load_yaml_bytes(committed.read_bytes()))
