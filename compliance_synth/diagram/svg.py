"""The settings every diagram is drawn in and its output as SVG text, through matplotlib's public
API only: a style context over matplotlib's defaults, and ``Figure.savefig`` on matplotlib's own
SVG canvas, cut to the figure's tight box (``Figure.get_tightbbox``) and without a date.

The bytes are deterministic for the same drawing and matplotlib: no date in the metadata, the ids
of clip paths and hatches seeded by the fixed ``svg.hashsalt``, text kept as text
(``svg.fonttype = "none"``, so no glyph outlines depend on the installed font's version).

This module imports matplotlib: it is imported when a diagram is drawn, not with the package.
"""
from __future__ import annotations

import io

import matplotlib
import matplotlib.style

# matplotlib settings of every drawing, over matplotlib's defaults (see drawing_style)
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

PAD_INCHES = 0.15  # margin around everything drawn (savefig's pad_inches with bbox_inches="tight")


def drawing_style():
    """The settings every drawing is made in: matplotlib's defaults, not the user's matplotlibrc
    or rcParams (the same file gives the same SVG on every machine), with ``_RC`` over them.
    A context manager; everything is restored on leaving it."""
    return matplotlib.style.context(["default", _RC])


def save_svg(fig, renderer) -> str:
    """The SVG text of ``fig``, cut to what is drawn with :data:`PAD_INCHES` around it and without
    a date (``savefig``'s ``metadata={"Date": None}``).  Call inside :func:`drawing_style`, where the
    figure was built: the salt of the ids and the text-as-text setting are read while saving.

    The box is the figure's tight box (``Figure.get_tightbbox``) measured with ``renderer``, the
    SVG renderer the labels were placed with, and handed to ``savefig`` as ``bbox_inches``: the
    box ``bbox_inches="tight"`` would find, without the extra drawing pass ``savefig`` makes to
    find it (a tenth of a first diagram's time)."""
    box = fig.get_tightbbox(renderer).padded(PAD_INCHES)
    buf = io.StringIO()
    fig.savefig(buf, format="svg", bbox_inches=box, metadata={"Date": None})
    return buf.getvalue()
