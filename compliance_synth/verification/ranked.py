"""Verification of a mechanism whose target has rank 1 or 2 (docs/definitions.md, "Rank-deficient
targets"; docs/verify-json.md, ``rank`` and ``kernel``), from its numbers as written:

- **ε** ``= ‖F⁺ (M̂ − M) F⁺ᵀ‖₂``: ``M̂ − M`` formed exactly from the written floats (the elements as
  written, Eqs. 1, 4, 8, 10, and the target's symmetric part), rounded once, then the congruence
  by the portable factor ``F⁺`` (:func:`~compliance_synth.behaviour.rank.difference_error`);
- **τ_r** of the target (or ``--tol``);
- **the kernel kept**: every element's part out of the range, ``‖V_kᵀ ê‖``, within the incidence
  tolerance;
- **degeneracy** over r-subsets of the elements in the range's coordinates, each scaled to norm 1;
- **values** ≥ 0, every spring's attachments on its axis, no element beyond the reach limit.

Realized iff all hold.  The paper's propositions, the equality, the centre region and the
single-change search are stated for positive definite targets: "n/a" with the reason.
"""
from __future__ import annotations

import itertools

import numpy as np

from compliance_synth.behaviour.accuracy import ExactMatrix, exact_matrix
from compliance_synth.behaviour.achieved import achieved_exact_matrix, written_elements
from compliance_synth.behaviour.duality import KINDS
from compliance_synth.behaviour.rank import difference_error, out_of_range, range_reach, subset_degeneracy
from compliance_synth.design.components import AT_INFINITY_TYPES
from compliance_synth.errors import SpecError
from compliance_synth.numerics.linalg3 import U
from compliance_synth.tolerances import DEGENERACY_MIN, INCIDENCE_TOL, REACH_LIMIT

from .report import (AttachmentCheck, CentreRegion, ComponentCheck, Degeneracy, EqualityCheck, KernelCheck,
                     VerificationReport)

__all__ = ["ranked_report", "RANKED_NOT_APPLICABLE"]

# What does not apply below rank 3, and why.
RANKED_NOT_APPLICABLE = {
    "equality": "Eq. 20/23 and ε_min are stated for a positive definite target: the values are judged by ε in the "
                "target's range and their signs",
    "inequalities": "Props. 1/2 and the Eq. 21/24 inequalities are the paper's, for a positive definite target",
    "centre_region": "a target of rank 1 or 2 has no compliance / stiffness centre (nor ℓ or κ): Sec. 4.4 does "
                     "not apply",
    "suspects": "the single-change search works in the whitened frame of a positive definite target",
    "quality": "the sensitivities and margins are measured in ℓ, which a target of rank 1 or 2 does not have",
    "computed": "the values implied by the geometry are the paper's (Eq. 25/26) or least squares in the whitened "
                "frame of a positive definite target",
}


