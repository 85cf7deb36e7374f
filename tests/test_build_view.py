"""The build view, the workspace in both views, far construction points at
the panel's edge, and the diagram of a file that does not realize its target.

The build view's text is read back from the SVG (text stays text) and compared with the numbers of
the mechanism file, to the digits the drawing shows: every joint's or attachment point's
coordinates, every value (with its unit), every link or spring length, and the centre.
"""
from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from compliance_synth.cli.main import app
from compliance_synth.cli.pipeline import synthesize_spec
from population import compliance_with, stiffness_with
from shipped import PLANAR_EXAMPLES

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = PLANAR_EXAMPLES  # the spatial ones: tests/test_spatial_examples.py
SVG_NS = "{http://www.w3.org/2000/svg}"
NUM = r"-?\d+(?:\.\d+)?(?:e[-+]\d+)?"


def _texts(svg: str):
    """The text of every Text drawn in ``svg``: its lines (a ``<text>`` each, in the Text's group)
    joined back where the placer broke a long label (``placement.line_variants``): a line break
    stands for a double space, or, after a comma, for the space that followed it."""
    root = ET.fromstring(svg.encode("utf-8"))
    texts = []
    for group in root.iter(f"{SVG_NS}g"):
        lines = ["".join(t.itertext()) for t in group.findall(f"{SVG_NS}text")]
        if lines:
            text = lines[0]
            for line in lines[1:]:
                text += (" " if text.endswith(",") else "  ") + line
            texts.append(text)
    return texts


def _decimals_of(s: str) -> int:
    return len(s.split(".")[1]) if "." in s else 0


def _close(shown: str, true: float, extent: float) -> bool:
    """``shown`` (fixed decimals) is ``true`` rounded to its digits, and those digits resolve at
    least 4 significant digits of the mechanism's extent."""
    step = 10.0 ** -_decimals_of(shown)
    resolves = extent == 0 or step <= extent / 1000 * 1.0000001  # all drawn at one point: nothing to resolve
    return resolves and abs(float(shown) - true) <= 0.5 * step * (1 + 1e-9) + 1e-12 * abs(true)


def _close_value(shown: str, true: float) -> bool:
    """4 significant digits."""
    return abs(float(shown) - true) <= 5.0001e-4 * abs(true)


def _pairs(texts):
    """Every "(x, y)" in the texts, as the two strings."""
    return [m.groups() for t in texts for m in re.finditer(rf"\(({NUM}), ({NUM})\)", t)]


