"""Unit tests of compliance_synth/synthesis/sampler.py: the orthonormalization, the tight-frame candidates
(free and with fixed components), the spread score and the construction completion, with the
paper's Section 6 numbers.  The sampler's arrays are ``(S, N, ...)`` (specs × candidates): the stack
shapes ``()``, ``(4,)``, ``(2, 3)`` are ``(S, N) = (1, 1), (4, 1), (2, 3)`` there."""
from __future__ import annotations

import numpy as np
import pytest

from compliance_synth.behaviour.duality import PARALLEL, SERIAL
from compliance_synth.behaviour.frames import normalization
from compliance_synth.behaviour.realization import triple_dets, values_by_solve
from compliance_synth.synthesis.sampler import completion_candidates, free_candidates, orthonormal_columns, score
from compliance_synth.geometry.screws import point_from_twist, twist_from_point, wrench_from_line

from conftest import C_PAPER, K_PAPER

SHAPES = [(), (4,), (2, 3)]
SN = [(1, 1), (4, 1), (2, 3)]
POSITIONS = np.array([[-2, -2], [-0.5, -0.5], [1, -0.5], [1, -52 / 17], [2, -2]])
COMPLIANCES = np.array([1 / 450, 2 / 225, 1088 / 6525, 289 / 13050, 2 / 25])
TWISTS = twist_from_point(POSITIONS)
WRENCHES = wrench_from_line([[1, 0], [1, -2], [2, 0], [2, -2], [0, -0.5]], [[0, 1], [1, -2], [0, 1], [7, -6], [1, 0]])
STIFFNESSES = np.array([14 / 3, 5 / 3, 22 / 7, 425 / 63, 16 / 9])


@pytest.mark.parametrize("shape", SHAPES, ids=str)
@pytest.mark.parametrize("m", [3, 5, 8])
def test_orthonormal_columns(shape, m):
    rng = np.random.default_rng(m)
    G = rng.standard_normal(shape + (m, 3))
    G[..., 2] = G[..., 1] + 1e-6 * G[..., 2]  # condition ~1e6: one Cholesky QR pass would leave ~1e-4
    Q = orthonormal_columns(G)
    assert Q.shape == G.shape
    np.testing.assert_allclose(np.swapaxes(Q, -1, -2) @ Q, np.broadcast_to(np.eye(3), shape + (3, 3)), atol=1e-13)
    # the same column spaces, in order: Qᵀ G is upper triangular with a positive diagonal
    R = np.swapaxes(Q, -1, -2) @ G
    np.testing.assert_allclose(np.tril(R, -1), 0, atol=1e-12)
    assert np.all(np.diagonal(R, axis1=-2, axis2=-1) > 0)


def _whitened(kind, M):
    n = normalization(M, kind.form)
    return n, kind.element_map(n)


@pytest.mark.parametrize("S, N", SN)
@pytest.mark.parametrize("k", [0, 1, 2])
@pytest.mark.parametrize("kind", [SERIAL, PARALLEL], ids=["serial", "parallel"])
def test_free_candidates_realize_the_target_with_positive_values(kind, k, S, N):
    """Every draw with ≥ 3 free elements is admissible (Propositions 1/2), fixed ones untouched."""
    rng = np.random.default_rng([k, S, N])
    M = C_PAPER if kind is SERIAL else K_PAPER
    elements = TWISTS if kind is SERIAL else WRENCHES
    n, A = _whitened(kind, M)
    M_w = np.broadcast_to(n.whitened, (S, 3, 3))
    fixed_w = np.broadcast_to((elements[[0, 4][:k]] @ A.T), (S, k, 3))
    E, v = free_candidates(M_w, fixed_w, rng.standard_normal((S, N, 5, 3)), rng.uniform(size=(S, N, max(2, k + 1))))
    assert E.shape == (S, N, 5, 3) and v.shape == (S, N, 5)
    np.testing.assert_array_equal(E[:, :, :k], np.broadcast_to(fixed_w[:, None], (S, N, k, 3)))
    assert np.all(v > 0) and np.all(v[..., k:] == 1)
    np.testing.assert_allclose(np.einsum("snk,snki,snkj->snij", v, E, E), np.broadcast_to(M_w[:, None], (S, N, 3, 3)),
                               rtol=0, atol=1e-13 * np.abs(n.whitened).max())


