"""The admissible regions of Proposition 3 (serial) / Proposition 4 (parallel), clipped to a
panel, and the clipping of lines and polygons to it.  Numpy only.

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

A region whose condition the file's own construction point/line violates
(:func:`compliance_synth.geometry.regions.condition_ii`, the verifier's rule) is labelled "NOT satisfied".
All line/point algebra goes through :mod:`compliance_synth.geometry.screws` (points are twists
``[y, -x, 1]``, lines are wrenches ``[nx, ny, px*ny - py*nx]``).
"""
from __future__ import annotations

import numpy as np

from compliance_synth.geometry import screws
from compliance_synth.geometry.regions import condition_ii, side
from compliance_synth.numerics.linalg3 import det3, dot, norm

from compliance_synth.behaviour.duality import PARALLEL, SERIAL
from compliance_synth.tolerances import DRAWN_DEGENERACY, RELATIVE_TIE, SCALE_FLOOR

from .model import Mech, finite_point, spread_of

# (pair, other three) of the construction: Prop. 3/4 (ii) is checked for these two pairs.
_REGION_PAIRS = (((0, 1), (2, 3, 4)), ((2, 3), (0, 1, 4)))
_REGION_COLOURS = ("#3b82f6", "#f59e0b")
_NOT_SATISFIED = " — NOT satisfied"


# --------------------------------------------------------------------------------------------
# Clipping
# --------------------------------------------------------------------------------------------
def _box_lines(lim):
    xmin, xmax, ymin, ymax = lim
    return [screws.wrench_from_line([xmin, 0.0], [0.0, 1.0]), screws.wrench_from_line([xmax, 0.0], [0.0, 1.0]),
            screws.wrench_from_line([0.0, ymin], [1.0, 0.0]), screws.wrench_from_line([0.0, ymax], [1.0, 0.0])]


def clip_line(w, lim):
    """The segment of line ``w`` inside the box ``lim``, as two points, or None."""
    xmin, xmax, ymin, ymax = lim
    eps = RELATIVE_TIE * max(xmax - xmin, ymax - ymin)
    pts = []
    for edge in _box_lines(lim):
        p = finite_point(screws.meet(w, edge))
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
                x = finite_point(screws.meet(screws.join(screws.twist_from_point(p),
                                                          screws.twist_from_point(q)), w))
                if x is not None:
                    new.append(x)
        out = new
    return out if len(out) >= 3 else []


def _box_polygon(lim):
    xmin, xmax, ymin, ymax = lim
    return [np.array([xmin, ymin]), np.array([xmax, ymin]), np.array([xmax, ymax]), np.array([xmin, ymax])]


def _digits(name):
    return name[1:] if len(name) > 1 and name[0] in "JS" else name


def _pair_roles(m: Mech, roles):
    """The components of the pair and the other three (by role), or None if one is missing."""
    comps = [m.role(r) for r in roles]
    return None if any(c is None for c in comps) else comps


# --------------------------------------------------------------------------------------------
# Serial: Prop. 3 (ii)
# --------------------------------------------------------------------------------------------
def serial_regions(m: Mech, lim):
    """Region dicts (polys, label, colour, lines) for Prop. 3 (ii) on the pairs (J1,J2), (J3,J4)."""
    out = []
    box = _box_polygon(lim)
    for k, ((i, j), others) in enumerate(_REGION_PAIRS):
        roles = [SERIAL.names[r] for r in (i, j) + others]
        comps = _pair_roles(m, roles)
        if comps is None:
            continue
        t = [screws.twist_from_point(c.position) for c in comps]
        tri = t[2:]
        area = float(det3(np.array(tri)))
        size = max(spread_of([c.position for c in comps]), SCALE_FLOOR)
        if abs(area) <= DRAWN_DEGENERACY * size * size:  # (a float's ** 2 raises on overflow; * gives inf)
            continue
        w = screws.join(t[0], t[1])
        if not norm(w[:2]) > 0:
            continue
        pair_label = f"T{_digits(roles[0])}{_digits(roles[1])}"
        polys, label, bounds = _serial_region(box, tri, w, [c.name for c in comps], pair_label)
        tp = m.points.get(pair_label)
        if tp is not None and condition_ii(tri, w, screws.twist_from_point(tp)) is False:
            label += _NOT_SATISFIED
        polys = [p for p in polys if p]
        if polys:
            out.append({"polys": polys, "label": label, "colour": _REGION_COLOURS[k % 2], "lines": bounds})
    return out


