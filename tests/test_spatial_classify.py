"""Spatial behaviours (6×6): the classification O1–O4 of docs/definitions.md, checked against
numpy.linalg and scipy (independent of the engine's portable algebra), and ``csynth classify``."""
from __future__ import annotations

import json
import re
import time
from pathlib import Path

import numpy as np
import pytest

from compliance_synth.service.classify import SIDE_KEYS, TOP_KEYS
from compliance_synth.spatial.classify import classify6
from compliance_synth.spatial.lines import line_elements
from compliance_synth.spatial.target6 import target6
from spatial_cases import np_epsilon, random_rotation

ROOT = Path(__file__).resolve().parents[1]
Q = np.block([[np.zeros((3, 3)), np.eye(3)], [np.eye(3), np.zeros((3, 3))]])
MEASURED = {}  # printed with -s: the populations' worst numbers


# --- independent helpers (numpy) ------------------------------------------------------------------

def np_line(n, r):
    n = n / np.linalg.norm(n)
    return np.concatenate([n, np.cross(r, n)])


def np_rho(K):
    lam = np.linalg.eigvals(K @ Q).real
    return float(np.trace(Q @ K) / np.sum(np.abs(lam)))


def np_ell(K):
    C = np.linalg.inv(K)
    D = C[:3, :3] - C[:3, 3:] @ np.linalg.solve(C[3:, 3:], C[3:, :3])
    return float(np.sqrt(np.trace(D) / np.trace(C[3:, 3:])))


def wrench_motion(R, p):
    P = np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])
    Y = np.zeros((6, 6))
    Y[:3, :3] = Y[3:, 3:] = R
    Y[3:, :3] = P @ R
    return Y


def spring_sum(rng):
    """A random sum of 6..10 line springs (up to two torsional), moved up to 30 ℓ₆ from the
    origin, in units 10^±3 of length and of value."""
    n = int(rng.integers(6, 11))
    W = []
    for i in range(n):
        if i < 2 and rng.random() < 0.5:  # at most two torsional springs: the sum stays positive definite
            u = rng.normal(size=3)
            W.append(np.concatenate([np.zeros(3), u / np.linalg.norm(u)]))
        else:
            W.append(np_line(rng.normal(size=3), rng.normal(size=3)))
    k = 10.0 ** rng.uniform(-1, 1, n)
    K = sum(k[i] * np.outer(W[i], W[i]) for i in range(n))
    p = rng.normal(size=3)
    p *= 30 * np_ell(K) * rng.random() / np.linalg.norm(p)
    Y = wrench_motion(random_rotation(rng), p)
    K = Y @ K @ Y.T
    s, a = 10.0 ** rng.uniform(-3, 3), 10.0 ** rng.uniform(-3, 3)
    d = np.array([1, 1, 1, s, s, s])
    return a * K * d[:, None] * d[None, :]


# --- necessity (O1): spring sums are classified realizable -------------------------------------------

def _necessity(count, seed):
    rng = np.random.default_rng(seed)
    worst_engine = worst_numpy = 0.0
    start = time.perf_counter()
    for _ in range(count):
        K = spring_sum(rng)
        t = target6(K, "stiffness")
        p = classify6(t)["parallel"]
        assert p.realizable, (p.rho, p.rho_tolerance)
        worst_engine = max(worst_engine, abs(p.rho) / p.rho_tolerance)
        worst_numpy = max(worst_numpy, abs(np_rho(K)) / p.rho_tolerance)
    MEASURED[f"necessity {count}"] = (worst_engine, worst_numpy, (time.perf_counter() - start) / count)
    print(f"necessity: {count} spring sums, worst |ρ|/τ_ρ engine {worst_engine:.3g}, numpy {worst_numpy:.3g}, "
          f"{1e3 * (time.perf_counter() - start) / count:.2f} ms each")
    assert worst_numpy <= 1.0


def test_necessity_fast():
    _necessity(500, 1)


@pytest.mark.slow
def test_necessity_population():
    _necessity(10_000, 2)


# --- sufficiency (O1): the construction on trace-zero targets -----------------------------------------

def _trace_zero_target(rng):
    """Half spring sums, half the nearest line-spring target (O2) of a random positive definite K."""
    if rng.random() < 0.5:
        return spring_sum(rng)
    A = rng.normal(size=(6, 6))
    K = A @ A.T + 0.1 * np.eye(6)
    nearest = classify6(target6(K, "stiffness"))["parallel"].nearest
    return K if nearest is None else nearest


def _construction(count, seed):
    rng = np.random.default_rng(seed)
    worst = 0.0
    start = time.perf_counter()
    for _ in range(count):
        K = _trace_zero_target(rng)
        t = target6(K, "stiffness")
        elements, rotations = line_elements(t)
        assert rotations <= 5 and len(elements) <= 6
        K_hat = np.zeros((6, 6))
        for e in elements:
            assert e.value >= 0
            if e.kind == "line":
                w = np_line(np.array(e.axis), np.array(e.point))
            else:
                w = np.concatenate([np.zeros(3), e.axis])
            K_hat += e.value * np.outer(w, w)
        eps = np_epsilon(K, K_hat)
        assert eps <= t.tau, (eps, t.tau)
        worst = max(worst, eps / t.tau)
    MEASURED[f"construction {count}"] = (worst, (time.perf_counter() - start) / count)
    print(f"construction: {count} trace-zero targets, worst ε/τ {worst:.3g}, "
          f"{1e3 * (time.perf_counter() - start) / count:.2f} ms each")


