"""Unit tests of compliance_synth/synthesis/naming.py: which free component takes which name (serial: the
shortest chain, ties by the whitened x of J1; parallel: axes by angle in [0, π)), over stacks."""
from __future__ import annotations

import itertools

import numpy as np

from compliance_synth.behaviour.duality import PARALLEL, SERIAL
from compliance_synth.synthesis.naming import assign_free_names
from compliance_synth.geometry.screws import twist_from_point, wrench_from_line

POSITIONS = np.array([[-2, -2], [-0.5, -0.5], [1, -0.5], [1, -52 / 17], [2, -2]])  # Sec. 6.1


def _length(P, order):
    return sum(np.hypot(*(P[a] - P[b])) for a, b in zip(order[:-1], order[1:]))


def test_serial_free_names_are_the_shortest_chain():
    rng = np.random.default_rng(0)
    slots = np.stack([rng.permutation(5) for _ in range(6)])  # (S, 5): the joints in shuffled slots
    E = twist_from_point(POSITIONS[slots])
    E_w = E * [1.0, 1.0, 1.0]  # a whitened frame that is the given one: ties by x itself
    order = assign_free_names(SERIAL, E, E_w, [])
    assert order.shape == (6, 5)
    best = min(_length(POSITIONS, p) for p in itertools.permutations(range(5)))
    for s in range(6):
        chain = slots[s][order[s]]  # paper joint index named J1..J5
        assert sorted(chain) == list(range(5))
        assert _length(POSITIONS, chain) <= best * (1 + 1e-12)
        # a chain and its reverse are equally long: J1 is the end with the smaller x
        assert POSITIONS[chain[0], 0] <= POSITIONS[chain[-1], 0]
    assert (slots[np.arange(6)[:, None], order] == slots[0][order[0]]).all()  # the same in every shuffle


def test_serial_fixed_names_keep_their_slots():
    E = twist_from_point(POSITIONS[[0, 4, 3, 1, 2]])[None]  # J1, J5 fixed in slots 0, 1; free J4, J2, J3
    order = assign_free_names(SERIAL, E, E, ["J1", "J5"])
    assert order[0, 0] == 0 and order[0, 4] == 1
    assert order[0].tolist() == [0, 3, 4, 2, 1]  # J1 J2 J3 J4 J5: the paper's chain


def test_parallel_free_names_by_axis_angle():
    angles_deg = np.array([[170, 10, 95, 45, 135], [-10, 80, 0, 30, 60]], float)  # -10° is 170°
    a = np.radians(angles_deg)
    E = wrench_from_line(np.zeros(a.shape + (2,)), np.stack([np.cos(a), np.sin(a)], -1))
    order = assign_free_names(PARALLEL, E, E, [])
    folded = np.mod(angles_deg, 180)
    for s in range(2):
        assert folded[s][order[s]].tolist() == sorted(folded[s])
    # one fixed (slot 0, named S3): the free ones S1, S2, S4, S5 in angle order
    order = assign_free_names(PARALLEL, E, E, ["S3"])
    assert order[:, 2].tolist() == [0, 0]
    for s in range(2):
        free = order[s][[0, 1, 3, 4]]
        assert folded[s][free].tolist() == sorted(folded[s][1:])
