"""Error-free transformations (``compensated``) and what they buy the normalization (``frames``):
D, c_φ and the centre of a behaviour far from the origin as accurate as the floats allow, checked
against exact rational arithmetic."""
from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest

from compliance_synth.compensated import accurate_sum, two_product, two_sum
from compliance_synth.frames import normalization

U = 2.0 ** -53


def _wide(rng, n):
    """Floats of both signs over 1e-100..1e100: products, and their roundoff, stay normal floats
    (the range ``compensated`` is exact in; csynth's normalization works in units near 1)."""
    return rng.choice([-1.0, 1.0], n) * 10.0 ** rng.uniform(-100, 100, n) * rng.uniform(1, 2, n)


def test_two_sum_and_two_product_are_exact():
    rng = np.random.default_rng(1)
    a, b = _wide(rng, 4000), _wide(rng, 4000)
    b[:2000] = -a[:2000] * (1 + rng.uniform(-1e-9, 1e-9, 2000))  # heavy cancellation
    s, e = two_sum(a, b)
    p, f = two_product(a, b)
    for i in range(a.size):
        A, B = Fraction(a[i]), Fraction(b[i])
        assert Fraction(s[i]) + Fraction(e[i]) == A + B, i
        assert Fraction(p[i]) + Fraction(f[i]) == A * B, i
        assert s[i] == a[i] + b[i] and p[i] == a[i] * b[i]


def test_accurate_sum_is_as_if_in_twice_the_precision():
    # Sums cancelling by 10 orders: the plain sum loses most digits, Sum2 stays within 2 u of
    # the correctly rounded sum (math.fsum).
    rng = np.random.default_rng(2)
    for _ in range(300):
        big = rng.normal(size=3) * 1e10
        parts = [big[0], big[1], big[2], -big[0], -(big[1] + big[2]), rng.normal()]
        exact = math.fsum(parts)
        got = float(accurate_sum([np.float64(x) for x in parts]))
        assert abs(got - exact) <= 2 * U * abs(exact), (got, exact)


def _exact(x):
    return Fraction(float(x))


def _far_compliance(rng, kappa, distance):
    """A compliance with intrinsic condition number κ (ℓ = 1) and its centre ``distance`` ℓ from
    the origin: [[A, b], [bᵀ, c]] with A = D + b bᵀ / c, entries rounded to floats."""
    th = rng.uniform(0, np.pi)
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    D = R @ np.diag([1.0, 1.0 / kappa]) @ R.T
    c = 10 ** rng.uniform(-1, 1)
    phi = rng.uniform(0, 2 * np.pi)
    centre = distance * np.sqrt(np.trace(D) / c) * np.array([np.cos(phi), np.sin(phi)])
    b = c * np.array([centre[1], -centre[0]])  # r_c = S b / c
    C = np.empty((3, 3))
    C[:2, :2] = D + np.outer(b, b) / c
    C[:2, 2] = C[2, :2] = b
    C[2, 2] = c
    return 0.5 * (C + C.T)


@pytest.mark.parametrize("kappa, distance", [(1e2, 30.0), (1e6, 5.0), (1e6, 30.0), (1e8, 10.0)])
def test_translational_compliance_at_a_far_centre_is_exact_to_roundoff(kappa, distance):
    # D = A − b bᵀ / c (Eq. 27) in floats loses about log10(κ (d/ℓ)²) digits; compensated, it is
    # within a few units of roundoff of the exact value for the given floats.
    rng = np.random.default_rng(int(kappa) + int(distance))
    for _ in range(20):
        C = _far_compliance(rng, kappa, distance)
        n = normalization(C, "compliance")
        F = [[_exact(C[i, j]) for j in range(3)] for i in range(3)]
        exact = [[F[i][j] - F[i][2] * F[j][2] / F[2][2] for j in range(2)] for i in range(2)]
        scale = max(abs(float(exact[i][j])) for i in range(2) for j in range(2))
        err = max(abs(float(Fraction(n.D[i, j]) - exact[i][j])) for i in range(2) for j in range(2))
        assert err <= 8 * U * scale, err / scale
        plain = C[:2, :2] - np.outer(C[:2, 2], C[:2, 2]) / C[2, 2]
        assert np.allclose(n.D, plain, rtol=0, atol=1e-6 * scale)  # the same quantity


@pytest.mark.parametrize("kappa, distance", [(1e6, 30.0), (1e9, 5.0), (9e9, 3.0)])
def test_stiffness_centre_and_rotational_compliance_at_a_far_centre(kappa, distance):
    # K given: c_φ = 1 / (k33 − vᵀ D_K⁻¹ v) (Eq. 60).  The solve D_K⁻¹ v is off by κ u relative; refined
    # once with a compensated residual, and with the Schur complement summed compensated, c_φ and
    # the centre match the exact values of the given floats to near roundoff (before: 2 % off
    # for κ ≈ 1e10 a few ℓ from the origin).
    rng = np.random.default_rng(int(kappa) % 1000 + int(distance))
    for _ in range(10):
        C = _far_compliance(rng, kappa, distance)
        K = np.linalg.inv(C)
        K = 0.5 * (K + K.T)
        n = normalization(K, "stiffness")
        F = [[_exact(K[i, j]) for j in range(3)] for i in range(3)]
        det = F[0][0] * F[1][1] - F[0][1] * F[1][0]
        inv = [[F[1][1] / det, -F[0][1] / det], [-F[1][0] / det, F[0][0] / det]]
        x = [inv[i][0] * F[0][2] + inv[i][1] * F[1][2] for i in range(2)]
        schur = F[2][2] - (F[0][2] * x[0] + F[1][2] * x[1])
        c_phi = 1 / schur
        assert abs(float((Fraction(n.c_phi) - c_phi) / c_phi)) <= 1e-9, float(n.c_phi / c_phi - 1)
        centre = (x[1], -x[0])  # −S D_K⁻¹ v
        ell = math.sqrt(float((inv[0][0] + inv[1][1]) / schur))
        for got, want in zip(n.centre, centre):
            assert abs(float(Fraction(got) - want)) <= 1e-9 * ell
