"""The element kinds (duality.py): the serial/parallel difference as data."""
from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest

from compliance_synth.behaviour.duality import FORMS, KINDS, LINES, PARALLEL, POINTS, SERIAL
from compliance_synth.behaviour.frames import normalization

C_PAPER = np.array([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])


def test_the_kinds_compose_the_two_geometries_dually():
    assert (SERIAL.element, SERIAL.co_element) == (POINTS, LINES)
    assert (PARALLEL.element, PARALLEL.co_element) == (LINES, POINTS)
    assert KINDS == {"serial": SERIAL, "parallel": PARALLEL}
    assert FORMS == {"compliance": SERIAL, "stiffness": PARALLEL}
    assert SERIAL.names_of(3) == ("J1", "J2", "J3") and PARALLEL.names == ("S1", "S2", "S3", "S4", "S5")
    assert SERIAL.centre_name == "compliance centre Cc" and PARALLEL.centre_name == "stiffness centre Ck"
    assert SERIAL.value_unit("N", "mm") == "rad/(N·mm)" and PARALLEL.value_unit("N", "mm") == "N/mm"
    assert (SERIAL.zero_status, PARALLEL.zero_status) == ("rigid joint", "absent spring")


@pytest.mark.parametrize("kind", [SERIAL, PARALLEL])
def test_kinds_and_geometries_stay_one_object_when_pickled_or_copied(kind):
    assert pickle.loads(pickle.dumps(kind)) is kind and copy.deepcopy(kind) is kind
    assert pickle.loads(pickle.dumps(kind.element)) is kind.element
    assert {SERIAL: 1, PARALLEL: 2}[copy.copy(kind)] == (1 if kind is SERIAL else 2)


def test_a_geometry_is_itself_not_its_name():
    assert POINTS != "point" and LINES != "line" and POINTS != LINES and POINTS.name == "point"
    assert "point" not in {POINTS: 1} and SERIAL.dual is PARALLEL and PARALLEL.dual is SERIAL


def test_written_forms_round_trip():
    t = POINTS.from_written(np.array([[1.5, -2.0]]))
    assert t.tolist() == [[-2.0, -1.5, 1.0]] and POINTS.as_written(3.0 * t[0]) == [1.5, -2.0]
    w = LINES.from_written(np.array([[0.0, -0.5, 2.0, 0.0]]))
    assert LINES.as_written(-4.0 * w[0]) == {"point": [0.0, -0.5], "direction": [-1.0, 0.0]}
    assert POINTS.as_written(np.array([1.0, 0.0, 0.0])) is None
    assert LINES.as_written(np.array([0.0, 0.0, 1.0])) is None


def test_unit_scale_reach_and_maps():
    e = np.array([[2.0, -4.0, 2.0], [3.0, 4.0, 10.0]])
    assert np.array_equal(POINTS.unit(e) * POINTS.scale(e)[:, None], e)
    assert np.array_equal(LINES.scale(e), [np.hypot(2.0, -4.0), 5.0])
    assert POINTS.reach(POINTS.unit(e)).tolist() == [np.hypot(1.0, -2.0), np.hypot(0.3, 0.4)]
    assert LINES.reach(LINES.unit(e))[1] == 2.0
    n = normalization(C_PAPER, "compliance")
    assert SERIAL.element_map(n) is n.twist_map
    assert np.array_equal(SERIAL.co_element_map(n), PARALLEL.element_map(n))
    # incidences are kept: a point's twist and a line's wrench move by dual maps
    t, w = np.array([1.0, 2.0, 1.0]), np.array([2.0, -1.0, 0.0])
    assert abs(SERIAL.element_map(n) @ t @ (SERIAL.co_element_map(n) @ w) - t @ w) < 1e-12


@pytest.mark.parametrize("kind", [SERIAL, PARALLEL])
def test_random_draws_are_unit_screws_of_their_geometry(kind):
    rng = np.random.default_rng(0)
    e = kind.random_elements(rng, (4, 3))
    assert e.shape == (4, 3, 3) and np.allclose(kind.unit(e), e)
    f = kind.random_co_elements(rng, (2,))
    assert f.shape == (2, 3) and np.allclose(kind.unit_co(f), f)
