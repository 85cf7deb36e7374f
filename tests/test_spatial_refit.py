"""``csynth verify`` of a spatial file: the values refit for its geometry as written (non-negative
least squares in the whitened frame; docs/verify-json.md, "Spatial files") in the report and by
``--refit values``, and the reach limit judged as in the plane.

Tampered files: a changed value is undone by the refit (refit ε ≤ τ, the values of the untampered
file to 1e-9 relative, the written file verifies); a moved or turned axis or a changed pitch is not
(refit ε > τ, ``--refit values`` exit 3, nothing written)."""
from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from compliance_synth.cli.main import app
from compliance_synth.schemas.spatial_mechanism import validate_spatial_mechanism
from compliance_synth.schemas.yaml_writer import dump_yaml
from compliance_synth.service.spatial_files import spatial_document
from compliance_synth.service.verify6 import SPATIAL_KEYS, SPATIAL_REFIT_KEYS
from compliance_synth.spatial.classify import sides
from compliance_synth.spatial.lines import refit_values6, screws_of
from compliance_synth.spatial.target6 import target6
from spatial_cases import np_line, np_screw, np_unit, trace_zero_target

MEASURED = {}
ROOT_SPEC = Path(__file__).resolve().parents[1] / "docs/spatial/rcc.yaml"


def run(*args):
    res = CliRunner().invoke(app, [str(a) for a in args])
    return res.exit_code, res


def verify_json(path, *extra):
    code, res = run("verify", "--json", *extra, path)
    return code, (json.loads(res.stdout) if res.stdout.strip() else None), res


def write(tmp_path, doc, name="m.mechanism.yaml"):
    path = tmp_path / name
    path.write_text(dump_yaml(doc), encoding="utf-8")
    return path


def items_of(doc):
    return doc["joints" if doc["mechanism"] == "serial" else "springs"]


def value_key(doc):
    return "compliance" if doc["mechanism"] == "serial" else "stiffness"


def screw_file(rng, serial, count=6):
    """Six random screw springs (helical joints) and their sum as the target: realized to rounding."""
    items, M = [], np.zeros((6, 6))
    for k in range(count):
        item = {"name": f"{'J' if serial else 'S'}{k + 1}", "type": "helical" if serial else "screw",
                "point": [float(v) for v in rng.normal(size=3)],
                ("axis" if serial else "direction"): [float(v) for v in rng.normal(size=3)],
                "pitch": float(rng.normal()), ("compliance" if serial else "stiffness"): float(10 ** rng.uniform(-1, 1))}
        x = np_screw(item, serial)
        M += item["compliance" if serial else "stiffness"] * np.outer(x, x)
        items.append(item)
    form = "compliance" if serial else "stiffness"
    return {"space": "spatial", "mechanism": "serial" if serial else "parallel",
            "target": {form: [[float(v) for v in row] for row in M]}, ("joints" if serial else "springs"): items}


def realizing_files(rng, count):
    """Seeded realizing documents: the O1 construction of trace-zero targets (line and torsional
    springs, revolute and prismatic joints) and random screw springs / helical joints."""
    for case in range(count):
        if case % 3 == 2:
            yield screw_file(rng, serial=bool(case % 2))
        else:
            yield spatial_document(*trace_zero_target(rng))


def _perpendicular(axis, rng):
    a = np_unit(axis)
    v = rng.normal(size=3)
    v -= (v @ a) * a
    return np_unit(v)


def tamper(doc, how, rng):
    """A copy with one change of geometry (the first element with a point) or of values (two of them)."""
    bad = copy.deepcopy(doc)
    items = items_of(bad)
    key = "axis" if bad["mechanism"] == "serial" else "direction"
    located = [i for i in items if "point" in i]
    if how == "values":
        for k in rng.choice(len(items), size=min(2, len(items)), replace=False):
            items[int(k)][value_key(bad)] *= float(rng.choice([0.9, 1.3]))
        return bad
    if not located:
        return None
    item = located[0]
    form = next(iter(bad["target"]))
    scale = target6(np.array(bad["target"][form], float), form).ell
    if how == "axis moved":
        item["point"] = [float(p + 1e-3 * scale * d) for p, d in zip(item["point"], _perpendicular(item[key], rng))]
    elif how == "direction rotated":
        a, b = np_unit(item[key]), _perpendicular(item[key], rng)
        item[key] = [float(v) for v in np.cos(1e-3) * a + np.sin(1e-3) * b]
    elif how == "pitch":
        if "pitch" in item:
            item["pitch"] += 1e-3 * (1 + abs(item["pitch"]))
        else:
            item["type"] = "helical" if bad["mechanism"] == "serial" else "screw"
            item["pitch"] = 1e-3 * scale
    item.pop("attachments", None)
    return bad


