"""Construction diagrams of synthesized mechanisms (paper Figs. 10-13) as SVG text.

``render_svg(mechanism)`` draws a mechanism given as the plain dict of a mechanism file
(DESIGN.md, "Mechanism file"): the components (joints and the chain, or springs and their
axes), the compliance/stiffness centre of the target, and, when the file has a
``construction`` section, the construction lines and points of Sec. 5.1/5.2 and the admissible
regions of Proposition 3 (serial) / Proposition 4 (parallel) that the construction relies on:

* serial, for the joint pairs (J1, J2) and (J3, J4) by role name: the region where the centre
  T_ij of ``C w_ij`` must lie -- the triangle of the other three joints when the line J_iJ_j
  misses it (Fig. 6a), otherwise the double wedge at the joint that the line separates from the
  other two, bounded by the lines from it to those two, minus the triangle (Fig. 6b; Sec. 6.1:
  "T34 is outside triangle J1J2J5 and inside the area bounded by lines l15 and l25");
* parallel, for the spring pairs (S1, S2) and (S3, S4): the triangle formed by the other three
  axes, which ``w_ij = K t_ij`` must miss when T_ij is inside it (Fig. 8a), or must cross
  without crossing the cell of the axes' arrangement that contains T_ij (Fig. 8b) -- which is
  the same as crossing it through two named sides (it cuts off the vertex opposite the third);
  the diagram shades the triangle and names those sides.

A region whose condition the file's own construction point/line violates is labelled
"NOT satisfied".  ``diagram_limits(mechanism)`` gives the data limits of the main panel.

Two kinds of mechanism get a second panel below the main one (same figure, same width, drawn by
the same functions; ``diagram_panels(mechanism)`` names the panels), and only these:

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

Matplotlib is imported inside the drawing functions only: importing this module costs numpy.
Only the parts needed are imported (Figure, the SVG backend, lines, patches; no pyplot, no
mathtext).  The figure is laid out at 72 dpi, so display units are the SVG's points; labels are
measured with the SVG renderer, and the figure is drawn once: the renderer records the box of
everything it draws and the document is cut to it (what ``bbox_inches="tight"`` gets from a
whole layout pass before the drawing).
All line/point algebra goes through :mod:`compliance_synth.screws` (points are twists
``[y, -x, 1]``, lines are wrenches ``[nx, ny, px*ny - py*nx]``).
"""
from __future__ import annotations

import copy
import gc
import io
import itertools
import math

import numpy as np

from compliance_synth import screws
from compliance_synth.frames import normalization
from compliance_synth.linalg3 import det3, dot, matvec, norm

__all__ = ["render_svg", "diagram_limits", "diagram_panels"]

# Margin added on each side of the bounding box of everything drawn (fraction of its size).
_MARGIN = 0.12
# Construction points and centres farther than this many times the components' spread from the
# components are left out of the limits (their lines are simply clipped).
_FAR_FACTOR = 20.0
# Height/width ratio of the plotted area is kept within these bounds (the shorter side grows).
_ASPECT_MIN, _ASPECT_MAX = 0.55, 1.45
# A twist whose third component is below this (relative to its norm) is a point at infinity.
_INF_TOL = 1e-12
_AXES_WIDTH_IN = 6.6
# Second panels (see _panels).  Whitened frame: from κ = 100 on, the whitened unit disc is drawn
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

_SERIAL_ROLES = ("J1", "J2", "J3", "J4", "J5")
_PARALLEL_ROLES = ("S1", "S2", "S3", "S4", "S5")
# (pair, other three) of the construction: Prop. 3/4 (ii) is checked for these two pairs.
_REGION_PAIRS = (((0, 1), (2, 3, 4)), ((2, 3), (0, 1, 4)))

_LINE_COLOURS = ("#1f5fbf", "#2e8b57", "#c0392b", "#8e44ad", "#b8860b", "#16a085", "#d35400")
_NAMED_LINE_COLOURS = {"l12": "#1f5fbf", "l34": "#8e44ad", "l23": "#c0392b", "l14": "#2e8b57",
                       "w12": "#c0392b", "w34": "#8e44ad", "l5": "#1f5fbf", "l_t": "#2e8b57"}
_SPRING_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#8c564b")
_REGION_COLOURS = ("#3b82f6", "#f59e0b")
_POINT_COLOUR = "#b03a00"
_CENTRE_COLOUR = "#d00000"
_ZOOM_COLOUR = "#333333"


# --------------------------------------------------------------------------------------------
# Reading the mechanism dict
# --------------------------------------------------------------------------------------------
def _vec2(value):
    """A finite 2-vector as a float array, or None (missing, null, malformed, infinite)."""
    if value is None:
        return None
    try:
        v = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        return None
    if v.shape != (2,) or not np.all(np.isfinite(v)):
        return None
    return v


