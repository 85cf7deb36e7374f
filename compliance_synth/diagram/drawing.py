"""Drawing one panel: admissible regions, construction lines, components, construction points,
the centre, the zoom box, then the labels (placed greedily, components first)."""
from __future__ import annotations

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch, Polygon, Rectangle

from compliance_synth.numerics.linalg3 import norm

from compliance_synth.behaviour.duality import PARALLEL, SERIAL

from .components import draw_parallel, draw_serial
from .panel import POINT_COLOUR, ZOOM_COLOUR, Panel, darker, plot_line, put_artist
from .placement import box_of
from .regions import clip_line, parallel_regions, serial_regions

_LINE_COLOURS = ("#1f5fbf", "#2e8b57", "#c0392b", "#8e44ad", "#b8860b", "#16a085", "#d35400")
_NAMED_LINE_COLOURS = {"l12": "#1f5fbf", "l34": "#8e44ad", "l23": "#c0392b", "l14": "#2e8b57",
                       "w12": "#c0392b", "w34": "#8e44ad", "l5": "#1f5fbf", "l_t": "#2e8b57"}
_WORKSPACE_COLOUR = "#2e7d32"
_WORKSPACE_FILL = (0.18, 0.49, 0.20, 0.07)  # the workspace's colour, faint (its edge is drawn opaque)
_CENTRE_COLOUR = "#d00000"
# where along a clipped line its label may go (fractions of the segment), in order of preference
_ALONG = (0.5, 0.35, 0.65, 0.2, 0.8, 0.1, 0.9, 0.04, 0.96)


def draw_panel(pn: Panel):
    """Draw the mechanism ``pn.m`` in the axes ``pn.ax`` within ``pn.lim``: admissible regions,
    construction lines, components, construction points, the centre, then the labels."""
    m = pn.m
    if m.workspace is not None and pn.workspace_gid:
        _draw_workspace(pn)  # below everything
    if m.has_construction:
        _draw_regions(pn)
        _draw_construction_lines(pn)
    _DRAW[m.kind](pn)
    if m.has_construction and m.points:
        _draw_construction_points(pn)
    _draw_centre(pn)
    if pn.zoom_box is not None:
        _draw_zoom_box(pn)
    pn.draw_offpanel_arrows()
    pn.draw_far_points()
    _place_labels(pn)


def draw_build_panel(pn: Panel):
    """The build view: the workspace, the mechanism alone (no construction), each component
    labelled with its coordinates and value, the links' (serial) or springs' (parallel) lengths,
    the centre with its coordinates, then the labels (placed with leaders)."""
    m = pn.m
    if m.workspace is not None and pn.workspace_gid:
        _draw_workspace(pn)
    for draw in _BUILD[m.kind]:
        draw(pn)
    _draw_centre(pn)
    _place_labels(pn)


def _queue_link_lengths(pn: Panel):
    """The length of each link, between consecutive joints, at its middle (not of a link to a
    prismatic joint: it is drawn where placed and has none)."""
    comps = pn.m.components
    pos = [c.position for c in comps]
    for i, (a, b) in enumerate(zip(pos[:-1], pos[1:])):
        if "prismatic" in (comps[i].type, comps[i + 1].type):
            continue
        mid = 0.5 * (a + b)
        pn.queue(2, pn.length(float(norm(b - a))), [mid, a + 0.3 * (b - a), a + 0.7 * (b - a)], 8.5,
                 "#4d4d4d", (), "normal")  # beside the link, not over it


def _draw_workspace(pn: Panel):
    """The workspace (box, disk, polygon) as one patch with the SVG id ``pn.workspace_gid``."""
    ws = pn.m.workspace
    style = {"facecolor": _WORKSPACE_FILL, "edgecolor": _WORKSPACE_COLOUR, "linewidth": 1.2,
             "linestyle": (0, (6, 3)), "zorder": 0.5}
    if ws["kind"] == "disk":
        patch = Circle((float(ws["centre"][0]), float(ws["centre"][1])), ws["radius"], **style)
    else:
        patch = Polygon(np.asarray(ws["vertices"], dtype=float), closed=True, **style)
    patch.set_gid(pn.workspace_gid)
    put_artist(pn.ax, patch)
    pn.handles.append(Patch(facecolor=_WORKSPACE_FILL, edgecolor=_WORKSPACE_COLOUR, linestyle=(0, (6, 3)),
                            label="workspace"))


def _draw_regions(pn: Panel):
    """The admissible regions of Props. 3/4 (ii) (:mod:`.regions`) and their bounding lines."""
    ax, m, lim = pn.ax, pn.m, pn.lim
    regions = _REGIONS[m.kind](m, lim)
    for reg in regions:
        colour = reg["colour"]
        for poly in reg["polys"]:
            put_artist(ax, Polygon(np.asarray(poly), closed=True, facecolor=colour, edgecolor="none",
                             alpha=0.16, zorder=1))
        pn.handles.append(Patch(facecolor=colour, edgecolor="none", alpha=0.3, label=reg["label"]))
        for name, w in reg["lines"]:
            seg = clip_line(w, lim)
            if seg is None:
                continue
            a, b = seg
            plot_line(ax, [a[0], b[0]], [a[1], b[1]], linestyle=(0, (1.5, 2.0)), linewidth=0.9,
                  color=colour, zorder=2)
            pn.placer.add_segment(a, b, tag=("line", name))
            anchors = [a + f * (b - a) for f in _ALONG]
            pn.queue(3, name, anchors, 8.5, darker(colour), (("line", name),), "normal")