def test_construction_fast():
    _construction(300, 3)


@pytest.mark.slow
def test_construction_population():
    _construction(10_000, 4)


def test_serial_dual_construction():
    """Revolute and prismatic joints from a trace-zero C (O1's dual), recomputed with numpy."""
    rng = np.random.default_rng(5)
    for _ in range(50):
        T = [np.concatenate([np.cross(rng.normal(size=3), u), u]) for u in rng.normal(size=(7, 3))]
        T.append(np.concatenate([rng.normal(size=3), np.zeros(3)]))
        C = sum(10.0 ** rng.uniform(-1, 1) * np.outer(x, x) for x in T)
        t = target6(C, "compliance")
        assert classify6(t)["serial"].realizable
        joints, _ = line_elements(t)
        C_hat = np.zeros((6, 6))
        for j in joints:
            u = np.array(j.axis)
            x = np.concatenate([np.cross(j.point, u), u]) if j.kind == "revolute" else np.concatenate([u, np.zeros(3)])
            C_hat += j.value * np.outer(x, x)
        assert np_epsilon(C, C_hat) <= t.tau


# --- O2: ε_min = |ρ| ----------------------------------------------------------------------------------

def test_epsilon_min_against_a_search():
    """A blind search over six line springs (scipy) never comes closer than |ρ|; the nearest target
    K̂ (O2) is at ε = |ρ| and is realized by the O1 construction."""
    from scipy.optimize import minimize

    rng = np.random.default_rng(6)
    for _ in range(3):
        A = rng.normal(size=(6, 6))
        K = A @ A.T + 0.5 * np.eye(6)
        p = classify6(target6(K, "stiffness"))["parallel"]
        assert abs(p.epsilon_min - abs(np_rho(K))) <= 1e-12

        def eps_of(z):
            z = z.reshape(6, 7)
            K_s = sum(np.exp(r[6]) * np.outer(np_line(r[:3] + 1e-12, r[3:6]), np_line(r[:3] + 1e-12, r[3:6])) for r in z)
            return np_epsilon(K, K_s)

        best = min(minimize(eps_of, rng.normal(size=42), method="Powell", options={"maxfev": 3000}).fun
                   for _ in range(2))
        assert best >= p.epsilon_min - 1e-9, (best, p.epsilon_min)
        assert abs(np_epsilon(K, p.nearest) - p.epsilon_min) <= 1e-9
        t_hat = target6(p.nearest, "stiffness")
        assert classify6(t_hat)["parallel"].realizable
        elements, _ = line_elements(t_hat)
        K_hat = sum(e.value * np.outer(np_line(np.array(e.axis), np.array(e.point)), np_line(np.array(e.axis), np.array(e.point)))
                    if e.kind == "line" else e.value * np.outer(np.r_[0, 0, 0, e.axis], np.r_[0, 0, 0, e.axis])
                    for e in elements)
        assert abs(np_epsilon(K, K_hat) - p.epsilon_min) <= 1e-9
        print(f"ε_min = |ρ| = {p.epsilon_min:.5f}; the search's best {best:.5f}")


# --- O3: j* ------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("r, j", [(0.0, 0), (0.1, 1), (0.15, 1), (0.3, 2), (0.45, 2), (0.6, 3), (0.95, 3)])
@pytest.mark.parametrize("sign", [1, -1])
def test_screws_needed_closed_form(r, j, sign):
    a, b = 4.0, 0.25
    c = sign * r * np.sqrt(a * b)
    I = np.eye(3)
    K = np.block([[a * I, c * I], [c * I, b * I]])
    p = classify6(target6(K, "stiffness"))["parallel"]
    assert p.screws_needed == j
    assert np.allclose(p.eigenvalues, sorted([c + np.sqrt(a * b)] * 3 + [c - np.sqrt(a * b)] * 3, reverse=True))
    assert abs(p.trace_q - 6 * c) <= 1e-15


# --- O4: invariance -----------------------------------------------------------------------------------------

def test_invariant_under_rigid_motions_and_units():
    rng = np.random.default_rng(7)
    for case in range(200):
        A = rng.normal(size=(6, 6))
        K = A @ A.T + 0.3 * np.eye(6)
        if case % 3 == 0:
            K = spring_sum(rng)
        base = classify6(target6(K, "stiffness"))
        Y = wrench_motion(random_rotation(rng), rng.normal(size=3) * 10)
        s, a = 10.0 ** rng.uniform(-3, 3), 10.0 ** rng.uniform(-3, 3)
        d = np.array([1, 1, 1, s, s, s])
        K2 = a * (Y @ K @ Y.T) * d[:, None] * d[None, :]
        moved = classify6(target6(0.5 * (K2 + K2.T), "stiffness"))
        for side in ("parallel", "serial"):
            x, y = base[side], moved[side]
            assert x.realizable == y.realizable and x.screws_needed == y.screws_needed
            assert abs(x.rho - y.rho) <= 1e-9 + x.rho_tolerance + y.rho_tolerance


