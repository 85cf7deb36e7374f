"""Mechanism files and diagrams from results, and writing files atomically.

The layer between the engine's results and the files users keep: the mechanism document (achieved
values and quality recomputed from the numbers as written), its diagram, and the atomic writes
every command and the public API use (``compliance_synth.write_mechanism`` / ``draw``).
"""
from __future__ import annotations

import math
import os
from pathlib import Path

from compliance_synth.errors import CsynthError

from .atomic import OutputError, same_file, write_atomically  # noqa: F401 (re-exported)

__all__ = ["mechanism_texts", "verify_mechanism", "verification_report_of", "stale_fields", "refit_mechanism", "write_mechanism", "draw",
           "diagram_of", "deviation_of", "deviation_verdict", "OutputError", "same_file", "write_atomically"]


def mechanism_texts(mech, svg=True, round_digits=3, view="construction", rounding=None):
    """A synthesized :class:`~compliance_synth.mechanism.Mechanism` as its file's text (achieved and
    quality computed from the numbers as written: the Mechanism holds exactly those floats), its
    diagram's SVG (or None; ``view`` as for ``diagram.render_svg``) and the verification report.  Raises NoMechanismError when the written
    numbers do not verify (a defect: synthesis judged them already).

    ``rounding``: for a rounded design (:func:`compliance_synth.rounding.round_mechanism`), ``{"positions":
    D, "values": N, "percent": P, "angle": A}``: it need not realize its target (ε is stated as it
    is), the file gets the ``deviation`` block of its achieved matrix as written with the verdict
    of ``--within P% --within-angle A`` (also the report's ``deviation``), and a diagram that is
    not realized says so.

    Parameters
    ----------
    mech : Mechanism
    svg : bool
        Whether to draw the diagram.
    round_digits : int
        Significant digits of the quality report's rounding check.
    view : {"construction", "build", "both"}
    rounding : dict or None

    Returns
    -------
    text : str
        The mechanism file.
    svg : str or None
    report : dict
        The verification report of the numbers written.

    Raises
    ------
    NoMechanismError
        The written numbers do not verify (and ``rounding`` is None).
    """
    from compliance_synth.errors import NoMechanismError
    from compliance_synth.quality import quality_of
    from compliance_synth.verification import report_dict, report_of
    from .document import mechanism_document, with_comments
    from .yaml_writer import dump_yaml

    typed = report_of(mech)
    report = report_dict(typed)
    if not report["realized"] and rounding is None:
        raise NoMechanismError("internal check failed: the written mechanism does not verify "
                               f"(ε = {report['epsilon']:.3e} > τ = {report['tolerance']:.3e})")
    quality = quality_of(mech, digits=round_digits)
    extra = {}
    if rounding is not None:
        positions = rounding.get("positions")
        extra["deviation"] = {"rounding": {"positions": None if positions is None else float(positions),
                                           "values": rounding.get("values")},
                              **deviation_of(mech, typed, rounding.get("percent", 1.0), rounding.get("angle"))}
    plain = mechanism_document(mech, report, quality, extra.get("deviation"))  # dump_yaml makes it plain data
    svg_text = None
    if svg:
        from compliance_synth.diagram import render_svg

        status = None if report["realized"] else {"epsilon": float(report["epsilon"])}
        if status is not None and rounding is not None and extra["deviation"]["within"]["holds"]:
            from compliance_synth.deviation import bound_text
            from compliance_synth.rounding import rounding_text

            # accepted as within its bound: the title says that, not "not realized"
            status["note"] = (f"rounded ({rounding_text(rounding.get('positions'), rounding.get('values'))}): within "
                              f"{bound_text(rounding.get('percent', 1.0), rounding.get('angle'))}")
        svg_text = render_svg(mech, view, status) if status else render_svg(mech, view)
    return (with_comments(dump_yaml(plain)), svg_text,
            {**report, "roles": (mech.construction or {}).get("roles"), **extra})


