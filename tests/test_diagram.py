"""Construction diagrams (compliance_synth.diagram) on the paper's Sec. 6 examples and edge cases."""
from __future__ import annotations

import copy
import math
import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
import pytest

from compliance_synth.diagram import diagram_limits, diagram_panels, render_svg

ROOT = Path(__file__).resolve().parents[1]
SVG_NS = "{http://www.w3.org/2000/svg}"

C_PAPER = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
K_PAPER = [[6.0, -4.0, 2.0], [-4.0, 12.0, 10.0], [2.0, 10.0, 18.0]]


# ---------------------------------------------------------------------------------------------
# Mechanism files' documents (as loaded from a file), drawn as the Mechanism the reader returns
# ---------------------------------------------------------------------------------------------
def mech(doc):
    """The :class:`~compliance_synth.design.mechanism.Mechanism` of a mechanism file's document, as
    ``csynth draw`` reads it (:func:`~compliance_synth.schemas.mechanism.validate_mechanism`)."""
    from compliance_synth.schemas.mechanism import validate_mechanism

    return validate_mechanism(copy.deepcopy(doc), "test.mechanism.yaml")


def serial_paper():
    """Sec. 6.1: J1, J5 fixed; l12 slope 1 through J1, l34: x = 1, l23: y = -0.5; exact numbers."""
    joints = [
        ("J1", [-2.0, -2.0], 0.0022222, True),
        ("J2", [-0.5, -0.5], 0.0088889, False),
        ("J3", [1.0, -0.5], 0.1667433, False),
        ("J4", [1.0, -52.0 / 17.0], 0.0221456, False),
        ("J5", [2.0, -2.0], 0.08, True),
    ]
    p = [5.0 / 6.0, -3.0]
    return {
        "mechanism": "serial",
        "units": {"length": "m", "force": "N"},
        "target": {"compliance": copy.deepcopy(C_PAPER)},
        "joints": [{"name": n, "position": pos, "compliance": c, "fixed": f} for n, pos, c, f in joints],
        "construction": {
            "roles": {r: r for r in ("J1", "J2", "J3", "J4", "J5")},
            "lines": {
                "l12": {"point": [-2.0, -2.0], "direction": [1.0, 1.0]},
                "l34": {"point": [1.0, 0.0], "direction": [0.0, 1.0]},
                "l23": {"point": [0.0, -0.5], "direction": [1.0, 0.0]},
                "l14": {"point": [-2.0, -2.0], "direction": [p[0] + 2.0, p[1] + 2.0]},
            },
            "points": {"T12": [49.0 / 33.0, -52.0 / 33.0], "T34": [3.0, -7.0 / 3.0],
                       "T23": [29.0 / 18.0, -7.0 / 3.0], "P": p},
            "ratio": 2.0 / 3.0,
        },
        "achieved": {"error": 0.0},
    }


def _spring(name, a, b, k, fixed=False):
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = (b - a) / np.linalg.norm(b - a)
    return {"name": name, "point": a.tolist(), "direction": d.tolist(), "stiffness": k, "fixed": fixed,
            "attachments": [a.tolist(), b.tolist()]}


def parallel_paper():
    """Sec. 6.2: T12 = (1,-2), T34 = (2,-2), l5: y = -0.5, T23 = (2,-4), T14 = (1,-8/7)."""
    t12, t34, t23, t14 = [1.0, -2.0], [2.0, -2.0], [2.0, -4.0], [1.0, -8.0 / 7.0]
    return {
        "mechanism": "parallel",
        "units": {"length": "m", "force": "N"},
        "target": {"stiffness": copy.deepcopy(K_PAPER)},
        "springs": [
            _spring("S1", t12, t14, 4.6666667),
            _spring("S2", t12, t23, 1.6666667),
            _spring("S3", t23, t34, 3.1428571),
            _spring("S4", t14, t34, 6.7460317),
            _spring("S5", [0.25, -0.5], [2.0, -0.5], 1.7777778),
        ],
        "construction": {
            "roles": {r: r for r in ("S1", "S2", "S3", "S4", "S5")},
            "lines": {
                "l5": {"point": [0.0, -0.5], "direction": [1.0, 0.0]},
                "w12": {"point": [1.0 / 3.0, 1.0 / 3.0], "direction": [-1.0, 1.0]},  # K t12 = [-6, 6, 4]
                "w34": {"point": [1.0, 0.0], "direction": [1.0, 3.0]},  # K t34 = [-2, -6, -6]
                "l_t": {"point": [0.0, -31.0 / 35.0], "direction": [35.0, -9.0]},
            },
            "points": {"T12": t12, "T34": t34, "T23": t23, "T14": t14},
            "ratio": -56.0 / 9.0,
        },
    }


def serial_geometry_only():
    """The Sec. 6.1 joints without values, fixed flags, units or construction."""
    m = serial_paper()
    for j in m["joints"]:
        del j["compliance"], j["fixed"]
    del m["units"], m["construction"], m["achieved"]
    return m


def serial_no_construction():
    m = serial_paper()
    del m["construction"]
    return m


def parallel_geometry_only():
    """Sec. 6.2 axes only: no stiffnesses, no attachments, no construction."""
    m = parallel_paper()
    for s in m["springs"]:
        del s["stiffness"], s["attachments"], s["fixed"]
    del m["construction"]
    return m


def serial_far():
    """Joints about 30 units from the origin (and the centre), plus an absurdly far construction point."""
    m = serial_paper()
    shift = np.array([30.0, 30.0])
    for j in m["joints"]:
        j["position"] = (np.asarray(j["position"]) + shift).tolist()
    cons = m["construction"]
    for line in cons["lines"].values():
        line["point"] = (np.asarray(line["point"]) + shift).tolist()
    for key, p in cons["points"].items():
        cons["points"][key] = (np.asarray(p) + shift).tolist()
    cons["points"]["T99"] = [5000.0, -5000.0]
    return m


