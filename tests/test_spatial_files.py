"""Spatial mechanism files (docs/formats.md, "Spatial mechanism files") and ``csynth verify`` on them
(docs/verify-json.md, "Spatial files"): realizing files from seeded trace-zero targets verify with
ε ≤ τ, ε recomputed independently (numpy, from the YAML numbers) agrees, tampered files are refused
(exit 1), invalid files exit 2 naming the field."""
from __future__ import annotations

import copy
import json
import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from compliance_synth.cli.main import app
from compliance_synth.errors import SpecError
from compliance_synth.schemas.mechanism import load_mechanism
from compliance_synth.schemas.yaml_writer import dump_yaml
from compliance_synth.service.spatial_files import spatial_document, write_spatial_mechanism
from compliance_synth.service.verify6 import SPATIAL_ELEMENT_KEYS, SPATIAL_KEYS, SPATIAL_REFIT_KEYS
from compliance_synth.spatial.classify import classify6
from compliance_synth.spatial.lines import screw_elements
from compliance_synth.spatial.target6 import target6
from spatial_cases import np_epsilon, np_epsilon_of, np_line, np_screw, np_unit, random_rotation, trace_zero_target

ROOT = Path(__file__).resolve().parents[1]
U = 2.0 ** -53
MEASURED = {}


def verify_json(path, *extra):
    res = CliRunner().invoke(app, ["verify", "--json", *extra, str(path)])
    return res.exit_code, (json.loads(res.stdout) if res.stdout.strip() else None), res


def write(tmp_path, doc, name="m.mechanism.yaml"):
    path = tmp_path / name
    path.write_text(dump_yaml(doc), encoding="utf-8")
    return path


# --- realizing files -----------------------------------------------------------------------------

def _population(tmp_path, count, seed):
    rng = np.random.default_rng(seed)
    worst, worst_ratio, worst_gap = 0.0, 0.0, 0.0
    for case in range(count):
        M, form, mechanism = trace_zero_target(rng)
        path = tmp_path / f"c{case}.mechanism.yaml"
        write_spatial_mechanism(path, M, form, mechanism)
        code, report, res = verify_json(path)
        assert code == 0, (case, res.output)
        assert report["realized"] and report["epsilon"] <= report["tolerance"]
        doc = yaml.safe_load(path.read_text())
        eps_np = np_epsilon_of(doc)
        assert eps_np <= report["tolerance"], case
        assert abs(report["epsilon"] - eps_np) <= 1e-2 * report["tolerance"], case
        worst = max(worst, report["epsilon"])
        worst_ratio = max(worst_ratio, report["epsilon"] / report["tolerance"])
        worst_gap = max(worst_gap, abs(report["epsilon"] - eps_np))
    MEASURED[f"population {count}"] = (worst, worst_ratio, worst_gap)
    print(f"\n{count} files: worst ε {worst:.2e}, worst ε/τ {worst_ratio:.2e}, worst |ε − ε_numpy| {worst_gap:.2e}")
    return worst_ratio


def test_realizing_files_verify(tmp_path):
    assert _population(tmp_path, 40, 32) < 1e-2


@pytest.mark.slow
def test_realizing_files_verify_population(tmp_path):
    assert _population(tmp_path, 1000, 3200) < 1e-2


def test_rank_deficient_file_verifies(tmp_path):
    # three line springs along the axes: a rank-3 stiffness
    K = np.zeros((6, 6))
    for n, r, k in (([1, 0, 0], [0, 1, 0], 2.0), ([0, 1, 0], [0, 0, 1], 3.0), ([0, 0, 1], [1, 0, 0], 5.0)):
        w = np_line(np.array(n, float), np.array(r, float))
        K += k * np.outer(w, w)
    path = write(tmp_path, spatial_document(K, "stiffness", "parallel", rank=3))
    code, report, res = verify_json(path)
    assert code == 0, res.output
    assert report["rank"] == 3 and report["degeneracy"] > 0.1


