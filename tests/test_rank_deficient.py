"""Targets of rank 1 and 2 (rigid or free in a direction) through the API: which mixes of revolute /
prismatic joints and line / torsional springs realize each family (the rule of Sec. 2.3 as
compliance_synth.behaviour.mixes states it, and as the issue derived it), each result judged from
the elements and values it returns: ε = ‖F⁺(M̂ − M)F⁺ᵀ‖₂ ≤ τ_r, every element in the range (the kernel
kept), values > 0; the rank test and the spec's ``rank:``."""
from __future__ import annotations

import numpy as np
import pytest
from typer.testing import CliRunner

import compliance_synth as cs
from compliance_synth.behaviour.mixes import families, realizes
from compliance_synth.behaviour.rank import out_of_range, range_error, ranked_target
from compliance_synth.cli.main import app
from compliance_synth.errors import NoMechanismError, SpecError
from compliance_synth.tolerances import INCIDENCE_TOL

MIXES = [(1, 0), (2, 0), (3, 0), (0, 1), (0, 2), (0, 3), (1, 1), (2, 1), (1, 2)]


def _unit(rng):
    g = rng.standard_normal(2)
    return g / np.sqrt(g @ g)


def _sum(values, elements):
    return sum(v * np.outer(e, e) for v, e in zip(values, elements))


def _scale(rng):
    return 10.0 ** rng.uniform(-2, 2)


# Each family: (mechanism, rank, families() arguments, a target drawn from a realization).
def _serial_line(rng):  # rigid along a force line: revolute joints on a line L
    s = _scale(rng)  # one length unit: joints within 3 units of the origin, 4 units apart at most
    q, d = rng.uniform(-3, 3, 2) * s, _unit(rng)
    pts = [q + t * s * d for t in rng.uniform(-2, 2, 3)]
    return _sum(rng.uniform(0.2, 2, 3), [[p[1], -p[0], 1.0] for p in pts])


def _serial_xy(rng):  # rigid in rotation: an XY stage
    C = np.zeros((3, 3))
    C[:2, :2] = _sum(rng.uniform(0.2, 2, 2) * _scale(rng), [_unit(rng) for _ in range(2)])
    return C


def _serial_point(rng):  # rank 1: compliant only in rotation about one point
    p = rng.uniform(-3, 3, 2) * _scale(rng)
    return _sum([rng.uniform(0.2, 2)], [[p[1], -p[0], 1.0]])


def _serial_slide(rng):  # rank 1, c_φ = 0: along one direction
    n = _unit(rng)
    return _sum([rng.uniform(0.2, 2) * _scale(rng)], [[n[0], n[1], 0.0]])


def _parallel_pivot(rng):  # free to rotate about a virtual pivot p: lines through p
    p = rng.uniform(-3, 3, 2) * _scale(rng)
    ns = [_unit(rng) for _ in range(3)]
    return _sum(rng.uniform(0.2, 2, 3), [[n[0], n[1], p[0] * n[1] - p[1] * n[0]] for n in ns])


def _parallel_guide(rng):  # free to translate along n: parallel springs (perpendicular to n)
    d, s = _unit(rng), _scale(rng)
    return _sum(rng.uniform(0.2, 2, 3), [[d[0], d[1], m * s] for m in rng.uniform(-3, 3, 3)])


def _parallel_line(rng):  # rank 1: one line spring's behaviour
    n, p = _unit(rng), rng.uniform(-3, 3, 2) * _scale(rng)
    return _sum([rng.uniform(0.2, 2)], [[n[0], n[1], p[0] * n[1] - p[1] * n[0]]])


def _parallel_torsion(rng):  # rank 1, pure torsion
    return _sum([rng.uniform(0.2, 2) * _scale(rng)], [[0.0, 0.0, 1.0]])


FAMILIES = {
    "serial-line": ("serial", 2, {}, _serial_line),
    "serial-xy": ("serial", 2, {"infinity_only": True}, _serial_xy),
    "serial-point": ("serial", 1, {}, _serial_point),
    "serial-slide": ("serial", 1, {"infinity_only": True}, _serial_slide),
    "parallel-pivot": ("parallel", 2, {"couple_in_range": False}, _parallel_pivot),
    "parallel-guide": ("parallel", 2, {"couple_in_range": True}, _parallel_guide),
    "parallel-line": ("parallel", 1, {"couple_in_range": False}, _parallel_line),
    "parallel-torsion": ("parallel", 1, {"infinity_only": True}, _parallel_torsion),
}

# The issue's statements of the rule, independent of compliance_synth.behaviour.mixes.
STATED = [("serial-line", (1, 1), True), ("serial-line", (2, 0), True), ("serial-line", (0, 2), False),
          ("serial-line", (1, 2), False), ("serial-xy", (0, 2), True), ("serial-xy", (0, 3), True),
          ("serial-xy", (1, 1), False), ("serial-point", (1, 0), True), ("serial-point", (2, 0), False),
          ("serial-slide", (0, 1), True), ("parallel-pivot", (2, 0), True), ("parallel-pivot", (2, 1), False),
          ("parallel-guide", (1, 1), True), ("parallel-guide", (2, 1), True), ("parallel-guide", (0, 2), False),
          ("parallel-line", (1, 0), True), ("parallel-line", (0, 1), False),
          ("parallel-torsion", (0, 1), True), ("parallel-torsion", (1, 0), False)]