def parallel_with_infinity():
    """A construction point at infinity (null) and a null line are skipped."""
    m = parallel_paper()
    m["construction"]["points"]["T14"] = None
    m["construction"]["points"]["T13"] = None  # w1 and w3 are parallel in the paper's mechanism
    m["construction"]["lines"]["l_t"] = None
    return m


EXAMPLES = {
    "serial_paper": serial_paper,
    "parallel_paper": parallel_paper,
    "serial_geometry_only": serial_geometry_only,
    "serial_no_construction": serial_no_construction,
    "parallel_geometry_only": parallel_geometry_only,
    "serial_far": serial_far,
    "parallel_with_infinity": parallel_with_infinity,
}


# ---------------------------------------------------------------------------------------------
# Helpers
# ---------------------------------------------------------------------------------------------
def _texts(svg: str) -> list[str]:
    root = ET.fromstring(svg)
    return ["".join(el.itertext()).strip() for el in root.iter(f"{SVG_NS}text")]


def _component_names(m):
    return [c["name"] for c in (m.get("joints") or m.get("springs"))]


def _component_points(m):
    if m["mechanism"] == "serial":
        return [j["position"] for j in m["joints"]]
    pts = []
    for s in m["springs"]:
        pts.append(s["point"])
        pts.extend(s.get("attachments") or [])
    return pts


@pytest.fixture(scope="module")
def svgs():
    return {name: render_svg(mech(make())) for name, make in EXAMPLES.items()}


# ---------------------------------------------------------------------------------------------
# Tests
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_svg_parses_and_labels_every_component(svgs, name):
    m = EXAMPLES[name]()
    texts = _texts(svgs[name])
    for comp in _component_names(m):
        assert any(t == comp or t.startswith(comp + " ") for t in texts), (comp, texts)
    title = "Serial mechanism (5 joints)" if m["mechanism"] == "serial" else "Parallel mechanism (5 springs)"
    assert title in texts


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_components_inside_limits(name):
    m = EXAMPLES[name]()
    xmin, xmax, ymin, ymax = diagram_limits(mech(m))
    assert xmin < xmax and ymin < ymax
    for x, y in _component_points(m):
        # strictly inside, with room for the label and the symbols
        assert xmin + 0.05 * (xmax - xmin) <= x <= xmax - 0.05 * (xmax - xmin)
        assert ymin + 0.05 * (ymax - ymin) <= y <= ymax - 0.05 * (ymax - ymin)


@pytest.mark.parametrize("name", ["serial_paper", "parallel_paper"])
def test_construction_points_and_centre_inside_limits(name):
    m = EXAMPLES[name]()
    xmin, xmax, ymin, ymax = diagram_limits(mech(m))
    pts = list(m["construction"]["points"].values()) + [[17 / 14, -8 / 7]]
    for x, y in pts:
        assert xmin < x < xmax and ymin < y < ymax


def test_figure_uses_diagram_limits_and_equal_aspect():
    import matplotlib

    from compliance_synth.diagram.figure import _figure

    for make in (serial_paper, parallel_paper, serial_far):
        m = make()
        with matplotlib.rc_context({"svg.hashsalt": "csynth"}):
            fig = _figure(mech(m))
        ax = fig.axes[0]
        assert ax.get_xlim() == pytest.approx(diagram_limits(mech(m))[:2])
        assert ax.get_ylim() == pytest.approx(diagram_limits(mech(m))[2:])
        assert ax.get_aspect() == 1.0


def test_far_construction_points_are_excluded_but_centre_kept():
    m = serial_far()
    xmin, xmax, ymin, ymax = diagram_limits(mech(m))
    assert xmax < 100 and ymin > -100  # T99 at (5000, -5000) is left out
    cx, cy = 17 / 14, -8 / 7
    assert xmin < cx < xmax and ymin < cy < ymax
    texts = _texts(render_svg(mech(m)))
    assert "T99" not in texts


def test_points_at_infinity_are_skipped(svgs):
    texts = _texts(svgs["parallel_with_infinity"])
    assert "T14" not in texts and "T13" not in texts and "l_t" not in texts
    assert "T12" in texts and "w12" in texts


def test_deterministic_bytes(svgs):
    for name in ("serial_paper", "parallel_paper"):
        assert render_svg(mech(EXAMPLES[name]())) == svgs[name]


def test_deterministic_across_processes(svgs, tmp_path):
    code = ("import sys; sys.path.insert(0, sys.argv[1]); sys.path.insert(0, sys.argv[2]);"
            "from test_diagram import mech, serial_paper; from compliance_synth.diagram import render_svg;"
            "sys.stdout.write(render_svg(mech(serial_paper())))")
    env = dict(os.environ, PYTHONHASHSEED="12345")
    out = subprocess.run([sys.executable, "-c", code, str(ROOT), str(ROOT / "tests")], capture_output=True,
                         env=env, check=True, text=True, encoding="utf-8").stdout
    assert out == svgs["serial_paper"]


def test_no_matplotlib_at_import():
    """The package, and the scene computed with numpy only (model, scene, regions, placement)."""
    code = ("import sys, compliance_synth.diagram as d\n"
            "from compliance_synth.diagram import model, scene, regions, placement\n"
            "from compliance_synth.design.mechanism import Mechanism\n"
            "from compliance_synth.behaviour.target import target_of\n"
            "m = Mechanism.of('serial', target_of([[1, 0, 0], [0, 1, 0], [0, 0, 1]], 'compliance'),"
            " [[0, 0], [1, 0], [0, 1], [1, 1], [2, 1]])\n"
            "d.diagram_limits(m), d.diagram_panels(m)\n"
            "assert 'matplotlib' not in sys.modules")
    subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True)


