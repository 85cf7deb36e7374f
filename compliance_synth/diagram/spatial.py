"""The drawing of a spatial mechanism (docs/formats.md, "Spatial mechanism files"): a 3-D view
(mplot3d, orthographic) and the three orthographic projections (xy, xz, yz) of its joints or
springs, with their names, values and pitches, the centre p₀ of the target, and a table of the
numbers to build it from (points, directions, attachment points, values, pitches).

What is drawn of each element (:func:`spatial_items`):

* an element with an axis position (line and screw springs, revolute and helical joints): a
  segment of its axis -- between its attachment points when the file gives them, else of length
  ℓ₆ centred on the axis point nearest the centre; screw springs and helical joints dashed;
* a torsional spring or a prismatic joint (a direction only): an arrow from the centre along its
  direction (a torsional spring's with two heads, the moment vector's sign), their lengths
  staggered so that parallel ones stay apart.

Labels are placed in display points, greedily in the elements' order: each at the first of a
few offsets around its anchor whose box meets no label placed before and stays in its panel
(:func:`place_labels`); leader lines join the far ones to their anchors.  Text is measured as the
planar diagrams measure it (``figure.text_measure``, the SVG renderer at 72 dpi), in the same
settings (``svg.drawing_style``), so the SVG is the same bytes on every run.

This module imports matplotlib: it is imported when a spatial drawing is drawn.
"""
from __future__ import annotations

import io
import math

import numpy as np
from matplotlib.backends.backend_svg import FigureCanvasSVG, RendererSVG
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import FancyArrowPatch
from matplotlib.ticker import MaxNLocator
from mpl_toolkits.mplot3d import proj3d

from .figure import blank_axes, text_measure
from .panel import plot_line, short_number

__all__ = ["spatial_figure", "spatial_items", "place_labels", "LABEL_GID"]

LABEL_GID = "spatial-label"  # every placed label's gid starts with it (tests find them by it)

# colour and line style of each element type
STYLE = {
    "line": ("#1f5fa8", "-"), "screw": ("#c0392b", "--"), "torsional": ("#2e8b3a", "-"),
    "revolute": ("#6a3d9a", "-"), "helical": ("#d35400", "--"), "prismatic": ("#7f5a2a", "-"),
}
WORDS = {"line": "line spring", "screw": "screw spring", "torsional": "torsional spring",
         "revolute": "revolute joint", "helical": "helical joint", "prismatic": "prismatic joint"}
FREE = ("torsional", "prismatic")  # a direction only: drawn as an arrow from the centre
PLANES = (("xy", 0, 1), ("xz", 0, 2), ("yz", 1, 2))  # the projections: the plane, its two coordinates
# Offsets tried for a label, in display points: radii, then the eight directions at each.
RADII = (7.0, 16.0, 28.0, 42.0, 60.0, 84.0)
DIRECTIONS = ((1, 1), (1, -1), (-1, 1), (-1, -1), (1, 0), (-1, 0), (0, 1), (0, -1))
BOX_PAD = 2.0  # points around a label's text: its white box (and the gap kept between boxes)
LABEL_SIZE = 8


def _num(v):
    """``v`` to 4 significant digits (the diagrams' labels), never "-0"."""
    return short_number(float(v) + 0.0)


def _vec(p):
    return "(" + ", ".join(_num(c) for c in p) + ")"


def value_unit(kind, units):
    """The unit of an element's value (``""`` without units): k of a line or screw spring in
    force/length, of a torsional spring force·length/rad; c of a revolute or helical joint
    rad/(force·length), of a prismatic joint length/force."""
    if not units:
        return ""
    f, L = units["force"], units["length"]
    return {"line": f"{f}/{L}", "screw": f"{f}/{L}", "torsional": f"{f}·{L}/rad",
            "revolute": f"rad/({f}·{L})", "helical": f"rad/({f}·{L})", "prismatic": f"{L}/{f}"}[kind]


def _centre_and_scale(mech):
    """The centre p₀ (None for a target without one) and the drawing's length scale: ℓ₆, else
    the spread of the points written, else 1."""
    t = mech.target
    centre = None if t.centre is None else np.array(t.centre, float)
    pts = [np.array(e.point, float) for e in mech.elements if e.point is not None]
    pts += [np.array(p, float) for pair in mech.attachments if pair for p in pair]
    scale = t.ell if t.ell is not None and t.ell > 0 else None
    if scale is None:
        mid = np.mean(pts, axis=0) if pts else np.zeros(3)
        spread = max((float(np.abs(p - mid).max()) for p in pts), default=0.0)
        scale = 2 * spread if spread > 0 else 1.0
    return centre, float(scale)