# --- a changed value is undone ------------------------------------------------------------------------

def test_refit_recovers_changed_values(tmp_path):
    rng = np.random.default_rng(3201)
    worst_rel, worst_ratio, checked = 0.0, 0.0, 0
    for case, doc in enumerate(realizing_files(rng, 24)):
        original = [i[value_key(doc)] for i in items_of(doc)]
        bad = tamper(doc, "values", rng)
        path = write(tmp_path, bad, f"c{case}.mechanism.yaml")
        code, report, res = verify_json(path)
        assert code == 1 and report["epsilon"] > report["tolerance"], (case, res.output)
        assert tuple(report) == SPATIAL_KEYS
        assert report["refit_epsilon"] <= report["tolerance"], (case, report["refit_epsilon"])
        refit = [e["refit_value"] for e in report["elements"]]
        rel = max(abs(r - v) / abs(v) for r, v in zip(refit, original))
        assert rel <= 1e-9, (case, refit, original)
        out = tmp_path / f"c{case}.out.yaml"
        code, res = run("verify", path, "--refit", "values", "-o", out)
        assert code == 0 and "refit (values refit): realized" in res.stdout, (case, res.output)
        code, again, res = verify_json(out)
        assert code == 0 and again["realized"], (case, res.output)
        assert again["epsilon"] == report["refit_epsilon"]  # the geometry's bits as read, the values as refit
        written = yaml.safe_load(out.read_text())
        assert [i[value_key(doc)] for i in items_of(written)] == refit
        as_read = yaml.safe_load(dump_yaml(bad))
        for w, b in zip(items_of(written), items_of(as_read)):  # everything but the values as written
            w.pop(value_key(doc)), b.pop(value_key(doc))
            assert w == b, case
        assert written["target"] == as_read["target"]
        worst_rel = max(worst_rel, rel)
        worst_ratio = max(worst_ratio, report["refit_epsilon"] / report["tolerance"])
        checked += 1
    MEASURED["values"] = (worst_rel, worst_ratio)
    print(f"\n{checked} files with two values changed: refit values within {worst_rel:.2e} relative of the "
          f"originals, worst refit ε/τ {worst_ratio:.2e}")
    assert checked == 24


def test_refit_keeps_fixed_marks_units_and_a_declared_rank(tmp_path):
    K = np.zeros((6, 6))
    for n, r, k in (([1, 0, 0], [0, 1, 0], 2.0), ([0, 1, 0], [0, 0, 1], 3.0), ([0, 0, 1], [1, 0, 0], 5.0)):
        w = np_line(np.array(n, float), np.array(r, float))
        K += k * np.outer(w, w)
    doc = spatial_document(K, "stiffness", "parallel", {"length": "mm", "force": "N"}, rank=3)
    doc["springs"][1]["fixed"] = True
    original = doc["springs"][0]["stiffness"]
    doc["springs"][0]["stiffness"] = 1.5 * original
    path = write(tmp_path, doc)
    code, report, res = verify_json(path)
    assert code == 1 and report["refit_epsilon"] <= report["tolerance"], res.output
    code, res = run("verify", path, "--refit", "values")
    assert code == 0, res.output
    written = yaml.safe_load((tmp_path / "m.refit.mechanism.yaml").read_text())
    assert written["target"]["rank"] == 3 and written["units"] == {"length": "mm", "force": "N"}
    assert written["springs"][1]["fixed"] is True and "fixed" not in written["springs"][0]
    assert written["springs"][0]["stiffness"] == pytest.approx(original, rel=1e-12)


# --- a changed geometry is not ----------------------------------------------------------------------------

