"""Rounding as a design step: ``--round positions=D,values=N`` writes the rounded design
with its deviation block; ``--within`` bounds it; ``verify --within`` judges a file the same way.

The acceptance test re-reads each written file and recomputes, independently of csynth (numpy's
own algebra on the numbers as written), the achieved matrix, ε and the whole deviation block.
Typed designs (prismatic joints, torsional springs) round too: a prismatic joint's direction to an
angle that is a multiple of ``directions=A`` degrees, the drawing positions to the grid.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import jsonschema
import numpy as np
import pytest

from compliance_synth.cli.pipeline import synthesize_spec
from compliance_synth.behaviour.deviation import atan2_degrees, deviation
from compliance_synth.behaviour.principal import matrix_from_principal
from compliance_synth.design.rounding import round_mechanism
from compliance_synth.service.verify import verify_mechanism
from compliance_synth.schemas.yaml_loader import load_yaml_file
from compliance_synth.behaviour.target import target_of
from shipped import PLANAR_EXAMPLES

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = PLANAR_EXAMPLES  # the spatial ones: tests/test_spatial_examples.py


def _step_for(ell):
    """A decimal grid step between ℓ/1000 and ℓ/100."""
    return f"1e{math.floor(math.log10(ell)) - 2}"


def _independent(doc):
    """(ε, deviation) recomputed from a mechanism file's numbers with numpy, in compliance terms."""
    target = doc["target"]
    form = "compliance" if "compliance" in target else "stiffness"
    M = np.array(target[form], float)
    if doc["mechanism"] == "serial":  # Eq. 1: [y, −x, 1], or [n̂; 0] for a prismatic joint
        E = np.array([[*(np.array(j["direction"]) / np.hypot(*j["direction"])), 0.0] if j.get("type") == "prismatic"
                      else [j["position"][1], -j["position"][0], 1.0] for j in doc["joints"]])
        v = np.array([j["compliance"] for j in doc["joints"]])
        own = "compliance"
    else:
        rows = []
        for s in doc["springs"]:
            if s.get("type") == "torsional":  # Eq. 4: the couple [0, 0, 1]
                rows.append([0.0, 0.0, 1.0])
                continue
            (px, py), d = s["point"], np.array(s["direction"], float) / np.hypot(*s["direction"])
            rows.append([d[0], d[1], px * d[1] - py * d[0]])
        E, v, own = np.array(rows), np.array([s["stiffness"] for s in doc["springs"]]), "stiffness"
    achieved = np.einsum("k,ki,kj->ij", v, E, E)
    A = achieved if own == form else np.linalg.inv(achieved)
    L = np.linalg.cholesky(M)
    Li = np.linalg.inv(L)
    eps = float(np.max(np.abs(np.linalg.eigvalsh(Li @ (A - M) @ Li.T))))
    C_t = M if form == "compliance" else np.linalg.inv(M)
    C_a = achieved if own == "compliance" else np.linalg.inv(achieved)

    def principal(C):
        b, c = C[:2, 2], C[2, 2]
        D = C[:2, :2] - np.outer(b, b) / c
        w, V = np.linalg.eigh(D)
        major = V[:, 1] * (1 if V[0, 1] > 0 else -1)
        return np.array([-b[1], b[0]]) / c, w[::-1], c, major, math.degrees(math.atan2(2 * D[0, 1], D[0, 0] - D[1, 1])) / 2

    rt, lt, ct, ut, at = principal(C_t)
    ra, la, ca, ua, aa = principal(C_a)
    ell = math.sqrt(lt.sum() / ct)
    rotation = (aa - at + 90.0) % 180.0 - 90.0
    return eps, {"shift": ra - rt, "distance_ell": float(np.hypot(*(ra - rt)) / ell),
                 "translational": (la - lt) / lt, "rotational": (ca - ct) / ct, "rotation": rotation,
                 "directions": (ut, ua), "ell": ell}


