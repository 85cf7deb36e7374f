"""The SVG backend: matplotlib's SVG canvas with cached text metrics, cut to the box of what it
draws -- guarded by matplotlib's version, with matplotlib's own canvas as the fallback.

The recording canvas relies on matplotlib internals: its ``print_svg`` is a copy of
``FigureCanvasSVG.print_svg`` of matplotlib 3.8-3.11 (the renderer's constructor, the
``MixedModeRenderer`` and the header the SVG writer writes), and the renderer answers
matplotlib 3.11's private ``_get_font_height_metrics`` question from a cache, reading the
font as 3.11's ``Text._get_layout`` does (``fontManager._find_fonts_by_props``).  Each part is
used only on the matplotlib versions it copies and when the internals it calls are there
(:func:`_own_backend`, :func:`_font_heights_cached`); otherwise the figure is drawn on
matplotlib's plain ``FigureCanvasSVG`` and saved by ``savefig(format="svg",
bbox_inches="tight")``: the same drawing, a valid and deterministic document (no date,
``svg.hashsalt`` fixed by :func:`drawing_style`), only measured and cut by matplotlib itself.

This module imports matplotlib: it is imported when a diagram is drawn, not with the package.
"""
from __future__ import annotations

import codecs
import inspect
import io
import math
import re

import matplotlib
import matplotlib.style
import numpy as np
from matplotlib import cbook
from matplotlib.backend_bases import RendererBase
from matplotlib.backends import backend_svg
from matplotlib.backends.backend_mixed import MixedModeRenderer
from matplotlib.backends.backend_svg import FigureCanvasSVG, RendererSVG
from matplotlib.path import Path

# The matplotlib versions (major, minor) whose internals the recording canvas copies, and those
# whose ``Text._get_layout`` asks the renderer for font heights as _font_height_metrics answers.
_OWN_BACKEND_VERSIONS = ((3, 8), (3, 11))
_FONT_HEIGHT_VERSIONS = ((3, 11), (3, 11))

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

_TEXT_METRICS: dict = {}  # (text, font, ismath) -> (width, height, descent) at 72 dpi
_FONT_HEIGHTS: dict = {}  # font -> (ascent, descent, line gap) at 72 dpi
_TEXT_METRICS_MAX = 20000
TIGHT_PAD = 0.15 * 72  # points of margin around everything drawn (bbox_inches="tight", pad_inches=0.15)
_UNDRAWN = (Path.STOP, Path.CLOSEPOLY)  # codes whose vertex is ignored
_short_float_fmt = getattr(backend_svg, "_short_float_fmt", None)  # private: checked by _own_backend
_OWN = None  # whether the recording canvas is used (_own_backend), decided once


def drawing_style():
    """The settings every drawing is made in: matplotlib's defaults, not the user's matplotlibrc
    or rcParams (the same file gives the same SVG on every machine), with ``_RC`` over them.
    A context manager; everything is restored on leaving it."""
    return matplotlib.style.context(["default", _RC])


def _version(text=None):
    """``(major, minor)`` of a matplotlib version string (this matplotlib's by default)."""
    found = re.match(r"(\d+)\.(\d+)", matplotlib.__version__ if text is None else text)
    return (int(found[1]), int(found[2])) if found else (0, 0)


def _takes(function, *names):
    try:
        parameters = inspect.signature(function).parameters
    except (TypeError, ValueError):
        return False
    return all(name in parameters for name in names)


