"""Stacks of 6×6 specs (``compliance_synth.spatial.stack6.synthesize6_stack``; docs/definitions.md,
"Synthesis of spatial behaviours", stacks): each spec's design equals the single call's bit for bit
(trace-zero targets, targets that need screw springs, serial and parallel, n = 6..10, torsional and
prismatic slots); failures carry the single call's words and leave the others alone; the same
input gives the same bits; options wrong for every spec raise."""
from __future__ import annotations

import numpy as np
import pytest

from compliance_synth.errors import CsynthError, NoMechanismError, SpecError
from compliance_synth.spatial.classify import classify6
from compliance_synth.spatial.stack6 import synthesize6_stack
from compliance_synth.spatial.synthesis6 import synthesize6
from compliance_synth.spatial.target6 import target6, targets6
from spatial_cases import np_elements_epsilon
from test_spatial_synthesis import coupled, moved, wide_target


def population(rng, count, form):
    """``count`` seeded trace-zero targets in ``form`` (wide_target's, the other form dropped)."""
    out = []
    while len(out) < count:
        M, f, _ = wide_target(rng)
        if f == form:
            out.append(M)
    return np.array(out)


def assert_equal_to_single(matrices, form, kind, seeds, rank=None, **options):
    """Every spec of the stack against its single call: the same elements, ε and degeneracy bit for
    bit, or the same error (class and words)."""
    stack = synthesize6_stack(matrices, form, kind, seeds, rank=rank, **options)
    n = options.get("components", 6)
    assert stack.kinds.shape == (len(matrices), n) and stack.axes.shape == (len(matrices), n, 3)
    failures = 0
    for i, M in enumerate(matrices):
        try:
            result = synthesize6(target6(M, form, rank), kind, n, options.get("types"), options.get("objective"),
                                 int(seeds[i]), options.get("samples"))
        except CsynthError as exc:
            assert not stack.ok[i] and stack.messages[i] == str(exc) and type(stack.errors[i]) is type(exc), i
            assert stack.kinds[i, 0] is None and np.isnan(stack.values[i]).all()
            failures += 1
            continue
        design = result.designs[0]
        assert stack.ok[i] and stack.messages[i] is None and stack.errors[i] is None, (i, stack.messages[i])
        assert stack.elements(i) == design.elements, i
        assert stack.epsilon[i] == design.epsilon and stack.degeneracy[i] == design.degeneracy, i
        assert stack.screws[i] == result.screws and stack.seeds[i] == seeds[i]
        assert list(stack.kinds[i]) == [e.kind for e in design.elements]
        for c, e in enumerate(design.elements):
            assert np.isnan(stack.points[i, c]).all() == (e.point is None)
        if rank is not None:
            continue
        own = M if form == ("compliance" if kind == "serial" else "stiffness") else np.linalg.inv(M)
        eps = np_elements_epsilon(own, stack.elements(i), kind == "serial")
        assert eps <= target6(M, form, rank).tau  # recomputed independently (numpy)
    return stack, failures


@pytest.mark.parametrize("kind,form", [("parallel", "stiffness"), ("serial", "compliance")])
@pytest.mark.parametrize("n", [6, 8, 10])
def test_stack_equals_single_calls(kind, form, n):
    rng = np.random.default_rng(3300 + n + (kind == "serial"))
    matrices = population(rng, 24 if n < 10 else 10, form)
    seeds = rng.integers(0, 2 ** 31, len(matrices))
    _, failures = assert_equal_to_single(matrices, form, kind, seeds, components=n, samples=16 if n > 6 else None)
    assert failures == 0


def test_targets_that_need_screw_springs():
    """j* = 1, 2, 3 in one stack (grouped by j* inside), moved and rescaled; types with S slots; and
    n = 7, which screw springs do not take yet (each spec the single call's SpecError)."""
    rng = np.random.default_rng(3310)
    matrices = np.array([moved(coupled(2.0, 0.5, ratio), rng) for ratio in (0.1, 0.35, 0.7) for _ in range(4)])
    seeds = np.arange(len(matrices))
    stack, failures = assert_equal_to_single(matrices, "stiffness", "parallel", seeds)
    assert failures == 0 and sorted(set(stack.screws.tolist())) == [1, 2, 3]
    stack, failures = assert_equal_to_single(matrices, "stiffness", "parallel", seeds, types=["L"] * 4 + ["S"] * 2)
    assert failures == 4 and all("needs 3 screw spring" in m for m in stack.messages[~stack.ok])
    _, failures = assert_equal_to_single(matrices, "stiffness", "parallel", seeds, components=7)
    assert failures == len(matrices)
    # a serial side of a stiffness target (its inverse)
    _, failures = assert_equal_to_single(matrices[:6], "stiffness", "serial", seeds[:6])
    assert failures == 0


def test_torsional_and_prismatic_slots_and_objectives():
    rng = np.random.default_rng(3311)
    C = population(rng, 8, "compliance")
    seeds = np.arange(8) + 40
    assert_equal_to_single(C, "compliance", "serial", seeds, types=["R", "P", "R", "R", "R", "R"])
    assert_equal_to_single(C, "compliance", "serial", seeds, types=["R", "P", "R", "R", "R", "P", "R", "R"],
                           components=8, objective="compact", samples=8)
    K = population(rng, 8, "stiffness")
    assert_equal_to_single(K, "stiffness", "parallel", seeds, types=["T", "L", "L", "L", "L", "L", "L", "L", "T"],
                           components=9, samples=8)