@pytest.mark.parametrize("S, N", SN)
def test_free_candidates_close_the_paper_mechanism_from_four_fixed_joints(S, N):
    """One free element (rank one, a cone of solutions): a draw on the great circle through the
    paper's J5 (second root) gives J5 itself, with the compliances of Sec. 6.1 on J1..J5.  In the
    raw frame of the paper (the parametrization holds in any frame)."""
    L = np.linalg.cholesky(C_PAPER)
    d5 = np.linalg.solve(L, TWISTS[4])
    g = np.random.default_rng(9).standard_normal((S, N, 5, 3))
    g[..., 0, :] = d5 * np.random.default_rng(10).uniform(0.5, 2.0, (S, N, 1))
    uniforms = np.full((S, N, 5), 0.75)  # ≥ 0.5: the root at the first draw's direction
    E, v = free_candidates(np.broadcast_to(C_PAPER, (S, 3, 3)), np.broadcast_to(TWISTS[:4], (S, 4, 3)), g, uniforms)
    np.testing.assert_allclose(point_from_twist(E), np.broadcast_to(POSITIONS, (S, N, 5, 2)), rtol=0, atol=1e-12)
    on_unit = v * E[..., 2] ** 2
    np.testing.assert_allclose(on_unit, np.broadcast_to(COMPLIANCES, (S, N, 5)), rtol=1e-11)


@pytest.mark.parametrize("n_comp, k", [(5, 3), (4, 2), (3, 2)])
def test_free_candidates_with_fewer_than_three_free_realize_where_admissible(n_comp, k):
    """Two or one free elements: admissible draws (finite, positive values) realize the target; for
    three components with two fixed, the fixed pair must be conjugate and then every draw is the same."""
    rng = np.random.default_rng([n_comp, k])
    S, N = 2, 3
    if n_comp == 3:
        L = np.linalg.cholesky(C_PAPER)
        q = np.linalg.qr(rng.standard_normal((3, 3)))[0]
        fixed = (L @ q[:, :2]).T * [[2.0], [0.5]]  # conjugate: L⁻¹ e₁ ⟂ L⁻¹ e₂
    else:
        fixed = TWISTS[:k]
    E, v = free_candidates(np.broadcast_to(C_PAPER, (S, 3, 3)), np.broadcast_to(fixed, (S, k, 3)),
                           rng.standard_normal((S, N, n_comp, 3)), rng.uniform(size=(S, N, k + 1)))
    ok = np.all(np.isfinite(v), -1) & np.all(v > 0, -1)
    assert ok.any()
    got = np.einsum("snk,snki,snkj->snij", v, E, E)[ok]
    np.testing.assert_allclose(got, np.broadcast_to(C_PAPER, got.shape), rtol=0, atol=1e-13)
    if n_comp == 3:
        assert ok.all()
        np.testing.assert_allclose(v, np.broadcast_to(v[0, 0], v.shape), rtol=1e-13)