def screw_file(rng, serial):
    """A file written directly from six random screw springs (helical joints) with pitches, and its
    target their sum: realized to rounding."""
    items, M = [], np.zeros((6, 6))
    for k in range(6):
        axis, point, pitch, value = rng.normal(size=3), rng.normal(size=3), float(rng.normal()), float(10 ** rng.uniform(-1, 1))
        item = {"name": f"{'J' if serial else 'S'}{k + 1}", "type": "helical" if serial else "screw",
                "point": [float(v) for v in point], ("axis" if serial else "direction"): [float(v) for v in axis],
                "pitch": pitch, ("compliance" if serial else "stiffness"): value}
        x = np_screw(item, serial)
        M += value * np.outer(x, x)
        items.append(item)
    form = "compliance" if serial else "stiffness"
    return {"space": "spatial", "mechanism": "serial" if serial else "parallel",
            "target": {form: [[float(v) for v in row] for row in M]}, ("joints" if serial else "springs"): items}


@pytest.mark.parametrize("serial", [False, True])
def test_screw_elements_verify_and_a_changed_pitch_is_refused(tmp_path, serial):
    rng = np.random.default_rng(7 + serial)
    for case in range(10):
        doc = screw_file(rng, serial)
        code, report, res = verify_json(write(tmp_path, doc))
        assert code == 0, res.output
        assert abs(report["epsilon"] - np_epsilon_of(doc)) <= 1e-2 * report["tolerance"]
        bad = copy.deepcopy(doc)
        item = bad["joints" if serial else "springs"][case % 6]
        item["pitch"] += 1e-3 * (1 + abs(item["pitch"]))
        code, report, res = verify_json(write(tmp_path, bad))
        assert code == 1 and report["epsilon"] > report["tolerance"], res.output
        assert report["epsilon"] == pytest.approx(np_epsilon_of(bad), rel=1e-6)


@pytest.mark.parametrize("name,screws,count", [("rcc", 0, 0), ("wrist", None, 2)])
def test_examples_are_realized_and_their_files_are_current(name, screws, count):
    spec = yaml.safe_load((ROOT / f"docs/spatial/{name}.yaml").read_text())
    committed = ROOT / f"docs/spatial/{name}.mechanism.yaml"
    doc = spatial_document(spec["stiffness"], "stiffness", "parallel", spec["units"], screws=screws)
    assert yaml.safe_load(committed.read_text()) == doc
    assert sum(i["type"] == "screw" for i in doc["springs"]) == count
    res = CliRunner().invoke(app, ["verify", str(committed)])
    assert res.exit_code == 0 and "REALIZED" in res.stdout and "NOT REALIZED" not in res.stdout, res.output
    assert np_epsilon_of(doc) <= 1e-9


def _screw_population(tmp_path, count, seed):
    """O3's construction (j* screw elements among six) on random positive definite targets
    (κ₆ up to about 1e4 by a scaled spectrum, moved up to 30 ℓ₆, units 10^±3), written and verified."""
    rng = np.random.default_rng(seed)
    worst, js = 0.0, set()
    for case in range(count):
        Q_, _ = np.linalg.qr(rng.normal(size=(6, 6)))
        K = (Q_ * 10.0 ** rng.uniform(-2, 2, 6)) @ Q_.T
        s, a = 10.0 ** rng.uniform(-3, 3), 10.0 ** rng.uniform(-3, 3)
        d = np.array([1, 1, 1, s, s, s])
        K = a * K * d[:, None] * d[None, :]
        form, mechanism = ("stiffness", "parallel") if case % 2 == 0 else ("compliance", "serial")
        try:
            t = target6(K, form)
        except ValueError:  # beyond the κ₆ limit: not a target
            continue
        j = classify6(t)[mechanism].screws_needed
        js.add(j)
        path = tmp_path / f"s{case}.mechanism.yaml"
        doc = write_spatial_mechanism(path, K, form, mechanism, screws=None)
        items = doc["springs" if mechanism == "parallel" else "joints"]
        assert sum(i["type"] in ("screw", "helical") for i in items) == j and len(items) == 6
        code, report, res = verify_json(path)
        assert code == 0, (case, res.output)
        assert abs(report["epsilon"] - np_epsilon_of(doc)) <= 1e-2 * report["tolerance"]
        worst = max(worst, report["epsilon"] / report["tolerance"])
    print(f"\n{count} screw-element files: j* in {sorted(js)}, worst ε/τ {worst:.2e}")
    return worst, js


