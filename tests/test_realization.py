"""Unit tests of compliance_synth/behaviour/realization.py: the Eq. 25/26 ratios, the least-squares values,
the whitened residual and the degeneracy, on the paper's Section 6 mechanisms, over stacks of
shape ``()``, ``(4,)`` and ``(2, 3)``."""
from __future__ import annotations

import itertools

import numpy as np
import pytest

from compliance_synth.behaviour.duality import PARALLEL
from compliance_synth.behaviour.realization import (PAIRINGS, TRIPLES, co_elements, degeneracy, design_matrix, leverages,
                                                    pairing_terms, sym_unvec, sym_vec, triple_dets, triples, values_and_residual,
                                                    values_by_solve, whitened_deviation, whitened_residual)
from compliance_synth.geometry.screws import twist_from_point, wrench_from_line

from conftest import C_PAPER, K_PAPER

SHAPES = [(), (4,), (2, 3)]
# Sec. 6.1: joints and compliances (exact fractions of 0.0022222, 0.0088889, 0.1667433, 0.0221456, 0.08)
POSITIONS = np.array([[-2, -2], [-0.5, -0.5], [1, -0.5], [1, -52 / 17], [2, -2]])
COMPLIANCES = np.array([1 / 450, 2 / 225, 1088 / 6525, 289 / 13050, 2 / 25])
TWISTS = twist_from_point(POSITIONS)
# Sec. 6.2: spring axes S1: x = 1, S2 = T12 T23, S3: x = 2, S4 = T34 T14, S5 = l5 (S1 ∥ S3; S2, S4, S5
# meet at (0.25, -0.5)), the stiffnesses 4.6666667, 1.6666667, 3.1428571, 6.7460317, 1.7777778
WRENCHES = wrench_from_line([[1, 0], [1, -2], [2, 0], [2, -2], [0, -0.5]],
                            [[0, 1], [1, -2], [0, 1], [7, -6], [1, 0]])
STIFFNESSES = np.array([14 / 3, 5 / 3, 22 / 7, 425 / 63, 16 / 9])


def _stack(a, shape, rng=None):
    """``a`` (n, 3) broadcast to ``shape + (n, 3)``, each element scaled by a random non-zero factor
    (either sign) when ``rng`` is given; also returns the scales ``shape + (n,)``."""
    a = np.broadcast_to(a, shape + np.shape(a))
    if rng is None:
        return a.copy(), np.ones(a.shape[:-1])
    s = rng.uniform(0.3, 3.0, a.shape[:-1]) * rng.choice([-1.0, 1.0], a.shape[:-1])
    return a * s[..., None], s


def test_triples_and_pairings_index_tables():
    assert TRIPLES.tolist() == [list(t) for t in itertools.combinations(range(5), 3)]
    assert triples(3).tolist() == [[0, 1, 2]]
    for n in range(3, 9):
        assert triples(n).shape == (len(list(itertools.combinations(range(n), 3))), 3)
        assert not triples(n).flags.writeable
    assert PAIRINGS.shape == (5, 3, 4)
    for r in range(5):
        splits = set()
        for i, j, p, q in PAIRINGS[r]:
            assert sorted((i, j, p, q)) == [k for k in range(5) if k != r]
            splits.add(frozenset([frozenset((i, j)), frozenset((p, q))]))
        assert len(splits) == 3  # the three distinct ways to split four indices into two pairs


@pytest.mark.parametrize("shape", SHAPES, ids=str)
def test_co_elements_are_the_joins(shape):
    E, _ = _stack(TWISTS, shape, np.random.default_rng(1))
    F = co_elements(E)
    assert F.shape == shape + (5, 5, 3)
    np.testing.assert_array_equal(F, -np.swapaxes(F, -2, -3))
    np.testing.assert_array_equal(np.diagonal(F, axis1=-3, axis2=-2), 0)
    # f_ij is the line through joints i and j (Eq. 13): incident with both
    for i, j in itertools.combinations(range(5), 2):
        for k in (i, j):
            np.testing.assert_allclose(np.einsum("...i,i->...", F[..., i, j, :], TWISTS[k]), 0, atol=1e-14)