def test_global_matplotlib_state_unchanged():
    import matplotlib

    before = dict(matplotlib.rcParams)
    render_svg(mech(serial_paper()))
    after = dict(matplotlib.rcParams)
    assert {k: v for k, v in after.items() if before.get(k) != v} == {}
    if "matplotlib.pyplot" in sys.modules:
        assert sys.modules["matplotlib.pyplot"].get_fignums() == []


def test_users_matplotlib_settings_do_not_change_the_diagram(svgs):
    """A user's matplotlibrc or rcParams (line widths, colours, tick direction, fonts, grid) do
    not reach the drawing: the same file gives the same SVG on every machine."""
    import matplotlib

    mine = {"lines.linewidth": 4.0, "axes.facecolor": "yellow", "axes.edgecolor": "red", "xtick.direction": "in",
            "ytick.major.size": 9.0, "grid.color": "blue", "legend.fontsize": 15, "font.size": 20,
            "axes.formatter.use_mathtext": True, "svg.fonttype": "path"}
    with matplotlib.rc_context(mine):
        assert render_svg(mech(serial_paper())) == svgs["serial_paper"]
        assert {k: matplotlib.rcParams[k] for k in mine} == mine  # and theirs are back afterwards


def test_text_is_text_and_no_date(svgs):
    svg = svgs["serial_paper"]
    assert "<dc:date>" not in svg
    texts = _texts(svg)
    assert "x [m]" in texts and "y [m]" in texts
    assert "x" in _texts(svgs["serial_geometry_only"])  # no units: no bracket
    assert not any("[" in t for t in _texts(svgs["serial_geometry_only"]) if t.startswith(("x", "y")))


def test_values_fixed_and_units_in_labels(svgs):
    texts = _texts(svgs["serial_paper"])
    assert "J3  c=0.1667" in texts
    assert "J1  c=0.002222 (fixed)" in texts and "J5  c=0.08 (fixed)" in texts
    assert any("rad/(N·m)" in t for t in texts)
    assert "fixed joint (given)" in texts
    ptexts = _texts(svgs["parallel_paper"])
    assert "S4  k=6.746" in ptexts
    assert any("N/m" in t for t in ptexts)


def test_geometry_only_has_no_values(svgs):
    for name in ("serial_geometry_only", "parallel_geometry_only"):
        texts = _texts(svgs[name])
        assert not any("c=" in t or "k=" in t or "(fixed)" in t for t in texts)


def test_construction_elements_drawn(svgs):
    texts = _texts(svgs["serial_paper"])
    for label in ("l12", "l34", "l23", "l14", "T12", "T34", "T23", "P", "Cc"):
        assert label in texts, label
    ptexts = _texts(svgs["parallel_paper"])
    for label in ("l5", "w12", "w34", "l_t", "T12", "T34", "T23", "T14", "Ck"):
        assert label in ptexts, label
    no_cons = _texts(svgs["serial_no_construction"])
    assert "l12" not in no_cons and "T12" not in no_cons and "Cc" in no_cons


def test_admissible_regions_of_the_paper_examples(svgs):
    texts = _texts(svgs["serial_paper"])
    assert "T12 ∈ △J3J4J5" in texts
    assert "T34: outside △J1J2J5, between J1J5 and J2J5" in texts
    ptexts = _texts(svgs["parallel_paper"])
    # Sec. 6.2: T12 and T34 are both outside the triangles of the other three axes (Fig. 8b).
    # w12 (x + y = 2/3) cuts off T35 = (2, -0.5): it crosses the sides on S3 and S5, not S4.
    assert "△S3S4S5: w12 must cross sides S3, S5" in ptexts
    # w34 (y = 3x - 3) cuts off T25 = (0.25, -0.5): sides S2 and S5.
    assert "△S1S2S5: w34 must cross sides S2, S5" in ptexts
    assert not any("NOT satisfied" in t for t in texts + ptexts)


def test_violated_condition_is_flagged():
    m = serial_paper()
    m["construction"]["points"]["T12"] = [-1.0, -2.5]  # outside triangle J3J4J5
    texts = _texts(render_svg(mech(m)))
    assert "T12 ∈ △J3J4J5 — NOT satisfied" in texts
    p = parallel_paper()
    # y = -1 cuts off T34 = (2, -2) instead of T35 = (2, -0.5)
    p["construction"]["lines"]["w12"] = {"point": [0.0, -1.0], "direction": [1.0, 0.0]}
    ptexts = _texts(render_svg(mech(p)))
    assert "△S3S4S5: w12 must cross sides S3, S5 — NOT satisfied" in ptexts


def test_roles_map_regions_to_components():
    """Role J2 played by component J4 and vice versa: the T12 region uses the role's joints."""
    m = serial_paper()
    m["construction"]["roles"].update({"J2": "J4", "J4": "J2"})
    texts = _texts(render_svg(mech(m)))
    assert any(t.startswith("T12") and "△J3J2J5" in t for t in texts)
    assert any("roles:" in t and "J2→J4" in t for t in texts)



# ---------------------------------------------------------------------------------------------
# Second panels: zoom (multi-scale mechanisms) and whitened frame (ill-conditioned behaviours)
# ---------------------------------------------------------------------------------------------
KAPPA_PANEL = 100.0  # the whitened panel is drawn iff κ >= this
ZOOM_FACTOR = 8.0    # the zoom panel is drawn iff the main content spans >= this times the core
GAP_RATIO = 2.0      # the core near the centre ends at a gap of distances of more than this ratio
FAR_FACTOR = 20.0    # construction points farther than this many component spreads are not plotted
ZOOM_TITLE = "zoom ×"
WHITENED_TITLE = "whitened frame (affine view: centre at origin, ℓ = 1; not to scale)"

