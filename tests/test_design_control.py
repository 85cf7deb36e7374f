"""Workspaces, objectives, designs, and the quality report."""
from __future__ import annotations

import numpy as np
import pytest
from typer.testing import CliRunner

from compliance_synth.cli.main import app
from compliance_synth import NoMechanismError, SpecError, synthesize_parallel, synthesize_serial
from compliance_synth.behaviour.accuracy import exact_error
from compliance_synth.behaviour.duality import SERIAL
from compliance_synth.behaviour.frames import normalization, stiffness_from_compliance
from compliance_synth.design.quality import enclosing_radius, quality_report, round_significant, value_ratio
from compliance_synth.behaviour.realization import leverages
from compliance_synth.behaviour.achieved import achieved_exact
from compliance_synth.verification import verify
from compliance_synth.geometry.workspace import box, disk, polygon

from population import compliance_with

C_PAPER = np.array([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])


def _workspace_around(rng, centre, ell):
    """A box, disk or polygon containing the disk of radius 2ℓ around the centre."""
    kind = rng.integers(3)
    if kind == 0:
        lo = centre - 2 * ell - rng.uniform(0, 2, 2) * ell
        hi = centre + 2 * ell + rng.uniform(0, 2, 2) * ell
        return box(lo, hi)
    if kind == 1:
        off = rng.normal(size=2) * 0.5 * ell
        return disk(centre + off, (2 + np.linalg.norm(off) / ell + rng.uniform(0, 1)) * ell)
    # a regular octagon circumscribing the 2ℓ disk (plus margin), rotated
    r = (2 / np.cos(np.pi / 8) + rng.uniform(0, 1)) * ell
    a0 = rng.uniform(0, np.pi)
    ang = a0 + np.arange(8) * np.pi / 4
    return polygon(centre + r * np.stack([np.cos(ang), np.sin(ang)], axis=1))


def test_serial_inside_workspaces_containing_2ell_disk():
    rng = np.random.default_rng(9)
    for i in range(150):
        C, centre, ell = compliance_with(rng, 10 ** rng.uniform(0, 2), rng.uniform(0, 5),
                                         10 ** rng.uniform(-3, 3), 10 ** rng.uniform(-3, 3))
        ws = _workspace_around(rng, centre, ell)
        fixed = {}
        for nm in rng.permutation(["J1", "J2", "J3", "J4", "J5"])[: rng.integers(0, 3)]:
            phi, rad = rng.uniform(0, 2 * np.pi), rng.uniform(0, 2) * ell
            fixed[str(nm)] = tuple(centre + rad * np.array([np.cos(phi), np.sin(phi)]))
        r = synthesize_serial(C, fixed=fixed, seed=i, workspace=ws)
        assert np.all(ws.contains(r.positions)), i
        rep = verify("serial", C, "compliance", r.positions, r.compliances)
        assert rep["realized"] and rep["min_value"] > 0, i


def test_parallel_springs_mount_inside_the_workspace():
    rng = np.random.default_rng(10)
    for i in range(40):
        C, centre, ell = compliance_with(rng, 10 ** rng.uniform(0, 2), rng.uniform(0, 5))
        K = stiffness_from_compliance(C)
        ws = disk(centre, 2.5 * ell)
        r = synthesize_parallel(K, seed=i, workspace=ws)
        att = r.attachments
        assert np.all(ws.contains(att.reshape(-1, 2)))
        assert np.all(np.linalg.norm(att[:, 1] - att[:, 0], axis=-1) >= 0.25 * ell * (1 - 1e-12))


@pytest.mark.parametrize("with_workspace", [True, False])
def test_attachments_are_min_spring_length_apart_when_it_exceeds_the_default_span(with_workspace):
    # The default span is ℓ; a longer min_spring_length must set the span, with or without a
    # workspace (the points stay inside the workspace when there is one).
    rng = np.random.default_rng(11)
    for i in range(20):
        C, centre, ell = compliance_with(rng, 10 ** rng.uniform(0, 2), rng.uniform(0, 5),
                                         10 ** rng.uniform(-3, 3), 10 ** rng.uniform(-3, 3))
        K = stiffness_from_compliance(C)
        length = rng.uniform(1.5, 3.5) * ell
        ws = disk(centre, 5 * ell) if with_workspace else None
        r = synthesize_parallel(K, seed=i, workspace=ws, min_spring_length=length)
        att = r.attachments
        gap = np.linalg.norm(att[:, 1] - att[:, 0], axis=-1)
        assert np.all(gap >= length * (1 - 1e-12)), (i, gap / length)
        if ws is not None:
            assert np.all(ws.contains(att.reshape(-1, 2))), i


