"""The components: the serial chain (links, joints, ground, end effector) and the parallel
springs (axes, zig-zags, attachment points), with their legend entries and queued labels."""
from __future__ import annotations

import itertools

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.markers import MarkerStyle
from matplotlib.patches import Patch, Polygon
from matplotlib.path import Path

from compliance_synth.numerics.linalg3 import norm

from .model import spread_of
from .panel import Panel, plot_line, put_artist, short_number, sig4
from .placement import box_of
from .regions import clip_line

_SPRING_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#8c564b")
_LINK_COLOUR = "#4d4d4d"


# --------------------------------------------------------------------------------------------
# Serial
# --------------------------------------------------------------------------------------------
def _value_text(pn, c, letter):
    """A component's value in its label: ``  c = 0.1 rad/(N·m)`` in the build view (with the unit),
    ``  c=0.1`` in the construction view, nothing without a value."""
    if c.value is None:
        return ""
    return f"  {letter} = {sig4(c.value)}{pn.value_unit()}" if pn.build else f"  {letter}={short_number(c.value)}"


def _fixed_text(pn):
    """What a fixed component's label ends with: " (fixed)"; in the build view "  (fixed)", a part
    of its own (the placer may put it on a line of its own: :func:`.placement.line_variants`)."""
    return "  (fixed)" if pn.build else " (fixed)"


def _last(pn):
    """The last joint's name (J5 for the paper's five)."""
    return pn.m.components[-1].name if pn.m.components else "J5"


def draw_serial(pn: Panel):
    """The chain J1 -> J5 in the file's order, the ground under the first joint, the end
    effector after the last, and the joints (free or fixed)."""
    ax, span, placer, handles = pn.ax, pn.span, pn.placer, pn.handles
    pos = [c.position for c in pn.m.components]
    if len(pos) >= 2:
        xs, ys = [p[0] for p in pos], [p[1] for p in pos]
        plot_line(ax, xs, ys, color=_LINK_COLOUR, linewidth=2.6, solid_capstyle="round", zorder=4)
        placer.add_polyline(pos, tag="chain")
        handles.append(Line2D([], [], color=_LINK_COLOUR, linewidth=2.6, label=f"link (chain J1→{_last(pn)})"))
    spread = spread_of(pos)
    # symbol size: a fraction of the plot, but small against a tight cluster of joints
    size = min(0.035 * span, 0.12 * spread) if spread > 0 else 0.035 * span
    if pos:
        _draw_ground(pn, pos[0], size)
    if len(pos) >= 2:
        _draw_end_effector(pn, pos[-1], pos[-2], size)
    _draw_joints(pn)
    _draw_sliders(pn, size)


def _draw_ground(pn: Panel, g, size):
    """The ground symbol under the first joint ``g``."""
    tri_at = np.array([[0.0, 0.0], [-0.6, -1.0], [0.6, -1.0]])  # in units of the symbol size
    base_at = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, -1.45], [-1.0, -1.45]])
    gsize = _fitted_size(g, np.vstack([tri_at, base_at]), size, pn.lim, pn.span)
    tri, base = g + gsize * tri_at, g + gsize * base_at
    put_artist(pn.ax, Polygon(tri, closed=True, facecolor="#d9d9d9", edgecolor="black", linewidth=1.0, zorder=3))
    put_artist(pn.ax, Polygon(base, closed=True, facecolor="white", edgecolor="black", hatch="////",
                        linewidth=0.8, zorder=3))
    pn.placer.markers.append(box_of(pn.placer, np.vstack([tri, base])))
    pn.handles.append(Patch(facecolor="white", edgecolor="black", hatch="////", label="ground (base, at J1)"))


def _draw_end_effector(pn: Panel, e, prev, size):
    """The end-effector symbol after the last joint ``e``: the last link (from ``prev``)
    continued, ending in a gripper."""
    d = e - prev
    d = d / norm(d) if norm(d) > 0 else np.array([1.0, 0.0])
    nrm = np.array([-d[1], d[0]])
    stem_at = 1.3 * d
    jaw_at = np.array([stem_at + 0.55 * nrm + 0.8 * d, stem_at + 0.55 * nrm,
                       stem_at - 0.55 * nrm, stem_at - 0.55 * nrm + 0.8 * d])
    esize = _fitted_size(e, np.vstack([[stem_at], jaw_at]), size, pn.lim, pn.span)
    stem_end = e + esize * stem_at
    plot_line(pn.ax, [e[0], stem_end[0]], [e[1], stem_end[1]], color=_LINK_COLOUR, linewidth=2.6, zorder=4,
          solid_capstyle="round")
    jaw = e + esize * jaw_at
    plot_line(pn.ax, jaw[:, 0], jaw[:, 1], color=_LINK_COLOUR, linewidth=2.2, zorder=4, solid_capstyle="round")
    pn.placer.markers.append(box_of(pn.placer, np.vstack([jaw, [e]])))
    pn.handles.append(Line2D([], [], color=_LINK_COLOUR, marker=_gripper_marker(), markersize=12,
                             markeredgewidth=2.0, linestyle="none", label=f"end effector (after {_last(pn)})"))


