"""Boxes and polygons, the feasible side (serial chains without fixed joints): when the seeded rounds
miss, chains are built from the target's moments (compliance_synth.geometry.moment_sites, hooked in
choice.on_polygon).  Population: random compliances × a box, a convex and a star-shaped polygon,
each shrunk about the origin to just above the limit where an independent LP (scipy's HiGHS over a
fine grid of sites inside, matplotlib's point-in-polygon) still finds non-negative weights with the
target's moments (Eq. 8).  Every spec that LP finds feasible is synthesized; each chain realized is
verified from its numbers alone: C = Σ c t tᵀ (t = [y, −x, 1]) against the target to 1e-9
relative, every joint inside the workspace, every compliance positive."""
from __future__ import annotations

import numpy as np
import pytest
from matplotlib.path import Path as PolygonPath
from scipy.optimize import linprog

import compliance_synth as cs
from compliance_synth.behaviour.frames import normalization
from compliance_synth.geometry import moment_sites
from compliance_synth.geometry.workspace import box, polygon
from workspace_cases import compliance_near_origin, joint_moments


def _shapes(rng):
    """Vertices of a box, a convex polygon and a star-shaped (non-convex) one, each about the origin."""
    w, h = rng.uniform(0.5, 2.5, 2)
    yield "box", np.array([[-w / 2, -h / 2], [w / 2, -h / 2], [w / 2, h / 2], [-w / 2, h / 2]])
    angles = np.sort(rng.uniform(0, 2 * np.pi, 7))
    yield "convex", np.stack([np.cos(angles), np.sin(angles)], -1) * rng.uniform(0.6, 1.6)
    angles = np.linspace(0, 2 * np.pi, 9, endpoint=False) + rng.uniform(0, 0.3)
    radii = rng.uniform(0.5, 1.8, 9)
    yield "star", np.stack([radii * np.cos(angles), radii * np.sin(angles)], -1)


def _sites(V, per_axis=90):
    """A fine grid of sites inside the polygon ``V`` (matplotlib's test, not csynth's) and its vertices."""
    lo, hi = V.min(0), V.max(0)
    t = np.linspace(0.0, 1.0, per_axis)
    xs, ys = np.meshgrid(lo[0] + t * (hi[0] - lo[0]), lo[1] + t * (hi[1] - lo[1]))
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


def _limit(V, m, steps=14):
    """The least factor f (to 2^-steps relative) such that the independent LP finds the polygon f·V
    feasible (bisection between 1/16 and 16 of the shape)."""
    lo, hi = 1 / 16, 16.0
    if not _lp_feasible(_sites(V * hi), m):
        return None
    for _ in range(steps):
        mid = np.sqrt(lo * hi)
        if _lp_feasible(_sites(V * mid), m):
            hi = mid
        else:
            lo = mid
    return hi


# How far above the LP's limit the workspaces are (factor on the limiting size).
MARGINS = (1.0, 1.02, 1.1)


