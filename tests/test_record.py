"""Unit tests of compliance_synth/design/record.py: the construction record of a synthesized mechanism —
the paper's own roles, lines, points and γ′ for the Section 6 examples, and for a mechanism the
sampler drew, a record that is the paper's construction of it — over stacks ``()``, ``(4,)``, ``(2, 3)``."""
from __future__ import annotations

import numpy as np
import pytest

from compliance_synth import synthesize_parallel, synthesize_serial
from compliance_synth.behaviour.duality import LINES, POINTS
from compliance_synth.design.record import construction_record
from compliance_synth.synthesis.core import SynthesisStack
from compliance_synth.geometry.screws import twist_from_point, unit_twist, unit_wrench, wrench_from_line

from conftest import C_PAPER, K_PAPER

# record.py indexes a stack by its flat element index (a (2, 3) stack failed there once).
SHAPES = [(), (4,), (2, 3)]
SERIAL_FIXED = {"J1": [-2.0, -2.0], "J5": [2.0, -2.0]}
SERIAL_CONSTRUCTION = {"l12": {"point": [-2.0, -2.0], "direction": [1.0, 1.0]},
                       "l34": {"point": [1.0, 0.0], "direction": [0.0, 1.0]},
                       "l23": {"point": [0.0, -0.5], "direction": [1.0, 0.0]}}
PARALLEL_CONSTRUCTION = {"T12": [1.0, -2.0], "T34": [2.0, -2.0], "T23": [2.0, -4.0],
                         "l5": {"point": [0.0, -0.5], "direction": [1.0, 0.0]}, "T14": {"x": 1.0}}
J4 = [1, -52 / 17]


def _targets(M, shape, rng):
    m = rng.uniform(0.5, 2.0, shape)
    return np.asarray(m)[..., None, None] * M, np.asarray(m)


def _indices(shape):
    return range(int(np.prod(shape, dtype=int))) if shape else [0]


def _one(r, i):
    """Element ``i`` of a stack, or the single result itself."""
    return r.take(i) if isinstance(r, SynthesisStack) else r


def _wrench(line):
    return wrench_from_line(line["point"], line["direction"])


def _on(line, point, atol=1e-12):
    """The point lies on the recorded line (distance, as both are unit screws)."""
    assert abs(float(_wrench(line) @ twist_from_point(point))) <= atol, (line, point)


@pytest.mark.parametrize("shape", SHAPES, ids=str)
def test_serial_61_record(shape):
    M, m = _targets(C_PAPER, shape, np.random.default_rng(61))
    r = synthesize_serial(M, fixed=SERIAL_FIXED, construction=SERIAL_CONSTRUCTION)
    assert np.all(r.ok)
    for i, mi in zip(_indices(shape), np.broadcast_to(m, shape).reshape(-1)):
        rec = construction_record(_one(r, i))
        assert rec["roles"] == {f"J{j}": f"J{j}" for j in range(1, 6)}  # the paper's own roles
        pts = rec["points"]
        np.testing.assert_allclose(pts["T12"], [49 / 33, -52 / 33], atol=1e-14)  # 1.484848, -1.575758
        np.testing.assert_allclose(pts["T34"], [3, -7 / 3], atol=1e-14)
        np.testing.assert_allclose(pts["T23"], [29 / 18, -7 / 3], atol=1e-14)
        np.testing.assert_allclose(pts["P"], [5 / 6, -3], atol=1e-14)
        lines = rec["lines"]
        for name, through in (("l12", ([-2, -2], [-0.5, -0.5])), ("l34", ([1, -0.5], J4)),
                              ("l23", ([-0.5, -0.5], [1, -0.5])), ("l14", ([-2, -2], J4))):
            for p in through:
                _on(lines[name], p)
        _on(lines["l14"], pts["P"])
        assert rec["ratio"] == pytest.approx(-0.12 * mi, rel=1e-13)  # γ′ (unit screws) is linear in C