def check_build_text(doc: dict, svg: str):
    """The build view ``svg`` shows every component's coordinates and value, the lengths and the
    centre of the mechanism file ``doc`` (its plain data) to the shown digits."""
    texts = _texts(svg)
    units = doc.get("units") or {}
    lu = units.get("length")
    serial = doc["mechanism"] == "serial"
    items = doc["joints"] if serial else doc["springs"]
    if serial:
        pts = np.array([j["position"] for j in items], float)
    else:
        pts = np.array([p for s in items for p in ([s["point"]] + list(s.get("attachments") or []))], float)
    extent = float(np.max(np.ptp(pts, axis=0)))
    pairs = _pairs(texts)
    for item in items:
        name = item["name"]
        label = [t for t in texts if t.startswith(name + " ") and (" c = " in t or " k = " in t or t.endswith(")"))]
        assert label, (name, texts)
        label = label[0]
        key, vunit = ("c", units.get("compliance")) if serial else ("k", units.get("stiffness"))
        vunit = {"prismatic": units.get("prismatic_compliance"),
                 "torsional": units.get("torsional_stiffness")}.get(item.get("type"), vunit)
        if item.get("compliance" if serial else "stiffness") is not None:
            value = item["compliance" if serial else "stiffness"]
            m = re.search(rf" {key} = ({NUM})( \S+)?", label)
            assert m and _close_value(m.group(1), value), (label, value)
            if vunit:
                assert m.group(2) == f" {vunit}", (label, vunit)
        if serial:
            m = re.match(rf"{name} (?:prismatic at )?\(({NUM}), ({NUM})\)", label)
            assert m, label
            for shown, true in zip(m.groups(), item["position"]):
                assert _close(shown, true, extent), (label, item["position"])
        elif item.get("type") == "torsional":  # a spiral at its point: no attachments, no length
            assert " L = " not in label, label
        else:
            for a in item["attachments"]:
                assert any(_close(x, a[0], extent) and _close(y, a[1], extent) for x, y in pairs), (name, a, pairs)
            length = math.dist(*item["attachments"])
            m = re.search(rf" L = ({NUM})( \S+)?", label)
            assert m and _close(m.group(1), length, extent), (label, length)
            if lu:
                assert m.group(2) == f" {lu}"
    if serial:  # each link's length, between consecutive joints, with the length unit
        shown = [m.group(1) for t in texts if (m := re.fullmatch(rf"({NUM})" + (f" {re.escape(lu)}" if lu else ""), t))]
        for a, b in zip(items[:-1], items[1:]):
            if "prismatic" in (a.get("type"), b.get("type")):  # a slider's position is where it is drawn only
                continue
            length = math.dist(a["position"], b["position"])
            assert any(_close(s, length, extent) for s in shown), (length, shown)
    if "rank" in doc["target"]:  # a target of rank 1 or 2 has no centre to show
        return
    centre = doc["target"]["centre"]
    cname = "Cc" if serial else "Ck"
    label = [t for t in texts if t.startswith(cname + " (")]
    assert label, texts
    m = re.match(rf"{cname} \(({NUM}), ({NUM})\)", label[0])
    assert all(_close(s, c, extent) for s, c in zip(m.groups(), centre)), (label, centre)


def _synthesize(spec, view):
    o = synthesize_spec(spec, None, svg=True, svg_view=view)
    assert o.status == "realized", o.message
    return yaml.safe_load(o.mechanism_text), o.svg_text


@pytest.fixture(scope="module")
def examples_build():
    return {spec.stem: _synthesize(spec, "build") for spec in EXAMPLES}


@pytest.mark.parametrize("name", [s.stem for s in EXAMPLES])
def test_the_build_view_shows_every_example_as_written(examples_build, name):
    doc, svg = examples_build[name]
    check_build_text(doc, svg)
    # the workspace is drawn exactly when the example has one
    assert ('id="workspace' in svg) == ("workspace" in (doc.get("settings") or {}))


def _population_spec(i: int, tmp: Path) -> Path:
    """Seeded spec i of 10: both kinds, 3 to 8 components, units or none, half with a workspace."""
    rng = np.random.default_rng(2000 + i)
    kind = "serial" if i % 2 == 0 else "parallel"
    scale = 10 ** rng.uniform(-2, 2)
    make = compliance_with if kind == "serial" else stiffness_with
    matrix, centre, ell = make(rng, 10 ** rng.uniform(0, 1.5), rng.uniform(0, 2), length_scale=scale)
    spec = {"mechanism": kind, "compliance" if kind == "serial" else "stiffness": matrix.tolist(),
            "components": 3 + i % 6, "seed": i}
    if i % 3 != 2:
        spec["units"] = {"length": "mm", "force": "N"}
    if i % 2 == 1 or i == 4:
        r = 6 * ell
        spec["workspace"] = {"box": {"min": [float(centre[0] - r), float(centre[1] - r)],
                                     "max": [float(centre[0] + r), float(centre[1] + r)]}}
    path = tmp / f"pop{i}.yaml"
    path.write_text(yaml.safe_dump(spec))
    return path


