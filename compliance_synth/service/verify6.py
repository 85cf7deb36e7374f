"""``csynth verify`` of a spatial mechanism file (docs/formats.md, "Spatial mechanism files";
docs/verify-json.md, "Spatial files"): ε from the numbers as written, τ, the values' signs, the
attachments, the degeneracy, the reach (an element beyond the reach limit Λ is not realized, as in
the plane) and the values refit for the geometry as written (non-negative least squares in the
whitened frame, ``lines.refit_values6``) with their ε (docs/definitions.md, "Spatial behaviours (6×6)").

The achieved matrix ``M̂ = Σ vᵢ xᵢxᵢᵀ`` (xᵢ the unit screws of the definitions' table, computed
elementwise in floats from the written point, axis and pitch) and the difference ``M̂ − M`` are
formed exactly (``fractions.Fraction``) and rounded once; ``ε = ‖F⁺ (M̂ − M) F⁺ᵀ‖₂`` with the
portable congruence and Jacobi norm.
"""
from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from compliance_synth.errors import CsynthError
from compliance_synth.numerics.linalgn import congruence_n, sym_norm_n
from compliance_synth.spatial.classify import sides
from compliance_synth.spatial.lines import degeneracy6, reach6, refit_values6, screws_of
from compliance_synth.spatial.mechanism6 import SpatialMechanism
from compliance_synth.spatial.screws6 import cross
from compliance_synth.tolerances import INCIDENCE_TOL, REACH_LIMIT

__all__ = ["verify_spatial", "SPATIAL_KEYS", "SPATIAL_REFIT_KEYS", "SPATIAL_ELEMENT_KEYS", "exact_difference",
           "spatial_epsilon"]

# docs/verify-json.md, "Spatial files": the keys of the report, those only ``--refit`` adds, and the
# keys of each entry of ``elements``
SPATIAL_KEYS = ("file", "space", "mechanism", "form", "units", "rank", "realized", "epsilon", "tolerance",
                "tolerance_source", "smallest_value", "attachments_on_axes", "degeneracy", "largest_reach",
                "reach_limit", "reasons", "refit_epsilon", "achieved", "elements")
SPATIAL_REFIT_KEYS = ("refit",)
SPATIAL_ELEMENT_KEYS = ("name", "type", "value", "refit_value", "pitch", "reach", "attachment_offset")


def exact_difference(values, screws, reference):
    """``(M̂, M̂ − M)`` as floats: ``M̂ = Σ vᵢ xᵢxᵢᵀ`` and its difference from ``reference`` summed
    exactly (each entry a Fraction of the floats given) and rounded once."""
    n = len(values)
    V = [Fraction(float(v)) for v in values]
    X = [[Fraction(float(c)) for c in row] for row in np.asarray(screws, float).reshape(n, 6)]
    achieved = np.zeros((6, 6))
    delta = np.zeros((6, 6))
    for i in range(6):
        for j in range(i, 6):
            s = sum((V[k] * X[k][i] * X[k][j] for k in range(n)), Fraction(0))
            achieved[i, j] = achieved[j, i] = _rounded(s)
            delta[i, j] = delta[j, i] = _rounded(s - Fraction(float(reference[i, j])))
    return achieved, delta


def spatial_epsilon(values, screws, side):
    """``(M̂, ε)``: the achieved matrix of ``values`` on the unit ``screws`` and
    ``ε = ‖F⁺(M̂ − M)F⁺ᵀ‖₂`` on a side (:func:`exact_difference`, then the portable congruence and
    Jacobi norm); ε is inf when M̂ − M leaves the float range."""
    with np.errstate(all="ignore"):
        achieved, delta = exact_difference(values, screws, side.matrix)
        if np.all(np.isfinite(delta)):
            return achieved, float(sym_norm_n(congruence_n(side.factor_pinv, delta)))
    return achieved, math.inf


def _rounded(x):
    """A Fraction rounded to a float once (±inf beyond the float range)."""
    try:
        return float(x)
    except OverflowError:
        return math.inf if x > 0 else -math.inf


def _offset(element, attachment):
    """The distance of a point from an element's axis."""
    d = cross(np.asarray(attachment, float) - np.asarray(element.point, float), np.asarray(element.axis, float))
    return math.sqrt(float(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]))


