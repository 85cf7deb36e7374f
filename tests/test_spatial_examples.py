"""The shipped 6×6 examples (examples/spatial-*.yaml) and the Python API on 6×6 targets: each is
synthesized as `csynth parallel` would (and as `make demo`'s batch does), the written file
verifies, its matrix recomputed with numpy from the file's numbers realizes the spec, both files
are valid against the JSON Schemas, the drawing's labels do not overlap; the API's result is the
same design, the same file when written, and reports per element on a stack."""
from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

import compliance_synth as cs
from compliance_synth.cli.main import app
from compliance_synth.cli.pipeline import synthesize_spec
from compliance_synth.schemas.mechanism import load_any_mechanism
from shipped import SPATIAL_EXAMPLES
from test_spatial_drawing import drawn_labels, overlaps

ROOT = Path(__file__).resolve().parent.parent
SCHEMAS = {name: json.loads((ROOT / "schemas" / f"{name}.schema.json").read_text())
           for name in ("spec", "spatial_mechanism")}
NAMES = [p.stem for p in SPATIAL_EXAMPLES]
U = 2.0 ** -53


def _spec(name):
    return yaml.safe_load((ROOT / "examples" / f"{name}.yaml").read_text())


def _wrench(s):
    """A spring's unit wrench [f; m] (m about the origin) from its file entry, with numpy."""
    n = np.array(s["direction"], float)
    if s["type"] == "torsional":
        return np.concatenate([np.zeros(3), n])
    r = np.array(s["point"], float)
    return np.concatenate([n, np.cross(r, n) + s.get("pitch", 0.0) * n])


def _independent_epsilon(doc, K):
    """ε = ‖L⁻¹(K̂ − K)L⁻ᵀ‖₂ recomputed from the file's numbers with numpy (LAPACK: a test's
    check, not the product's), and τ = max(1e-9, 100 u γ) likewise."""
    W = np.array([_wrench(s) for s in doc["springs"]])
    k = np.array([s["stiffness"] for s in doc["springs"]])
    K_hat = (W.T * k) @ W
    L = np.linalg.cholesky(K)
    Li = np.linalg.inv(L)
    E = Li @ (K_hat - K) @ Li.T
    gamma = np.linalg.norm(np.abs(Li) @ np.abs(K) @ np.abs(Li).T, 2)
    return float(np.linalg.norm(0.5 * (E + E.T), 2)), max(1e-9, 100 * U * gamma)


@pytest.fixture(scope="module")
def written():
    """Every spatial example as `csynth parallel` writes it (spec name -> outcome)."""
    out = {}
    for spec in SPATIAL_EXAMPLES:
        o = synthesize_spec(spec, None, svg=True)
        assert o.status == "realized" and o.space == "spatial", o.message
        out[spec.stem] = o
    return out


def test_there_are_two_spatial_examples():
    assert NAMES == ["spatial-rcc", "spatial-wrist"]


@pytest.mark.parametrize("name", NAMES)
def test_example_is_realized_as_an_independent_recomputation_says(written, name):
    doc = yaml.safe_load(written[name].mechanism_text)
    K = np.array(_spec(name)["stiffness"], float)
    epsilon, tau = _independent_epsilon(doc, K)
    assert epsilon <= tau, (epsilon, tau)
    assert all(s["stiffness"] > 0 for s in doc["springs"])
    kinds = [s["type"] for s in doc["springs"]]
    if name == "spatial-wrist":  # j* = 2: two screw springs, where the coupling needs them (O3)
        assert kinds.count("screw") == 2 and kinds.count("line") == 4
    else:  # trace-zero: line springs only (O1)
        assert kinds == ["line"] * 6


def test_the_rcc_centre_is_the_peg_tip():
    res = CliRunner().invoke(app, ["classify", str(ROOT / "examples/spatial-rcc.yaml"), "--json"])
    assert res.exit_code == 0, res.output
    report = json.loads(res.stdout)
    assert np.allclose(report["centre"], [0, 0, -150], atol=1e-9), report["centre"]
    assert report["parallel"]["screws_needed"] == 0 and report["parallel"]["rho"] == 0.0


@pytest.mark.parametrize("name", NAMES)
def test_written_file_verifies_and_both_files_fit_the_schemas(written, name, tmp_path):
    path = tmp_path / f"{name}.mechanism.yaml"
    path.write_text(written[name].mechanism_text)
    res = CliRunner().invoke(app, ["verify", str(path), "--json"])
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["realized"] is True
    jsonschema.Draft202012Validator(SCHEMAS["spec"]).validate(_spec(name))
    jsonschema.Draft202012Validator(SCHEMAS["spatial_mechanism"]).validate(yaml.safe_load(written[name].mechanism_text))


def test_the_spec_schema_tells_a_bad_6x6_spec():
    """Control: the schema is not vacuous for 6×6 specs."""
    v = jsonschema.Draft202012Validator(SCHEMAS["spec"])
    good = _spec("spatial-rcc")
    assert v.is_valid(good)
    assert not v.is_valid({**good, "types": ["L", "X", "L", "L", "L", "L"]})
    assert not v.is_valid({**good, "components": 13})
    assert not v.is_valid({**good, "stiffness": good["stiffness"][:5]})
    assert not v.is_valid({**good, "workspace": {"disk": {"centre": [0, 0], "radius": 1}}})


