"""Construction diagrams of synthesized mechanisms (paper Figs. 10-13) as SVG text.

``render_svg(mechanism)`` draws a :class:`~compliance_synth.design.mechanism.Mechanism` (synthesized, or
read from a mechanism file by ``compliance_synth.load_mechanism``): the components (joints and the chain, or springs and their
axes), the compliance/stiffness centre of the target, and, when the file has a
``construction`` section, the construction lines and points of Sec. 5.1/5.2 and the admissible
regions of Proposition 3 (serial) / Proposition 4 (parallel) that the construction relies on
(:mod:`.regions`).  ``diagram_limits(mechanism)`` gives the data limits of the main panel,
``diagram_panels(mechanism)`` names the panels (a zoom for multi-scale drawings, the whitened
frame for anisotropic targets: :mod:`.scene`).  The workspace of the file's settings is drawn in
the physical panels; ``render_svg(mechanism, "build")`` draws the build view instead (the
mechanism alone, to scale, with its coordinates, values and lengths), ``"both"`` the two side by
side.

The modules, by concern:

* :mod:`.model` -- :class:`~.model.Mech`, what is drawn of one Mechanism (typed components, the
  construction read from its record);
* :mod:`.scene` -- limits, the core near the centre, the second panels, the whitened frame and
  the figure's layout (numpy only);
* :mod:`.regions` -- the admissible regions of Props. 3/4 (ii) and the clipping to a panel
  (numpy only; the condition itself is :mod:`compliance_synth.geometry.regions`, the verifier's);
* :mod:`.placement` -- label placement in display points, most constrained first, each
  component's label by its own joint, spring or attachment point (numpy only); :mod:`.boxes` --
  the geometry of candidate boxes it scores (elementwise numpy);
* :mod:`.panel`, :mod:`.drawing`, :mod:`.components`, :mod:`.figure` -- the drawing with
  matplotlib: one panel, its layers, the serial and parallel components, the figure and legend;
* :mod:`.svg` -- the settings every drawing is made in, and the SVG document saved by
  matplotlib's public ``savefig`` (cut to what is drawn, no date, fixed ids);
* :mod:`.spatial` -- the drawing of a spatial mechanism
  (:class:`~compliance_synth.spatial.mechanism6.SpatialMechanism`, which :func:`render` takes
  too): a 3-D view, three projections, its labels and its numbers, in the same settings.

Importing this package costs numpy: matplotlib is imported with the drawing modules, when a
diagram is drawn.  Only the parts needed are imported (Figure, the SVG backend, lines, patches;
no pyplot, no mathtext).  The figure is laid out at 72 dpi, so display units are the SVG's
points; labels are measured with the SVG renderer, as the SVG backend measures them when it
draws.
"""
from __future__ import annotations

import gc

import numpy as np

from compliance_synth.spatial.mechanism6 import SpatialMechanism

from .model import Mech
from .scene import scene_limits, second_panels

__all__ = ["render_svg", "diagram_limits", "diagram_panels"]


def diagram_limits(mechanism) -> tuple[float, float, float, float]:
    """Data limits ``(xmin, xmax, ymin, ymax)`` of the diagram of ``mechanism`` (its main panel).

    They contain every joint (serial) or spring point and attachment point (parallel), every
    finite construction point and the centre, with a margin of 12 % on each side; construction
    points or a centre more than 20 times the components' spread away are left out, and so are
    construction points more than 1.5 spreads beyond the components' bounding box (drawn as
    arrows at the edge with their coordinates).

    Parameters
    ----------
    mechanism : Mechanism
        A :class:`~compliance_synth.design.mechanism.Mechanism` (a TypeError for anything else).

    Returns
    -------
    tuple of float
        ``(xmin, xmax, ymin, ymax)`` in length units.

    Examples
    --------
    >>> from compliance_synth import synthesize_serial
    >>> from compliance_synth.design.mechanism import from_synthesis
    >>> C = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
    >>> mech = from_synthesis(synthesize_serial(C, fixed={"J1": (-2, -2), "J5": (2, -2)}, seed=0))
    >>> xmin, xmax, ymin, ymax = diagram_limits(mech)
    >>> bool(xmin < -2 and xmax > 2 and ymin < -2 < ymax)  # J1 and J5 inside
    True
    """
    return scene_limits(Mech(mechanism))


def diagram_panels(mechanism) -> tuple[str, ...]:
    """Names of the panels of the diagram of ``mechanism``: ``"main"``, then ``"zoom"`` when the
    drawing is multi-scale (its content spans >= 8 times the core near the centre: the centre and
    the components and construction points inside the largest gap, by a ratio >= 2, of their
    distances from it) and ``"whitened"`` when the target's intrinsic condition number κ is
    >= 100.

    Parameters
    ----------
    mechanism : Mechanism
        A :class:`~compliance_synth.design.mechanism.Mechanism` (a TypeError for anything else).

    Returns
    -------
    tuple of str

    Examples
    --------
    >>> from compliance_synth import synthesize_serial
    >>> from compliance_synth.design.mechanism import from_synthesis
    >>> C = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
    >>> mech = from_synthesis(synthesize_serial(C, fixed={"J1": (-2, -2), "J5": (2, -2)}, seed=0))
    >>> diagram_panels(mech)
    ('main',)
    """
    return ("main",) + tuple(p["kind"] for p in second_panels(Mech(mechanism)))


