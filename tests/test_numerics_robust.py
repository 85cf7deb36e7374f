"""No numerical exception escapes, symmetry and singularity judged by τ.

Whatever the BLAS kernel makes of a singular candidate, csynth answers in its own terms: a
realized mechanism, exit 3 with a reason, or exit 2 for an invalid input — never a raw numpy
error (``LinAlgError``) and never an internal error.
"""
from __future__ import annotations

import numpy as np
import pytest

from compliance_synth import (CsynthError, InternalError, NoMechanismError, NumericallySingularError, SpecError,
                              compliance_from_stiffness, stiffness_from_compliance, synthesize_parallel,
                              synthesize_serial)
from compliance_synth.behaviour.target import check_behaviour
from population import CLASSES, envelope_case

C_PAPER = np.array([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])
K_PAPER = np.array([[6.0, -4.0, 2.0], [-4.0, 12.0, 10.0], [2.0, 10.0, 18.0]])

SERIAL_ROLES = ("l12", "l34", "l23", "l14", "J5")
PARALLEL_ROLES = ("T12", "T34", "T23", "l5", "T14")


def _line(rng, with_point=True):
    d = rng.normal(size=2)
    line = {"direction": [float(d[0]), float(d[1])]}
    if with_point:
        line["point"] = [float(x) for x in rng.normal(size=2)]
    return line


def _choice(rng, role):
    if role == "l14":  # direction only: l14 passes through P (Sec. 5.1)
        return _line(rng, with_point=False)
    if role in ("l12", "l34", "l23", "l5"):
        return _line(rng)
    if role == "T14":
        return {"x": float(rng.normal())} if rng.random() < 0.5 else {"y": float(rng.normal())}
    return [float(x) for x in rng.normal(size=2)]  # J5, T12, T34, T23


def _outcome(call):
    """'realized' / 'exit 3' / 'exit 2' for a call; an InternalError or any other exception fails."""
    try:
        result = call()
    except NoMechanismError as exc:
        assert str(exc), "exit 3 without a reason"
        return "exit 3"
    except InternalError as exc:
        pytest.fail(f"internal error: {exc}")
    except SpecError:
        return "exit 2"
    assert result.ok
    return "realized"


@pytest.mark.parametrize("kind", ["serial", "parallel"])
def test_random_construction_choices_never_crash(kind):
    """Random explicit choices over every role, alone and combined, with and without fixed
    components (40 per kind here; ``benchmarks`` or a hand run takes thousands)."""
    rng = np.random.default_rng(15)
    roles = SERIAL_ROLES if kind == "serial" else PARALLEL_ROLES
    seen = {}
    for trial in range(40):
        chosen = rng.choice(len(roles), size=int(rng.integers(1, 4)), replace=False)
        construction = {roles[i]: _choice(rng, roles[i]) for i in chosen}
        fixed = None
        if trial % 3 == 0:
            fixed = ({"J1": [-2.0, -2.0]} if kind == "serial"
                     else {"S1": {"point": [0.0, 0.0], "direction": [1.0, 0.2]}})
        if kind == "serial":
            got = _outcome(lambda: synthesize_serial(C_PAPER, fixed=fixed, construction=construction, seed=trial))
        else:
            got = _outcome(lambda: synthesize_parallel(K_PAPER, fixed=fixed, construction=construction, seed=trial))
        seen[got] = seen.get(got, 0) + 1
    assert seen.get("realized", 0) > 0, seen  # the battery reaches realizable choices too


def test_every_l14_direction_is_realized():
    """The filed case: l14 given by its direction alone (it passes through P, Sec. 5.1).  Its point at
    infinity used to be scaled as a finite joint (to NaN), so every completion was singular: 48 of
    48 directions crashed, then were refused; each is realized."""
    for k in range(48):
        a = np.pi * k / 48
        construction = {"l14": {"direction": [float(np.cos(a)), float(np.sin(a))]}}
        assert _outcome(lambda: synthesize_serial(C_PAPER, construction=construction, seed=k)) == "realized"


