"""The one Mechanism: its components, what reads a file into it, what takes it (the diagram)."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import compliance_synth as cs
from compliance_synth.design.components import Joint, Spring
from compliance_synth.behaviour.duality import PARALLEL, SERIAL
from compliance_synth.design.mechanism import Mechanism, from_synthesis
from compliance_synth.service.documents import mechanism_texts
from compliance_synth.schemas.mechanism import load_mechanism, validate_mechanism
from compliance_synth.schemas.yaml_loader import load_yaml_bytes, load_yaml_file
from compliance_synth.behaviour.target import target_of

ROOT = Path(__file__).resolve().parent.parent
C = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
K = [[6.0, -4.0, 2.0], [-4.0, 12.0, 10.0], [2.0, 10.0, 18.0]]
DOCS = {"serial": ROOT / "docs" / "paper-serial.mechanism.yaml",
        "parallel": ROOT / "docs" / "paper-parallel.mechanism.yaml"}


@pytest.mark.parametrize("kind, cls, type_", [("serial", Joint, "revolute"), ("parallel", Spring, "line")])
def test_the_reader_returns_a_planar_mechanism_of_typed_components(kind, cls, type_):
    mech = load_mechanism(DOCS[kind])
    assert isinstance(mech, Mechanism) and mech.space == "planar" and mech.mechanism == kind
    assert all(type(c) is cls and c.type == type_ and c.space == "planar" for c in mech.components)
    assert mech.types == (type_,) * mech.n and mech.names == tuple(c.name for c in mech.components)
    doc = load_yaml_file(DOCS[kind])
    items = doc[mech.kind.components]
    assert [c.value for c in mech.components] == [it[mech.kind.value_name] for it in items]
    assert mech.fixed == tuple(bool(it.get("fixed")) for it in items)
    # the derived arrays are the components' numbers, stacked
    assert np.array_equal(mech.geometry, np.array([c.row for c in mech.components]))
    assert np.array_equal(mech.elements, np.array([c.element for c in mech.components]))
    assert mech.extra["achieved"]["error"] == doc["achieved"]["error"]


def test_the_mechanism_and_its_components_are_frozen():
    mech = load_mechanism(DOCS["parallel"])
    with pytest.raises(dataclasses.FrozenInstanceError):
        mech.components = ()
    with pytest.raises(dataclasses.FrozenInstanceError):
        mech.components[0].value = 1.0
    for derived in (mech.geometry, mech.values, mech.attachments, mech.elements):
        with pytest.raises(ValueError):
            derived[0] = 0.0  # read-only
    assert isinstance(mech.components, tuple) and isinstance(mech.components[0].attachments, tuple)


def test_a_mechanism_holds_one_kind_of_component_and_values_for_all_or_none():
    t = target_of(C, "compliance")
    joints = [Joint(f"J{i + 1}", (float(i), 0.5 * i * i), 0.1) for i in range(5)]
    with pytest.raises(TypeError):
        Mechanism(PARALLEL, t, joints)  # springs expected
    assert Mechanism(SERIAL, t, joints).types == ("revolute",) * 5
    with pytest.raises(ValueError):
        Mechanism(SERIAL, t, [dataclasses.replace(joints[0], value=None), *joints[1:]])
    geometry_only = Mechanism.of("serial", t, [j.row for j in joints])
    assert geometry_only.values is None and geometry_only.fixed == (False,) * 5


@pytest.mark.parametrize("kind, n", [("serial", 3), ("parallel", 4), ("parallel", 5), ("serial", 8)])
def test_file_to_mechanism_to_document_is_the_same_bytes(kind, n, tmp_path):
    """Written, read back (the reader's Mechanism) and written again: byte for byte the file,
    including a record with null roles (three or four components)."""
    synthesize = cs.synthesize_serial if kind == "serial" else cs.synthesize_parallel
    path = tmp_path / "m.mechanism.yaml"
    cs.write_mechanism(synthesize(C if kind == "serial" else K, components=n, seed=1), path,
                       units={"length": "mm", "force": "N"})
    text, _, _ = mechanism_texts(load_mechanism(path), svg=False)
    assert text == path.read_text(encoding="utf-8")


def test_the_synthesized_and_the_read_mechanism_draw_the_same():
    from compliance_synth.diagram import render_svg

    r = cs.synthesize_serial(C, fixed={"J1": (-2, -2), "J5": (2, -2)}, seed=0)
    made = from_synthesis(r)
    text, svg, _ = mechanism_texts(made)
    read = validate_mechanism(load_yaml_bytes(text.encode()), "m.mechanism.yaml")
    assert render_svg(read) == svg


def test_the_diagram_takes_a_mechanism_and_nothing_else():
    from compliance_synth import diagram
    from compliance_synth.diagram import model

    doc = load_yaml_file(DOCS["serial"])  # a file's plain data is read by schemas, not drawn
    for draw in (diagram.render_svg, diagram.diagram_limits, diagram.diagram_panels):
        with pytest.raises(TypeError, match="Mechanism"):
            draw(doc)
    assert not hasattr(model.Mech, "from_dict") and not hasattr(model.Mech, "of")
    assert not any(hasattr(model, name) for name in ("_component_from_dict", "_target_normalization",
                                                     "_line_spec", "_joint_from_dict", "_spring_from_dict"))
    assert diagram.diagram_panels(load_mechanism(DOCS["serial"])) == ("main",)
