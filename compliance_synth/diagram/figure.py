"""The figure: a blank figure with its axes on matplotlib's SVG canvas, each axes' limits, ticks
and title, the panels drawn into it, and the legend."""
from __future__ import annotations

import copy
import io

from matplotlib.backends.backend_svg import FigureCanvasSVG, RendererSVG
from matplotlib.figure import Figure
from matplotlib.text import Text
from matplotlib.ticker import FixedFormatter, FixedLocator, MaxNLocator

from compliance_synth.tolerances import TICK_VIEW_MARGIN

from .model import VIEWS
from .drawing import draw_build_panel, draw_panel
from .model import Mech, decimal_step
from .panel import Panel, short_number
from .placement import Placer
from .scene import BuildScene, Scene, side_by_side


def blank_axes(ax):
    """What every axes of the diagram has, whatever it shows: equal aspect (by its box), and a
    light grid below everything."""
    ax.set_aspect("equal", adjustable="box")
    ax.grid(True, color="#e6e6e6", linewidth=0.6, zorder=0)
    ax.set_axisbelow(True)


def _setup_axes(ax, lim, title, xlabel, ylabel, title_size=None, nbins=None):
    """Limits, ticks, labels and title of an axes of a blank figure (:func:`blank_axes`)."""
    xmin, xmax, ymin, ymax = lim
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(ymin, ymax)
    if nbins is not None:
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
    locs = axis.get_majorticklocs()
    formatter = axis.get_major_formatter()
    labels = formatter.format_ticks(locs)
    if formatter.get_offset():
        return
    lo, hi = sorted(axis.get_view_interval())
    tol = (hi - lo) * TICK_VIEW_MARGIN  # matplotlib's own "inside the view" test
    inside = [(loc, label) for loc, label in zip(locs, labels) if lo - tol <= loc <= hi + tol]
    axis.set_major_locator(FixedLocator([loc for loc, _ in inside]))
    axis.set_major_formatter(FixedFormatter([label for _, label in inside]))


def _blank_figure(size, rects):
    """An empty 72-dpi Figure of ``size`` inches, on matplotlib's SVG canvas, with a blank Axes
    (:func:`blank_axes`) at each of ``rects`` (figure fractions).  Call inside ``svg.drawing_style``:
    the axes take their look from the settings in force when they are made."""
    fig = Figure(figsize=size, dpi=72)
    FigureCanvasSVG(fig)
    for rect in rects:
        blank_axes(fig.add_axes(rect))
    return fig


def build_figure(mechanism, view="construction", status=None):
    """The Figure (72 dpi: display units are points, as in the SVG) and the SVG renderer that
    measured its labels, of a :class:`~compliance_synth.design.mechanism.Mechanism`.  ``view``: the
    construction diagram, the build view (:class:`.scene.BuildScene`) or both side by side;
    ``status``: ``{"epsilon": ε}`` when the file does not realize its target (its construction is
    then left out, the title says so; ``"note"``, when given, is the title's words instead: a
    rounded design within its bound says so).  Call inside ``svg.drawing_style``."""
    if view not in VIEWS:
        raise ValueError(f"unknown diagram view {view!r} (construction, build or both)")
    m = Mech(mechanism)
    note = None
    if status is not None:
        # the construction record is that of the numbers that realized the target, not of these
        m = copy.copy(m)
        m.has_construction, m.points, m.lines = False, {}, {}
        note = status.get("note") or f"not realized (ε = {status['epsilon']:.2e})"
    scene = Scene(m) if view != "build" else None
    build = BuildScene(m) if view != "construction" else None
    return _build_scene(scene, build, note)


def _figure(mechanism):
    """Build the matplotlib Figure of the diagram (no pyplot: nothing global is registered).

    Call inside ``svg.drawing_style`` for identical output.
    """
    return build_figure(mechanism)[0]


