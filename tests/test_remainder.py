"""Unit tests of compliance_synth/synthesis/remainder.py: the fixed values and the remainder the free
components realize, for m ≥ 3, m = 2 and m = 1 free components, with the paper's Section 6.1
mechanism as the fixed joints where it applies.  Arrays are ``(S, N, ...)``: the stack shapes
``()``, ``(4,)``, ``(2, 3)`` are ``(S, N) = (1, 1), (4, 1), (2, 3)``.

In the frame ``M = L Lᵀ`` a realization is ``Σ v_i u_i u_iᵀ + Σ x xᵀ = I`` with ``u_i = L⁻¹ e_i``."""
from __future__ import annotations

import numpy as np
import pytest

from compliance_synth.synthesis.remainder import (FIXED_SHARE, conjugate_pair, four_component_condition,
                                                  pd_values, rank_one, rank_two)
from compliance_synth.geometry.screws import twist_from_point
from compliance_synth.tolerances import CONJUGATE_TOL

from conftest import C_PAPER

SN = [(1, 1), (4, 1), (2, 3)]
POSITIONS = np.array([[-2, -2], [-0.5, -0.5], [1, -0.5], [1, -52 / 17], [2, -2]])
COMPLIANCES = np.array([1 / 450, 2 / 225, 1088 / 6525, 289 / 13050, 2 / 25])
L = np.linalg.cholesky(C_PAPER)
U_PAPER = np.linalg.solve(L, twist_from_point(POSITIONS).T).T  # (5, 3): Σ c_i u_i u_iᵀ = I


def _sum(v, u, x=None):
    """``Σ v_i u_i u_iᵀ (+ Σ x xᵀ)`` ``(S, N, 3, 3)``; ``u`` ``(S, k, 3)``."""
    out = np.einsum("snk,ski,skj->snij", v, u, u)
    if x is not None:
        out = out + np.einsum("snmi,snmj->snij", x, x)
    return out


def test_the_paper_mechanism_is_a_tight_frame():
    np.testing.assert_allclose(np.einsum("k,ki,kj->ij", COMPLIANCES, U_PAPER, U_PAPER), np.eye(3), atol=1e-14)


@pytest.mark.parametrize("S, N", SN)
@pytest.mark.parametrize("k", [1, 2, 3, 4])
def test_pd_values_keep_the_remainder_positive_definite(k, S, N):
    rng = np.random.default_rng([k, S, N])
    u = rng.standard_normal((S, k, 3)) * rng.uniform(0.1, 10, (S, k, 1))
    for uniforms in (rng.uniform(size=(S, N, k + 1)), np.ones((S, N, k + 1)), np.zeros((S, N, k + 1))):
        v = pd_values(u, uniforms)
        assert v.shape == (S, N, k) and np.all(v > 0)
        R = np.eye(3) - _sum(v, u)
        assert np.all(np.linalg.eigvalsh(R)[..., 0] > 0)
    # one fixed direction: the share of the bound 1 / |u|²
    if k == 1:
        lo, hi = FIXED_SHARE
        np.testing.assert_allclose(pd_values(u, np.zeros((S, N, 2)))[..., 0] * np.sum(u[:, None, 0] ** 2, -1), lo)
        np.testing.assert_allclose(pd_values(u, np.ones((S, N, 2)))[..., 0] * np.sum(u[:, None, 0] ** 2, -1), hi)


@pytest.mark.parametrize("S, N", SN)
@pytest.mark.parametrize("k", [1, 3])
def test_rank_two_closes_the_remainder_with_two_rows(k, S, N):
    """m = 2 (n = 3 with one fixed, n = 5 with the paper's J1..J3 fixed)."""
    rng = np.random.default_rng([k, S, N])
    u = np.broadcast_to(U_PAPER[:k], (S, k, 3))
    v, x = rank_two(u, rng.standard_normal((S, N, 2, 3)), rng.uniform(size=(S, N, k + 1)))
    assert v.shape == (S, N, k) and x.shape == (S, N, 2, 3)
    assert np.all(np.isfinite(v)) and np.all(v > 0)
    np.testing.assert_allclose(_sum(v, u, x), np.broadcast_to(np.eye(3), (S, N, 3, 3)), atol=1e-13)
    # rank two: the remainder the two rows carry is singular
    np.testing.assert_allclose(np.linalg.det(np.einsum("snmi,snmj->snij", x, x)), 0, atol=1e-13)


def test_conjugate_pair():
    """n = 3, two fixed: only a conjugate pair (orthogonal whitened directions) is realizable."""
    rng = np.random.default_rng(3)
    q = np.linalg.qr(rng.standard_normal((2, 3, 3)))[0]  # (2, 3, 3): two orthonormal bases
    u = np.swapaxes(q, -1, -2)[:, :2] * np.array([[[2.0], [0.5]]])
    v, r, cos = conjugate_pair(u)
    np.testing.assert_allclose(cos, 0, atol=1e-15)
    np.testing.assert_allclose(v, 1 / np.array([[4.0, 0.25]] * 2), rtol=1e-14)
    total = np.einsum("sk,ski,skj->sij", v, u, u) + np.einsum("si,sj->sij", r, r)
    np.testing.assert_allclose(total, np.broadcast_to(np.eye(3), (2, 3, 3)), atol=1e-14)
    # the paper's J1, J2 are not conjugate: NaN values, the cosine above the tolerance
    v, r, cos = conjugate_pair(U_PAPER[None, :2])
    assert np.all(np.isnan(v)) and abs(cos[0]) > CONJUGATE_TOL