def test_screw_construction_files_verify(tmp_path):
    worst, js = _screw_population(tmp_path, 30, 33)
    assert worst < 1e-2 and js >= {1, 2}


@pytest.mark.slow
def test_screw_construction_files_verify_population(tmp_path):
    worst, js = _screw_population(tmp_path, 300, 3300)
    assert worst < 1e-2 and js >= {1, 2, 3}


# --- tampering ------------------------------------------------------------------------------------

def _perpendicular(axis, rng):
    a = np_unit(axis)
    v = rng.normal(size=3)
    v -= (v @ a) * a
    return np_unit(v)


def _tamper(doc, how, rng):
    """A copy of a realizing file with one change (the first line element, or any element for a
    value)."""
    bad = copy.deepcopy(doc)
    serial = bad["mechanism"] == "serial"
    items = bad["joints" if serial else "springs"]
    key = "axis" if serial else "direction"
    lines = [i for i in items if i["type"] in ("revolute", "line")]
    T = target6(np.array(bad["target"]["compliance" if serial else "stiffness"]),
                "compliance" if serial else "stiffness")
    ell = T.ell
    if how == "value":
        item = items[int(rng.integers(len(items)))]
        item["compliance" if serial else "stiffness"] *= 1.001
    elif how == "negative":
        item = items[int(rng.integers(len(items)))]
        item["compliance" if serial else "stiffness"] *= -1.0
    elif how == "axis moved":
        item = lines[0]
        item["point"] = [float(p + 1e-3 * ell * d) for p, d in zip(item["point"], _perpendicular(item[key], rng))]
        item.pop("attachments", None)
    elif how == "direction rotated":
        item = lines[0]
        a, b = np_unit(item[key]), _perpendicular(item[key], rng)
        item[key] = [float(v) for v in np.cos(1e-3) * a + np.sin(1e-3) * b]
        item.pop("attachments", None)
    elif how == "pitch":
        item = lines[0]
        item["type"] = "helical" if serial else "screw"
        item["pitch"] = 1e-3 * ell
        item.pop("attachments", None)
    elif how == "attachment":
        item = lines[0]
        a = item["attachments"][1]
        item["attachments"][1] = [float(p + 1e-3 * ell * d) for p, d in zip(a, _perpendicular(item[key], rng))]
    return bad


@pytest.mark.parametrize("how", ["value", "negative", "axis moved", "direction rotated", "pitch", "attachment"])
def test_tampered_files_are_refused(tmp_path, how):
    rng = np.random.default_rng(abs(hash(how)) % 1000)
    checked = 0
    for case in range(30):
        M, form, mechanism = trace_zero_target(rng)
        if how == "attachment" and mechanism == "serial":
            continue
        doc = spatial_document(M, form, mechanism)
        if how != "value" and how != "negative" and not any(
                i["type"] in ("revolute", "line") for i in doc.get("joints", doc.get("springs"))):
            continue
        bad = _tamper(doc, how, rng)
        code, report, res = verify_json(write(tmp_path, bad))
        assert code == 1 and not report["realized"], (how, case, res.output)
        if how in ("negative", "attachment"):
            assert report["reasons"], report
        else:
            assert report["epsilon"] > report["tolerance"], (how, case, report["epsilon"])
            assert report["epsilon"] == pytest.approx(np_epsilon_of(bad), rel=1e-6)
        checked += 1
    assert checked >= 10


def test_tol_overrides_tau(tmp_path):
    rng = np.random.default_rng(5)
    doc = spatial_document(*trace_zero_target(rng))
    bad = _tamper(doc, "value", rng)
    path = write(tmp_path, bad)
    code, report, _ = verify_json(path)
    assert code == 1
    code, report, _ = verify_json(path, "--tol", "0.5")
    assert code == 0 and report["tolerance"] == 0.5 and report["tolerance_source"] == "tol"


# --- invalid files --------------------------------------------------------------------------------

def _base():
    spec = yaml.safe_load((ROOT / "docs/spatial/rcc.yaml").read_text())
    return spatial_document(spec["stiffness"], "stiffness", "parallel", spec["units"])


def _edit(path, value):
    def apply(doc):
        *head, last = path
        node = doc
        for p in head:
            node = node[p]
        if value is KeyError:
            del node[last]
        else:
            node[last] = value
        return doc
    return apply


