"""Drawings of spatial mechanisms (compliance_synth.diagram.spatial): the SVG of
both examples in docs/spatial/ is made, the same bytes on every run, names every element with its
value (and pitch), its labels do not overlap (measured in the drawn figure), and the committed
drawings are current; `csynth draw` and `csynth serial|parallel` write it."""
from __future__ import annotations

import re
from pathlib import Path
from xml.etree import ElementTree as ET

import matplotlib
import pytest
from matplotlib.text import Annotation, Text
from typer.testing import CliRunner

from compliance_synth.cli.main import app
from compliance_synth.diagram import render
from compliance_synth.diagram.spatial import LABEL_GID, label_text, place_labels, spatial_figure, spatial_items
from compliance_synth.diagram.svg import drawing_style
from compliance_synth.schemas.mechanism import load_any_mechanism
from conftest import pinned_bytes

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ("rcc", "wrist")


def example(name):
    return load_any_mechanism(ROOT / "docs" / "spatial" / f"{name}.mechanism.yaml")


def svg_texts(svg: str):
    return ["".join(t.itertext()) for t in ET.fromstring(svg).iter("{http://www.w3.org/2000/svg}text")]


def overlaps(boxes):
    """The pairs of boxes (x0, y0, x1, y1) that share some area."""
    return [(i, j) for i in range(len(boxes)) for j in range(i + 1, len(boxes))
            if min(boxes[i][2], boxes[j][2]) > max(boxes[i][0], boxes[j][0])
            and min(boxes[i][3], boxes[j][3]) > max(boxes[i][1], boxes[j][1])]


def drawn_labels(mech):
    """The labels of the drawn figure: (text, box in display points), each box its text's extent
    and its white box, measured after a full drawing."""
    with drawing_style():
        fig, renderer = spatial_figure(mech)
        fig.draw(renderer)
        out = []
        for ax in fig.axes:
            for t in ax.texts:
                if isinstance(t, Annotation) and (t.get_gid() or "").startswith(LABEL_GID):
                    box = Text.get_window_extent(t, renderer)
                    patch = t.get_bbox_patch().get_window_extent(renderer)
                    out.append((t.get_text(), (min(box.x0, patch.x0), min(box.y0, patch.y0),
                                               max(box.x1, patch.x1), max(box.y1, patch.y1))))
        return out


def test_overlap_measure_can_fail():
    """Control: the measure finds two boxes that share area, and not two that touch."""
    assert overlaps([(0, 0, 2, 2), (1, 1, 3, 3), (3, 3, 4, 4)]) == [(0, 1)]
    assert overlaps([(0, 0, 1, 1), (1, 0, 2, 1)]) == []


@pytest.mark.parametrize("name", EXAMPLES)
def test_drawing_is_made_deterministic_and_names_every_element(name):
    mech = example(name)
    svg = render(mech, "svg")
    assert svg.startswith("<?xml") and svg.rstrip().endswith("</svg>")
    assert render(mech, "svg") == svg  # the same bytes on every run
    assert "<dc:date>" not in svg
    texts = svg_texts(svg)
    items, _, _ = spatial_items(mech)
    for item in items:
        assert label_text(item, mech.units) in texts, item["name"]  # 3-D view: name, value (and pitch)
        assert texts.count(item["name"]) == 4, item["name"]  # its name in each projection and the table
    pitched = [label_text(i, mech.units) for i in items if i["kind"] == "screw"]
    assert all(", h = " in t and "m/rad" in t for t in pitched)
    assert len(pitched) == (2 if name == "wrist" else 0)
    assert any("centre p₀" in t for t in texts)
    assert {"projection on xy (along z)", "projection on xz (along y)", "projection on yz (along x)"} <= set(texts)


@pytest.mark.parametrize("name", EXAMPLES)
def test_labels_do_not_overlap(name):
    labels = drawn_labels(example(name))
    assert len(labels) == 4 * 6  # the 3-D view's and the three projections'
    pairs = overlaps([box for _, box in labels])
    print(f"{name}: {len(labels)} labels, {len(pairs)} overlapping pairs")
    assert pairs == [], [(labels[i][0], labels[j][0]) for i, j in pairs]