@pytest.mark.parametrize("how", ["axis moved", "direction rotated", "pitch"])
def test_a_changed_geometry_is_not_refit(tmp_path, how):
    rng = np.random.default_rng(abs(hash(how)) % 1000)
    checked, smallest = 0, np.inf
    for case, doc in enumerate(realizing_files(rng, 24)):
        bad = tamper(doc, how, rng)
        if bad is None:
            continue
        path = write(tmp_path, bad, f"c{case}.mechanism.yaml")
        code, report, res = verify_json(path)
        assert code == 1 and report["epsilon"] > report["tolerance"], (how, case, res.output)
        assert report["refit_epsilon"] > report["tolerance"], (how, case, report["refit_epsilon"])
        assert report["refit_epsilon"] <= report["epsilon"] * (1 + 1e-9) * 6 ** 0.5  # NNLS: Frobenius-optimal
        smallest = min(smallest, report["refit_epsilon"] / report["tolerance"])
        code, res = run("verify", path, "--refit", "values")
        lines = res.stderr.splitlines()
        assert code == 3 and len(lines) == 1 and "no admissible refit" in lines[0], (how, case, res.output)
        assert lines[0].startswith(f"{path}: ") and lines[0].endswith("nothing written")
        assert "Traceback" not in res.output
        assert not (tmp_path / f"c{case}.refit.mechanism.yaml").exists()
        code, report, res = verify_json(path, "--refit", "values")
        assert code == 3 and report["refit"]["written"] is None and "ε" in report["refit"]["error"], res.output
        assert tuple(report) == SPATIAL_KEYS + SPATIAL_REFIT_KEYS
        checked += 1
    MEASURED[how] = smallest
    print(f"\n{how}: {checked} files, smallest refit ε/τ {smallest:.3g}")
    assert checked >= 12


# --- the NNLS --------------------------------------------------------------------------------------------

def test_refit_values_agree_with_scipy_nnls():
    """An independent NNLS (scipy, LAPACK) on the whitened problem in numpy gives the same values
    (to 1e-9 of the largest) on perturbed geometries where the optimum has zeros or not."""
    nnls = pytest.importorskip("scipy.optimize").nnls
    rng = np.random.default_rng(77)
    iu = np.triu_indices(6)
    weight = np.where(iu[0] == iu[1], 1.0, np.sqrt(2.0))
    zeros, worst = 0, 0.0
    docs = list(realizing_files(rng, 30))
    for k in range(10):  # eight screw springs or helical joints against another geometry's target: values at 0
        doc, other = screw_file(rng, k % 2 == 1, 8), screw_file(rng, k % 2 == 1, 6)
        doc["target"] = other["target"]
        docs.append(doc)
    for case, doc in enumerate(docs):
        if case < 30:
            doc = tamper(doc, ("axis moved", "direction rotated", "values")[case % 3], rng) or doc
        mech = validate_spatial_mechanism(yaml.safe_load(dump_yaml(doc)), "doc")
        side_pinv = sides(mech.target)[mech.mechanism].factor_pinv
        X = screws_of(mech.elements)
        Y = (side_pinv @ X.T).T
        col = np.sum(Y * Y, axis=1)
        A = np.stack([(np.outer(y, y)[iu] * weight) / c for y, c in zip(Y, col)], axis=1)
        b = np.eye(6)[iu] * weight
        expected = nnls(A, b)[0] / col
        got = refit_values6(mech.target, mech.elements, mech.mechanism)
        assert np.all(got >= 0)
        worst = max(worst, float(np.max(np.abs(got - expected)) / np.max(expected)))
        zeros += int(np.sum(got == 0))
    print(f"\nNNLS vs scipy: worst difference {worst:.2e} of the largest value; {zeros} values at 0")
    assert worst <= 1e-9 and zeros > 0


# --- the CLI ---------------------------------------------------------------------------------------------

def _tampered_rcc(tmp_path):
    doc = spatial_document(*trace_zero_target(np.random.default_rng(12)))
    items_of(doc)[0][value_key(doc)] *= 1.1
    return write(tmp_path, doc), doc


def test_human_report_prints_the_refit_values_when_not_realized(tmp_path):
    path, doc = _tampered_rcc(tmp_path)
    code, res = run("verify", path)
    assert code == 1, res.output
    line = next(ln for ln in res.stdout.splitlines() if "refit values" in ln)
    assert "ε = " in line and "≤ τ" in line and items_of(doc)[0]["name"] in line
    code, res = run("verify", path, "--refit", "values", "-o", tmp_path / "ok.yaml")
    code, res = run("verify", tmp_path / "ok.yaml")
    assert code == 0 and "refit values" not in res.stdout, res.output


