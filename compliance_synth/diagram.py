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
"NOT satisfied".  ``diagram_limits(mechanism)`` gives the data limits the diagram uses.

Matplotlib is imported inside the drawing functions only: importing this module costs numpy.
Only the parts needed are imported (Figure, the SVG backend, lines, patches; no pyplot, no
mathtext).  The figure is laid out at 72 dpi, so display units are the SVG's points; labels are
measured with the SVG renderer, the tight bounding box comes from one layout pass and savefig
gets it explicitly, so the figure is drawn once.
All line/point algebra goes through :mod:`compliance_synth.screws` (points are twists
``[y, -x, 1]``, lines are wrenches ``[nx, ny, px*ny - py*nx]``).
"""
from __future__ import annotations

import gc
import io
import math

import numpy as np

from compliance_synth import screws

__all__ = ["render_svg", "diagram_limits"]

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
        if p is None or d is None or not np.linalg.norm(d) > 0:
            return None
        return screws.wrench_from_line(p, d)
    try:
        w = np.asarray(spec, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        return None
    if w.shape != (3,) or not np.all(np.isfinite(w)) or not np.linalg.norm(w[:2]) > 0:
        return None
    return screws.unit_wrench(w)


def _finite_point(twist):
    """Point of a homogeneous twist, or None at (or numerically near) infinity."""
    t = np.asarray(twist, dtype=float)
    if not np.all(np.isfinite(t)) or abs(t[2]) <= _INF_TOL * max(np.linalg.norm(t), 1e-300):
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
                if p is None or d is None or not np.linalg.norm(d) > 0:
                    continue
                comp["point"] = p
                comp["dir"] = d / np.linalg.norm(d)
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
    def _centre(self):
        with np.errstate(all="ignore"):
            if self.compliance is not None and self.compliance[2, 2] != 0:
                b, c33 = self.compliance[:2, 2], self.compliance[2, 2]
                r = np.array([-b[1], b[0]]) / c33  # r = S b / c33 (Eq. 54)
            elif self.stiffness is not None:
                try:
                    x = np.linalg.solve(self.stiffness[:2, :2], self.stiffness[:2, 2])
                except np.linalg.LinAlgError:
                    return None
                r = -np.array([-x[1], x[0]])  # r = -S D^-1 v (Eq. 60)
            else:
                return None
        return r if np.all(np.isfinite(r)) else None

    def _ell(self):
        """Characteristic length sqrt(tr(D)/c_phi) in the centre frame (DESIGN.md), or None."""
        with np.errstate(all="ignore"):
            if self.compliance is not None:
                a, b, c33 = self.compliance[:2, :2], self.compliance[:2, 2], self.compliance[2, 2]
                d = a - np.outer(b, b) / c33
                val = np.trace(d) / c33
            elif self.stiffness is not None:
                # For C = K^-1: A - b b^T/c33 = D_K^-1 and 1/c33 = k33 - v^T D_K^-1 v.
                dk, v, k33 = self.stiffness[:2, :2], self.stiffness[:2, 2], self.stiffness[2, 2]
                try:
                    dinv = np.linalg.inv(dk)
                except np.linalg.LinAlgError:
                    return None
                val = np.trace(dinv) * (k33 - v @ dinv @ v)
            else:
                return None
        return float(np.sqrt(val)) if np.isfinite(val) and val > 0 else None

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
def _limits(m: _Mech):
    comps = m.component_points()
    extra = list(m.points.values()) + ([m.centre] if m.centre is not None else [])
    if comps:
        arr = np.asarray(comps)
        lo, hi = arr.min(axis=0), arr.max(axis=0)
        mid = 0.5 * (lo + hi)
        spread = _spread(comps)
        scale = spread if spread > 0 else (m.ell if m.ell is not None else 1.0)
        keep = [p for p in extra if np.linalg.norm(p - mid) <= _FAR_FACTOR * scale]
    else:
        keep = extra
    allpts = comps + keep
    if not allpts:
        allpts = [np.zeros(2)]
    arr = np.asarray(allpts, dtype=float)
    lo, hi = arr.min(axis=0), arr.max(axis=0)
    size = hi - lo
    big = float(size.max())
    if big <= 0:
        big = m.ell if m.ell is not None else 1.0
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


def diagram_limits(mechanism: dict) -> tuple[float, float, float, float]:
    """Data limits ``(xmin, xmax, ymin, ymax)`` of the diagram of ``mechanism``.

    They contain every joint (serial) or spring point and attachment point (parallel), every
    finite construction point and the centre, with a margin of 12 % on each side; construction
    points or a centre more than 20 times the components' spread away are left out.
    """
    return _limits(_Mech(mechanism))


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
    s = [float(np.dot(p, n)) for p in pts]
    a, b = pts[int(np.argmin(s))], pts[int(np.argmax(s))]
    if np.linalg.norm(b - a) <= eps:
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
    return f if float(np.dot(f, x)) >= 0 else -f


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
        gn = np.linalg.norm(g)
        if not gn > 0:
            return None
        g = g / gn
        lhs = float(np.dot(g, xs)) / max(np.linalg.norm(xs), 1e-300)
        rhs = float(np.dot(elements[m], f)) * float(np.dot(elements[m], g))
        if abs(lhs) < 1e-12 or abs(rhs) < 1e-12 * max(np.linalg.norm(elements[m]) ** 2, 1e-300):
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
        area = float(np.linalg.det(np.array(tri)))
        if abs(area) <= 1e-12 * max(_spread([c["pos"] for c in comps]), 1e-300) ** 2:
            continue
        w = screws.join(t[0], t[1])
        if not np.linalg.norm(w[:2]) > 0:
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
            l1 = "l" + "".join(sorted((_digits(nl), _digits(na))))
            l2 = "l" + "".join(sorted((_digits(nl), _digits(nb))))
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
        if abs(float(np.linalg.det(np.array(tri)))) <= 1e-12:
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
        self._trans = ax.transData

    def to_pt(self, xy):
        p = self._trans.transform(np.asarray(xy, dtype=float))
        return p * self.scale

    def add_marker(self, xy, radius=4.5):
        x, y = self.to_pt(xy)
        self.markers.append((x - radius, y - radius, x + radius, y + radius))

    def add_segment(self, a, b, tag=None):
        self.segments.append((self.to_pt(a), self.to_pt(b), tag))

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
        """Liang-Barsky for every (box, segment) pair: does segment p[k]q[k] meet box i? (n, m)"""
        px, py = p[None, :, 0], p[None, :, 1]
        dx, dy = q[None, :, 0] - px, q[None, :, 1] - py
        n = x0.shape[0]
        hit = np.ones((n, p.shape[0]), dtype=bool)
        t0 = np.zeros(hit.shape)
        t1 = np.ones(hit.shape)
        x0, y0, x1, y1 = x0[:, None], y0[:, None], x1[:, None], y1[:, None]
        with np.errstate(divide="ignore", invalid="ignore"):
            for pp, qq in ((-dx, px - x0), (dx, x1 - px), (-dy, py - y0), (dy, y1 - py)):
                pp = np.broadcast_to(pp, hit.shape)
                zero = pp == 0
                hit &= ~(zero & (qq < 0))
                r = qq / np.where(zero, 1.0, pp)
                t0 = np.where(pp < 0, np.maximum(t0, r), t0)
                t1 = np.where(pp > 0, np.minimum(t1, r), t1)
                hit &= ~(t0 > t1)
        return hit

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
        segs = [(p, q) for p, q, tag in self.segments if tag is None or tag not in ignore_tags]
        if segs:
            p = np.array([s[0] for s in segs], dtype=float)
            q = np.array([s[1] for s in segs], dtype=float)
            hit = self._segs_hit_boxes(p, q, x0, y0, x1, y1)
            terms.append(np.where(hit, (0.35 * area)[:, None], 0.0))
        # cumulative sum: the same left-to-right additions as a scalar loop over the obstacles
        return np.cumsum(np.hstack(terms), axis=1)[:, -1]

    def place(self, text, anchors, fontsize, ignore_tags=(), weight="normal"):
        """Best box among the candidates around each anchor (data coords); returns
        (anchor_data, box_centre_points) and records the box."""
        w, h = self.text_size(text, fontsize, weight)
        aps = [self.to_pt(a) for a in anchors]
        ox, oy, ux, uy = _CANDIDATES.T
        x = np.repeat([ap[0] for ap in aps], len(_CANDIDATES))
        y = np.repeat([ap[1] for ap in aps], len(_CANDIDATES))
        ox, oy = np.tile(ox, len(aps)), np.tile(oy, len(aps))
        ux, uy = np.tile(ux, len(aps)), np.tile(uy, len(aps))
        x0 = np.where(ux > 0, x + ox, np.where(ux < 0, x + ox - w, x - w / 2))
        y0 = np.where(uy > 0, y + oy, np.where(uy < 0, y + oy - h, y - h / 2))
        x1, y1 = x0 + w, y0 + h
        rank = np.tile(np.arange(len(_CANDIDATES), dtype=float), len(aps))
        ai = np.repeat(np.arange(len(aps), dtype=float), len(_CANDIDATES))
        sc = self.scores(x0, y0, x1, y1, ignore_tags) + 0.02 * w * h * 0.05 * rank + 0.5 * ai
        # first candidate better than every earlier one by more than 1e-9 (a scalar scan keeps
        # the tie-breaking of the rank order exactly)
        best, k = None, 0
        for i, s in enumerate(sc.tolist()):
            if best is None or s < best - 1e-9:
                best, k = s, i
        box = (float(x0[k]), float(y0[k]), float(x1[k]), float(y1[k]))
        anchor, ap = anchors[k // len(_CANDIDATES)], aps[k // len(_CANDIDATES)]
        self.boxes.append(box)
        cx, cy = (box[0] + box[2]) / 2, (box[1] + box[3]) / 2
        return anchor, (cx - ap[0], cy - ap[1])


# --------------------------------------------------------------------------------------------
# Drawing
# --------------------------------------------------------------------------------------------
def _darker(colour, f=0.7):
    r, g, b = (int(colour[i:i + 2], 16) for i in (1, 3, 5))
    return "#%02x%02x%02x" % (int(r * f), int(g * f), int(b * f))


def _fmt(v):
    return f"{v:.4g}"


def _figure(mechanism: dict):
    """Build the matplotlib Figure of the diagram (no pyplot: nothing global is registered).

    Call inside the rc settings of :func:`render_svg` for identical output.
    """
    return _build(mechanism)[0]


def _build(mechanism: dict):
    """The Figure (72 dpi: display units are points, as in the SVG) and the SVG renderer that
    measured its labels (for the tight bounding box)."""
    from matplotlib.backends.backend_svg import FigureCanvasSVG, RendererSVG
    from matplotlib.figure import Figure
    from matplotlib.font_manager import FontProperties
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch, Polygon

    m = _Mech(mechanism)
    lim = _limits(m)
    xmin, xmax, ymin, ymax = lim
    span = max(xmax - xmin, ymax - ymin)
    ratio = (ymax - ymin) / (xmax - xmin)

    aw, ah = _AXES_WIDTH_IN, _AXES_WIDTH_IN * ratio
    left, right, bottom, top = 0.75, 3.4, 0.6, 0.55
    fw, fh = aw + left + right, ah + bottom + top
    fig = Figure(figsize=(fw, fh), dpi=72)
    FigureCanvasSVG(fig)
    ax = fig.add_axes((left / fw, bottom / fh, aw / fw, ah / fh))
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(ymin, ymax)
    ax.set_aspect("equal", adjustable="box")
    unit = f" [{m.length_unit}]" if m.length_unit else ""
    ax.set_xlabel(f"x{unit}")
    ax.set_ylabel(f"y{unit}")
    ax.set_title("Serial mechanism (5 joints)" if m.kind == "serial" else "Parallel mechanism (5 springs)")
    ax.grid(True, color="#e6e6e6", linewidth=0.6, zorder=0)
    ax.set_axisbelow(True)

    # Text is measured as the SVG backend measures it when it draws (unhinted, 72 dpi); this
    # renderer writes its header to a scratch buffer and draws nothing.
    renderer = RendererSVG(fw * 72, fh * 72, io.StringIO())
    base_font = FontProperties()

    def fontprops_for(size, weight="normal"):
        fp = base_font.copy()
        fp.set_size(size)
        fp.set_weight(weight)
        return fp

    placer = _Placer(ax, renderer, fontprops_for)
    handles = []
    pending = []  # (priority, text, anchors, fontsize, colour, ignore_tags, weight)

    # ---- admissible regions (below everything) ----
    if m.has_construction:
        regions = _serial_regions(m, lim) if m.kind == "serial" else _parallel_regions(m, lim)
        for reg in regions:
            colour = reg["colour"]
            for poly in reg["polys"]:
                ax.add_patch(Polygon(np.asarray(poly), closed=True, facecolor=colour, edgecolor="none",
                                     alpha=0.16, zorder=1))
            handles.append(Patch(facecolor=colour, edgecolor="none", alpha=0.3, label=reg["label"]))
            for name, w in reg["lines"]:
                seg = _clip_line(w, lim)
                if seg is None:
                    continue
                a, b = seg
                ax.plot([a[0], b[0]], [a[1], b[1]], linestyle=(0, (1.5, 2.0)), linewidth=0.9,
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
            ax.plot([a[0], b[0]], [a[1], b[1]], linestyle=(0, (5, 3)), linewidth=0.9, color=colour, zorder=2)
            placer.add_segment(a, b, tag=("line", name))
            fr = (0.5, 0.35, 0.65, 0.2, 0.8, 0.1, 0.9, 0.04, 0.96)
            anchors = [a + f * (b - a) for f in fr]
            pending.append((3, name, anchors, 8.5, colour, (("line", name),), "normal"))
        if m.lines:
            handles.append(Line2D([], [], linestyle=(0, (5, 3)), linewidth=0.9, color="#555555",
                                  label="construction line"))

    # ---- components ----
    if m.kind == "serial":
        _draw_serial(ax, m, span, placer, pending, handles, Line2D, Polygon)
    else:
        _draw_parallel(ax, m, lim, span, placer, pending, handles, Line2D)

    # ---- construction points ----
    if m.has_construction and m.points:
        for name, p in sorted(m.points.items()):
            if not (xmin <= p[0] <= xmax and ymin <= p[1] <= ymax):
                continue
            ax.plot([p[0]], [p[1]], marker="D", markersize=4.5, color=_POINT_COLOUR, linestyle="none", zorder=6)
            placer.add_marker(p, 3.5)
            pending.append((2, name, [p], 8.5, _POINT_COLOUR, (), "normal"))
        handles.append(Line2D([], [], marker="D", markersize=4.5, color=_POINT_COLOUR, linestyle="none",
                              label="construction point"))

    # ---- centre ----
    if m.centre is not None and xmin <= m.centre[0] <= xmax and ymin <= m.centre[1] <= ymax:
        c = m.centre
        ax.plot([c[0]], [c[1]], marker="o", markersize=9, markerfacecolor="white",
                markeredgecolor=_CENTRE_COLOUR, markeredgewidth=1.4, linestyle="none", zorder=7)
        ax.plot([c[0]], [c[1]], marker="+", markersize=9, color=_CENTRE_COLOUR, markeredgewidth=1.4,
                linestyle="none", zorder=8)
        placer.add_marker(c, 5.5)
        cname = "Cc" if m.kind == "serial" else "Ck"
        pending.append((1, cname, [c], 9, _CENTRE_COLOUR, (), "bold"))
        handles.append(Line2D([], [], marker="o", markersize=9, markerfacecolor="white",
                              markeredgecolor=_CENTRE_COLOUR, markeredgewidth=1.4, linestyle="none",
                              label=("compliance centre Cc" if m.kind == "serial" else "stiffness centre Ck")))

    # ---- labels, in priority order (components first) ----
    for _, text, anchors, size, colour, ignore, weight in sorted(pending, key=lambda r: r[0]):
        anchor, (dx, dy) = placer.place(text, anchors, size, ignore, weight)
        ax.annotate(text, xy=(anchor[0], anchor[1]), xytext=(dx, dy), textcoords="offset points",
                    ha="center", va="center", fontsize=size, color=colour, fontweight=weight, zorder=10,
                    annotation_clip=False,
                    bbox={"boxstyle": "round,pad=0.12", "facecolor": "white", "edgecolor": "none",
                          "alpha": 0.78})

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


def _draw_serial(ax, m, span, placer, pending, handles, Line2D, Polygon):
    comps = m.components
    pos = [c["pos"] for c in comps]
    # chain links J1 -> J2 -> ... -> J5 in the file's (chain) order
    if len(pos) >= 2:
        xs, ys = [p[0] for p in pos], [p[1] for p in pos]
        ax.plot(xs, ys, color="#4d4d4d", linewidth=2.6, solid_capstyle="round", zorder=4)
        placer.add_polyline(pos, tag="chain")
        handles.append(Line2D([], [], color="#4d4d4d", linewidth=2.6, label="link (chain J1→J5)"))
    spread = _spread(pos)
    # symbol size: a fraction of the plot, but small against a tight cluster of joints
    size = min(0.035 * span, 0.12 * spread) if spread > 0 else 0.035 * span
    # ground symbol under the first joint
    if pos:
        g = pos[0]
        tri = np.array([g, g + [-0.6 * size, -size], g + [0.6 * size, -size]])
        ax.add_patch(Polygon(tri, closed=True, facecolor="#d9d9d9", edgecolor="black", linewidth=1.0, zorder=3))
        base = np.array([g + [-size, -size], g + [size, -size], g + [size, -1.45 * size], g + [-size, -1.45 * size]])
        ax.add_patch(Polygon(base, closed=True, facecolor="white", edgecolor="black", hatch="////",
                             linewidth=0.8, zorder=3))
        placer.markers.append(_box_of(placer, np.vstack([tri, base])))
        from matplotlib.patches import Patch
        handles.append(Patch(facecolor="white", edgecolor="black", hatch="////", label="ground (base, at J1)"))
    # end-effector symbol after the last joint: the last link continued, ending in a gripper
    if len(pos) >= 2:
        e, prev = pos[-1], pos[-2]
        d = e - prev
        d = d / np.linalg.norm(d) if np.linalg.norm(d) > 0 else np.array([1.0, 0.0])
        nrm = np.array([-d[1], d[0]])
        stem_end = e + 1.3 * size * d
        jaw = [stem_end + 0.55 * size * nrm + 0.8 * size * d, stem_end + 0.55 * size * nrm,
               stem_end - 0.55 * size * nrm, stem_end - 0.55 * size * nrm + 0.8 * size * d]
        ax.plot([e[0], stem_end[0]], [e[1], stem_end[1]], color="#4d4d4d", linewidth=2.6, zorder=4,
                solid_capstyle="round")
        jaw = np.array(jaw)
        ax.plot(jaw[:, 0], jaw[:, 1], color="#4d4d4d", linewidth=2.2, zorder=4, solid_capstyle="round")
        placer.markers.append(_box_of(placer, np.vstack([jaw, [e]])))
        handles.append(Line2D([], [], color="#4d4d4d", marker=_gripper_marker(), markersize=12,
                              markeredgewidth=2.0, linestyle="none", label="end effector (after J5)"))
    any_fixed = False
    for c in comps:
        p = c["pos"]
        if c["fixed"]:
            any_fixed = True
            ax.plot([p[0]], [p[1]], marker="s", markersize=9, markerfacecolor="black",
                    markeredgecolor="black", linestyle="none", zorder=6)
        else:
            ax.plot([p[0]], [p[1]], marker="o", markersize=8.5, markerfacecolor="white",
                    markeredgecolor="black", markeredgewidth=1.6, linestyle="none", zorder=6)
        placer.add_marker(p, 5.0)
        text = c["name"]
        if c["value"] is not None:
            text += f"  c={_fmt(c['value'])}"
        if c["fixed"]:
            text += " (fixed)"
        pending.append((0, text, [p], 9.5, "black", (), "bold"))
    handles.append(Line2D([], [], marker="o", markersize=8.5, markerfacecolor="white", markeredgecolor="black",
                          markeredgewidth=1.6, linestyle="none", label="revolute joint"))
    if any_fixed:
        handles.append(Line2D([], [], marker="s", markersize=9, markerfacecolor="black",
                              markeredgecolor="black", linestyle="none", label="fixed joint (given)"))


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
    length = np.linalg.norm(d)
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


def _draw_parallel(ax, m, lim, span, placer, pending, handles, Line2D):
    any_fixed = False
    for idx, c in enumerate(m.components):
        colour = _SPRING_COLOURS[idx % len(_SPRING_COLOURS)]
        seg = _clip_line(c["wrench"], lim)
        if seg is not None:
            a, b = seg
            ax.plot([a[0], b[0]], [a[1], b[1]], color=colour, linewidth=0.7, alpha=0.55, zorder=2)
            placer.add_segment(a, b, tag=("axis", c["name"]))
        e0, e1 = c["ends"]
        length = np.linalg.norm(e1 - e0)
        amp = min(0.013 * span, 0.15 * length) if length > 0 else 0.0
        zz = _zigzag(e0, e1, amp)
        lw = 2.6 if c["fixed"] else 1.5
        ax.plot(zz[:, 0], zz[:, 1], color=colour, linewidth=lw, zorder=5, solid_joinstyle="miter")
        placer.add_polyline(list(zz), tag=("spring", c["name"]))
        if c["fixed"]:
            any_fixed = True
            ax.plot([e0[0], e1[0]], [e0[1], e1[1]], marker="s", markersize=7, markerfacecolor="black",
                    markeredgecolor="black", linestyle="none", zorder=6)
        else:
            ax.plot([e0[0], e1[0]], [e0[1], e1[1]], marker="o", markersize=5.5, markerfacecolor="white",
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
        pending.append((0, text, anchors, 9.5, colour, (), "bold"))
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
    gc_was_enabled = gc.isenabled()
    gc.disable()
    try:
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
    rc = {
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
    with matplotlib.rc_context(rc):
        fig, renderer = _build(mechanism)
        # The tight box (what bbox_inches="tight" gets from a whole extra draw) from one layout
        # pass with the renderer that measured the labels; with an explicit box, savefig draws
        # the figure once.
        bbox = fig.get_tightbbox(renderer).padded(0.15)
        buf = io.StringIO()
        fig.savefig(buf, format="svg", metadata={"Date": None}, bbox_inches=bbox)
    return buf.getvalue()
