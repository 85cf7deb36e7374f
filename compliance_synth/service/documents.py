"""A mechanism's file text: its document (achieved values and quality recomputed from the numbers as
written), its diagram and its verification report -- what synthesis, refit and rounding write.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, replace

import numpy as np

from compliance_synth.behaviour.deviation import Within, bound_text, deviation_report, verdict
from compliance_synth.design.mechanism import Mechanism
from compliance_synth.design.quality import quality_of
from compliance_synth.errors import CsynthError, NoMechanismError
from compliance_synth.schemas.document import RANKED_COMMENTS, mechanism_document, with_comments
from compliance_synth.schemas.yaml_writer import dump_yaml
from compliance_synth.spatial.mechanism6 import SpatialMechanism
from compliance_synth.spatial.result6 import SpatialResult
from compliance_synth.verification import report_dict, report_of

__all__ = ["WrittenReport", "mechanism_texts", "deviation_of", "deviation_verdict", "as_mechanism",
           "as_any_mechanism"]


@dataclass(frozen=True)
class WrittenReport:
    """What :func:`mechanism_texts` judged of the numbers it wrote.

    Attributes
    ----------
    verification : VerificationReport
        The mechanism as written, judged against its target.
    roles : dict or None
        The construction's paper roles by component (the file's ``construction.roles``).
    deviation : dict or None
        A rounded design's ``deviation`` block as the file holds it (``rounding``, the deviation,
        ``within``); None when the design is not rounded.
    """

    verification: object
    roles: dict | None
    deviation: dict | None


def mechanism_texts(mech, svg=True, round_digits=3, view="construction", rounding=None):
    """A synthesized :class:`~compliance_synth.design.mechanism.Mechanism` as its file's text (achieved and
    quality computed from the numbers as written: the Mechanism holds exactly those floats), its
    diagram's SVG (or None; ``view`` as for ``diagram.render_svg``) and the verification report.  Raises NoMechanismError when the written
    numbers do not verify (a defect: synthesis judged them already).

    ``rounding``: for a rounded design (:func:`compliance_synth.design.rounding.round_mechanism`), ``{"positions":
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
    report : WrittenReport
        The verification of the numbers written.

    Raises
    ------
    NoMechanismError
        The written numbers do not verify (and ``rounding`` is None).
    """

    typed = report_of(mech)
    report = report_dict(typed)
    if not report["realized"] and rounding is None:
        raise NoMechanismError("internal check failed: the written mechanism does not verify "
                               f"(ε = {report['epsilon']:.3e} > τ = {report['tolerance']:.3e})")
    quality = quality_of(mech, digits=round_digits) if mech.rank == 3 else None  # measured in ℓ
    extra = {}
    if rounding is not None:
        positions = rounding.get("positions")
        steps = {"positions": None if positions is None else float(positions), "values": rounding.get("values")}
        if rounding.get("directions") is not None:  # a prismatic joint's angle step (absent: not given)
            steps["directions"] = float(rounding["directions"])
        extra["deviation"] = {"rounding": steps,
                              **deviation_of(mech, typed, rounding.get("percent", 1.0), rounding.get("angle"))}
    plain = mechanism_document(mech, report, quality, extra.get("deviation"))  # dump_yaml makes it plain data
    svg_text = None
    if svg:
        from compliance_synth.diagram import render_svg  # matplotlib: only when a diagram is drawn

        status = None if report["realized"] else {"epsilon": float(report["epsilon"])}
        if status is not None and rounding is not None and extra["deviation"]["within"]["holds"]:
            from compliance_synth.design.rounding import rounding_words  # a rounded design only

            # accepted as within its bound: the title says that, not "not realized"
            status["note"] = (f"rounded ({rounding_words(rounding)}): within "
                              f"{bound_text(rounding.get('percent', 1.0), rounding.get('angle'))}")
        svg_text = render_svg(mech, view, status) if status else render_svg(mech, view)
    return (with_comments(dump_yaml(plain), RANKED_COMMENTS if mech.rank < 3 else None), svg_text,
            WrittenReport(typed, (mech.construction or {}).get("roles"), extra.get("deviation")))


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
    (:func:`compliance_synth.behaviour.deviation.deviation_report`, :func:`~compliance_synth.behaviour.deviation.judge`):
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
        Its verdict (:class:`compliance_synth.behaviour.deviation.Within`; never within without a block,
        ``worst`` then None).
    """

    if report.achieved_matrix is None:
        return None, Within(percent=float(percent), angle=None if angle is None else float(angle), holds=False,
                            worst=None)
    target = mech.target
    block = deviation_report(target, np.array(report.achieved_matrix, float), target.form)
    within = verdict(block.as_dict(), percent, angle)
    admissible = (all(c.status != "negative" for c in report.components)
                  and all(a.holds for a in report.attachments or []))
    return block, replace(within, holds=bool(within.holds and admissible))


def as_any_mechanism(mechanism):
    """A planar Mechanism or a SpatialMechanism: itself, a 6×6 API result's, or a (planar or spatial)
    mechanism file's, read."""
    if isinstance(mechanism, (str, os.PathLike)):
        # the file models (pydantic) only when a path is given, as as_mechanism
        from compliance_synth.schemas.mechanism import load_any_mechanism

        return load_any_mechanism(mechanism)
    if isinstance(mechanism, SpatialResult):  # a 6×6 design of the API
        return mechanism.mechanism
    if isinstance(mechanism, SpatialMechanism):
        return mechanism
    return as_mechanism(mechanism)


def as_mechanism(mechanism):
    """A :class:`~compliance_synth.design.mechanism.Mechanism` from itself or a mechanism file's path."""
    if isinstance(mechanism, Mechanism):
        return mechanism
    if isinstance(mechanism, (str, os.PathLike)):
        # the file models (pydantic) only when a path is given: synthesis never reads a file
        from compliance_synth.schemas.mechanism import load_mechanism

        return load_mechanism(mechanism)
    raise CsynthError(f"expected a mechanism file's path or a loaded mechanism, got {type(mechanism).__name__}",
                      "mechanism")