@pytest.mark.parametrize("name", NAMES)
def test_drawing_labels_do_not_overlap(written, name, tmp_path):
    path = tmp_path / f"{name}.mechanism.yaml"
    path.write_text(written[name].mechanism_text)
    labels = drawn_labels(load_any_mechanism(path))
    assert len(labels) == 4 * 6
    pairs = overlaps([box for _, box in labels])
    assert pairs == [], [(labels[i][0], labels[j][0]) for i, j in pairs]
    assert written[name].svg_text.startswith("<?xml")


def test_the_wrist_with_one_screw_spring_is_exit_3_with_the_certificate(tmp_path):
    spec = {**_spec("spatial-wrist"), "types": ["L", "L", "L", "L", "L", "S"]}
    path = tmp_path / "wrist1.yaml"
    path.write_text(yaml.safe_dump(spec))
    res = CliRunner().invoke(app, ["parallel", str(path), "-o", str(tmp_path / "w.mechanism.yaml")])
    assert res.exit_code == 3, res.output
    assert "needs 2 screw springs (j*, O3), types allows 1" in res.stderr and "ε = |ρ| = 3.0e-01" in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "w.mechanism.yaml").exists()


# --- the Python API on 6×6 targets -----------------------------------------------------------------

@pytest.mark.parametrize("name", NAMES)
def test_api_result_is_the_commands_design_and_writes_the_same_file(written, name, tmp_path):
    spec = _spec(name)
    r = cs.synthesize_parallel(spec["stiffness"], seed=0)
    doc = yaml.safe_load(written[name].mechanism_text)
    assert r.names == tuple(s["name"] for s in doc["springs"])
    assert r.types == tuple(s["type"] for s in doc["springs"])
    assert r.stiffnesses.tolist() == [s["stiffness"] for s in doc["springs"]]
    assert r.directions.tolist() == [s["direction"] for s in doc["springs"]]
    assert r.points.tolist() == [s["point"] for s in doc["springs"]]
    assert r.pitches.tolist() == [s.get("pitch", 0.0) for s in doc["springs"]]
    out = tmp_path / "api.mechanism.yaml"
    cs.write_mechanism(r, out, units=spec["units"], svg=tmp_path / "api.svg")
    assert out.read_text() == written[name].mechanism_text
    assert (tmp_path / "api.svg").read_text() == written[name].svg_text
    report = cs.verify(out)
    assert report["realized"] and report["space"] == "spatial"
    assert cs.verify(r)["epsilon"] == report["epsilon"]


def test_api_serial_on_a_6x6_compliance_and_its_words():
    C = np.linalg.inv(np.array(_spec("spatial-rcc")["stiffness"], float))
    C = 0.5 * (C + C.T)
    r = cs.synthesize_serial(C, seed=4, components=8)
    assert r.kind == "serial" and r.names == tuple(f"J{i}" for i in range(1, 9))
    assert r.compliances.shape == (8,) and (r.compliances > 0).all()
    assert r.axes.shape == r.points.shape == (8, 3)
    assert np.allclose(np.sum(r.axes * r.axes, axis=1), 1.0)
    with pytest.raises(AttributeError, match="a serial result has no stiffnesses"):
        r.stiffnesses
    assert cs.verify(r)["realized"]


def test_api_stack_reports_per_element_and_matches_single_calls():
    K = np.array(_spec("spatial-rcc")["stiffness"], float)
    bad = -K
    stack = cs.synthesize_parallel(np.stack([K, bad, 2.0 * K]), seed=7)
    assert stack.ok.tolist() == [True, False, True]
    assert stack.messages[0] is None and "positive" in stack.messages[1]
    assert np.isnan(stack.values[1]).all() and stack.values.shape == (3, 6)
    for i, M in ((0, K), (2, 2.0 * K)):
        one = cs.synthesize_parallel(M, seed=7 + i)
        assert stack.values[i].tolist() == one.values.tolist()
        assert stack.take(i).elements == one.elements
    with pytest.raises(cs.CsynthError):
        stack.take(1)
    seeds = np.array([[3, 1]])
    grid = cs.synthesize_parallel(np.stack([[K, K]]), seed=seeds)
    assert grid.ok.shape == (1, 2) and grid.values[0, 1].tolist() == cs.synthesize_parallel(K, seed=1).values.tolist()


def test_api_fixed_and_designs_on_a_6x6_target():
    K = np.array(_spec("spatial-rcc")["stiffness"], float)
    r = cs.synthesize_parallel(K, fixed={"S1": {"point": [0, 0, -150], "direction": [0, 0, 2]}}, seed=0)
    assert r.fixed == (0,) and len(r.names) == 7
    assert r.points[0].tolist() == [0, 0, -150] and r.directions[0].tolist() == [0, 0, 1]
    assert cs.verify(r)["realized"]
    d = cs.synthesize_parallel(K, designs=3, seed=0)
    assert d.ok.tolist() == [True] * 3 and d.values.shape == (3, 6)
    assert d.take(0).values.tolist() == cs.synthesize_parallel(K, seed=0).values.tolist()