def spatial_items(mech):
    """What is drawn of each element: a list of dicts with ``name``, ``kind``, ``value``, ``pitch``,
    ``segment`` (two points: the axis' segment or the arrow's tail and tip), ``arrow`` (bool),
    ``attachments`` (two points or None) and ``anchor`` (the point its label is by); and the
    centre (None without one) and length scale (:func:`_centre_and_scale`)."""
    centre, scale = _centre_and_scale(mech)
    origin = centre if centre is not None else np.zeros(3)
    items, free = [], 0
    for name, e, pair in zip(mech.names, mech.elements, mech.attachments):
        u = np.array(e.axis, float)
        if e.kind in FREE:
            length = (0.45 + 0.12 * free) * scale
            free += 1
            seg = (origin, origin + length * u)
            anchor = seg[1]
        else:
            p = np.array(e.point, float)
            if pair is not None:
                seg = (np.array(pair[0], float), np.array(pair[1], float))
            else:
                d = origin - p
                q = p + float(d[0] * u[0] + d[1] * u[1] + d[2] * u[2]) * u  # elementwise: no BLAS kernel
                seg = (q - 0.5 * scale * u, q + 0.5 * scale * u)
            anchor = seg[0] + 0.72 * (seg[1] - seg[0])
        items.append({"name": name, "kind": e.kind, "value": e.value, "pitch": e.pitch, "segment": seg,
                      "arrow": e.kind in FREE, "attachments": pair, "anchor": anchor})
    return items, centre, scale


def label_text(item, units, full=True):
    """``S1: k = 2000 N/m`` (with ``, h = 0.1 m/rad`` for a pitch); just the name when not ``full``."""
    if not full:
        return item["name"]
    symbol = "c" if item["kind"] in ("revolute", "prismatic", "helical") else "k"
    u = value_unit(item["kind"], units)
    text = f"{item['name']}: {symbol} = {_num(item['value'])}" + (f" {u}" if u else "")
    if item["kind"] in ("screw", "helical"):
        text += f", h = {_num(item['pitch'])}" + (f" {units['length']}/rad" if units else "")
    return text


def _box(anchor, offset, size):
    """The box (x0, y0, x1, y1) of a label of ``size`` (w, h) whose text sits at ``anchor`` +
    ``offset`` on the side the offset points to, and its alignment."""
    (ax_, ay), (dx, dy), (w, h) = anchor, offset, size
    ha = "left" if dx > 0 else ("right" if dx < 0 else "center")
    va = "bottom" if dy > 0 else ("top" if dy < 0 else "center")
    x, y = ax_ + dx, ay + dy
    x0 = x if ha == "left" else (x - w if ha == "right" else x - w / 2)
    y0 = y if va == "bottom" else (y - h if va == "top" else y - h / 2)
    return (x0 - BOX_PAD, y0 - BOX_PAD, x0 + w + BOX_PAD, y0 + h + BOX_PAD), ha, va


def _overlap(a, b):
    """The area two boxes share (0 if they are apart)."""
    w = min(a[2], b[2]) - max(a[0], b[0])
    h = min(a[3], b[3]) - max(a[1], b[1])
    return w * h if w > 0 and h > 0 else 0.0


def _contains(box, p, margin=3.0):
    return box[0] - margin <= p[0] <= box[2] + margin and box[1] - margin <= p[1] <= box[3] + margin


def _crosses(box, seg):
    """Whether the segment ``seg`` ((x0, y0), (x1, y1)) meets the box (Liang–Barsky clipping)."""
    (x0, y0), (x1, y1) = seg
    lo, hi = 0.0, 1.0
    for p, q in ((x0 - x1, x0 - box[0]), (x1 - x0, box[2] - x0), (y0 - y1, y0 - box[1]), (y1 - y0, box[3] - y0)):
        if p == 0:
            if q < 0:
                return False
        elif p < 0:
            lo = max(lo, q / p)
        else:
            hi = min(hi, q / p)
    return lo <= hi


