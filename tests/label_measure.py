"""The label measure: how the diagram's labels sit, from the boxes and leaders as laid out.

:func:`drawn_panels` builds a mechanism's figure (the construction diagram or the build view)
with every :class:`~compliance_synth.diagram.placement.Placer` and
:class:`~compliance_synth.diagram.panel.Panel` recorded; :func:`panel_faults` reads, from the
placer's record of each placed label (its box in display points and the anchor its leader or
offset starts at) and the panel's mechanism, which labels

* ``nearer``: belong to a component (a joint, a spring; in the build view also an attachment
  point's coordinates) and are nearer another component's joint or attachment point than their
  own (the joint, the spring from end to end, the attachment point), box to point;
* ``covers``: have a box crossed by a link or a spring's zig-zag (the placer's segments tagged
  ``"chain"`` and ``("spring", name)``);
* ``leaders``: (build view) have a leader, from the anchor to the edge of the box, crossing
  another label's leader.
"""
from __future__ import annotations

import math
from contextlib import ExitStack

from compliance_synth.diagram import figure as figure_module
from compliance_synth.diagram.figure import build_figure
from compliance_synth.diagram.panel import Panel
from compliance_synth.diagram.svg import drawing_style

KINDS_OF_FAULT = ("nearer", "covers", "leaders")


def drawn_panels(mechanism, view, status=None):
    """``[(panel, placer, build)]`` of every panel of ``mechanism``'s figure in ``view``."""
    panels = []

    class RecordedPanel(Panel):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            panels.append(self)

    with ExitStack() as stack:
        stack.enter_context(drawing_style())
        saved = figure_module.Panel
        figure_module.Panel = RecordedPanel
        stack.callback(setattr, figure_module, "Panel", saved)
        build_figure(mechanism, view, status)
    return [(p, p.placer, p.build) for p in panels]


def _box_point(box, x, y):
    """Distance from the box ``(x0, y0, x1, y1)`` to the point ``(x, y)`` (0 inside)."""
    dx = max(box[0] - x, 0.0, x - box[2])
    dy = max(box[1] - y, 0.0, y - box[3])
    return math.hypot(dx, dy)


def _box_segment(box, p, q):
    """Distance from the box to the segment ``pq`` (0 when they meet): the least over the
    segment's ends against the box and the box's corners against the segment."""
    if _segment_meets_box(p, q, box):
        return 0.0
    d = min(_box_point(box, *p), _box_point(box, *q))
    for cx in (box[0], box[2]):
        for cy in (box[1], box[3]):
            d = min(d, _point_segment(cx, cy, p, q))
    return d


def _point_segment(x, y, p, q):
    dx, dy = q[0] - p[0], q[1] - p[1]
    n2 = dx * dx + dy * dy
    t = 0.0 if n2 == 0 else min(1.0, max(0.0, ((x - p[0]) * dx + (y - p[1]) * dy) / n2))
    return math.hypot(x - p[0] - t * dx, y - p[1] - t * dy)


def _segment_meets_box(p, q, box):
    """Liang-Barsky: does the segment ``pq`` meet the box?"""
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


def _cross(a, b, c, d):
    """Do the segments ``ab`` and ``cd`` cross (proper crossing, not a shared end)?"""
    def orient(p, q, r):
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    o1, o2, o3, o4 = orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b)
    return o1 * o2 < 0 and o3 * o4 < 0


def leader_of(anchor, box):
    """The leader drawn from ``anchor`` towards the box's centre, up to the box's edge; None when
    the anchor is inside the box."""
    cx, cy = 0.5 * (box[0] + box[2]), 0.5 * (box[1] + box[3])
    ax, ay = anchor
    if box[0] <= ax <= box[2] and box[1] <= ay <= box[3]:
        return None
    dx, dy = cx - ax, cy - ay
    t = 1.0
    for d, lo, hi, a in ((dx, box[0], box[2], ax), (dy, box[1], box[3], ay)):
        if d > 0:
            t = min(t, max((lo - a) / d, 0.0) if a < lo else t)
        elif d < 0:
            t = min(t, max((hi - a) / d, 0.0) if a > hi else t)
    return (ax, ay), (ax + t * dx, ay + t * dy)


def _owners(panel, placer):
    """``(own, others)``: per component name, the geometry its label belongs to in display points
    (a point or a segment), and every component's markers (joints, attachment points) as
    ``(name, (x, y))``; only what lies inside the panel."""
    own, markers, attach = {}, [], []
    x0, y0, x1, y1 = placer.frame
    for c in panel.m.components:
        ends = getattr(c, "ends", None)
        if ends:
            e0, e1 = (tuple(placer.to_pt(e)) for e in ends)
            own[c.name] = ("segment", e0, e1)
            pts = [e0, e1]
            attach += [(c.name, e0), (c.name, e1)]
        else:
            p = tuple(placer.to_pt(c.position))
            own[c.name] = ("point", p)
            pts = [p]
        for p in pts:
            if x0 <= p[0] <= x1 and y0 <= p[1] <= y1:
                markers.append((c.name, p))
    return own, markers, attach


def panel_faults(panel, placer, build):
    """``(labels, faults)`` of one panel: the number of labels placed, and per kind of fault
    (:data:`KINDS_OF_FAULT`) the list of the faulty labels' texts."""
    own, markers, attach = _owners(panel, placer)
    links = [(p, q) for p, q, tag in placer.segments
             if tag == "chain" or (isinstance(tag, tuple) and tag[0] == "spring")]
    records = placer.placed
    faults = {k: [] for k in KINDS_OF_FAULT}
    leaders = [leader_of(r["anchor"], r["box"]) if build else None for r in records]
    for i, r in enumerate(records):
        box, text = r["box"], r["text"]
        name = text.split()[0] if text.split() else ""
        mine = None
        if name in own:
            mine = own[name]
        elif build and text.startswith("("):
            at = [(n, p) for n, p in attach if math.hypot(p[0] - r["anchor"][0], p[1] - r["anchor"][1]) < 1e-6]
            if at:
                name, mine = at[0][0], ("point", at[0][1])
        if mine is not None:
            d_own = (_box_point(box, *mine[1]) if mine[0] == "point" else _box_segment(box, mine[1], mine[2]))
            d_other = min((_box_point(box, *p) for n, p in markers if n != name), default=math.inf)
            if d_other < d_own:
                faults["nearer"].append(text)
        if any(_segment_meets_box(p, q, box) for p, q in links):
            faults["covers"].append(text)
        if leaders[i] is not None and any(
                j != i and leaders[j] is not None and _cross(*leaders[i], *leaders[j]) for j in range(len(records))):
            faults["leaders"].append(text)
    return len(records), faults


def figure_faults(mechanism, view, status=None):
    """``(labels, faults)`` over every panel of the figure (:func:`panel_faults`), each fault
    prefixed by its panel's index."""
    total, faults = 0, {k: [] for k in KINDS_OF_FAULT}
    for k, (panel, placer, build) in enumerate(drawn_panels(mechanism, view, status)):
        n, f = panel_faults(panel, placer, build)
        total += n
        for kind, texts in f.items():
            faults[kind] += [f"panel {k}: {t}" for t in texts]
    return total, faults


def faulty_labels(faults):
    """The number of distinct faulty labels of :func:`figure_faults`' ``faults``."""
    return len({t for texts in faults.values() for t in texts})

