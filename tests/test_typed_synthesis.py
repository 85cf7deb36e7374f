"""Typed slots: which mixes of revolute/prismatic joints and line/torsional springs realize a positive
definite behaviour (the rule of compliance_synth.behaviour.mixes, Sec. 2.3), reproduced by the typed
synthesis through the API, each result judged by its exact ε recomputed from the elements and values
it returns; the canonical designs (a revolute joint at the compliance centre with two prismatic ones;
two lines through the stiffness centre with a torsional spring); the spec's ``types`` and its exit
codes."""
from __future__ import annotations

import itertools

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

import compliance_synth as cs
from compliance_synth.behaviour.mixes import families, realizes
from compliance_synth.cli.main import app
from compliance_synth.errors import NoMechanismError, SpecError
from compliance_synth.tolerances import INCIDENCE_TOL
from exact_checks import exact_epsilon

PAPER_C = np.array([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])

# The mixes of the acceptance, and a few more: (finite, at infinity).
MIXES = [(1, 0), (2, 0), (3, 0), (0, 1), (0, 2), (0, 3), (1, 1), (2, 1), (1, 2), (1, 3), (2, 2), (3, 1), (3, 2)]




def _targets(rng, count):
    """Random positive definite compliances: centre within 3, D's axes 1..10, ℓ from 0.3 to 3."""
    out = []
    for _ in range(count):
        a, b = rng.uniform(1.0, 10.0, 2)
        g = rng.standard_normal(2)
        c, s = g / np.sqrt(g @ g)
        R = np.array([[c, -s], [s, c]])
        D = R @ np.diag([a, b]) @ R.T
        c_phi = rng.uniform(0.3, 3.0) ** -2 * (a + b) / 2
        x, y = rng.uniform(-3.0, 3.0, 2)
        T = np.array([[1.0, 0.0, y], [0.0, 1.0, -x], [0.0, 0.0, 1.0]])
        C0 = np.zeros((3, 3))
        C0[:2, :2], C0[2, 2] = D, c_phi
        out.append(T @ C0 @ T.T)
    return out


def _run(kind, M, f, k, seed):
    letters = ("R", "P") if kind == "serial" else ("L", "T")
    types = [letters[0]] * f + [letters[1]] * k
    if kind == "serial":
        return cs.synthesize_serial(M, types=types, seed=seed)
    return cs.synthesize_parallel(np.linalg.inv(M), types=types, seed=seed)


def _cell(kind, f, k, targets):
    """For each target: realized (ε ≤ τ, positive values) or exit 3 naming a mix (SpecError for
    fewer than three components)."""
    outcomes = []
    for s, M in enumerate(targets):
        try:
            r = _run(kind, M, f, k, s)
        except NoMechanismError as exc:
            outcomes.append(("refused", str(exc)))
            continue
        except SpecError as exc:  # fewer components than csynth builds
            outcomes.append(("invalid", str(exc)))
            continue
        form = "compliance" if kind == "serial" else "stiffness"
        eps = exact_epsilon(r, form)
        outcomes.append(("realized" if eps <= r.tau and np.all(r.values > 0) else f"wrong ε={eps:.2e}", ""))
    return outcomes


@pytest.mark.parametrize("kind", ["serial", "parallel"])
@pytest.mark.parametrize("mix", MIXES, ids=[f"{f}F+{k}I" for f, k in MIXES])
def test_the_rule_is_what_synthesis_does(kind, mix):
    """Realized iff the rule says so (PD targets; fewer than three components are exit 2)."""
    f, k = mix
    rule = realizes(families(kind, 3), f, k)
    outcomes = _cell(kind, f, k, _targets(np.random.default_rng(100 + 10 * f + k), 6))
    if f + k < 3:
        assert all(o == "invalid" for o, _ in outcomes), outcomes
        return
    if rule:
        assert all(o == "realized" for o, _ in outcomes), outcomes
    else:
        assert all(o == "refused" and "the nearest mix that does" in m for o, m in outcomes), outcomes


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["serial", "parallel"])
def test_the_rule_over_fifty_targets_per_cell(kind):
    targets = _targets(np.random.default_rng(7), 50)
    for f, k in MIXES:
        if f + k < 3:
            continue
        outcomes = _cell(kind, f, k, targets)
        want = "realized" if realizes(families(kind, 3), f, k) else "refused"
        assert [o for o, _ in outcomes] == [want] * 50, (kind, f, k, outcomes[:3])


