"""O3 on seeded targets beyond its closed-form family: j* (the fewest screw springs, or helical
joints, among six) as csynth classifies it agrees with an oracle recomputed here with numpy (the
eigenvalues of KQ and O3's rule), csynth realizes the target with exactly j* screw elements
(ε ≤ τ recomputed from the result's numbers with numpy), and with j* − 1 allowed it exits 3 with
O2's certificate; invariant under rigid motions and units.  Through the Python API on 6×6 targets."""
from __future__ import annotations

import numpy as np
import pytest

import compliance_synth as cs
from compliance_synth.spatial.classify import classify6
from compliance_synth.spatial.target6 import target6

Q = np.block([[np.zeros((3, 3)), np.eye(3)], [np.eye(3), np.zeros((3, 3))]])
U = 2.0 ** -53


def _skew(p):
    return np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])


def _moved(K, R, p, s):
    """K in a frame rotated by R, its origin moved by p, lengths ×s (K's wrench/twist blocks scaled)."""
    T = np.block([[R, np.zeros((3, 3))], [np.zeros((3, 3)), R]]) @ np.block([[np.eye(3), -_skew(p)],
                                                                                [np.zeros((3, 3)), np.eye(3)]])
    K = T.T @ K @ T
    S = np.diag([1, 1, 1, s, s, s])  # moments ×s: K_ff ×1, K_fω ×s, K_ωω ×s² (force units unchanged)
    K = S @ K @ S
    return 0.5 * (K + K.T)


def _rotation(rng):
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def _target(rng, kind):
    """A positive definite stiffness: a generic one, or a coupled [[aI, cI], [cI, bI]] (r = |c|/√(ab)
    in (0, 0.95)) perturbed, in a random frame (up to 20 ℓ₆ out) and units 10^±2."""
    if kind == "generic":
        A = rng.normal(size=(6, 6))
        K = A @ A.T + 0.3 * np.eye(6)
    else:
        a, b = np.exp(rng.uniform(-1, 1, 2))
        c = rng.choice([-1, 1]) * rng.uniform(0.05, 0.95) * np.sqrt(a * b)
        B = rng.normal(size=(6, 6)) * 0.05
        K = np.block([[a * np.eye(3), c * np.eye(3)], [c * np.eye(3), b * np.eye(3)]]) + B @ B.T
    return _moved(K, _rotation(rng), rng.uniform(-20, 20, 3) * 0.3, 10.0 ** rng.uniform(-2, 2))


def oracle_screws(K):
    """j* by O3 from numpy's eigenvalues of KQ: 0 when tr(QK) vanishes within the tolerance, else
    the fewest j with σ ≤ λ₁ + … + λⱼ (σ > 0; mirrored for σ < 0)."""
    lam = np.sort(np.linalg.eigvals(K @ Q).real)[::-1]
    sigma = np.trace(Q @ K)
    rho = sigma / np.sum(np.abs(lam))
    t = target6(K, "stiffness")
    if abs(rho) <= 100 * U * t.gamma:
        return 0
    parts = np.cumsum(lam if sigma > 0 else -lam[::-1])
    return int(np.argmax(abs(sigma) <= parts * (1 + 1e-12)) + 1)


def _screw(axis, point, pitch, line_first):
    """A spring's wrench [n; r × n + h n] (line_first) or a joint's twist [r × u + h u; u]."""
    a, r = np.asarray(axis, float), np.asarray(point, float)
    head, tail = a, np.cross(r, a) + pitch * a
    return np.concatenate([head, tail]) if line_first else np.concatenate([tail, head])


def _epsilon(M, result):
    """ε of a result recomputed with numpy from its arrays (torsional/prismatic rows: no point)."""
    parallel = result.kind == "parallel"
    X = []
    for axis, point, pitch, kind in zip(result.axes, result.points, result.pitches, result.types):
        if kind in ("torsional", "prismatic"):
            X.append(np.concatenate([np.zeros(3), axis]) if parallel else np.concatenate([axis, np.zeros(3)]))
        else:
            X.append(_screw(axis, point, pitch, parallel))
    X = np.array(X)
    M_hat = (X.T * result.values) @ X
    Li = np.linalg.inv(np.linalg.cholesky(M))
    E = Li @ (M_hat - M) @ Li.T
    gamma = np.linalg.norm(np.abs(Li) @ np.abs(M) @ np.abs(Li).T, 2)
    return float(np.linalg.norm(0.5 * (E + E.T), 2)), max(1e-9, 100 * U * gamma)


def _population(seed, count):
    rng = np.random.default_rng(seed)
    return [_target(rng, "generic" if i % 3 == 0 else "coupled") for i in range(count)]


def test_oracle_control():
    """Control: the oracle gives the closed form's j* (r = 0.3 needs 2) and 0 for a line-spring sum."""
    I = np.eye(3)
    assert oracle_screws(np.block([[4 * I, 0.3 * I], [0.3 * I, 0.25 * I]])) == 2
    rng = np.random.default_rng(1)
    W = [np.concatenate([n, np.cross(rng.normal(size=3), n)]) for n in rng.normal(size=(7, 3))]
    assert oracle_screws(sum(np.outer(w, w) for w in W)) == 0


@pytest.mark.parametrize("seed", range(4))
def test_screws_needed_agrees_with_the_oracle_and_is_realized(seed):
    counts = {0: 0, 1: 0, 2: 0, 3: 0}
    for i, K in enumerate(_population(100 + seed, 12)):
        j = oracle_screws(K)
        counts[j] += 1
        assert classify6(target6(K, "stiffness"))["parallel"].screws_needed == j, i
        r = cs.synthesize_parallel(K, types=["S"] * j + ["L"] * (6 - j), seed=i)
        epsilon, tau = _epsilon(K, r)
        assert epsilon <= tau and r.types.count("screw") == j and (r.stiffnesses > 0).all(), (i, epsilon, tau)
        if j >= 1:
            with pytest.raises(cs.NoMechanismError, match=rf"needs {j} screw spring"):
                cs.synthesize_parallel(K, types=["S"] * (j - 1) + ["L"] * (7 - j), seed=i)
    assert counts[2] + counts[3] >= 2, counts  # the population reaches beyond one screw spring


@pytest.mark.parametrize("seed", range(2))
def test_the_serial_dual_with_helical_joints(seed):
    for i, K in enumerate(_population(200 + seed, 6)):
        C = np.linalg.inv(K)
        C = 0.5 * (C + C.T)
        j = classify6(target6(C, "compliance"))["serial"].screws_needed
        assert j == oracle_screws(C)  # O3 on C (CQ), the dual of KQ
        r = cs.synthesize_serial(C, types=["H"] * j + ["R"] * (6 - j), seed=i)
        epsilon, tau = _epsilon(C, r)
        assert epsilon <= tau and r.types.count("helical") == j, (i, epsilon, tau)


def test_screws_needed_is_invariant_under_rigid_motions_and_units():
    rng = np.random.default_rng(9)
    for K in _population(300, 10):
        j = classify6(target6(K, "stiffness"))["parallel"].screws_needed
        for _ in range(3):
            moved = _moved(K, _rotation(rng), rng.uniform(-5, 5, 3), 10.0 ** rng.uniform(-3, 3))
            assert classify6(target6(moved, "stiffness"))["parallel"].screws_needed == j