def place_labels(requests, placed=None, segments=()):
    """Greedy, deterministic placement.  ``requests``: ``(anchor, size, frame, avoid)`` in display
    points (``frame`` the panel's box, ``avoid`` points not to cover); ``segments``: the drawn
    lines not to cover.  Each label takes the first offset (:data:`RADII` × :data:`DIRECTIONS`)
    whose box stays in its frame, meets no box placed before (``placed``, which grows) and covers
    no point or segment; failing that, the first that meets no box and covers the fewest; failing
    that, the one that meets the least.  Returns ``(offset, box, ha, va)`` per request."""
    placed = [] if placed is None else placed
    out = []
    for anchor, size, frame, avoid in requests:
        best, best_key = None, None
        for r in RADII:
            for dx, dy in DIRECTIONS:
                n = math.hypot(dx, dy)
                offset = (r * dx / n, r * dy / n)
                box, ha, va = _box(anchor, offset, size)
                clash = sum(_overlap(box, b) for b in placed)
                inside = frame[0] <= box[0] and box[2] <= frame[2] and frame[1] <= box[1] and box[3] <= frame[3]
                covers = sum(_contains(box, p) for p in avoid) + sum(_crosses(box, g) for g in segments)
                key = (clash > 0, not inside, covers, clash)
                if best_key is None or key < best_key:
                    best, best_key = (offset, box, ha, va), key
                if key == (False, False, 0, 0):
                    break
            if best_key == (False, False, 0, 0):
                break
        placed.append(best[1])
        out.append(best)
    return out


def _limits(items, centre, scale):
    """A cube (lo, hi) per axis, the same span on each, around everything drawn."""
    pts = [p for it in items for p in it["segment"]] + ([centre] if centre is not None else [])
    pts = np.array(pts, float) if pts else np.zeros((1, 3))
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    mid = (lo + hi) / 2
    half = max(float((hi - lo).max()) / 2, 0.25 * scale) * 1.18
    return [(float(m - half), float(m + half)) for m in mid]


def _draw_3d(ax, items, centre, lim, units):
    unit = f" [{units['length']}]" if units else ""
    ax.set_proj_type("ortho")
    ax.view_init(elev=24, azim=-58)
    ax.set_xlim(*lim[0])
    ax.set_ylim(*lim[1])
    ax.set_zlim(*lim[2])
    ax.set_box_aspect((1, 1, 1))
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(_locator())
    ax.set_xlabel("x" + unit)
    ax.set_ylabel("y" + unit)
    ax.set_zlabel("z" + unit)
    ax.tick_params(labelsize=7)
    for it in items:
        colour, ls = STYLE[it["kind"]]
        a, b = it["segment"]
        if it["arrow"]:
            d = b - a
            ax.quiver(*a, *d, color=colour, arrow_length_ratio=0.18, linewidth=1.6)
            if it["kind"] == "torsional":
                ax.quiver(*a, *(0.8 * d), color=colour, arrow_length_ratio=0.2, linewidth=1.6)
        else:
            ax.plot(*zip(a, b), color=colour, linestyle=ls, linewidth=2.0)
            if it["attachments"] is not None:
                ax.plot(*zip(a, b), linestyle="none", marker="o", markersize=4.5, markerfacecolor="white",
                        markeredgecolor=colour)
    if centre is not None:
        ax.plot([centre[0]], [centre[1]], [centre[2]], linestyle="none", marker="+", markersize=11,
                markeredgewidth=1.6, color="black")


def _locator():
    return MaxNLocator(nbins=4)