def test_four_component_condition_of_a_tight_frame():
    """n = 4, three fixed: a 4×3 tight frame's first three rows (any scales) give back the values
    and the fourth row; a set violating the condition shows it."""
    rng = np.random.default_rng(4)
    X = np.linalg.qr(rng.standard_normal((3, 4, 3)))[0]  # (3, 4, 3), orthonormal columns
    u = X[:, :3] * rng.uniform(0.5, 2, (3, 3, 1))
    w, p, unit, product = four_component_condition(u)
    assert np.all(product > 0) and np.all(w > 0)
    np.testing.assert_allclose(w, np.sum(X[:, :3] ** 2, -1), rtol=1e-11)
    r = np.einsum("sk,ski->si", p, unit)
    np.testing.assert_allclose(np.einsum("si,sj->sij", r, r), np.einsum("si,sj->sij", X[:, 3], X[:, 3]), atol=1e-13)
    # three mutually orthogonal directions leave nothing for a fourth: the condition fails
    w, p, unit, product = four_component_condition(np.eye(3)[None])
    assert not (product[0] > 0 and np.all(w[0] > 0))


@pytest.mark.parametrize("S, N", SN)
def test_rank_one_four_fixed_gives_back_the_paper_J5(S, N):
    """k = 4, m = 1: the circle through the paper's J5 direction, second root, is J5 with c5 = 0.08,
    and J1..J4 keep the compliances of Sec. 6.1; any other draw still realizes I where admissible."""
    u = np.broadcast_to(U_PAPER[:4], (S, 4, 3))
    rng = np.random.default_rng([S, N])
    g = rng.standard_normal((S, N, 2, 3))
    g[..., 0, :] = U_PAPER[4] * rng.uniform(0.5, 2.0, (S, N, 1))
    v, x = rank_one(u, g, np.full((S, N, 1), 0.75))
    np.testing.assert_allclose(v, np.broadcast_to(COMPLIANCES[:4], (S, N, 4)), rtol=1e-11)
    xx = np.einsum("snmi,snmj->snij", x, x)
    np.testing.assert_allclose(xx, np.broadcast_to(COMPLIANCES[4] * np.outer(U_PAPER[4], U_PAPER[4]), xx.shape),
                               atol=1e-12)
    v, x = rank_one(u, rng.standard_normal((S, N, 2, 3)), rng.uniform(size=(S, N, 1)))
    ok = np.all(np.isfinite(v), -1) & np.all(np.isfinite(x), axis=(-1, -2))
    assert ok.any()
    np.testing.assert_allclose(_sum(v, u, x)[ok], np.broadcast_to(np.eye(3), (ok.sum(), 3, 3)), atol=1e-11)


@pytest.mark.parametrize("S, N", SN)
def test_rank_one_five_fixed_is_the_paper_mechanism(S, N):
    """k = 5 (n = 6): the square 6×6 system; with the paper's five joints fixed its only solution is
    the paper's compliances and a free row of zero (the sixth joint carries nothing)."""
    rng = np.random.default_rng([5, S, N])
    u = np.broadcast_to(U_PAPER, (S, 5, 3))
    v, x = rank_one(u, rng.standard_normal((S, N, 2, 3)), rng.uniform(size=(S, N, 1)))
    assert v.shape == (S, N, 5) and x.shape == (S, N, 1, 3)
    np.testing.assert_allclose(v, np.broadcast_to(COMPLIANCES, (S, N, 5)), rtol=1e-10)
    # ρ² = 0 up to rounding: |x|² tiny, or NaN where the rounding made ρ² negative (sqrt of it)
    xx = np.sum(x ** 2, axis=(-1, -2))
    assert np.all(np.isnan(xx) | (xx < 1e-14))


def test_rank_one_two_and_three_fixed_are_the_closed_forms():
    S, N = 2, 3
    rng = np.random.default_rng(7)
    X = np.linalg.qr(rng.standard_normal((S, 4, 3)))[0]
    for k, rows in ((2, 3), (3, 4)):
        u = X[:, :k] if k == 3 else np.linalg.qr(rng.standard_normal((S, 3, 3)))[0][:, :2]
        v, x = rank_one(u, rng.standard_normal((S, N, 2, 3)), rng.uniform(size=(S, N, 1)))
        assert v.shape == (S, N, k) and x.shape == (S, N, 1, 3)
        np.testing.assert_allclose(_sum(v, u, x), np.broadcast_to(np.eye(3), (S, N, 3, 3)), atol=1e-12)
        # no choice is left: every candidate is the same
        np.testing.assert_array_equal(v, np.broadcast_to(v[:, :1], v.shape))
