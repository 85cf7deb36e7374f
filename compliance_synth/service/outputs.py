"""Files written from results: a synthesis as its mechanism file (and diagram), a mechanism's diagram
as SVG, PNG or PDF -- atomically (:func:`compliance_synth.schemas.atomic.write_atomically`).
"""
from __future__ import annotations

from pathlib import Path

from compliance_synth.design.mechanism import from_synthesis
from compliance_synth.design.options import SynthesisOptions
from compliance_synth.errors import CsynthError
from compliance_synth.schemas.atomic import write_atomically
from compliance_synth.schemas.spec import Units
from compliance_synth.spatial.mechanism6 import SpatialMechanism
from compliance_synth.spatial.result6 import SpatialResult
from compliance_synth.synthesis.core import Synthesis
from compliance_synth.verification import report_of

from .documents import as_any_mechanism, mechanism_texts
from .spatial_files import one_drawing
from .synthesize6 import design_texts
from .verify6 import verify_spatial

__all__ = ["write_mechanism", "draw", "diagram_of"]


def write_mechanism(result, path, *, units=None, svg=None) -> None:
    """Write a single synthesis result as a mechanism file (and optionally its diagram), as
    ``csynth serial|parallel`` writes them: achieved values recomputed from the written numbers,
    the file verified before it is written, atomically.

    Parameters
    ----------
    result : the result of ``synthesize_serial`` / ``synthesize_parallel`` for one target (3×3: a
        mechanism file; 6×6: a spatial mechanism file, docs/formats.md)
    path : the mechanism file to write (YAML)
    units : dict, optional
        ``{"length": ..., "force": ...}``, recorded in the file.
    svg : path, optional
        Also draw the construction diagram there.

    Raises
    ------
    CsynthError
        A stacked result, a failed one, or an output that cannot be written.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import compliance_synth as cs
    >>> r = cs.synthesize_serial([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "chain.mechanism.yaml"
    >>> cs.write_mechanism(r, out)
    >>> cs.verify(out)["realized"]
    True
    """

    if not isinstance(result, (Synthesis, SpatialResult)):
        raise CsynthError("expected the result of one synthesize_serial / synthesize_parallel call "
                          "(a stack: write each element's .take(i))", "result")
    if units is not None:
        try:
            units = Units.model_validate(units).model_dump()
        except ValueError as exc:
            raise CsynthError(f"expected {{length: ..., force: ...}}: {exc}".splitlines()[0], "units") from None
    if isinstance(result, SpatialResult):  # a 6×6 design: its spatial mechanism file (and drawing)
        t = result.target
        rank = None if t.positive_definite else t.rank
        text, svg_text, _ = design_texts(result.given, t.form, result.kind, t, result.elements, units, rank,
                                         set(result.fixed), str(path), svg is not None)
        write_atomically({Path(path): text} | ({} if svg is None else {Path(svg): svg_text}))
        return
    # the file records the seed, the count and the clearance (the API's other options are not a spec's)
    settings = SynthesisOptions(result.kind, seed=result.seed, components=len(result.names),
                                min_clearance=result.min_clearance)
    mech = from_synthesis(result, settings=settings, units=units)
    text, svg_text, _ = mechanism_texts(mech, svg is not None)
    files = {Path(path): text}
    if svg is not None:
        files[Path(svg)] = svg_text
    write_atomically(files)


def draw(mechanism, path, view="construction") -> None:
    """Draw a mechanism's diagram (``csynth draw``), as SVG, PNG or PDF by the suffix of ``path``.

    Parameters
    ----------
    mechanism : path, Mechanism, SpatialMechanism or a 6×6 result (``SpatialResult``)
    path : the file to write (``.svg``, ``.png`` or ``.pdf``)
    view : ``"construction"`` (default), ``"build"`` or ``"both"`` (``csynth draw --view``)

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import compliance_synth as cs
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "paper.svg"
    >>> cs.draw("docs/paper-serial.mechanism.yaml", out)
    >>> out.read_text().startswith("<?xml")
    True
    """
    write_atomically({Path(path): diagram_of(mechanism, path, view)})


def diagram_of(mechanism, path, view="construction"):
    """The diagram of ``mechanism`` (a path or Mechanism) in the format ``path``'s suffix names:
    SVG text, or PNG / PDF bytes.  Raises CsynthError for another suffix (before drawing).

    The file is verified first (its numbers as written): one that does not realize its target is
    drawn without its construction record (that of other numbers), "not realized (ε = …)" in the
    title.  A spatial mechanism file (``space: spatial``) is drawn by
    :mod:`compliance_synth.diagram.spatial` (a 3-D view, three projections, a table of its
    numbers; ``view`` must be ``"construction"``), its title saying why when it is not realized.

    Parameters
    ----------
    mechanism : str, Path or Mechanism
    path : str or Path
        Where it will be written (its suffix: ``.svg``, ``.png`` or ``.pdf``).
    view : {"construction", "build", "both"}

    Returns
    -------
    str or bytes
    """
    from compliance_synth.diagram import FORMATS, VIEWS, render  # matplotlib: only when a diagram is drawn

    fmt = FORMATS.get(Path(path).suffix.lower())
    if fmt is None:
        raise CsynthError(f"{path}: unknown diagram format {Path(path).suffix or '(no suffix)'!r}: "
                          "give a path ending in .svg, .png or .pdf")
    if view not in VIEWS:
        raise CsynthError(f"unknown diagram view {view!r}: give construction, build or both", "view")
    mech = as_any_mechanism(mechanism)
    if isinstance(mech, SpatialMechanism):  # one drawing: the 3-D view and the projections
        if view != "construction":
            raise CsynthError(f"{mech.source}: {one_drawing('--view', view)}")
        checked = verify_spatial(mech)
        status = None if checked["realized"] else {"epsilon": checked["epsilon"],
                                                   "note": "not realized: " + "; ".join(checked["reasons"])}
        return render(mech, fmt, view, status)
    report = report_of(mech)
    status = None if report.realized else {"epsilon": float(report.epsilon)}
    return render(mech, fmt, view, status)