@pytest.mark.parametrize("c_phi", [1e-4, 1e-6, 1e-8])
def test_the_near_translational_stage_has_its_revolute_joint_at_the_centre(c_phi):
    """D = diag(0.01, 0.005) mm/N at (30, 20) mm, stiff in rotation: with types [R, P, P] the
    revolute joint lies at the compliance centre (within the incidence tolerance of ℓ) and ε ≤ τ —
    where revolute joints alone reach ~2.3 ℓ from it."""
    x, y = 30.0, 20.0
    T = np.array([[1.0, 0.0, y], [0.0, 1.0, -x], [0.0, 0.0, 1.0]])
    C = T @ np.diag([0.01, 0.005, c_phi]) @ T.T
    r = cs.synthesize_serial(C, types=["R", "P", "P"], seed=0)
    ell = float(r.normalization.ell)
    assert r.types == ("revolute", "prismatic", "prismatic")
    assert np.hypot(*(r.positions[0] - [x, y])) <= INCIDENCE_TOL * ell
    assert np.all(r.elements[1:, 2] == 0.0) and np.allclose(np.hypot(*r.elements[1:, :2].T), 1.0, rtol=0, atol=1e-15)
    assert exact_epsilon(r, "compliance") <= r.tau and np.all(r.values > 0)
    plain = cs.synthesize_serial(C, seed=0)
    assert np.max(np.hypot(*(plain.positions - [x, y]).T)) > ell  # revolute-only chains spread out


def test_two_lines_and_a_torsional_spring_pass_through_the_stiffness_centre():
    K = np.linalg.inv(PAPER_C)
    r = cs.synthesize_parallel(K, types=["L", "T", "L"], seed=2)
    assert r.types == ("line", "torsional", "line") and r.elements[1].tolist() == [0.0, 0.0, 1.0]
    centre, ell = r.normalization.centre, float(r.normalization.ell)
    # a line [n, m] passes through c when m = n × c (its moment about c vanishes)
    for i in (0, 2):
        nx, ny, m = r.elements[i]
        assert abs(m - (centre[0] * ny - centre[1] * nx)) <= INCIDENCE_TOL * ell
    assert np.isnan(r.attachments[1]).all() and np.isfinite(r.attachments[[0, 2]]).all()
    assert exact_epsilon(r, "stiffness") <= r.tau


def test_same_seed_same_bits_and_seeds_differ():
    a = cs.synthesize_serial(PAPER_C, types="RRPRP", seed=4)
    b = cs.synthesize_serial(PAPER_C, types="RRPRP", seed=4)
    c = cs.synthesize_serial(PAPER_C, types="RRPRP", seed=5)
    assert a.elements.tobytes() == b.elements.tobytes() and a.values.tobytes() == b.values.tobytes()
    assert a.elements.tobytes() != c.elements.tobytes()


def test_a_mix_of_finite_types_only_is_the_untyped_synthesis():
    a = cs.synthesize_serial(PAPER_C, types=["R"] * 5, seed=3)
    b = cs.synthesize_serial(PAPER_C, seed=3)
    assert a.types is None and a.elements.tobytes() == b.elements.tobytes()


@pytest.mark.parametrize("text, code, words", [
    ("types: [R, Q, P]\n", 2, "types[1]: expected R (revolute), P (prismatic) or RP (either)"),
    ("types: [R, P, P]\ncomponents: 5\n", 2, "types: 3 letters for 5 components"),
    ("types: [L, T, L]\n", 2, "types[0]: expected R (revolute), P (prismatic) or RP (either)"),
    ("types: [P, P, P]\n", 3, "the nearest mix that does: 1 revolute joint and 2 prismatic joints (types: [R, P, P])"),
    ("types: [R, P, P, P]\n", 3, "the nearest mix that does: 2 revolute joints and 2 prismatic joints"),
    ("types: [R, P, P]\nfixed: {J1: [0, 0]}\n", 3, "not found with J1 fixed: a typed synthesis leaves the free slots"),
    ("types: [R, P, P]\nfixed: {J2: [0, 0]}\n", 2, "fixed.J2: types[1] is P: a fixed prismatic joint is written"),
    ("types: [R, P, R, R]\nfixed: {J2: {type: prismatic, direction: [1, 0]}, J1: [9, 9]}\nworkspace: {disk: "
     "{centre: [1, -1], radius: 5}}\n", 2, "fixed.J1: outside the workspace"),
])
def test_spec_types_exit_codes(tmp_path, text, code, words):
    spec = tmp_path / "s.yaml"
    spec.write_text("mechanism: serial\ncompliance: [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]\n"
                    + text)
    res = CliRunner().invoke(app, ["serial", str(spec), "-o", str(tmp_path / "m.yaml"), "--no-svg"])
    assert res.exit_code == code, res.output
    assert words in res.stderr and len(res.stderr.strip().splitlines()) == 1, res.stderr
    assert not (tmp_path / "m.yaml").exists()