# The two cases reported as unreadable (specs as given, `csynth parallel` / `csynth serial`).
ILL_SPEC = {"mechanism": "parallel", "units": {"length": "mm", "force": "N"},
            "compliance": [[1.0731820654495643, 1.3060148827881832, -0.5599999999999999],
                           [1.3060148827881832, 2.1188279345504357, -1.2000000000000002],
                           [-0.5599999999999999, -1.2000000000000002, 0.8]], "seed": 1}
FAR_SPEC = {"mechanism": "serial", "compliance": copy.deepcopy(C_PAPER),
            "fixed": {"J1": [25.0, -3.0], "J5": [-18.0, 20.0]}, "seed": 3}


def _seeded_specs():
    """Seeded envelope specs (tests/population.py) of the ``ill`` (κ 1e4..1e6, fixed components
    within 3 ℓ) and ``far`` (κ <= 1e2, fixed components up to 30 ℓ away) classes, both kinds; the
    two reported cases; the first of them as a serial spec; and κ = 300 with a fixed component
    25 ℓ away (both triggers)."""
    sys.path.insert(0, str(ROOT / "tests"))
    from population import compliance_with, envelope_case

    specs = {"ill_reported": ILL_SPEC, "far_reported": FAR_SPEC,
             "ill_reported_serial": dict(ILL_SPEC, mechanism="serial")}
    for kind in ("serial", "parallel"):
        for klass in ("ill", "far"):
            for s in (0, 2):  # of seeds 0..3 before 0 draws a zoom panel, 2 (far) none
                C, fixed = envelope_case(np.random.default_rng(1000 * s + 3), kind, klass)
                fixed = {k: (list(map(float, v)) if kind == "serial" else
                             {"point": list(map(float, v["point"])), "direction": list(map(float, v["direction"]))})
                         for k, v in fixed.items()}
                spec = {"mechanism": kind, "compliance": np.asarray(C).tolist(), "seed": s}
                if fixed:
                    spec["fixed"] = fixed
                specs[f"{kind}_{klass}_{s}"] = spec
        C, centre, ell = compliance_with(np.random.default_rng(77), 300.0, 1.0)
        p = [float(v) for v in centre + 25 * ell * np.array([np.cos(1.0), np.sin(1.0)])]
        fixed = {"J1": p} if kind == "serial" else {"S1": {"point": p, "direction": [-np.sin(1.0), np.cos(1.0)]}}
        specs[f"{kind}_both"] = {"mechanism": kind, "compliance": C.tolist(), "fixed": fixed, "seed": 0}
    return specs


SEEDED = _seeded_specs()


@pytest.fixture(scope="module")
def seeded(tmp_path_factory):
    """name -> (mechanism file's document, svg) for every synthesized spec of SEEDED."""
    from compliance_synth.cli.pipeline import synthesize_spec
    from compliance_synth.schemas.yaml_loader import load_yaml_bytes
    from compliance_synth.schemas.yaml_writer import dump_yaml

    out = {}
    folder = tmp_path_factory.mktemp("specs")
    for name, spec in SEEDED.items():
        path = folder / f"{name}.yaml"
        path.write_text(dump_yaml(spec))
        outcome = synthesize_spec(path, spec["mechanism"], svg=False)
        if name.endswith("_both") and outcome.exit_code == 3:
            continue  # outside the supported envelope: may legitimately find nothing
        assert outcome.exit_code == 0, outcome.message
        doc = load_yaml_bytes(outcome.mechanism_text.encode())
        out[name] = (doc, render_svg(mech(doc)))
    return out


def _kappa(m):
    from compliance_synth.behaviour.frames import normalization

    form = "compliance" if "compliance" in m["target"] else "stiffness"
    return float(normalization(m["target"][form], form).kappa)


def _centre(m):
    from compliance_synth.behaviour.frames import normalization

    form = "compliance" if "compliance" in m["target"] else "stiffness"
    return np.asarray(normalization(m["target"][form], form).centre, dtype=float)


def _extent(points):
    arr = np.asarray(points, dtype=float)
    return float(np.max(arr.max(axis=0) - arr.min(axis=0)))


def _pieces(m):
    """(name, points) of every component: a joint, or a spring's point and attachment points."""
    if m["mechanism"] == "serial":
        return [(j["name"], [j["position"]]) for j in m["joints"]]
    return [(s["name"], [s["point"], *s["attachments"]]) for s in m["springs"]]


def _core(m):
    """The core near the centre, restated from the mechanism file: the centre and the components
    (at their farthest point) and construction points inside the largest gap, by a ratio > 2, of
    their distances from the centre, keeping two components inside and something outside."""
    c = _centre(m)
    items = [(max(np.linalg.norm(np.asarray(p) - c) for p in pts), True, pts) for _, pts in _pieces(m)]
    items += [(np.linalg.norm(np.asarray(p) - c), False, [p])
              for _, p in sorted((m.get("construction") or {}).get("points", {}).items()) if p is not None]
    items.sort(key=lambda r: (r[0], not r[1]))
    best, split = GAP_RATIO, None
    for k in range(len(items) - 1):
        if sum(it[1] for it in items[:k + 1]) >= 2 and items[k][0] > 0 and items[k + 1][0] / items[k][0] > best:
            best, split = items[k + 1][0] / items[k][0], k + 1
    return None if split is None else [c] + [np.asarray(p, float) for it in items[:split] for p in it[2]]


def _zoom_expected(m):
    """The multi-scale trigger: the main panel's content (every component point, and the
    construction points and centre within 20 component spreads) spans at least 8 times the core."""
    comps = np.asarray(_component_points(m), dtype=float)
    cons = [np.asarray(p, float) for p in (m.get("construction") or {}).get("points", {}).values()
            if p is not None]
    mid = 0.5 * (comps.min(axis=0) + comps.max(axis=0))
    spread = _extent(comps)
    content = list(comps) + [p for p in cons + [_centre(m)] if np.linalg.norm(p - mid) <= FAR_FACTOR * spread]
    core = _core(m)
    return core is not None and _extent(content) >= ZOOM_FACTOR * _extent(core)