def _draw_projection(ax, items, centre, lim, i, j, plane, units):
    unit = f" [{units['length']}]" if units else ""
    ax.set_xlim(*lim[i])
    ax.set_ylim(*lim[j])
    ax.xaxis.set_major_locator(_locator())
    ax.yaxis.set_major_locator(_locator())
    ax.tick_params(labelsize=7)
    ax.set_xlabel(plane[0] + unit, fontsize=8)
    ax.set_ylabel(plane[1] + unit, fontsize=8)
    along = "xyz"[3 - i - j]  # the coordinate the projection drops
    ax.set_title(f"projection on {plane} (along {along})", fontsize=9)
    span = lim[i][1] - lim[i][0]
    for it in items:
        colour, ls = STYLE[it["kind"]]
        a, b = it["segment"]
        a2, b2 = (float(a[i]), float(a[j])), (float(b[i]), float(b[j]))
        if math.hypot(b2[0] - a2[0], b2[1] - a2[1]) < 0.02 * span:  # along the view: a point
            plot_line(ax, [a2[0]], [a2[1]], linestyle="none", marker="o", markersize=7, markerfacecolor="white",
                      markeredgecolor=colour, markeredgewidth=1.4)
            plot_line(ax, [a2[0]], [a2[1]], linestyle="none", marker=".", markersize=4, color=colour)
            continue
        if it["arrow"]:
            heads = (1.0, 0.8) if it["kind"] == "torsional" else (1.0,)
            for f in heads:
                tip = (a2[0] + f * (b2[0] - a2[0]), a2[1] + f * (b2[1] - a2[1]))
                ax.add_patch(FancyArrowPatch(a2, tip, arrowstyle="-|>", mutation_scale=10, color=colour,
                                             linewidth=1.4, shrinkA=0, shrinkB=0))
        else:
            plot_line(ax, [a2[0], b2[0]], [a2[1], b2[1]], color=colour, linestyle=ls, linewidth=1.8)
            if it["attachments"] is not None:
                plot_line(ax, [a2[0], b2[0]], [a2[1], b2[1]], linestyle="none", marker="o", markersize=4,
                          markerfacecolor="white", markeredgecolor=colour)
    if centre is not None:
        plot_line(ax, [float(centre[i])], [float(centre[j])], linestyle="none", marker="+", markersize=10,
                  markeredgewidth=1.4, color="black")


def _table_rows(mech, items):
    units = mech.units
    rows = []
    for it, e in zip(items, mech.elements):
        u = value_unit(it["kind"], units)
        pair = it["attachments"]
        rows.append([it["name"], WORDS[it["kind"]], "—" if e.point is None else _vec(e.point), _vec(e.axis)]
                    + ([] if mech.mechanism == "serial" else
                       ["—" if pair is None else f"{_vec(pair[0])} – {_vec(pair[1])}"])
                    + [_num(it["value"]) + (f" {u}" if u else ""),
                       _num(it["pitch"]) if it["kind"] in ("screw", "helical") else "—"])
    return rows


def spatial_figure(mech, status=None):
    """The Figure (72 dpi, on matplotlib's SVG canvas; no pyplot) and the SVG renderer that
    measured its labels, of a :class:`~compliance_synth.spatial.mechanism6.SpatialMechanism`.
    ``status``: ``{"epsilon": ε}`` for a file that does not realize its target (the title says so;
    ``"note"``, when given, is the title's words instead).
    Call inside ``svg.drawing_style``."""
    items, centre, scale = spatial_items(mech)
    lim = _limits(items, centre, scale)
    units = mech.units
    n = len(items)
    serial = mech.mechanism == "serial"
    # layout in inches: title, the 3-D view (left) with the legend (right), the three projections,
    # the table of numbers
    fw, h3, hp, row = 12.0, 6.0, 3.9, 0.24
    ht = row * (n + 1) + 0.5
    fh = 0.75 + h3 + hp + ht
    fig = Figure(figsize=(fw, fh), dpi=72)
    FigureCanvasSVG(fig)
    top = 1 - 0.75 / fh
    ax3 = fig.add_axes((0.02, top - h3 / fh, 0.62, h3 / fh), projection="3d")
    proj = []
    for k in range(3):
        a = fig.add_axes((0.06 + k * 0.33, (ht + 0.45) / fh, 0.26, (hp - 0.75) / fh))
        blank_axes(a)
        proj.append(a)
    tab = fig.add_axes((0.02, 0.1 / fh, 0.96, (ht - 0.2) / fh))
    tab.set_axis_off()

    what = "joints" if serial else "springs"
    counts = ", ".join(f"{sum(it['kind'] == k for it in items)} {WORDS[k].split()[0]}"
                       for k in STYLE if any(it["kind"] == k for it in items))
    title = f"Spatial {mech.mechanism} mechanism ({n} {what}: {counts})"
    if status is not None:
        title += " — " + (status.get("note") or f"not realized (ε = {status['epsilon']:.2e})")
    fig.text(0.02, 1 - 0.15 / fh, title, fontsize=12, va="top")
    _draw_3d(ax3, items, centre, lim, units)
    ax3.set_title("3-D view (orthographic)", fontsize=10)
    for (plane, i, j), a in zip(PLANES, proj):
        _draw_projection(a, items, centre, lim, i, j, plane, units)
    _legend(fig, ax3, items, centre, units, serial)
    heads = (["name", "type", "point" + (f" [{units['length']}]" if units else ""), "axis" if serial else "direction"]
             + ([] if serial else ["attachment points"])
             + ["compliance" if serial else "stiffness", "pitch" + (f" [{units['length']}/rad]" if units else "")])
    table = tab.table(cellText=_table_rows(mech, items), loc="upper center", cellLoc="left", colLabels=heads)
    table.auto_set_font_size(False)
    table.set_fontsize(7.5)
    table.auto_set_column_width(list(range(len(heads))))
    for cell in table.get_celld().values():
        cell.set_height(row / (ht - 0.2))
        cell.set_linewidth(0.4)

    renderer = RendererSVG(fw * 72, fh * 72, io.StringIO())
    fig.draw(renderer)  # lays out the axes (aspect, the 3-D projection) where the labels are measured
    _labels(fig, renderer, ax3, proj, items, units)
    return fig, renderer