def test_rule_table_matches_the_stated_cells():
    """The rule for a positive definite target, as the docs state it."""
    serial, parallel = families("serial", 3), families("parallel", 3)
    table = {(f, k): realizes(serial, f, k) for f, k in itertools.product(range(4), range(4))}
    assert [m for m, ok in table.items() if ok and sum(m) == 3] == [(1, 2), (2, 1), (3, 0)]
    assert [(f, k) for f in range(5) for k in range(3) if realizes(parallel, f, k) and f + k == 3] == [(2, 1), (3, 0)]


def _stage(c_phi=1e-6):
    x, y = 30.0, 20.0
    T = np.array([[1.0, 0.0, y], [0.0, 1.0, -x], [0.0, 0.0, 1.0]])
    return T @ np.diag([0.01, 0.005, c_phi]) @ T.T


def test_a_typed_chain_in_a_workspace_has_its_revolute_joints_inside():
    """The near-translational stage in a 2 mm box about its centre (ℓ = 122 mm: no revolute-only
    chain fits, R_min = ℓ): [R, P, P] puts its revolute joint at the centre, inside."""
    from compliance_synth.geometry.workspace import box

    ws = box([29.0, 19.0], [31.0, 21.0])
    r = cs.synthesize_serial(_stage(), types=["R", "P", "P"], workspace=ws, seed=0)
    assert ws.contains(r.positions[0]) and exact_epsilon(r, "compliance") <= r.tau
    with pytest.raises(NoMechanismError, match=r"impossible: no serial chain fits this workspace.*"
                                               r"with types: \[R, P, P\] the revolute joint sits at the"):
        cs.synthesize_serial(_stage(), workspace=ws, seed=0)  # revolute joints only: the certificate, and the hint
    away = box([31.0, 21.0], [33.0, 23.0])  # the centre outside: no hint
    with pytest.raises(NoMechanismError) as refused:
        cs.synthesize_serial(_stage(), workspace=away, seed=0)
    assert "types" not in str(refused.value)


def test_a_typed_chain_whose_centre_the_workspace_cannot_hold_is_impossible():
    from compliance_synth.geometry.workspace import box, polygon

    with pytest.raises(NoMechanismError, match="outside the workspace's convex hull"):
        cs.synthesize_serial(_stage(), types="RPP", workspace=box([0.0, 0.0], [10.0, 10.0]))
    # an L-shaped workspace whose notch holds the centre: in the hull, not in the workspace
    notched = polygon([[25, 15], [35, 15], [35, 19], [29, 19], [29, 25], [25, 25]])
    with pytest.raises(NoMechanismError, match="with one revolute joint the joint sits at the compliance centre"):
        cs.synthesize_serial(_stage(), types="RPP", workspace=notched)
    with pytest.raises(NoMechanismError, match="not found, not impossible"):
        cs.synthesize_serial(_stage(), types="RRP", workspace=notched)


