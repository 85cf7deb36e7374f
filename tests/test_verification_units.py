"""Direct unit tests of the verification package's modules and of compliance_synth.tolerances.

Each test asserts numbers or texts a module computes on small hand-made cases (the paper's
Section 6.1 mechanism, a unit square of joints, three axes around the origin), so a change of
behaviour in one module fails here before it reaches ``verify``'s whole report.
"""
from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from compliance_synth import tolerances
from compliance_synth.behaviour.duality import KINDS
from compliance_synth.behaviour.frames import normalization
from compliance_synth.behaviour.realization import whitened_deviation
from compliance_synth.geometry.screws import twist_from_point, wrench_from_line
from compliance_synth.behaviour import achieved as fr
from compliance_synth.behaviour import propositions as pr
from compliance_synth.verification import degeneracies as dg
from compliance_synth.verification import diagnosis as dx
from compliance_synth.verification import equality as eqm
from compliance_synth.verification import orchestration as orch

SERIAL, PARALLEL = KINDS["serial"], KINDS["parallel"]
NAMES = ["J1", "J2", "J3", "J4", "J5"]
DOCS = Path(__file__).resolve().parent.parent / "docs"
C_PAPER = np.array([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])
# Section 6.1: the paper's serial mechanism, as docs/paper-serial.mechanism.yaml writes it
JOINTS = np.array([[-2.0, -2.0], [-0.5000000000000002, -0.5], [0.9999999999999999, -0.5000000000000002],
                   [1.0, -3.058823529411762], [2.0, -2.0]])
COMPLIANCES = np.array([0.0022222222222222257, 0.008888888888888856, 0.1667432950191572,
                        0.022145593869731847, 0.08])


def _problem(joints=JOINTS, M=C_PAPER):
    E = fr.written_elements("serial", joints)
    frame = fr.whitened_frame(SERIAL, M, "compliance", E)
    pairing = eqm.pairings(frame.M_w, frame.Uw)
    return E, frame, pairing


# ---------------------------------------------------------------------------------------------
# tolerances: one definition, the old names are the same objects

def test_tolerances_values_and_aliases():
    from compliance_synth.behaviour import duality
    from compliance_synth.synthesis import sampler, core as synthesis
    from compliance_synth import verification

    assert (tolerances.INCIDENCE_TOL, tolerances.DEGENERACY_MIN, tolerances.NEAR_COINCIDENT) == (1e-9, 1e-3, 0.05)
    assert (tolerances.REACH_LIMIT, tolerances.AT_INFINITY, tolerances.PARALLEL_MEET) == (1e4, 1e-9, 1e-14)
    assert (tolerances.LOW_LEVERAGE, tolerances.ZERO_LEVERAGE, tolerances.HOMOGENEOUS_ZERO) == (1e-3, 1e-12, 1e-300)
    assert sampler.DEGENERACY_MIN == tolerances.DEGENERACY_MIN
    assert synthesis.INCIDENCE_TOL == verification.INCIDENCE_TOLERANCE == tolerances.INCIDENCE_TOL
    assert synthesis.NEAR_COINCIDENT == tolerances.NEAR_COINCIDENT
    assert duality.AT_INFINITY == tolerances.AT_INFINITY  # the as-written form of construction items
    assert verification.LOW_LEVERAGE == tolerances.LOW_LEVERAGE and not hasattr(verification, "FAR")


def test_every_public_name_is_importable_from_the_package():
    import compliance_synth.verification as v

    for name in v.__all__:
        assert hasattr(v, name), name
    assert callable(v.verify) and v.verify is orch.verify


# ---------------------------------------------------------------------------------------------
# frame

def test_written_elements_serial_and_parallel():
    assert fr.written_elements("serial", [[1.0, 2.0]] * 5).tolist() == [[2.0, -1.0, 1.0]] * 5
    # the axis through (0, 1) along +x: unit wrench (dx, dy, px dy − py dx) = (1, 0, -1)
    assert fr.written_elements("parallel", [[0.0, 1.0, 1.0, 0.0]] * 5).tolist() == [[1.0, 0.0, -1.0]] * 5