def test_refit_to_stdout_and_json(tmp_path):
    path, doc = _tampered_rcc(tmp_path)
    code, res = run("verify", path, "--refit", "values", "-o", "-")
    assert code == 0, res.output
    written = yaml.safe_load(res.stdout)
    assert written["space"] == "spatial" and "NOT REALIZED" in res.stderr and "wrote stdout" in res.stderr
    assert not (tmp_path / "m.refit.mechanism.yaml").exists()
    code, report, res = verify_json(path, "--refit", "values", "-o", tmp_path / "r.yaml")
    assert code == 0 and tuple(report) == SPATIAL_KEYS + SPATIAL_REFIT_KEYS, res.output
    block = report["refit"]
    assert tuple(block) == ("which", "written", "moved", "epsilon", "tolerance", "values")
    assert block["which"] == "values" and block["written"] == str(tmp_path / "r.yaml") and block["moved"] is None
    assert block["epsilon"] <= block["tolerance"]
    assert block["values"] == [e["refit_value"] for e in report["elements"]]
    code, res = run("verify", "--json", path, "--refit", "values", "-o", "-")
    assert code == 2 and len(res.stderr.splitlines()) == 1, res.output


def test_refit_bad_inputs_exit_2_in_one_line(tmp_path):
    path, doc = _tampered_rcc(tmp_path)
    for which in ("S1", "J1", "nothing"):
        code, res = run("verify", path, "--refit", which)
        lines = res.stderr.splitlines()
        assert code == 2 and len(lines) == 1 and "--refit values" in lines[0], res.output
        assert "Traceback" not in res.output
    code, report, res = verify_json(path, "--refit", items_of(doc)[0]["name"])
    assert code == 2 and report["refit"]["written"] is None and "--refit values" in report["refit"]["error"]
    code, res = run("verify", path, "--refit", "values", "-o", tmp_path / "missing" / "x.yaml")
    assert code == 2 and len(res.stderr.splitlines()) == 1 and "Traceback" not in res.output, res.output
    bad = tmp_path / "bad.mechanism.yaml"
    bad.write_text("space: spatial\nmechanism: parallel\n", encoding="utf-8")
    code, res = run("verify", bad, "--refit", "values")
    assert code == 2 and len(res.stderr.splitlines()) == 1 and "Traceback" not in res.output, res.output


def test_refit_is_the_same_bits_every_run(tmp_path):
    path, _ = _tampered_rcc(tmp_path)
    texts = []
    for k in range(2):
        out = tmp_path / f"r{k}.yaml"
        assert run("verify", path, "--refit", "values", "-o", out)[0] == 0
        texts.append(out.read_bytes())
    assert texts[0] == texts[1]


# --- the reach limit, as in the plane -------------------------------------------------------------------

def _far(tmp_path, reach):
    """rcc's construction with its first line spring moved out to ``reach`` ℓ₆ from the centre along a
    perpendicular of its axis, the value kept: judged with a --tol that its ε passes."""
    spec = yaml.safe_load(ROOT_SPEC.read_text(encoding="utf-8"))
    doc = spatial_document(spec["stiffness"], "stiffness", "parallel", spec["units"])
    t = target6(np.array(spec["stiffness"], float), "stiffness")
    item = doc["springs"][0]
    perp = _perpendicular(item["direction"], np.random.default_rng(0))
    item["point"] = [float(c + reach * t.ell * d) for c, d in zip(t.centre, perp)]
    item.pop("attachments")
    return write(tmp_path, doc, f"far{reach:g}.mechanism.yaml")


def test_an_element_beyond_the_reach_limit_is_not_realized(tmp_path):
    code, report, res = verify_json(_far(tmp_path, 2e4), "--tol", "1e30")
    assert code == 1 and not report["realized"] and report["epsilon"] <= 1e30, res.output
    assert report["elements"][0]["reach"] == pytest.approx(2e4, rel=1e-9)
    assert report["reasons"] == [next(r for r in report["reasons"] if "reach limit" in r)]
    assert "S1 2e+04 ℓ₆" in report["reasons"][0]
    code, res = run("verify", "--tol", "1e30", _far(tmp_path, 2e4))
    assert code == 1 and any("beyond the reach limit" in ln for ln in res.stdout.splitlines()), res.output
    code, report, res = verify_json(_far(tmp_path, 5e3), "--tol", "1e30")  # within Λ: only ε is judged
    assert code == 0 and report["realized"], res.output