def test_placement_moves_a_label_off_another():
    """Two labels at the same anchor: the second goes elsewhere; the same input, the same places."""
    frame = (0, 0, 500, 500)
    req = [((250, 250), (40, 10), frame, [])] * 3
    first = place_labels(req)
    assert overlaps([b for _, b, _, _ in first]) == []
    assert place_labels(req) == first


@pytest.mark.parametrize("name", EXAMPLES)
@pinned_bytes
def test_committed_drawings_are_current(name):
    committed = (ROOT / "docs" / "spatial" / f"{name}.svg").read_text()
    made = render(example(name), "svg")
    made_with = re.search(r"Matplotlib v([0-9.]+)", committed)
    if made_with and made_with.group(1) == matplotlib.__version__:
        assert committed == made, "stale docs/spatial/: run `make diagrams`"
    else:  # another matplotlib draws other path bytes; the content must still agree
        assert sorted(svg_texts(committed)) == sorted(svg_texts(made)), "stale docs/spatial/: run `make diagrams`"


def test_csynth_draw_a_spatial_file_and_a_broken_one(tmp_path):
    out = tmp_path / "rcc.svg"
    res = CliRunner().invoke(app, ["draw", str(ROOT / "docs/spatial/rcc.mechanism.yaml"), "-o", str(out)])
    assert res.exit_code == 0, res.output
    assert out.read_text() == (ROOT / "docs/spatial/rcc.svg").read_text() or \
        sorted(svg_texts(out.read_text())) == sorted(svg_texts((ROOT / "docs/spatial/rcc.svg").read_text()))
    text = (ROOT / "docs/spatial/rcc.mechanism.yaml").read_text()
    broken = tmp_path / "broken.mechanism.yaml"
    broken.write_text(text.replace("direction: [0.0, 1.0, 0.0]", "direction: [0.0, 0.0]", 1))
    res = CliRunner().invoke(app, ["draw", str(broken), "-o", str(tmp_path / "b.svg")])
    assert res.exit_code == 2 and len(res.stderr.splitlines()) == 1, res.output
    assert res.stderr.startswith(str(broken)) and "springs[1].direction" in res.stderr
    assert not (tmp_path / "b.svg").exists()
    res = CliRunner().invoke(app, ["draw", str(ROOT / "docs/spatial/rcc.mechanism.yaml"), "-o",
                                   str(tmp_path / "v.svg"), "--view", "build"])
    assert res.exit_code == 2 and len(res.stderr.splitlines()) == 1 and "--view" in res.stderr, res.output
    # a file that does not realize its target is drawn, the title saying so
    tampered = tmp_path / "tampered.mechanism.yaml"
    tampered.write_text(text.replace("stiffness: 5000.0", "stiffness: 5100.0", 1))
    res = CliRunner().invoke(app, ["draw", str(tampered), "-o", str(tmp_path / "t.svg")])
    assert res.exit_code == 0, res.output
    assert any(t.startswith("Spatial parallel mechanism") and "not realized: ε = " in t
               for t in svg_texts((tmp_path / "t.svg").read_text()))


def test_synthesis_writes_the_drawing_beside_the_file(tmp_path):
    spec = str(ROOT / "docs/spatial/wrist.yaml")
    res = CliRunner().invoke(app, ["parallel", spec, "-o", str(tmp_path / "w.mechanism.yaml")])
    assert res.exit_code == 0 and "wrote" in res.stdout and "w.svg" in res.stdout, res.output
    drawn = (tmp_path / "w.svg").read_text()
    assert drawn == render(load_any_mechanism(tmp_path / "w.mechanism.yaml"), "svg")
    res = CliRunner().invoke(app, ["parallel", spec, "-o", str(tmp_path / "n.mechanism.yaml"), "--no-svg"])
    assert res.exit_code == 0 and not (tmp_path / "n.svg").exists(), res.output
    res = CliRunner().invoke(app, ["serial", spec, "-o", str(tmp_path / "s.mechanism.yaml"), "--svg",
                                   str(tmp_path / "chain.svg")])
    assert res.exit_code == 0 and (tmp_path / "chain.svg").exists() and not (tmp_path / "s.svg").exists()
    assert any(t.startswith("Spatial serial mechanism") for t in svg_texts((tmp_path / "chain.svg").read_text()))