INVALID = [
    ("missing direction", _edit(["springs", 0, "direction"], KeyError), "springs[0].direction"),
    ("zero direction", _edit(["springs", 0, "direction"], [0, 0, 0]), "springs[0].direction"),
    ("short point", _edit(["springs", 0, "point"], [0, 0]), "springs[0].point"),
    ("pitch on a line spring", _edit(["springs", 0, "pitch"], 0.1), "pitch"),
    ("screw without pitch", _edit(["springs", 0, "type"], "screw"), "pitch"),
    ("point on a torsional spring", _edit(["springs", 3, "point"], [0, 0, 0]), "springs[3]"),
    ("unknown type", _edit(["springs", 0, "type"], "coil"), "springs[0].type"),
    ("unknown key", _edit(["springs", 0, "colour"], "red"), "springs[0].colour"),
    ("text value", _edit(["springs", 0, "stiffness"], "hard"), "springs[0].stiffness"),
    ("5 rows", _edit(["target", "stiffness"], [[1] * 6] * 5), "target.stiffness"),
    ("3x3 target", _edit(["target", "stiffness"], [[1, 0, 0], [0, 1, 0], [0, 0, 1]]), "target.stiffness"),
    ("not symmetric", lambda d: (d["target"]["stiffness"][0].__setitem__(1, 5.0), d)[1], "target.stiffness"),
    ("not positive definite", _edit(["target", "stiffness"], [[-1.0 if i == j == 0 else float(i == j)
                                                              for j in range(6)] for i in range(6)]),
     "target.stiffness"),
    ("joints in a parallel file", _edit(["joints"], [{"name": "J1", "type": "prismatic", "axis": [1, 0, 0],
                                                      "compliance": 1.0}]), "joints"),
    ("no springs", _edit(["springs"], KeyError), "springs"),
    ("bad mechanism", _edit(["mechanism"], "hybrid"), "mechanism"),
    ("duplicate name", _edit(["springs", 1, "name"], "S1"), "S1"),
    ("one attachment", _edit(["springs", 0, "attachments"], [[0, 0, 0]]), "springs[0].attachments"),
]


@pytest.mark.parametrize("name,edit,field", INVALID, ids=[c[0] for c in INVALID])
def test_invalid_files_exit_2_naming_the_field(tmp_path, name, edit, field):
    path = write(tmp_path, edit(_base()))
    res = CliRunner().invoke(app, ["verify", str(path)])
    assert res.exit_code == 2, (name, res.output)
    lines = res.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"{path}: "), res.stderr
    assert field in lines[0], lines[0]
    assert "Traceback" not in res.output


def test_serial_prismatic_point_and_helical_pitch_are_checked(tmp_path):
    rng = np.random.default_rng(3)
    doc = screw_file(rng, True)
    bad = copy.deepcopy(doc)
    bad["joints"][0]["type"] = "prismatic"
    res = CliRunner().invoke(app, ["verify", str(write(tmp_path, bad))])
    assert res.exit_code == 2 and "joints[0]" in res.stderr and "point" in res.stderr, res.stderr
    bad = copy.deepcopy(doc)
    del bad["joints"][2]["pitch"]
    res = CliRunner().invoke(app, ["verify", str(write(tmp_path, bad))])
    assert res.exit_code == 2 and "joints[2]" in res.stderr and "pitch" in res.stderr, res.stderr


def test_other_commands_refuse_a_spatial_file_in_one_line(tmp_path):
    path = write(tmp_path, _base())
    with pytest.raises(Exception, match="spatial mechanism file"):
        load_mechanism(path)
    res = CliRunner().invoke(app, ["verify", "--refit", "S1", str(path)])
    assert res.exit_code == 2 and len(res.stderr.splitlines()) == 1 and "--refit values" in res.stderr, res.output
    assert "Traceback" not in res.output and not (tmp_path / "m.refit.mechanism.yaml").exists()
    res = CliRunner().invoke(app, ["verify", "--within", "1%", str(path)])
    assert res.exit_code == 2 and "--within" in res.stderr, res.output


# --- the JSON report's keys are documented ----------------------------------------------------------