def ranked_report(mech, tol=None) -> VerificationReport:
    """The verification of a :class:`~compliance_synth.design.mechanism.Mechanism` whose target is a
    :class:`~compliance_synth.behaviour.kernel.RankedBehaviour` (module docstring).

    Parameters
    ----------
    mech : Mechanism
        With values (a geometry-only file of a rank-deficient target is refused).
    tol : float, optional
        Override of τ_r.

    Returns
    -------
    VerificationReport
        ``rank`` and ``kernel`` set; ``centre``, ``characteristic_length`` and ``kappa`` None.

    Raises
    ------
    SpecError
        The mechanism has no values (exit 2, naming its components' key).
    """
    kind = KINDS[mech.mechanism]
    behaviour, target = mech.target, mech.target.ranked
    if mech.values is None:
        raise SpecError(f"a target of rank {target.rank} is verified with the values written: give every "
                        f"{kind.component} its {kind.value_name}", kind.components)
    names, types = list(mech.names), mech.types
    typed = list(types) if mech.typed else None
    with np.errstate(all="ignore"):
        E = written_elements(mech.mechanism, mech.geometry, typed)
        v = np.asarray(mech.values, float)
        eps, achieved = _epsilon(kind, mech.geometry, v, typed, target)
        own_tau = float(target.tau)
        tau = own_tau if tol is None else float(tol)
        parts = out_of_range(target, E)
        w = _range_coordinates(target, E)
        inf = np.array([t in AT_INFINITY_TYPES for t in types])
        reach = range_reach(target, w[None], inf)[0]
        deg, subset = _degeneracy(w, target.rank)
    kept = bool(np.all(parts <= INCIDENCE_TOL))
    leverage = v * _range_norms(target, E) ** 2  # v eᵀ M⁺ e, M⁺ = F⁺ᵀF⁺ in the range: they sum to r
    components = [ComponentCheck(name=nm, value=float(v[i]), computed=float("nan"), pairing=None,
                                 leverage=float(leverage[i]),
                                 status="negative" if v[i] < 0 else kind.zero_status if v[i] == 0 else "ok")
                  for i, nm in enumerate(names)]
    far = [Degeneracy("far", [names[i]], f"{names[i]} is beyond the reach limit ({reach[i]:.3g} > {REACH_LIMIT:g} in "
                      "the range's coordinates): in effect at infinity", float(reach[i]))
           for i in range(len(names)) if reach[i] > REACH_LIMIT]
    att = _attachments(mech) if kind.attached else []
    negative = [c.name for c in components if c.status == "negative"]
    realized = bool(eps <= tau and kept and not negative and all(a.holds for a in att) and not far)
    direction = behaviour.direction.as_dict()
    kernel = KernelCheck(**direction, kept=kept, tolerance=INCIDENCE_TOL,
                         out_of_range={nm: float(parts[i]) for i, nm in enumerate(names)})
    diagnosis = [] if realized else _diagnosis(kind, names, eps, tau, parts, direction["text"], negative, att, far,
                                               deg)
    return VerificationReport(
        mechanism=mech.mechanism,
        achieved_matrix=[[float(x) for x in row] for row in achieved] if np.all(np.isfinite(achieved)) else None,
        realized=realized, epsilon=eps, tolerance=tau, value_source="file", components=components,
        min_value=float(np.min(v)), equality=_NO_EQUALITY,
        inequalities=[], degeneracy=deg, degenerate_triple=[names[i] for i in subset],
        degenerate=bool(deg < DEGENERACY_MIN), degeneracies=far,
        values_determined=_determined(w, target.rank), attachments=att, centre=None,
        centre_region=CentreRegion(None, "n/a: " + RANKED_NOT_APPLICABLE["centre_region"]),
        characteristic_length=None, kappa=None, target_form=None, diagnosis=diagnosis, suspects=[],
        rank=int(target.rank),
        kernel=kernel, types=typed if typed is not None else list(types),
        not_applicable=dict(RANKED_NOT_APPLICABLE))


# The equality block below rank 3: every entry null (``not_applicable.equality`` says why).
_NO_EQUALITY = EqualityCheck(lhs=None, rhs=None, relative_difference=None, holds=None, element=None, pairings=None,
                             error=None, tolerance=None, degenerate_pairings=[])


def _epsilon(kind, written, v, types, target):
    """ε and the achieved matrix (floats, each entry rounded once) from the written numbers: the
    difference ``M̂ − M`` exact over one denominator, rounded once, then ε in the range; ``inf``
    where it leaves the float range."""
    if not np.all(np.isfinite(v)):
        return float("inf"), np.full((3, 3), np.nan)
    try:
        P = achieved_exact_matrix(kind, written, v, types)
        M = exact_matrix(target.M)
        den = P.den * M.den
        delta = ExactMatrix([[P.num[i][j] * M.den - M.num[i][j] * P.den for j in range(3)] for i in range(3)],
                            den).to_float()
        eps = difference_error(target, delta)
        return (float(eps) if np.isfinite(eps) else float("inf")), P.to_float()
    except (OverflowError, ZeroDivisionError):
        return float("inf"), np.full((3, 3), np.nan)


def _range_norms(target, E):
    """``‖F⁺e‖`` per element (its size in the range's coordinates)."""
    X = E[:, None, :] * target.F_pinv[None, :, :]
    Y = X[..., 0] + X[..., 1] + X[..., 2]
    return np.sqrt(np.sum(Y * Y, -1))


def _range_coordinates(target, E):
    """The elements in the range's coordinates, ``F⁺e`` scaled to norm 1 ``(n, r)``."""
    X = E[:, None, :] * target.F_pinv[None, :, :]
    Y = X[..., 0] + X[..., 1] + X[..., 2]
    return Y / np.sqrt(np.sum(Y * Y, -1, keepdims=True))