@pytest.fixture(scope="module")
def population(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("pop")
    out = []
    for i in range(10):
        spec = _population_spec(i, tmp)
        doc, build = _synthesize(spec, "build")
        _, construction = _synthesize(spec, "construction")
        out.append((yaml.safe_load(spec.read_text()), doc, build, construction))
    return out


@pytest.mark.parametrize("i", range(10))
def test_the_build_view_shows_a_seeded_population_as_written(population, i):
    spec, doc, build, _ = population[i]
    check_build_text(doc, build)


@pytest.mark.parametrize("i", range(10))
def test_the_workspace_is_drawn_in_both_views_when_given(population, i):
    spec, doc, build, construction = population[i]
    has = "workspace" in spec
    assert ('<g id="workspace">' in build) == has
    assert ('<g id="workspace">' in construction) == has
    assert ("workspace" in (doc.get("settings") or {})) == has


def test_both_views_side_by_side(population):
    spec = next(p for p in population if "workspace" in p[0])[0]
    from compliance_synth.diagram import render_svg
    from compliance_synth.design.options import SynthesisOptions
    from compliance_synth.schemas.mechanism import validate_mechanism

    doc = next(p for p in population if "workspace" in p[0])[1]
    mech = validate_mechanism(doc, "doc")
    assert isinstance(mech.settings, SynthesisOptions) and mech.settings.workspace.spec == spec["workspace"]
    svg = render_svg(mech, "both")
    assert '<g id="workspace">' in svg and '<g id="workspace-build">' in svg
    check_build_text(doc, svg)
    texts = _texts(svg)
    assert any("build view, to scale" in t for t in texts)
    assert any(t.startswith("Serial mechanism (") or t.startswith("Parallel mechanism (") for t in texts)


def test_a_hand_written_file_carries_its_workspace():
    from compliance_synth.diagram import render_svg
    from compliance_synth.schemas.mechanism import validate_mechanism

    doc = {"mechanism": "serial", "target": {"compliance": [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34],
                                                             [-0.32, -0.34, 0.28]]},
           "joints": [{"name": f"J{k + 1}", "position": p} for k, p in
                      enumerate([[-2, -2], [-0.5, -0.5], [1, -0.5], [1, -3], [2, -2]])],
           "settings": {"workspace": {"disk": {"centre": [0, -1], "radius": 4}}}}
    mech = validate_mechanism(doc, "hand.mechanism.yaml")
    assert '<g id="workspace">' in render_svg(mech) and '<g id="workspace">' in render_svg(mech, "build")
    doc["settings"]["workspace"] = {"disk": {"centre": [0, -1], "radius": -4}}  # invalid: refused, named
    from compliance_synth.schemas.common import SchemaError

    with pytest.raises(SchemaError, match=r"^hand.mechanism.yaml: settings.workspace: disk.radius: radius must be positive"):
        validate_mechanism(doc, "hand.mechanism.yaml")


def test_far_construction_points_are_arrows_at_the_edge_with_coordinates():
    from compliance_synth.diagram import diagram_limits
    from compliance_synth.schemas.mechanism import validate_mechanism
    from compliance_synth.service.outputs import diagram_of

    mech = ROOT / "docs" / "paper-parallel.mechanism.yaml"  # T23 1.4 spreads away: drawn in place
    doc, svg = _synthesize(ROOT / "examples" / "linear-flexure-guide.yaml", "construction")
    t23 = doc["construction"]["points"]["T23"]
    xmin, xmax, ymin, ymax = diagram_limits(validate_mechanism(doc, "linear-flexure-guide.mechanism.yaml"))
    assert not (ymin <= t23[1] <= ymax)  # left out of the panel: the springs fill more of it
    att = np.array([a for s in doc["springs"] for a in s["attachments"]])
    assert np.ptp(att[:, 1]) >= 0.3 * (ymax - ymin)  # (with T23: 0.24)
    texts = _texts(svg)
    assert f"T23 at ({t23[0]:.4g}, {t23[1]:.4g}) mm" in texts
    assert "T12" in texts  # near enough: drawn where it is
    paper = _texts(diagram_of(mech, "x.svg"))
    assert "T23" in paper and not any(t.startswith("T23 at") for t in paper)


