"""The label measure: how a diagram's labels sit, read from the drawn figure.

:func:`figure_faults` draws a mechanism's figure (``build_figure``: the construction diagram, the
build view or both), lays it out once more with its own renderer, and reads every panel as drawn:

* the labels -- each annotation's text, the white box behind it (its bbox patch, in display
  points) and the point its offset or leader starts at (``xy``);
* the components -- the chain's polyline (the drawn line through the joints, in order) and each
  spring's zig-zag (the drawn line from one attachment point to the other); the joints are the
  chain's vertices, the attachment points the zig-zags' ends.

A label has these faults (:data:`KINDS_OF_FAULT`):

* ``nearer`` -- it is a component's (its text starts with the component's name: a joint, a
  spring) or, in the build view, an attachment point's (the coordinates anchored at it), and its
  box is nearer another joint or attachment point inside the panel than its own joint, spring
  (the zig-zag) or attachment point;
* ``covers`` -- its box, within the panel, meets a link or a spring's zig-zag;
* ``leaders`` -- (build view) its leader, from the anchor to the box's edge, crosses another's.

Nothing of the placer is read: the measure holds for whatever drew the labels.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from matplotlib.text import Annotation

from compliance_synth.behaviour.duality import SERIAL
from compliance_synth.diagram.figure import build_figure
from compliance_synth.diagram.model import Mech
from compliance_synth.diagram.scene import BuildScene, Scene
from compliance_synth.diagram.svg import drawing_style

KINDS_OF_FAULT = ("nearer", "covers", "leaders")
# Display points within which two points are the same (a joint at another's place, the attachment
# point a label's coordinates name): far below a marker's size, far above rounding.
SAME_POINT = 1e-6


@dataclass
class Label:
    """One drawn label: its ``text``, ``box`` (x0, y0, x1, y1) and ``anchor`` in display points,
    its ``leader`` (anchor to box edge) or None, and the faults found (:data:`KINDS_OF_FAULT`)."""

    panel: int
    text: str
    box: tuple
    anchor: tuple
    leader: tuple | None
    faults: list = field(default_factory=list)


def panel_mechs(mechanism, view):
    """The :class:`~compliance_synth.diagram.model.Mech` each axes of the figure draws, in the
    figure's order: the main panel, its second panels (zoom, whitened frame), the build view."""
    m = Mech(mechanism)
    mechs = []
    if view != "build":
        scene = Scene(m)
        mechs += [scene.m] + [p["mech"] for p in scene.extra]
    if view != "construction":
        mechs.append(BuildScene(m).m)
    return mechs


def drawn_figure(mechanism, view):
    """``(fig, renderer, mechs)``: the figure of ``mechanism`` in ``view`` laid out (drawn once
    to the renderer's scratch buffer, as saving draws it) and :func:`panel_mechs`."""
    with drawing_style():
        fig, renderer = build_figure(mechanism, view)
        fig.draw(renderer)
    return fig, renderer, panel_mechs(mechanism, view)


# ---------------------------------------------------------------------------------------------
# Geometry in display points
# ---------------------------------------------------------------------------------------------
def box_point(box, p):
    """Distance from the box ``(x0, y0, x1, y1)`` to the point ``p`` (0 inside)."""
    dx = max(box[0] - p[0], 0.0, p[0] - box[2])
    dy = max(box[1] - p[1], 0.0, p[1] - box[3])
    return math.hypot(dx, dy)


def segment_meets_box(p, q, box):
    """Does the segment ``pq`` meet the box (Liang-Barsky)?"""
    x0, y0, x1, y1 = box
    dx, dy = q[0] - p[0], q[1] - p[1]
    t0, t1 = 0.0, 1.0
    for pp, qq in ((-dx, p[0] - x0), (dx, x1 - p[0]), (-dy, p[1] - y0), (dy, y1 - p[1])):
        if pp == 0:
            if qq < 0:
                return False
            continue
        r = qq / pp
        if pp < 0:
            t0 = max(t0, r)
        else:
            t1 = min(t1, r)
        if t0 > t1:
            return False
    return True