def _degeneracy(w, r):
    """The smallest ``|det|`` over r-subsets (:func:`~compliance_synth.behaviour.rank.subset_degeneracy`)
    and the first subset at which it is reached (indices)."""
    n = len(w)
    subsets = list(itertools.combinations(range(n), r))
    each = [float(subset_degeneracy(w[list(s)][None], r)[0]) for s in subsets]
    best = int(np.argmin(each)) if r > 1 else 0
    return float(min(each)), list(subsets[best])


def _determined(w, r):
    """Whether the geometry determines the values: the n outer products ``u uᵀ`` independent in the
    r(r + 1)/2 symmetric entries (to the incidence tolerance)."""
    n = len(w)
    if r == 1:
        return n == 1
    if n > 3:
        return False
    q = np.stack([w[:, 0] * w[:, 0], np.sqrt(2.0) * w[:, 0] * w[:, 1], w[:, 1] * w[:, 1]], -1)
    if n == 2:
        c = q[0, 1] * q[1, 2] - q[0, 2] * q[1, 1], q[0, 2] * q[1, 0] - q[0, 0] * q[1, 2], \
            q[0, 0] * q[1, 1] - q[0, 1] * q[1, 0]
        return bool(np.sqrt(sum(x * x for x in c)) > INCIDENCE_TOL)
    det = (q[0, 0] * (q[1, 1] * q[2, 2] - q[1, 2] * q[2, 1]) - q[0, 1] * (q[1, 0] * q[2, 2] - q[1, 2] * q[2, 0])
           + q[0, 2] * (q[1, 0] * q[2, 1] - q[1, 1] * q[2, 0]))
    return bool(abs(det) > INCIDENCE_TOL)


def _attachments(mech):
    """Each spring's attachment points against its axis as written: distances from it and their
    separation in design lengths (:attr:`Mechanism.length`), within the incidence tolerance plus
    the rounding of the written coordinates (the whitened distance of rank 3 needs ℓ)."""
    size = mech.length
    out = []
    for c in mech.components:
        if c.type != "line" or c.attachments is None:
            continue
        a = np.asarray(c.attachments, float)
        p, d = np.asarray(c.point, float), np.asarray(c.direction, float)
        d = d / np.sqrt(d[0] * d[0] + d[1] * d[1])
        rel = a - p
        dist = np.abs(rel[:, 0] * d[1] - rel[:, 1] * d[0]) / size
        slack = 8 * U * (np.sqrt(np.sum(a * a, -1)) + np.sqrt(p[0] * p[0] + p[1] * p[1])) / size
        gap = a[1] - a[0]
        sep = float(np.sqrt(gap[0] * gap[0] + gap[1] * gap[1]) / size)
        holds = bool(np.all(dist <= INCIDENCE_TOL + slack) and sep > INCIDENCE_TOL)
        out.append(AttachmentCheck(c.name, [[float(x) for x in pt] for pt in a], [float(x) for x in dist], sep,
                                   INCIDENCE_TOL, holds))
    return out


def _diagnosis(kind, names, eps, tau, parts, words, negative, att, far, deg):
    """Why it is not realized, one line each: ε against τ_r, the elements out of the range (the
    kernel not kept), negative values, attachments, reach, degeneracy."""
    out = []
    if not eps <= tau:
        out.append(f"the achieved {kind.form} differs from the target in its range: ε = {eps:.3g} > τ = {tau:.3g} "
                   f"(ε = ‖F⁺(M̂ − M)F⁺ᵀ‖₂, from the written numbers exactly)")
    off = [f"{nm} ({parts[i]:.3g})" for i, nm in enumerate(names) if not parts[i] <= INCIDENCE_TOL]
    if off:
        out.append(f"the kernel is not kept: the target is {words}, but {', '.join(off)} "
                   f"{'lies' if len(off) == 1 else 'lie'} out of its range (part out of range > {INCIDENCE_TOL:g})")
    if negative:
        out.append(f"{', '.join(negative)}: negative value (a {kind.component} cannot have one)")
    out += [f"{a.spring}: its attachment points do not lie on its axis or coincide" for a in att if not a.holds]
    out += [d.text for d in far]
    if deg < DEGENERACY_MIN:
        out.append(f"degenerate: elements dependent in the target's range (degeneracy {deg:.3g})")
    return out