def test_achieved_exact_is_the_exact_weighted_sum():
    joints = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0], [0.5, 0.25]]
    values = [1.0, 2.0, 3.0, 0.5, 0.25]
    got = fr.achieved_exact(SERIAL, joints, values)
    T = twist_from_point(np.array(joints))
    want = [[sum(Fraction(v) * Fraction(t[a]) * Fraction(t[b]) for v, t in zip(values, T)) for b in range(3)]
            for a in range(3)]
    assert got == want
    assert got[2][2] == Fraction(27, 4)  # Σ v (third components 1)


def test_own_form_converts_only_the_other_form():
    K = np.linalg.inv(C_PAPER)
    assert fr.own_form(SERIAL, C_PAPER, "compliance") is not None
    np.testing.assert_array_equal(fr.own_form(SERIAL, C_PAPER, "compliance"), C_PAPER)
    np.testing.assert_allclose(fr.own_form(SERIAL, K, "stiffness"), C_PAPER, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(fr.own_form(PARALLEL, C_PAPER, "compliance"), K, rtol=1e-12)


def test_whitened_frame_uses_the_normalizations_whitened_target():
    E, frame, _ = _problem()
    n = normalization(C_PAPER, "compliance")
    np.testing.assert_array_equal(frame.M_w * frame.scale, n.whitened)
    assert frame.scale == float(np.trace(n.whitened))
    assert abs(np.trace(frame.M_w) - 1.0) < 1e-15
    np.testing.assert_allclose(frame.L @ frame.L.T, frame.M_w, rtol=0, atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(frame.Uw, axis=1), 1.0, rtol=0, atol=1e-15)
    np.testing.assert_allclose(frame.L @ frame.Ul.T, frame.Uw.T, rtol=0, atol=1e-15)
    np.testing.assert_allclose(frame.col, np.sum(frame.Ul ** 2, axis=1), rtol=0)
    assert frame.Phi.shape == (6, 5)
    # values as written ↔ values on the norm-1 whitened elements: exact powers of two and one scale
    np.testing.assert_allclose(frame.to_file(frame.to_unit(COMPLIANCES)), COMPLIANCES, rtol=1e-15)
    # the whitened unit values realize the identity after L⁻¹: leverages sum to 3
    assert abs(np.sum(frame.to_unit(COMPLIANCES) * frame.col) - 3.0) < 1e-12


# ---------------------------------------------------------------------------------------------
# equality

def test_pairings_of_the_realized_paper_mechanism_agree():
    _, frame, (pv, inc, usable, terms) = _problem()
    assert pv.shape == inc.shape == usable.shape == (5, 3) and usable.all()
    assert np.all(inc > 1e-3)
    # Eq. 20: the three pairings of each element give the same value, that value is the file's
    file_values = np.stack([frame.to_file(pv[:, c]) for c in range(3)], axis=1)
    np.testing.assert_allclose(file_values, np.repeat(COMPLIANCES[:, None], 3, axis=1), rtol=1e-12)


def test_equality_holds_at_the_paper_geometry_and_fails_when_a_joint_moves():
    _, frame, pairing = _problem()
    eq = eqm.equality(SERIAL, NAMES, frame, pairing, determined=eqm.rank(frame) == 5)
    assert eqm.rank(frame) == 5
    assert eq["element"] == "J5" and eq["error"] < 1e-14 and eq["W"].shape == (3, 3)
    computed_unit, computed = eqm.computed_values(frame, eq)
    np.testing.assert_allclose(computed, COMPLIANCES, rtol=1e-12)
    moved = JOINTS.copy()
    moved[2] += [0.1, 0.0]
    _, frame2, pairing2 = _problem(moved)
    eq2 = eqm.equality(SERIAL, NAMES, frame2, pairing2, determined=True)
    assert eq2["error"] > 1e-3 and eq2["relative_difference"] > 1e-3
    # the minimax values reach exactly ε_min (to rounding): the minimax property of Δ
    cu, _ = eqm.computed_values(frame2, eq2)
    reached = eqm._spectral_norm(whitened_deviation(frame2.Ul, cu))
    assert abs(reached - eq2["error"]) <= 1e-12 * eq2["error"]
    done = eqm.finish_equality({k: v for k, v in eq2.items() if k != "W"}, 1e-9)
    assert done["holds"] is False and "nuclear" not in done
    assert done["tolerance"] == pytest.approx(eq2["tolerance"] * 1e-9, rel=1e-15)


def test_coincident_joints_leave_the_values_undetermined():
    joints = JOINTS.copy()
    joints[1] = joints[0]
    _, frame, (pv, inc, usable, _) = _problem(joints)
    assert eqm.rank(frame) == 4
    assert not usable.all()
    eq = eqm.equality(SERIAL, NAMES, frame, (pv, inc, usable, _), determined=False)
    assert eq["error"] is None and eq["W"] is None
    assert {"element": "J3", "pairing": ["J1J2", "J4J5"]} in eq["degenerate_pairings"]
    cu, computed = eqm.computed_values(frame, eq)
    assert eq["error"] is not None and eq["error"] >= 0.0  # set from the least-squares values
    assert np.all(np.isfinite(computed))


def test_linear_algebra_helpers():
    assert eqm._spectral_norm(np.diag([1.0, -3.0, 2.0])) == 3.0
    assert eqm._numerical_rank(np.diag([1.0, 1.0, 1e-12])) == 2
    assert eqm._numerical_rank(np.diag([1.0, 1.0, 1e-8])) == 3


# ---------------------------------------------------------------------------------------------
# propositions

SQUARE = twist_from_point(np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 2.0], [2.0, 2.0], [1.0, 3.0]]))