def _draw_joints(pn: Panel):
    """The joints: one line of markers for each run of free or of fixed joints along the chain
    (so that where two overlap, the later is on top, as if each were drawn alone), and their
    labels."""
    comps = [c for c in pn.m.components if not c.type == "prismatic"]  # sliders: _draw_sliders
    any_fixed = any(c.fixed for c in comps)
    for fixed, run in itertools.groupby(comps, key=lambda c: bool(c.fixed)):
        xs, ys = zip(*((c.position[0], c.position[1]) for c in run))
        if fixed:
            plot_line(pn.ax, xs, ys, marker="s", markersize=9, markerfacecolor="black", markeredgecolor="black",
                  linestyle="none", zorder=6)
        else:
            plot_line(pn.ax, xs, ys, marker="o", markersize=8.5, markerfacecolor="white", markeredgecolor="black",
                  markeredgewidth=1.6, linestyle="none", zorder=6)
    for c in comps:
        p = c.position
        pn.placer.add_marker(p, 5.0)
        pn.placer.add_site(p)
        text = (f"{c.name} {pn.xy(p)}" if pn.build else c.name) + _value_text(pn, c, "c")
        if c.fixed:
            text += _fixed_text(pn)
        pn.label_component(c, text, [p], "black", [p], own=[p])
    pn.handles.append(Line2D([], [], marker="o", markersize=8.5, markerfacecolor="white", markeredgecolor="black",
                             markeredgewidth=1.6, linestyle="none", label="revolute joint"))
    if any_fixed:
        pn.handles.append(Line2D([], [], marker="s", markersize=9, markerfacecolor="black",
                                 markeredgecolor="black", linestyle="none", label="fixed joint (given)"))


def _typed_unit(pn, unit):
    """The unit of a prismatic joint's or a torsional spring's value (``unit`` of ``length`` and
    ``force``), or "" without units."""
    m = pn.m
    if not (m.force_unit and m.length_unit):
        return ""
    return " " + unit.format(length=m.length_unit, force=m.force_unit)


def _typed_value_text(pn, c, letter, unit):
    """:func:`_value_text` of a prismatic joint / torsional spring, whose value has its own unit."""
    if c.value is None:
        return ""
    if pn.build:
        return f"  {letter} = {sig4(c.value)}{_typed_unit(pn, unit)}"
    return f"  {letter}={short_number(c.value)}"


def _draw_sliders(pn: Panel, size):
    """The prismatic joints: each a block on its rail along its direction, at its drawing position
    (it does not change C: the build view says it has no link length and is not judged for
    crossings or the workspace), labelled with its direction and compliance (length/force)."""
    sliders = [c for c in pn.m.components if c.type == "prismatic"]
    if not sliders:
        return
    taken = [np.asarray(c.position, float) for c in pn.m.components if c.type != "prismatic"]
    moved = False
    for c in sliders:
        p, d = c.position, c.direction
        nrm = np.array([-d[1], d[0]])
        at = np.asarray(p, float)
        p = _beside(at, nrm, taken, size)  # a slider on a joint or another slider: drawn beside it
        taken.append(p)
        if float(norm(p - at)) > 0:  # its place in the chain, dashed
            plot_line(pn.ax, [at[0], p[0]], [at[1], p[1]], color="#4d4d4d", linewidth=0.8, linestyle="--", zorder=4)
            moved = True
        rail = np.array([p - 1.6 * size * d, p + 1.6 * size * d])
        plot_line(pn.ax, rail[:, 0], rail[:, 1], color="black", linewidth=1.2, zorder=5)
        for r in rail:  # the rail's end stops
            stop = np.array([r - 0.35 * size * nrm, r + 0.35 * size * nrm])
            plot_line(pn.ax, stop[:, 0], stop[:, 1], color="black", linewidth=1.2, zorder=5)
        block = np.array([p + a * 0.6 * size * d + b * 0.4 * size * nrm for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))])
        put_artist(pn.ax, Polygon(block, closed=True, facecolor="black" if c.fixed else "white", edgecolor="black",
                                  linewidth=1.6, zorder=6))
        pn.placer.markers.append(box_of(pn.placer, np.vstack([rail, block])))
        text = f"{c.name} prismatic" if pn.build else c.name
        if pn.build:
            text += f" at {pn.xy(at)}, direction ({short_number(d[0])}, {short_number(d[1])})"
        text += _typed_value_text(pn, c, "c", "{length}/{force}")
        if c.fixed:
            text += _fixed_text(pn)
        pn.label_component(c, text, [p], "black", [p], own=[p])
    if pn.build:
        pn.queue(2, "prismatic joints: drawn where placed, no link length; not judged for crossings or the "
                    "workspace", [sliders[0].position], 8, "#4d4d4d")
    pn.handles.append(Line2D([], [], color="black", marker="s", markersize=7, markerfacecolor="white",
                             markeredgecolor="black", markeredgewidth=1.6, linewidth=1.2,
                             label="prismatic joint (slider on its rail)"))
    if moved:
        pn.handles.append(Line2D([], [], color="#4d4d4d", linewidth=0.8, linestyle="--",
                                 label="a slider drawn beside the joint at its place"))


