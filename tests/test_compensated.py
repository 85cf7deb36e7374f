"""The error-free product (``compensated``) and what it buys the normalization (``frames``):
the translational compliance D of a behaviour far from the origin as accurate as the floats allow,
checked against exact rational arithmetic."""
from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from compliance_synth.numerics.compensated import two_product
from compliance_synth.behaviour.frames import normalization

U = 2.0 ** -53


def _wide(rng, n):
    """Floats of both signs over 1e-100..1e100: products, and their roundoff, stay normal floats
    (the range ``compensated`` is exact in; csynth's normalization works in units near 1)."""
    return rng.choice([-1.0, 1.0], n) * 10.0 ** rng.uniform(-100, 100, n) * rng.uniform(1, 2, n)


def test_two_product_is_exact():
    rng = np.random.default_rng(1)
    a, b = _wide(rng, 4000), _wide(rng, 4000)
    p, e = two_product(a, b)
    for i in range(a.size):
        assert Fraction(p[i]) + Fraction(e[i]) == Fraction(a[i]) * Fraction(b[i]), i
        assert p[i] == a[i] * b[i]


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
