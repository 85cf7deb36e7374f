"""A chain in a disk decided exactly on the impossible side: every realization's joints have the
compliance centre as their compliance-weighted mean and ℓ as their RMS distance from it, so a disk
of radius below R_min = √(|p₀ − c|² + ℓ²) holds none (options.disk_radius_needed)."""
from __future__ import annotations

import numpy as np
import pytest
from typer.testing import CliRunner

import compliance_synth as cs
from compliance_synth.cli.main import app
from compliance_synth.behaviour.frames import normalization
from compliance_synth.design.options import disk_radius_needed
from compliance_synth.verification import verify
from population import compliance_with


def _target(rng):
    C, _, _ = compliance_with(rng, 10 ** rng.uniform(0, 3), rng.uniform(0, 3), 10 ** rng.uniform(-2, 2),
                              10 ** rng.uniform(-2, 2))
    n = normalization(C, "compliance")
    return C, np.asarray(n.centre, float), float(n.ell)


def test_the_identity_holds_for_every_realization():
    """Σ cᵢ |pᵢ − c|² / Σ cᵢ = R_min(c)² for realizations of 3 to 8 joints and any point c (rel 1e-9)."""
    rng = np.random.default_rng(30)
    for n in range(3, 9):
        for _ in range(10):
            C, p0, ell = _target(rng)
            r = cs.synthesize_serial(C, components=n, seed=int(rng.integers(1000)))
            c = p0 + ell * rng.normal(size=2)
            d2 = np.sum((r.positions - c) ** 2, axis=-1)
            mean = float(np.sum(r.compliances * d2) / np.sum(r.compliances))
            assert mean == pytest.approx(disk_radius_needed(p0, ell, c) ** 2, rel=1e-9)
            assert np.max(np.sqrt(d2)) >= disk_radius_needed(p0, ell, c) * (1 - 1e-12)


@pytest.mark.parametrize("offset", [0.0, 0.8])
def test_a_disk_below_r_min_is_impossible_with_r_min_in_the_message(offset):
    rng = np.random.default_rng(31 + int(10 * offset))
    for n in range(3, 9):
        for ratio in np.linspace(0.90, 0.995, 4):
            C, p0, ell = _target(rng)
            c = p0 + offset * ell * np.array([0.6, 0.8])
            need = disk_radius_needed(p0, ell, c)
            ws = {"disk": {"centre": c.tolist(), "radius": float(ratio * need)}}
            with pytest.raises(cs.NoMechanismError) as info:
                cs.synthesize_serial(C, components=n, workspace=ws, seed=0)
            text = str(info.value)
            assert text.startswith("workspace: impossible: no serial chain fits this disk"), text
            assert f"R_min = √(|p₀ − c|² + ℓ²) = {need:.6g}" in text and f"enlarge it to at least {need:.6g}" in text


def test_the_cli_tells_impossible_from_not_found(tmp_path):
    """Exit 3 below R_min, "impossible"; above it a chain without fixed joints is realized (built on
    the circle of radius R_min when the sampler misses, even with samples: 1); with a fixed joint the
    test is necessary only, and a miss says "not found, not shown impossible"."""
    C = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 2.0]]  # centre (0, 0), ℓ = 1
    (tmp_path / "small.yaml").write_text(f"compliance: {C}\nworkspace: {{disk: {{centre: [0, 0], radius: 0.99}}}}\n")
    res = CliRunner().invoke(app, ["serial", str(tmp_path / "small.yaml"), "-o", str(tmp_path / "m.yaml"), "--no-svg"])
    assert res.exit_code == 3 and "impossible" in res.stderr and "R_min = √(|p₀ − c|² + ℓ²) = 1 [1 ℓ]" in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1 and not (tmp_path / "m.yaml").exists()
    (tmp_path / "tight.yaml").write_text(f"compliance: {C}\nsamples: 1\n"
                                         "workspace: {disk: {centre: [0, 0], radius: 1.0001}}\n")
    res = CliRunner().invoke(app, ["serial", str(tmp_path / "tight.yaml"), "-o", str(tmp_path / "m.yaml"), "--no-svg"])
    assert res.exit_code == 0, res.stderr
    joints = cs.load_mechanism(tmp_path / "m.yaml").geometry
    assert np.all(np.sum(np.asarray(joints) ** 2, axis=-1) <= 1.0001 ** 2)
    (tmp_path / "fixed.yaml").write_text(f"compliance: {C}\nsamples: 1\nfixed: {{J1: [0.5, 0.0]}}\n"
                                         "workspace: {disk: {centre: [0, 0], radius: 1.0001}}\n")
    res = CliRunner().invoke(app, ["serial", str(tmp_path / "fixed.yaml"), "-o", str(tmp_path / "f.yaml"), "--no-svg"])
    assert res.exit_code == 3 and "impossible: no serial chain" not in res.stderr, res.stderr
    assert "R_min = 1 (necessary; with fixed joints not sufficient): not found, not shown impossible" in res.stderr


