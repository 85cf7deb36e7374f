"""A mechanism written in other units (``--units LENGTH,FORCE``): every number by its unit.

With ``s_L`` the new length units per old one and ``s_F`` the new force units per old one (exact
decimals: :mod:`compliance_synth.behaviour.units`), a quantity of dimension ``Lᵃ Fᵇ`` is multiplied by
``s_Lᵃ s_Fᵇ`` (docs/conventions.md, "Units"):

- positions, points, attachments, a workspace, ``min_clearance``, ``min_spring_length``: L;
- a revolute joint's compliance rad/(F·L), a prismatic joint's L/F, a line spring's stiffness F/L,
  a torsional spring's F·L/rad; directions are unitless;
- a compliance's blocks L/F, 1/F, rad/(F·L); a stiffness's F/L, F, F·L/rad; a principal form's
  centre, translational and rotational values likewise, its angle unchanged;
- the construction record's points and line points (L) and γ′ (1/F serial, F parallel: Eq. 58, 64).

Each number is its shortest ``repr`` as a decimal times the exact factor, rounded once to the nearest
float (``float`` of a ``Decimal`` is correctly rounded; a power of ten only shifts the exponent): the
same bits on every machine, and a realization stays one to within a few units of roundoff (the
converted file is verified again and carries its own ε and τ).
"""
from __future__ import annotations

import dataclasses
from decimal import Context, Decimal

from compliance_synth.behaviour.kernel import ranked_behaviour
from compliance_synth.behaviour.target import target_of
from compliance_synth.behaviour.units import FORCES, LENGTHS
from compliance_synth.geometry.workspace import disk, polygon

__all__ = ["scale_factors", "convert", "converted_mechanism"]

# Enough digits that a 17-digit repr times a factor of up to 15 digits is exact before the one rounding.
_EXACT = Context(prec=60)


def scale_factors(old: dict, length: str, force: str):
    """``(s_L, s_F)``: new units per old one, exact decimals (``old``: the mechanism's units)."""
    return (_EXACT.divide(Decimal(LENGTHS[old["length"]]), Decimal(LENGTHS[length])),
            _EXACT.divide(Decimal(FORCES[old["force"]]), Decimal(FORCES[force])))


def convert(x, factor: Decimal):
    """``x · factor`` rounded once (module docstring); nested lists converted entry by entry, None
    kept.

    Examples
    --------
    >>> convert(0.1, Decimal(1000)), convert([1.5, None], Decimal("0.0254"))
    (100.0, [0.0381, None])
    """
    if x is None:
        return None
    if isinstance(x, (list, tuple)):
        return type(x)(convert(v, factor) for v in x)
    return float(_EXACT.multiply(Decimal(repr(float(x))), factor))


def _matrix(M, form, sL, sF):
    """A compliance or stiffness matrix's entries by block (module docstring)."""
    if form == "compliance":
        tt, tr, rr = sL / sF, 1 / sF, 1 / (sF * sL)
    else:
        tt, tr, rr = sF / sL, sF, sF * sL
    scale = [[tt, tt, tr], [tt, tt, tr], [tr, tr, rr]]
    return [[convert(M[i][j], _EXACT.plus(scale[i][j])) for j in range(3)] for i in range(3)]


def _principal(form_dict, form, sL, sF):
    """A principal form's numbers (module docstring)."""
    t, r = (sL / sF, 1 / (sF * sL)) if form == "compliance" else (sF / sL, sF * sL)
    return {"centre": convert(list(form_dict["centre"]), sL), "translational": convert(list(form_dict["translational"]), t),
            "angle": form_dict["angle"], "rotational": convert(form_dict["rotational"], r)}


# A component's value factor by type (module docstring).
_VALUE = {"revolute": lambda sL, sF: 1 / (sF * sL), "prismatic": lambda sL, sF: sL / sF,
          "line": lambda sL, sF: sF / sL, "torsional": lambda sL, sF: sF * sL}


def _component(c, sL, sF):
    value = None if c.value is None else convert(c.value, _EXACT.plus(_VALUE[c.type](sL, sF)))
    if hasattr(c, "position"):  # a joint
        return dataclasses.replace(c, position=convert(c.position, sL), value=value)
    return dataclasses.replace(c, point=convert(c.point, sL), value=value,
                               attachments=None if c.attachments is None else
                               tuple(tuple(convert(list(a), sL)) for a in c.attachments))


def _lengths(data, sL):
    """A workspace's or construction choice's plain data: every number a length (directions kept)."""
    if isinstance(data, dict):
        return {k: (data[k] if k == "direction" else _lengths(data[k], sL)) for k in data}
    if isinstance(data, (list, tuple)) or isinstance(data, (int, float)) and not isinstance(data, bool):
        return convert(data, sL)
    return data


def _workspace(ws, sL):
    """A workspace with its numbers (and the spec data it records) in the new length unit."""
    region = (disk(convert(list(map(float, ws.centre)), sL), convert(float(ws.radius), sL)) if ws.kind == "disk"
              else polygon(convert(ws.vertices.tolist(), sL)))
    return dataclasses.replace(region, spec=None if ws.spec is None else _lengths(ws.spec, sL))


def _record(record, kind, sL, sF):
    """The construction record's points and line points (L), γ′ (1/F serial, F parallel)."""
    if record is None:
        return None
    out = dict(record)
    if out.get("points"):
        out["points"] = {k: convert(v, sL) for k, v in out["points"].items()}
    if out.get("lines"):
        out["lines"] = {k: None if v is None else {**v, "point": convert(v["point"], sL)}
                        for k, v in out["lines"].items()}
    if out.get("ratio") is not None:
        out["ratio"] = convert(out["ratio"], _EXACT.plus(1 / sF if kind.mechanism == "serial" else sF))
    return out


def converted_mechanism(mech, length: str, force: str):
    """``mech`` written in ``length`` and ``force`` (module docstring).

    Parameters
    ----------
    mech : Mechanism
        With its units (``units["length"]``, ``units["force"]``).
    length, force : str
        Units of the table (checked by the caller).

    Returns
    -------
    Mechanism
        Its target revalidated in the new units (τ and the normalization computed again; below rank
        3 the rank test, the factor, τ_r and the direction's words and anchor).
    """
    sL, sF = scale_factors(mech.units, length, force)
    t = mech.target
    given = _matrix(t.as_given, t.form, sL, sF)
    if mech.rank < 3:  # its rank test, factor, τ_r and direction (its words, its anchor) computed again
        target = ranked_behaviour(given, t.form, mech.rank, "rank")
    else:
        target = target_of(given, t.form)
    if getattr(t, "principal", None) is not None:
        target = dataclasses.replace(target, principal=_principal(t.principal, t.form, sL, sF))
    settings = mech.settings
    if settings is not None:
        changes = {}
        if settings.min_clearance is not None:
            changes["min_clearance"] = convert(settings.min_clearance, sL)
        if settings.min_spring_length is not None:
            changes["min_spring_length"] = convert(settings.min_spring_length, sL)
        if settings.construction is not None:
            changes["construction"] = _lengths(settings.construction, sL)
        if settings.workspace is not None:
            changes["workspace"] = _workspace(settings.workspace, sL)
        settings = dataclasses.replace(settings, **changes) if changes else settings
    units = {"length": length, "force": force}
    return dataclasses.replace(mech, target=target, components=tuple(_component(c, sL, sF) for c in mech.components),
                               construction=_record(mech.construction, mech.kind, sL, sF), settings=settings,
                               units=units)