@pytest.mark.parametrize("shape", SHAPES, ids=str)
def test_parallel_62_record(shape):
    M, m = _targets(K_PAPER, shape, np.random.default_rng(62))
    r = synthesize_parallel(M, construction=PARALLEL_CONSTRUCTION)
    assert np.all(r.ok)
    for i, mi in zip(_indices(shape), np.broadcast_to(m, shape).reshape(-1)):
        rec = construction_record(_one(r, i))
        assert rec["roles"] == {f"S{j}": f"S{j}" for j in range(1, 6)}
        pts = rec["points"]
        for name, want in (("T12", [1, -2]), ("T34", [2, -2]), ("T23", [2, -4]), ("T14", [1, -8 / 7])):
            np.testing.assert_allclose(pts[name], want, atol=1e-14)
        lines = rec["lines"]
        _on(lines["l5"], [0, -0.5])
        _on(lines["l5"], [7, -0.5])
        # w_ij = K t_ij: the lines of NOTES.md
        for name, (p, d) in (("w12", ([1 / 3, 1 / 3], [-1, 1])), ("w34", ([0.9, -0.3], [-1, -3])),
                             ("w23", ([-0.1, -0.7], [-7, 1]))):
            _on(lines[name], p)
            n = np.asarray(lines[name]["direction"])
            assert abs(n[0] * d[1] - n[1] * d[0]) / np.hypot(*d) < 1e-14, name
        _on(lines["l_t"], pts["T14"])
        assert rec["ratio"] == pytest.approx(-56 / 9 * mi, rel=1e-13)


def _check_serial_record(C, positions, rec):
    """The record is the paper's construction (Sec. 5.1) of these joints in its roles."""
    J = {name: positions[int(name[1]) - 1] for name in ("J1", "J2", "J3", "J4", "J5")}
    role = {r: J[c] for r, c in rec["roles"].items()}
    assert sorted(rec["roles"].values()) == sorted(J)
    lines, pts = rec["lines"], rec["points"]
    for name, (a, b) in {"l12": ("J1", "J2"), "l34": ("J3", "J4"), "l23": ("J2", "J3"), "l14": ("J1", "J4")}.items():
        _on(lines[name], role[a], atol=1e-9)
        _on(lines[name], role[b], atol=1e-9)
    for name, line in (("T12", "l12"), ("T34", "l34"), ("T23", "l23")):
        t = unit_twist(C @ _wrench(lines[line]))
        np.testing.assert_allclose(pts[name], [-t[1], t[0]], atol=1e-9)
    p = unit_twist(C @ _wrench(lines["l23"]) - rec["ratio"] * twist_from_point(role["J5"]))
    np.testing.assert_allclose(pts["P"], [-p[1], p[0]], atol=1e-9)
    _on(lines["l14"], pts["P"], atol=1e-9)


def test_records_of_drawn_serial_mechanisms_are_their_construction():
    M = np.stack([C_PAPER, 3 * C_PAPER, C_PAPER * [[1, 1, 0.5], [1, 1, 0.5], [0.5, 0.5, 1]] + 0.2 * np.eye(3),
                  C_PAPER])
    r = synthesize_serial(M, seed=np.array([1, 2, 3, 4]))
    assert np.all(r.ok)
    for i in range(4):
        rec = construction_record(_one(r, i))
        _check_serial_record(M[i], r.positions[i], rec)
    # the roles are those whose construction points are farthest from infinity: not the names here
    assert any(rec["roles"] != {f"J{j}": f"J{j}" for j in range(1, 6)} for rec in
               (construction_record(_one(r, i)) for i in range(4)))