def _legend(fig, ax3, items, centre, units, serial):
    handles = []
    for kind in STYLE:
        if any(it["kind"] == kind for it in items):
            colour, ls = STYLE[kind]
            marker = ">" if kind in FREE else None
            words = WORDS[kind] + (" (arrow: its direction, from the centre)" if kind in FREE else "")
            if kind in ("screw", "helical"):
                words += " (dashed; h: pitch)"
            handles.append(Line2D([], [], color=colour, linestyle=ls, marker=marker, linewidth=2, label=words))
    if any(it["attachments"] is not None for it in items):
        handles.append(Line2D([], [], linestyle="none", marker="o", markerfacecolor="white", markeredgecolor="0.3",
                              label="attachment point"))
    if centre is not None:
        handles.append(Line2D([], [], linestyle="none", marker="+", markersize=10, color="black",
                              label=f"centre p₀ = {_vec(centre)}" + (f" {units['length']}" if units else "")))
    handles.append(Line2D([], [], linestyle="none", marker="o", markerfacecolor="white", markeredgecolor="0.3",
                          markersize=7, label="in a projection: an axis along the view"))
    symbol = "c" if serial else "k"
    head = [f"{symbol}: the {'compliance' if serial else 'stiffness'} of each element's unit "
            f"{'twist' if serial else 'wrench'}", "values to 4 significant digits"]
    fig.legend(handles=handles, loc="upper left", bbox_to_anchor=(0.66, 1 - 0.85 / fig.get_figheight()),
               fontsize=8, title="\n".join(head), title_fontsize=8, frameon=True, alignment="left")


def _labels(fig, renderer, ax3, proj, items, units):
    """Every label placed (:func:`place_labels`) and drawn: the full one (name, value, pitch) in the
    3-D view, the name in each projection."""
    measure = text_measure(fig, renderer)
    placed = []
    M = ax3.get_proj()
    panels = [(ax3, True, None)] + [(a, False, (i, j)) for a, (_, i, j) in zip(proj, PLANES)]
    for ax, full, plane in panels:
        def shown(p):  # a point of space in display points of this panel
            q = proj3d.proj_transform(*p, M)[:2] if plane is None else (float(p[plane[0]]), float(p[plane[1]]))
            return tuple(float(v) for v in ax.transData.transform(q))

        anchors = [shown(it["anchor"]) for it in items]
        segments = [(shown(it["segment"][0]), shown(it["segment"][1])) for it in items]
        frame = tuple(ax.bbox.extents)
        texts = [label_text(it, units, full) for it in items]
        requests = [(a, measure(t, LABEL_SIZE), frame, [b for b in anchors if b != a])
                    for a, t in zip(anchors, texts)]
        for it, a, t, (offset, _, ha, va) in zip(items, anchors, texts, place_labels(requests, placed, segments)):
            far = math.hypot(*offset) > RADII[1]
            xy = tuple(ax.transAxes.inverted().transform(a))
            ax.annotate(t, xy=xy, xycoords="axes fraction", xytext=offset, textcoords="offset points",
                        ha=ha, va=va, fontsize=LABEL_SIZE, color=STYLE[it["kind"]][0], zorder=30,
                        gid=f"{LABEL_GID}-{it['name']}", annotation_clip=False,
                        bbox={"boxstyle": "square,pad=0.15", "facecolor": "white", "edgecolor": "none",
                              "alpha": 0.85},
                        arrowprops={"arrowstyle": "-", "color": "0.55", "linewidth": 0.5, "shrinkA": 0,
                                    "shrinkB": 0} if far else None)