def _draw_construction_lines(pn: Panel):
    ax, m = pn.ax, pn.m
    others = iter(_LINE_COLOURS[4:] * 8)
    for name, w in sorted(m.lines.items()):
        seg = clip_line(w, pn.lim)
        if seg is None:
            continue
        # a line keeps its colour whatever else the file has
        colour = _NAMED_LINE_COLOURS.get(name) or next(others, "#555555")
        a, b = seg
        plot_line(ax, [a[0], b[0]], [a[1], b[1]], linestyle=(0, (5, 3)), linewidth=0.9, color=colour, zorder=2)
        pn.placer.add_segment(a, b, tag=("line", name))
        anchors = [a + f * (b - a) for f in _ALONG]
        pn.queue(3, name, anchors, 8.5, colour, (("line", name),), "normal")
    if m.lines:
        pn.handles.append(Line2D([], [], linestyle=(0, (5, 3)), linewidth=0.9, color="#555555",
                                 label="construction line"))


def _draw_construction_points(pn: Panel):
    xmin, xmax, ymin, ymax = pn.lim
    shown = [(name, p) for name, p in sorted(pn.m.points.items())
             if xmin <= p[0] <= xmax and ymin <= p[1] <= ymax and name not in pn.far]
    if shown:
        plot_line(pn.ax, [p[0] for _, p in shown], [p[1] for _, p in shown], marker="D", markersize=4.5,
              color=POINT_COLOUR, linestyle="none", zorder=6)
    for name, p in shown:
        pn.placer.add_marker(p, 3.5)
        if not pn.hidden([p]):
            pn.queue(2, name, [p], 8.5, POINT_COLOUR, (), "normal")
    pn.handles.append(Line2D([], [], marker="D", markersize=4.5, color=POINT_COLOUR, linestyle="none",
                             label="construction point"))


def _draw_centre(pn: Panel):
    """The compliance (serial) or stiffness (parallel) centre, when it is inside the panel."""
    m, (xmin, xmax, ymin, ymax) = pn.m, pn.lim
    if m.centre is None or not (xmin <= m.centre[0] <= xmax and ymin <= m.centre[1] <= ymax):
        return
    c = m.centre
    plot_line(pn.ax, [c[0]], [c[1]], marker="o", markersize=9, markerfacecolor="white",
          markeredgecolor=_CENTRE_COLOUR, markeredgewidth=1.4, linestyle="none", zorder=7)
    plot_line(pn.ax, [c[0]], [c[1]], marker="+", markersize=9, color=_CENTRE_COLOUR, markeredgewidth=1.4,
          linestyle="none", zorder=8)
    pn.placer.add_marker(c, 5.5)
    cname = m.kind.centre_symbol
    if pn.build:
        cname += f" {pn.xy(c)}"
    if not pn.hidden([c]):
        pn.queue(1, cname, [c], 9, _CENTRE_COLOUR, (), "bold")
    pn.handles.append(Line2D([], [], marker="o", markersize=9, markerfacecolor="white",
                             markeredgecolor=_CENTRE_COLOUR, markeredgewidth=1.4, linestyle="none",
                             label=m.kind.centre_name))


def _draw_zoom_box(pn: Panel):
    """The region the zoom panel shows, as a dashed box."""
    zx0, zx1, zy0, zy1 = pn.zoom_box
    put_artist(pn.ax, Rectangle((zx0, zy0), zx1 - zx0, zy1 - zy0, fill=False, edgecolor=ZOOM_COLOUR,
                          linewidth=1.1, linestyle=(0, (3, 2)), zorder=9))
    corners = [np.array([zx1, zy1]), np.array([zx0, zy1]), np.array([zx1, zy0]), np.array([zx0, zy0])]
    pn.placer.markers.append(box_of(pn.placer, corners))
    pn.queue(1, "zoom: panel below", corners, 8.5, ZOOM_COLOUR, (), "normal")
    pn.handles.append(Patch(facecolor="none", edgecolor=ZOOM_COLOUR, linestyle=(0, (3, 2)),
                            label="zoomed region (panel below)"))


def _place_labels(pn: Panel):
    """The queued labels, in priority order (components first), where the placer finds room for them."""
    queued = sorted(pn.pending, key=lambda r: r.priority)
    for q, (text, anchor, (dx, dy)) in zip(queued, pn.placer.place_all(queued)):
        # the build view's labels may sit farther from their anchor: a leader joins them
        leader = {"arrowprops": {"arrowstyle": "-", "color": q.colour, "linewidth": 0.6, "alpha": 0.8,
                                 "shrinkA": 0, "shrinkB": 2}} if pn.build else {}
        pn.ax.annotate(text, xy=(anchor[0], anchor[1]), xytext=(dx, dy), textcoords="offset points",
                       ha="center", va="center", multialignment="left", fontsize=q.size, color=q.colour,
                       fontweight=q.weight, zorder=10, annotation_clip=False,
                       bbox={"boxstyle": "round,pad=0.12", "facecolor": "white", "edgecolor": "none",
                             "alpha": 0.78}, **leader)


# What differs between a chain and a suspension in the drawing, keyed by the kind.
_DRAW = {SERIAL: draw_serial, PARALLEL: draw_parallel}  # the components
_BUILD = {SERIAL: (draw_serial, _queue_link_lengths), PARALLEL: (draw_parallel,)}  # build view: + link lengths
_REGIONS = {SERIAL: serial_regions, PARALLEL: parallel_regions}  # Props. 3/4 (ii)