def test_convex_workspace_excluding_the_centre_is_exit_3(tmp_path):
    spec = tmp_path / "away.yaml"
    spec.write_text("compliance: [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]\n"
                    "workspace: {box: {min: [3, 3], max: [5, 5]}}\n")
    res = CliRunner().invoke(app, ["serial", str(spec), "--no-svg"], catch_exceptions=False)
    assert res.exit_code == 3
    assert "compliance centre (1.21429, -1.14286) lies outside the workspace" in res.output
    assert "Section 4.4" in res.output


def test_fixed_joint_outside_workspace_is_exit_2(tmp_path):
    with pytest.raises(SpecError, match=r"fixed.J1: outside the workspace"):
        synthesize_serial(C_PAPER, fixed={"J1": (9, 9)}, workspace=disk((1.2, -1.1), 2))


def _population(n, seed):
    rng = np.random.default_rng(seed)
    return [compliance_with(rng, 10 ** rng.uniform(0, 3), rng.uniform(0, 3))[0] for _ in range(n)]


@pytest.mark.parametrize("kind", ["serial", "parallel"])
def test_each_objective_improves_its_own_metric(kind):
    specs = _population(30, 11)
    metrics = {}
    for objective in ("compact", "balanced", "robust"):
        rows = []
        for i, C in enumerate(specs):
            if kind == "serial":
                r = synthesize_serial(C, seed=i, objective=objective)
                pts, M, E, v = r.positions, C, r.elements, r.compliances
            else:
                M = stiffness_from_compliance(C)
                r = synthesize_parallel(M, seed=i, objective=objective)
                pts, E, v = r.attachments.reshape(-1, 2), r.elements, r.stiffnesses
            rows.append((enclosing_radius(pts) / float(normalization(C, "compliance").ell),
                         value_ratio(v), np.min(leverages(M, E, v))))
        metrics[objective] = np.median(np.array(rows), axis=0)
    radius, ratio, margin = (np.array([metrics[o][k] for o in ("compact", "balanced", "robust")]) for k in range(3))
    assert np.argmin(radius) == 0, metrics
    assert np.argmin(ratio) == 1, metrics
    assert np.argmax(margin) == 2, metrics


@pytest.mark.parametrize("objective", [None, "compact", "balanced", "robust"])
@pytest.mark.parametrize("case", range(3))
def test_seeds_still_matter_under_every_objective(objective, case):
    """Serial and parallel, on the paper's matrix and two seeded ones, inside a workspace."""
    if case == 0:
        C = C_PAPER
    else:
        C, _, _ = compliance_with(np.random.default_rng(case), 10 ** (2 * case), 1.0)
        C = 0.5 * (C + C.T)
    centre = normalization(C, "compliance").centre
    ell = float(normalization(C, "compliance").ell)
    ws = disk(tuple(centre), 3 * ell)
    a = synthesize_serial(C, seed=1, objective=objective, workspace=ws)
    b = synthesize_serial(C, seed=2, objective=objective, workspace=ws)
    assert not np.allclose(a.positions, b.positions)
    K = stiffness_from_compliance(C)
    a = synthesize_parallel(K, seed=1, objective=objective, workspace=ws)
    b = synthesize_parallel(K, seed=2, objective=objective, workspace=ws)
    assert not (np.allclose(a.points, b.points) and np.allclose(a.directions, b.directions))


def test_designs_are_distinct_and_ranked():
    r = synthesize_serial(C_PAPER, seed=0, objective="compact", designs=4)
    radii = [enclosing_radius(r.positions[k]) for k in range(4)]
    assert radii == sorted(radii)
    assert len({tuple(np.round(r.positions[k].ravel(), 9)) for k in range(4)}) == 4


@pytest.mark.parametrize("kind", ["serial", "parallel"])
def test_designs_with_a_partial_construction_are_distinct(kind):
    # The construction leaves choices open: each design completes it differently, the first as a
    # single call does, and every one realizes the target.
    if kind == "serial":
        synth, M, form = synthesize_serial, C_PAPER, "compliance"
        choices = {"fixed": {"J1": (0, 0), "J5": (2, -2)},
                   "construction": {"l12": {"point": (0, 0), "direction": (1, 1)}}}
    else:
        synth, M, form = synthesize_parallel, stiffness_from_compliance(C_PAPER), "stiffness"
        choices = {"construction": {"T12": (1, 1)}}
    r = synth(M, seed=3, designs=3, **choices)
    one = synth(M, seed=3, **choices)
    assert np.array_equal(r.elements[0], one.elements) and np.array_equal(r.values[0], one.values)
    assert len({tuple(np.round(r.elements[k].ravel(), 9)) for k in range(3)}) == 3
    for k in range(3):
        assert verify(kind, M, form, _written(kind, r, k), r.values[k])["realized"], k


def _written(kind, r, k):
    if kind == "serial":
        return r.positions[k]
    return np.concatenate([r.points[k], r.directions[k]], axis=-1)


