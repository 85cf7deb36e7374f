"""The scene of a diagram, computed with numpy only: the limits of the main panel, the core near
the centre, the second panels (zoom, whitened frame) and the figure's layout.

Two kinds of mechanism get a second panel below the main one (same figure, same width, drawn by
the same functions), and only these:

* multi-scale -- the main panel's content spans at least 8 times the core near the centre (the
  centre and the components and construction points inside the largest gap, by a ratio over 2,
  of their distances from it), so the core would be at most 1/8 of the plot: a zoom around the
  centre, to scale in the file's units, shown by a dashed box in the main panel.  The labels of
  the components, construction points and centre inside that box move to the zoom.
* anisotropic -- the target's intrinsic condition number κ >= 100: the physical picture is the
  whitened one squeezed by sqrt(κ) >= 10, axes drawn within a few degrees of each other.  The
  same construction in the whitened frame (``frames.normalization``: points by the twist map A,
  lines by A^-T; centre at the origin, ℓ = 1), titled as an affine view not to scale, components
  named without values; if it is multi-scale itself, it shows the core, with an arrow at the
  edge naming each component off it and its distance in ℓ.
"""
from __future__ import annotations

import copy
import math

import numpy as np

from compliance_synth.geometry import screws
from compliance_synth.numerics.linalg3 import matvec, norm
from compliance_synth.tolerances import SCALE_FLOOR

from .model import Mech, decimals_for, spread_of, workspace_points

# Margin added on each side of the bounding box of everything drawn (fraction of its size).
_MARGIN = 0.12
# Construction points and centres farther than this many times the components' spread from the
# components are left out of the limits (their lines are simply clipped).
_FAR_FACTOR = 20.0
# Construction points farther than this many times the components' spread beyond the components'
# bounding box are "far" (linear-flexure-guide: T23 2.4 spreads below the springs): the physical
# panels leave them out of their limits, so the mechanism fills the panel, and the main panel
# shows each as an arrow at its edge with the point's coordinates (:meth:`.panel.Panel.draw_far_points`).
# The paper's Sec. 6.2 T23 (1.4 spreads beyond) stays in the drawing.
_EDGE_FACTOR = 1.5
# The build view's limits contain the workspace unless it spans more than this many times the
# components' spread (it is then clipped: the mechanism stays readable).
_BUILD_WORKSPACE_FACTOR = 4.0
# Height/width ratio of the plotted area is kept within these bounds (the shorter side grows).
_ASPECT_MIN, _ASPECT_MAX = 0.55, 1.45
_AXES_WIDTH_IN = 6.6
# Second panels (see second_panels).  Whitened frame: from κ = 100 on, the whitened unit disc is drawn
# as an ellipse of axis ratio sqrt(κ) >= 10, so lines 45° apart in the whitened frame (where the
# sampler spreads them) are drawn within 6° of each other and points along the weak direction
# within a tenth of the spread: axes and joints overlap and their labels pile up.
_KAPPA_PANEL = 100.0
# Zoom: the content of the main panel spans at least this many times the core near the centre
# (see _focus_points); the core then covers at most 1/8 of the plot, a few dozen points, less
# than one label.
_ZOOM_FACTOR = 8.0
# The core ends at a gap in the distances from the centre of at least this ratio.
_GAP_RATIO = 2.0


# --------------------------------------------------------------------------------------------
# Limits
# --------------------------------------------------------------------------------------------
def _far_points(m: Mech):
    """The construction points (name -> point) more than ``_EDGE_FACTOR`` spreads of the
    components beyond their bounding box (none without components or with a spread of 0)."""
    comps = m.component_points()
    spread = spread_of(comps)
    if not comps or not spread > 0:
        return {}
    arr = np.asarray(comps, dtype=float)
    lo, hi = arr.min(axis=0), arr.max(axis=0)
    reach = _EDGE_FACTOR * spread
    return {k: p for k, p in sorted(m.points.items())
            if max(lo[0] - p[0], p[0] - hi[0], lo[1] - p[1], p[1] - hi[1]) > reach}


