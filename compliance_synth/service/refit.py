"""``csynth verify --refit``: a mechanism file's values refit for its geometry, or one component moved
back by its suspect displacement first; a spatial file's values refit for its geometry
(:func:`refit_spatial`).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from compliance_synth.behaviour.achieved import refit_values, whitened_frame, written_elements
from compliance_synth.design.conflicts import mechanism_conflicts, with_conflict_warnings
from compliance_synth.design.mechanism import Mechanism
from compliance_synth.design.options import SynthesisOptions
from compliance_synth.errors import CsynthError, NoMechanismError
from compliance_synth.schemas.spatial_mechanism import validate_spatial_mechanism
from compliance_synth.schemas.yaml_loader import load_yaml_bytes
from compliance_synth.schemas.yaml_writer import dump_yaml
from compliance_synth.spatial.lines import refit_values6
from compliance_synth.verification import verify_of
from compliance_synth.verification.report import RefitMove
from compliance_synth.verification.suspects import on_axis, realizing_row

from .documents import as_mechanism, mechanism_texts
from .spatial_files import elements_document
from .verify6 import verify_spatial

__all__ = ["refit_mechanism", "refit_spatial"]


def refit_spatial(mech, which, source=None):
    """A spatial mechanism file refit (``csynth verify SPATIAL --refit values``): its values
    recomputed for its geometry as written — the non-negative least-squares values in the target's
    whitened frame (:func:`compliance_synth.spatial.lines.refit_values6`), everything else as read
    (names, types, points, axes, pitches, attachments, ``fixed`` marks, units and the target, as
    written) — built as synthesis builds a spatial file
    (:func:`~compliance_synth.service.spatial_files.elements_document`), read back and verified at
    the file's own τ before it is returned.

    Parameters
    ----------
    mech : SpatialMechanism
        As read (``schemas.mechanism.load_any_mechanism``).
    which : str
        ``"values"``; a component's name (moving it back) is planar only so far.
    source : str, optional
        The name the refit file is verified under (default: the mechanism's source).

    Returns
    -------
    text : str
        The refit spatial mechanism file.
    report : dict
        Its :func:`~compliance_synth.service.verify6.verify_spatial` report (realized).

    Raises
    ------
    CsynthError
        Exit 2: ``which`` is not ``values``.  NoMechanismError (exit 3): no values can be computed
        for this geometry, or the refit does not realize the target (ε > τ, or the reach or the
        attachments as written fail).
    """
    if which != "values":
        raise CsynthError(f"--refit {which}: a spatial file is refit by its values only (--refit values); moving "
                          "one element back is for planar files so far", "refit")
    target = mech.target
    with np.errstate(all="ignore"):
        values = refit_values6(target, mech.elements, mech.mechanism)
    if not np.all(np.isfinite(values)):
        raise NoMechanismError("--refit values: no values can be computed for this geometry (an element has no "
                               "part in the target's range, or its screw leaves the float range)")
    directions = mech.directions or tuple(e.axis for e in mech.elements)  # the axes as written, not made unit again
    elements = [replace(e, value=float(v), axis=d) for e, v, d in zip(mech.elements, values, directions)]
    doc = elements_document(mech.written, target.form, mech.mechanism, target, elements, mech.units,
                            target.rank if target.rank < 6 else None, attachments=list(mech.attachments),
                            names=list(mech.names), fixed=set(mech.fixed))
    text = dump_yaml(doc)
    name = mech.source if source is None else str(source)
    report = verify_spatial(validate_spatial_mechanism(load_yaml_bytes(text.encode("utf-8")), name))
    if not report["realized"]:
        eps, tau = report["epsilon"], report["tolerance"]
        if not eps <= tau:
            why = f"the values refit give ε = {eps:.3e} > τ = {tau:.3e}"
        else:
            why = f"ε = {eps:.3e} ≤ τ, but: {'; '.join(report['reasons'])}"
        raise NoMechanismError(f"--refit values: no admissible refit: {why}")
    return text, report


def refit_mechanism(mechanism, which, round_digits=3):
    """A mechanism file refit (``csynth verify --refit``): ``which`` ``"values"`` recomputes the
    values for the geometry as written; a component's name (``"J3"``, ``"S2"``) first moves that
    component back by its suspect displacement (the move that, the values held as written, best
    explains the error: :func:`compliance_synth.verification.suspects.realizing_row`), then
    recomputes the values.  Values: the non-negative least-squares ones in the target's whitened
    frame (:func:`~compliance_synth.behaviour.achieved.refit_values`).  A moved spring's
    attachments are projected onto its new axis; a moved component drops the file's construction
    record (it belonged to the old geometry), a values refit keeps it.  The text is built as
    synthesis builds it (:class:`~compliance_synth.design.mechanism.Mechanism`, :func:`mechanism_texts`):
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
    report : VerificationReport
        Its verification (realized).
    moved : RefitMove or None
        For a component: ``name``, ``displacement`` (written minus refit, length units; a
        spring's normal shift at its written point), ``rotation`` (spring, degrees; else None).

    Raises
    ------
    CsynthError
        Exit 2: ``which`` names no component.  NoMechanismError (exit 3): no admissible refit
        (the values found do not realize the target, a value would be negative, no values in
        the file to hold while moving a component, or the move cannot be fitted).
    """


    mech = as_mechanism(mechanism)
    if mech.rank < 3:  # the refit works in the whitened frame of a positive definite target
        raise CsynthError(f"--refit is not supported for a target of rank {mech.rank} (its values are fitted in the "
                          "whitened frame of a positive definite target)", "refit")
    kind = mech.kind
    target = mech.target
    geometry = np.array(mech.geometry, float)
    names = list(mech.names)
    attachments = _attachment_arrays(mech)
    moved, construction = None, None
    if which == "values":  # the record kept, without its null entries
        construction = None if mech.construction is None else {
            k: v for k, v in mech.construction.items() if v is not None}
    elif which in names and mech.typed:  # suspects are of finite components only (docs/verify-json.md)
        raise NoMechanismError(f"--refit {which}: no admissible refit: a mechanism with a prismatic joint or a "
                               f"torsional spring has no single-change suspects (refit `values` only)")
    elif which in names:
        geometry, attachments, moved = _move_back(kind, mech, target, geometry, attachments, names.index(which))
    else:
        raise CsynthError(f"--refit {which}: expected `values` or a component of this file "
                          f"({', '.join(names)})", "refit")
    with np.errstate(all="ignore"):
        values = refit_values(kind, target, geometry, mech.types if mech.typed else None)
    if not np.all(np.isfinite(values)):
        raise NoMechanismError(f"--refit {which}: no values can be computed for this geometry (degenerate)")
    if attachments is not None and all(a is not None for a in attachments):
        attachments = np.array(attachments, float)
    refit = _refit_of(mech, target, geometry, values, attachments, construction)
    try:
        text, _, report = mechanism_texts(refit, svg=False, round_digits=round_digits)
    except NoMechanismError:
        raise _no_refit(which, refit, moved) from None
    return text, report.verification, moved


def _attachment_arrays(mech):
    """The springs' attachment points as arrays (None each where a spring has none), or None for a
    chain or when no spring has any."""

    attachments = mech.attachment_list()
    if attachments is None or not any(attachments):
        return None
    return [None if a is None else np.array(a, float) for a in attachments]


def _refit_of(mech, target, geometry, values, attachments, construction):
    """The refit :class:`~compliance_synth.design.mechanism.Mechanism`: the file's fixed flags, warnings,
    units and settings as read, with its conflicts judged again (those of the file's geometry
    replaced by those of the refit's)."""

    written = mech.settings  # the file's fixed flags, warnings and units, as read
    clearance = written.min_clearance if written is not None else None
    seed = written.seed if written is not None else None
    settings = (SynthesisOptions(mech.kind, seed=seed, components=len(geometry), min_clearance=clearance)
                if seed is not None else None)
    units = None if mech.units is None else {"length": mech.units["length"], "force": mech.units["force"]}
    typed = {}
    if mech.typed:  # the types and the drawing positions as read
        typed = {"types": mech.types, "drawn": [getattr(c, "position", None) if c.type == "prismatic" else
                                                getattr(c, "point", None) for c in mech.components]}
    refit = Mechanism.of(mech.mechanism, target, geometry, values, fixed=mech.fixed, attachments=attachments,
                         construction=construction, warnings=mech.warnings, settings=settings, units=units, **typed)
    return with_conflict_warnings(refit, clearance, mechanism_conflicts(mech)[1])


def _move_back(kind, mech, target, geometry, attachments, j):
    """Component ``j`` moved back by its suspect displacement, the values held as written: the new
    geometry, attachments (a moved spring's projected onto its new axis) and what moved."""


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
    return geometry, attachments, RefitMove(which, [float(disp[0]), float(disp[1])], rotation)


def _no_refit(which, refit, moved):
    """The exit-3 error of a refit that does not realize, saying why (ε, or the diagnosis)."""

    check = verify_of(refit)
    eps = check["epsilon"]
    if eps > check["tolerance"]:
        return NoMechanismError(f"--refit {which}: no admissible refit: the values refit "
                                f"{'after moving ' + which + ' back ' if moved else ''}give ε = {eps:.3e} > "
                                f"τ = {check['tolerance']:.3e}")
    return NoMechanismError(f"--refit {which}: no admissible refit (ε = {eps:.3e} ≤ τ, but: "
                            + "; ".join(check["diagnosis"][:2]) + ")")
