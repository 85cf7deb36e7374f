"""A choice of types (``RP``, ``LT`` slots) and the objectives with types: the chosen design is the
best of the allowed mixes by the objective, each mix recomputed on its own; ``compact`` takes the
canonical design of Sec. 2.3 (one revolute joint at the compliance centre, two prismatic joints) for
the near-translational stages; objectives rank a typed synthesis's candidates (the same candidates
as ``spread``, so each objective's pick is at least as good by its own measure); bad choices exit 2,
a choice no mix realizes exit 3 naming each mix; ``quality.value_ratio`` within one type."""
from __future__ import annotations


import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

import compliance_synth as cs
from compliance_synth.behaviour.duality import PARALLEL, SERIAL
from compliance_synth.cli.main import app
from compliance_synth.design.quality import enclosing_radius
from compliance_synth.errors import NoMechanismError, SpecError
from compliance_synth.synthesis.mix_choice import concrete_mixes, design_score
from compliance_synth.tolerances import INCIDENCE_TOL
from exact_checks import exact_epsilon

PAPER_C = np.array([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])
OBJECTIVES = ("spread", "compact", "balanced", "robust")


def _stage(c_phi):
    """The issue's XY stage: D = diag(0.01, 0.005) mm/N at (30, 20) mm, c_φ rad/(N·mm)."""
    x, y = 30.0, 20.0
    T = np.array([[1.0, 0.0, y], [0.0, 1.0, -x], [0.0, 0.0, 1.0]])
    return T @ np.diag([0.01, 0.005, c_phi]) @ T.T




def _targets(count, seed):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        A = rng.standard_normal((3, 3))
        out.append(A @ A.T + 0.3 * np.eye(3))
    return out


def _synth(kind, M, **kw):
    return cs.synthesize_serial(M, **kw) if kind is SERIAL else cs.synthesize_parallel(np.linalg.inv(M), **kw)


def test_concrete_mixes_order_and_fixed():
    assert concrete_mixes(SERIAL, ("R", "RP", "PR")) == [("R", "R", "R"), ("R", "R", "P"), ("R", "P", "P")]
    assert concrete_mixes(PARALLEL, ("LT", "L", "LT")) == [("L", "L", "L"), ("L", "L", "T"), ("T", "L", "T")]
    # a fixed entry decides its own slot: a prismatic entry P, a position R
    fixed = {"J2": {"type": "prismatic", "direction": [1, 0]}, "J1": [0.0, 0.0]}
    assert concrete_mixes(SERIAL, ("RP", "RP", "RP"), fixed) == [("R", "P", "R"), ("R", "P", "P")]


@pytest.mark.parametrize("kind, types", [(SERIAL, ["R", "RP", "RP"]), (SERIAL, ["RP"] * 4),
                                         (PARALLEL, ["L", "LT", "LT"]), (PARALLEL, ["LT"] * 5)])
@pytest.mark.parametrize("objective", OBJECTIVES)
def test_choice_is_the_best_mix(kind, types, objective):
    """On 6 targets: the chosen design is, bit for bit, the design of the mix whose score is the
    best (the earliest within a relative 1e-9 tie), each mix synthesized on its own with the same
    seed; it realizes its target (exact ε ≤ τ, values > 0)."""
    for i, M in enumerate(_targets(6, 11)):
        chosen = _synth(kind, M, types=types, seed=i, objective=objective)
        scores, designs = [], []
        for mix in concrete_mixes(kind, tuple(types)):
            try:
                r = _synth(kind, M, types=list(mix), seed=i, objective=objective)
            except NoMechanismError:
                continue
            designs.append(r)
            scores.append(design_score(r, objective))
        top = max(scores)
        best = designs[next(j for j, s in enumerate(scores) if s >= top - 1e-9 * abs(top))]
        assert chosen.elements.tobytes() == best.elements.tobytes()
        assert chosen.values.tobytes() == best.values.tobytes()
        assert chosen.types == best.types
        assert bool(np.all(chosen.values > 0))
        assert exact_epsilon(chosen, kind.form) <= chosen.tau


@pytest.mark.parametrize("c_phi", [1e-4, 1e-6, 1e-8])
def test_compact_takes_the_canonical_stage(c_phi):
    """The near-translational stages with [R, RP, RP] and compact: one revolute joint at the
    compliance centre (within the incidence tolerance, in ℓ) and two prismatic joints, ε ≤ τ."""
    C = _stage(c_phi)
    r = cs.synthesize_serial(C, types=["R", "RP", "RP"], objective="compact", seed=0)
    assert r.types == ("revolute", "prismatic", "prismatic")
    ell = float(r.normalization.ell)
    joint = np.array([-r.elements[0][1], r.elements[0][0]])
    assert np.hypot(*(joint - [30.0, 20.0])) <= INCIDENCE_TOL * ell
    assert exact_epsilon(r, "compliance") <= r.tau


@pytest.mark.parametrize("kind, types", [(SERIAL, ["R", "P", "P"]), (SERIAL, ["R", "R", "P", "R"]),
                                         (PARALLEL, ["L", "L", "T", "L"]), (PARALLEL, ["L", "L", "L", "T", "L"])])
def test_objectives_rank_typed_candidates(kind, types):
    """Each objective picks among the same seeded candidates as spread, so its pick is at least as
    good by its own measure as spread's pick (20 targets); and every pick realizes its target."""
    for i, M in enumerate(_targets(20, 5)):
        picks = {o: _synth(kind, M, types=types, seed=i, objective=o) for o in OBJECTIVES}
        for o in OBJECTIVES:
            base = design_score(picks["spread"], o)
            assert design_score(picks[o], o) >= base - 1e-12 * abs(base)
            assert exact_epsilon(picks[o], kind.form) <= picks[o].tau


