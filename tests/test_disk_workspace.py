"""A chain in a disk decided exactly on the impossible side: every realization's joints have the
compliance centre as their compliance-weighted mean and ℓ as their RMS distance from it, so a disk
of radius below R_min = √(|p₀ − c|² + ℓ²) holds none (options.disk_radius_needed)."""
from __future__ import annotations

import numpy as np
import pytest
from typer.testing import CliRunner

import compliance_synth as cs
from compliance_synth.cli.main import app
from compliance_synth.frames import normalization
from compliance_synth.options import disk_radius_needed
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