def _own_backend(version=None):
    """Whether the recording canvas can be used: a matplotlib version it copies
    (``_OWN_BACKEND_VERSIONS``), with the internals it calls (``_short_float_fmt``, the
    renderer's ``image_dpi`` and ``metadata``, ``MixedModeRenderer``'s ``bbox_inches_restore``,
    ``print_svg``'s keywords).  Decided once for this matplotlib; ``version`` asks for another."""
    global _OWN
    if version is None and _OWN is not None:
        return _OWN
    lo, hi = _OWN_BACKEND_VERSIONS
    ok = (lo <= _version(version) <= hi and callable(_short_float_fmt)
          and _takes(RendererSVG.__init__, "image_dpi", "metadata")
          and _takes(MixedModeRenderer.__init__, "bbox_inches_restore")
          and _takes(FigureCanvasSVG.print_svg, "bbox_inches_restore", "metadata"))
    if version is None:
        _OWN = ok
    return ok


def _font_heights_cached(version=None):
    """Whether the renderer answers ``_get_font_height_metrics`` (matplotlib 3.11's text layout
    asks for it, and reads the font itself when the answer is None): only on the versions whose
    reading of the font it copies, and when ``fontManager._find_fonts_by_props`` is there."""
    from matplotlib.font_manager import fontManager

    lo, hi = _FONT_HEIGHT_VERSIONS
    return lo <= _version(version) <= hi and callable(getattr(fontManager, "_find_fonts_by_props", None))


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


class Renderer(RendererSVG):
    """The SVG renderer with cached text metrics, recording the box of all it draws.

    ``ink`` is ``[x0, y0, x1, y1]`` (display points, y up) of every path, marker and text
    drawn while ``recording`` (each cut to its clip rectangle): the tight box, found in the
    drawing itself instead of by a layout pass before it.  The diagram draws only these
    three kinds of primitive (collections are drawn path by path; no images).
    It is constructed as matplotlib's ``RendererSVG`` (this class adds no constructor).

    Attributes
    ----------
    recording : bool
        Whether what is drawn counts for ``ink`` (off for the figure's background).
    ink : list of float or None
        ``[x0, y0, x1, y1]`` so far; None before anything is drawn.
    """

    recording = True
    ink = None

    def get_text_width_height_descent(self, s, prop, ismath):
        """The measure of a text, matplotlib's, from the module's cache (one FreeType layout per text).

        Parameters
        ----------
        s : str
            The text.
        prop : matplotlib.font_manager.FontProperties
        ismath : bool or str
            As for ``RendererSVG``.

        Returns
        -------
        tuple of float
            ``(width, height, descent)`` in display points.
        """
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
        # file each time): the same numbers, read once per font and size.  (None, None, None)
        # -- matplotlib reads the font itself -- where the reading is not known to be 3.11's.
        if not _FONT_HEIGHTS_CACHED:
            return None, None, None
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
        """``RendererSVG.draw_path``, recording the path's box (cut to its clip).

        Parameters
        ----------
        gc : matplotlib.backend_bases.GraphicsContextBase
        path : matplotlib.path.Path
        transform : matplotlib.transforms.Transform
            From the path's coordinates to display points.
        rgbFace : color, optional
            The fill colour.
        """
        if self._unbounded(gc):
            box = self._extent(path, transform)
            if box is not None:
                self._record(gc, *box)
        super().draw_path(gc, path, transform, rgbFace)

    def draw_markers(self, gc, marker_path, marker_trans, path, trans, rgbFace=None):
        """``RendererSVG.draw_markers``, recording the box of the markers at the path's vertices.

        Parameters
        ----------
        gc : matplotlib.backend_bases.GraphicsContextBase
        marker_path : matplotlib.path.Path
            The marker's shape.
        marker_trans : matplotlib.transforms.Transform
            The marker's transform (display points, about its vertex).
        path : matplotlib.path.Path
            The vertices the marker is drawn at.
        trans : matplotlib.transforms.Transform
            From the vertices' coordinates to display points.
        rgbFace : color, optional
            The fill colour.
        """
        if self._unbounded(gc):
            at, mark = self._extent(path, trans), self._extent(marker_path, marker_trans)
            if at is not None and mark is not None:
                self._record(gc, at[0] + mark[0], at[1] + mark[1], at[2] + mark[2], at[3] + mark[3])
        super().draw_markers(gc, marker_path, marker_trans, path, trans, rgbFace)

    def draw_path_collection(self, *args, **kwargs):
        """``RendererBase.draw_path_collection``: each path through :meth:`draw_path`.

        Parameters
        ----------
        *args, **kwargs
            As for ``RendererBase.draw_path_collection``.

        Returns
        -------
        None
        """
        # each path through draw_path, so that it is recorded (RendererSVG writes large
        # collections itself); the diagram draws none, this keeps the box right if it does
        return RendererBase.draw_path_collection(self, *args, **kwargs)

    def draw_text(self, gc, x, y, s, prop, angle, ismath=False, mtext=None):
        """``RendererSVG.draw_text``, recording the box of the turned text.

        Parameters
        ----------
        gc : matplotlib.backend_bases.GraphicsContextBase
        x, y : float
            The left end of the baseline, in display points with y downwards.
        s : str
            The text.
        prop : matplotlib.font_manager.FontProperties
        angle : float
            Counter-clockwise, in degrees.
        ismath : bool or str, optional
        mtext : matplotlib.text.Text, optional
        """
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
    """The SVG canvas that draws with :class:`Renderer` and cuts the document to its ink.

    It is constructed as matplotlib's ``FigureCanvasSVG``, from a figure.
    """

    def print_svg(self, filename, *, bbox_inches_restore=None, metadata=None, **_):
        """Write the figure as SVG, cut to the box of what was drawn.

        Parameters
        ----------
        filename : str, path or file-like
            Where ``savefig`` writes.
        bbox_inches_restore : optional
            As for ``FigureCanvasSVG.print_svg``.
        metadata : dict, optional
            The SVG metadata (``{"Date": None}`` from the diagram).
        **_
            Other ``savefig`` keywords, ignored.
        """
        # FigureCanvasSVG.print_svg (matplotlib 3.8-3.11) with the recording renderer; the
        # document is then cut to the box of what was drawn (the figure's background
        # excepted), ``TIGHT_PAD`` points around it, by its size and viewBox.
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
        x0, y0, x1, y1 = x0 - TIGHT_PAD, y0 - TIGHT_PAD, x1 + TIGHT_PAD, y1 + TIGHT_PAD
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