def test_compact_radius_is_the_revolute_joints():
    """The compact measure of a typed chain is the enclosing radius of its revolute joints, in the
    given frame (recomputed from the positions returned)."""
    r = cs.synthesize_serial(PAPER_C, types=["R", "R", "P", "R"], objective="compact", seed=2)
    joints = np.array([[-e[1], e[0]] for e, t in zip(r.elements, r.types) if t == "revolute"])
    assert design_score(r, "compact") == pytest.approx(-float(enclosing_radius(joints)), rel=1e-12)


def _run(tmp_path, kind, text, *args):
    spec = tmp_path / "s.yaml"
    matrix = ("compliance: [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]\n" if kind == "serial"
              else "stiffness: [[6, -4, 2], [-4, 12, 10], [2, 10, 18]]\n")
    spec.write_text(f"mechanism: {kind}\n" + matrix + text)
    out = tmp_path / "m.yaml"
    return CliRunner().invoke(app, [kind, str(spec), "-o", str(out), "--no-svg", *args]), out


@pytest.mark.parametrize("kind, text, words", [
    ("serial", "types: [R, RR, P]\n", "types[1]: expected R (revolute), P (prismatic) or RP (either)"),
    ("serial", "types: [R, RPX, P]\n", "types[1]: expected R (revolute), P (prismatic) or RP (either)"),
    ("serial", "types: [R, LT, P]\n", "types[1]: expected R (revolute), P (prismatic) or RP (either)"),
    ("parallel", "types: [L, RP, L]\n", "types[1]: expected L (line spring), T (torsional spring) or LT (either)"),
    ("parallel", "types: [L, LT, LT]\nworkspace: {disk: {centre: [0, 0], radius: 50}}\n"
     "fixed: {S1: {point: [100, 0], direction: [0, 1]}}\n",
     "fixed.S1: the axis crosses the workspace over less than the minimum spring length"),
])
def test_bad_choices_exit_2(tmp_path, kind, text, words):
    res, out = _run(tmp_path, kind, text)
    assert res.exit_code == 2, res.output
    assert words in res.stderr and len(res.stderr.strip().splitlines()) == 1, res.stderr
    assert not out.exists()


def test_choice_none_realizes_exit_3(tmp_path):
    """[RP, P, P, P]: 1R + 3P and 4P both cannot (at most two prismatic joints for a full-rank C)."""
    res, out = _run(tmp_path, "serial", "types: [RP, P, P, P]\n")
    assert res.exit_code == 3, res.output
    line = res.stderr.strip()
    assert "no admissible mechanism of any mix types allows" in line and len(line.splitlines()) == 1
    assert "1 revolute joint and 3 prismatic joints cannot" in line and "4 prismatic joints cannot" in line
    assert not out.exists()


def test_choice_file_verifies_and_repeats(tmp_path):
    """Through the CLI: the file realizes its target (verify exit 0), records the spec's types in its
    settings, and the same spec writes the same bytes."""
    res, out = _run(tmp_path, "serial", "types: [R, RP, RP]\nobjective: compact\nseed: 4\n")
    assert res.exit_code == 0, res.output
    doc = yaml.safe_load(out.read_text())
    assert doc["settings"]["types"] == ["R", "RP", "RP"]
    assert [j.get("type", "revolute") for j in doc["joints"]] == ["revolute", "prismatic", "prismatic"]
    assert CliRunner().invoke(app, ["verify", str(out)]).exit_code == 0
    first = out.read_bytes()
    res2, out2 = _run(tmp_path, "serial", "types: [R, RP, RP]\nobjective: compact\nseed: 4\n")
    assert res2.exit_code == 0 and out2.read_bytes() == first


def test_fixed_entry_decides_its_slot(tmp_path):
    res, out = _run(tmp_path, "serial", "types: [RP, RP, RP, RP]\nfixed: {J2: {type: prismatic, direction: [1, 0]}}\n")
    assert res.exit_code == 0, res.output
    doc = yaml.safe_load(out.read_text())
    assert doc["joints"][1]["type"] == "prismatic" and doc["joints"][1]["direction"] == [1.0, 0.0]
    assert CliRunner().invoke(app, ["verify", str(out)]).exit_code == 0


def test_value_ratio_within_one_type(tmp_path):
    """quality.value_ratio of a typed file: the larger within-type ratio, recomputed from its values
    (rotation-stiff-stage divided a prismatic joint's mm/N by a revolute joint's rad/(N·mm))."""
    res, out = _run(tmp_path, "serial", "types: [R, R, P, P]\nseed: 1\n")
    assert res.exit_code == 0, res.output
    doc = yaml.safe_load(out.read_text())
    by_type = {}
    for j in doc["joints"]:
        by_type.setdefault(j.get("type", "revolute"), []).append(j["compliance"])
    expected = max(max(v) / min(v) for v in by_type.values())
    assert doc["quality"]["value_ratio"] == pytest.approx(expected, rel=1e-14)


def test_spec_errors_name_the_field(tmp_path):
    with pytest.raises(SpecError, match=r"types\[0\]"):
        cs.synthesize_serial(PAPER_C, types=["PP", "R", "R"])
    with pytest.raises(SpecError, match="a choice of types .RP. is not yet supported with designs"):
        cs.synthesize_serial(PAPER_C, types=["R", "RP", "RP"], designs=2)
    res, out = _run(tmp_path, "serial", "types: [R, RP, RP]\n", "--designs", "2")
    assert res.exit_code == 2 and "not yet supported with designs" in res.stderr, res.output
