"""Targets of rank 1 and 2 through the command line: spec → mechanism file → ``csynth verify``, for
each family (serial force line, XY stage, rank 1 of each type; parallel pivot, guide, one line,
pure torsion).  ε is recomputed here from the numbers written (independently of the verifier: the
elements from the file's rows, ``Σ v e eᵀ`` and the congruence by F⁺); a tampered file (a joint
moved off the force line, a spring moved off the pivot, a value changed) is not realized; a
malformed rank is exit 2 naming the field."""
from __future__ import annotations

import json

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from compliance_synth.behaviour.rank import out_of_range, range_error, ranked_target
from compliance_synth.cli.main import app
from compliance_synth.tolerances import INCIDENCE_TOL


def _sum(values, elements):
    return sum(v * np.outer(e, e) for v, e in zip(values, elements))


def _line(p, n):
    return [n[0], n[1], p[0] * n[1] - p[1] * n[0]]


_S = 1 / np.sqrt(2.0)
# name: (mechanism, matrix, rank, types or None, components, the direction's words)
FAMILIES = {
    "serial-line": ("serial", _sum([1.0, 2.0, 0.5], [[1, 0, 1], [1, -2, 1], [1, 1, 1]]), 2, None, 3,
                    "rigid along the force line through (0, 1) along (1, 0)"),
    "serial-xy": ("serial", np.diag([0.01, 0.005, 0.0]), 2, ["P", "P", "P"], 3, "rigid in rotation"),
    "serial-point": ("serial", _sum([0.5], [[1, -2, 1]]), 1, ["R"], 1, "compliant only in rotation about (2, 1)"),
    "serial-slide": ("serial", _sum([0.02], [[0.6, 0.8, 0]]), 1, ["P"], 1,
                     "compliant only in translation along (0.6, 0.8)"),
    "parallel-pivot": ("parallel", _sum([1.0, 2.0, 1.0], [_line((1, 3), n) for n in [(1, 0), (0, 1), (0.6, 0.8)]]),
                       2, None, 3, "free to rotate about (1, 3)"),
    "parallel-guide": ("parallel", _sum([1.0, 2.0, 1.0], [[0, 1, m] for m in (0.0, 1.0, 3.0)]), 2, None, 3,
                       "free to translate along (1, 0)"),
    "parallel-line": ("parallel", _sum([2.0], [_line((0, 2), (_S, _S))]), 1, ["L"], 1,
                      "stiff only along the line through"),
    "parallel-torsion": ("parallel", _sum([3.0], [[0, 0, 1]]), 1, ["T"], 1, "stiff only in rotation"),
}


def _spec(mechanism, M, rank, types, components):
    form = "compliance" if mechanism == "serial" else "stiffness"
    spec = {"mechanism": mechanism, form: [[float(x) for x in row] for row in M], "rank": rank,
            "components": components, "units": {"length": "mm", "force": "N"}}
    if types is not None:
        spec["types"] = types
    return spec


def _write(tmp_path, name, data):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def _verify(path):
    res = CliRunner().invoke(app, ["verify", str(path), "--json"])
    return res.exit_code, (json.loads(res.stdout) if res.stdout.strip().startswith("{") else None), res


def _elements(doc):
    """The elements of a file's components, from its rows as written (Eqs. 1, 4)."""
    out = []
    for c in doc.get("joints") or doc.get("springs"):
        if c.get("type") == "prismatic":
            d = np.array(c["direction"], float)
            out.append([*(d / np.sqrt(d @ d)), 0.0])
        elif c.get("type") == "torsional":
            out.append([0.0, 0.0, 1.0])
        elif "joints" in doc:
            x, y = c["position"]
            out.append([y, -x, 1.0])
        else:
            d = np.array(c["direction"], float)
            out.append(_line(c["point"], d / np.sqrt(d @ d)))
    return np.array(out)


def _values(doc):
    return np.array([c.get("compliance", c.get("stiffness")) for c in doc.get("joints") or doc.get("springs")])


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """Every family's spec synthesized to its file (exit 0), read back as YAML."""
    out = {}
    tmp = tmp_path_factory.mktemp("rank-files")
    for name, (mechanism, M, rank, types, n, _) in FAMILIES.items():
        spec = _write(tmp, f"{name}.yaml", _spec(mechanism, M, rank, types, n))
        mech = tmp / f"{name}.mechanism.yaml"
        res = CliRunner().invoke(app, [mechanism, str(spec), "-o", str(mech), "--svg-view", "both"])
        assert res.exit_code == 0, (name, res.output)
        out[name] = (mech, yaml.safe_load(mech.read_text(encoding="utf-8")))
    return out


@pytest.mark.parametrize("name", list(FAMILIES))
def test_each_family_is_written_and_verified(written, name):
    mechanism, M, rank, types, n, words = FAMILIES[name]
    path, doc = written[name]
    assert doc["format"] == 2 and doc["target"]["rank"] == rank
    assert doc["target"]["direction"].startswith(words)
    assert not {"centre", "characteristic_length", "kappa"} & set(doc["target"])
    assert "construction" not in doc and "quality" not in doc
    assert list(path.parent.glob(f"{name}*.svg"))  # both views drawn
    code, report, res = _verify(path)
    assert code == 0 and report["realized"], res.output
    assert report["rank"] == rank and report["kernel"]["text"] == doc["target"]["direction"]
    assert report["kernel"]["kept"] and report["centre"] is None and report["characteristic_length"] is None
    assert report["degeneracy"] >= 1e-3 and report["min_value"] > 0
    # ε recomputed here from the numbers written, against τ_r of the target written
    form = "compliance" if mechanism == "serial" else "stiffness"
    target = ranked_target(np.array(doc["target"][form], float), form, rank)
    E, v = _elements(doc), _values(doc)
    eps = range_error(target, _sum(v, E))
    assert eps <= target.tau and abs(eps - report["epsilon"]) <= target.tau
    assert np.max(out_of_range(target, E)) <= INCIDENCE_TOL
    assert report["tolerance"] == target.tau