@pytest.mark.parametrize("name", sorted(SEEDED))
def test_second_panels_exactly_when_triggered(seeded, name):
    if name not in seeded:
        pytest.skip("not realized (outside the envelope)")
    m, svg = seeded[name]
    texts = _texts(svg)  # parses
    want_zoom, want_white = _zoom_expected(m), _kappa(m) >= KAPPA_PANEL
    expected = ("main",) + (("zoom",) if want_zoom else ()) + (("whitened",) if want_white else ())
    assert diagram_panels(mech(m)) == expected
    assert any(t.startswith(ZOOM_TITLE) for t in texts) == want_zoom
    assert (WHITENED_TITLE in texts) == want_white
    assert ("zoomed region (panel below)" in texts) == want_zoom
    if want_white:
        assert "whitened x [ℓ]" in texts and "whitened y [ℓ]" in texts
        assert any(t.startswith("κ = ") for t in texts)


def test_seeded_cases_cover_both_triggers_and_neither(seeded):
    panels = [diagram_panels(mech(m)) for m, _ in seeded.values()]
    assert any("zoom" in p for p in panels) and any("whitened" in p for p in panels)
    assert any(p == ("main",) for p in panels)  # a far-fixed case whose core is not tiny
    assert diagram_panels(mech(seeded["ill_reported"][0])) == ("main", "whitened")
    assert diagram_panels(mech(seeded["far_reported"][0])) == ("main", "zoom")
    assert diagram_panels(mech(seeded["ill_reported_serial"][0])) == ("main", "whitened")


@pytest.mark.parametrize("name", sorted(SEEDED))
def test_second_panels_keep_every_component_label(seeded, name):
    """Every component has a text element, and the labels with values survive the zoom (the
    main panel leaves the labels of the zoomed components to the zoom panel)."""
    if name not in seeded:
        pytest.skip("not realized (outside the envelope)")
    m, svg = seeded[name]
    texts = _texts(svg)
    items = m["joints"] if m["mechanism"] == "serial" else m["springs"]
    key, sym = ("compliance", "c") if m["mechanism"] == "serial" else ("stiffness", "k")
    for item in items:
        label = f"{item['name']}  {sym}={item[key]:.4g}" + (" (fixed)" if item.get("fixed") else "")
        assert label in texts, (label, texts)


@pytest.mark.parametrize("name", sorted(SEEDED))
def test_second_panels_components_inside_main_panel(seeded, name):
    import matplotlib

    from compliance_synth.diagram.figure import _figure

    if name not in seeded:
        pytest.skip("not realized (outside the envelope)")
    m, _ = seeded[name]
    xmin, xmax, ymin, ymax = diagram_limits(mech(m))
    for x, y in _component_points(m):
        assert xmin + 0.05 * (xmax - xmin) <= x <= xmax - 0.05 * (xmax - xmin)
        assert ymin + 0.05 * (ymax - ymin) <= y <= ymax - 0.05 * (ymax - ymin)
    with matplotlib.rc_context({"svg.hashsalt": "csynth"}):
        fig = _figure(mech(m))
    panels = diagram_panels(mech(m))
    assert len(fig.axes) == len(panels)
    main = fig.axes[0]
    assert main.get_xlim() == pytest.approx((xmin, xmax)) and main.get_ylim() == pytest.approx((ymin, ymax))
    for ax in fig.axes:
        assert ax.get_aspect() == 1.0
    if "zoom" in panels:
        # to scale, around the centre, at most 1/8 of the main panel across, at least two
        # components inside; a component wholly inside is labelled there, not in the main panel
        zoom = fig.axes[panels.index("zoom")]
        (zx0, zx1), (zy0, zy1) = zoom.get_xlim(), zoom.get_ylim()
        assert max(zx1 - zx0, zy1 - zy0) <= max(xmax - xmin, ymax - ymin) / ZOOM_FACTOR * (1 + 1e-9)
        cx, cy = _centre(m)
        assert zx0 < cx < zx1 and zy0 < cy < zy1
        inside = [name for name, pts in _pieces(m) if all(zx0 < x < zx1 and zy0 < y < zy1 for x, y in pts)]
        assert len(inside) >= 2
        main_texts = [t.get_text() for t in main.texts]
        zoom_texts = [t.get_text() for t in zoom.texts]
        for name in inside:
            assert not any(t == name or t.startswith(name + " ") for t in main_texts), name
            assert any(t == name or t.startswith(name + " ") for t in zoom_texts), name


def _spec_kappa(spec):
    from compliance_synth.behaviour.frames import normalization

    return float(normalization(spec["compliance"], "compliance").kappa)