def _moved(tmp: Path) -> tuple[Path, Path]:
    """A realized RCC file and the same with J3 moved by 1 mm (the file is in m)."""
    doc, _ = _synthesize(ROOT / "examples" / "rcc-peg-in-hole.yaml", "construction")
    good = tmp / "rcc.mechanism.yaml"
    good.write_text(yaml.safe_dump(doc))
    doc["joints"][2]["position"][0] += 0.001
    bad = tmp / "moved.mechanism.yaml"
    bad.write_text(yaml.safe_dump(doc))
    return good, bad


@pytest.mark.parametrize("view", ["construction", "build", "both"])
def test_draw_of_a_file_that_does_not_realize_says_so_and_omits_its_construction(tmp_path, view):
    from compliance_synth import verify

    good, bad = _moved(tmp_path)
    eps = verify(bad)["epsilon"]
    out = tmp_path / "d.svg"
    r = CliRunner().invoke(app, ["draw", str(bad), "-o", str(out), "--view", view])
    assert r.exit_code == 0, r.output
    texts = _texts(out.read_text())
    titles = [t for t in texts if "not realized" in t]
    assert titles and all(t.endswith(f"not realized (ε = {eps:.2e})") for t in titles)
    assert not any(t in ("T12", "T34", "T23", "P") for t in texts)  # the original's construction points
    r = CliRunner().invoke(app, ["draw", str(good), "-o", str(out), "--view", view])
    assert r.exit_code == 0 and not any("not realized" in t for t in _texts(out.read_text()))


def test_an_unknown_view_is_exit_2(tmp_path):
    good = ROOT / "docs" / "paper-serial.mechanism.yaml"
    r = CliRunner().invoke(app, ["draw", str(good), "-o", str(tmp_path / "d.svg"), "--view", "plan"])
    assert r.exit_code == 2 and "--view 'plan'" in r.output and not (tmp_path / "d.svg").exists()
    r = CliRunner().invoke(app, ["serial", str(ROOT / "examples" / "paper-serial.yaml"), "-o",
                                 str(tmp_path / "m.yaml"), "--svg-view", "plan"])
    assert r.exit_code == 2 and not (tmp_path / "m.yaml").exists()


def test_svg_view_on_synthesis_writes_the_build_view(tmp_path):
    r = CliRunner().invoke(app, ["serial", str(ROOT / "examples" / "paper-serial.yaml"), "-o",
                                 str(tmp_path / "m.mechanism.yaml"), "--svg-view", "build"])
    assert r.exit_code == 0, r.output
    svg = (tmp_path / "m.svg").read_text()
    check_build_text(yaml.safe_load((tmp_path / "m.mechanism.yaml").read_text()), svg)
    r = CliRunner().invoke(app, ["draw", str(tmp_path / "m.mechanism.yaml"), "-o", str(tmp_path / "d.svg"),
                                 "--view", "build"])
    assert (tmp_path / "d.svg").read_text() == svg  # draw of the file: the synthesis' own build view


def test_the_build_view_values_show_the_four_digits_its_legend_promises(tmp_path):
    """A value of 0.08 reads 0.08000 and 836 reads 836.0 in the build view (construction view as before)."""
    from compliance_synth.diagram.panel import sig4

    assert [sig4(v) for v in (0.08, 836.0, 1278.3, 0.001088)] == ["0.08000", "836.0", "1278", "0.001088"]
    res = CliRunner().invoke(app, ["serial", str(ROOT / "examples" / "paper-serial.yaml"), "-o",
                                   str(tmp_path / "m.yaml"), "--svg", str(tmp_path / "b.svg"), "--svg-view", "build"])
    assert res.exit_code == 0
    texts = _texts((tmp_path / "b.svg").read_text())
    assert any(t.startswith("J5 ") and "c = 0.08000" in t for t in texts), [t for t in texts if t.startswith("J5")]