def _beside(at, nrm, taken, size):
    """Where a slider at ``at`` is drawn: there, or the first of ``at ± k · 3 size · nrm`` (k = 1,
    2, …; across its rail) clear of the points ``taken`` by 2.5 sizes (a prismatic joint acts the
    same anywhere: its drawing position is only its place in the chain)."""
    clear = lambda q: all(float(norm(q - t)) >= 2.5 * size for t in taken)  # noqa: E731
    for k in range(9):
        for sign in ((1.0,) if k == 0 else (1.0, -1.0)):
            q = at + sign * k * 3.0 * size * nrm
            if clear(q):
                return q
    return at


def _fitted_size(at, offsets, size, lim, span):
    """The size of a symbol drawn at ``at + size * offsets``, reduced (to half at most) where the
    symbol would otherwise reach past the panel's edge (less 1 % of the span): the ground and
    the end effector of a joint near the edge are drawn whole, not clipped."""
    lo = np.array([lim[0], lim[2]]) + 0.01 * span
    hi = np.array([lim[1], lim[3]]) - 0.01 * span
    fit = size
    for off in np.asarray(offsets, dtype=float):
        for k in range(2):
            if off[k] > 0:
                fit = min(fit, (hi[k] - at[k]) / off[k])
            elif off[k] < 0:
                fit = min(fit, (lo[k] - at[k]) / off[k])
    return max(fit, 0.5 * size)


def _gripper_marker():
    """Legend marker of the end-effector symbol (stem and open jaw, as drawn after J5).

    A path, not a mathtext glyph: a ``$...$`` marker builds matplotlib's mathtext parser,
    which costs more than the rest of a first drawing."""
    # stem 1.3, jaw 1.1 wide and 0.8 deep (the proportions of _draw_end_effector), centred on x
    x0 = -0.25
    verts = [(-1.3 - x0, 0.0), (0.0 - x0, 0.0),
             (0.8 - x0, 0.55), (0.0 - x0, 0.55), (0.0 - x0, -0.55), (0.8 - x0, -0.55)]
    codes = [Path.MOVETO, Path.LINETO, Path.MOVETO, Path.LINETO, Path.LINETO, Path.LINETO]
    return MarkerStyle(Path(verts, codes), fillstyle="none", capstyle="round", joinstyle="miter")


# --------------------------------------------------------------------------------------------
# Parallel
# --------------------------------------------------------------------------------------------
def _zigzag(a, b, amplitude, turns=6):
    """Polyline of a spring symbol from a to b: straight leads, then a zig-zag."""
    d = b - a
    length = norm(d)
    if not length > 0:
        return np.array([a, b])
    u = d / length
    n = np.array([-u[1], u[0]])
    lead = 0.2
    pts = [a, a + lead * d]
    k = 2 * turns
    for i in range(k):
        f = lead + (1 - 2 * lead) * (i + 0.5) / k
        pts.append(a + f * d + (amplitude if i % 2 == 0 else -amplitude) * n)
    pts += [a + (1 - lead) * d, b]
    return np.array(pts)


def draw_parallel(pn: Panel):
    """Each spring's axis (clipped), zig-zag and attachment points, then the legend entries."""
    any_fixed = False
    torsional = False
    for idx, c in enumerate(pn.m.components):
        if c.type == "torsional":
            _draw_torsional(pn, c, _SPRING_COLOURS[idx % len(_SPRING_COLOURS)])
            torsional = True
            continue
        _draw_spring(pn, c, _SPRING_COLOURS[idx % len(_SPRING_COLOURS)])
        any_fixed = any_fixed or c.fixed
    if torsional:
        pn.handles.append(Line2D([], [], color="#555555", linewidth=1.5, marker=_spiral_marker(), markersize=11,
                                 linestyle="none", fillstyle="none", label="torsional spring (a couple)"))
    pn.handles.append(Line2D([], [], color="#555555", linewidth=1.5, marker="o", markersize=5.5,
                             markerfacecolor="white", markeredgecolor="#555555",
                             label="line spring (attachment points)"))
    pn.handles.append(Line2D([], [], color="#555555", linewidth=0.7, alpha=0.55, label="spring axis"))
    if any_fixed:
        pn.handles.append(Line2D([], [], color="#555555", linewidth=2.6, marker="s", markersize=7,
                                 markerfacecolor="black", markeredgecolor="black", label="fixed spring (given)"))


