"""The mechanism file's document as written (docs/formats.md, "Mechanism file"): plain data from a
synthesized :class:`~compliance_synth.design.mechanism.Mechanism`.

No pydantic here: writing a file needs none of the models that read one
(:mod:`compliance_synth.schemas.mechanism`), so ``csynth serial`` does not create them.
"""
from __future__ import annotations

from compliance_synth import __version__
from compliance_synth.behaviour.duality import KINDS
from compliance_synth.design.attachments import least_spring_length

from .spec import SETTINGS_AS_GIVEN

__all__ = ["mechanism_document", "target_record", "verification_summary", "value_units", "settings_block", "with_comments",
           "COMMENTS", "RANKED_COMMENTS", "TYPED_FORMAT"]


def mechanism_document(mech, verification: dict, quality: dict | None = None, deviation: dict | None = None) -> dict:
    """The mechanism file of a :class:`~compliance_synth.design.mechanism.Mechanism` as plain data, in
    the order of docs/formats.md.

    ``verification`` is :func:`compliance_synth.verification.verify` run on the mechanism's numbers
    (exactly those written here), so ``achieved`` is recomputed from the file's own content.  The
    target's centre, ℓ and κ, the value unit, the settings and csynth's version are recorded for the
    reader; they are information (verify computes them again).  ``deviation``: a rounded design's
    deviation block (:func:`compliance_synth.behaviour.deviation.deviation`), written after ``achieved``.

    Parameters
    ----------
    mech : Mechanism
    verification : dict
        The verifier's report on its numbers.
    quality : dict or None
        :func:`compliance_synth.design.quality.quality_report` of them.
    deviation : dict or None

    Returns
    -------
    dict
        Keys in the file's order: ``mechanism``, ``units``, ``target``, ``joints`` / ``springs``,
        ``achieved``, ``deviation``, ``quality``, ``construction``, ``seed``, ``settings``,
        ``written_by``.
    """
    doc = {"mechanism": mech.mechanism}
    if mech.typed or mech.rank < 3:  # a version key only where a component is at infinity, or a rank
        doc["format"] = TYPED_FORMAT
    if mech.units is not None:
        doc["units"] = value_units(mech.mechanism, mech.units, mech.types if mech.typed else None)
    doc["target"] = target_record(mech.target)
    doc[mech.kind.components] = [_ITEMS[c.type](c) for c in mech.components]
    doc["achieved"] = verification_summary(verification, mech.warnings)
    if deviation is not None:
        doc["deviation"] = deviation
    if quality is not None:
        doc["quality"] = quality
    if mech.construction is not None:
        doc["construction"] = mech.construction
    if mech.settings is not None:
        if mech.settings.seed is not None:  # a file read with settings but no seed keeps none
            doc["seed"] = int(mech.settings.seed)
        doc["settings"] = settings_block(mech)
    doc["written_by"] = f"csynth {_version()}"
    return doc


def target_record(t) -> dict:
    """The file's ``target`` block: the matrix as given, then its centre, ℓ and κ; or, for a target
    of rank 1 or 2 (:class:`~compliance_synth.behaviour.kernel.RankedBehaviour`), its ``rank`` and
    its rigid or free ``direction`` in words instead (no centre, ℓ or κ below rank 3).

    Examples
    --------
    >>> from compliance_synth.behaviour.kernel import ranked_behaviour
    >>> target_record(ranked_behaviour([[0.01, 0, 0], [0, 0.005, 0], [0, 0, 0]], "compliance", 2))
    {'compliance': [[0.01, 0.0, 0.0], [0.0, 0.005, 0.0], [0.0, 0.0, 0.0]], 'rank': 2, 'direction': 'rigid in rotation (compliant in translation only)'}
    """
    matrix = [list(map(float, row)) for row in t.as_given]
    if getattr(t, "rank", 3) < 3:
        return {t.form: matrix, "rank": int(t.rank), "direction": t.direction.text}
    record = {t.form: matrix, "centre": [float(c) + 0.0 for c in t.centre], "characteristic_length": float(t.ell),
              "kappa": float(t.kappa)}
    if getattr(t, "principal", None) is not None:  # the principal form the matrix was computed from, as given
        record["principal"] = {key: t.principal[key] for key in ("centre", "translational", "angle", "rotational")}
    return record