def test_centre_region_serial_hull():
    assert pr.centre_region(SERIAL, SQUARE, [1.0, 2.9]) == (True, "inside the convex hull of the joints")
    assert pr.centre_region(SERIAL, SQUARE, [1.0, 3.1])[0] is False
    assert pr.centre_region(SERIAL, SQUARE, [2.0, 2.0])[0] is True  # a joint itself: closed hull


def test_centre_region_parallel_triangles():
    # three axes x = 0, y = 0, x + y = 2 bound the triangle (0,0), (2,0), (0,2); two more far away
    lines = wrench_from_line(np.array([[0.0, 0.0], [0.0, 0.0], [2.0, 0.0], [0.0, 10.0], [10.0, 0.0]]),
                             np.array([[0.0, 1.0], [1.0, 0.0], [-1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]))
    holds, text = pr.centre_region(PARALLEL, lines, [0.5, 0.5])
    assert holds and text == "inside the union of the triangles formed by three spring axes"
    assert pr.centre_region(PARALLEL, lines, [-1.0, -1.0])[0] is False
    parallel = wrench_from_line(np.array([[0.0, k] for k in range(5)], float), np.array([[1.0, 0.0]] * 5))
    assert pr.centre_region(PARALLEL, parallel, [0.0, 0.5])[0] is False  # no triangle at all


def test_side_is_the_shared_sign_rule():
    """The verifier decides Props. 3/4 (ii) with compliance_synth.geometry.regions (the diagram's rule)."""
    assert pr._side is __import__("compliance_synth.geometry.regions", fromlist=["side"]).side
    line = np.array([0.0, 1.0, 0.0])  # y = 0
    assert pr._side(line, np.array([0.0, 2.0, 1.0])) == -pr._side(line, np.array([0.0, -2.0, 1.0])) != 0


@pytest.mark.parametrize("negative", [0, 1, 2, 3, 4])
def test_geometric_condition_fails_exactly_for_the_pairs_whose_others_hold_a_negative(negative):
    """Props. 3 (ii): for a target realized by the paper's joints with one negative compliance,
    the condition of pair (i, j) holds iff the other three compliances are all positive."""
    E = fr.written_elements("serial", JOINTS)
    c = COMPLIANCES.copy()
    c[negative] = -0.05 * c[negative]
    M = np.einsum("k,ki,kj->ij", c, E, E)
    assert np.all(np.linalg.eigvalsh(M) > 0)
    for pair in [(0, 1), (2, 3), (1, 4), (0, 3), (2, 4)]:
        holds, text = pr.geometric_condition("serial", M, E, pair, NAMES)
        assert holds == (negative in pair), (pair, text)
        assert "Proposition 3 (ii)" in text
        if not holds:
            assert text.endswith("cannot all have positive compliances")


def test_geometric_condition_does_not_apply_to_coincident_joints():
    E = fr.written_elements("serial", np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]]))
    holds, text = pr.geometric_condition("serial", C_PAPER, E, (0, 1), NAMES)
    assert not holds and text == "J1 and J2 coincide: l12 is undefined (Proposition 3 does not apply)"