def deviation_of(mech, report, percent=1.0, angle=None):
    """The deviation block of a mechanism's verification report with its verdict ``within``, as
    plain data (:func:`deviation_verdict`): a rounded file's block.

    Parameters
    ----------
    mech : Mechanism
    report : VerificationReport
    percent : float
    angle : float or None
        As for :func:`deviation_verdict`.

    Returns
    -------
    dict or None
        The block with ``within``; None when the achieved matrix is not representable (values not
        finite).
    """
    block, within = deviation_verdict(mech, report, percent, angle)
    return None if block is None else {**block.as_dict(), "within": within.as_dict()}


def deviation_verdict(mech, report, percent=1.0, angle=None):
    """The deviation of a mechanism's verification report (its achieved matrix against the
    mechanism's target, in the target's form) and its verdict
    (:func:`compliance_synth.deviation.deviation_report`, :func:`~compliance_synth.deviation.judge`):
    the one computation behind a rounded file's block and ``verify --within``.  A mechanism with a
    negative value or attachments off their axes is never within.

    Parameters
    ----------
    mech : Mechanism
    report : VerificationReport
        Its verification report (the achieved matrix, components and attachments).
    percent : float
        ``--within``: the bound on the relative errors and the centre's shift over ℓ, in %.
    angle : float or None
        ``--within-angle``: the bound on the rotation of the principal directions, in degrees.

    Returns
    -------
    block : Deviation or None
        None when the achieved matrix is not representable (values not finite).
    within : Within
        Its verdict (:class:`compliance_synth.deviation.Within`; never within without a block,
        ``worst`` then None).
    """
    import numpy as np

    from dataclasses import replace

    from compliance_synth.deviation import Within, deviation_report, verdict

    if report.achieved_matrix is None:
        return None, Within(percent=float(percent), angle=None if angle is None else float(angle), holds=False,
                            worst=None)
    target = mech.target
    block = deviation_report(target, np.array(report.achieved_matrix, float), target.form)
    within = verdict(block.as_dict(), percent, angle)
    admissible = (all(c.status != "negative" for c in report.components)
                  and all(a["holds"] for a in report.attachments or []))
    return block, replace(within, holds=bool(within.holds and admissible))


def _as_mechanism(mechanism):
    """A :class:`~compliance_synth.mechanism.Mechanism` from itself or a mechanism file's path."""
    from compliance_synth.mechanism import Mechanism

    from .mechanism import load_mechanism

    if isinstance(mechanism, Mechanism):
        return mechanism
    if isinstance(mechanism, (str, os.PathLike)):
        return load_mechanism(mechanism)
    raise CsynthError(f"expected a mechanism file's path or a loaded mechanism, got {type(mechanism).__name__}",
                      "mechanism")


def verify_mechanism(mechanism, tol=None, round_digits=3, within=None) -> dict:
    """Judge a mechanism against its target, from its numbers as written (``csynth verify``).

    Parameters
    ----------
    mechanism : path or Mechanism
        A mechanism file, or a Mechanism (one read by :func:`compliance_synth.load_mechanism`, or
        synthesized).
    tol : float, optional
        Tolerance on ε instead of the file's τ.
    round_digits : int
        Significant digits of the quality block's rounding check.
    within : (percent, angle or None), optional
        A physical tolerance (``verify --within``): the report gains ``deviation``
        (:func:`deviation_verdict`) and ``within`` (its verdict).

    Returns
    -------
    dict
        The report ``csynth verify --json`` prints (``docs/verify-json.md``): ``realized``,
        ``epsilon``, ``tolerance``, ``components``, the diagnosis, ``quality`` ... as plain data
        (:func:`~compliance_synth.verification.report_dict` of :func:`verification_report_of`;
        a number that is not finite stays a float here, where the JSON has null).

    Raises
    ------
    CsynthError
        The file cannot be read or is invalid (exit 2 on the command line).

    Examples
    --------
    >>> import compliance_synth as cs
    >>> report = cs.verify("docs/paper-serial.mechanism.yaml")
    >>> report["realized"], report["epsilon"] <= report["tolerance"]
    (True, True)
    """
    from compliance_synth.verification import report_dict

    return report_dict(verification_report_of(mechanism, tol, round_digits, within))