def _joint_item(joint):
    """A :class:`~compliance_synth.design.components.Joint` as the file writes it: name, position,
    compliance, fixed."""
    return {"name": joint.name, "position": list(joint.position), "compliance": joint.value, "fixed": joint.fixed}


def _spring_item(spring):
    """A :class:`~compliance_synth.design.components.Spring` as the file writes it: name, axis point and
    direction, stiffness, fixed, and its attachment points (a spring read without them keeps none)."""
    item = {"name": spring.name, "point": list(spring.point), "direction": list(spring.direction),
            "stiffness": spring.value, "fixed": spring.fixed}
    if spring.attachments is not None:
        item["attachments"] = [list(a) for a in spring.attachments]
    return item


def _prismatic_item(joint):
    """A prismatic :class:`~compliance_synth.design.components.Joint` as the file writes it: name,
    type, direction, drawing position, compliance (length/force), fixed."""
    return {"name": joint.name, "type": "prismatic", "direction": list(joint.direction),
            "position": list(joint.position), "compliance": joint.value, "fixed": joint.fixed}


def _torsional_item(spring):
    """A torsional :class:`~compliance_synth.design.components.Spring` as the file writes it: name,
    type, drawing point, stiffness (force·length/rad), fixed."""
    return {"name": spring.name, "type": "torsional", "point": list(spring.point), "stiffness": spring.value,
            "fixed": spring.fixed}


# A component as the file writes it, by its type.
_ITEMS = {"revolute": _joint_item, "line": _spring_item, "prismatic": _prismatic_item,
          "torsional": _torsional_item}

# The format version a file with a prismatic joint or a torsional spring declares (files without
# one carry no ``format`` key).
TYPED_FORMAT = 2

# The unit of a typed component's value (Eqs. 1, 4): a translation's compliance, a couple's stiffness.
_TYPED_UNITS = {"prismatic": ("prismatic_compliance", "{length}/{force}"),
                "torsional": ("torsional_stiffness", "{force}·{length}/rad")}


def value_units(mechanism: str, units: dict, types=None) -> dict:
    """The spec's units with the unit of the values.

    Parameters
    ----------
    mechanism : {"serial", "parallel"}
    units : dict
        ``{"length": ..., "force": ...}``, the names as the spec gave them.

    types : sequence of str, optional
        The components' types: a prismatic joint adds ``prismatic_compliance`` length/force, a
        torsional spring ``torsional_stiffness`` force·length/rad.

    Returns
    -------
    dict
        ``length``, ``force`` and the value's unit under the value's name: ``compliance``
        rad/(force·length) for joints, ``stiffness`` force/length for springs.

    Examples
    --------
    >>> value_units("parallel", {"length": "mm", "force": "N"})
    {'length': 'mm', 'force': 'N', 'stiffness': 'N/mm'}
    >>> value_units("serial", {"length": "mm", "force": "N"})["compliance"]
    'rad/(N·mm)'
    >>> value_units("serial", {"length": "mm", "force": "N"}, ["revolute", "prismatic"])["prismatic_compliance"]
    'mm/N'
    """

    kind = KINDS[mechanism]
    length, force = units["length"], units["force"]
    out = {"length": length, "force": force, kind.value_name: kind.value_unit(force, length)}
    for t in dict.fromkeys(types or ()):
        if t in _TYPED_UNITS:
            key, unit = _TYPED_UNITS[t]
            out[key] = unit.format(force=force, length=length)
    return out


