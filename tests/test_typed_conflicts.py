"""Physical conflicts of typed mechanisms and avoid_crossings with types: a chain's links join
consecutive revolute joints (a prismatic joint between them has no link length), a suspension's
line springs are judged by their attachment segments (a torsional spring has none); with
avoid_crossings a typed synthesis keeps candidates without conflicts when it draws some."""
from __future__ import annotations

import numpy as np
import pytest

import compliance_synth as cs
from compliance_synth.behaviour.target import target_of
from compliance_synth.design.conflicts import mechanism_conflicts
from compliance_synth.design.mechanism import Mechanism
from exact_checks import exact_epsilon

PAPER_C = np.array([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])


def _cross(a, b, c, d):
    """Whether segments ab and cd cross properly (an independent float test)."""
    def orient(p, q, r):
        return np.sign((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]))
    return orient(a, b, c) * orient(a, b, d) < 0 and orient(c, d, a) * orient(c, d, b) < 0


def test_a_link_across_a_prismatic_joint_is_judged():
    """J1 (0, 0) – [J2 prismatic] – J3 (2, 2) – J4 (2, 0) – J5 (0, 2): the links J1–J3 and J4–J5
    cross at (1, 1); the prismatic joint's drawing position plays no part."""
    geometry = [[0.0, 0.0], [1.0, 0.0], [2.0, 2.0], [2.0, 0.0], [0.0, 2.0]]
    types = ["revolute", "prismatic", "revolute", "revolute", "revolute"]
    mech = Mechanism.of("serial", target_of(PAPER_C, "compliance"), geometry, [1.0] * 5, types=types)
    found, texts, _ = mechanism_conflicts(mech, min_clearance=0.01)
    crossings = [c for c in found if c.how == "cross"]
    assert [c.components for c in crossings] == [("J1", "J3", "J4", "J5")]
    assert crossings[0].point == pytest.approx((1.0, 1.0))
    assert all("J2" not in c.components for c in found)


def test_a_torsional_spring_is_not_judged_its_line_springs_are():
    rows = [[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 1.0, 1.0]]
    att = [[[-1.0, 0.0], [1.0, 0.0]], [[0.0, -1.0], [0.0, 1.0]], None]
    mech = Mechanism.of("parallel", target_of(np.linalg.inv(PAPER_C), "stiffness"), rows, [1.0] * 3,
                        types=["line", "line", "torsional"], attachments=att)
    found, _, _ = mechanism_conflicts(mech, min_clearance=0.01)
    assert [c.components for c in found if c.how == "cross"] == [("S1", "S2")]


@pytest.mark.parametrize("kind, types", [("serial", ["R", "R", "P", "R", "R", "R"]),
                                         ("parallel", ["L", "L", "T", "L", "L", "L"])])
def test_avoid_crossings_with_types(kind, types):
    """30 seeds: without avoid_crossings some designs have conflicts (recounted here for the chains
    with an independent segment test); with it none has, each realizes its target exactly."""
    with_conflicts = {False: 0, True: 0}
    for seed in range(30):
        for avoid in (False, True):
            r = (cs.synthesize_serial(PAPER_C, types=types, seed=seed, avoid_crossings=avoid) if kind == "serial"
                 else cs.synthesize_parallel(np.linalg.inv(PAPER_C), types=types, seed=seed, avoid_crossings=avoid))
            found, _, _ = mechanism_conflicts(r.mechanism)
            with_conflicts[avoid] += bool(found)
            if kind == "serial":
                joints = r.positions[[t == "revolute" for t in r.types]]
                links = list(zip(joints[:-1], joints[1:]))
                crossing = any(_cross(*links[i], *links[j]) for i in range(len(links))
                               for j in range(i + 2, len(links)))
                assert not crossing or any(c.how == "cross" for c in found)
            if avoid:
                assert exact_epsilon(r, kind == "serial" and "compliance" or "stiffness") <= r.tau
    assert with_conflicts[False] >= 5 and with_conflicts[True] == 0