def verification_report_of(mechanism, tol=None, round_digits=3, within=None):
    """:func:`verify_mechanism` as a typed value: the engine's report with what the file layer
    judges (conflicts, stale fields, the deviation with ``within``, quality).

    Parameters
    ----------
    mechanism, tol, round_digits, within
        As for :func:`verify_mechanism`.

    Returns
    -------
    VerificationReport
        ``file``, ``units`` and ``refit`` ABSENT (the command line adds them).

    Raises
    ------
    CsynthError
        The file cannot be read or is invalid, or ``tol`` is not finite and positive.
    """
    from dataclasses import replace

    import numpy as np

    from compliance_synth.verification import report_of

    mech = _as_mechanism(mechanism)
    if tol is not None and not (isinstance(tol, (int, float)) and math.isfinite(tol) and tol > 0):
        raise CsynthError("--tol must be a finite positive number", "tol")
    report = report_of(mech, tol=tol, units=mech.units)  # its target validated when the file was read
    extra = {"conflicts": _conflicts_of(mech)}
    stale = stale_fields(mech)
    if stale:  # only then: the report of a file whose derived fields agree stays as it was
        extra["stale"] = stale
    if within is not None:  # ``verify --within P% --within-angle A``: the deviation and its verdict
        extra["deviation"], extra["within"] = deviation_verdict(mech, report, *within)
    values = np.array([c.value for c in report.components])
    extra["quality"] = None
    if np.all(np.isfinite(values)):
        # defined for any finite values; value_ratio (largest over smallest) only when all are > 0,
        # quality_report sets it to null otherwise
        from compliance_synth.quality import mechanism_quality

        try:
            extra["quality"] = mechanism_quality(mech, values, round_digits)
        except (ArithmeticError, ValueError):  # e.g. a component 1e300 away: the sums overflow
            extra["quality"] = None
    return replace(report, **extra)


# How far a recorded derived field may lie from the matrix's before it is stale: relative to the
# field (ℓ, κ) or to ℓ (the centre); far above the last bits in which csynth versions may differ.
STALE_TOLERANCE = 1e-9


def stale_fields(mech):
    """The derived target fields a mechanism file records (``target.centre``,
    ``characteristic_length``, ``kappa``) that differ from what its matrix gives: information only,
    the verdict is the matrix's (``csynth verify`` warns of each).

    Parameters
    ----------
    mech : Mechanism
        As read (:func:`~compliance_synth.schemas.mechanism.load_mechanism`: ``extra["target"]`` holds
        the recorded fields).

    Returns
    -------
    list of dict
        Per stale field, in file order: ``field`` (its key), ``file`` (the value recorded),
        ``matrix`` (the value the matrix gives) and ``text`` (``stale centre: file says (1.3,
        -1.14), the matrix gives (1.21, -1.14)``).  Empty when every recorded field agrees (to
        :data:`STALE_TOLERANCE`) or none is recorded.
    """
    import numpy as np

    recorded, target = mech.extra.get("target", {}), mech.target
    ell = float(target.ell)
    stale = []
    if recorded.get("centre") is not None:
        given, derived = [float(c) for c in recorded["centre"]], [float(c) for c in target.centre]
        if not float(np.hypot(given[0] - derived[0], given[1] - derived[1])) <= STALE_TOLERANCE * ell:
            stale.append(_stale("centre", "centre", given, derived))
    for field, name, derived in (("characteristic_length", "ℓ (characteristic_length)", ell),
                                 ("kappa", "κ (kappa)", float(target.kappa))):
        given = recorded.get(field)
        if given is not None and not abs(float(given) - derived) <= STALE_TOLERANCE * abs(derived):
            stale.append(_stale(field, name, float(given), derived))
    return stale


def _stale(field, name, given, derived):
    """One entry of :func:`stale_fields`."""
    show = (lambda v: f"({v[0]:.6g}, {v[1]:.6g})") if isinstance(given, list) else (lambda v: f"{v:.6g}")
    return {"field": field, "file": given, "matrix": derived,
            "text": f"stale {name}: file says {show(given)}, the matrix gives {show(derived)}"}


def _conflicts_of(mech):
    """The report's ``conflicts``: each of :func:`compliance_synth.conflicts.mechanism_conflicts` as
    plain data (``what``, ``components``, ``distance`` and ``distance_ell`` or ``point``, ``text``)."""
    from compliance_synth.conflicts import mechanism_conflicts

    found, texts, clearance = mechanism_conflicts(mech)
    ell = mech.ell
    return [{"what": c.what, "components": list(c.components), "how": c.how,
             "distance": c.distance, "distance_ell": None if c.distance is None else c.distance / ell,
             "point": None if c.point is None else list(c.point), "clearance": clearance, "text": t}
            for c, t in zip(found, texts)]