def _number(value):
    if value is None or isinstance(value, bool):
        return None
    try:
        x = float(value)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def _line_spec(spec):
    """``{point, direction}`` (or a 3-vector wrench) -> unit wrench, or None."""
    if spec is None:
        return None
    if isinstance(spec, dict):
        p, d = _vec2(spec.get("point")), _vec2(spec.get("direction"))
        if p is None or d is None or not norm(d) > 0:
            return None
        return screws.wrench_from_line(p, d)
    try:
        w = np.asarray(spec, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        return None
    if w.shape != (3,) or not np.all(np.isfinite(w)) or not norm(w[:2]) > 0:
        return None
    return screws.unit_wrench(w)


def _finite_point(twist):
    """Point of a homogeneous twist, or None at (or numerically near) infinity."""
    t = np.asarray(twist, dtype=float)
    if not np.all(np.isfinite(t)) or abs(t[2]) <= _INF_TOL * max(norm(t), 1e-300):
        return None
    p = screws.point_from_twist(t)
    return p if np.all(np.isfinite(p)) else None


class _Mech:
    """The parts of a mechanism dict the diagram needs, validated leniently."""

    def __init__(self, mech: dict):
        mech = mech or {}
        self.kind = "parallel" if mech.get("mechanism") == "parallel" else "serial"
        units = mech.get("units") or {}
        self.length_unit = units.get("length") if isinstance(units, dict) else None
        self.force_unit = units.get("force") if isinstance(units, dict) else None
        self.compliance, self.stiffness = None, None
        target = mech.get("target") or {}
        for key in ("compliance", "stiffness"):
            m = target.get(key) if isinstance(target, dict) else None
            if m is not None:
                try:
                    arr = np.asarray(m, dtype=float)
                except (TypeError, ValueError):
                    arr = None
                if arr is not None and arr.shape == (3, 3) and np.all(np.isfinite(arr)):
                    setattr(self, key, 0.5 * (arr + arr.T))
        self.normalization = self._normalization()  # once: the centre, ℓ and the whitened frame
        self.centre = self._centre()
        self.ell = self._ell()

        self.components = []  # dicts: name, fixed, value, and pos | (wrench, point, attachments)
        names = _SERIAL_ROLES if self.kind == "serial" else _PARALLEL_ROLES
        items = mech.get("joints" if self.kind == "serial" else "springs") or []
        for i, item in enumerate(items):
            item = item or {}
            comp = {
                "name": str(item.get("name", names[i] if i < 5 else f"#{i + 1}")),
                "fixed": bool(item.get("fixed", False)),
            }
            if self.kind == "serial":
                comp["pos"] = _vec2(item.get("position"))
                comp["value"] = _number(item.get("compliance"))
                if comp["pos"] is None:
                    continue
            else:
                p, d = _vec2(item.get("point")), _vec2(item.get("direction"))
                if p is None or d is None or not norm(d) > 0:
                    continue
                comp["point"] = p
                comp["dir"] = d / norm(d)
                comp["wrench"] = screws.wrench_from_line(p, d)
                comp["value"] = _number(item.get("stiffness"))
                att = item.get("attachments")
                pts = [_vec2(a) for a in att] if isinstance(att, (list, tuple)) else []
                comp["attachments"] = (pts[0], pts[1]) if len(pts) == 2 and all(
                    a is not None for a in pts) else None
            self.components.append(comp)
        self.by_name = {c["name"]: c for c in self.components}

        cons = mech.get("construction")
        self.has_construction = isinstance(cons, dict)
        cons = cons if isinstance(cons, dict) else {}
        roles = cons.get("roles") if isinstance(cons.get("roles"), dict) else {}
        self.roles = {r: str(roles.get(r, r)) for r in names}
        self.lines = {}
        for key, spec in (cons.get("lines") or {}).items():
            w = _line_spec(spec)
            if w is not None:
                self.lines[str(key)] = w
        self.points = {}
        for key, val in (cons.get("points") or {}).items():
            p = _vec2(val)
            if p is not None:
                self.points[str(key)] = p
        self.ratio = _number(cons.get("ratio"))

        if self.kind == "parallel":
            self._spring_geometry()

    # centre and characteristic length ------------------------------------------------------
    def _normalization(self):
        """The target's normalization (``frames.normalization``: the one computation of the
        centre, ℓ and the whitened frame), or None when the file has no usable target."""
        if self.compliance is not None:
            matrix, form = self.compliance, "compliance"
        elif self.stiffness is not None:
            matrix, form = self.stiffness, "stiffness"
        else:
            return None
        with np.errstate(all="ignore"):
            return normalization(matrix, form)

    def _centre(self):
        n = self.normalization
        if n is None:
            return None
        r = np.asarray(n.centre, float)
        return r if np.all(np.isfinite(r)) else None

    def _ell(self):
        """Characteristic length sqrt(tr(D)/c_phi) in the centre frame (DESIGN.md), or None."""
        n = self.normalization
        val = float(n.ell) if n is not None else math.nan
        return val if math.isfinite(val) and val > 0 else None

    def _spring_geometry(self):
        """Attachment points of every spring (given, or the axis point +- half a length)."""
        pts = [c["point"] for c in self.components]
        spread = _spread(pts)
        length = self.ell if self.ell is not None else (spread if spread > 0 else 1.0)
        if spread > 0:
            length = min(max(length, 0.15 * spread), 0.6 * spread)
        for c in self.components:
            if c["attachments"] is None:
                c["ends"] = (c["point"] - 0.5 * length * c["dir"], c["point"] + 0.5 * length * c["dir"])
                c["ends_given"] = False
            else:
                c["ends"] = c["attachments"]
                c["ends_given"] = True

    # helpers -------------------------------------------------------------------------------
    def component_points(self):
        if self.kind == "serial":
            return [c["pos"] for c in self.components]
        out = []
        for c in self.components:
            out.append(c["point"])
            out.extend(c["ends"])
        return out

    def role(self, role_name):
        return self.by_name.get(self.roles.get(role_name, role_name))


def _spread(points):
    if not points:
        return 0.0
    arr = np.asarray(points, dtype=float)
    return float(np.max(np.ptp(arr, axis=0)))


# --------------------------------------------------------------------------------------------
# Limits
# --------------------------------------------------------------------------------------------
def _content_points(m: _Mech):
    """What the limits of a whole-mechanism panel contain: every component point, and the
    construction points and centre within ``_FAR_FACTOR`` spreads of the components."""
    comps = m.component_points()
    extra = list(m.points.values()) + ([m.centre] if m.centre is not None else [])
    if comps:
        arr = np.asarray(comps)
        lo, hi = arr.min(axis=0), arr.max(axis=0)
        mid = 0.5 * (lo + hi)
        spread = _spread(comps)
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


def _limits(m: _Mech):
    return _framed(_content_points(m), m.ell)


def diagram_limits(mechanism: dict) -> tuple[float, float, float, float]:
    """Data limits ``(xmin, xmax, ymin, ymax)`` of the diagram of ``mechanism`` (its main panel).

    They contain every joint (serial) or spring point and attachment point (parallel), every
    finite construction point and the centre, with a margin of 12 % on each side; construction
    points or a centre more than 20 times the components' spread away are left out.
    """
    return _limits(_Mech(mechanism))


# --------------------------------------------------------------------------------------------
# Second panels: zoom on the core, whitened frame
# --------------------------------------------------------------------------------------------
def _focus_points(m: _Mech):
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
        pts = [comp["pos"]] if m.kind == "serial" else [comp["point"], *comp["ends"]]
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
    f = _spread(focus)
    return len(focus) >= 2 and f > 0 and _spread(content) >= _ZOOM_FACTOR * f


def _whitening(m: _Mech):
    """``(κ, A, A^-T)`` of the target (``compliance_synth.frames.normalization``), or None when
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


def _whitened(m: _Mech, a, w):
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
    mw.ell = 1.0
    mw.centre = pt(m.centre) if m.centre is not None else None
    comps = []
    for c in m.components:
        d = dict(c)
        if m.kind == "serial":
            d["pos"] = pt(c["pos"])
        else:
            d["wrench"] = line(c["wrench"])
            d["dir"] = screws.line_from_wrench(d["wrench"])[1]
            d["point"] = pt(c["point"])
            d["ends"] = (pt(c["ends"][0]), pt(c["ends"][1]))
            if c["attachments"] is not None:
                d["attachments"] = d["ends"]
        comps.append(d)
    mw.components = comps
    mw.by_name = {c["name"]: c for c in comps}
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


def _panels(m: _Mech):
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
        main = _limits(m)
        mag = max(main[1] - main[0], main[3] - main[2]) / max(lim[1] - lim[0], lim[3] - lim[2])
        out.append({"kind": "zoom", "mech": m, "lim": lim, "focused": True, "magnification": mag})
    wh = _whitening(m)
    if wh is not None and wh[0] >= _KAPPA_PANEL:
        mw = _whitened(m, wh[1], wh[2])
        focus_w = _focus_points(mw)
        focused = _clustered(_content_points(mw), focus_w)
        lim = _squarer(_framed(focus_w, 1.0) if focused else _limits(mw))
        out.append({"kind": "whitened", "mech": mw, "lim": lim, "focused": focused, "kappa": wh[0]})
    return out


def diagram_panels(mechanism: dict) -> tuple[str, ...]:
    """Names of the panels of the diagram of ``mechanism``: ``"main"``, then ``"zoom"`` when the
    drawing is multi-scale (its content spans >= 8 times the core near the centre: the centre and
    the components and construction points inside the largest gap, by a ratio >= 2, of their
    distances from it) and ``"whitened"`` when the target's intrinsic condition number κ is
    >= 100."""
    return ("main",) + tuple(p["kind"] for p in _panels(_Mech(mechanism)))


# --------------------------------------------------------------------------------------------
# Geometry on screws
# --------------------------------------------------------------------------------------------
def _box_lines(lim):
    xmin, xmax, ymin, ymax = lim
    return [screws.wrench_from_line([xmin, 0.0], [0.0, 1.0]), screws.wrench_from_line([xmax, 0.0], [0.0, 1.0]),
            screws.wrench_from_line([0.0, ymin], [1.0, 0.0]), screws.wrench_from_line([0.0, ymax], [1.0, 0.0])]


def _clip_line(w, lim):
    """The segment of line ``w`` inside the box ``lim``, as two points, or None."""
    xmin, xmax, ymin, ymax = lim
    eps = 1e-9 * max(xmax - xmin, ymax - ymin)
    pts = []
    for edge in _box_lines(lim):
        p = _finite_point(screws.meet(w, edge))
        if p is not None and xmin - eps <= p[0] <= xmax + eps and ymin - eps <= p[1] <= ymax + eps:
            pts.append(p)
    if len(pts) < 2:
        return None
    _, n = screws.line_from_wrench(w)
    s = [float(dot(p, n)) for p in pts]
    a, b = pts[int(np.argmin(s))], pts[int(np.argmax(s))]
    if norm(b - a) <= eps:
        return None
    return a, b


def _clip_polygon(poly, halfplanes):
    """Sutherland-Hodgman: ``poly`` (list of points) cut by halfplanes ``(w, sign)``,
    keeping the points ``x`` with ``sign * (w . t(x)) >= 0``."""
    out = [np.asarray(p, dtype=float) for p in poly]
    for w, sign in halfplanes:
        if not out:
            break
        new = []
        vals = [sign * float(screws.incidence(screws.twist_from_point(p), w)) for p in out]
        for k in range(len(out)):
            p, q = out[k], out[(k + 1) % len(out)]
            vp, vq = vals[k], vals[(k + 1) % len(out)]
            if vp >= 0:
                new.append(p)
            if (vp >= 0) != (vq >= 0):
                x = _finite_point(screws.meet(screws.join(screws.twist_from_point(p),
                                                          screws.twist_from_point(q)), w))
                if x is not None:
                    new.append(x)
        out = new
    return out if len(out) >= 3 else []


def _box_polygon(lim):
    xmin, xmax, ymin, ymax = lim
    return [np.array([xmin, ymin]), np.array([xmax, ymin]), np.array([xmax, ymax]), np.array([xmin, ymax])]


def _side(point_twist, w):
    return float(np.sign(screws.incidence(point_twist, w)))


def _oriented_towards(f, x):
    """``f`` with its sign chosen so that ``f . x > 0``."""
    return f if float(dot(f, x)) >= 0 else -f


def _prop_ii_satisfied(elements, f, x):
    """Exact check of condition (ii) of Props. 3/4 for one pair, in either reading.

    ``elements``: the other three elements (joint twists, or spring wrenches); ``f`` the
    co-element of the pair (the line through the two joints, or the twist at the two axes'
    meet); ``x`` what the construction put there (the unit twist at T_ij, or the line of
    ``w_ij``).  With ``f`` oriented so that ``f . x > 0`` (``f^T M f > 0``), ``x`` is a positive
    multiple of ``M f = sum_m v_m (e_m . f) e_m``; evaluating on the join ``g_m`` of the other two
    elements gives ``g_m . x ~ v_m (e_m . f)(e_m . g_m)``, so ``v_m >= 0`` for all three iff the
    signs agree.  Returns True/False, or None when a sign is numerically zero.
    """
    f = _oriented_towards(np.asarray(f, float), np.asarray(x, float))
    xs = np.asarray(x, float)
    for m in range(3):
        a, b = [elements[k] for k in range(3) if k != m]
        g = screws.join(a, b)
        gn = norm(g)
        if not gn > 0:
            return None
        g = g / gn
        lhs = float(dot(g, xs)) / max(norm(xs), 1e-300)
        rhs = float(dot(elements[m], f)) * float(dot(elements[m], g))
        if abs(lhs) < 1e-12 or abs(rhs) < 1e-12 * max(norm(elements[m]) ** 2, 1e-300):
            return None
        if (lhs > 0) != (rhs > 0):
            return False
    return True


def _digits(name):
    return name[1:] if len(name) > 1 and name[0] in "JS" else name


# --------------------------------------------------------------------------------------------
# Admissible regions
# --------------------------------------------------------------------------------------------
def _serial_regions(m: _Mech, lim):
    """Region dicts (polys, label, colour, lines) for Prop. 3 (ii) on the pairs (J1,J2), (J3,J4)."""
    out = []
    box = _box_polygon(lim)
    for k, ((i, j), others) in enumerate(_REGION_PAIRS):
        roles = [_SERIAL_ROLES[r] for r in (i, j) + others]
        comps = [m.role(r) for r in roles]
        if any(c is None for c in comps):
            continue
        t = [screws.twist_from_point(c["pos"]) for c in comps]
        names = [c["name"] for c in comps]
        tri = t[2:]
        area = float(det3(np.array(tri)))
        size = max(_spread([c["pos"] for c in comps]), 1e-300)
        if abs(area) <= 1e-12 * size * size:  # (a float's ** 2 raises on overflow; * gives inf)
            continue
        w = screws.join(t[0], t[1])
        if not norm(w[:2]) > 0:
            continue
        pair_label = f"T{_digits(roles[0])}{_digits(roles[1])}"
        tri_label = "△" + "".join(names[2:])
        sides = [_side(tv, w) for tv in tri]
        nonzero = [s for s in sides if s != 0]
        if all(s == nonzero[0] for s in nonzero):
            # Fig. 6a: T_ij inside the triangle of the other three joints.
            halfplanes = []
            for q in range(3):
                a, b = [tri[r] for r in range(3) if r != q]
                edge = screws.join(a, b)
                halfplanes.append((edge, _side(tri[q], edge)))
            polys = [_clip_polygon(box, halfplanes)]
            label = f"{pair_label} ∈ {tri_label}"
            bounds = []
        else:
            # Fig. 6b: the joint alone on its side of l_ij is the apex of a double wedge.
            lone = next(q for q in range(3) if sides.count(sides[q]) == 1 and sides[q] != 0) \
                if any(sides.count(s) == 1 and s != 0 for s in sides) else 0
            a, b = [q for q in range(3) if q != lone]
            va, vb, vl = tri[a], tri[b], tri[lone]
            la, lb, lab = screws.join(vl, va), screws.join(vl, vb), screws.join(va, vb)
            sa, sb, sl = _side(vb, la), _side(va, lb), _side(vl, lab)
            polys = [_clip_polygon(box, [(la, sa), (lb, sb), (lab, -sl)]),
                     _clip_polygon(box, [(la, -sa), (lb, -sb)])]
            nl, na, nb = names[2 + lone], names[2 + a], names[2 + b]
            # The bounding lines are named by the joints they pass through, as the triangle is
            # ("J1J4"): "l14" would read as the construction line of the paper's roles.
            l1 = "".join(sorted((nl, na)))
            l2 = "".join(sorted((nl, nb)))
            label = f"{pair_label}: outside {tri_label}, between {l1} and {l2}"
            bounds = [(l1, la), (l2, lb)]
        tp = m.points.get(pair_label)
        if tp is not None:
            ok = _prop_ii_satisfied(tri, w, screws.twist_from_point(tp))
            if ok is False:
                label += " — NOT satisfied"
        polys = [p for p in polys if p]
        if polys:
            out.append({"polys": polys, "label": label, "colour": _REGION_COLOURS[k % 2], "lines": bounds})
    return out


def _parallel_regions(m: _Mech, lim):
    """Region dicts (polys, label, colour, lines) for Prop. 4 (ii) on the pairs (S1,S2), (S3,S4)."""
    out = []
    box = _box_polygon(lim)
    for k, ((i, j), others) in enumerate(_REGION_PAIRS):
        roles = [_PARALLEL_ROLES[r] for r in (i, j) + others]
        comps = [m.role(r) for r in roles]
        if any(c is None for c in comps):
            continue
        w = [c["wrench"] for c in comps]
        names = [c["name"] for c in comps]
        tri = w[2:]
        verts = []
        for q in range(3):
            a, b = [tri[r] for r in range(3) if r != q]
            verts.append(screws.meet(a, b))  # vertex opposite axis q
        if any(_finite_point(v) is None for v in verts):
            continue  # two of the three axes are parallel: no bounded triangle
        vp = [screws.unit_twist(v) for v in verts]
        if abs(float(det3(np.array(tri)))) <= 1e-12:
            continue  # concurrent axes
        tij = screws.meet(w[0], w[1])
        pair_label = f"T{_digits(roles[0])}{_digits(roles[1])}"
        wij_label = f"w{_digits(roles[0])}{_digits(roles[1])}"
        tri_label = "△" + "".join(names[2:])
        tri_planes = [(tri[q], _side(vp[q], tri[q])) for q in range(3)]
        tri_poly = _clip_polygon(box, tri_planes)
        tp = _finite_point(tij)
        colour = _REGION_COLOURS[k % 2]
        if tp is None:
            continue
        tu = screws.twist_from_point(tp)
        pattern = [_side(tu, tri[q]) * s for q, (_, s) in enumerate(tri_planes)]
        check = None
        wline = m.lines.get(wij_label)
        if wline is not None:
            check = _prop_ii_satisfied(tri, tu, wline)
        bad = " — NOT satisfied" if check is False else ""
        if not tri_poly:
            continue
        if all(s > 0 for s in pattern):
            # Fig. 8a: T_ij inside the triangle; w_ij must not cross it.
            label = f"{pair_label} ∈ {tri_label}: {wij_label} must miss it{bad}"
        else:
            # Fig. 8b: w_ij must cross the triangle without crossing the arrangement cell that
            # holds T_ij.  Equivalently (sign rule of _prop_ii_satisfied) it must enter and leave
            # through the two sides other than the side on the axis m whose sign differs from the
            # other two: w_ij cuts off the vertex opposite that side.
            m_odd = next((q for q in range(3) if pattern[q] != 0 and pattern.count(pattern[q]) == 1), None)
            if m_odd is None or 0 in pattern:  # T_ij on an axis of the triangle
                label = f"{tri_label}: {wij_label} must cross it{bad}"
            else:
                sides = [names[2 + q] for q in range(3) if q != m_odd]
                label = f"{tri_label}: {wij_label} must cross sides {sides[0]}, {sides[1]}{bad}"
        out.append({"polys": [tri_poly], "label": label, "colour": colour, "lines": []})
    return out


# --------------------------------------------------------------------------------------------
# Label placement (greedy, in display points)
# --------------------------------------------------------------------------------------------
# Candidate offsets around an anchor, in rank order (rank = radius index * 8 + direction index):
# (ox, oy, ux, uy) with (ox, oy) the offset of the box corner/edge nearest the anchor.
_PLACE_RADII = (4.0, 9.0, 16.0, 26.0)
_PLACE_DIRS = ((1, 1), (1, -1), (-1, 1), (-1, -1), (1, 0), (-1, 0), (0, 1), (0, -1))


def _candidate_offsets():
    rows = []
    for r in _PLACE_RADII:
        for ux, uy in _PLACE_DIRS:
            n = math.hypot(ux, uy)
            rows.append((r * ux / n, r * uy / n, ux, uy))
    return np.array(rows, dtype=float)


_CANDIDATES = _candidate_offsets()


class _Placer:
    """Greedy placement of text boxes avoiding markers, segments and earlier labels.

    Everything is in display points (the figure is drawn at 72 dpi).  The candidates of one
    label (32 boxes around each of its anchors) are scored at once against all obstacles with
    numpy; the per-box arithmetic and the summation order are those of the scalar rules
    (``score``), so the choice is the same box.
    """

    def __init__(self, ax, renderer, fontprops_for):
        self.ax = ax
        self.renderer = renderer
        self.fontprops_for = fontprops_for
        self.scale = 72.0 / ax.figure.dpi
        bb = ax.get_window_extent(renderer)
        self.frame = (bb.x0 * self.scale, bb.y0 * self.scale, bb.x1 * self.scale, bb.y1 * self.scale)
        self.boxes = []      # placed label boxes
        self.markers = []    # marker boxes
        self.segments = []   # (p, q, tag)
        self._segment_cache = {}
        # data -> points: transData is affine (linear axes) and fixed while the labels are placed
        (a, b, c), (d, e, f), _ = ax.transData.get_affine().get_matrix() * self.scale
        self._affine = (float(a), float(b), float(c), float(d), float(e), float(f))

    def to_pt(self, xy):
        a, b, c, d, e, f = self._affine
        x, y = float(xy[0]), float(xy[1])
        return np.array([a * x + b * y + c, d * x + e * y + f])

    def add_marker(self, xy, radius=4.5):
        x, y = self.to_pt(xy)
        self.markers.append((x - radius, y - radius, x + radius, y + radius))

    def add_segment(self, a, b, tag=None):
        self.segments.append((self.to_pt(a), self.to_pt(b), tag))
        self._segment_cache.clear()

    def add_polyline(self, pts, tag=None):
        for a, b in zip(pts[:-1], pts[1:]):
            self.add_segment(a, b, tag)

    def text_size(self, text, fontsize, weight="normal"):
        w, h, d = self.renderer.get_text_width_height_descent(
            text, self.fontprops_for(fontsize, weight), ismath=False)
        # + the rounded white background box (pad 0.12 em each side) and a little air
        pad = 2 * 0.12 * fontsize + 1.5
        return w * self.scale + pad, h * self.scale + pad

    @staticmethod
    def _overlaps(x0, y0, x1, y1, others):
        """Overlap areas of the boxes (x0, y0, x1, y1) (arrays, n) with ``others`` (m, 4): (n, m)."""
        o = np.asarray(others, dtype=float).reshape(-1, 4)
        dx = np.minimum(x1[:, None], o[None, :, 2]) - np.maximum(x0[:, None], o[None, :, 0])
        dy = np.minimum(y1[:, None], o[None, :, 3]) - np.maximum(y0[:, None], o[None, :, 1])
        return np.where((dx > 0) & (dy > 0), dx * dy, 0.0)

    @staticmethod
    def _segs_hit_boxes(p, q, x0, y0, x1, y1):
        """Liang-Barsky for every (box, segment) pair: does segment p[k]q[k] meet box i? (n, m)

        The four edges as one array: the entry parameter t0 and the exit t1 after each edge are
        running maxima and minima along it, and a pair misses once t0 > t1 after some edge
        (for finite ends that is after the last; an infinite end can make a later t0 NaN)."""
        px, py = p[:, 0], p[:, 1]
        dx, dy = q[:, 0] - px, q[:, 1] - py
        pp = np.stack([-dx, dx, -dy, dy])[:, None, :]                             # (4, 1, m)
        qq = np.stack([px - x0[:, None], x1[:, None] - px, py - y0[:, None], y1[:, None] - py])  # (4, n, m)
        zero = pp == 0
        with np.errstate(divide="ignore", invalid="ignore"):
            r = qq / np.where(zero, 1.0, pp)
        t0 = np.maximum.accumulate(np.where(pp < 0, r, 0.0), axis=0)
        t1 = np.minimum.accumulate(np.where(pp > 0, r, 1.0), axis=0)
        return ~((zero & (qq < 0)) | (t0 > t1)).any(axis=0)

    def _segment_arrays(self, ignore_tags):
        """Ends ``p``, ``q`` (m, 2) of the segments not tagged ``ignore_tags`` and their bounding
        boxes ``lo``, ``hi``; kept until a segment is added (the labels are placed after all are)."""
        if ignore_tags not in self._segment_cache:
            kept = [(p, q) for p, q, tag in self.segments if tag is None or tag not in ignore_tags]
            p = np.array([s[0] for s in kept], dtype=float).reshape(-1, 2)
            q = np.array([s[1] for s in kept], dtype=float).reshape(-1, 2)
            self._segment_cache[ignore_tags] = (p, q, np.minimum(p, q), np.maximum(p, q))
        return self._segment_cache[ignore_tags]

    def scores(self, x0, y0, x1, y1, ignore_tags=()):
        """Penalty of every candidate box: outside the frame, over earlier labels, over markers,
        crossed by segments (except those tagged ``ignore_tags``)."""
        fx0, fy0, fx1, fy1 = self.frame
        area = (x1 - x0) * (y1 - y0)
        out = (np.maximum(0.0, fx0 - x0) + np.maximum(0.0, x1 - fx1) + np.maximum(0.0, fy0 - y0)
               + np.maximum(0.0, y1 - fy1))
        terms = [(400.0 * out)[:, None]]
        if self.boxes:
            terms.append(30.0 * self._overlaps(x0, y0, x1, y1, self.boxes))
        if self.markers:
            terms.append(12.0 * self._overlaps(x0, y0, x1, y1, self.markers))
        p, q, lo, hi = self._segment_arrays(ignore_tags)
        if len(p):
            # only segments that reach the box around all candidates can hit one; the others
            # would add zero columns (x + 0.0 == x: the sums are unchanged)
            near = ~((hi[:, 0] < x0.min() - 1.0) | (lo[:, 0] > x1.max() + 1.0)
                     | (hi[:, 1] < y0.min() - 1.0) | (lo[:, 1] > y1.max() + 1.0))
            if near.any():
                hit = self._segs_hit_boxes(p[near], q[near], x0, y0, x1, y1)
                terms.append(np.where(hit, (0.35 * area)[:, None], 0.0))
        # cumulative sum: the same left-to-right additions as a scalar loop over the obstacles
        return np.cumsum(np.hstack(terms), axis=1)[:, -1]

    def place(self, text, anchors, fontsize, ignore_tags=(), weight="normal"):
        """Best box among the candidates around each anchor (data coords); returns
        (anchor_data, box_centre_points) and records the box.

        Anchor ``i``'s candidates cost at least ``0.5 i`` (penalties and the rank term are
        non-negative), so once the best so far is below that by more than the 1e-9 tie margin,
        no later anchor can win: the anchors are scored in turn and the rest skipped (the same
        choice as scoring all of them, since each candidate's score is computed alone).
        """
        w, h = self.text_size(text, fontsize, weight)
        ox, oy, ux, uy = _CANDIDATES.T
        rank = np.arange(len(_CANDIDATES), dtype=float)
        best, pick = None, None
        for i, a in enumerate(anchors):
            if best is not None and best < 0.5 * i - 1e-9:
                break
            ax_, ay_ = self.to_pt(a)
            x0 = np.where(ux > 0, ax_ + ox, np.where(ux < 0, ax_ + ox - w, ax_ - w / 2))
            y0 = np.where(uy > 0, ay_ + oy, np.where(uy < 0, ay_ + oy - h, ay_ - h / 2))
            x1, y1 = x0 + w, y0 + h
            sc = self.scores(x0, y0, x1, y1, ignore_tags) + 0.02 * w * h * 0.05 * rank + 0.5 * float(i)
            # first candidate better than every earlier one by more than 1e-9 (a scalar scan keeps
            # the tie-breaking of the rank order exactly)
            for k, sk in enumerate(sc.tolist()):
                if best is None or sk < best - 1e-9:
                    best, pick = sk, (i, k, (float(x0[k]), float(y0[k]), float(x1[k]), float(y1[k])), (ax_, ay_))
        i, k, box, ap = pick
        anchor = anchors[i]
        self.boxes.append(box)
        cx, cy = (box[0] + box[2]) / 2, (box[1] + box[3]) / 2
        return anchor, (cx - ap[0], cy - ap[1])


# --------------------------------------------------------------------------------------------
# Drawing
# --------------------------------------------------------------------------------------------
def _add(ax, artist):
    """Put ``artist`` in ``ax``: ``add_line`` and ``add_patch`` would also grow the data limits
    (for a patch, from its Bezier segments), but every axes' limits are set before anything is
    drawn in it."""
    return ax.add_artist(artist)


def _plot(ax, xs, ys, **style):
    """``ax.plot(xs, ys, **style)`` for one line whose style is given: the Line2D is added
    directly (plot's argument parsing costs as much as the line itself)."""
    from matplotlib.lines import Line2D

    return _add(ax, Line2D(xs, ys, **style))


def _darker(colour, f=0.7):
    r, g, b = (int(colour[i:i + 2], 16) for i in (1, 3, 5))
    return "#%02x%02x%02x" % (int(r * f), int(g * f), int(b * f))


def _fmt(v):
    return f"{v:.4g}"


def _figure(mechanism: dict):
    """Build the matplotlib Figure of the diagram (no pyplot: nothing global is registered).

    Call inside :func:`_style` for identical output.
    """
    return _build(mechanism)[0]


def _inside(p, lim):
    return lim[0] <= p[0] <= lim[1] and lim[2] <= p[1] <= lim[3]


def _blank_axes(ax):
    """What every axes of the diagram has, whatever it shows: equal aspect (by its box), and a
    light grid below everything."""
    ax.set_aspect("equal", adjustable="box")
    ax.grid(True, color="#e6e6e6", linewidth=0.6, zorder=0)
    ax.set_axisbelow(True)


def _setup_axes(ax, lim, title, xlabel, ylabel, title_size=None, nbins=None):
    """Limits, ticks, labels and title of an axes of a blank figure (:func:`_blank_axes`)."""
    xmin, xmax, ymin, ymax = lim
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(ymin, ymax)
    if nbins is not None:
        from matplotlib.ticker import MaxNLocator

        ax.xaxis.set_major_locator(MaxNLocator(nbins=nbins))
        ax.yaxis.set_major_locator(MaxNLocator(nbins=nbins))
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if ax.get_xlim() == (xmin, xmax) and ax.get_ylim() == (ymin, ymax):
        # (otherwise matplotlib widened a span too small for floats, the aspect will then change
        # the axes' size at the drawing, and with it how many ticks the locator gives)
        for axis in (ax.xaxis, ax.yaxis):
            _fix_ticks(axis)
    # matplotlib moves a title up only over x ticks at the top (none here) or over the y axis'
    # offset text ("1e3", "+1.2e5"), and finding out lays out every y tick label again at each
    # draw (a tenth of the drawing).  Without an offset text the title is pinned where that
    # would leave it (y = 1, the axes' top, plus the title pad); with one it stays automatic.
    ax.yaxis.get_majorticklabels()  # formats the ticks, which sets the offset text
    pinned = {} if ax.yaxis.get_major_formatter().get_offset() else {"y": 1.0}
    if title_size is None:
        ax.set_title(title, **pinned)
    else:
        ax.set_title(title, fontsize=title_size, **pinned)


def _fix_ticks(axis):
    """Fix ``axis``' ticks to those its locator puts inside the (final) limits, labelled as its
    formatter labels them, unless the formatter shows an offset ("1e3", "+1.2e5").

    Called once the limits are set as asked (so the axes' size will not change either), when
    the ticks cannot change any more; but matplotlib asks the locator and the formatter again at
    every layout of the axis (several per drawing), and makes a Tick (five artists) for every
    location, also the one or two beyond the limits it never draws.
    """
    from matplotlib.ticker import FixedFormatter, FixedLocator

    locs = axis.get_majorticklocs()
    formatter = axis.get_major_formatter()
    labels = formatter.format_ticks(locs)
    if formatter.get_offset():
        return
    lo, hi = sorted(axis.get_view_interval())
    tol = (hi - lo) * 1e-10  # matplotlib's own "inside the view" test, within 1e-10 of its span
    inside = [(loc, label) for loc, label in zip(locs, labels) if lo - tol <= loc <= hi + tol]
    axis.set_major_locator(FixedLocator([loc for loc, _ in inside]))
    axis.set_major_formatter(FixedFormatter([label for _, label in inside]))


class _Panel:
    """One axes of the diagram and what its drawing functions share.

    ``values``: component labels with values and "(fixed)" (else names only, as in the
    whitened frame, where a spring's value belongs to a rescaled wrench); ``hide``: a box whose
    components, points and centre are labelled in the zoom panel instead; ``zoom_box``: the
    rectangle to draw for the zoom panel; ``offpanel``: an arrow at the edge, with the name and
    distance, for each component off the panel.
    """

    def __init__(self, ax, m, lim, placer, mpl, values=True, hide=None, zoom_box=None, offpanel=False):
        self.ax, self.m, self.lim, self.placer, self.mpl = ax, m, lim, placer, mpl
        self.span = max(lim[1] - lim[0], lim[3] - lim[2])
        self.values, self.hide, self.zoom_box, self.offpanel = values, hide, zoom_box, offpanel
        self.handles = []
        self.pending = []  # (priority, text, anchors, fontsize, colour, ignore_tags, weight)
        self.off = []  # components off the panel: (name, point, colour)

    def hidden(self, pts):
        return self.hide is not None and all(_inside(p, self.hide) for p in pts)

    def label_component(self, c, text, anchors, colour, pts, along=None):
        """Queue the label of component ``c`` at the anchors inside the panel; failing those, at
        points of the segment ``along`` inside it (a spring crossing the panel); failing those
        too, at an arrow at the edge (``offpanel``)."""
        if self.hidden(pts):
            return
        if not self.values:
            text = c["name"]
        inside = [a for a in anchors if _inside(a, self.lim)]
        if not inside and along is not None:
            a, b = along
            seen = [a + f * (b - a) for f in np.linspace(0.02, 0.98, 25)]
            seen = [q for q in seen if _inside(q, self.lim)]
            middle = 0.5 * (len(seen) - 1)  # the middle of the visible part first
            inside = [seen[i] for i in sorted(range(len(seen)), key=lambda i: (abs(i - middle), i))][:6]
        if inside:
            self.pending.append((0, text, inside, 9.5, colour, (), "bold"))
        elif self.offpanel:
            self.off.append((c["name"], np.asarray(anchors[0], dtype=float), colour))

    def draw_offpanel_arrows(self):
        """One arrow at the edge per direction (components within 0.2 rad of each other, as
        seen from the panel's middle, share it), each component labelled with its distance
        from the centre."""
        if not self.off:
            return
        xmin, xmax, ymin, ymax = self.lim
        c0 = np.array([0.5 * (xmin + xmax), 0.5 * (ymin + ymax)])
        # directions from the middle, in order of angle (a pseudo-angle: monotone in the angle,
        # elementwise arithmetic only, so the same on every machine); neighbours closer than
        # 0.2 rad (cosine of their angle above cos 0.2) share an arrow
        items = sorted(((_pseudo_angle(p - c0), name, p, colour, (p - c0) / norm(p - c0))
                        for name, p, colour in self.off if norm(p - c0) > 0), key=lambda r: r[0])
        close = lambda a, b: float(dot(a[4], b[4])) > _COS_GROUP  # noqa: E731
        groups = []
        for it in items:
            if groups and close(groups[-1][-1], it):
                groups[-1].append(it)
            else:
                groups.append([it])
        if len(groups) > 1 and close(groups[-1][-1], groups[0][0]):
            groups[0] = groups.pop() + groups[0]
        ref = self.m.centre if self.m.centre is not None else c0
        for group in groups:
            u = np.sum([g[4] for g in group], axis=0)
            u = u / norm(u)
            reach = [0.46 * (xmax - xmin) / abs(u[0]) if u[0] != 0 else math.inf,
                     0.46 * (ymax - ymin) / abs(u[1]) if u[1] != 0 else math.inf]
            tip = c0 + min(reach) * u
            tail = tip - 0.07 * self.span * u
            colour = group[0][3] if len(group) == 1 else _ZOOM_COLOUR
            self.ax.annotate("", xy=(tip[0], tip[1]), xytext=(tail[0], tail[1]), zorder=9,
                             arrowprops={"arrowstyle": "-|>", "color": colour, "linewidth": 1.4,
                                         "shrinkA": 0, "shrinkB": 0, "mutation_scale": 12})
            self.placer.add_segment(tail, tip)
            self.placer.add_marker(tip, 4.0)
            for _, name, p, col, _ in group:
                dist = float(norm(p - ref))
                self.pending.append((0, f"{name}: {_fmt(dist)} ℓ away", [tail, 0.5 * (tail + tip)], 9.5, col,
                                     (), "bold"))


_COS_GROUP = 0.9800665778412416  # cos(0.2): off-panel components within 0.2 rad share an arrow


def _pseudo_angle(d):
    """A number in [0, 4) increasing with the angle of ``d`` ≠ 0 from the +x axis over [0, 2π)
    (the "diamond angle"), from + − ÷ only.

    >>> [_pseudo_angle(v) for v in ((1, 0), (0, 1), (-1, 0), (0, -1), (1, -1))]
    [0.0, 1.0, 2.0, 3.0, 3.5]
    """
    x, y = float(d[0]), float(d[1])
    if y >= 0:
        return y / (x + y) if x >= 0 else 1.0 - x / (y - x)
    return 2.0 - y / (-x - y) if x < 0 else 3.0 + x / (x - y)


# matplotlib settings of every drawing, over matplotlib's defaults (see _style)
_RC = {
    "svg.fonttype": "none",
    "svg.hashsalt": "csynth",
    "font.family": "sans-serif",
    "font.sans-serif": ["DejaVu Sans", "Bitstream Vera Sans", "Arial", "Helvetica"],
    "font.size": 9,
    "axes.titlesize": 12,
    "axes.labelsize": 10,
    "hatch.linewidth": 0.6,
    "path.simplify": False,
}


def _style():
    """The settings every drawing is made in: matplotlib's defaults, not the user's matplotlibrc
    or rcParams (the same file gives the same SVG on every machine), with ``_RC`` over them.
    A context manager; everything is restored on leaving it."""
    import matplotlib.style

    return matplotlib.style.context(["default", _RC])


_TEXT_METRICS: dict = {}  # (text, font, ismath) -> (width, height, descent) at 72 dpi
_FONT_HEIGHTS: dict = {}  # font -> (ascent, descent, line gap) at 72 dpi
_TEXT_METRICS_MAX = 20000
_TIGHT_PAD = 0.15 * 72  # points of margin around everything drawn (bbox_inches="tight", pad_inches=0.15)
_SVG_CLASSES = None


def _font_key(prop):
    """What the metrics of a FontProperties depend on (it is mutable, so not itself a key)."""
    return (tuple(prop.get_family()), prop.get_style(), prop.get_variant(), prop.get_weight(),
            prop.get_stretch(), prop.get_size_in_points(), prop.get_file(), prop.get_math_fontfamily())


def _font_height_metrics(prop, dpi=72):
    """Ascent, descent and line gap of the font of ``prop`` from its OS/2 or hhea table, as
    matplotlib 3.11's ``Text._get_layout`` reads them (same expressions, so the same floats);
    ``(None, None, None)`` (matplotlib then measures "lp") when the font has neither table."""
    from matplotlib.font_manager import fontManager, get_font

    font = get_font(fontManager._find_fonts_by_props(prop))
    for table_name, linegap_key, ascent_key, descent_key in (
            ("OS/2", "sTypoLineGap", "sTypoAscender", "sTypoDescender"), ("hhea", "lineGap", "ascent", "descent")):
        table = font.get_sfnt_table(table_name)
        if table is None:
            continue
        scale = 1 / font.get_sfnt_table("head")["unitsPerEm"] * prop.get_size_in_points() * dpi / 72
        return table[ascent_key] * scale, -table[descent_key] * scale, table[linegap_key] * scale
    return None, None, None


def _svg_classes():
    """The SVG canvas and renderer, with text measurement cached across figures.

    matplotlib caches text metrics per renderer, and every figure (and the measuring pass
    before ``savefig``) has a new one, so the same labels and tick texts were measured by
    FreeType again for every diagram -- most of the drawing time in a batch.  The metrics do not
    depend on the renderer (the SVG backend measures unhinted text at 72 dpi), so they are kept
    in one dictionary.  ``print_svg`` is matplotlib's own, with this renderer.
    """
    global _SVG_CLASSES
    if _SVG_CLASSES is not None:
        return _SVG_CLASSES
    import codecs

    from matplotlib import cbook
    from matplotlib.backend_bases import RendererBase
    from matplotlib.backends.backend_mixed import MixedModeRenderer
    from matplotlib.backends.backend_svg import FigureCanvasSVG, RendererSVG, _short_float_fmt
    from matplotlib.path import Path

    _UNDRAWN = (Path.STOP, Path.CLOSEPOLY)  # codes whose vertex is ignored

    class Renderer(RendererSVG):
        """The SVG renderer with cached text metrics, recording the box of all it draws.

        ``ink`` is ``[x0, y0, x1, y1]`` (display points, y up) of every path, marker and text
        drawn while ``recording`` (each cut to its clip rectangle): the tight box, found in the
        drawing itself instead of by a layout pass before it.  The diagram draws only these
        three kinds of primitive (collections are drawn path by path; no images).
        """

        recording = True
        ink = None

        def get_text_width_height_descent(self, s, prop, ismath):
            key = (s, _font_key(prop), ismath)
            hit = _TEXT_METRICS.get(key)
            if hit is None:
                if len(_TEXT_METRICS) >= _TEXT_METRICS_MAX:
                    _TEXT_METRICS.clear()
                hit = _TEXT_METRICS[key] = super().get_text_width_height_descent(s, prop, ismath)
            return hit

        def _get_font_height_metrics(self, prop):
            # matplotlib 3.11 asks the renderer for a font's ascent, descent and line gap at every
            # text layout before reading them from the font's tables itself (finding the font
            # file each time): the same numbers, read once per font and size.
            key = _font_key(prop)
            hit = _FONT_HEIGHTS.get(key)
            if hit is None:
                hit = _FONT_HEIGHTS[key] = _font_height_metrics(prop)
            return hit

        def _unbounded(self, gc):
            """Whether what ``gc`` draws may reach beyond the box so far: not when it is clipped
            to a rectangle inside it (the axes' contents, once the axes' background is drawn)."""
            if not self.recording:
                return False
            clip, ink = gc.get_clip_rectangle(), self.ink
            return (clip is None or ink is None or clip.x0 < ink[0] or clip.y0 < ink[1]
                    or clip.x1 > ink[2] or clip.y1 > ink[3])

        def _record(self, gc, x0, y0, x1, y1):
            if not self.recording:
                return
            clip = gc.get_clip_rectangle()
            if clip is not None:
                x0, y0 = max(x0, clip.x0), max(y0, clip.y0)
                x1, y1 = min(x1, clip.x1), min(y1, clip.y1)
            if not (x0 <= x1 and y0 <= y1):
                return
            ink = self.ink
            self.ink = [x0, y0, x1, y1] if ink is None else [
                min(ink[0], x0), min(ink[1], y0), max(ink[2], x1), max(ink[3], y1)]

        @staticmethod
        def _extent(path, transform):
            """Box of the path's vertices (curves lie within their control points), or None."""
            v = path.vertices
            if path.codes is not None:  # a CLOSEPOLY or STOP vertex is not drawn
                v = v[(path.codes != _UNDRAWN[0]) & (path.codes != _UNDRAWN[1])]
            if not len(v):
                return None
            v = transform.transform(v)
            lo, hi = v.min(axis=0), v.max(axis=0)
            if not (np.isfinite(lo).all() and np.isfinite(hi).all()):  # NaN breaks a line
                with np.errstate(invalid="ignore"):
                    lo, hi = np.nanmin(v, axis=0), np.nanmax(v, axis=0)
                if not (np.isfinite(lo).all() and np.isfinite(hi).all()):
                    return None
            return (lo[0], lo[1], hi[0], hi[1])

        def draw_path(self, gc, path, transform, rgbFace=None):
            if self._unbounded(gc):
                box = self._extent(path, transform)
                if box is not None:
                    self._record(gc, *box)
            super().draw_path(gc, path, transform, rgbFace)

        def draw_markers(self, gc, marker_path, marker_trans, path, trans, rgbFace=None):
            if self._unbounded(gc):
                at, mark = self._extent(path, trans), self._extent(marker_path, marker_trans)
                if at is not None and mark is not None:
                    self._record(gc, at[0] + mark[0], at[1] + mark[1], at[2] + mark[2], at[3] + mark[3])
            super().draw_markers(gc, marker_path, marker_trans, path, trans, rgbFace)

        def draw_path_collection(self, *args, **kwargs):
            # each path through draw_path, so that it is recorded (RendererSVG writes large
            # collections itself); the diagram draws none, this keeps the box right if it does
            return RendererBase.draw_path_collection(self, *args, **kwargs)

        def draw_text(self, gc, x, y, s, prop, angle, ismath=False, mtext=None):
            # (x, y) is the left end of the baseline, with y downwards (this renderer's flipy());
            # the box turns about it by ``angle``, counter-clockwise in display coordinates
            w, h, d = self.get_text_width_height_descent(s, prop, ismath)
            y_up = self.height - y
            c, sn = math.cos(math.radians(angle)), math.sin(math.radians(angle))
            xs = [x + u * c - v * sn for u, v in ((0, -d), (w, -d), (w, h - d), (0, h - d))]
            ys = [y_up + u * sn + v * c for u, v in ((0, -d), (w, -d), (w, h - d), (0, h - d))]
            self._record(gc, min(xs), min(ys), max(xs), max(ys))
            super().draw_text(gc, x, y, s, prop, angle, ismath, mtext)

    class Canvas(FigureCanvasSVG):
        def print_svg(self, filename, *, bbox_inches_restore=None, metadata=None, **_):
            # FigureCanvasSVG.print_svg (matplotlib 3.8-3.11) with the recording renderer; the
            # document is then cut to the box of what was drawn (the figure's background
            # excepted), ``_TIGHT_PAD`` points around it, by its size and viewBox.
            dpi = self.figure.dpi
            self.figure.dpi = 72
            width, height = self.figure.get_size_inches()
            w, h = width * 72, height * 72
            out = io.StringIO()
            svg = Renderer(w, h, out, image_dpi=dpi, metadata=metadata)
            renderer = MixedModeRenderer(self.figure, width, height, dpi, svg,
                                         bbox_inches_restore=bbox_inches_restore)
            background = self.figure.patch

            def draw_background(r):
                svg.recording = False
                type(background).draw(background, r)
                svg.recording = True

            background.draw = draw_background
            try:
                self.figure.draw(renderer)
            finally:
                del background.draw
            renderer.finalize()
            text = out.getvalue()
            x0, y0, x1, y1 = svg.ink
            x0, y0, x1, y1 = x0 - _TIGHT_PAD, y0 - _TIGHT_PAD, x1 + _TIGHT_PAD, y1 + _TIGHT_PAD
            f = _short_float_fmt
            old = f'width="{f(w)}pt" height="{f(h)}pt" viewBox="0 0 {f(w)} {f(h)}"'
            new = (f'width="{f(x1 - x0)}pt" height="{f(y1 - y0)}pt" '
                   f'viewBox="{f(x0)} {f(h - y1)} {f(x1 - x0)} {f(y1 - y0)}"')
            assert old in text[:1000], "unexpected SVG header"
            text = text.replace(old, new, 1)
            with cbook.open_file_cm(filename, "w", encoding="utf-8") as fh:
                if not cbook.file_requires_unicode(fh):
                    fh = codecs.getwriter("utf-8")(fh)
                fh.write(text)

    _SVG_CLASSES = (Canvas, Renderer)
    return _SVG_CLASSES


_BLANK_FIGURES: dict = {}  # number of axes -> an empty Figure, pickled (see _blank_figure)
_BLANK_TICKS = 8  # major ticks made in advance on every axis of a blank figure


def _blank_figure(size, rects):
    """An empty 72-dpi Figure of ``size`` inches, on the recording SVG canvas, with a blank
    Axes (:func:`_blank_axes`) at each of ``rects`` (figure fractions).

    Making Axes and their Ticks is about a tenth of a drawing, the same work for every diagram
    with as many panels.  So each number of axes is made once per process, with ``_BLANK_TICKS``
    major ticks on every axis (an axis makes more if it needs them and draws only those it
    needs), and pickled; every diagram unpickles its own copy: new objects each time, so nothing
    of one diagram reaches the next.  Call inside :func:`_style`, as the first blank was made.
    """
    import pickle

    from matplotlib.figure import Figure

    canvas_class, _ = _svg_classes()
    blob = _BLANK_FIGURES.get(len(rects))
    if blob is None:
        blank = Figure(dpi=72)
        for rect in rects:
            ax = blank.add_axes(rect)
            _blank_axes(ax)
            ax.xaxis.get_major_ticks(_BLANK_TICKS)
            ax.yaxis.get_major_ticks(_BLANK_TICKS)
        blob = _BLANK_FIGURES[len(rects)] = pickle.dumps(blank)
    fig = pickle.loads(blob)
    canvas_class(fig)
    fig.set_size_inches(size)
    for ax, rect in zip(fig.axes, rects):
        ax.set_position(rect)
        ax.set_in_layout(True)  # set_position takes an Axes out of layouts; add_axes leaves it in
    return fig


def _build(mechanism: dict):
    """The Figure (72 dpi: display units are points, as in the SVG) and the SVG renderer that
    measured its labels.

    The main panel is the mechanism as built; the second panels of :func:`_panels` go below it,
    at the same width, each drawn by the same :func:`_draw_panel`.  The legend (right of the
    main panel) serves them all.
    """
    _, renderer_class = _svg_classes()
    from matplotlib.font_manager import FontProperties
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch, Polygon, Rectangle
    mpl = {"Line2D": Line2D, "Patch": Patch, "Polygon": Polygon, "Rectangle": Rectangle}
    m = _Mech(mechanism)
    lim = _limits(m)
    extra = _panels(m)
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
    fig = _blank_figure((fw, fh), rects)
    ax, axes2 = fig.axes[0], fig.axes[1:]
    unit = f" [{m.length_unit}]" if m.length_unit else ""
    _setup_axes(ax, lim, "Serial mechanism (5 joints)" if m.kind == "serial" else "Parallel mechanism (5 springs)",
                f"x{unit}", f"y{unit}")
    centre_name = "compliance centre Cc" if m.kind == "serial" else "stiffness centre Ck"
    for p, ax2 in zip(extra, axes2):
        if p["kind"] == "zoom":
            title = (f"zoom ×{p['magnification']:.3g} around the {centre_name}\n"
                     "to scale, physical units (dashed box in the panel above)")
            _setup_axes(ax2, p["lim"], title, f"x{unit}", f"y{unit}", title_size=10.5, nbins=5)
        else:
            title = ("whitened frame (affine view: centre at origin, ℓ = 1; not to scale)\n"
                     f"κ = {p['kappa']:.3g}: read the construction here, build from the physical drawing")
            _setup_axes(ax2, p["lim"], title, "whitened x [ℓ]", "whitened y [ℓ]", title_size=10.5, nbins=5)
        # (nbins=5: fewer ticks than the main panel; they cost a third of a second panel's drawing)

    # Text is measured as the SVG backend measures it when it draws (unhinted, 72 dpi); this
    # renderer writes its header to a scratch buffer and draws nothing.
    renderer = renderer_class(fw * 72, fh * 72, io.StringIO())
    base_font = FontProperties()

    def fontprops_for(size, weight="normal"):
        fp = base_font.copy()
        fp.set_size(size)
        fp.set_weight(weight)
        return fp

    zoom = next((p for p in extra if p["kind"] == "zoom"), None)
    main = _Panel(ax, m, lim, _Placer(ax, renderer, fontprops_for), mpl,
                  hide=zoom["lim"] if zoom else None, zoom_box=zoom["lim"] if zoom else None)
    _draw_panel(main)
    for p, ax2 in zip(extra, axes2):
        _draw_panel(_Panel(ax2, p["mech"], p["lim"], _Placer(ax2, renderer, fontprops_for), mpl,
                           values=p["kind"] == "zoom", offpanel=p["kind"] == "whitened" and p["focused"]))
    handles = main.handles

    # ---- legend (outside the axes, right) ----
    title = []
    if m.kind == "serial" and any(c["value"] is not None for c in m.components):
        u = f" [rad/({m.force_unit}·{m.length_unit})]" if m.force_unit and m.length_unit else ""
        title.append(f"c: joint compliance{u}")
    if m.kind == "parallel" and any(c["value"] is not None for c in m.components):
        u = f" [{m.force_unit}/{m.length_unit}]" if m.force_unit and m.length_unit else ""
        title.append(f"k: spring stiffness{u}")
    if m.has_construction and m.ratio is not None:
        title.append(f"construction ratio γ′ = {_fmt(m.ratio)}")
    non_identity = [f"{r}→{n}" for r, n in m.roles.items() if r != n]
    if m.has_construction and non_identity:
        title.append("roles: " + ", ".join(non_identity))
    leg = ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0,
                    fontsize=8, title="\n".join(title) if title else None, title_fontsize=8,
                    frameon=True, alignment="left")
    leg.set_zorder(20)
    return fig, renderer


def _draw_panel(pn: _Panel):
    """Draw the mechanism ``pn.m`` in the axes ``pn.ax`` within ``pn.lim``: admissible regions,
    construction lines, components, construction points, the centre, then the labels."""
    ax, m, lim, placer = pn.ax, pn.m, pn.lim, pn.placer
    Line2D, Patch, Polygon = pn.mpl["Line2D"], pn.mpl["Patch"], pn.mpl["Polygon"]
    xmin, xmax, ymin, ymax = lim
    handles, pending = pn.handles, pn.pending

    # ---- admissible regions (below everything) ----
    if m.has_construction:
        regions = _serial_regions(m, lim) if m.kind == "serial" else _parallel_regions(m, lim)
        for reg in regions:
            colour = reg["colour"]
            for poly in reg["polys"]:
                _add(ax, Polygon(np.asarray(poly), closed=True, facecolor=colour, edgecolor="none",
                                 alpha=0.16, zorder=1))
            handles.append(Patch(facecolor=colour, edgecolor="none", alpha=0.3, label=reg["label"]))
            for name, w in reg["lines"]:
                seg = _clip_line(w, lim)
                if seg is None:
                    continue
                a, b = seg
                _plot(ax, [a[0], b[0]], [a[1], b[1]], linestyle=(0, (1.5, 2.0)), linewidth=0.9,
                      color=colour, zorder=2)
                placer.add_segment(a, b, tag=("line", name))
                anchors = [a + f * (b - a) for f in (0.5, 0.35, 0.65, 0.2, 0.8, 0.1, 0.9, 0.04, 0.96)]
                pending.append((3, name, anchors, 8.5, _darker(colour), (("line", name),), "normal"))

    # ---- construction lines ----
    if m.has_construction:
        others = iter(_LINE_COLOURS[4:] * 8)
        for name, w in sorted(m.lines.items()):
            seg = _clip_line(w, lim)
            if seg is None:
                continue
            # a line keeps its colour whatever else the file has
            colour = _NAMED_LINE_COLOURS.get(name) or next(others, "#555555")
            a, b = seg
            _plot(ax, [a[0], b[0]], [a[1], b[1]], linestyle=(0, (5, 3)), linewidth=0.9, color=colour, zorder=2)
            placer.add_segment(a, b, tag=("line", name))
            fr = (0.5, 0.35, 0.65, 0.2, 0.8, 0.1, 0.9, 0.04, 0.96)
            anchors = [a + f * (b - a) for f in fr]
            pending.append((3, name, anchors, 8.5, colour, (("line", name),), "normal"))
        if m.lines:
            handles.append(Line2D([], [], linestyle=(0, (5, 3)), linewidth=0.9, color="#555555",
                                  label="construction line"))

    # ---- components ----
    if m.kind == "serial":
        _draw_serial(pn)
    else:
        _draw_parallel(pn)

    # ---- construction points ----
    if m.has_construction and m.points:
        shown = [(name, p) for name, p in sorted(m.points.items())
                 if xmin <= p[0] <= xmax and ymin <= p[1] <= ymax]
        if shown:
            _plot(ax, [p[0] for _, p in shown], [p[1] for _, p in shown], marker="D", markersize=4.5,
                  color=_POINT_COLOUR, linestyle="none", zorder=6)
        for name, p in shown:
            placer.add_marker(p, 3.5)
            if not pn.hidden([p]):
                pending.append((2, name, [p], 8.5, _POINT_COLOUR, (), "normal"))
        handles.append(Line2D([], [], marker="D", markersize=4.5, color=_POINT_COLOUR, linestyle="none",
                              label="construction point"))

    # ---- centre ----
    if m.centre is not None and xmin <= m.centre[0] <= xmax and ymin <= m.centre[1] <= ymax:
        c = m.centre
        _plot(ax, [c[0]], [c[1]], marker="o", markersize=9, markerfacecolor="white",
              markeredgecolor=_CENTRE_COLOUR, markeredgewidth=1.4, linestyle="none", zorder=7)
        _plot(ax, [c[0]], [c[1]], marker="+", markersize=9, color=_CENTRE_COLOUR, markeredgewidth=1.4,
              linestyle="none", zorder=8)
        placer.add_marker(c, 5.5)
        cname = "Cc" if m.kind == "serial" else "Ck"
        if not pn.hidden([c]):
            pending.append((1, cname, [c], 9, _CENTRE_COLOUR, (), "bold"))
        handles.append(Line2D([], [], marker="o", markersize=9, markerfacecolor="white",
                              markeredgecolor=_CENTRE_COLOUR, markeredgewidth=1.4, linestyle="none",
                              label=("compliance centre Cc" if m.kind == "serial" else "stiffness centre Ck")))

    # ---- the region the zoom panel shows ----
    if pn.zoom_box is not None:
        zx0, zx1, zy0, zy1 = pn.zoom_box
        _add(ax, pn.mpl["Rectangle"]((zx0, zy0), zx1 - zx0, zy1 - zy0, fill=False, edgecolor=_ZOOM_COLOUR,
                                     linewidth=1.1, linestyle=(0, (3, 2)), zorder=9))
        corners = [np.array([zx1, zy1]), np.array([zx0, zy1]), np.array([zx1, zy0]), np.array([zx0, zy0])]
        placer.markers.append(_box_of(placer, corners))
        pending.append((1, "zoom: panel below", corners, 8.5, _ZOOM_COLOUR, (), "normal"))
        handles.append(Patch(facecolor="none", edgecolor=_ZOOM_COLOUR, linestyle=(0, (3, 2)),
                             label="zoomed region (panel below)"))

    pn.draw_offpanel_arrows()

    # ---- labels, in priority order (components first) ----
    for _, text, anchors, size, colour, ignore, weight in sorted(pending, key=lambda r: r[0]):
        anchor, (dx, dy) = placer.place(text, anchors, size, ignore, weight)
        ax.annotate(text, xy=(anchor[0], anchor[1]), xytext=(dx, dy), textcoords="offset points",
                    ha="center", va="center", fontsize=size, color=colour, fontweight=weight, zorder=10,
                    annotation_clip=False,
                    bbox={"boxstyle": "round,pad=0.12", "facecolor": "white", "edgecolor": "none",
                          "alpha": 0.78})


def _draw_serial(pn: _Panel):
    ax, m, span, placer, handles = pn.ax, pn.m, pn.span, pn.placer, pn.handles
    Line2D, Patch, Polygon = pn.mpl["Line2D"], pn.mpl["Patch"], pn.mpl["Polygon"]
    comps = m.components
    pos = [c["pos"] for c in comps]
    # chain links J1 -> J2 -> ... -> J5 in the file's (chain) order
    if len(pos) >= 2:
        xs, ys = [p[0] for p in pos], [p[1] for p in pos]
        _plot(ax, xs, ys, color="#4d4d4d", linewidth=2.6, solid_capstyle="round", zorder=4)
        placer.add_polyline(pos, tag="chain")
        handles.append(Line2D([], [], color="#4d4d4d", linewidth=2.6, label="link (chain J1→J5)"))
    spread = _spread(pos)
    # symbol size: a fraction of the plot, but small against a tight cluster of joints
    size = min(0.035 * span, 0.12 * spread) if spread > 0 else 0.035 * span
    # ground symbol under the first joint
    if pos:
        g = pos[0]
        tri_at = np.array([[0.0, 0.0], [-0.6, -1.0], [0.6, -1.0]])  # in units of the symbol size
        base_at = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, -1.45], [-1.0, -1.45]])
        gsize = _fitted_size(g, np.vstack([tri_at, base_at]), size, pn.lim, span)
        tri, base = g + gsize * tri_at, g + gsize * base_at
        _add(ax, Polygon(tri, closed=True, facecolor="#d9d9d9", edgecolor="black", linewidth=1.0, zorder=3))
        _add(ax, Polygon(base, closed=True, facecolor="white", edgecolor="black", hatch="////",
                         linewidth=0.8, zorder=3))
        placer.markers.append(_box_of(placer, np.vstack([tri, base])))
        handles.append(Patch(facecolor="white", edgecolor="black", hatch="////", label="ground (base, at J1)"))
    # end-effector symbol after the last joint: the last link continued, ending in a gripper
    if len(pos) >= 2:
        e, prev = pos[-1], pos[-2]
        d = e - prev
        d = d / norm(d) if norm(d) > 0 else np.array([1.0, 0.0])
        nrm = np.array([-d[1], d[0]])
        stem_at = 1.3 * d
        jaw_at = np.array([stem_at + 0.55 * nrm + 0.8 * d, stem_at + 0.55 * nrm,
                           stem_at - 0.55 * nrm, stem_at - 0.55 * nrm + 0.8 * d])
        esize = _fitted_size(e, np.vstack([[stem_at], jaw_at]), size, pn.lim, span)
        stem_end = e + esize * stem_at
        _plot(ax, [e[0], stem_end[0]], [e[1], stem_end[1]], color="#4d4d4d", linewidth=2.6, zorder=4,
              solid_capstyle="round")
        jaw = e + esize * jaw_at
        _plot(ax, jaw[:, 0], jaw[:, 1], color="#4d4d4d", linewidth=2.2, zorder=4, solid_capstyle="round")
        placer.markers.append(_box_of(placer, np.vstack([jaw, [e]])))
        handles.append(Line2D([], [], color="#4d4d4d", marker=_gripper_marker(), markersize=12,
                              markeredgewidth=2.0, linestyle="none", label="end effector (after J5)"))
    # the joints: one line of markers for each run of free or of fixed joints along the chain (so
    # that where two overlap, the later is on top, as if each were drawn alone)
    any_fixed = any(c["fixed"] for c in comps)
    for fixed, run in itertools.groupby(comps, key=lambda c: bool(c["fixed"])):
        xs, ys = zip(*((c["pos"][0], c["pos"][1]) for c in run))
        if fixed:
            _plot(ax, xs, ys, marker="s", markersize=9, markerfacecolor="black", markeredgecolor="black",
                  linestyle="none", zorder=6)
        else:
            _plot(ax, xs, ys, marker="o", markersize=8.5, markerfacecolor="white", markeredgecolor="black",
                  markeredgewidth=1.6, linestyle="none", zorder=6)
    for c in comps:
        p = c["pos"]
        placer.add_marker(p, 5.0)
        text = c["name"]
        if c["value"] is not None:
            text += f"  c={_fmt(c['value'])}"
        if c["fixed"]:
            text += " (fixed)"
        pn.label_component(c, text, [p], "black", [p])
    handles.append(Line2D([], [], marker="o", markersize=8.5, markerfacecolor="white", markeredgecolor="black",
                          markeredgewidth=1.6, linestyle="none", label="revolute joint"))
    if any_fixed:
        handles.append(Line2D([], [], marker="s", markersize=9, markerfacecolor="black",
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
    from matplotlib.markers import MarkerStyle
    from matplotlib.path import Path

    # stem 1.3, jaw 1.1 wide and 0.8 deep (the proportions of _draw_serial), centred on x
    x0 = -0.25
    verts = [(-1.3 - x0, 0.0), (0.0 - x0, 0.0),
             (0.8 - x0, 0.55), (0.0 - x0, 0.55), (0.0 - x0, -0.55), (0.8 - x0, -0.55)]
    codes = [Path.MOVETO, Path.LINETO, Path.MOVETO, Path.LINETO, Path.LINETO, Path.LINETO]
    return MarkerStyle(Path(verts, codes), fillstyle="none", capstyle="round", joinstyle="miter")


def _box_of(placer, pts):
    arr = np.array([placer.to_pt(p) for p in pts])
    return (arr[:, 0].min(), arr[:, 1].min(), arr[:, 0].max(), arr[:, 1].max())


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


def _draw_parallel(pn: _Panel):
    ax, m, lim, span, placer, handles = pn.ax, pn.m, pn.lim, pn.span, pn.placer, pn.handles
    Line2D = pn.mpl["Line2D"]
    any_fixed = False
    for idx, c in enumerate(m.components):
        colour = _SPRING_COLOURS[idx % len(_SPRING_COLOURS)]
        seg = _clip_line(c["wrench"], lim)
        if seg is not None:
            a, b = seg
            _plot(ax, [a[0], b[0]], [a[1], b[1]], color=colour, linewidth=0.7, alpha=0.55, zorder=2)
            placer.add_segment(a, b, tag=("axis", c["name"]))
        e0, e1 = c["ends"]
        length = norm(e1 - e0)
        amp = min(0.013 * span, 0.15 * length) if length > 0 else 0.0
        zz = _zigzag(e0, e1, amp)
        lw = 2.6 if c["fixed"] else 1.5
        _plot(ax, zz[:, 0], zz[:, 1], color=colour, linewidth=lw, zorder=5, solid_joinstyle="miter")
        placer.add_polyline(list(zz), tag=("spring", c["name"]))
        if c["fixed"]:
            any_fixed = True
            _plot(ax, [e0[0], e1[0]], [e0[1], e1[1]], marker="s", markersize=7, markerfacecolor="black",
                  markeredgecolor="black", linestyle="none", zorder=6)
        else:
            _plot(ax, [e0[0], e1[0]], [e0[1], e1[1]], marker="o", markersize=5.5, markerfacecolor="white",
                  markeredgecolor=colour, markeredgewidth=1.4, linestyle="none", zorder=6)
        placer.add_marker(e0, 4.0)
        placer.add_marker(e1, 4.0)
        text = c["name"]
        if c["value"] is not None:
            text += f"  k={_fmt(c['value'])}"
        if c["fixed"]:
            text += " (fixed)"
        mid = 0.5 * (e0 + e1)
        anchors = [mid, e0 + 0.3 * (e1 - e0), e0 + 0.7 * (e1 - e0)]
        pn.label_component(c, text, anchors, colour, [c["point"], e0, e1], along=(e0, e1))
    handles.append(Line2D([], [], color="#555555", linewidth=1.5, marker="o", markersize=5.5,
                          markerfacecolor="white", markeredgecolor="#555555",
                          label="line spring (attachment points)"))
    handles.append(Line2D([], [], color="#555555", linewidth=0.7, alpha=0.55, label="spring axis"))
    if any_fixed:
        handles.append(Line2D([], [], color="#555555", linewidth=2.6, marker="s", markersize=7,
                              markerfacecolor="black", markeredgecolor="black", label="fixed spring (given)"))


def render_svg(mechanism: dict) -> str:
    """SVG text of the construction diagram of ``mechanism`` (a mechanism-file dict).

    Text stays text, the output is byte-for-byte deterministic for the same input and
    matplotlib version, and matplotlib's global state (rcParams, pyplot figures) is unchanged.
    """
    # Importing matplotlib and building and drawing a figure make some 10^5 objects; meanwhile
    # the cyclic collector would scan the caller's whole heap several times (in the CLI, about a
    # tenth of a first drawing). It is off for the drawing only, and back on even if it fails.
    # Hand-written files may put construction points at infinity or components far away: those
    # are handled explicitly, so floating-point exceptions are not warned of.
    gc_was_enabled = gc.isenabled()
    gc.disable()
    try:
        with np.errstate(all="ignore"):
            return _render_svg(mechanism)
    finally:
        if gc_was_enabled:
            gc.enable()


def _render_svg(mechanism: dict) -> str:
    import sys

    import matplotlib

    if "matplotlib.pyplot" not in sys.modules:
        # Headless by default; never switch a backend a caller's pyplot already uses
        # (switching closes their figures). The figure below does not go through pyplot.
        matplotlib.use("Agg")
    with _style():
        fig, _ = _build(mechanism)
        buf = io.StringIO()
        fig.savefig(buf, format="svg", metadata={"Date": None})
    return buf.getvalue()