def test_declared_rank():
    """Rank-5 trace-zero compliances: joints on the given form (no centre, the degeneracy ranks)."""
    rng = np.random.default_rng(3312)
    out = []
    for _ in range(6):
        A = rng.normal(size=(6, 5))
        M = A @ A.T
        near = classify6(target6(M, "compliance", 5))["serial"].nearest
        out.append(near if near is not None else M)
    assert_equal_to_single(np.array(out), "compliance", "serial", np.arange(6), rank=5, components=6)


def test_failures_carry_messages_and_leave_the_others_alone():
    rng = np.random.default_rng(3313)
    K = population(rng, 10, "stiffness")
    bad = K.copy()
    bad[1, 0, 0] = np.nan  # not finite
    bad[3] = -bad[3]  # not positive semidefinite
    delta = 1e-6 * np.abs(bad[5]).max()
    bad[5, 0, 1] += delta  # not symmetric (its symmetric part unchanged)
    bad[5, 1, 0] -= delta
    bad[7] = coupled(2.0, 0.5, 0.35)  # needs 2 screw springs: types allow 0
    seeds = np.arange(10)
    letters = ["L"] * 6
    stack, failures = assert_equal_to_single(bad, "stiffness", "parallel", seeds, types=letters)
    assert failures == 4 and list(np.flatnonzero(~stack.ok)) == [1, 3, 5, 7]
    assert stack.messages[1].endswith("matrix entries must be finite")
    assert "not positive semidefinite" in stack.messages[3] and "not symmetric" in stack.messages[5]
    assert "needs 2 screw springs" in stack.messages[7] and isinstance(stack.errors[7], NoMechanismError)
    with pytest.raises(ValueError, match="no design"):
        stack.elements(1)
    alone = synthesize6_stack(K[[0, 2, 4, 6, 8, 9]], "stiffness", "parallel", seeds[[0, 2, 4, 6, 8, 9]], types=letters)
    for j, i in enumerate([0, 2, 4, 6, 8, 9]):  # the failures did not disturb the others
        assert alone.elements(j) == stack.elements(i)
    # the stacked validation: the same words as target6's, element by element
    T = targets6(bad, "stiffness")
    assert [str(e) if e is not None else None for e in T.errors] == [
        str(stack.errors[i]) if i in (1, 3, 5) else None for i in range(10)]


def test_reproducible_bit_for_bit():
    rng = np.random.default_rng(3314)
    K = population(rng, 12, "stiffness")
    seeds = rng.integers(0, 1000, 12)
    a = synthesize6_stack(K, "stiffness", "parallel", seeds, components=7, samples=8)
    b = synthesize6_stack(K.copy(), "stiffness", "parallel", seeds.copy(), components=7, samples=8)
    for name in ("values", "axes", "points", "pitches", "degeneracy", "epsilon", "screws", "ok"):
        assert getattr(a, name).tobytes() == getattr(b, name).tobytes(), name
    assert a.kinds.tolist() == b.kinds.tolist()
    c = synthesize6_stack(K, "stiffness", "parallel", seeds + 1, components=7, samples=8)
    assert c.values.tobytes() != a.values.tobytes()
    # a spec's design does not depend on its neighbours
    d = synthesize6_stack(K[::-1], "stiffness", "parallel", seeds[::-1], components=7, samples=8)
    assert d.values[::-1].tobytes() == a.values.tobytes()


def test_options_wrong_for_every_spec_raise():
    rng = np.random.default_rng(3315)
    K = population(rng, 3, "stiffness")
    seeds = np.arange(3)
    with pytest.raises(SpecError, match="expected L"):
        synthesize6_stack(K, "stiffness", "parallel", seeds, types=["L", "L", "L", "L", "L", "R"])
    with pytest.raises(SpecError, match="takes 6 to 12 components"):
        synthesize6_stack(K, "stiffness", "parallel", seeds, components=13)
    with pytest.raises(SpecError, match="fixed components: not yet in a stack of 6×6 targets"):
        synthesize6_stack(K, "stiffness", "parallel", seeds, fixed={0: ((0, 0, 0), (0, 0, 1))})
    with pytest.raises(SpecError, match="at most 3 screw springs"):
        synthesize6_stack(K, "stiffness", "parallel", seeds, types=["S"] * 4 + ["L"] * 2)
    with pytest.raises(SpecError, match="has no stiffness"):
        synthesize6_stack(K[:, :, :], "compliance", "parallel", seeds, rank=5)
    with pytest.raises(SpecError, match="seeds"):
        synthesize6_stack(K, "stiffness", "parallel", seeds[:2])


def test_an_invalid_element():
    """A stack whose one element is a wrong matrix (huge entries; a zero matrix): that element
    carries target6's words, the others are designed."""
    rng = np.random.default_rng(3316)
    K = population(rng, 4, "stiffness")
    K[2] = 1e301 * np.eye(6)
    K[3] = 0.0
    stack = synthesize6_stack(K, "stiffness", "parallel", np.arange(4))
    assert stack.ok.tolist() == [True, True, False, False]
    assert "outside the range csynth computes in" in stack.messages[2]
    assert "largest eigenvalue is not positive" in stack.messages[3]
    for i in (2, 3):
        with pytest.raises(SpecError) as info:
            target6(K[i], "stiffness")
        assert str(info.value) == stack.messages[i]


@pytest.mark.slow
@pytest.mark.parametrize("kind,form", [("parallel", "stiffness"), ("serial", "compliance")])
def test_stack_equals_single_calls_large(kind, form):
    rng = np.random.default_rng(3320 + (kind == "serial"))
    matrices = population(rng, 400, form)
    _, failures = assert_equal_to_single(matrices, form, kind, np.arange(400), components=6)
    assert failures == 0