def refit_mechanism(mechanism, which, round_digits=3):
    """A mechanism file refit (``csynth verify --refit``): ``which`` ``"values"`` recomputes the
    values for the geometry as written; a component's name (``"J3"``, ``"S2"``) first moves that
    component back by its suspect displacement (the move that, the values held as written, best
    explains the error: :func:`compliance_synth.verification.suspects.realizing_row`), then
    recomputes the values.  Values: the non-negative least-squares ones in the target's whitened
    frame (:func:`~compliance_synth.achieved.refit_values`).  A moved spring's
    attachments are projected onto its new axis; a moved component drops the file's construction
    record (it belonged to the old geometry), a values refit keeps it.  The text is built as
    synthesis builds it (:class:`~compliance_synth.mechanism.Mechanism`, :func:`mechanism_texts`):
    ``achieved`` and ``quality`` recomputed from the numbers written.

    Parameters
    ----------
    mechanism : path or Mechanism
    which : "values" or a component's name
    round_digits : int

    Returns
    -------
    text : str
        The refit mechanism file.
    report : dict
        Its verification report (realized).
    moved : dict or None
        For a component: ``name``, ``displacement`` (written minus refit, length units; a
        spring's normal shift at its written point), ``rotation`` (spring, degrees; else None).

    Raises
    ------
    CsynthError
        Exit 2: ``which`` names no component.  NoMechanismError (exit 3): no admissible refit
        (the values found do not realize the target, a value would be negative, no values in
        the file to hold while moving a component, or the move cannot be fitted).
    """
    import numpy as np

    from compliance_synth.errors import NoMechanismError
    from compliance_synth.achieved import refit_values

    mech = _as_mechanism(mechanism)
    kind = mech.kind
    target = mech.target
    geometry = np.array(mech.geometry, float)
    names = list(mech.names)
    attachments = _attachment_arrays(mech)
    moved, construction = None, None
    if which == "values":  # the record kept, without its null entries
        construction = None if mech.construction is None else {
            k: v for k, v in mech.construction.items() if v is not None}
    elif which in names:
        geometry, attachments, moved = _move_back(kind, mech, target, geometry, attachments, names.index(which))
    else:
        raise CsynthError(f"--refit {which}: expected `values` or a component of this file "
                          f"({', '.join(names)})", "refit")
    with np.errstate(all="ignore"):
        values = refit_values(kind, target, geometry)
    if not np.all(np.isfinite(values)):
        raise NoMechanismError(f"--refit {which}: no values can be computed for this geometry (degenerate)")
    if attachments is not None and all(a is not None for a in attachments):
        attachments = np.array(attachments, float)
    refit = _refit_of(mech, target, geometry, values, attachments, construction)
    try:
        text, _, report = mechanism_texts(refit, svg=False, round_digits=round_digits)
    except NoMechanismError:
        raise _no_refit(which, refit, moved) from None
    return text, report, moved


def _attachment_arrays(mech):
    """The springs' attachment points as arrays (None each where a spring has none), or None for a
    chain or when no spring has any."""
    import numpy as np

    attachments = mech.attachment_list()
    if attachments is None or not any(attachments):
        return None
    return [None if a is None else np.array(a, float) for a in attachments]


def _refit_of(mech, target, geometry, values, attachments, construction):
    """The refit :class:`~compliance_synth.mechanism.Mechanism`: the file's fixed flags, warnings,
    units and settings as read, with its conflicts judged again (those of the file's geometry
    replaced by those of the refit's)."""
    from compliance_synth.conflicts import mechanism_conflicts, with_conflict_warnings
    from compliance_synth.mechanism import Mechanism
    from compliance_synth.options import SynthesisOptions

    written = mech.settings  # the file's fixed flags, warnings and units, as read
    clearance = written.min_clearance if written is not None else None
    seed = written.seed if written is not None else None
    settings = (SynthesisOptions(mech.kind, seed=seed, components=len(geometry), min_clearance=clearance)
                if seed is not None else None)
    units = None if mech.units is None else {"length": mech.units["length"], "force": mech.units["force"]}
    refit = Mechanism.of(mech.mechanism, target, geometry, values, fixed=mech.fixed, attachments=attachments,
                         construction=construction, warnings=mech.warnings, settings=settings, units=units)
    return with_conflict_warnings(refit, clearance, mechanism_conflicts(mech)[1])