@pytest.mark.parametrize("name", sorted(n for n, spec in SEEDED.items() if _spec_kappa(spec) >= KAPPA_PANEL))
def test_whitened_panel_maps_the_mechanism(seeded, name):
    """The whitened panel is the twist map A of frames.normalization applied to the points: the
    centre at the origin, the free joints / spring attachments inside the panel."""
    import matplotlib

    from compliance_synth.diagram.figure import _figure
    from compliance_synth.behaviour.frames import normalization

    if name not in seeded:
        pytest.skip("not realized (outside the envelope)")
    m, _ = seeded[name]
    panels = diagram_panels(mech(m))
    assert "whitened" in panels
    with matplotlib.rc_context({"svg.hashsalt": "csynth"}):
        fig = _figure(mech(m))
    ax = fig.axes[panels.index("whitened")]
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    assert x0 < 0 < x1 and y0 < 0 < y1  # the centre
    form = "compliance" if "compliance" in m["target"] else "stiffness"
    A = normalization(m["target"][form], form).twist_map
    texts = [t.get_text() for t in ax.texts]
    for name, pts in _pieces(m):
        if m["mechanism"] == "parallel":
            pts = pts[1:]  # the attachment points, between which the spring is drawn
        w = []
        for x, y in pts:
            t = A @ np.array([y, -x, 1.0])
            w.append((-t[1] / t[2], t[0] / t[2]))
        mid = np.mean(w, axis=0)
        # label anchors: the joint, or the middle and 30 % / 70 % along the spring
        anchors = [mid] if m["mechanism"] == "serial" else [mid] + [w[0] + f * (np.subtract(w[1], w[0]))
                                                                    for f in (0.3, 0.7)]
        if m["mechanism"] == "parallel":  # a spring crossing the panel is labelled where it crosses
            anchors += [w[0] + f * (np.subtract(w[1], w[0])) for f in np.linspace(0.02, 0.98, 25)]
        seen = [x0 <= a[0] <= x1 and y0 <= a[1] <= y1 for a in anchors]
        if seen[0]:
            assert name in texts  # labelled by name (a whitened spring's value is not its own)
        elif not any(seen):  # off the panel: an arrow at the edge names it with its distance
            d = float(np.linalg.norm(w[0] if m["mechanism"] == "serial" else mid))
            assert any(t.startswith(f"{name}: ") and t.endswith(" ℓ away") for t in texts), (name, texts)
            assert any(abs(float(t.split(": ")[1].split(" ")[0]) - d) <= 1e-3 * d
                       for t in texts if t.startswith(f"{name}: ")), (name, d, texts)


def test_diagrams_do_not_depend_on_those_drawn_before(seeded, tmp_path):
    """Nothing of one diagram reaches the next (text metrics, tick caches, ids): another process
    drawing the seeded cases in the reverse order, so that other diagrams precede each one,
    writes the same bytes."""
    from compliance_synth.schemas.yaml_writer import dump_yaml

    names = sorted(seeded)
    assert {len(diagram_panels(mech(seeded[n][0]))) for n in names} >= {1, 2}
    for name in names:
        (tmp_path / f"{name}.yaml").write_text(dump_yaml(seeded[name][0]))
    code = ("import sys; from pathlib import Path; from compliance_synth.schemas.mechanism import load_mechanism;"
            "from compliance_synth.diagram import render_svg\n"
            "for p in sys.argv[2:]: Path(p).with_suffix('.svg').write_text(render_svg(load_mechanism(p)), encoding='utf-8')")
    files = [str(tmp_path / f"{name}.yaml") for name in reversed(names)]
    subprocess.run([sys.executable, "-c", code, str(ROOT), *files], cwd=ROOT, check=True)
    for name in names:
        assert (tmp_path / f"{name}.svg").read_text(encoding="utf-8") == seeded[name][1], name


def test_second_panels_deterministic(seeded):
    for name in ("ill_reported", "far_reported"):
        m, svg = seeded[name]
        assert render_svg(mech(m)) == svg


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_no_second_panel_for_the_examples(svgs, name):
    assert diagram_panels(mech(EXAMPLES[name]())) == ("main",)
    texts = _texts(svgs[name])
    assert WHITENED_TITLE not in texts and not any(t.startswith(ZOOM_TITLE) for t in texts)


def _svg_box(svg):
    """``(x, y, w, h)`` of the root's viewBox, after checking that width/height (pt) match it."""
    root = ET.fromstring(svg)
    x, y, w, h = (float(v) for v in root.get("viewBox").split())
    assert root.get("width") == root.get("viewBox").split()[2] + "pt"
    assert root.get("height") == root.get("viewBox").split()[3] + "pt"
    return x, y, w, h


def _tight_box(m):
    """matplotlib's own tight box of the figure (what ``bbox_inches="tight"`` crops to), as
    ``(x0, y0, x1, y1)`` in the SVG's coordinates (points, y down)."""
    from compliance_synth.diagram import figure as figure_module, svg as svg_module

    with svg_module.drawing_style():
        fig, renderer = figure_module.build_figure(mech(m))
        tight = fig.get_tightbbox(renderer)  # inches (72 dpi: 1 in = 72 display points)
    height = fig.get_size_inches()[1] * 72
    return tight.x0 * 72, height - tight.y1 * 72, tight.x1 * 72, height - tight.y0 * 72


PAD = 0.15 * 72  # the margin around everything drawn, in points


def _drawn(svgs, seeded, name):
    """``(mechanism, svg)`` of an example or a seeded case (skipped if it was not realized)."""
    if name in EXAMPLES:
        return EXAMPLES[name](), svgs[name]
    if name not in seeded:
        pytest.skip("not realized (outside the envelope)")
    return seeded[name]


@pytest.mark.parametrize("name", sorted(EXAMPLES) + sorted(SEEDED))
def test_document_is_cut_to_matplotlibs_tight_box(svgs, seeded, name):
    """The SVG is cut to matplotlib's own tight box of the figure (titles, tick and axis labels,
    legend, labels outside the frame), 0.15 in (10.8 pt) around it: its size is that box's plus
    twice the margin, to the SVG's six decimals."""
    m, svg = _drawn(svgs, seeded, name)
    _, _, w, h = _svg_box(svg)
    x0, y0, x1, y1 = _tight_box(m)
    assert w == pytest.approx(x1 - x0 + 2 * PAD, abs=1e-5), name
    assert h == pytest.approx(y1 - y0 + 2 * PAD, abs=1e-5), name


@pytest.mark.parametrize("name", sorted(EXAMPLES) + sorted(SEEDED))
def test_fixed_ticks_draw_matplotlibs_own_ticks(svgs, seeded, name, monkeypatch):
    """Each axis' ticks are fixed once its limits are (:func:`diagram.figure._fix_ticks`): the
    document is byte for byte the one drawn with matplotlib's automatic locator and formatter."""
    from compliance_synth.diagram import figure

    m, svg = _drawn(svgs, seeded, name)
    monkeypatch.setattr(figure, "_fix_ticks", lambda axis: None)
    assert render_svg(mech(m)) == svg