def _draw_spring(pn: Panel, c, colour):
    ax, placer = pn.ax, pn.placer
    seg = clip_line(c.wrench, pn.lim)
    if seg is not None:
        a, b = seg
        plot_line(ax, [a[0], b[0]], [a[1], b[1]], color=colour, linewidth=0.7, alpha=0.55, zorder=2)
        placer.add_segment(a, b, tag=("axis", c.name))
    e0, e1 = c.ends
    length = norm(e1 - e0)
    amp = min(0.013 * pn.span, 0.15 * length) if length > 0 else 0.0
    zz = _zigzag(e0, e1, amp)
    lw = 2.6 if c.fixed else 1.5
    plot_line(ax, zz[:, 0], zz[:, 1], color=colour, linewidth=lw, zorder=5, solid_joinstyle="miter")
    placer.add_polyline(list(zz), tag=("spring", c.name))
    if c.fixed:
        plot_line(ax, [e0[0], e1[0]], [e0[1], e1[1]], marker="s", markersize=7, markerfacecolor="black",
              markeredgecolor="black", linestyle="none", zorder=6)
    else:
        plot_line(ax, [e0[0], e1[0]], [e0[1], e1[1]], marker="o", markersize=5.5, markerfacecolor="white",
              markeredgecolor=colour, markeredgewidth=1.4, linestyle="none", zorder=6)
    placer.add_marker(e0, 4.0)
    placer.add_marker(e1, 4.0)
    placer.add_site(e0)
    placer.add_site(e1)
    text = c.name + _value_text(pn, c, "k")
    if pn.build:
        if c.ends_given:
            text += f"  L = {pn.length(length)}"
            for e in (e0, e1):
                pn.queue(1, pn.xy(e), [e], 8.5, colour, (), "normal", own=[e])
        else:  # no attachments in the file: its axis, as written
            text += f"  axis through {pn.xy(c.point)}, direction ({short_number(c.direction[0])}, {short_number(c.direction[1])})"
    if c.fixed:
        text += _fixed_text(pn)
    mid = 0.5 * (e0 + e1)
    anchors = [mid] + [e0 + f * (e1 - e0) for f in (0.3, 0.7, 0.15, 0.85)]
    pn.label_component(c, text, anchors, colour, [c.point, e0, e1], along=(e0, e1), own=list(zz))


def _spiral(centre, radius, turns=2.5):
    """Polyline of a torsional spring symbol: an Archimedean spiral out to ``radius`` about
    ``centre``, 24 points a turn (rotations by 15°, whose cosine and sine are square roots: no
    trigonometric function, the same bits on every CPU)."""
    c15, s15 = (np.sqrt(6.0) + np.sqrt(2.0)) / 4.0, (np.sqrt(6.0) - np.sqrt(2.0)) / 4.0
    steps = int(24 * turns)
    u, pts = np.array([1.0, 0.0]), []
    for i in range(steps + 1):
        pts.append(centre + radius * (0.12 + 0.88 * i / steps) * u)
        u = np.array([c15 * u[0] - s15 * u[1], s15 * u[0] + c15 * u[1]])
    return np.array(pts)


def _spiral_marker():
    """Legend marker of the torsional spring symbol (the spiral as drawn)."""
    return MarkerStyle(Path(_spiral(np.zeros(2), 1.0)), fillstyle="none")


def _draw_torsional(pn: Panel, c, colour):
    """A torsional spring: a spiral at its drawing point (a couple acts the same anywhere; without
    a point, the stiffness centre), labelled with its stiffness (force·length/rad)."""
    radius = 0.03 * pn.span
    sp = _spiral(c.point, radius)
    plot_line(pn.ax, sp[:, 0], sp[:, 1], color=colour, linewidth=2.6 if c.fixed else 1.5, zorder=5)
    pn.placer.add_polyline(list(sp), tag=("spring", c.name))
    pn.placer.add_marker(c.point, 4.0)
    text = f"{c.name} torsional" if pn.build else c.name
    if pn.build:
        text += f" at {pn.xy(c.point)}"
    text += _typed_value_text(pn, c, "k", "{force}·{length}/rad")
    if c.fixed:
        text += _fixed_text(pn)
    anchors = [c.point + radius * np.array(v) for v in ((0.0, 1.4), (1.4, 0.0), (0.0, -1.4), (-1.4, 0.0))]
    pn.label_component(c, text, anchors, colour, [c.point], own=[c.point])