def test_records_of_drawn_parallel_mechanisms_are_their_construction():
    M = np.stack([K_PAPER, 0.1 * K_PAPER])
    r = synthesize_parallel(M, seed=np.array([5, 6]))
    assert np.all(r.ok)
    for i in range(2):
        rec = construction_record(_one(r, i))
        S = {f"S{j + 1}": wrench_from_line(r.points[i, j], r.directions[i, j]) for j in range(5)}
        role = {k: S[v] for k, v in rec["roles"].items()}
        pts, lines = rec["points"], rec["lines"]
        for name, (a, b) in {"T12": ("S1", "S2"), "T34": ("S3", "S4"), "T23": ("S2", "S3"), "T14": ("S1", "S4")}.items():
            t = unit_twist(np.cross(role[a], role[b]))
            np.testing.assert_allclose(pts[name], [-t[1], t[0]], atol=1e-9)
        w5 = unit_wrench(role["S5"])
        l5 = _wrench(lines["l5"])
        np.testing.assert_allclose(l5 * np.sign(l5 @ w5), w5, atol=1e-12)
        lt = M[i] @ twist_from_point(pts["T23"]) - rec["ratio"] * _wrench(lines["l5"])
        assert abs(float(unit_wrench(lt) @ twist_from_point(pts["T14"]))) < 1e-9  # l_t through T14


def test_record_for_five_components_the_literature_for_three_and_four_and_at_infinity_is_none():
    four = construction_record(synthesize_serial(C_PAPER, seed=0, components=4))
    assert four["roles"] is None and four["statement"].startswith("four joints") and len(four["points"]) == 6
    assert construction_record(synthesize_parallel(K_PAPER, seed=0, components=6)) is None
    assert POINTS.as_written(np.array([1.0, 2.0, 0.0])) is None and POINTS.as_written(np.array([np.nan, 0, 1])) is None
    assert POINTS.as_written(np.array([-4.0, -2.0, 2.0])) == [1.0, -2.0]
    assert LINES.as_written(np.array([0.0, 0.0, 1.0])) is None
    assert LINES.as_written(np.array([2.0, 0.0, 2.0])) == {"point": [0.0, -1.0], "direction": [1.0, 0.0]}


def _conditioning(kind, M_w, E_w, order):
    """How far from infinity the construction points and lines of one role assignment are (the
    smallest of |t₃|/|t| over points and |n|/|w| over lines), in the whitened frame."""
    from compliance_synth.geometry.construction import construct

    e = E_w[list(order)]
    f12, f34, f23, f14 = (np.cross(e[a], e[b]) for a, b in ((0, 1), (2, 3), (1, 2), (0, 3)))
    _, it = construct(M_w, f12, f34, e[4], f23, f14=f14)
    point = lambda v: abs(v[2]) / np.linalg.norm(v)  # noqa: E731
    line = lambda v: np.linalg.norm(v[:2]) / np.linalg.norm(v)  # noqa: E731
    el, co = (point, line) if kind == "serial" else (line, point)
    return min([el(it[k]) for k in ("g12", "g34", "g23", "p")] + [co(it[k]) for k in ("f12", "f34", "f23", "f14")])


@pytest.mark.parametrize("kind", ["serial", "parallel"])
def test_drawn_roles_are_the_best_conditioned_assignment(kind):
    import itertools

    synth, M = (synthesize_serial, C_PAPER) if kind == "serial" else (synthesize_parallel, K_PAPER)
    r = synth(np.stack([M, 2 * M]), seed=np.array([3, 8]))
    for i in range(2):
        M_w, E_w = r.whitened[0][i], r.whitened[1][i]
        M_w = M_w / np.trace(M_w)
        with np.errstate(all="ignore"):
            quality = {p: _conditioning(kind, M_w, E_w, p) for p in itertools.permutations(range(5))}
        best = max(quality.values())
        names = [n for n in r.names]
        roles = construction_record(_one(r, i))["roles"]
        chosen = tuple(names.index(roles[n]) for n in names)
        assert quality[chosen] >= best * (1 - 1e-12), (chosen, quality[chosen], best)