def _check_file(path, percent=1.0, angle=None):
    """The file's ε and deviation block against the independent recomputation, and verify --within
    against the file."""
    doc = load_yaml_file(path)
    jsonschema.validate(doc, json.loads((ROOT / "schemas" / "mechanism.schema.json").read_text()))
    eps, ind = _independent(doc)
    block = doc["deviation"]
    assert doc["achieved"]["error"] == pytest.approx(eps, rel=1e-6, abs=1e-13)
    ell = ind["ell"]
    assert np.allclose(block["centre"]["shift"], ind["shift"], rtol=0, atol=1e-9 * ell)
    assert block["centre"]["distance_ell"] == pytest.approx(ind["distance_ell"], abs=1e-9)
    assert np.allclose(block["translational"]["relative_error"], ind["translational"], rtol=0, atol=1e-8)
    assert block["rotational"]["relative_error"] == pytest.approx(ind["rotational"], abs=1e-8)
    if block["direction"] is None:
        assert "isotropic" in block["note"]
    else:
        assert block["direction"]["rotation"] == pytest.approx(ind["rotation"], abs=1e-5)
        assert np.allclose(block["direction"]["target"], ind["directions"][0], atol=1e-6)
        assert np.allclose(block["direction"]["achieved"], ind["directions"][1], atol=1e-6)
    report = verify_mechanism(path, within=(percent, angle))
    file_block = {k: v for k, v in block.items() if k not in ("rounding", "within")}
    assert report["deviation"] == file_block  # the same computation: the same bits
    assert report["within"] == block["within"]
    return doc, report


def test_examples_rounded_files_agree_with_an_independent_recomputation(tmp_path):
    written = 0
    for spec in EXAMPLES:
        doc = load_yaml_file(spec)
        form = "compliance" if "compliance" in doc else "stiffness"
        if doc.get("rank") in (1, 2):  # no ℓ or centre to measure a deviation by: exit 2, one line
            outcome = synthesize_spec(spec, None, svg=False, rounding={"positions": 0.1, "values": 3})
            assert outcome.exit_code == 2 and "--round is not supported for a target of rank" in outcome.message
            assert outcome.message.count("\n") == 0
            continue
        given = doc[form] if not isinstance(doc[form], dict) else matrix_from_principal(form, **doc[form])
        step = _step_for(float(target_of(given, form).ell))
        typed = {"directions": "0.5"} if any(t in ("P", "T") for t in doc.get("types") or []) else {}
        rounding = {"positions": step, "values": 3, "percent": 1.0, "angle": None, **typed}
        outcome = synthesize_spec(spec, None, svg=False, rounding=rounding)
        if outcome.exit_code:  # not within 1 %: exit 3 with the worst quantity and what finer rounding meets it
            assert outcome.exit_code == 3 and "worst:" in outcome.message, outcome.message
            continue
        path = tmp_path / f"{spec.stem}.mechanism.yaml"
        path.write_text(outcome.mechanism_text, encoding="utf-8")
        file_doc, report = _check_file(path)
        assert report["within"]["holds"] and outcome.within["holds"]
        assert file_doc["deviation"]["rounding"] == {"positions": float(step), "values": 3,
                                                     **{k: float(v) for k, v in typed.items()}}
        written += 1
    assert written >= 13


def _on_grid(x, step):
    k = x / float(step)
    return abs(k - round(k)) <= 1e-9 * max(1.0, abs(k))