def test_centre_makes_the_coupling_symmetric():
    rng = np.random.default_rng(8)
    A = rng.normal(size=(6, 6))
    C = A @ A.T + np.eye(6)
    t = target6(C, "compliance")
    p = t.centre
    T = np.eye(6)
    T[:3, 3:] = -np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])
    C0 = T @ C @ T.T
    X = C0[:3, 3:] @ np.linalg.inv(C0[3:, 3:])
    assert np.abs(X - X.T).max() <= 1e-12 * np.abs(X).max()
    D = C[:3, :3] - C[:3, 3:] @ np.linalg.solve(C[3:, 3:], C[3:, :3])
    assert np.allclose(t.D6, D, rtol=1e-12, atol=1e-12 * np.abs(D).max())
    assert abs(t.ell - np_ell(np.linalg.inv(C))) <= 1e-12 * t.ell


def test_declared_rank_and_refusals():
    from compliance_synth.errors import SpecError

    W = np.array([np_line(np.array(n), np.array(r)) for n, r in
                  [([1, 0, 0], [0, 0, 0]), ([0, 1, 0], [0, 0, 1]), ([0, 0, 1], [1, 0, 0])]])
    K = sum(np.outer(w, w) for w in W)
    t = target6(K, "stiffness", rank=3)
    verdict = classify6(t)
    assert t.rank == 3 and verdict["serial"] is None and verdict["parallel"].realizable
    assert verdict["parallel"].screws_needed == 0 and len(line_elements(t)[0]) == 3
    with pytest.raises(SpecError, match="not positive definite"):
        target6(K, "stiffness")
    with pytest.raises(SpecError, match="declared rank 2"):
        target6(K, "stiffness", rank=2)
    bad = np.eye(6)
    bad[0, 1] = 0.5
    with pytest.raises(SpecError, match="not symmetric"):
        target6(bad, "stiffness")


# --- the command line -----------------------------------------------------------------------------------------

def _invoke(args):
    from typer.testing import CliRunner

    from compliance_synth.cli.main import app

    return CliRunner().invoke(app, args)


def documented(text, heading):
    table = text.split(heading, 1)[1].split("| key | type | meaning |", 1)[1].split("\n## ", 1)[0]
    keys = []
    for line in table.splitlines():
        cells = line.split("|")
        if len(cells) > 2 and not set(cells[1].strip()) <= set("- "):
            keys += re.findall(r"`([a-z_]+)`", cells[1])
    return keys


def test_json_keys_are_the_documented_ones():
    text = (ROOT / "docs" / "classify-json.md").read_text(encoding="utf-8")
    assert documented(text, "# `csynth classify --json`") == list(TOP_KEYS)
    assert documented(text, "## The side blocks") == list(SIDE_KEYS)
    for spec in ("docs/spatial/rcc.yaml", "docs/spatial/wrist.yaml", "examples/paper-serial.yaml"):
        res = _invoke(["classify", str(ROOT / spec), "--json"])
        assert res.exit_code == 0, res.output
        doc = json.loads(res.stdout)
        assert list(doc) == list(TOP_KEYS)
        for side in ("parallel", "serial"):
            assert doc[side] is None or list(doc[side]) == list(SIDE_KEYS)
    wrist = json.loads(_invoke(["classify", str(ROOT / "docs/spatial/wrist.yaml"), "--json"]).stdout)
    assert wrist["parallel"]["screws_needed"] == 2 and not wrist["parallel"]["realizable"]


@pytest.mark.parametrize("text, field", [
    ("stiffness: [[1, 2], [3]]\n", "stiffness"),
    ("stiffness: [[1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, 0, 1, 0, 0, 0], [0, 0, 0, 1, 0, 0], "
     "[0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, -1]]\n", "stiffness"),
    ("compliance: [[1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, 0, 1, 0, 0, 0], [0, 0, 0, 1, 0, 0], "
     "[0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 1]]\nrank: 9\n", "rank"),
    ("seed: 3\n", "compliance / stiffness"),
])
def test_bad_specs_exit_2_with_one_line(tmp_path, text, field):
    spec = tmp_path / "bad.yaml"
    spec.write_text(text)
    res = _invoke(["classify", str(spec)])
    assert res.exit_code == 2
    lines = [ln for ln in res.stderr.splitlines() if ln]
    assert len(lines) == 1 and lines[0].startswith(str(spec)) and field in lines[0], res.stderr
    assert "Traceback" not in res.output


def test_human_output_exit_0():
    res = _invoke(["classify", str(ROOT / "docs/spatial/wrist.yaml")])
    assert res.exit_code == 0 and "j* = 2" in res.stdout and "ε_min = 3.000e-01" in res.stdout