def test_the_human_report_names_the_direction(written):
    path, doc = written["serial-line"]
    res = CliRunner().invoke(app, ["verify", str(path)])
    assert res.exit_code == 0
    assert "rank 2: rigid along the force line through (0, 1) along (1, 0); kernel kept" in res.output
    assert "n/a" in res.output


def _tampered(tmp_path, written, name, change):
    path, doc = written[name]
    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    change(data)
    return _verify(_write(tmp_path, f"{name}.tampered.yaml", data))


def test_a_joint_off_the_force_line_is_not_realized(tmp_path, written):
    def move(d):
        d["joints"][1]["position"][1] += 1e-3  # off y = 1

    code, report, res = _tampered(tmp_path, written, "serial-line", move)
    assert code == 1 and not report["realized"] and not report["kernel"]["kept"], res.output
    assert report["kernel"]["out_of_range"]["J2"] > INCIDENCE_TOL
    assert any("kernel is not kept" in line and "J2" in line for line in report["diagnosis"])


def test_a_spring_off_the_pivot_is_not_realized(tmp_path, written):
    def move(d):
        s = d["springs"][0]
        nx, ny = s["direction"]
        s["point"] = [s["point"][0] - 1e-3 * ny, s["point"][1] + 1e-3 * nx]  # shifted across its axis
        s["attachments"] = [[a[0] - 1e-3 * ny, a[1] + 1e-3 * nx] for a in s["attachments"]]

    code, report, res = _tampered(tmp_path, written, "parallel-pivot", move)
    assert code == 1 and not report["realized"] and not report["kernel"]["kept"], res.output
    assert report["kernel"]["out_of_range"]["S1"] > INCIDENCE_TOL


@pytest.mark.parametrize("name", ["serial-xy", "parallel-guide", "serial-point", "parallel-torsion"])
def test_a_changed_value_is_not_realized(tmp_path, written, name):
    def change(d):
        c = (d.get("joints") or d.get("springs"))[0]
        key = "compliance" if "joints" in d else "stiffness"
        c[key] *= 1.001

    code, report, res = _tampered(tmp_path, written, name, change)
    assert code == 1 and not report["realized"] and report["kernel"]["kept"], res.output
    assert report["epsilon"] > report["tolerance"]
    assert any("ε =" in line for line in report["diagnosis"])


@pytest.mark.parametrize("value, words", [("0", "target.rank"), ("'2'", "target.rank"), ("2.0", "target.rank"),
                                          ("4", "target.rank")])
def test_a_malformed_rank_is_exit_2_naming_it(tmp_path, written, value, words):
    path, _ = written["serial-xy"]
    text = path.read_text(encoding="utf-8").replace("  rank: 2", f"  rank: {value}")
    bad = tmp_path / "bad.yaml"
    bad.write_text(text, encoding="utf-8")
    res = CliRunner().invoke(app, ["verify", str(bad)])
    assert res.exit_code == 2 and words in res.output, res.output


def test_a_rank_the_matrix_does_not_have_is_exit_2(tmp_path, written):
    path, doc = written["serial-line"]
    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    data["target"]["rank"] = 1
    res = CliRunner().invoke(app, ["verify", str(_write(tmp_path, "r1.yaml", data))])
    assert res.exit_code == 2 and "target.rank" in res.output and "declared rank 1" in res.output, res.output
    data["target"]["rank"] = 2
    data["target"]["centre"] = [0.0, 0.0]
    res = CliRunner().invoke(app, ["verify", str(_write(tmp_path, "c.yaml", data))])
    assert res.exit_code == 2 and "has no centre" in res.output, res.output
    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    del data["target"]["rank"]  # then a singular compliance of rank 3: refused as ever
    res = CliRunner().invoke(app, ["verify", str(_write(tmp_path, "r3.yaml", data))])
    assert res.exit_code == 2, res.output


def test_within_and_refit_are_refused_below_rank_3(tmp_path, written):
    path, _ = written["parallel-pivot"]
    res = CliRunner().invoke(app, ["verify", str(path), "--within", "1"])
    assert res.exit_code == 2 and "rank 2" in res.output, res.output
    res = CliRunner().invoke(app, ["verify", str(path), "--refit", "values", "-o", str(tmp_path / "r.yaml")])
    assert res.exit_code == 2 and "rank 2" in res.output and "internal error" not in res.output, res.output


def test_draw_a_ranked_file(tmp_path, written):
    path, _ = written["parallel-guide"]
    for view in ("build", "construction"):
        out = tmp_path / f"guide-{view}.svg"
        res = CliRunner().invoke(app, ["draw", str(path), "-o", str(out), "--view", view])
        assert res.exit_code == 0 and out.read_text(encoding="utf-8").startswith("<?xml"), res.output