_FONT_HEIGHTS_CACHED = _font_heights_cached()


def _svg_classes():
    """The recording SVG canvas and renderer (:class:`Canvas`, :class:`Renderer`).

    matplotlib caches text metrics per renderer, and every figure (and the measuring pass
    before ``savefig``) has a new one, so the same labels and tick texts were measured by
    FreeType again for every diagram -- most of the drawing time in a batch.  The metrics do not
    depend on the renderer (the SVG backend measures unhinted text at 72 dpi), so they are kept
    in one dictionary.  ``print_svg`` is a copy of matplotlib's (3.8-3.11), with this renderer.
    """
    return Canvas, Renderer


def svg_backend():
    """``(canvas class, renderer class)`` a diagram is drawn with: the recording ones where
    :func:`_own_backend`, else matplotlib's own ``FigureCanvasSVG`` and ``RendererSVG``."""
    return _svg_classes() if _own_backend() else (FigureCanvasSVG, RendererSVG)


def save_svg(fig) -> str:
    """The SVG text of ``fig`` (drawn on a canvas of :func:`svg_backend`), without a date: cut to
    what is drawn by the recording canvas itself, or by matplotlib's ``bbox_inches="tight"``
    (``TIGHT_PAD`` around it as well) on its plain canvas.  Call inside :func:`drawing_style`."""
    buf = io.StringIO()
    if isinstance(fig.canvas, Canvas):
        fig.savefig(buf, format="svg", metadata={"Date": None})
    else:
        fig.savefig(buf, format="svg", metadata={"Date": None}, bbox_inches="tight",
                    pad_inches=TIGHT_PAD / 72)
    return buf.getvalue()