def documented_spatial_keys(text):
    section = text.split("## Spatial files", 1)[1]
    table = section.split("| spatial key | type | meaning |", 1)[1].split("\n## ", 1)[0]
    keys = []
    for line in table.splitlines():
        cells = line.split("|")
        if len(cells) > 2 and not set(cells[1].strip()) <= set("- "):
            keys += re.findall(r"`([a-z_]+)`", cells[1])
    return keys


def test_json_keys_are_documented(tmp_path):
    text = (ROOT / "docs/verify-json.md").read_text(encoding="utf-8")
    keys = documented_spatial_keys(text)
    assert len(keys) == len(set(keys))
    assert set(keys) == set(SPATIAL_KEYS) | set(SPATIAL_REFIT_KEYS)
    code, report, _ = verify_json(ROOT / "docs/spatial/rcc.mechanism.yaml")
    assert code == 0 and tuple(report) == SPATIAL_KEYS
    assert all(tuple(e) == SPATIAL_ELEMENT_KEYS for e in report["elements"])
    element_row = next(line for line in text.split("## Spatial files", 1)[1].splitlines()
                       if line.startswith("| `elements`"))
    assert all(f"`{k}`" in element_row for k in SPATIAL_ELEMENT_KEYS)


def test_schema_accepts_the_written_files():
    jsonschema = pytest.importorskip("jsonschema")
    schema = json.loads((ROOT / "schemas/spatial_mechanism.schema.json").read_text())
    jsonschema.validate(yaml.safe_load((ROOT / "docs/spatial/rcc.mechanism.yaml").read_text()), schema)
    rng = np.random.default_rng(11)
    for serial in (False, True):
        jsonschema.validate(screw_file(rng, serial), schema)


def test_too_few_screw_elements_are_refused():
    K = np.array(yaml.safe_load((ROOT / "docs/spatial/wrist.yaml").read_text())["stiffness"], float)
    t = target6(K, "stiffness")
    with pytest.raises(SpecError, match="j\\* = 2"):
        screw_elements(t, "parallel", 1)
    assert sum(e.kind == "screw" for e in screw_elements(t, "parallel", 3)) == 3


def test_an_element_1e300_away_is_not_realized_and_its_epsilon_is_null(tmp_path):
    doc = _base()
    doc["springs"][0]["point"] = [0.0, 1e300, 0.1]
    del doc["springs"][0]["attachments"]
    code, report, res = verify_json(write(tmp_path, doc))
    assert code == 1 and report["epsilon"] is None and not report["realized"], res.output


def test_classify_writes_the_mechanism_file(tmp_path):
    out = tmp_path / "wrist.mechanism.yaml"
    res = CliRunner().invoke(app, ["classify", str(ROOT / "docs/spatial/wrist.yaml"), "--write-mechanism", str(out)])
    assert res.exit_code == 0 and "2 of them screw elements" in res.stdout, res.output
    assert out.read_bytes() == (ROOT / "docs/spatial/wrist.mechanism.yaml").read_bytes()
    res = CliRunner().invoke(app, ["classify", "--json", str(ROOT / "docs/spatial/rcc.yaml"), "--write-mechanism",
                                   str(tmp_path / "rcc.mechanism.yaml")])
    assert res.exit_code == 0 and json.loads(res.stdout)["dimension"] == 6
    assert verify_json(tmp_path / "rcc.mechanism.yaml")[0] == 0
    res = CliRunner().invoke(app, ["classify", str(ROOT / "examples/paper-serial.yaml"), "--write-mechanism",
                                   str(tmp_path / "x.yaml")])
    assert res.exit_code == 2 and len(res.stderr.splitlines()) == 1 and "6×6" in res.stderr
    spec = tmp_path / "r2.yaml"
    rows = [[1, 0, 0, 0.5, 0, 0], [0] * 6, [0] * 6, [0.5, 0, 0, 1, 0, 0], [0] * 6, [0] * 6]
    spec.write_text(dump_yaml({"stiffness": rows, "rank": 2}))
    res = CliRunner().invoke(app, ["classify", str(spec), "--write-mechanism", str(tmp_path / "r2.mechanism.yaml")])
    assert res.exit_code == 3 and len(res.stderr.splitlines()) == 1, res.output
    assert not (tmp_path / "r2.mechanism.yaml").exists()
