"""Spatial mechanism files without synthesis (docs/formats.md, "Spatial mechanism files"): the O1
construction (``compliance_synth.spatial.lines.line_elements``) of a trace-zero 6×6 target written
as a file, line and torsional springs (parallel) or revolute and prismatic joints (serial, the
dual), or O3's with j screw springs (helical joints) among six (``lines.screw_elements``).
Synthesis proper (choices among realizations, fixed elements, objectives) is not here.
"""
from __future__ import annotations

import numpy as np

from compliance_synth.errors import CsynthError, NoMechanismError, SpecError
from compliance_synth.schemas.behaviour_spec import load_behaviour
from compliance_synth.schemas.atomic import write_atomically
from compliance_synth.schemas.yaml_writer import dump_yaml
from compliance_synth.spatial.lines import line_elements, screw_elements
from compliance_synth.spatial.result6 import default_attachments
from compliance_synth.spatial.target6 import target6

__all__ = ["spatial_document", "elements_document", "write_spatial_mechanism", "write_spec_mechanism", "one_drawing"]


def one_drawing(option, view):
    """The message for ``--view`` / ``--svg-view`` other than construction on a spatial mechanism."""
    return (f"{option} {view}: a spatial mechanism has one drawing (the 3-D view, the projections and the "
            f"table of numbers): leave {option} out")


def _floats(v):
    return [float(x) for x in v]


def spatial_document(matrix, form, mechanism, units=None, rank=None, attachments=True, screws=0) -> dict:
    """The spatial mechanism document (plain data, as ``dump_yaml`` writes it) of the O1 construction
    on a 6×6 target.

    Parameters
    ----------
    matrix : (6, 6) array_like
        The target as given (written to ``target`` as is).
    form : "compliance" or "stiffness"
    mechanism : "parallel" (springs) or "serial" (joints)
    units : dict, optional
        ``{length, force}``.
    rank : int, optional
        A declared rank (the mechanism's own form only).
    attachments : bool
        Give each line or screw spring attachment points ℓ₆/2 either side of its point (positive
        definite targets).
    screws : int or None
        0: line elements only (O1; the target must be trace-zero); j ≥ 1: six elements of which j
        are screw springs (helical joints; ``lines.screw_elements``, positive definite targets);
        None: j* of O3.

    Raises
    ------
    SpecError
        The target is invalid or not realizable by line elements on that side (O1).
    """
    if mechanism not in ("serial", "parallel"):
        raise CsynthError(f"mechanism must be serial or parallel, got {mechanism!r}", "mechanism")
    M = np.asarray(matrix, float)
    target = target6(M, form, rank)
    if screws == 0:
        elements, _ = line_elements(target, mechanism)
    else:
        elements = screw_elements(target, mechanism, screws)
    return elements_document(M, form, mechanism, target, elements, units, rank, attachments)


def elements_document(matrix, form, mechanism, target, elements, units=None, rank=None, attachments=True,
                      names=None, fixed=None) -> dict:
    """The spatial mechanism document of ``elements`` (lines.Element6) realizing ``target`` (the
    validated ``matrix``, written as given): S1.. / J1.. (or ``names``), attachment points ℓ₆/2
    either side of each line or screw spring's point when ``attachments`` is true (positive
    definite) — or, a sequence, each spring's pair as given (None: none; a refit keeps the file's) —
    ``fixed: true`` on the slots (0-based) in ``fixed``."""
    doc = {"space": "spatial", "mechanism": mechanism}
    if units:
        doc["units"] = dict(units)
    doc["target"] = {form: [_floats(row) for row in np.asarray(matrix, float)]}
    if rank is not None:
        doc["target"]["rank"] = int(rank)
    if isinstance(attachments, (list, tuple)):
        pairs = attachments
    else:  # ℓ₆/2 either side of each line or screw spring's point (positive definite targets)
        pairs = default_attachments(target, mechanism, elements) if attachments else None
    items = []
    prefix = "S" if mechanism == "parallel" else "J"
    for k, e in enumerate(elements, start=1):
        item = {"name": names[k - 1] if names else f"{prefix}{k}", "type": e.kind}
        if fixed and k - 1 in fixed:
            item["fixed"] = True
        if e.point is not None:
            item["point"] = _floats(e.point)
        if mechanism == "parallel":
            item["direction"] = _floats(e.axis)
            if e.kind == "screw":
                item["pitch"] = float(e.pitch)
            item["stiffness"] = float(e.value)
            if pairs is not None and pairs[k - 1] is not None:
                item["attachments"] = [_floats(p) for p in pairs[k - 1]]
        else:
            item["axis"] = _floats(e.axis)
            if e.kind == "helical":
                item["pitch"] = float(e.pitch)
            item["compliance"] = float(e.value)
        items.append(item)
    doc["springs" if mechanism == "parallel" else "joints"] = items
    return doc


def write_spatial_mechanism(path, matrix, form, mechanism, units=None, rank=None, attachments=True,
                            screws=0) -> dict:
    """Write :func:`spatial_document` to ``path`` (atomically) and return the document."""
    doc = spatial_document(matrix, form, mechanism, units, rank, attachments, screws)
    write_atomically({path: dump_yaml(doc)})
    return doc


def write_spec_mechanism(spec_path, out) -> dict:
    """``csynth classify SPEC --write-mechanism OUT``: the 6×6 spec's construction written to ``out``
    — springs for a stiffness, joints for a compliance; line elements when they realize it, else
    O3's j* screw elements among six (:func:`spatial_document` with ``screws=None``).

    Raises
    ------
    SchemaError, SpecError
        An unreadable, invalid or 3×3 spec (exit 2).
    NoMechanismError
        A target of a declared rank that line elements do not realize (exit 3).
    """
    spec = load_behaviour(spec_path)
    if spec.size != 6:
        raise CsynthError(f"{spec.source}: --write-mechanism: a 6×6 spec only (this one is 3×3: `csynth serial` or "
                          "`csynth parallel` synthesizes planar mechanisms)")
    mechanism = "parallel" if spec.form == "stiffness" else "serial"
    try:
        return write_spatial_mechanism(out, spec.matrix, spec.form, mechanism, spec.units, spec.rank, screws=None)
    except SpecError as exc:
        raise NoMechanismError(f"{spec.source}: --write-mechanism: {exc.args[0]}") from None
