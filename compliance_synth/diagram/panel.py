"""One panel (axes) of the diagram and what its drawing functions share; small drawing helpers.

:class:`Panel` queues the labels of what is drawn in it (placed at the end, by
:mod:`.placement`) and draws the arrows at its edge for the components off it.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from matplotlib.lines import Line2D

from compliance_synth.numerics.linalg3 import dot, norm

from .model import fixed_text

# The colour of a zoom panel's frame and of the lines that tie it to the main panel.
ZOOM_COLOUR = "#333333"
POINT_COLOUR = "#b03a00"  # construction points (drawing.py)


def put_artist(ax, artist):
    """Put ``artist`` in ``ax``: ``add_line`` and ``add_patch`` would also grow the data limits
    (for a patch, from its Bezier segments), but every axes' limits are set before anything is
    drawn in it."""
    return ax.add_artist(artist)


def plot_line(ax, xs, ys, **style):
    """``ax.plot(xs, ys, **style)`` for one line whose style is given: the Line2D is added
    directly (plot's argument parsing costs as much as the line itself)."""
    return put_artist(ax, Line2D(xs, ys, **style))


def darker(colour, f=0.7):
    """The ``#rrggbb`` colour ``colour`` with each channel scaled by ``f`` (rounded down)."""
    r, g, b = (int(colour[i:i + 2], 16) for i in (1, 3, 5))
    return "#%02x%02x%02x" % (int(r * f), int(g * f), int(b * f))


def short_number(v):
    """``v`` to 4 significant digits, trailing zeros dropped (``f"{v:.4g}"``): the diagram's labels."""
    return f"{v:.4g}"


def sig4(v):
    """``v`` to exactly 4 significant digits, trailing zeros kept (the build view's values, as its
    legend says: ``c = 0.08000``, ``k = 836.0``, ``1278``)."""
    text = f"{v:#.4g}"
    return text[:-1] if text.endswith(".") else text


class Pending(NamedTuple):
    """A label queued for placement (:meth:`Panel.queue`): placed in order of ``priority``, at one
    of the ``anchors`` (data), avoiding the segments not tagged ``ignore``; ``own``: the data
    points it belongs to (a joint, an attachment point, a spring's zig-zag), or None."""

    priority: int
    text: str
    anchors: list
    size: float
    colour: str
    ignore: tuple = ()
    weight: str = "normal"
    own: list | None = None


def _inside(p, lim):
    return lim[0] <= p[0] <= lim[1] and lim[2] <= p[1] <= lim[3]


class Panel:
    """One axes of the diagram and what its drawing functions share.

    ``values``: component labels with values and "(fixed)" (else names only, as in the
    whitened frame, where a spring's value belongs to a rescaled wrench); ``hide``: a box whose
    components, points and centre are labelled in the zoom panel instead; ``zoom_box``: the
    rectangle to draw for the zoom panel; ``offpanel``: an arrow at the edge, with the name and
    distance, for each component off the panel.
    """

    def __init__(self, ax, m, lim, placer, values=True, hide=None, zoom_box=None, offpanel=False,
                 far=None, workspace_gid=None, build=False, decimals=3):
        self.ax, self.m, self.lim, self.placer = ax, m, lim, placer
        self.span = max(lim[1] - lim[0], lim[3] - lim[2])
        self.values, self.hide, self.zoom_box, self.offpanel = values, hide, zoom_box, offpanel
        # far: construction points drawn as arrows at the edge (name -> point); workspace_gid: the
        # SVG id of the workspace drawn in this panel (None: not drawn); build: the build view's
        # labels (coordinates, values and lengths with units, ``decimals`` decimals for lengths)
        self.far = dict(far or {})
        self.workspace_gid, self.build, self.decimals = workspace_gid, build, decimals
        self.handles = []
        self.pending = []  # the labels to place (Pending)
        self.off = []  # components off the panel: (name, point, colour)

    def hidden(self, pts):
        return self.hide is not None and all(_inside(p, self.hide) for p in pts)

    def queue(self, priority, text, anchors, size, colour, ignore=(), weight="normal", own=None):
        """Queue a label (:class:`Pending`), placed when everything is drawn."""
        self.pending.append(Pending(priority, text, anchors, size, colour, ignore, weight, own))

    def label_component(self, c, text, anchors, colour, pts, along=None, own=None):
        """Queue the label of component ``c`` at the anchors inside the panel; failing those, at
        points of the segment ``along`` inside it (a spring crossing the panel); failing those
        too, at an arrow at the edge (``offpanel``).  ``own``: the points the label belongs to
        (:class:`Pending`)."""
        if self.hidden(pts):
            return
        if not self.values:
            text = c.name
        inside = [a for a in anchors if _inside(a, self.lim)]
        if not inside and along is not None:
            a, b = along
            seen = [a + f * (b - a) for f in np.linspace(0.02, 0.98, 25)]
            seen = [q for q in seen if _inside(q, self.lim)]
            middle = 0.5 * (len(seen) - 1)  # the middle of the visible part first
            inside = [seen[i] for i in sorted(range(len(seen)), key=lambda i: (abs(i - middle), i))][:6]
        if inside:
            # the build view's labels are long (coordinates, value, unit): a point smaller
            self.queue(0, text, inside, 8.5 if self.build else 9.5, colour, (), "bold", own)
        elif self.offpanel:
            self.off.append((c.name, np.asarray(anchors[0], dtype=float), colour))

    def xy(self, p):
        """A point's coordinates as the build view shows them: ``(x, y)`` to ``decimals``."""
        return f"({fixed_text(p[0], self.decimals)}, {fixed_text(p[1], self.decimals)})"

    def length(self, d):
        """A length as the build view shows it, with the file's length unit."""
        unit = f" {self.m.length_unit}" if self.m.length_unit else ""
        return f"{fixed_text(d, self.decimals)}{unit}"

    def value_unit(self):
        """The unit of the values (joint compliance or spring stiffness), or "" without units."""
        m = self.m
        if not (m.force_unit and m.length_unit):
            return ""
        return " " + m.kind.value_unit(m.force_unit, m.length_unit)

    def draw_offpanel_arrows(self):
        """One arrow at the edge per direction (components within 0.2 rad of each other, as
        seen from the panel's middle, share it), each component labelled with its distance
        from the centre."""
        if not self.off:
            return
        ref = self.m.centre

        def text(name, p, c0):
            dist = float(norm(p - (ref if ref is not None else c0)))
            return f"{name}: {short_number(dist)} ℓ away"

        self._edge_arrows(self.off, text)

    def draw_far_points(self):
        """The far construction points (``far``): an arrow at the edge towards each (points
        within 0.2 rad of each other share one), labelled with the point's name and coordinates."""
        if not self.far:
            return
        unit = f" {self.m.length_unit}" if self.m.length_unit else ""
        self._edge_arrows([(name, np.asarray(p, dtype=float), POINT_COLOUR) for name, p in sorted(self.far.items())],
                          lambda name, p, c0: f"{name} at ({short_number(p[0])}, {short_number(p[1])}){unit}")
        self.handles.append(Line2D([], [], color=POINT_COLOUR, marker=">", markersize=6, linewidth=1.4,
                                   label="far construction point (arrow at the edge)"))

    def _edge_arrows(self, off, text_of):
        """The arrows of :meth:`draw_offpanel_arrows` for ``off`` ((name, point, colour) ...), each
        item labelled ``text_of(name, point, middle of the panel)``."""
        xmin, xmax, ymin, ymax = self.lim
        c0 = np.array([0.5 * (xmin + xmax), 0.5 * (ymin + ymax)])
        # directions from the middle, in order of angle (a pseudo-angle: monotone in the angle,
        # elementwise arithmetic only, so the same on every machine); neighbours closer than
        # 0.2 rad (cosine of their angle above cos 0.2) share an arrow
        items = sorted(((_pseudo_angle(p - c0), name, p, colour, (p - c0) / norm(p - c0))
                        for name, p, colour in off if norm(p - c0) > 0), key=lambda r: r[0])
        close = lambda a, b: float(dot(a[4], b[4])) > _COS_GROUP  # noqa: E731
        groups = []
        for it in items:
            if groups and close(groups[-1][-1], it):
                groups[-1].append(it)
            else:
                groups.append([it])
        if len(groups) > 1 and close(groups[-1][-1], groups[0][0]):
            groups[0] = groups.pop() + groups[0]
        for group in groups:
            u = np.sum([g[4] for g in group], axis=0)
            u = u / norm(u)
            reach = [0.46 * (xmax - xmin) / abs(u[0]) if u[0] != 0 else math.inf,
                     0.46 * (ymax - ymin) / abs(u[1]) if u[1] != 0 else math.inf]
            tip = c0 + min(reach) * u
            tail = tip - 0.07 * self.span * u
            colour = group[0][3] if len(group) == 1 else ZOOM_COLOUR
            self.ax.annotate("", xy=(tip[0], tip[1]), xytext=(tail[0], tail[1]), zorder=9,
                             arrowprops={"arrowstyle": "-|>", "color": colour, "linewidth": 1.4,
                                         "shrinkA": 0, "shrinkB": 0, "mutation_scale": 12})
            self.placer.add_segment(tail, tip)
            self.placer.add_marker(tip, 4.0)
            for _, name, p, col, _ in group:
                self.queue(0, text_of(name, p, c0), [tail, 0.5 * (tail + tip)], 9.5, col, (), "bold")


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