@pytest.mark.parametrize("kind", ["serial", "parallel"])
def test_seeded_population(tmp_path, kind):
    """Random targets (κ up to 1e3, centre up to 2 ℓ from the origin, any units) with a fixed
    component off the grid: the written file agrees with the independent recomputation, fixed
    components keep their numbers, the others lie on the grid and every value has N digits."""
    from compliance_synth import synthesize_parallel, synthesize_serial
    from compliance_synth.design.mechanism import from_synthesis
    from compliance_synth.service.documents import mechanism_texts
    from population import compliance_with

    rng = np.random.default_rng(20)
    for case in range(3):
        C, centre, ell = compliance_with(rng, 10 ** rng.uniform(0, 3), rng.uniform(0, 2), 10 ** rng.uniform(-2, 2),
                                         10 ** rng.uniform(-2, 2))
        at = [float(centre[0] + 0.3137 * ell), float(centre[1] - 0.2719 * ell)]
        if kind == "serial":
            result = synthesize_serial(C, fixed={"J1": at}, seed=case)
        else:
            result = synthesize_parallel(np.linalg.inv(C), fixed={"S1": {"point": at, "direction": [1.0, 0.3]}},
                                         seed=case)
        mech = from_synthesis(result)  # its options (seed = case) as settings
        step = _step_for(float(mech.ell))
        rounded = round_mechanism(mech, step, 3, percent=5.0)
        rounding = {"positions": step, "values": 3, "percent": 5.0, "angle": 10.0}
        text, _, report = mechanism_texts(rounded.mechanism, svg=False, rounding=rounding)
        path = tmp_path / f"{kind}-{case}.mechanism.yaml"
        path.write_text(text, encoding="utf-8")
        doc, _ = _check_file(path, 5.0, 10.0)
        # the engine's own deviation (before writing) is the file's: one computation
        assert {k: v for k, v in doc["deviation"].items() if k not in ("rounding", "within")} == rounded.deviation
        items = doc["joints"] if kind == "serial" else doc["springs"]
        assert items[0]["fixed"] and (items[0]["position"] if kind == "serial" else items[0]["point"]) == \
            [float(x) for x in mech.geometry[0, :2]]
        for item in items[1:]:
            points = [item["position"]] if kind == "serial" else item["attachments"]
            assert all(_on_grid(x, step) for p in points for x in p), (item, step)
        values = [item["compliance" if kind == "serial" else "stiffness"] for item in items]
        assert all(float(f"{v:.2e}") == v for v in values)


def test_fixed_components_are_not_rounded_and_points_round_inward():
    from compliance_synth import synthesize_serial
    from compliance_synth.design.mechanism import from_synthesis
    from compliance_synth.geometry.workspace import box

    C = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
    mech = from_synthesis(synthesize_serial(C, fixed={"J1": (-2.0123, -1.98765)}, seed=3))
    x = mech.geometry[:, 0]
    j = int(np.argmax(np.where(np.array(mech.fixed), -np.inf, x)))
    # a box whose right edge passes through J_j, with a grid whose nearest point is beyond it
    step = next(s for s in ("0.1", "0.05", "0.02", "0.01", "0.2", "0.04") if (x[j] / float(s)) % 1.0 > 0.5)
    ws = box((-10.0, -10.0), (float(x[j]), 10.0))
    rounded = round_mechanism(mech, step, None, ws, percent=50.0)
    G = rounded.mechanism.geometry
    assert G[0].tolist() == mech.geometry[0].tolist()  # fixed: as given
    assert bool(np.all(ws.contains(G, exact=True)))
    assert mech.names[j] in rounded.inward
    assert any("rounded inward" in w for w in rounded.mechanism.warnings)
    assert G[j, 0] < x[j] and _on_grid(G[j, 0], step)


def test_isotropic_target_states_no_direction():
    target = target_of(np.diag([1.0, 1.0, 2.0]), "compliance")
    block = deviation(target, np.diag([1.01, 0.99, 2.0]), "compliance")
    assert block["direction"] is None and "isotropic" in block["note"]
    assert block["translational"]["relative_error"] == pytest.approx([0.01, -0.01])


def test_portable_arctangent_agrees_with_libm():
    rng = np.random.default_rng(1)
    y, x = rng.normal(size=2000) * 10 ** rng.uniform(-5, 5, 2000), rng.normal(size=2000)
    ours = atan2_degrees(y, x)
    ref = np.array([math.degrees(math.atan2(a, b)) for a, b in zip(y, x)])
    assert np.max(np.abs(ours - ref)) <= 1e-12
    assert atan2_degrees(0.0, 0.0) == 0.0 and atan2_degrees(0.0, -1.0) == 180.0