@pytest.mark.parametrize("shape", SHAPES, ids=str)
def test_serial_61_ratios_are_the_compliances_in_every_pairing(shape):
    rng = np.random.default_rng(2)
    E, s = _stack(TWISTS, shape, rng)
    m = rng.uniform(0.5, 2.0, shape)
    M = np.asarray(m)[..., None, None] * C_PAPER
    values, f_a, f_b, d_a, d_b = pairing_terms(M, E)
    assert values.shape == shape + (5, 3) and f_a.shape == f_b.shape == shape + (5, 3, 3)
    # v_r at the scale of e_r: a value on e_r = s t_r is c_r / s² (and linear in M)
    on_unit = values * (s ** 2 / np.asarray(m)[..., None])[..., None]
    np.testing.assert_allclose(on_unit, np.broadcast_to(COMPLIANCES[:, None], shape + (5, 3)), rtol=1e-12)
    np.testing.assert_allclose(values, np.einsum("...i,...ij,...j->...", f_a, M[..., None, None, :, :], f_b)
                               / (d_a * d_b), rtol=1e-15)


def test_rounded_J4_breaks_the_equality_of_the_ratios():
    """NOTES.md: J4 = (1, -3.058824) (6 digits) is not realizing: the three Eq. 25 ratios of each joint
    differ beyond rounding, and no values bring the residual near the exact mechanism's."""
    P = POSITIONS.copy()
    P[3, 1] = -3.058824
    E = twist_from_point(P)
    values = pairing_terms(C_PAPER, E)[0]
    spread = np.ptp(values, axis=-1) / np.abs(values).max(axis=-1)
    assert spread.max() > 1e-7
    exact = pairing_terms(C_PAPER, TWISTS)[0]
    assert (np.ptp(exact, axis=-1) / np.abs(exact).max(axis=-1)).max() < 1e-13
    assert whitened_residual(C_PAPER, E, values_by_solve(C_PAPER, E)) > 1e-8
    assert whitened_residual(C_PAPER, TWISTS, COMPLIANCES) < 1e-14


def test_parallel_62_degenerate_pairings_are_the_ones_through_the_concurrency():
    """Sec. 6.2 is singular: for S2, S4, S5 some pairing's co-element is the point where the other two
    axes meet, which lies on e_r (a 0/0 ratio); every other pairing gives the paper's stiffness."""
    values, _, _, d_a, d_b = pairing_terms(K_PAPER, WRENCHES)
    degenerate = np.abs(d_a * d_b) < 1e-12
    assert degenerate.any(axis=-1).tolist() == [False, True, False, True, True]
    good = np.where(degenerate, np.nan, values)
    np.testing.assert_allclose(np.nanmin(good, -1), STIFFNESSES, rtol=1e-12)
    np.testing.assert_allclose(np.nanmax(good, -1), STIFFNESSES, rtol=1e-12)


@pytest.mark.parametrize("shape", SHAPES, ids=str)
@pytest.mark.parametrize("case", ["serial", "parallel"])
def test_values_by_solve_gives_the_paper_values(case, shape):
    rng = np.random.default_rng(3)
    M0, E0, want = (C_PAPER, TWISTS, COMPLIANCES) if case == "serial" else (K_PAPER, WRENCHES, STIFFNESSES)
    E, s = _stack(E0, shape, rng)
    M = np.broadcast_to(M0, shape + (3, 3))
    v = values_by_solve(M, E)
    assert v.shape == shape + (5,)
    np.testing.assert_allclose(v * s ** 2, np.broadcast_to(want, shape + (5,)), rtol=1e-12)
    v2, residual = values_and_residual(M, E)
    np.testing.assert_array_equal(v2, v)
    np.testing.assert_array_equal(residual, whitened_residual(M, E, v))
    assert residual.shape == shape and np.all(residual < 1e-13)
    # a value moved by 1e-6 relative shows in the residual, of the order of its leverage
    bad = v.copy()
    bad[..., 2] *= 1 + 1e-6
    assert np.all(whitened_residual(M, E, bad) > 1e-7)


def test_singular_elements_give_non_finite_values_and_an_infinite_residual():
    E = TWISTS.copy()
    E[1] = E[0]  # two coincident joints: the 6×5 system loses rank
    v, residual = values_and_residual(C_PAPER, E)
    assert not np.all(np.isfinite(v)) or residual > 1e-6
    E[2] = E[0]
    v, residual = values_and_residual(C_PAPER, E)
    assert residual > 1e-6 or np.isinf(residual)