def _build_scene(scene, build=None, note=None):
    """The Figure and the renderer of :func:`build_figure`, of a computed scene (or None) and build
    scene (or None).

    The main panel is the mechanism as built; the second panels of ``scene.extra`` go below it,
    at the same width, each drawn by the same :func:`.drawing.draw_panel`.  The legend (right
    of the main panel) serves them all.  The build view goes right of it, with its own legend.
    """
    layouts = ([(scene.size, scene.rects)] if scene is not None else []) + ([(build.size, build.rects)] if build else [])
    (fw, fh), rects = layouts[0] if len(layouts) == 1 else side_by_side(layouts)
    fig = _blank_figure((fw, fh), rects)

    # Text is measured as the SVG backend measures it when it draws (unhinted, 72 dpi); this
    # renderer writes its header to a scratch buffer and draws nothing.
    renderer = RendererSVG(fw * 72, fh * 72, io.StringIO())
    measure = text_measure(fig, renderer)

    if scene is not None:
        m, extra = scene.m, scene.extra
        ax, axes2 = fig.axes[0], fig.axes[1:1 + len(extra)]
        _setup_panels(m, scene.lim, ax, extra, axes2, note)
        zoom = scene.zoom
        main = Panel(ax, m, scene.lim, Placer(ax, renderer, measure),
                      hide=zoom["lim"] if zoom else None, zoom_box=zoom["lim"] if zoom else None,
                      far=scene.far, workspace_gid="workspace")
        draw_panel(main)
        for p, ax2 in zip(extra, axes2):
            draw_panel(Panel(ax2, p["mech"], p["lim"], Placer(ax2, renderer, measure),
                               values=p["kind"] == "zoom", offpanel=p["kind"] == "whitened" and p["focused"],
                               workspace_gid="workspace-zoom" if p["kind"] == "zoom" else None))
        _legend(ax, m, main.handles)
    if build is not None:
        axb, mb = fig.axes[-1], build.m
        unit = f" [{mb.length_unit}]" if mb.length_unit else ""
        title = f"{mb.kind.mechanism.capitalize()} mechanism ({mb.count} {mb.kind.components}): build view, to scale"
        _setup_axes(axb, build.lim, title + (f" — {note}" if note else ""), f"x{unit}", f"y{unit}")
        pn = Panel(axb, mb, build.lim, Placer(axb, renderer, measure, far=True),
                    workspace_gid="workspace" if scene is None else "workspace-build", build=True,
                    decimals=build.decimals)
        draw_build_panel(pn)
        lu, step = f" {mb.length_unit}" if mb.length_unit else "", decimal_step(build.decimals)
        _legend(axb, mb, pn.handles, extra=[f"coordinates and lengths{' in' + lu if lu else ''} to {step}{lu}",
                                            "values to 4 significant digits"])
    return fig, renderer


def text_measure(fig, renderer):
    """``measure(text, size, weight)``: the width and height (display units) of a label's text,
    laid out as matplotlib lays out a Text of ``fig`` (its lines, their spacing) and measured
    with ``renderer``, by a Text that is not drawn."""
    probe = Text(0, 0, "")
    probe.set_figure(fig)

    def measure(text, size, weight="normal"):
        probe.set_text(text)
        probe.set_fontsize(size)
        probe.set_fontweight(weight)
        extent = probe.get_window_extent(renderer)
        return extent.width, extent.height

    return measure


def _setup_panels(m, lim, ax, extra, axes2, note=None):
    """Limits, ticks, axis labels and titles of the main panel ``ax`` and the second ones."""
    unit = f" [{m.length_unit}]" if m.length_unit else ""
    count = m.count
    title = f"{m.kind.mechanism.capitalize()} mechanism ({count} {m.kind.components})"
    _setup_axes(ax, lim, title + (f" — {note}" if note else ""), f"x{unit}", f"y{unit}")
    centre_name = m.kind.centre_name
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


def _legend(ax, m, handles, extra=()):
    """The legend, outside the main panel on the right: the handles of what was drawn, under a
    title naming the values' units, the construction ratio and the roles (when not the paper's),
    then the lines ``extra``."""
    title = []
    if any(c.value is not None for c in m.components):
        k = m.kind
        units = bool(m.force_unit and m.length_unit)
        u = f" [{k.value_unit(m.force_unit, m.length_unit)}]" if units else ""
        title.append(f"{k.value_symbol}: {k.component} {k.value_name}{u}")
        # a prismatic joint's or a torsional spring's value has its own unit (Eqs. 1, 4)
        typed = {"prismatic": ("prismatic joint", "{length}/{force}"),
                 "torsional": ("torsional spring", "{force}·{length}/rad")}
        for kind_of, (words, unit) in typed.items():
            if any(c.type == kind_of and c.value is not None for c in m.components):
                own = f" [{unit.format(length=m.length_unit, force=m.force_unit)}]" if units else ""
                title.append(f"{k.value_symbol} of a {words}{own}")
    if m.has_construction and m.ratio is not None:
        title.append(f"construction ratio γ′ = {short_number(m.ratio)}")
    non_identity = [f"{r}→{n}" for r, n in m.roles.items() if r != n]
    if m.has_construction and non_identity:
        title.append("roles: " + ", ".join(non_identity))
    title.extend(extra)
    leg = ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0,
                    fontsize=8, title="\n".join(title) if title else None, title_fontsize=8,
                    frameon=True, alignment="left")
    leg.set_zorder(20)