@pytest.mark.parametrize("call, field", [
    (lambda K: cs.synthesize_parallel(K, workspace={"disk": {"centre": [0, 0], "radius": 1}}), "workspace"),
    (lambda K: cs.synthesize_parallel(K, construction={"T12": [0, 0]}), "construction"),
    (lambda K: cs.synthesize_parallel(K, types=["L", "X", "L", "L", "L", "L"]), "types[1]"),
    (lambda K: cs.synthesize_parallel(K, components=13), "components"),
    (lambda K: cs.synthesize_parallel(K, fixed={"S9": {"point": [0, 0, 0], "direction": [1, 0, 0]}}), "fixed.S9"),
    (lambda K: cs.synthesize_parallel(K, fixed={"S1": {"point": [0, 0], "direction": [1, 0, 0]}}), "fixed.S1.point"),
    (lambda K: cs.synthesize_parallel(np.stack([K, K]), fixed={"S1": {"point": [0, 0, 0], "direction": [1, 0, 0]}}),
     "fixed"),
    (lambda K: cs.synthesize_parallel(K, seed=-1), "seed"),
    (lambda K: cs.synthesize_parallel(K[:, ::-1]), "stiffness"),
])
def test_api_bad_arguments_name_their_field(call, field):
    K = np.array(_spec("spatial-rcc")["stiffness"], float)
    with pytest.raises(cs.SpecError) as info:
        call(K)
    assert str(info.value).startswith(f"{field}: "), str(info.value)


def test_batch_reports_each_specs_space(tmp_path):
    """`csynth batch` (make demo) takes 6×6 specs beside planar ones; the report says which is which."""
    specs = tmp_path / "specs"
    specs.mkdir()
    for name in ("spatial-wrist", "paper-serial"):
        (specs / f"{name}.yaml").write_text((ROOT / "examples" / f"{name}.yaml").read_text())
    (specs / "broken.yaml").write_text((ROOT / "examples" / "spatial-wrist.yaml").read_text() + "samples: 0\n")
    res = CliRunner().invoke(app, ["batch", str(specs), "--out", str(tmp_path / "out"), "--report",
                                   str(tmp_path / "r.json"), "--jobs", "1"])
    assert res.exit_code == 1, res.output  # the broken spec: some spec failed
    rows = {Path(r["path"]).stem: r for r in json.loads((tmp_path / "r.json").read_text())["results"]}
    assert rows["spatial-wrist"]["space"] == "spatial" and rows["spatial-wrist"]["status"] == "realized"
    assert rows["paper-serial"]["space"] == "planar"
    assert rows["broken"]["space"] is None and "samples" in rows["broken"]["message"]
    assert (tmp_path / "out" / "spatial-wrist.mechanism.yaml").exists() and (tmp_path / "out" / "spatial-wrist.svg").exists()


def test_api_edge_arguments_of_6x6_calls():
    """Found in review: a stack whose types no target can take reports per element with the single
    call's words; seeds beyond int64 in a stack are a SpecError naming seed; a numpy integer is a
    count and a bool is not; designs at most 100 (as --designs); an empty stack is an empty result."""
    rng = np.random.default_rng(1)
    A = rng.normal(size=(6, 6))
    K = A @ A.T + 6 * np.eye(6)
    stack = cs.synthesize_parallel(np.stack([K, K]), types="LLLLLTT")
    with pytest.raises(cs.NoMechanismError) as single:
        cs.synthesize_parallel(K, types="LLLLLTT")
    assert stack.ok.tolist() == [False, False] and stack.messages[0] == str(single.value)
    for seed in (2 ** 63 - 1, 2 ** 70, np.array([2 ** 63, 1], dtype=np.uint64)):
        with pytest.raises(cs.SpecError, match="^seed: "):
            cs.synthesize_parallel(np.stack([K, K]), seed=seed)
    assert cs.synthesize_parallel(np.stack([K, K]), seed=2 ** 63 - 2).ok.all()
    assert cs.synthesize_parallel(K, samples=np.int64(50)).values.tolist() == \
        cs.synthesize_parallel(K, samples=50).values.tolist()
    with pytest.raises(cs.SpecError, match="^samples: "):
        cs.synthesize_parallel(K, samples=True)
    with pytest.raises(cs.SpecError, match="^designs: "):
        cs.synthesize_parallel(K, designs=101)
    empty = cs.synthesize_parallel(np.zeros((0, 6, 6)))
    assert empty.ok.shape == (0,) and empty.values.shape == (0, 6)
    with pytest.raises(cs.CsynthError):  # a ragged matrix: a csynth error, as before 6×6 targets
        cs.synthesize_parallel([[1, 0, 0], [0, 1], [0, 0, 1]])