def _population(seed, count):
    """``(kind, n, C, workspace, margin, seed)``: ``count`` compliances × three shapes, each at a
    margin of :data:`MARGINS` above its limit and n in 3..8 (cycled: every kind, margin and n alike
    often), every spec the
    independent LP finds feasible at that size."""
    rng = np.random.default_rng(seed)
    j = 0
    for _ in range(count):
        C = compliance_near_origin(rng, rng.uniform(0.3, 1.2))
        for kind, V in _shapes(rng):
            f = _limit(V, joint_moments(C))
            margin = MARGINS[(j // 3) % len(MARGINS)]  # every kind × margin × n over 54 specs
            n = 3 + (j // (3 * len(MARGINS))) % 6
            j += 1
            if f is None:
                continue
            W = V * f * margin
            if not _lp_feasible(_sites(W), joint_moments(C)):
                continue
            ws = box(W[0], W[2]) if kind == "box" else polygon(W)
            yield kind, n, C, ws, margin, int(rng.integers(1 << 16))


def _realized(C, n, ws, seed):
    """Synthesized in the workspace and verified from the numbers, or False when exit 3."""
    try:
        r = cs.synthesize_serial(C, components=n, workspace=ws, seed=seed)
    except cs.NoMechanismError:
        return False
    p, c = np.asarray(r.positions, float), np.asarray(r.compliances, float)
    assert p.shape == (n, 2) and np.all(c > 0)
    t = np.stack([p[:, 1], -p[:, 0], np.ones(n)], -1)
    rebuilt = np.einsum("i,ij,ik->jk", c, t, t)  # C = Σ c t tᵀ (Eq. 8)
    assert np.max(np.abs(rebuilt - C)) <= 1e-9 * np.max(np.abs(C)), (rebuilt, C)
    V = ws.vertices
    inside = (PolygonPath(V).contains_points(p, radius=1e-9 * ws.scale)
              | PolygonPath(V[::-1]).contains_points(p, radius=1e-9 * ws.scale))
    assert inside.all(), (p, V)
    return True


def _rates(seed, count):
    """Realized and tried per n and per workspace kind."""
    per_n, per_kind, per_margin = {}, {}, {}
    for kind, n, C, ws, margin, sd in _population(seed, count):
        ok = _realized(C, n, ws, sd)
        for table, key in ((per_n, n), (per_kind, (kind, n >= 6)), (per_margin, (margin, n >= 6))):
            row = table.setdefault(key, [0, 0])
            row[0] += ok
            row[1] += 1
    return per_n, per_kind, per_margin


def test_site_lp_chains_realize_the_moments():
    """The site LP's chains (n ≥ 6) and the completion's (n ≥ 3): weights positive, summing to 1, the
    target's moments to 1e-12; every site inside; the same bits from the same seed."""
    rng = np.random.default_rng(40)
    for _ in range(6):
        C = compliance_near_origin(rng, rng.uniform(0.3, 1.2))
        for kind, V in _shapes(rng):
            f = _limit(V, joint_moments(C), steps=8)
            if f is None:
                continue
            ws = polygon(V * f * 1.05)
            n_ = normalization(C, "compliance")
            p0, ell = np.asarray(n_.centre, float), float(n_.ell)
            sites = moment_sites.candidate_sites(ws)
            assert ws.contains(sites).all()
            A = moment_sites.moment_rows(sites, p0, ell)
            b = moment_sites.target_moments(n_.D, float(n_.c_phi), ell)
            tab = moment_sites.site_lp(A, b)
            if tab is None:
                continue
            for n in (6, 8):
                chains = moment_sites.lp_chains(A, b, tab, n, np.random.default_rng(n), 8)
                again = moment_sites.lp_chains(A, b, tab, n, np.random.default_rng(n), 8)
                assert chains and all(np.array_equal(w1, w2) for (_, w1), (_, w2) in zip(chains, again))
                for idx, w in chains:
                    assert len(set(idx.tolist())) == n and np.all(w > 0)
                    assert np.max(np.abs(np.einsum("ij,j->i", A[:, idx], w) - b)) < 1e-12
            for n in (3, 5):
                for d, w in moment_sites.completion_chains(sites, p0, ell, b, n, ws, np.random.default_rng(n), 8):
                    assert d.shape == (n, 2) and np.all(w > 0) and ws.contains(d + p0).all()
                    x, y = d.T / ell
                    got = [w.sum(), w @ x, w @ y, w @ (x * x), w @ (x * y), w @ (y * y)]
                    assert np.max(np.abs(np.array(got) - b)) < 1e-12


def test_tight_specs_are_realized():
    """A fast subset (10 compliances × three shapes): every n ≥ 6 realized 2 % or more above the limit."""
    _, _, per_margin = _rates(4100, 10)
    for (margin, big), (ok, tried) in per_margin.items():
        if big and margin > 1.0:
            assert ok == tried, per_margin


@pytest.mark.slow
@pytest.mark.timeout(1800)  # 345 specs: ~200 s alone on a 2-core machine, 580 s beside another suite (the 600 s default)
def test_tight_population():
    """115 compliances × three shapes, 310 specs feasible for the independent LP: the rates measured
    (README; n ≥ 6: 137 of 143, the 6 misses all at the limit; n < 6: 135 of 167).  n ≥ 6 is realized in every spec 2 % or more above the LP's limit; at the limit itself
    (within 2^-14 of it) every realization may be degenerate (a box filled by the spread holds its
    joints on two opposite sides: three on one side are collinear), and the measured floor is
    asserted, as are the rates of n < 6 (a site-LP measure has up to six atoms; fewer may not fit)."""
    per_n, per_kind, per_margin = _rates(4200, 115)
    total = sum(r[1] for r in per_n.values())
    assert total >= 300, per_n
    for (margin, big), (ok, tried) in per_margin.items():
        if big and margin > 1.0:
            assert ok == tried, per_margin
    floors = {(1.0, True): 0.85, (1.0, False): 0.55, (1.02, False): 0.8, (1.1, False): 0.9}  # measured 42/48, 36/58, 45/53, 54/56
    for key, floor in floors.items():
        ok, tried = per_margin[key]
        assert ok >= floor * tried, per_margin