def _point_segment(c, p, q):
    dx, dy = q[0] - p[0], q[1] - p[1]
    n2 = dx * dx + dy * dy
    t = 0.0 if n2 == 0 else min(1.0, max(0.0, ((c[0] - p[0]) * dx + (c[1] - p[1]) * dy) / n2))
    return math.hypot(c[0] - p[0] - t * dx, c[1] - p[1] - t * dy)


def box_polyline(box, pts):
    """Distance from the box to the polyline through ``pts`` (0 where they meet)."""
    d = min(box_point(box, p) for p in pts)
    corners = [(box[0], box[1]), (box[0], box[3]), (box[2], box[1]), (box[2], box[3])]
    for p, q in zip(pts[:-1], pts[1:]):
        if segment_meets_box(p, q, box):
            return 0.0
        d = min(d, min(_point_segment(c, p, q) for c in corners))
    return d


def segments_cross(a, b, c, d):
    """Do the segments ``ab`` and ``cd`` cross (properly: not at a shared end)?"""
    def orient(p, q, r):
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    return orient(a, b, c) * orient(a, b, d) < 0 and orient(c, d, a) * orient(c, d, b) < 0


def clipped(box, frame):
    """The part of ``box`` inside ``frame``, or None."""
    b = (max(box[0], frame[0]), max(box[1], frame[1]), min(box[2], frame[2]), min(box[3], frame[3]))
    return b if b[0] < b[2] and b[1] < b[3] else None


def leader_of(anchor, box):
    """The leader from ``anchor`` towards the box's centre, up to the box's edge (None when the
    anchor is inside the box): the line an annotation's arrow draws to its text box."""
    if box[0] <= anchor[0] <= box[2] and box[1] <= anchor[1] <= box[3]:
        return None
    c = (0.5 * (box[0] + box[2]), 0.5 * (box[1] + box[3]))
    d = (c[0] - anchor[0], c[1] - anchor[1])
    entries = [((box[k] if d[k] > 0 else box[k + 2]) - anchor[k]) / d[k] for k in (0, 1) if d[k] != 0]
    t = min(1.0, max([0.0] + entries))  # the ray enters the box at the latest of its slabs' entries
    return anchor, (anchor[0] + t * d[0], anchor[1] + t * d[1])


# ---------------------------------------------------------------------------------------------
# Reading the figure
# ---------------------------------------------------------------------------------------------
def _points(ax, xy):
    return [tuple(float(v) for v in p) for p in ax.transData.transform(np.asarray(xy, dtype=float).reshape(-1, 2))]


def _drawn_line(ax, first, last, count=None):
    """The vertices (display points) of the drawn line (not a row of markers) of ``ax`` that starts
    at ``first`` and ends at ``last`` (data), with ``count`` vertices or more than two."""
    for line in ax.get_lines():
        if line.get_linestyle() in ("None", "none", "", " "):
            continue
        xy = np.asarray(line.get_xydata(), dtype=float)
        if len(xy) < 3 and count is None or count is not None and len(xy) != count:
            continue
        if np.array_equal(xy[0], first) and np.array_equal(xy[-1], last):
            return _points(ax, xy)
    raise AssertionError(f"no line drawn from {first} to {last}")