def _serial_region(box, tri, w, names, pair_label):
    """``(polys, label, bounding lines)`` of the region of T_ij for the line ``w`` through the
    pair and the other three joints' twists ``tri`` (``names``: the pair's, then theirs)."""
    tri_label = "△" + "".join(names[2:])
    sides = [side(w, tv) for tv in tri]
    nonzero = [s for s in sides if s != 0]
    if all(s == nonzero[0] for s in nonzero):
        # Fig. 6a: T_ij inside the triangle of the other three joints.
        halfplanes = []
        for q in range(3):
            a, b = [tri[r] for r in range(3) if r != q]
            edge = screws.join(a, b)
            halfplanes.append((edge, side(edge, tri[q])))
        return [_clip_polygon(box, halfplanes)], f"{pair_label} ∈ {tri_label}", []
    # Fig. 6b: the joint alone on its side of l_ij is the apex of a double wedge.
    lone = next(q for q in range(3) if sides.count(sides[q]) == 1 and sides[q] != 0) \
        if any(sides.count(s) == 1 and s != 0 for s in sides) else 0
    a, b = [q for q in range(3) if q != lone]
    va, vb, vl = tri[a], tri[b], tri[lone]
    la, lb, lab = screws.join(vl, va), screws.join(vl, vb), screws.join(va, vb)
    sa, sb, sl = side(la, vb), side(lb, va), side(lab, vl)
    polys = [_clip_polygon(box, [(la, sa), (lb, sb), (lab, -sl)]),
             _clip_polygon(box, [(la, -sa), (lb, -sb)])]
    nl, na, nb = names[2 + lone], names[2 + a], names[2 + b]
    # The bounding lines are named by the joints they pass through, as the triangle is
    # ("J1J4"): "l14" would read as the construction line of the paper's roles.
    l1 = "".join(sorted((nl, na)))
    l2 = "".join(sorted((nl, nb)))
    return polys, f"{pair_label}: outside {tri_label}, between {l1} and {l2}", [(l1, la), (l2, lb)]


# --------------------------------------------------------------------------------------------
# Parallel: Prop. 4 (ii)
# --------------------------------------------------------------------------------------------
def parallel_regions(m: Mech, lim):
    """Region dicts (polys, label, colour, lines) for Prop. 4 (ii) on the pairs (S1,S2), (S3,S4)."""
    out = []
    box = _box_polygon(lim)
    for k, ((i, j), others) in enumerate(_REGION_PAIRS):
        roles = [PARALLEL.names[r] for r in (i, j) + others]
        comps = _pair_roles(m, roles)
        if comps is None:
            continue
        w = [c.wrench for c in comps]
        names = [c.name for c in comps]
        tri = w[2:]
        verts = []
        for q in range(3):
            a, b = [tri[r] for r in range(3) if r != q]
            verts.append(screws.meet(a, b))  # vertex opposite axis q
        if any(finite_point(v) is None for v in verts):
            continue  # two of the three axes are parallel: no bounded triangle
        vp = [screws.unit_twist(v) for v in verts]
        if abs(float(det3(np.array(tri)))) <= DRAWN_DEGENERACY:
            continue  # concurrent axes
        tp = finite_point(screws.meet(w[0], w[1]))
        tri_planes = [(tri[q], side(tri[q], vp[q])) for q in range(3)]
        tri_poly = _clip_polygon(box, tri_planes)
        if tp is None or not tri_poly:
            continue
        tu = screws.twist_from_point(tp)
        pattern = [side(tri[q], tu) * s for q, (_, s) in enumerate(tri_planes)]
        wij_label = f"w{_digits(roles[0])}{_digits(roles[1])}"
        wline = m.lines.get(wij_label)
        bad = _NOT_SATISFIED if wline is not None and condition_ii(tri, tu, wline) is False else ""
        label = _parallel_label(pattern, names, f"T{_digits(roles[0])}{_digits(roles[1])}", wij_label) + bad
        out.append({"polys": [tri_poly], "label": label, "colour": _REGION_COLOURS[k % 2], "lines": []})
    return out


def _parallel_label(pattern, names, pair_label, wij_label):
    """What ``w_ij`` must do, from the sides ``pattern`` of T_ij against the triangle's axes
    (+1: on the triangle's side of axis q)."""
    tri_label = "△" + "".join(names[2:])
    if all(s > 0 for s in pattern):
        # Fig. 8a: T_ij inside the triangle; w_ij must not cross it.
        return f"{pair_label} ∈ {tri_label}: {wij_label} must miss it"
    # Fig. 8b: w_ij must cross the triangle without crossing the arrangement cell that holds
    # T_ij.  Equivalently (the sign rule of condition_ii) it must enter and leave through the two
    # sides other than the side on the axis m whose sign differs from the other two: w_ij cuts
    # off the vertex opposite that side.
    m_odd = next((q for q in range(3) if pattern[q] != 0 and pattern.count(pattern[q]) == 1), None)
    if m_odd is None or 0 in pattern:  # T_ij on an axis of the triangle
        return f"{tri_label}: {wij_label} must cross it"
    sides = [names[2 + q] for q in range(3) if q != m_odd]
    return f"{tri_label}: {wij_label} must cross sides {sides[0]}, {sides[1]}"