def _move_back(kind, mech, target, geometry, attachments, j):
    """Component ``j`` moved back by its suspect displacement, the values held as written: the new
    geometry, attachments (a moved spring's projected onto its new axis) and what moved."""
    import numpy as np

    from compliance_synth.errors import NoMechanismError
    from compliance_synth.achieved import whitened_frame, written_elements
    from compliance_synth.verification.suspects import on_axis, realizing_row

    which = kind.names_of(len(geometry))[j]
    if mech.values is None:
        raise NoMechanismError(f"--refit {which}: the file has no values to hold while {which} is moved back "
                               "(--refit values computes them for the geometry as written)")
    with np.errstate(all="ignore"):
        frame = whitened_frame(kind, target.as_given, target.form, written_elements(mech.mechanism, geometry), target)
        found = realizing_row(kind, frame, geometry, frame.to_unit(mech.values), j)
    if found is None:
        raise NoMechanismError(f"--refit {which}: no move of {which} can be fitted (its value is 0 or it "
                               "lies numerically at infinity)")
    row, disp, rotation = found
    geometry = geometry.copy()
    geometry[j] = row
    if attachments is not None and attachments[j] is not None:
        attachments[j] = on_axis(row, attachments[j])
    return geometry, attachments, {"name": which, "displacement": [float(disp[0]), float(disp[1])],
                                   "rotation": rotation}


def _no_refit(which, refit, moved):
    """The exit-3 error of a refit that does not realize, saying why (ε, or the diagnosis)."""
    from compliance_synth.errors import NoMechanismError
    from compliance_synth.verification import verify_of

    check = verify_of(refit)
    eps = check["epsilon"]
    if eps > check["tolerance"]:
        return NoMechanismError(f"--refit {which}: no admissible refit: the values refit "
                                f"{'after moving ' + which + ' back ' if moved else ''}give ε = {eps:.3e} > "
                                f"τ = {check['tolerance']:.3e}")
    return NoMechanismError(f"--refit {which}: no admissible refit (ε = {eps:.3e} ≤ τ, but: "
                            + "; ".join(check["diagnosis"][:2]) + ")")


def write_mechanism(result, path, *, units=None, svg=None) -> None:
    """Write a single synthesis result as a mechanism file (and optionally its diagram), as
    ``csynth serial|parallel`` writes them: achieved values recomputed from the written numbers,
    the file verified before it is written, atomically.

    Parameters
    ----------
    result : the result of ``synthesize_serial`` / ``synthesize_parallel`` for one target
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
    from compliance_synth.mechanism import from_synthesis
    from compliance_synth.options import SynthesisOptions

    from .spec import Units

    from compliance_synth.synthesis import Synthesis

    if not isinstance(result, Synthesis):
        raise CsynthError("expected the result of one synthesize_serial / synthesize_parallel call "
                          "(a stack: write each element's .take(i))", "result")
    if units is not None:
        try:
            units = Units.model_validate(units).model_dump()
        except ValueError as exc:
            raise CsynthError(f"expected {{length: ..., force: ...}}: {exc}".splitlines()[0], "units") from None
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
    mechanism : path or Mechanism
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
    title.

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
    from compliance_synth.diagram import FORMATS, VIEWS, render
    from compliance_synth.verification import report_of

    fmt = FORMATS.get(Path(path).suffix.lower())
    if fmt is None:
        raise CsynthError(f"{path}: unknown diagram format {Path(path).suffix or '(no suffix)'!r}: "
                          "give a path ending in .svg, .png or .pdf")
    if view not in VIEWS:
        raise CsynthError(f"unknown diagram view {view!r}: give construction, build or both", "view")
    mech = _as_mechanism(mechanism)
    report = report_of(mech)
    status = None if report.realized else {"epsilon": float(report.epsilon)}
    return render(mech, fmt, view, status)