@pytest.mark.parametrize("lim, fixed", [((-0.37, 2.41), True), ((-0.37, 1.0 - 2.0 ** -52), True),
                                        ((1e5, 1e5 + 1.0), False)])
def test_fix_ticks_keeps_the_ticks_matplotlib_draws_and_leaves_offsets_automatic(lim, fixed):
    """The ticks fixed are those matplotlib draws with its automatic locator and formatter: not
    those beyond the limits, but one within 1e-10 of the span outside (1.0 against a limit
    2^-52 below it) still; an axis whose labels need an offset text stays automatic."""
    from matplotlib.figure import Figure
    from matplotlib.ticker import FixedLocator

    from compliance_synth.diagram import figure as figure_module, svg as svg_module

    with svg_module.drawing_style():
        ax = Figure().add_subplot()
        ax.set_xlim(*lim)
        located = len(ax.xaxis.get_majorticklocs())
        drawn = [(t.get_loc(), t.label1.get_text()) for t in ax.xaxis._update_ticks()]  # matplotlib's own choice
        figure_module._fix_ticks(ax.xaxis)
        assert isinstance(ax.xaxis.get_major_locator(), FixedLocator) == fixed
        if fixed:
            assert [(t.get_loc(), t.label1.get_text()) for t in ax.xaxis._update_ticks()] == drawn
            assert len(ax.xaxis.get_majorticklocs()) == len(drawn) < located


_coords = st.integers(-60, 60)


@settings(max_examples=300, derandomize=True, deadline=None)
@given(segments=st.lists(st.tuples(_coords, _coords, _coords, _coords), min_size=1, max_size=6),
       boxes=st.lists(st.tuples(_coords, _coords, st.integers(0, 40), st.integers(0, 40)), min_size=1, max_size=6))
def test_label_placer_finds_exactly_the_segments_that_meet_a_box(segments, boxes):
    """The placer's Liang-Barsky test against separating axes in exact integer arithmetic: a
    segment and a box (both closed) are apart iff the x axis, the y axis or the segment's normal
    separates them. Small integers keep every float division exact enough to decide touching."""
    from compliance_synth.diagram.boxes import segments_meet_boxes

    p = np.array([s[:2] for s in segments], dtype=float)
    q = np.array([s[2:] for s in segments], dtype=float)
    x0, y0 = (np.array([b[i] for b in boxes], dtype=float) for i in (0, 1))
    x1, y1 = x0 + [b[2] for b in boxes], y0 + [b[3] for b in boxes]
    hit = segments_meet_boxes(p, q, x0, y0, x1, y1)
    assert hit.shape == (len(boxes), len(segments))
    for i, (bx, by, bw, bh) in enumerate(boxes):
        for k, (px, py, qx, qy) in enumerate(segments):
            apart = (max(px, qx) < bx or min(px, qx) > bx + bw or max(py, qy) < by or min(py, qy) > by + bh)
            nx, ny = py - qy, qx - px
            sides = {(nx * (cx - px) + ny * (cy - py) > 0) - (nx * (cx - px) + ny * (cy - py) < 0)
                     for cx in (bx, bx + bw) for cy in (by, by + bh)}
            apart = apart or sides in ({1}, {-1})
            assert hit[i, k] == (not apart), ((bx, by, bw, bh), (px, py, qx, qy))


def _liang_barsky(px, py, qx, qy, x0, y0, x1, y1):
    """The textbook loop, edge by edge, in numpy's float semantics (a NaN stays NaN through the
    running max and min, and compares false): does segment pq meet the box?"""
    with np.errstate(all="ignore"):
        px, py, qx, qy = map(np.float64, (px, py, qx, qy))
        dx, dy = qx - px, qy - py
        t0, t1 = np.float64(0.0), np.float64(1.0)
        for p, q in ((-dx, px - x0), (dx, x1 - px), (-dy, py - y0), (dy, y1 - py)):
            if p == 0:
                if q < 0:
                    return False
                continue
            if p < 0:
                t0 = np.maximum(t0, q / p)
            elif p > 0:
                t1 = np.minimum(t1, q / p)
            if t0 > t1:
                return False
    return True


_ends = st.one_of(st.integers(-60, 60).map(float), st.sampled_from([math.inf, -math.inf, math.nan, 1e308, -1e308]))


@settings(max_examples=300, derandomize=True, deadline=None)
@given(segments=st.lists(st.tuples(_ends, _ends, _ends, _ends), min_size=1, max_size=6),
       boxes=st.lists(st.tuples(_coords, _coords, st.integers(0, 40), st.integers(0, 40)), min_size=1, max_size=6))
def test_label_placer_segment_test_is_the_edge_by_edge_loop_also_for_infinite_ends(segments, boxes):
    """Segments of far-away or infinite construction elements reach the placer with infinite or
    NaN ends (points of a 1e301 coordinate): its all-edges-at-once test answers as the loop does."""
    from compliance_synth.diagram.boxes import segments_meet_boxes

    p = np.array([s[:2] for s in segments], dtype=float)
    q = np.array([s[2:] for s in segments], dtype=float)
    x0, y0 = (np.array([b[i] for b in boxes], dtype=float) for i in (0, 1))
    x1, y1 = x0 + [b[2] for b in boxes], y0 + [b[3] for b in boxes]
    with np.errstate(all="ignore"):  # as render_svg draws: inf - inf is NaN, without a warning
        hit = segments_meet_boxes(p, q, x0, y0, x1, y1)
    want = [[_liang_barsky(*s, x0[i], y0[i], x1[i], y1[i]) for s in segments] for i in range(len(boxes))]
    assert hit.tolist() == want