def test_a_typed_spec_with_a_workspace_through_the_cli(tmp_path):
    runner = CliRunner()
    spec = tmp_path / "stage.yaml"
    spec.write_text(f"mechanism: serial\ncompliance: {_stage().tolist()}\ntypes: [R, P, P]\n"
                    "workspace: {box: {min: [25, 15], max: [35, 25]}}\n")
    res = runner.invoke(app, ["serial", str(spec), "-o", str(tmp_path / "m.yaml")])
    assert res.exit_code == 0, res.output
    assert runner.invoke(app, ["verify", str(tmp_path / "m.yaml")]).exit_code == 0
    torsional = tmp_path / "t.yaml"
    torsional.write_text(f"mechanism: parallel\nstiffness: {np.linalg.inv(PAPER_C).tolist()}\ntypes: [L, T, L]\n"
                         "workspace: {disk: {centre: [0, 0], radius: 10}}\n")
    res = runner.invoke(app, ["parallel", str(torsional), "-o", str(tmp_path / "p.yaml")])
    assert res.exit_code == 0, res.output
    assert runner.invoke(app, ["verify", str(tmp_path / "p.yaml")]).exit_code == 0
    held = tmp_path / "h.yaml"
    held.write_text(torsional.read_text().replace("[L, T, L]", "[L, T, L, L]")
                    + "fixed: {S1: {point: [0, 0], direction: [1, 0]}}\n")
    res = runner.invoke(app, ["parallel", str(held), "-o", str(tmp_path / "q.yaml")])
    assert res.exit_code == 0, res.output
    assert runner.invoke(app, ["verify", str(tmp_path / "q.yaml")]).exit_code == 0
    written = yaml.safe_load((tmp_path / "q.yaml").read_text())["springs"][0]
    assert written["point"] == [0.0, 0.0] and written["direction"] == [1.0, 0.0] and written["fixed"] is True
    assert all(np.hypot(*a) <= 10 for a in written["attachments"])


def test_typed_fixed_components_in_a_workspace():
    """Fixed components with types in a disk (a prismatic joint and a revolute joint; a line spring
    beside a torsional one): the fixed geometry kept, every revolute joint / line spring's attachment
    inside, ε ≤ τ exactly, on 20 seeds each."""
    from compliance_synth.geometry.workspace import disk

    ws = disk([-1.0, -1.0], 3.0)
    for seed in range(20):
        r = cs.synthesize_serial(PAPER_C, types=["R", "P", "R", "R", "R"], workspace=ws, seed=seed,
                                 fixed={"J1": [-1, -1], "J2": {"type": "prismatic", "direction": [1, 0]}})
        assert r.positions[0].tolist() == [-1.0, -1.0] and r.elements[1].tolist() == [1.0, 0.0, 0.0]
        revolute = np.array([t == "revolute" for t in r.types])
        assert bool(np.all(ws.contains(r.positions[revolute]))) and exact_epsilon(r, "compliance") <= r.tau
        K = np.linalg.inv(PAPER_C)
        p = cs.synthesize_parallel(K, types=["L", "T", "L", "L"], workspace=ws, seed=seed,
                                   fixed={"S1": {"point": [-1, -1], "direction": [1, 0]}})
        line = np.array([t == "line" for t in p.types])
        assert bool(np.all(ws.contains(p.attachments[line].reshape(-1, 2))))
        assert exact_epsilon(p, "stiffness") <= p.tau


def test_a_torsional_spring_lets_a_suspension_into_a_disk_lines_cannot_enter():
    """A disk about the stiffness centre below the line springs' necessary radius (exit 3 impossible):
    [L, L, T] realizes each of 30 seeded targets (κ 1..1e3, units 10^±2) with both attachment points
    of each line spring inside, at least ℓ/4 apart (recomputed from the result), ε ≤ τ exactly; and
    [L, LT, LT] chooses that mix."""
    from compliance_synth.design.options import suspension_radius_needed
    from compliance_synth.geometry.workspace import disk
    from population import stiffness_with

    rng = np.random.default_rng(7)
    impossible = 0
    for i in range(30):
        K, centre, ell = stiffness_with(rng, 10 ** rng.uniform(0, 3), rng.uniform(0, 5), 10 ** rng.uniform(-2, 2))
        C = np.linalg.inv(K)
        D = C[:2, :2] - np.outer(C[:2, 2], C[:2, 2]) / C[2, 2]
        need = suspension_radius_needed(centre, D, C[2, 2], centre, ell / 4)
        ws = disk(centre, 0.3 * ell)
        r = cs.synthesize_parallel(K, types=["L", "L", "T"], workspace=ws, seed=i)
        att = r.attachments[:2]
        assert bool(np.all(ws.contains(att.reshape(-1, 2))))
        assert bool(np.all(np.hypot(*(att[:, 0] - att[:, 1]).T) >= ell / 4 * (1 - 1e-12)))
        assert exact_epsilon(r, "stiffness") <= r.tau
        assert cs.synthesize_parallel(K, types=["L", "LT", "LT"], workspace=ws, seed=i).types == r.types
        if 0.3 * ell < need:
            impossible += 1
            with pytest.raises(NoMechanismError, match="impossible: no parallel suspension fits this disk"):
                cs.synthesize_parallel(K, components=3, workspace=ws, seed=i)
    assert impossible >= 10  # the population holds disks that line springs alone cannot enter