def _content_points(m: Mech, edge=True):
    """What the limits of a whole-mechanism panel contain: every component point, and the
    construction points and centre within ``_FAR_FACTOR`` spreads of the components; with
    ``edge`` (the physical panels) not the far points of :func:`_far_points` either."""
    comps = m.component_points()
    far = _far_points(m) if edge else {}
    extra = [p for k, p in m.points.items() if k not in far] + ([m.centre] if m.centre is not None else [])
    if comps:
        arr = np.asarray(comps)
        lo, hi = arr.min(axis=0), arr.max(axis=0)
        mid = 0.5 * (lo + hi)
        spread = spread_of(comps)
        scale = spread if spread > 0 else (m.ell if m.ell is not None else 1.0)
        keep = [p for p in extra if norm(p - mid) <= _FAR_FACTOR * scale]
    else:
        keep = extra
    allpts = comps + keep
    if not allpts:
        allpts = [np.zeros(2)]
    return allpts


def _framed(allpts, ell):
    """Limits around ``allpts``: a margin on each side and the height/width ratio kept within
    ``[_ASPECT_MIN, _ASPECT_MAX]`` (the shorter side grows)."""
    arr = np.asarray(allpts, dtype=float)
    lo, hi = arr.min(axis=0), arr.max(axis=0)
    size = hi - lo
    big = float(size.max())
    if big <= 0:
        big = ell if ell is not None else 1.0
        big = big if big > 0 else 1.0
    size = np.maximum(size, 0.25 * big)
    mid = 0.5 * (lo + hi)
    size = size * (1 + 2 * _MARGIN)
    ratio = size[1] / size[0]
    if ratio < _ASPECT_MIN:
        size[1] = _ASPECT_MIN * size[0]
    elif ratio > _ASPECT_MAX:
        size[0] = size[1] / _ASPECT_MAX
    return (float(mid[0] - size[0] / 2), float(mid[0] + size[0] / 2),
            float(mid[1] - size[1] / 2), float(mid[1] + size[1] / 2))


def scene_limits(m: Mech, edge=True):
    """``(xmin, xmax, ymin, ymax)`` of the main panel: what it shows (:func:`_content_points`; the
    far points left out with ``edge``) within a margin, its aspect ratio bounded (:func:`_framed`)."""
    return _framed(_content_points(m, edge), m.ell)


def _build_limits(m: Mech):
    """Limits of the build view: the components, the centre and the workspace (unless it spans
    more than ``_BUILD_WORKSPACE_FACTOR`` times the components' spread)."""
    comps = m.component_points()
    pts = list(comps) + ([m.centre] if m.centre is not None else [])
    ws = workspace_points(m.workspace)
    spread = spread_of(comps)
    if ws and (not comps or spread_of(ws) <= _BUILD_WORKSPACE_FACTOR * max(spread, SCALE_FLOOR)):
        pts += ws
    return _framed(pts if pts else [np.zeros(2)], m.ell)


# --------------------------------------------------------------------------------------------
# Second panels: zoom on the core, whitened frame
# --------------------------------------------------------------------------------------------
def _focus_points(m: Mech):
    """The core near the centre: the centre and the components and construction points inside
    the largest gap of their distances from it.

    Each component counts at its farthest point (joint; spring point and attachment points),
    each construction point at itself.  With the items sorted by distance ``d``, the core is
    the inner part of the split where ``d[k+1] / d[k]`` is largest and at least ``_GAP_RATIO``,
    among the splits that keep at least two components inside and leave something outside.
    Returns the points of the core, or [] when there is no such gap (one scale)."""
    c = m.centre
    if c is None:
        return []
    items = []  # (distance, is a component, points)
    for comp in m.components:
        pts = m.points_of(comp)
        items.append((max(math.hypot(*(p - c)) for p in pts), True, pts))
    for _, p in sorted(m.points.items()):
        items.append((math.hypot(*(p - c)), False, [p]))
    items.sort(key=lambda r: (r[0], not r[1]))
    best, split, inner = _GAP_RATIO, None, 0
    for k in range(len(items) - 1):
        inner += items[k][1]
        if inner < 2 or not items[k][0] > 0:
            continue
        ratio = items[k + 1][0] / items[k][0]
        if ratio > best:
            best, split = ratio, k + 1
    if split is None:
        return []
    return [c] + [p for it in items[:split] for p in it[2]]


