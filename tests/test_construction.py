"""Unit tests of compliance_synth/geometry/construction.py: the paper's construction (Secs. 5.1-5.3) on the
Section 6 examples, in the raw frame, over stacks of shape ``()``, ``(4,)`` and ``(2, 3)``.

The construction is homogeneous: every input may carry any non-zero scale and the elements come
out the same up to scale.  The stacks below scale every input of every stack element differently
(both signs), so they check the broadcasting and the scale-free form at once.
"""
from __future__ import annotations

import numpy as np
import pytest

from compliance_synth.geometry.construction import construct, incidence_element, ratio
from compliance_synth.behaviour.duality import PARALLEL, SERIAL
from compliance_synth.behaviour.realization import values_by_solve, whitened_residual
from compliance_synth.geometry.screws import line_from_wrench, point_from_twist, twist_from_point, wrench_from_line

from conftest import C_PAPER, K_PAPER

SHAPES = [(), (4,), (2, 3)]

# Sec. 6.1 (examples/paper-serial.yaml): J1, J5 fixed, l12 through J1 with slope 1, l34: x = 1,
# l23: y = -0.5.  J2, J3, J4 and the construction points of paper/NOTES.md, as exact fractions.
J1, J5 = twist_from_point([-2.0, -2.0]), twist_from_point([2.0, -2.0])
L12 = wrench_from_line([-2.0, -2.0], [1.0, 1.0])
L34 = wrench_from_line([1.0, 0.0], [0.0, 1.0])
L23 = wrench_from_line([0.0, -0.5], [1.0, 0.0])
SERIAL_POSITIONS = [[-2, -2], [-0.5, -0.5], [1, -0.5], [1, -52 / 17], [2, -2]]
SERIAL_COMPLIANCES = [1 / 450, 2 / 225, 1088 / 6525, 289 / 13050, 2 / 25]  # 0.0022222 ... 0.08
SERIAL_POINTS = {"g12": [49 / 33, -52 / 33], "g34": [3, -7 / 3], "g23": [29 / 18, -7 / 3], "p": [5 / 6, -3]}
SERIAL_GAMMA = -0.12  # γ′ with unit screws

# Sec. 6.2 (examples/paper-parallel.yaml): T12, T34, T23, l5: y = -0.5, T14 on x = 1.
T12, T34, T23 = twist_from_point([1.0, -2.0]), twist_from_point([2.0, -2.0]), twist_from_point([2.0, -4.0])
L5 = wrench_from_line([0.0, -0.5], [1.0, 0.0])
X_IS_1 = wrench_from_line([1.0, 0.0], [0.0, 1.0])
PARALLEL_WRENCHES = [[0, 1, 1], [0.4472136, -0.8944272, 0], [0, 1, 2], [0.7592566, -0.6507914, 0.2169305],
                     [1, 0, 0.5]]
PARALLEL_STIFFNESSES = [14 / 3, 5 / 3, 22 / 7, 425 / 63, 16 / 9]  # 4.6666667 ... 1.7777778
T14 = [1, -8 / 7]
PARALLEL_GAMMA = -56 / 9


def _scaled(v, shape, rng):
    """``v`` broadcast to ``shape`` with a random non-zero scale of either sign per stack element."""
    s = rng.uniform(0.2, 5.0, shape) * rng.choice([-1.0, 1.0], shape)
    return np.asarray(s)[..., None] * v, np.asarray(s)


def _same_line(got, want_point, want_direction, atol=1e-12):
    """``got`` (..., 3) is the line through ``want_point`` along ``want_direction`` (up to sign)."""
    got = np.asarray(got, float)
    d = np.asarray(want_direction, float) / np.linalg.norm(want_direction)
    n = got[..., :2] / np.linalg.norm(got[..., :2], axis=-1, keepdims=True)
    np.testing.assert_allclose(np.abs(n[..., 0] * d[1] - n[..., 1] * d[0]), 0, atol=atol)  # parallel
    t = twist_from_point(want_point)
    np.testing.assert_allclose(np.einsum("...i,i->...", got, t) / np.linalg.norm(got[..., :2], axis=-1), 0,
                               atol=atol)  # incident


@pytest.mark.parametrize("shape", SHAPES, ids=str)
def test_serial_61_elements_and_points(shape):
    rng = np.random.default_rng(61)
    m = rng.uniform(0.5, 2.0, shape)
    M = np.asarray(m)[..., None, None] * C_PAPER
    (f12, _), (f34, _), (e5, s5), (f23, s23), (h, _) = (_scaled(v, shape, rng) for v in (L12, L34, J5, L23, J1))
    E, items = construct(M, f12, f34, e5, f23, h=h)
    assert E.shape == shape + (5, 3)
    np.testing.assert_allclose(point_from_twist(E), np.broadcast_to(SERIAL_POSITIONS, shape + (5, 2)),
                               rtol=0, atol=1e-14)
    for key, want in SERIAL_POINTS.items():
        np.testing.assert_allclose(point_from_twist(items[key]), np.broadcast_to(want, shape + (2,)),
                                   rtol=0, atol=1e-14)
    # γ′ is scale-free in f12, f34 and linear in M, f23 and 1 / e5 (Eq. 58 as in NOTES.md)
    np.testing.assert_allclose(items["gamma"], SERIAL_GAMMA * m * s23 / s5, rtol=1e-13)
    # l14 = P × J1 is the line J1 J4 and carries P
    _same_line(items["f14"], [-2, -2], [3, -52 / 17 + 2])
    _same_line(items["f14"], SERIAL_POINTS["p"], [3, -52 / 17 + 2])
    # the elements realize C with the paper's compliances (Eq. 8)
    U = SERIAL.unit(E)
    np.testing.assert_allclose(values_by_solve(M, U) / np.asarray(m)[..., None],
                               np.broadcast_to(SERIAL_COMPLIANCES, shape + (5,)), rtol=1e-12)