@pytest.mark.parametrize("kind", ["serial", "parallel"])
def test_sensitivity_agrees_with_finite_differences(kind):
    C = C_PAPER
    if kind == "serial":
        r = synthesize_serial(C, seed=3)
        written = r.positions
        M, form = C, "compliance"
    else:
        M, form = stiffness_from_compliance(C), "stiffness"
        r = synthesize_parallel(M, seed=3)
        written = np.concatenate([r.points, r.directions], axis=1)
    v = r.values
    q = quality_report(kind, M, form, written, v, r.attachments if kind == "parallel" else None)
    ell = float(normalization(C, "compliance").ell)
    h = 1e-6
    from compliance_synth.behaviour.duality import KINDS

    for i, name in enumerate(KINDS[kind].names):
        best = 0.0
        if kind == "serial":
            for th in np.linspace(0, np.pi, 181):
                W = written.copy()
                W[i] += h * ell * np.array([np.cos(th), np.sin(th)])
                best = max(best, exact_error(M, form, achieved_exact(KINDS[kind], W, v), form) / h)
        else:
            W = written.copy()
            n = W[i, 2:] / np.linalg.norm(W[i, 2:])
            W[i, :2] += h * ell * np.array([-n[1], n[0]])
            best = exact_error(M, form, achieved_exact(KINDS[kind], W, v), form) / h
        assert best == pytest.approx(q["sensitivity"][name], rel=2e-3), name


def test_rounding_error_agrees_with_recomputation():
    r = synthesize_serial(C_PAPER, seed=5)
    for digits in (1, 2, 3, 6):
        q = quality_report("serial", C_PAPER, "compliance", r.positions, r.compliances, digits=digits)
        rounded = round_significant(r.compliances, digits)
        rep = verify("serial", C_PAPER, "compliance", r.positions, rounded)
        assert q["rounding"]["error"] == rep["epsilon"]
        assert q["rounding"]["values"] == rounded.tolist()


def test_cli_designs_and_round_values(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    spec = tmp_path / "s.yaml"
    spec.write_text("compliance: [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]\n"
                    "objective: robust\nsamples: 300\n")
    res = CliRunner().invoke(app, ["serial", str(spec), "--designs", "3", "--round-values", "2", "--no-svg"])
    assert res.exit_code == 0, res.output
    for name in ("s.mechanism.yaml", "s-2.mechanism.yaml", "s-3.mechanism.yaml"):
        text = (tmp_path / name).read_text()
        assert "digits: 2" in text
        assert CliRunner().invoke(app, ["verify", name]).exit_code == 0


@pytest.mark.parametrize("options, field", [
    (dict(objective="smallest"), "objective"),
    (dict(samples=0), "samples"),
    (dict(samples=-3), "samples"),
    (dict(samples=2.5), "samples"),
    (dict(samples=True), "samples"),
    (dict(designs=0), "designs"),
    (dict(designs=2.0), "designs"),
    (dict(min_spring_length=-1.0), "min_spring_length"),
    (dict(min_spring_length=0), "min_spring_length"),
    (dict(min_spring_length=float("inf")), "min_spring_length"),
    (dict(min_spring_length="1"), "min_spring_length"),
    (dict(workspace=[(0, 0), 3]), "workspace"),  # a spec-form dict is accepted (tests/test_api.py)
    (dict(workspace={"disk": {"centre": (0, 0)}}), "workspace.disk.radius"),
    (dict(construction={"T12": (1, 1)}, objective="compact"), "construction"),
    (dict(construction={"T12": (1, 1)}, samples=100), "construction"),
])
def test_bad_api_options_are_spec_errors_naming_the_option(options, field):
    # README, "Use": every error of the API is a CsynthError; the options are checked as the spec
    # schema checks them, for single calls and stacks alike.
    K = stiffness_from_compliance(C_PAPER)
    for M in (K, np.stack([K, K])):
        if "designs" in options and M.ndim == 3:
            continue  # designs needs a single target (its own SpecError)
        with pytest.raises(SpecError) as info:
            synthesize_parallel(M, **options)
        assert info.value.field == field, info.value


def test_good_api_options_of_other_integer_types_are_accepted():
    r = synthesize_serial(C_PAPER, samples=np.int64(8), designs=np.int32(2), seed=1)
    assert r.ok.shape == (2,) and bool(r.ok.all())
    r = synthesize_parallel(stiffness_from_compliance(C_PAPER), min_spring_length=np.float32(0.5))
    assert bool(r.ok)


@pytest.mark.parametrize("lead", [(0,), (2, 0), (0, 3)])
def test_empty_stacks_give_empty_results(lead):
    r = synthesize_serial(np.zeros((*lead, 3, 3)))
    assert r.ok.shape == lead and r.positions.shape == (*lead, 5, 2) and r.compliances.shape == (*lead, 5)
    r = synthesize_parallel(np.zeros((*lead, 3, 3)), fixed={"S1": {"point": (0, 0), "direction": (1, 0)}})
    assert r.ok.shape == lead and r.attachments.shape == (*lead, 5, 2, 2)