@pytest.mark.parametrize("shape", SHAPES, ids=str)
def test_whitened_deviation_and_leverages(shape):
    E = np.broadcast_to(TWISTS, shape + (5, 3))
    M = np.broadcast_to(C_PAPER, shape + (3, 3))
    v = np.broadcast_to(COMPLIANCES, shape + (5,))
    L = np.linalg.cholesky(C_PAPER)
    U = np.linalg.solve(L, TWISTS.T).T
    S = whitened_deviation(np.broadcast_to(U, shape + (5, 3)), v)
    assert S.shape == shape + (3, 3)
    np.testing.assert_allclose(S, 0, atol=1e-14)
    lev = leverages(M, E, v)
    # v_i t_iᵀ C⁻¹ t_i, computed here with LAPACK; they sum to 3 (the rank) when realized
    want = COMPLIANCES * np.einsum("ki,ij,kj->k", TWISTS, np.linalg.inv(C_PAPER), TWISTS)
    np.testing.assert_allclose(lev, np.broadcast_to(want, shape + (5,)), rtol=1e-12)
    np.testing.assert_allclose(lev.sum(-1), 3, rtol=1e-13)
    assert np.all(lev > 0)


@pytest.mark.parametrize("shape", SHAPES, ids=str)
def test_sym_vec_is_an_isometry_and_the_design_matrix_is_eq_8(shape):
    rng = np.random.default_rng(4)
    X = rng.standard_normal(shape + (3, 3))
    X = X + np.swapaxes(X, -1, -2)
    y = sym_vec(X)
    assert y.shape == shape + (6,)
    np.testing.assert_allclose(np.linalg.norm(y, axis=-1), np.linalg.norm(X, axis=(-2, -1)), rtol=1e-14)
    np.testing.assert_allclose(sym_unvec(y), X, rtol=0, atol=1e-15)
    U = rng.standard_normal(shape + (5, 3))
    v = rng.standard_normal(shape + (5,))
    Phi = design_matrix(U)
    assert Phi.shape == shape + (6, 5)
    np.testing.assert_allclose(np.einsum("...ij,...j->...i", Phi, v),
                               sym_vec(np.einsum("...k,...ki,...kj->...ij", v, U, U)), rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("shape", SHAPES, ids=str)
def test_triple_dets_are_twice_the_triangle_areas(shape):
    rng = np.random.default_rng(6)
    for n in (3, 5, 8):
        P = rng.standard_normal(shape + (n, 2))
        dets = triple_dets(twist_from_point(P))
        t = triples(n)
        a, b, c = P[..., t[:, 0], :], P[..., t[:, 1], :], P[..., t[:, 2], :]
        area2 = np.abs((b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) - (c[..., 0] - a[..., 0]) * (b[..., 1] - a[..., 1]))
        assert dets.shape == shape + (len(t),)
        np.testing.assert_allclose(dets, area2, rtol=1e-12, atol=1e-14)


def test_degeneracy_of_the_paper_mechanisms():
    # Sec. 6.1: the smallest triangle of the joints (twice its area)
    value, k = degeneracy(TWISTS)
    P = POSITIONS
    areas = [abs((P[j, 0] - P[i, 0]) * (P[l, 1] - P[i, 1]) - (P[l, 0] - P[i, 0]) * (P[j, 1] - P[i, 1]))
             for i, j, l in TRIPLES]
    assert int(k) == int(np.argmin(areas)) and value == pytest.approx(min(areas), rel=1e-13)
    # Sec. 6.2: S2, S4, S5 concurrent, the triple (1, 3, 4)
    value, k = degeneracy(np.stack([WRENCHES, WRENCHES[[0, 2, 1, 3, 4]]]))
    assert value.shape == (2,) and np.all(value < 1e-12)
    assert TRIPLES[k[0]].tolist() == [1, 3, 4] and TRIPLES[k[1]].tolist() == [2, 3, 4]
    # a component numerically at infinity: its triples do not count
    E = TWISTS.copy()
    E[3] = [np.inf, 0.0, 1.0]
    value, k = degeneracy(E)
    assert np.isfinite(value) and 3 not in TRIPLES[k]