def _clustered(content, focus):
    """The multi-scale trigger: the plotted content spans at least ``_ZOOM_FACTOR`` times the
    extent of the core and its construction points (larger side of each bounding box)."""
    f = spread_of(focus)
    return len(focus) >= 2 and f > 0 and spread_of(content) >= _ZOOM_FACTOR * f


def _whitening(m: Mech):
    """``(κ, A, A^-T)`` of the target (``compliance_synth.behaviour.frames.normalization``), or None when
    the file has no usable target (missing, not positive definite)."""
    n = m.normalization
    if n is None:
        return None
    with np.errstate(all="ignore"):
        kappa = float(n.kappa)
        a, w = np.asarray(n.twist_map, dtype=float), np.asarray(n.wrench_map, dtype=float)
    if not (math.isfinite(kappa) and kappa >= 1.0 and float(n.lambda_min) > 0 and float(n.c_phi) > 0
            and np.all(np.isfinite(a)) and np.all(np.isfinite(w))):
        return None
    return kappa, a, w


def _whitened(m: Mech, a, w):
    """``m`` in the whitened frame: points (joints, attachment and construction points, the
    centre) mapped by the twist map ``a``, lines (spring axes, construction lines) by the
    wrench map ``w = a^-T``.  Incidences and the sides of lines are kept, so the admissible
    regions and their checks are those of the physical mechanism."""
    def pt(p):
        return screws.point_from_twist(matvec(a, screws.twist_from_point(p)))

    def line(wr):
        return screws.unit_wrench(matvec(w, wr))

    mw = copy.copy(m)
    mw.length_unit = "ℓ"
    mw.workspace = None  # the physical panels draw it
    mw.ell = 1.0
    mw.centre = pt(m.centre) if m.centre is not None else None
    comps = m.whitened_components(pt, line)
    mw.components = comps
    mw.by_name = {c.name: c for c in comps}
    mw.lines = {k: line(v) for k, v in m.lines.items()}
    mw.points = {k: pt(v) for k, v in m.points.items()}
    return mw


def _squarer(lim):
    """``lim`` widened, if it is taller than wide, to a square: a second panel goes below the
    main one at its width, and should not make the figure much taller than needed."""
    xmin, xmax, ymin, ymax = lim
    w, h = xmax - xmin, ymax - ymin
    if h <= w:
        return lim
    mid = 0.5 * (xmin + xmax)
    return (mid - h / 2, mid + h / 2, ymin, ymax)