def render_svg(mechanism, view: str = "construction", status=None) -> str:
    """SVG text of the construction diagram of ``mechanism``.

    Text stays text, the output is byte-for-byte deterministic for the same input and
    matplotlib version, and matplotlib's global state (rcParams, pyplot figures) is unchanged.

    Parameters
    ----------
    mechanism : Mechanism
        A :class:`~compliance_synth.design.mechanism.Mechanism` (a TypeError for anything else).
    view : {"construction", "build", "both"}
        The construction diagram (the default), the build view (the mechanism alone, to scale,
        with its coordinates, values and lengths), or both side by side.
    status : dict, optional
        ``{"epsilon": ε}`` for a mechanism that does not realize its target (the caller's
        verification: this package does no I/O and judges nothing): its construction is left
        out and the title says "not realized (ε = …)".

    Returns
    -------
    str
        The SVG document.

    Raises
    ------
    ValueError
        For an unknown ``view``.

    Examples
    --------
    >>> from compliance_synth import synthesize_serial
    >>> from compliance_synth.design.mechanism import from_synthesis
    >>> C = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
    >>> mech = from_synthesis(synthesize_serial(C, fixed={"J1": (-2, -2), "J5": (2, -2)}, seed=0))
    >>> svg = render_svg(mech)
    >>> svg.startswith("<?xml"), svg.rstrip().endswith("</svg>")
    (True, True)
    """
    return _render(mechanism, "svg", view, status)


# The formats a diagram is drawn in, by the output's suffix (csynth draw -o, compliance_synth.draw).
FORMATS = {".svg": "svg", ".png": "png", ".pdf": "pdf"}
# The views a diagram shows (csynth draw --view, --svg-view on synthesis): the construction
# diagram (the default), the build view, or both side by side.
from .model import VIEWS  # noqa: E402 (defined beside the drawing model: figure.py imports it too)


def render(mechanism, fmt: str = "svg", view: str = "construction", status=None):
    """The diagram of ``mechanism`` as ``fmt``: SVG text (:func:`render_svg`), or PNG / PDF bytes.

    PNG and PDF are the same figure on matplotlib's raster / PDF canvas, 150 dpi, without dates:
    the same bytes for the same input and matplotlib.

    Parameters
    ----------
    mechanism : Mechanism
        As for :func:`render_svg`.
    fmt : {"svg", "png", "pdf"}
        The format (:data:`FORMATS` maps a file suffix to it).
    view : {"construction", "build", "both"}
        As for :func:`render_svg` (:data:`VIEWS`).
    status : dict, optional
        As for :func:`render_svg`.

    Returns
    -------
    str or bytes
        SVG text, or PNG / PDF bytes.

    Raises
    ------
    ValueError
        For an unknown ``fmt`` or ``view``.

    Examples
    --------
    >>> from compliance_synth import synthesize_serial
    >>> from compliance_synth.design.mechanism import from_synthesis
    >>> C = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
    >>> mech = from_synthesis(synthesize_serial(C, fixed={"J1": (-2, -2), "J5": (2, -2)}, seed=0))
    >>> render(mech, "png")[:4]
    b'\x89PNG'
    >>> render(mech, "gif")
    Traceback (most recent call last):
    ...
    ValueError: unknown diagram format 'gif' (svg, png or pdf)
    """
    if view not in VIEWS:
        raise ValueError(f"unknown diagram view {view!r} (construction, build or both)")
    if fmt not in ("svg", "png", "pdf"):
        raise ValueError(f"unknown diagram format {fmt!r} (svg, png or pdf)")
    return _render(mechanism, fmt, view, status)


def _render(mechanism, fmt, view="construction", status=None):
    """The figure built and saved as ``fmt``, with the cyclic collector off and floating-point
    warnings silenced meanwhile."""
    # Importing matplotlib and building and drawing a figure make some 10^5 objects; meanwhile
    # the cyclic collector would scan the caller's whole heap several times (in the CLI, about a
    # tenth of a first drawing). It is off for the drawing only, and back on even if it fails.
    # Hand-written files may put construction points at infinity or components far away: those
    # are handled explicitly, so floating-point exceptions are not warned of.
    gc_was_enabled = gc.isenabled()
    gc.disable()
    try:
        with np.errstate(all="ignore"):
            return _draw(mechanism, fmt, view, status)
    finally:
        if gc_was_enabled:
            gc.enable()


def _draw(mechanism, fmt, view, status):
    import sys

    import matplotlib

    if "matplotlib.pyplot" not in sys.modules:
        # Headless by default; never switch a backend a caller's pyplot already uses
        # (switching closes their figures). The figure below does not go through pyplot.
        matplotlib.use("Agg")
    from .svg import PAD_INCHES, drawing_style, save_svg  # matplotlib: only when a diagram is drawn

    with drawing_style():
        if isinstance(mechanism, SpatialMechanism):
            from .spatial import spatial_figure  # matplotlib: only when a spatial drawing is drawn

            fig, renderer = spatial_figure(mechanism, status)
        else:
            from .figure import build_figure  # matplotlib: only when a diagram is drawn

            fig, renderer = build_figure(mechanism, view, status)
        if fmt == "svg":
            return save_svg(fig, renderer)
        import io

        if fmt == "png":
            from matplotlib.backends.backend_agg import FigureCanvasAgg as canvas
            metadata = {"Software": None}
        else:
            from matplotlib.backends.backend_pdf import FigureCanvasPdf as canvas
            metadata = {"CreationDate": None, "ModDate": None, "Producer": None, "Creator": None}
        canvas(fig)
        buf = io.BytesIO()
        fig.savefig(buf, format=fmt, dpi=150, bbox_inches="tight", pad_inches=PAD_INCHES, metadata=metadata)
        return buf.getvalue()