def _shifted(m, offset):
    """``m`` with every position moved by ``offset`` (the target kept: its centre stays behind, far
    beyond the limits of the drawing)."""
    m = copy.deepcopy(m)
    for j in m["joints"]:
        j["position"] = [a + b for a, b in zip(j["position"], offset)]
    c = m["construction"]
    c["points"] = {k: [a + b for a, b in zip(v, offset)] for k, v in c["points"].items()}
    for line in c["lines"].values():
        line["point"] = [a + b for a, b in zip(line["point"], offset)]
    return m


def _far_first_joint(m):
    m = copy.deepcopy(m)
    m["joints"][0]["position"] = [-2.0, 1e200]
    return m


HAND_EDITED = {  # mechanism files as a user might edit them
    "shifted_1e16_x": lambda: _shifted(serial_paper(), (1e16, 0.0)),
    "shifted_1e16_y": lambda: _shifted(serial_paper(), (0.0, 1e16)),
    "shifted_1e5": lambda: _shifted(serial_paper(), (1e5, 1e5)),
    "first_joint_at_1e200": lambda: _far_first_joint(serial_paper()),
}


@pytest.mark.parametrize("name", sorted(HAND_EDITED))
def test_hand_edited_files_draw_with_matplotlibs_own_ticks(name, monkeypatch):
    """Far-off files still draw, every joint labelled, and their ticks are matplotlib's: at
    1e16 a span of 4 is below float resolution, matplotlib widens the limits and the aspect
    then shrinks the axes (so the automatic locator gives fewer ticks): those stay automatic."""
    from compliance_synth.diagram import figure

    m = HAND_EDITED[name]()
    svg = render_svg(mech(m))
    texts = _texts(svg)
    assert all(any(t.startswith(j["name"]) for t in texts) for j in m["joints"])
    monkeypatch.setattr(figure, "_fix_ticks", lambda axis: None)
    assert render_svg(mech(m)) == svg


def test_joint_markers_are_drawn_in_chain_order():
    """Joints are drawn as lines of markers, one per run of free or fixed joints, so the chain's
    order is the drawing order: where a fixed joint overlaps the free one after it, the free
    one is on top, as when each joint was a line of its own."""
    from compliance_synth.diagram import figure as figure_module, svg as svg_module

    m = serial_paper()
    m["joints"][1]["fixed"], m["joints"][2]["fixed"] = True, False
    m["joints"][2]["position"] = [m["joints"][1]["position"][0] + 0.05, m["joints"][1]["position"][1]]
    with svg_module.drawing_style():
        fig, _ = figure_module.build_figure(mech(m))
    drawn = [(tuple(xy), line.get_marker()) for line in fig.axes[0].lines
             if line.get_zorder() == 6 and line.get_marker() in ("o", "s") for xy in line.get_xydata()]
    assert drawn == [(tuple(j["position"]), "s" if j["fixed"] else "o") for j in m["joints"]]


_CONSTRUCTION_LABEL = re.compile(r"^(l\d\d?|l_t|w\d\d|T\d\d|[JS]\d[JS]\d|P|Cc|Ck)$")
SHIPPED = sorted(p.stem for p in (ROOT / "examples").glob("*.yaml"))


@pytest.fixture(scope="module")
def shipped():
    """name -> svg of every example in examples/ (as `csynth serial|parallel` draws it)."""
    from compliance_synth.cli.pipeline import synthesize_spec
    from compliance_synth.schemas.yaml_loader import load_yaml_file

    out = {}
    for name in SHIPPED:
        path = ROOT / "examples" / f"{name}.yaml"
        outcome = synthesize_spec(path, load_yaml_file(path)["mechanism"], svg=True)
        assert outcome.exit_code == 0, outcome.message
        out[name] = outcome.svg_text
    return out


@pytest.mark.parametrize("name", SHIPPED + sorted(SEEDED))
def test_a_construction_label_names_one_thing_in_each_panel(shipped, seeded, name):
    # With the paper's roles permuted onto the components (the legend's "roles:"), the region
    # boundaries once took the roles' line names ("l14" through J1 and J4 beside the construction
    # line l14 = J1'P): one label on two lines.  In each panel every line / point label is unique.
    svg = shipped[name] if name in shipped else _drawn({}, seeded, name)[1]
    root = ET.fromstring(svg)
    panels = [g for g in root.iter(f"{SVG_NS}g") if re.fullmatch(r"axes_\d+", g.get("id") or "")]
    assert panels
    for g in panels:
        labels = [t for t in ("".join(el.itertext()).strip() for el in g.iter(f"{SVG_NS}text"))
                  if _CONSTRUCTION_LABEL.match(t)]
        assert len(labels) == len(set(labels)), (name, g.get("id"), sorted(labels))


def test_symbols_near_the_edge_are_made_smaller_not_clipped():
    from compliance_synth.diagram.components import _fitted_size

    lim, span = (0.0, 10.0, 0.0, 8.0), 10.0
    gripper = np.array([[1.3, 0.0], [2.1, 0.55], [1.3, 0.55], [1.3, -0.55], [2.1, -0.55]])
    assert _fitted_size(np.array([5.0, 4.0]), gripper, 0.35, lim, span) == 0.35  # room: unchanged
    at = np.array([9.5, 4.0])  # 9.5 + 2.1 · 0.35 would pass x = 9.9 (the edge less 1 %)
    size = _fitted_size(at, gripper, 0.35, lim, span)
    assert size == pytest.approx(0.4 / 2.1) and np.all(at + size * gripper <= [9.9 + 1e-12, 7.9])
    ground = np.array([[0.0, 0.0], [-0.6, -1.0], [0.6, -1.0], [-1.0, -1.45], [1.0, -1.45]])
    size = _fitted_size(np.array([5.0, 0.3]), ground, 0.35, lim, span)
    assert size == 0.5 * 0.35  # at most halved, even where half still reaches past the edge