def second_panels(m: Mech):
    """The second panels the mechanism needs, in drawing order (below the main panel).

    * ``zoom`` -- multi-scale: :func:`_clustered` on the physical drawing (the main panel's
      content vs. the core near the centre, :func:`_focus_points`).
      The zoom shows that core to scale; its labels move there.
    * ``whitened`` -- anisotropy: κ of the target >= ``_KAPPA_PANEL``.  The same construction
      in the whitened frame; when the whitened drawing is itself multi-scale (fixed components
      far away in ℓ) it shows the core, with an arrow at the edge for each component off it.

    Each is a dict: kind, mech, lim (and focused, kappa / magnification).
    """
    out = []
    focus = _focus_points(m)
    if _clustered(_content_points(m), focus):
        lim = _squarer(_framed(focus, m.ell))
        main = scene_limits(m)
        mag = max(main[1] - main[0], main[3] - main[2]) / max(lim[1] - lim[0], lim[3] - lim[2])
        out.append({"kind": "zoom", "mech": m, "lim": lim, "focused": True, "magnification": mag})
    wh = _whitening(m)
    if wh is not None and wh[0] >= _KAPPA_PANEL:
        mw = _whitened(m, wh[1], wh[2])
        focus_w = _focus_points(mw)
        focused = _clustered(_content_points(mw, edge=False), focus_w)
        lim = _squarer(_framed(focus_w, 1.0) if focused else scene_limits(mw, edge=False))
        out.append({"kind": "whitened", "mech": mw, "lim": lim, "focused": focused, "kappa": wh[0]})
    return out


# --------------------------------------------------------------------------------------------
# The figure's layout
# --------------------------------------------------------------------------------------------
class Scene:
    """Everything the drawing needs before matplotlib is involved: the mechanism ``m``, the
    main panel's limits ``lim``, the second panels ``extra`` (:func:`second_panels`), the figure's
    ``size`` (inches) and the axes' ``rects`` (figure fractions; the main panel first)."""

    def __init__(self, m: Mech):
        self.m = m
        self.lim = scene_limits(m)
        self.extra = second_panels(m)
        self.size, self.rects = _layout(self.lim, self.extra)
        self.zoom = next((p for p in self.extra if p["kind"] == "zoom"), None)
        self.far = _far_points(m)


class BuildScene:
    """The build view: the mechanism alone (``m`` without its construction), the limits
    (:func:`_build_limits`), the layout of one panel with its legend, and the ``decimals`` of
    its coordinates and lengths: 4 significant digits of the components' extent (200 mm: 0.1 mm)."""

    def __init__(self, m: Mech):
        mb = copy.copy(m)
        mb.has_construction, mb.points, mb.lines = False, {}, {}
        self.m = mb
        self.lim = _build_limits(mb)
        self.size, self.rects = _layout(self.lim, [])
        spread = spread_of(mb.component_points())
        self.decimals = decimals_for(spread if spread > 0 else (mb.ell or 1.0))


def side_by_side(layouts):
    """One figure of several layouts ``(size, rects)`` side by side, their tops aligned:
    ``((width, height), rects)`` with every rect in the new figure's fractions."""
    width = sum(size[0] for size, _ in layouts)
    height = max(size[1] for size, _ in layouts)
    rects, x0 = [], 0.0
    for (fw, fh), own in layouts:
        y0 = height - fh
        for x, y, w, h in own:
            rects.append(((x0 + x * fw) / width, (y0 + y * fh) / height, w * fw / width, h * fh / height))
        x0 += fw
    return (width, height), rects


def _layout(lim, extra):
    """``((width, height), rects)``: the main panel ``_AXES_WIDTH_IN`` wide at the aspect of
    ``lim``, a legend column right of it, and each second panel below it at the same width."""
    xmin, xmax, ymin, ymax = lim
    ratio = (ymax - ymin) / (xmax - xmin)
    aw, ah = _AXES_WIDTH_IN, _AXES_WIDTH_IN * ratio
    left, right, bottom, top = 0.75, 3.4, 0.6, 0.55
    gap = 0.85  # above a second panel: its two-line title
    heights = [aw * (p["lim"][3] - p["lim"][2]) / (p["lim"][1] - p["lim"][0]) for p in extra]
    below = sum(gap + h + bottom for h in heights)
    fw, fh = aw + left + right, ah + bottom + top + below
    rects, y_top = [(left / fw, (bottom + below) / fh, aw / fw, ah / fh)], below
    for h in heights:
        y_top -= gap
        rects.append((left / fw, (y_top - h) / fh, aw / fw, h / fh))
        y_top -= h + bottom
    return (fw, fh), rects