def verify_spatial(mech: SpatialMechanism, tol=None) -> dict:
    """Judge a spatial mechanism against its target from its numbers as written.

    Parameters
    ----------
    mech : SpatialMechanism
        As read (``schemas.mechanism.load_any_mechanism``).
    tol : float, optional
        Tolerance on ε instead of τ.

    Returns
    -------
    dict
        The report with :data:`SPATIAL_KEYS` (``file`` the mechanism's source); realized iff
        ε ≤ τ (or ``tol``), every value ≥ 0, every attachment on its axis and no element beyond
        the reach limit Λ (in ℓ₆ from the centre).  ``refit_epsilon`` and each element's
        ``refit_value``: the values refit for the geometry as written (``lines.refit_values6``) and
        their ε (None when they cannot be computed).

    Raises
    ------
    CsynthError
        ``tol`` not finite and positive, or the mechanism's side does not exist (exit 2).
    """
    if tol is not None and not (isinstance(tol, (int, float)) and math.isfinite(tol) and tol > 0):
        raise CsynthError("--tol must be a finite positive number", "tol")
    target, kind = mech.target, mech.mechanism
    side = sides(target)[kind]
    if side is None:
        raise CsynthError(f"{mech.source}: target: a target of rank {target.rank} has no {mech.form} (a {kind} "
                          f"mechanism needs its {mech.form})", "target")
    elements = list(mech.elements)
    screws = screws_of(elements)
    achieved, epsilon = spatial_epsilon([e.value for e in elements], screws, side)
    with np.errstate(all="ignore"):
        degeneracy = float(degeneracy6(target, elements, kind))
        reaches = [reach6(target, e) for e in elements]
        refit = [float(v) for v in refit_values6(target, elements, kind)]
    refit_epsilon = spatial_epsilon(refit, screws, side)[1] if all(math.isfinite(v) for v in refit) else None
    tolerance = float(target.tau) if tol is None else float(tol)
    values = [e.value for e in elements]
    smallest = min(values)
    offsets, on_axes = [], None
    for e, pair in zip(elements, mech.attachments):
        if pair is None:
            offsets.append(None)
            continue
        scale = target.ell if target.ell is not None else math.dist(pair[0], pair[1])
        off = max(_offset(e, pair[0]), _offset(e, pair[1]))
        offsets.append(off)
        ok = off <= INCIDENCE_TOL * scale
        on_axes = ok if on_axes is None else (on_axes and ok)
    reasons = []
    if not epsilon <= tolerance:
        reasons.append(f"ε = {epsilon:.3e} > τ = {tolerance:.3e}" if tol is None else
                       f"ε = {epsilon:.3e} > --tol {tolerance:.3e}")
    negative = [n for n, v in zip(mech.names, values) if v < 0]
    if negative:
        reasons.append(f"negative value: {', '.join(negative)}")
    off_names = [n for n, e, o, p in zip(mech.names, elements, offsets, mech.attachments)
                 if p is not None and not o <= INCIDENCE_TOL * (target.ell if target.ell is not None
                                                                 else math.dist(p[0], p[1]))]
    if off_names:
        reasons.append(f"attachments off their axis: {', '.join(off_names)}")
    far = [(n, r) for n, r in zip(mech.names, reaches) if r is not None and not r <= REACH_LIMIT]
    if far:  # as in the plane (definitions: the reach limit): in effect at infinity, not buildable
        reasons.append(f"beyond the reach limit Λ = {REACH_LIMIT:.0e} ℓ₆ from the centre: " + ", ".join(
            f"{n} {r:.3g} ℓ₆" if math.isfinite(r) else f"{n} infinitely far" for n, r in far))
    finite_reach = [r for r in reaches if r is not None]
    return {
        "file": mech.source, "space": "spatial", "mechanism": kind, "form": mech.form, "units": mech.units,
        "rank": target.rank, "realized": not reasons, "epsilon": epsilon, "tolerance": tolerance,
        "tolerance_source": "tau" if tol is None else "tol", "smallest_value": float(smallest),
        "attachments_on_axes": on_axes, "degeneracy": degeneracy,
        "largest_reach": max(finite_reach) if finite_reach else None, "reach_limit": REACH_LIMIT,
        "reasons": reasons, "refit_epsilon": refit_epsilon, "achieved": [[float(v) for v in row] for row in achieved],
        "elements": [{"name": n, "type": e.kind, "value": e.value, "refit_value": v if math.isfinite(v) else None,
                      "pitch": e.pitch if e.kind in ("screw", "helical") else None, "reach": r,
                      "attachment_offset": o}
                     for n, e, v, r, o in zip(mech.names, elements, refit, reaches, offsets)],
    }