@pytest.mark.parametrize("shape", SHAPES, ids=str)
def test_parallel_62_elements_and_points(shape):
    rng = np.random.default_rng(62)
    (f12, _), (f34, _), (e5, s5), (f23, s23), (h, _) = (_scaled(v, shape, rng) for v in (T12, T34, L5, T23, X_IS_1))
    E, items = construct(K_PAPER, f12, f34, e5, f23, h=h)
    assert E.shape == shape + (5, 3)
    U = PARALLEL.unit(E)
    U = U * np.sign(np.einsum("...ki,ki->...k", U, PARALLEL_WRENCHES))[..., None]
    np.testing.assert_allclose(U, np.broadcast_to(PARALLEL_WRENCHES, shape + (5, 3)), rtol=0, atol=5e-8)
    np.testing.assert_allclose(point_from_twist(items["f14"]), np.broadcast_to(T14, shape + (2,)),
                               rtol=0, atol=1e-14)
    np.testing.assert_allclose(items["gamma"], PARALLEL_GAMMA * s23 / s5, rtol=1e-13)
    # l_t = K T23 − γ′ l5 passes through T14, and S1 = T12 T14 is the vertical x = 1
    _same_line(items["p"], T14, line_from_wrench(items["p"].reshape(-1, 3)[0])[1])
    _same_line(E[..., 0, :], [1, 0], [0, 1])
    # a singular configuration (NOTES.md), yet its 6×5 system gives the paper's stiffnesses
    np.testing.assert_allclose(values_by_solve(np.broadcast_to(K_PAPER, shape + (3, 3)), U),
                               np.broadcast_to(PARALLEL_STIFFNESSES, shape + (5,)), rtol=1e-12)


def test_ratio_and_incidence_element_alone():
    assert ratio(C_PAPER, L12, L34, J5, L23) == pytest.approx(SERIAL_GAMMA, rel=1e-14)
    p = incidence_element(C_PAPER, L23, J5, np.float64(SERIAL_GAMMA))
    np.testing.assert_allclose(point_from_twist(p), SERIAL_POINTS["p"], rtol=0, atol=1e-14)
    np.testing.assert_allclose(p, C_PAPER @ L23 - SERIAL_GAMMA * J5, rtol=0, atol=1e-15)
    # a co-element through e5 makes the ratio singular: inf or NaN, never an exception
    through_j5 = wrench_from_line([2.0, -2.0], [1.0, 0.0])
    assert not np.isfinite(ratio(C_PAPER, through_j5, L34, J5, L23))


@pytest.mark.parametrize("shape", SHAPES, ids=str)
def test_given_f14_is_the_same_as_its_defining_element(shape):
    """Sec. 5.3: with J1 fixed, ``h = J1``; giving l14 = J1 J4 itself yields the same mechanism."""
    l14 = np.cross(J1, twist_from_point(SERIAL_POSITIONS[3]))
    b = lambda v: np.broadcast_to(v, shape + (3,))  # noqa: E731
    E_h, items_h = construct(C_PAPER, b(L12), b(L34), b(J5), b(L23), h=b(J1))
    E_f, items_f = construct(C_PAPER, b(L12), b(L34), b(J5), b(L23), f14=b(l14))
    np.testing.assert_allclose(point_from_twist(E_f), point_from_twist(E_h), rtol=0, atol=1e-14)
    np.testing.assert_array_equal(items_f["f14"], b(l14))
    for key in ("f12", "f34", "f23", "g12", "g34", "g23", "p", "gamma"):
        np.testing.assert_array_equal(items_f[key], items_h[key])
    np.testing.assert_allclose(items_h["g12"], b(C_PAPER @ L12), rtol=1e-15, atol=0)


@pytest.mark.parametrize("kind, M", [(SERIAL, C_PAPER), (PARALLEL, K_PAPER)], ids=["serial", "parallel"])
def test_any_choices_give_a_realizing_incident_mechanism(kind, M):
    """Eqs. 58/64: whatever the choices, the five elements decompose M exactly (values of any sign),
    each element lies on its two co-elements, and p lies on f14."""
    rng = np.random.default_rng(5)
    shape = (2, 3)
    f12, f34, f23 = (kind.random_co_elements(rng, shape) for _ in range(3))
    e5, h = kind.random_elements(rng, shape), kind.random_elements(rng, shape)
    E, items = construct(M, f12, f34, e5, f23, h=h)
    co = {1: (f12, items["f14"]), 2: (f12, f23), 3: (f23, f34), 4: (f34, items["f14"])}
    unit = lambda a: a / np.linalg.norm(a, axis=-1, keepdims=True)  # noqa: E731
    for i, (fa, fb) in co.items():
        for f in (fa, fb):
            np.testing.assert_allclose(np.einsum("...i,...i->...", unit(f), unit(E[..., i - 1, :])), 0, atol=1e-13)
    np.testing.assert_allclose(np.einsum("...i,...i->...", unit(items["p"]), unit(items["f14"])), 0, atol=1e-13)
    np.testing.assert_array_equal(E[..., 4, :], e5)
    Ms = np.broadcast_to(M, shape + (3, 3))
    v = values_by_solve(Ms, unit(E))
    assert np.all(whitened_residual(Ms, unit(E), v) < 1e-9)