def test_command_line(tmp_path, monkeypatch):
    """Exit 0 and the file within; exit 3 with the worst quantity and a finer rounding, nothing
    written; exit 2 for a bad --round, one line; verify --within 0 / 1 naming the worst."""
    from typer.testing import CliRunner

    from compliance_synth.cli.main import app

    monkeypatch.chdir(tmp_path)
    spec = str(ROOT / "examples" / "rcc-peg-in-hole.yaml")
    run = CliRunner().invoke
    res = run(app, ["serial", spec, "-o", "r.yaml", "--no-svg", "--round", "positions=0.001,values=3"])
    assert res.exit_code == 0, res.output
    assert "within 1 %" in res.output and "worst:" in res.output
    res = run(app, ["serial", spec, "-o", "coarse.yaml", "--no-svg", "--round", "positions=0.01,values=2"])
    assert res.exit_code == 3 and "not within 1 %" in res.stderr and "finer rounding that meets it" in res.stderr
    assert res.stderr.count("\n") == 1 and not (tmp_path / "coarse.yaml").exists()
    for bad in ("positions=0,values=3", "values=18", "size=1", "positions=0.1,positions=0.2", "values=x"):
        res = run(app, ["serial", spec, "-o", "bad.yaml", "--no-svg", "--round", bad])
        assert res.exit_code == 2 and res.stderr.count("\n") == 1 and "--round" in res.stderr, (bad, res.output)
    res = run(app, ["serial", spec, "-o", "bad.yaml", "--no-svg", "--within", "2%"])
    assert res.exit_code == 2 and "--round" in res.stderr
    assert not (tmp_path / "bad.yaml").exists()
    res = run(app, ["verify", "r.yaml", "--within", "1%"])
    assert res.exit_code == 0 and "within 1 %" in res.output
    res = run(app, ["verify", "r.yaml", "--within", "0.01%"])
    assert res.exit_code == 1 and "NOT within 0.01 %" in res.output and "worst:" in res.output
    res = run(app, ["verify", "r.yaml"])
    assert res.exit_code == 1  # ε > τ: not realized, as the file says


def test_a_rounded_design_within_its_bound_is_titled_so(tmp_path):
    """Exit 0 'within 1 %': the diagram's title says rounded and within, never 'not realized'."""
    from typer.testing import CliRunner

    from compliance_synth.cli.main import app

    res = CliRunner().invoke(app, ["serial", str(ROOT / "examples" / "rcc-peg-in-hole.yaml"), "--round",
                                   "positions=0.001,values=3", "-o", str(tmp_path / "r.yaml"), "--svg",
                                   str(tmp_path / "r.svg")])
    assert res.exit_code == 0, res.stderr
    svg = (tmp_path / "r.svg").read_text()
    assert "rounded (positions=0.001,values=3): within 1 %" in svg and "not realized" not in svg


def _angle_on_grid(direction, step):
    """Whether a written direction's angle is a multiple of ``step`` degrees (to 1e-9 degrees)."""
    k = math.degrees(math.atan2(direction[1], direction[0])) / float(step)
    return abs(k - round(k)) * float(step) <= 1e-9


# Typed mixes rounded in the seeded population: serial (R/P) and parallel (L/T) letters.
TYPED_MIXES = [("serial", "RPP"), ("serial", "RRP"), ("serial", "RPRRP"), ("serial", "RRPRR"),
               ("parallel", "LTL"), ("parallel", "LLTL"), ("parallel", "LLTLL")]