def components_of(ax, m):
    """``(owned, markers, strokes)`` of a panel as drawn: per component name the polyline its
    label belongs to (a joint: its point; a spring: its zig-zag); the joints and attachment points
    inside the panel as ``(component name, point)``; the links' and zig-zags' polylines."""
    owned, markers, strokes = {}, [], []
    if m.kind is SERIAL:
        pos = [c.position for c in m.components]
        if len(pos) >= 2:
            chain = _drawn_line(ax, pos[0], pos[-1], count=len(pos))
            strokes.append(chain)
        else:
            chain = _points(ax, pos)
        for c, p in zip(m.components, chain):
            owned[c.name] = [p]
            markers.append((c.name, p))
    else:
        for c in m.components:
            if getattr(c, "type", None) == "torsional":  # a spiral at its drawing point: owned as a joint is
                (p,) = _points(ax, [c.point])
                owned[c.name] = [p]
                markers.append((c.name, p))
                continue
            zz = _drawn_line(ax, c.ends[0], c.ends[1])
            owned[c.name] = zz
            strokes.append(zz)
            markers += [(c.name, zz[0]), (c.name, zz[-1])]
    bb = ax.get_window_extent()
    frame = (bb.x0, bb.y0, bb.x1, bb.y1)
    markers = [(n, p) for n, p in markers if frame[0] <= p[0] <= frame[2] and frame[1] <= p[1] <= frame[3]]
    return owned, markers, strokes


def panel_labels(k, ax, m, renderer, build):
    """The :class:`Label` s of panel ``k`` (axes ``ax`` drawing ``m``), their faults found."""
    owned, markers, strokes = components_of(ax, m)
    bb = ax.get_window_extent()
    frame = (bb.x0, bb.y0, bb.x1, bb.y1)
    labels = []
    for ann in ax.texts:
        if not isinstance(ann, Annotation) or not ann.get_text():
            continue  # an arrow at the edge
        e = ann.get_bbox_patch().get_window_extent(renderer)
        box = (e.x0, e.y0, e.x1, e.y1)
        anchor = _points(ax, ann.xy)[0]
        leader = leader_of(anchor, box) if build else None
        labels.append(Label(k, ann.get_text(), box, anchor, leader))
    for lab in labels:
        own, ends = _owner(lab, owned, markers, build)
        if own is not None:
            d_own = box_polyline(lab.box, own)
            others = [p for _, p in markers if min(math.dist(p, q) for q in ends) > SAME_POINT]
            if any(box_point(lab.box, p) < d_own for p in others):
                lab.faults.append("nearer")
        inside = clipped(lab.box, frame)
        if inside is not None and any(segment_meets_box(p, q, inside) for s in strokes for p, q in zip(s[:-1], s[1:])):
            lab.faults.append("covers")
    for lab in labels:
        if lab.leader is not None and any(o is not lab and o.leader is not None and segments_cross(*lab.leader, *o.leader)
                                          for o in labels):
            lab.faults.append("leaders")
    return labels


def _owner(lab, owned, markers, build):
    """``(polyline, ends)``: what the label belongs to (:func:`components_of`'s ``owned``; for an
    attachment point's coordinates, that point) and its own markers (the joint, the spring's two
    attachment points, the attachment point), or ``(None, None)``."""
    words = lab.text.split()
    if words and words[0] in owned:
        own = owned[words[0]]
        return own, [own[0], own[-1]]
    if build and lab.text.startswith("("):
        at = [p for _, p in markers if math.dist(p, lab.anchor) <= SAME_POINT]
        if at:
            return at[:1], at[:1]
    return None, None


def labels_of(fig, renderer, mechs, view):
    """Every :class:`Label` of a drawn figure (:func:`drawn_figure`), over its panels, faults found."""
    assert len(fig.axes) == len(mechs), (len(fig.axes), len(mechs))
    build_index = len(mechs) - 1 if view != "construction" else None
    return [lab for k, (ax, m) in enumerate(zip(fig.axes, mechs))
            for lab in panel_labels(k, ax, m, renderer, k == build_index)]


def figure_labels(mechanism, view):
    """Every :class:`Label` of ``mechanism``'s figure in ``view``, over its panels, faults found."""
    return labels_of(*drawn_figure(mechanism, view), view)


def faulty(labels, kinds=KINDS_OF_FAULT):
    """The labels with a fault of ``kinds``."""
    return [lab for lab in labels if any(f in kinds for f in lab.faults)]