def settings_block(mech) -> dict:
    """The sampler settings that produced ``mech`` (objective and, for springs, the minimum spring
    length as used: the defaults made explicit).

    Parameters
    ----------
    mech : Mechanism
        With its ``settings``.

    Returns
    -------
    dict
        The file's ``settings`` block.
    """
    s = mech.settings
    block = {"components": int(s.components), "objective": s.objective or "spread"}
    if s.samples is not None:
        block["samples"] = int(s.samples)
    if mech.kind.attached:  # springs: the distance between their attachment points

        block["min_spring_length"] = float(least_spring_length(s.min_spring_length, mech.length))
    if s.workspace is not None and s.workspace.spec is not None:  # as the spec gave it
        block["workspace"] = s.workspace.spec
    if s.construction is not None:
        block["construction"] = s.construction
    if getattr(s, "types", None) is not None:  # as the spec gave them (RP, LT: the choice it allowed)
        block["types"] = list(s.types)
    for key in SETTINGS_AS_GIVEN:  # only as the spec gave them (min_clearance, avoid_crossings, …)
        if getattr(s, key, None) is not None:
            block[key] = getattr(s, key)
    return block


# Short comments for a reader of the file, before each block (YAML loaders ignore them).
COMMENTS = {
    "mechanism": "csynth mechanism file (docs/formats.md): achieved and quality are recomputed from the numbers as written",
    "target": "the behaviour to realize, as the spec gave it; its centre, characteristic length ℓ and κ",
    "joints": "J1..Jn from the base to the end effector: position [x, y] and joint compliance",
    "springs": "S1..Sn: a point on the axis, its unit direction, the stiffness and two mounting points",
    "achieved": "Σ v e eᵀ of the numbers above, exactly; ε against the target (realized when ε ≤ τ)",
    "deviation": "the rounded design against its target: centre shift, principal compliances and directions (compliance terms)",
    "quality": "margins, sensitivities (per ℓ of displacement) and the effect of rounding the values",
    "construction": "the paper's construction (Secs. 5.1-5.3) as this mechanism instantiates it",
    "seed": "what produced it: the seed and the sampler settings",
}


# The comments that differ in the file of a target of rank 1 or 2.
RANKED_COMMENTS = {
    "target": "the behaviour to realize, as the spec gave it: of rank 1 or 2, rigid or free in the direction named",
    "achieved": "Σ v e eᵀ of the numbers above, exactly; ε = ‖F⁺(M̂ − M)F⁺ᵀ‖₂ in the target's range (realized when ε ≤ τ_r)",
}


def with_comments(text: str, comments=None) -> str:
    """``text`` (a mechanism file) with :data:`COMMENTS` before its top-level blocks.

    Parameters
    ----------
    text : str
        The YAML text of a mechanism file.
    comments : dict, optional
        Comments by key instead of :data:`COMMENTS` (e.g. :data:`RANKED_COMMENTS`).

    Returns
    -------
    str
        The same lines, a ``# ...`` comment line before each top-level key that
        :data:`COMMENTS` describes (YAML loaders ignore them).

    Examples
    --------
    >>> print(with_comments("seed: 0\\nother: 1\\n"), end="")
    # what produced it: the seed and the sampler settings
    seed: 0
    other: 1
    """
    out = []
    for line in text.splitlines(keepends=True):
        key = line.split(":", 1)[0] if line[:1].isalpha() else None
        if key in COMMENTS:
            out.append(f"# {(comments or {}).get(key, COMMENTS[key])}\n")
        out.append(line)
    return "".join(out)


def _version():

    return __version__


def verification_summary(verification: dict, warnings=()) -> dict:
    """The file's ``achieved`` block.

    Parameters
    ----------
    verification : dict
        The verifier's report.
    warnings : iterable of str

    Returns
    -------
    dict
        ``matrix``, ``error`` (ε), ``tolerance`` (τ), ``min_value``, ``degeneracy``, ``warnings``.
    """
    return {
        "matrix": verification["achieved_matrix"],
        "error": verification["epsilon"],
        "tolerance": verification["tolerance"],
        "min_value": verification["min_value"],
        "degeneracy": verification["degeneracy"],
        "warnings": list(warnings),
    }

