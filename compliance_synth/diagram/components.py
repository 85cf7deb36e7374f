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
    comps = pn.m.components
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
    for idx, c in enumerate(pn.m.components):
        _draw_spring(pn, c, _SPRING_COLOURS[idx % len(_SPRING_COLOURS)])
        any_fixed = any_fixed or c.fixed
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