@pytest.mark.parametrize("kind,letters", TYPED_MIXES)
def test_typed_seeded_population(tmp_path, kind, letters):
    """Typed designs of random targets (κ up to 1e2, centre up to 2 ℓ from the origin, any units)
    rounded with positions=ℓ/1000..ℓ/100, values=3, directions=0.5: each written file agrees with the
    independent recomputation (its achieved matrix from [n̂; 0] and [0, 0, 1] too); the revolute
    joints' positions and the line springs' attachments lie on the grid, each free prismatic
    direction's angle is a multiple of 0.5°, every drawing position of a component at infinity is
    on the grid, every value has 3 digits; ``verify --within`` of the file is the verdict the
    rounding wrote."""
    from compliance_synth import synthesize_parallel, synthesize_serial
    from compliance_synth.design.mechanism import from_synthesis
    from compliance_synth.service.documents import mechanism_texts
    from population import compliance_with

    rng = np.random.default_rng(28)
    written = 0
    for case in range(4):
        C, _, _ = compliance_with(rng, 10 ** rng.uniform(0, 2), rng.uniform(0, 2), 10 ** rng.uniform(-2, 2),
                                  10 ** rng.uniform(-2, 2))
        result = (synthesize_serial(C, types=letters, seed=case) if kind == "serial"
                  else synthesize_parallel(np.linalg.inv(C), types=letters, seed=case))
        mech = from_synthesis(result)
        step = _step_for(float(mech.ell))
        rounded = round_mechanism(mech, step, 3, percent=5.0, directions="0.5")
        rounding = {"positions": step, "values": 3, "percent": 5.0, "angle": None, "directions": "0.5"}
        text, _, _ = mechanism_texts(rounded.mechanism, svg=False, rounding=rounding)
        path = tmp_path / f"{kind}-{letters}-{case}.mechanism.yaml"
        path.write_text(text, encoding="utf-8")
        doc, report = _check_file(path, 5.0)
        assert doc["deviation"]["rounding"] == {"positions": float(step), "values": 3, "directions": 0.5}
        assert report["within"]["holds"] == rounded.within["holds"]
        written += rounded.within["holds"]
        items = doc["joints"] if kind == "serial" else doc["springs"]
        for item, before in zip(items, mech.components):
            value = item["compliance" if kind == "serial" else "stiffness"]
            assert float(f"{value:.2e}") == value and item.get("type") in (None, before.type)
            if item.get("type") == "prismatic":
                assert _angle_on_grid(item["direction"], "0.5"), item
                assert abs(math.hypot(*item["direction"]) - 1.0) <= 4e-16
            elif item.get("type") != "torsional":
                points = [item["position"]] if kind == "serial" else item["attachments"]
                assert all(_on_grid(x, step) for p in points for x in p), (item, step)
            if item.get("type") in ("prismatic", "torsional"):  # drawn on the grid
                assert all(_on_grid(x, step) for x in item["position" if kind == "serial" else "point"])
    assert written >= 3  # within 5 % for most (the others' verdict is the file's, as checked above)