def _disk_population(seed, ns, ratios, count):
    """``(C, n, disk centre, R)`` with R = ratio · R_min, the centre at 0 or 0.8 ℓ from p₀."""
    rng = np.random.default_rng(seed)
    for n in ns:
        for offset in (0.0, 0.8):
            for ratio in ratios:
                for _ in range(count):
                    C, p0, ell = _target(rng)
                    a = rng.normal(size=2)
                    c = p0 + offset * ell * a / np.linalg.norm(a)
                    yield C, n, c, float(ratio * disk_radius_needed(p0, ell, c)), int(rng.integers(1 << 16))


def _realized_inside(C, n, c, R, seed):
    """Synthesized in the disk, every joint inside as returned, verified from the numbers."""
    r = cs.synthesize_serial(C, components=n, workspace={"disk": {"centre": c.tolist(), "radius": R}}, seed=seed)
    p, v = np.asarray(r.positions, float), np.asarray(r.compliances, float)
    assert np.all(np.sum((p - c) ** 2, axis=-1) <= R * R) and np.all(v > 0)
    rep = verify("serial", C, "compliance", p, values=v)
    assert rep["realized"], rep


def test_circle_chains_realize_the_target_on_the_circle():
    """Every chain built: positive weights summing to 1, mean p₀, covariance R₉₀DR₉₀ᵀ/c_φ (to 1e-13),
    joints on the circle of radius R_min (six: one inside, the rest within the given radius); the
    same bits from the same seed."""
    from compliance_synth.geometry.circle import circle_chains

    rng = np.random.default_rng(32)
    for n in range(3, 9):
        for _ in range(5):
            C, p0, ell = _target(rng)
            nz = normalization(C, "compliance")
            c = p0 + ell * rng.normal(size=2)
            need = disk_radius_needed(p0, ell, c)
            d, u, w, rho = circle_chains(p0, nz.D, float(nz.c_phi), c, n, np.random.default_rng(n), 64, 1.01 * need)
            d2, *_ = circle_chains(p0, nz.D, float(nz.c_phi), c, n, np.random.default_rng(n), 64, 1.01 * need)
            assert np.array_equal(d, d2) and rho == pytest.approx(need, rel=1e-14)
            assert np.all(w > 0) and np.allclose(w.sum(-1), 1.0, rtol=0, atol=1e-14)
            assert np.allclose(np.einsum("cn,cni->ci", w, d) / ell, 0.0, rtol=0, atol=1e-13)
            S = np.array([[nz.D[1, 1], -nz.D[0, 1]], [-nz.D[1, 0], nz.D[0, 0]]]) / float(nz.c_phi)
            assert np.allclose(np.einsum("cn,cni,cnj->cij", w, d, d) / ell ** 2, S / ell ** 2, rtol=0, atol=1e-13)
            r = np.sqrt(np.sum(u * u, axis=-1))
            if n == 6:
                assert np.all(r[:, 0] < 0.9) and np.all(r[:, 1:] <= 1.01 * (1 + 1e-15))
            else:
                assert np.allclose(r, 1.0, rtol=0, atol=1e-15)


def test_a_feasible_disk_is_realized():
    """R ≥ R_min and no fixed joints: a chain in the disk (n = 3..8, tight disks, the sampler's misses
    built on the circle of radius R_min)."""
    for spec in _disk_population(33, range(3, 9), (1.01, 1.03), 1):
        _realized_inside(*spec)


@pytest.mark.slow
def test_a_feasible_disk_is_realized_population():
    """480 seeded specs (n = 3..8, δ ∈ {0, 0.8}, R/R_min ∈ {1.01, 1.03, 1.10, 1.25}, ten each): all
    realized inside, verified from their numbers."""
    for spec in _disk_population(34, range(3, 9), (1.01, 1.03, 1.10, 1.25), 10):
        _realized_inside(*spec)


def test_the_circle_is_not_built_when_the_rounds_find_a_chain(monkeypatch):
    """A roomy disk the seeded rounds fill: the construction never runs (their outputs unchanged)."""
    from compliance_synth.synthesis import choice

    def refuse(*args, **kwargs):
        raise AssertionError("built on the circle")

    monkeypatch.setattr(choice, "on_circle", refuse)
    for C, n, c, R, seed in _disk_population(35, (3, 5, 8), (2.0,), 1):
        cs.synthesize_serial(C, components=n, workspace={"disk": {"centre": c.tolist(), "radius": R}}, seed=seed)