def test_geometric_condition_parallel_on_a_realized_mechanism():
    lines = wrench_from_line(np.array([[0.0, 0.0], [0.0, 0.0], [2.0, 0.0], [0.0, 1.0], [1.0, 0.0]]),
                             np.array([[0.0, 1.0], [1.0, 0.0], [-1.0, 1.0], [1.0, 1.0], [1.0, 2.0]]))
    k = np.array([1.0, 2.0, 1.5, 0.5, 1.0])
    K = np.einsum("k,ki,kj->ij", k, lines, lines)
    for pair in [(0, 1), (2, 3), (1, 4)]:
        holds, text = pr.geometric_condition("parallel", K, lines, pair)
        assert holds, text
        assert "Proposition 4 (ii)" in text


# ---------------------------------------------------------------------------------------------
# degeneracies

def test_join_names():
    assert dg.join_names(NAMES, [4]) == "J5"
    assert dg.join_names(NAMES, [4, 1]) == "J2 and J5"


def _degeneracies(joints):
    E, frame, _ = _problem(np.asarray(joints, float))
    Us = SERIAL.unit(frame.Uw)
    return dg.degeneracies(SERIAL, NAMES, Us, E, dg.far_distances(SERIAL, Us))


def test_degeneracies_coincident_collinear_and_none():
    assert _degeneracies(JOINTS) == []
    joints = JOINTS.copy()
    joints[3] = joints[1]
    found = _degeneracies(joints)
    assert [d.kind for d in found] == ["coincident"]
    assert found[0].components == ["J2", "J4"]
    assert found[0].text == ("J2 and J4 coincide at (-0.5, -0.5): joints at one point act as one "
                                "(degeneracy 0)")
    joints = JOINTS.copy()
    joints[2] = 0.5 * (joints[0] + joints[4])  # on the line J1 J5 (y = -2)
    found = _degeneracies(joints)
    assert [(d.kind, d.components) for d in found] == [("collinear", ["J1", "J3", "J5"])]
    assert "Proposition 3 assumes no three joints collinear" in found[0].text


def test_far_distances_and_far_component():
    E, frame, _ = _problem()
    Us = SERIAL.unit(frame.Uw)
    far = dg.far_distances(SERIAL, Us)
    assert far.shape == (5,) and np.all((far > 0.1) & (far < 10))
    found = dg.degeneracies(SERIAL, NAMES, Us, E, np.array([1.0, 1.0, 1.0, 2e4, 1.0]))
    assert [(d.kind, d.components, d.distance) for d in found] == [("far", ["J4"], 2e4)]
    assert found[0].text == ("J4 lies 2e+04 ℓ from the compliance centre (whitened): beyond the reach limit "
                                "Λ = 1e+04 ℓ of a mechanism one can build, in effect a point at infinity")
    # at the limit itself it is not far; an infinite distance has no number
    assert dg.degeneracies(SERIAL, NAMES, Us, E, np.array([1.0, 1.0, 1.0, 1e4, 1.0])) == []
    found = dg.degeneracies(SERIAL, NAMES, Us, E, np.array([1.0, 1.0, 1.0, np.inf, 1.0]))
    assert found[0].distance is None and "J4 lies infinitely far" in found[0].text


def test_attachment_checks_on_and_off_the_axis():
    rows = np.array([[0.0, 0.0, 1.0, 0.0]] * 5)
    n = normalization(np.diag([1.0, 2.0, 3.0]), "stiffness")
    on = [[[-1.0, 0.0], [1.0, 0.0]]] + [None] * 4
    off = [[[-1.0, 0.0], [1.0, 0.001]]] + [None] * 4
    same = [[[1.0, 0.0], [1.0, 0.0]]] + [None] * 4
    assert dg.attachment_checks(rows, None, n) == []
    (a,) = dg.attachment_checks(rows, on, n)
    assert a.spring == "S1" and a.holds and a.distances == [0.0, 0.0] and a.tolerance == 1e-9
    (b,) = dg.attachment_checks(rows, off, n)
    assert not b.holds and b.distances[0] == 0.0 and b.distances[1] > 1e-4
    (c,) = dg.attachment_checks(rows, same, n)
    assert not c.holds and c.separation == 0.0


# ---------------------------------------------------------------------------------------------
# diagnosis and orchestration

def _equality(**given):
    """An equality block with the entries given, the others null."""
    from compliance_synth.verification.report import EqualityCheck

    empty = dict(lhs=None, rhs=None, relative_difference=None, holds=None, element=None, pairings=None, error=None,
                 tolerance=None, degenerate_pairings=[])
    return EqualityCheck(**{**empty, **given})