def test_a_typed_design_not_within_names_the_finer_rounding_that_is(tmp_path, monkeypatch):
    """rotation-stiff-stage (R, P, P) with its sliders' directions to 10°: exit 3, nothing written,
    one line naming a finer rounding with a finer angle step; that rounding is then within (exit 0)
    and the file's directions are on its angle grid; without directions=A the directions are kept;
    a bad directions=A is exit 2, one line."""
    from typer.testing import CliRunner

    from compliance_synth.cli.main import app

    monkeypatch.chdir(tmp_path)
    spec = str(ROOT / "examples" / "rotation-stiff-stage.yaml")
    run = CliRunner().invoke
    res = run(app, ["serial", spec, "-o", "coarse.yaml", "--no-svg", "--round", "positions=0.1,values=3,directions=20"])
    assert res.exit_code == 3 and "not within 1 %" in res.stderr and res.stderr.count("\n") == 1, res.output
    assert not (tmp_path / "coarse.yaml").exists()
    hint = res.stderr.split("finer rounding that meets it: ")[1].split(", or ")[0].strip().rstrip(";").split(";")[0]
    assert "directions=" in hint, res.stderr
    res = run(app, ["serial", spec, "-o", "fine.yaml", "--no-svg", "--round", hint])
    assert res.exit_code == 0 and "within 1 %" in res.output, res.output
    doc, _ = _check_file(tmp_path / "fine.yaml")
    angle = dict(item.split("=") for item in hint.split(","))["directions"]
    assert all(_angle_on_grid(j["direction"], angle) for j in doc["joints"] if j.get("type") == "prismatic")
    res = run(app, ["serial", spec, "-o", "kept.yaml", "--no-svg", "--round", "positions=0.1,values=3"])
    plain = run(app, ["serial", spec, "-o", "plain.yaml", "--no-svg"])
    assert res.exit_code == 0 and plain.exit_code == 0
    kept, unrounded = load_yaml_file(tmp_path / "kept.yaml"), load_yaml_file(tmp_path / "plain.yaml")
    assert [j.get("direction") for j in kept["joints"]] == [j.get("direction") for j in unrounded["joints"]]
    assert "directions" not in kept["deviation"]["rounding"]
    for bad in ("directions=0", "directions=-1", "directions=x", "directions=1,directions=2"):
        res = run(app, ["serial", spec, "-o", "bad.yaml", "--no-svg", "--round", bad])
        assert res.exit_code == 2 and res.stderr.count("\n") == 1 and "--round" in res.stderr, (bad, res.output)
    assert not (tmp_path / "bad.yaml").exists()


def test_a_fixed_prismatic_joint_keeps_its_direction_and_drawing_position(tmp_path, monkeypatch):
    """types [R, P, R, R] with J2 a fixed prismatic joint: rounded with directions=0.5, J2's
    direction and drawing position are the unrounded file's, its value has 3 digits, the other
    joints lie on the grid; the file agrees with the independent recomputation."""
    from typer.testing import CliRunner

    from compliance_synth.cli.main import app

    monkeypatch.chdir(tmp_path)
    (tmp_path / "specs").mkdir()
    spec = tmp_path / "specs" / "fixed-p.yaml"
    spec.write_text("mechanism: serial\ncompliance: [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]\n"
                    "types: [R, P, R, R]\nfixed: {J2: {type: prismatic, direction: [1.0, 0.3]}}\nseed: 0\n")
    run = CliRunner().invoke
    assert run(app, ["serial", str(spec), "-o", "plain.yaml", "--no-svg"]).exit_code == 0
    res = run(app, ["serial", str(spec), "-o", "r.yaml", "--no-svg", "--within", "5%", "--round",
                    "positions=0.001,values=3,directions=0.5"])
    assert res.exit_code == 0, res.output
    doc, _ = _check_file(tmp_path / "r.yaml", 5.0)
    plain = load_yaml_file(tmp_path / "plain.yaml")
    j2, before = doc["joints"][1], plain["joints"][1]
    assert j2["fixed"] and j2["direction"] == before["direction"] and j2["position"] == before["position"]
    assert float(f"{j2['compliance']:.2e}") == j2["compliance"]
    assert all(_on_grid(x, "0.001") for j in doc["joints"] if not j["fixed"] for x in j["position"])


def test_the_engine_refuses_a_rank_deficient_target_in_words():
    """``round_mechanism`` itself (not only the command line) refuses a target of rank 2 with a
    ValueError saying why, not an AttributeError of a missing centre."""
    from compliance_synth import synthesize_serial
    from compliance_synth.design.mechanism import from_synthesis

    mech = from_synthesis(synthesize_serial([[0.01, 0.002, 0.0], [0.002, 0.005, 0.0], [0.0, 0.0, 0.0]], rank=2,
                                            types="PPP", seed=0))
    with pytest.raises(ValueError, match="rank 2 has no compliance centre or ℓ"):
        round_mechanism(mech, "0.1", 3)
