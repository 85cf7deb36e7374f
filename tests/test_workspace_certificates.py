"""Boxes and polygons, the impossible side: a certificate (compliance_synth.design.certificates) is
claimed only where it checks — q ≥ 0 on the workspace (sampled densely) and E[q] < 0 from the target's
own entries — and where an independent LP over a fine grid of sites in the workspace (scipy's HiGHS)
finds no chain either: 0 contradictions.  Through the CLI: exit 3 "impossible" with the certificate,
before any sampling."""
from __future__ import annotations

import numpy as np
import pytest
from matplotlib.path import Path as PolygonPath
from scipy.optimize import linprog
from typer.testing import CliRunner

import compliance_synth as cs
from compliance_synth.behaviour.frames import normalization
from compliance_synth.cli.main import app
from compliance_synth.design.certificates import workspace_certificate
from compliance_synth.errors import NoMechanismError
from compliance_synth.geometry.workspace import box, polygon
from workspace_cases import compliance_near_origin, joint_moments


def _workspaces(rng):
    """A box, a convex polygon and a star-shaped (non-convex) one, each about the origin."""
    w, h = rng.uniform(0.5, 2.5, 2)
    yield box([-w / 2, -h / 2], [w / 2, h / 2])
    angles = np.sort(rng.uniform(0, 2 * np.pi, 7))
    r = rng.uniform(0.6, 1.6)
    yield polygon(np.stack([r * np.cos(angles), r * np.sin(angles)], -1))
    angles = np.linspace(0, 2 * np.pi, 9, endpoint=False) + rng.uniform(0, 0.3)
    radii = rng.uniform(0.5, 1.8, 9)
    yield polygon(np.stack([radii * np.cos(angles), radii * np.sin(angles)], -1))


def _sites(ws, step):
    """A grid of sites in the workspace (matplotlib's point-in-polygon: not csynth's) and its vertices."""
    V = ws.vertices
    lo, hi = V.min(0), V.max(0)
    xs, ys = np.meshgrid(np.arange(lo[0], hi[0] + step, step), np.arange(lo[1], hi[1] + step, step))
    grid = np.stack([xs.ravel(), ys.ravel()], -1)
    inside = PolygonPath(V).contains_points(grid, radius=-1e-12) | PolygonPath(V[::-1]).contains_points(grid, radius=-1e-12)
    return np.concatenate([grid[inside], V])


def _lp_feasible(sites, m):
    """Non-negative weights on the sites with the target's moments (HiGHS, to 1e-9)?"""
    x, y = sites.T
    A = np.stack([np.ones_like(x), x, y, x * x, x * y, y * y])
    res = linprog(np.zeros(len(x)), A_eq=A, b_eq=m, bounds=(0, None), method="highs",
                  options={"primal_feasibility_tolerance": 1e-9})
    return res.status == 0


def _certificate(C, ws):
    n = normalization(C, "compliance")
    return workspace_certificate(ws.vertices, ws.hull_vertices(), n.centre, n.D, float(n.c_phi), 1e-9)


def _q(cert, p):
    """The certificate's quadratic at points ``p`` (k, 2), from its lines (point, direction)."""
    out = np.ones(len(p))
    for a, d in cert.lines:
        normal = np.array([-d[1], d[0]]) / np.hypot(*d)  # the workspace on the left
        out = out * ((p - np.array(a)) @ normal)
    return out


def _check_population(seed, count):
    rng = np.random.default_rng(seed)
    claimed = contradictions = infeasible = 0
    for _ in range(count):
        C = compliance_near_origin(rng, rng.uniform(0.3, 1.2))
        for ws in _workspaces(rng):
            cert = _certificate(C, ws)
            sites = _sites(ws, 0.04)
            feasible = _lp_feasible(sites, joint_moments(C))
            infeasible += not feasible
            if cert is None:
                continue
            claimed += 1
            dense = _sites(ws, 0.01)
            assert np.min(_q(cert, dense)) >= -1e-12, cert  # q ≥ 0 on the workspace
            assert cert.mean < 0 and _expectation(cert, joint_moments(C)) < 0
            contradictions += feasible
    return claimed, contradictions, infeasible


def _expectation(cert, m):
    """E[q] from the moments (an independent expansion of q = g₁g₂)."""
    coeffs = []
    for a, d in cert.lines:
        normal = np.array([-d[1], d[0]]) / np.hypot(*d)
        coeffs.append((normal[0], normal[1], -normal @ np.array(a)))  # g = αx + βy + γ
    (a1, b1, c1), (a2, b2, c2) = coeffs
    # (a1 x + b1 y + c1)(a2 x + b2 y + c2)
    return (a1 * a2 * m[3] + (a1 * b2 + a2 * b1) * m[4] + b1 * b2 * m[5] + (a1 * c2 + a2 * c1) * m[1]
            + (b1 * c2 + b2 * c1) * m[2] + c1 * c2 * m[0])


def test_a_certificate_checks_and_no_grid_lp_contradicts_it():
    claimed, contradictions, infeasible = _check_population(3000, 30)
    assert contradictions == 0
    assert claimed >= 25 and infeasible >= claimed  # the test sees certificates, not only silence (29 of 30)


@pytest.mark.slow
def test_over_three_hundred_specs():
    claimed, contradictions, infeasible = _check_population(3100, 100)
    assert contradictions == 0 and claimed >= 80  # 88 of the 94 the LP finds infeasible