def _outcome(name, M, f, k, seed):
    mechanism, rank, _, _ = FAMILIES[name]
    letters = ("R", "P") if mechanism == "serial" else ("L", "T")
    types = [letters[0]] * f + [letters[1]] * k
    synth = cs.synthesize_serial if mechanism == "serial" else cs.synthesize_parallel
    try:
        r = synth(M, rank=rank, types=types, seed=seed)
    except NoMechanismError as exc:
        assert "the nearest mix that does" in str(exc) or "no mix realizes it" in str(exc), str(exc)
        return "refused"
    except SpecError as exc:  # fewer components than the rank
        assert f + k < rank, str(exc)
        return "refused"
    target = ranked_target(M, "compliance" if mechanism == "serial" else "stiffness", rank)
    eps = range_error(target, _sum(r.values, r.elements))  # recomputed from the numbers returned
    kept = np.max(out_of_range(target, r.elements)) <= INCIDENCE_TOL
    want = {"R": "revolute", "P": "prismatic", "L": "line", "T": "torsional"}
    typed = r.types == tuple(want[t] for t in types)
    return "realized" if eps <= r.tau and kept and np.all(r.values > 0) and typed else f"wrong ε={eps:.2e}"


@pytest.mark.parametrize("name,mix,stated", STATED, ids=[f"{n}-{f}F{k}I" for n, (f, k), _ in STATED])
def test_the_rule_states_what_the_issue_derived(name, mix, stated):
    mechanism, rank, args, _ = FAMILIES[name]
    assert realizes(families(mechanism, rank, **args), *mix) is stated


@pytest.mark.parametrize("name", list(FAMILIES))
def test_the_rule_is_what_synthesis_does(name):
    """Realized iff the rule says so, over every mix, on 4 seeded targets of the family."""
    mechanism, rank, args, draw = FAMILIES[name]
    rng = np.random.default_rng(sum(map(ord, name)))
    targets = [draw(rng) for _ in range(4)]
    for f, k in MIXES:
        want = "realized" if realizes(families(mechanism, rank, **args), f, k) else "refused"
        got = [_outcome(name, M, f, k, s) for s, M in enumerate(targets)]
        assert got == [want] * len(targets), (f, k, got)


@pytest.mark.slow
@pytest.mark.parametrize("name", list(FAMILIES))
def test_the_rule_over_fifty_targets_per_cell(name):
    mechanism, rank, args, draw = FAMILIES[name]
    rng = np.random.default_rng(1000 + sum(map(ord, name)))
    targets = [draw(rng) for _ in range(50)]
    for f, k in MIXES:
        want = "realized" if realizes(families(mechanism, rank, **args), f, k) else "refused"
        got = [_outcome(name, M, f, k, s) for s, M in enumerate(targets)]
        assert got == [want] * 50, (f, k, [g for g in got if g != want][:3])


def test_the_stage_rigid_in_rotation_needs_prismatic_joints():
    """An XY stage (c_φ = 0) of revolute joints: exit 3 naming prismatic joints; with them, the
    same bits for the same seed, other bits for another."""
    C = np.diag([0.01, 0.005, 0.0])
    with pytest.raises(NoMechanismError, match=r"types: \[P, P, P\]"):
        cs.synthesize_serial(C, rank=2, components=3)
    a, b = (cs.synthesize_serial(C, rank=2, types="PPP", seed=3) for _ in range(2))
    c = cs.synthesize_serial(C, rank=2, types="PPP", seed=4)
    assert a.elements.tobytes() == b.elements.tobytes() and a.elements.tobytes() != c.elements.tobytes()
    assert np.all(a.elements[:, 2] == 0.0) and a.rank == 2 and a.normalization is None


def test_the_rank_test():
    with pytest.raises(SpecError, match="third eigenvalue is 0.5 of the largest"):
        cs.synthesize_serial(np.diag([2.0, 1.0, 0.5]), rank=2)
    with pytest.raises(SpecError, match="rank 1"):
        cs.synthesize_serial(np.diag([2.0, 0.0, 0.0]), rank=2)
    with pytest.raises(SpecError, match="not positive semidefinite"):
        cs.synthesize_serial(np.diag([2.0, 1.0, -1e-3]), rank=2)
    with pytest.raises(SpecError, match="from 2 to 8"):
        cs.synthesize_serial(np.diag([2.0, 1.0, 0.0]), rank=2, components=1)
    # a tiny third eigenvalue (rounding of a rank-2 matrix written to 12 digits) passes
    C = _serial_line(np.random.default_rng(5))
    r = cs.synthesize_serial(np.round(C, 12), rank=2, components=3, seed=0)
    assert r.residual <= r.tau


def test_rank_in_a_spec(tmp_path):
    """``rank:`` validated with the spec (its own form only); a realizable one is exit 2 saying it
    cannot be written to a file yet; an unrealizable mix exit 3 naming the mix."""
    runner = CliRunner()

    def run(text):
        path = tmp_path / "spec.yaml"
        path.write_text(text)
        return runner.invoke(app, ["serial", str(path), "-o", str(tmp_path / "m.yaml")])

    xy = "mechanism: serial\ncompliance: [[0.01, 0, 0], [0, 0.005, 0], [0, 0, 0]]\nrank: 2\n"
    res = run(xy)
    assert res.exit_code == 3 and "types: [P, P, P, P, P]" in res.output
    res = run(xy + "types: [P, P, P]\n")
    assert res.exit_code == 0 and (tmp_path / "m.yaml").exists(), res.output
    (tmp_path / "m.yaml").unlink()
    res = run(xy.replace("compliance", "stiffness"))
    assert res.exit_code == 2 and "rank: a target of rank 2 is given as the compliance" in res.output
    assert not (tmp_path / "m.yaml").exists()