def test_score_is_the_degeneracy_over_the_reach():
    # Sec. 6.1 joints, all free: reach² = max(x² + y²) = 1 + (52/17)² (J4)
    E = TWISTS[None]
    free = np.ones((1, 5), bool)
    s, deg = score(SERIAL, E, free)
    dets = triple_dets(E)
    assert deg[0] == dets.min() == 2.25
    assert s[0] == pytest.approx(2.25 / (1 + (52 / 17) ** 2), rel=1e-15)
    # only J2 (reach² 0.5) free: a reach within ℓ is not rewarded; J2 and J3: reach² 1.25
    assert score(SERIAL, E, np.array([[False, True, False, False, False]]))[0][0] == 2.25
    assert score(SERIAL, E, np.array([[False, True, True, False, False]]))[0][0] == pytest.approx(2.25 / 1.25)
    # Sec. 6.2: S2, S4, S5 concurrent, degeneracy 0 unless that triple is waived
    s, deg = score(PARALLEL, WRENCHES[None], free)
    assert deg[0] < 1e-12
    waived = (triple_dets(WRENCHES[None]) < 1e-12)
    s_w, deg_w = score(PARALLEL, WRENCHES[None], free, waived)
    assert deg_w[0] == np.sort(triple_dets(WRENCHES))[1]
    assert s_w[0] == pytest.approx(deg_w[0] / 2.0, rel=1e-15)  # reach |e[2]|: S3 at distance 2
    # a non-finite candidate is unusable: score -1, degeneracy 0
    bad = TWISTS.copy()[None]
    bad[0, 2] = np.nan
    s, deg = score(SERIAL, bad, free)
    assert s[0] == -1.0 and deg[0] == 0.0


@pytest.mark.parametrize("count", [1, 3])
def test_completion_with_every_choice_given_is_the_paper_construction(count):
    rng = np.random.default_rng(0)
    # Sec. 6.1: l12, l34, l23, J5 given; J1 fixed gives f14 = P × J1 (Sec. 5.3)
    given = {"f12": wrench_from_line([-2, -2], [1, 1]), "f34": wrench_from_line([1, 0], [0, 1]),
             "f23": wrench_from_line([0, -0.5], [1, 0]), "e5": TWISTS[4]}
    E, v, items, residual = completion_candidates(SERIAL, C_PAPER, given, {"e1": TWISTS[0]}, rng, count)
    assert E.shape == (count, 5, 3) and v.shape == (count, 5) and residual.shape == (count,)
    np.testing.assert_allclose(point_from_twist(E), np.broadcast_to(POSITIONS, (count, 5, 2)), rtol=0, atol=1e-14)
    np.testing.assert_allclose(v * SERIAL.scale(E) ** 2, np.broadcast_to(COMPLIANCES, (count, 5)), rtol=1e-12)
    assert np.all(residual < 1e-13)
    # Sec. 6.2: T12, T34, l5, T23 given and T14 on the line x = 1
    given = {"f12": twist_from_point([1, -2]), "f34": twist_from_point([2, -2]), "e5": WRENCHES[4],
             "f23": twist_from_point([2, -4]), "h": wrench_from_line([1, 0], [0, 1])}
    E, v, items, residual = completion_candidates(PARALLEL, K_PAPER, given, {}, rng, count)
    np.testing.assert_allclose(v * PARALLEL.scale(E) ** 2, np.broadcast_to(STIFFNESSES, (count, 5)), rtol=1e-12)
    np.testing.assert_allclose(point_from_twist(items["f14"]), np.broadcast_to([1, -8 / 7], (count, 2)), atol=1e-14)
    assert np.all(residual < 1e-12)


def test_completion_draws_the_missing_choices_and_keeps_the_fixed_J1():
    rng = np.random.default_rng(11)
    n, A = _whitened(SERIAL, C_PAPER)
    j1 = A @ TWISTS[0]
    E, v, items, residual = completion_candidates(SERIAL, n.whitened, {"e5": A @ TWISTS[4]}, {"e1": j1}, rng, 64)
    finite = np.isfinite(residual)
    assert finite.sum() > 48
    assert np.all(residual[finite] < 1e-9)  # the construction realizes M for any choices
    # e1 = l12 × l14, both through J1: the fixed J1 is e1 in every finite candidate
    np.testing.assert_allclose(SERIAL.unit(E[finite, 0]), np.broadcast_to(SERIAL.unit(j1), (finite.sum(), 3)),
                               atol=1e-9)
    np.testing.assert_allclose(SERIAL.unit(E[finite, 4]), np.broadcast_to(SERIAL.unit(A @ TWISTS[4]),
                                                                           (finite.sum(), 3)), atol=1e-12)
    np.testing.assert_array_equal(v[finite], values_by_solve(np.broadcast_to(n.whitened, (finite.sum(), 3, 3)),
                                                             E[finite]))