def test_the_box_too_narrow_for_the_spread_is_impossible_through_the_cli(tmp_path):
    spec = tmp_path / "narrow.yaml"
    spec.write_text("mechanism: serial\ncompliance: [[0.01, 0, 0], [0, 1.0, 0], [0, 0, 1.0]]\n"
                    "workspace: {box: {min: [-0.8, -1], max: [0.8, 1]}}\n")
    res = CliRunner().invoke(app, ["serial", str(spec), "-o", str(tmp_path / "m.yaml")])
    assert res.exit_code == 3
    assert "impossible: no serial chain fits this workspace" in res.output and "-0.36 (length²" in res.output
    assert "the line through (0.8, -1) along (0, 1)" in res.output
    assert not (tmp_path / "m.yaml").exists()
    # wide enough across x (|x| ≤ 1.05 holds joints at x = ±1): no certificate, a chain is found
    wide = cs.synthesize_serial(np.diag([0.01, 1.0, 1.0]), workspace=box([-1.6, -1], [1.6, 1]), seed=0)
    assert box([-1.6, -1], [1.6, 1]).contains(wide.positions).all()


def test_the_certificate_is_checked_exactly_before_it_is_claimed():
    """A pair whose float expectation is negative by less than τ of its scale is not claimed."""
    ws = box([-1.0, -1.0], [1.0, 1.0])
    # every joint on x = ±1 with equal weights: E[(1 − x)(1 + x)] = 0 exactly — feasible, at the limit
    C = np.diag([0.0, 1.0, 1.0]) + np.diag([1e-3, 0.0, 0.0])
    assert _certificate(C, ws) is None
    with pytest.raises(NoMechanismError, match="impossible: no serial chain fits"):  # beyond the limit: claimed
        cs.synthesize_serial(np.diag([1e-3, 1.0001, 1.0]), workspace=ws, seed=0)


def test_the_suspension_bound_holds_for_every_realization():
    """Soundness of options.suspension_radius_needed: for synthesized suspensions (any attachments),
    the disk about a random point c that holds every attachment point, with L the shortest spring,
    is never smaller than the bound."""
    from compliance_synth.design.options import suspension_radius_needed
    from population import compliance_with

    rng = np.random.default_rng(3200)
    checked = 0
    for _ in range(40):
        C, _, _ = compliance_with(rng, 10 ** rng.uniform(0, 2), rng.uniform(0, 2), 1.0, 1.0)
        K = np.linalg.inv(C)
        r = cs.synthesize_parallel(K, components=int(rng.integers(3, 9)), seed=int(rng.integers(100)))
        n = normalization(K, "stiffness")
        att = r.attachments.reshape(-1, 2)
        L = float(np.min(np.hypot(*(r.attachments[:, 0] - r.attachments[:, 1]).T)))
        for c in (n.centre, n.centre + rng.normal(0, float(n.ell), 2)):
            R = float(np.max(np.hypot(*(att - c).T)))
            assert suspension_radius_needed(n.centre, n.D, float(n.c_phi), c, L) <= R * (1 + 1e-9)
            checked += 1
    assert checked == 80


@pytest.mark.parametrize("ratio", [0.9, 0.99])
def test_a_disk_too_small_for_any_suspension_is_impossible(ratio, tmp_path):
    from compliance_synth.design.options import suspension_radius_needed

    K = np.array([[6.0, -4.0, 2.0], [-4.0, 12.0, 10.0], [2.0, 10.0, 18.0]])
    n = normalization(K, "stiffness")
    c = [float(x) for x in n.centre + np.array([0.3, -0.2]) * float(n.ell)]
    need = suspension_radius_needed(n.centre, n.D, float(n.c_phi), c, float(n.ell) / 4)
    spec = tmp_path / "s.yaml"
    spec.write_text(f"mechanism: parallel\nstiffness: {K.tolist()}\n"
                    f"workspace: {{disk: {{centre: [{c[0]!r}, {c[1]!r}], radius: {ratio * need!r}}}}}\n")
    res = CliRunner().invoke(app, ["parallel", str(spec), "--no-svg", "-o", str(tmp_path / "m.yaml")])
    assert res.exit_code == 3 and "impossible: no parallel suspension fits this disk" in res.output
    assert f"at least {need:.6g}" in res.output


def test_with_fixed_joints_impossible_is_still_exact_and_a_miss_is_not_found():
    """The certificates hold for every realization, the fixed joints included: a box too narrow is
    impossible with a fixed joint too; a disk that passes R_min with fixed joints is necessary only,
    so a miss there says "not shown impossible", never "impossible"."""
    from compliance_synth.design.options import disk_radius_needed
    from compliance_synth.geometry.workspace import disk

    C = np.diag([0.01, 1.0, 1.0])
    with pytest.raises(NoMechanismError, match="impossible: no serial chain fits this workspace"):
        cs.synthesize_serial(C, workspace=box([-0.8, -1], [0.8, 1]), fixed={"J1": [0.0, 0.5]}, seed=0)
    n = normalization(C, "compliance")
    R = 1.01 * disk_radius_needed(n.centre, float(n.ell), (0.0, 0.0))
    try:  # a fixed joint on the rim, tight: found or not, never called impossible
        cs.synthesize_serial(C, workspace=disk((0.0, 0.0), R), fixed={"J1": [0.0, R]}, seed=0, samples=64)
    except NoMechanismError as exc:
        assert "impossible" not in str(exc).replace("not shown impossible", "").replace("not impossible", "")