def test_a_construction_with_only_singular_completions_says_so():
    """l12 = l34: every completion is singular; exit 3 naming that, never a numpy error."""
    same = {"point": [0.0, 0.0], "direction": [1.0, 0.0]}
    with pytest.raises(NoMechanismError, match="8704 singular"):
        synthesize_serial(C_PAPER, construction={"l12": same, "l34": same})


@pytest.mark.parametrize("kind", ["serial", "parallel"])
def test_inverse_of_the_other_form_is_accepted_and_realized(kind):
    """``numpy.linalg.inv`` of a valid behaviour is skew at about u·κ: within τ, so accepted
    (symmetric part used) and realized, over every envelope class."""
    rng = np.random.default_rng(1500)
    for klass in CLASSES:
        for _ in range(6):
            C, fixed = envelope_case(rng, kind, klass)
            if kind == "serial":  # a serial spec given as a stiffness: inv of its compliance
                sym = check_behaviour(np.linalg.inv(C), "stiffness")  # raises if refused
                result = synthesize_serial(compliance_from_stiffness(sym), fixed=fixed, seed=3)
            else:  # a parallel spec given as a compliance: inv of its stiffness
                sym = check_behaviour(np.linalg.inv(stiffness_from_compliance(C)), "compliance")
                result = synthesize_parallel(stiffness_from_compliance(sym), fixed=fixed, seed=3)
            assert np.array_equal(sym, sym.T)
            assert result.ok


def test_a_larger_skew_part_is_refused_naming_epsilon_and_tau():
    C = C_PAPER.copy()
    C[0, 1] += 1e-6
    with pytest.raises(SpecError, match=r"not symmetric: .*ε = [0-9.e+-]+ > τ = [0-9.e+-]+"):
        check_behaviour(C, "compliance")
    C = C_PAPER.copy()
    C[0, 1] += 1e-17  # below the digits: accepted silently
    assert np.array_equal(check_behaviour(C, "compliance"), 0.5 * C + 0.5 * C.T)


@pytest.mark.parametrize("springs", [4, 5])
def test_springs_through_one_point_are_refused_as_singular(springs):
    """A stiffness of line springs whose axes all pass through one point has rank 2: whatever
    rounding makes of it, in any frame and units, it is exit 2 saying it is singular."""
    rng = np.random.default_rng(springs)
    for _ in range(200):
        p = rng.normal(size=2) * 10 ** rng.uniform(-3, 3)
        th = rng.uniform(0, np.pi, springs)
        d = np.stack([np.cos(th), np.sin(th)], axis=1)
        W = np.stack([d[:, 0], d[:, 1], p[0] * d[:, 1] - p[1] * d[:, 0]], axis=1)
        K = np.einsum("i,ij,ik->jk", rng.uniform(0.5, 2, springs) * 10 ** rng.uniform(-3, 3), W, W)
        with pytest.raises(SpecError, match="numerically singular|singular or nearly so"):
            check_behaviour(K, "stiffness")


def test_a_numerically_singular_frame_is_refused_by_tau():
    """τ > 1e-2: the entries fix the behaviour to worse than 1 % (the centre 1e6 ℓ from the
    origin: τ ≈ 5e-2); at 1e5 ℓ (τ ≈ 5e-4) it is accepted."""
    def moved(d):
        T = np.array([[1.0, 0.0, 0.6 * d], [0.0, 1.0, -0.8 * d], [0.0, 0.0, 1.0]])
        return T @ np.eye(3) @ T.T

    with pytest.raises(NumericallySingularError, match=r"numerically singular in this frame \(τ = "):
        check_behaviour(moved(1e6), "compliance")
    check_behaviour(moved(1e5), "compliance")


def test_the_api_raises_only_csynth_errors():
    """An exception the engine did not expect becomes an InternalError (a CsynthError)."""
    from compliance_synth.errors import guarded

    @guarded
    def broken():
        raise np.linalg.LinAlgError("Singular matrix")

    with pytest.raises(InternalError, match="internal error: LinAlgError: Singular matrix") as info:
        broken()
    assert isinstance(info.value, CsynthError) and info.value.exit_code == 2