def _findings(**change):
    E = fr.written_elements("serial", JOINTS)
    base = dict(kind=SERIAL, names=NAMES, M=C_PAPER, E=E, v=COMPLIANCES, computed=COMPLIANCES,
                v_unit=np.ones(5), computed_unit=np.ones(5), col=np.full(5, 0.6), given=True, eps=0.0,
                tau=1e-9, equality=_equality(holds=True, error=0.0), determined=True, rank=5,
                degeneracies=[], attachments=[], holds=True, region="inside the convex hull of the joints",
                lev=np.full(5, 0.6))
    base.update(change)
    return dx.Findings(**base)


def test_diagnose_a_good_mechanism_says_nothing():
    assert dx.diagnose(_findings()) == []


def test_diagnose_names_the_value_that_moved_and_a_negative_one():
    v = COMPLIANCES.copy()
    v[1] *= 1.001
    v_unit = np.ones(5)
    v_unit[1] = 1.001
    lines = dx.diagnose(_findings(v=v, v_unit=v_unit, eps=6e-4))
    assert lines[0] == "realization error ε = 6.000e-04 exceeds the tolerance τ = 1.000e-09"
    assert lines[1].startswith("J2: compliance 0.008897777778 differs from the value the geometry implies "
                               "(0.008888888889, relative 1.00e-03; this difference alone gives ε ≈ 6.00e-04)")
    v[3] = -0.5
    lines = dx.diagnose(_findings(v=v, eps=1.0, holds=False, lev=np.array([0.6, 0.6, 1e-4, 0.6, 0.6])))
    assert "J4 = -0.5 < 0: Eq. 21 violated (a negative compliance is not passive; Proposition 1)" in lines
    assert "the compliance centre is not inside the convex hull of the joints (Section 4.4)" in lines
    assert lines[-1] == ("low-leverage components (leverage < 1e-03: a change there hardly moves ε): J3 1.00e-04")


def test_equality_text_quotes_the_pairings():
    eq = _equality(lhs=1.5, rhs=2.5, element="J5", pairings=[["J1J2", "J3J4"], ["J1J3", "J2J4"]],
                   relative_difference=0.4, tolerance=1e-9, error=0.1, holds=False)
    text = dx.equality_text(SERIAL, NAMES, eq, 1e-9)
    assert text.startswith("the equality condition fails (Proposition 3 (i), Fig. 5: the distance ratios "
                           "differ): Eq. 20 for J5, w12ᵀCw34/((w12ᵀt5)(w34ᵀt5)) = 1.5 but "
                           "w13ᵀCw24/((w13ᵀt5)(w24ᵀt5)) = 2.5")
    assert text.endswith("no compliances on these joints realize C; the closest any values come is "
                         "ε = 1.000e-01 > τ")
    only = dx.equality_text(PARALLEL, NAMES, _equality(error=0.25, holds=False), 1e-9)
    assert only.startswith("the equality condition fails (Proposition 4 (i)): no stiffnesses")


def test_exact_epsilon_and_achieved_float():
    assert orch._exact_epsilon(None, C_PAPER, "compliance", "compliance") == float("inf")
    assert fr.achieved_float(None, "compliance", "compliance") is None
    exact = fr.achieved_exact_matrix(SERIAL, JOINTS, COMPLIANCES)
    eps = orch._exact_epsilon(exact, C_PAPER, "compliance", "compliance")
    assert 0.0 < eps < 1e-14
    K = fr.achieved_float(exact, "compliance", "stiffness")
    np.testing.assert_allclose(K, np.linalg.inv(C_PAPER), rtol=1e-12)


def test_verify_reports_the_paper_mechanism_from_the_modules():
    rep = orch.verify("serial", C_PAPER, "compliance", JOINTS, COMPLIANCES)
    assert rep["realized"] and rep["diagnosis"] == [] and rep["degeneracies"] == []
    assert rep["equality"]["element"] == "J5" and rep["equality"]["holds"]
    assert [i["pairing"] is not None for i in rep["inequalities"]] == [True] * 5
    np.testing.assert_allclose([i["value"] for i in rep["inequalities"]], COMPLIANCES, rtol=1e-12)
    assert sum(c["leverage"] for c in rep["components"]) == pytest.approx(3.0, rel=1e-12)
    np.testing.assert_allclose(rep["centre"], [17 / 14, -8 / 7], rtol=0, atol=1e-14)
