"""Orchestration: :func:`verify` runs the steps of one verification in order and assembles the
report (``docs/verify-json.md``)."""
from __future__ import annotations

import itertools

import numpy as np

from compliance_synth.behaviour.accuracy import exact_error, tolerance
from compliance_synth.behaviour.achieved import achieved_exact_matrix, achieved_float, whitened_frame, written_elements
from compliance_synth.behaviour.duality import KINDS, POINTS
from compliance_synth.behaviour.principal import principal_form
from compliance_synth.behaviour.propositions import centre_region
from compliance_synth.behaviour.realization import PAIRINGS, degeneracy, triples
from compliance_synth.behaviour.target import Target, target_of
from compliance_synth.design.components import AT_INFINITY_TYPES
from compliance_synth.errors import CsynthError
from compliance_synth.numerics.linalg3 import matvec, norm
from compliance_synth.tolerances import DEGENERACY_MIN, INCIDENCE_TOL

from .degeneracies import attachment_checks, degeneracies, far_distances
from .diagnosis import Findings, diagnose, suspect_line
from .equality import computed_values, equality, finish_equality, general_equality, pairings, rank
from .ranked import ranked_report
from .report import (CentreRegion, ComponentCheck, Degeneracy, EqualityCheck, InequalityCheck, Suspect,
                     VerificationReport, report_dict)

__all__ = ["verify", "verify_of", "verification_report", "report_of"]


def verify(mechanism: str, target, target_form: str, written, values=None, tol=None,
           names=None, attachments=None, units=None, types=None):
    """Verify one mechanism.

    Parameters
    ----------
    mechanism : {"serial", "parallel"}
    target : array_like, shape (3, 3), or compliance_synth.behaviour.target.Target
        The target matrix in ``target_form``; a Target (validated and normalized once) is used as
        it is: nothing is normalized again.
    target_form : {"compliance", "stiffness"}
    written : array_like, shape (n, 2) or (n, 4), n from 3 to 8
        The geometry as written: joint positions, or spring rows ``(px, py, dx, dy)`` (a point on
        the axis and its direction).
    values : array_like, shape (n,), optional
        None: geometry only (the values are computed here).
    tol : float, optional
        Override of τ.
    names : list of str, optional
        The components' names (default J1…Jn / S1…Sn).
    attachments : list, optional
        Parallel only: per spring None or its two attachment points.
    units : dict, optional
        ``{"length": ..., "force": ...}``: the units the diagnosis names (lengths, values).
    types : sequence of str, optional
        Per component ``"revolute"`` / ``"prismatic"`` or ``"line"`` / ``"torsional"`` (None: all
        revolute / line).  A prismatic joint's row in ``written`` is its direction ``(nx, ny)``; a
        torsional spring's row is ignored.  With a prismatic joint or a torsional spring
        (:func:`_typed_checks`): ε as ever, from the written numbers exactly; the reach limit for
        revolute joints and line springs only; the degeneracy over the whitened homogeneous
        vectors; the Eq. 21/24 inequalities, the Section 4.4 region and the suspects "n/a"
        (the report's ``not_applicable`` says why).

    Returns
    -------
    dict
        See ``docs/verify-json.md``; the keys: realized, epsilon, tolerance, values,
        computed_values, value_source, components, equality, inequalities, degeneracy,
        degeneracies, values_determined, attachments, centre, centre_region, diagnosis, suspects
        (and ``types``, ``not_applicable`` for a mechanism with a component at infinity).

    Examples
    --------
    >>> import numpy as np
    >>> joints = [[0.0, 0.0], [2.0, 0.0], [0.0, 2.0], [2.0, 2.0], [1.0, 3.0]]
    >>> rep = verify("serial", np.diag([1.0, 1.0, 1.0]), "compliance", joints)
    >>> rep["values_determined"], rep["value_source"].startswith("computed")
    (True, True)
    """
    return report_dict(verification_report(mechanism, target, target_form, written, values, tol, names,
                                           attachments, units, types))


def verification_report(mechanism: str, target, target_form: str, written, values=None, tol=None,
                        names=None, attachments=None, units=None, types=None) -> VerificationReport:
    """:func:`verify` as a typed value: the same judgement, a
    :class:`~compliance_synth.verification.report.VerificationReport` (the engine's fields; the
    file layer's are ABSENT).

    Parameters
    ----------
    mechanism, target, target_form, written, values, tol, names, attachments, units, types
        As for :func:`verify`.

    Returns
    -------
    VerificationReport
    """
    # components far away overflow intermediate products; every such case is judged explicitly
    with np.errstate(all="ignore"):
        if types is not None and any(t in AT_INFINITY_TYPES for t in types):
            return _verify(mechanism, target, target_form, written, values, tol, names, attachments, units,
                           tuple(types))
        return _verify(mechanism, target, target_form, written, values, tol, names, attachments, units)


def verify_of(mech, tol=None, units=None):
    """Verify a :class:`~compliance_synth.design.mechanism.Mechanism`: :func:`verify` of its numbers as
    written (geometry, values or none, each spring's attachment points) against its target.

    Parameters
    ----------
    mech : Mechanism
    tol : float, optional
        Override of τ.
    units : dict, optional
        ``{"length": ..., "force": ...}``: the units the diagnosis names (a file's own, for
        ``csynth verify``); None: numbers without units.

    Returns
    -------
    dict
        As for :func:`verify`.
    """
    return report_dict(report_of(mech, tol=tol, units=units))


def report_of(mech, tol=None, units=None) -> VerificationReport:
    """:func:`verify_of` as a typed value.

    Parameters
    ----------
    mech : Mechanism
    tol : float, optional
    units : dict, optional
        As for :func:`verify_of`.

    Returns
    -------
    VerificationReport
    """
    if mech.rank < 3:  # a target of rank 1 or 2: judged in its range (docs/definitions.md)
        return ranked_report(mech, tol)
    return verification_report(mech.mechanism, mech.target, mech.target.form, mech.geometry, mech.values,
                               tol=tol, attachments=mech.attachment_list(), units=units,
                               types=mech.types if mech.typed else None)


def _verify(mechanism, target, target_form, written, values, tol, names, attachments, units=None, types=None):
    kind = KINDS[mechanism]
    written = np.asarray(written, float)
    names = list(names or kind.names_of(len(written)))
    E = written_elements(mechanism, written, types)
    known = target if isinstance(target, Target) else None  # normalized once already
    if known is not None:
        target, target_form = known.as_given, known.form
    target = np.asarray(target, float)
    frame = whitened_frame(kind, target, target_form, E, known)
    count = len(E)
    r = rank(frame)
    determined = r == count
    if types is None:
        pairing, eq, computed_unit, computed = _equality_and_values(kind, names, frame, determined)
    else:  # the Eq. 25/26 pairings are the paper's, of five revolute joints / line springs
        pairing, (eq, computed_unit, computed) = None, general_equality(frame, determined)
    given = values is not None
    v = np.asarray(values, float) if given else computed
    # Eq. 8 / Eq. 10 from the written numbers, exactly (once: for ε and the achieved matrix)
    exact = achieved_exact_matrix(kind, written, v, types) if np.all(np.isfinite(v)) else None
    eps = _exact_epsilon(exact, target, target_form, kind.form, known)
    # the finest the file's own floats can be judged
    own_tau = float(known.tau) if known is not None else float(tolerance(target, target_form))
    tau = own_tau if tol is None else float(tol)
    v_unit = frame.to_unit(v) if given else computed_unit
    with np.errstate(all="ignore"):
        lev = v_unit * frame.col
    lev = np.where(v == 0, 0.0, lev)
    if types is None:
        deg, tri, found = _degeneracy(kind, names, frame, E)
    else:
        deg, tri, found = _typed_degeneracy(kind, names, frame, E, types)
    components, best, best_ok, paired = _components(kind, names, frame, pairing, v, computed, lev)
    equality_block = _equality_block(eq, tau, names, frame)
    att = attachment_checks(written, attachments, frame.n, names) if kind.attached else []
    if types is None:
        holds, region = centre_region(kind, E, frame.n.centre)
    else:
        holds, region = None, "n/a: " + _NOT_APPLICABLE["centre_region"]
    negative = [c.name for c in components if c.status == "negative"]
    beyond = [d for d in found if d.kind == "far"]  # beyond the reach limit: not buildable
    realized = bool(eps <= tau and not negative and all(a.holds for a in att) and not beyond)
    diagnosis = []
    finer = not realized and tol is not None and tau < own_tau and eps <= own_tau
    if finer:
        from .diagnosis import finer_than_tau  # only for a failure (start-up of a realized run)

        # --tol asks for more than the file's numbers can show: say that, not a geometric failure
        diagnosis = finer_than_tau(eps, tau, own_tau)
    elif not realized and types is not None:
        diagnosis = _typed_diagnosis(kind, names, eps, tau, negative, att, beyond, found, deg, equality_block)
    elif not realized:
        diagnosis = diagnose(Findings(kind, names, frame.M, E, v, computed, v_unit, computed_unit, frame.col,
                                      given, eps, tau, equality_block, determined, r, found, att, holds,
                                      region, lev))
    culprits = []
    if not realized and given and eps > tau and np.isfinite(eps) and not finer and types is None:
        culprits = _culprits(kind, frame, known, target, target_form, written, v, names)
        if culprits:
            diagnosis.append(suspect_line(kind, culprits[0], float(frame.n.ell), tau, units))
    achieved = achieved_float(exact, kind.form, target_form, known)
    return VerificationReport(
        mechanism=mechanism,
        achieved_matrix=([[float(x) for x in row] for row in achieved]
                         if achieved is not None and np.all(np.isfinite(achieved)) else None),
        realized=realized,
        epsilon=eps,
        tolerance=tau,
        value_source="file" if given else _value_source(count),
        components=components,
        min_value=float(np.min(v)),
        equality=equality_block,
        inequalities=(_inequalities(names, frame, best, best_ok, paired, computed if pairing else v)
                      if types is None else []),
        degeneracy=deg,
        degenerate_triple=[names[kk] for kk in triples(count)[tri]],
        degenerate=bool(deg < DEGENERACY_MIN),
        degeneracies=found,
        values_determined=bool(determined),
        attachments=att,
        centre=[float(c) for c in frame.n.centre],
        centre_region=CentreRegion(None if holds is None else bool(holds), region),
        characteristic_length=float(frame.n.ell),
        kappa=float(frame.n.kappa),
        target_form=principal_form(frame.n.centre, frame.n.D, float(frame.n.c_phi), target_form),
        diagnosis=diagnosis,
        suspects=[Suspect(**s) for s in culprits],
        **({} if types is None else {"types": list(types), "not_applicable": dict(_NOT_APPLICABLE)}),
    )


# What does not apply to a mechanism with a prismatic joint or a torsional spring, and why.
_NOT_APPLICABLE = {
    "inequalities": "Props. 1/2 and the Eq. 21/24 inequalities (Eq. 25/26 pairings) are the paper's, of "
                    "revolute joints / line springs only; the values are judged by ε and their signs",
    "centre_region": "the Section 4.4 region (Props. 3/4 (ii)) is stated for finite joints / axes; an element at "
                     "infinity (a prismatic joint, a torsional spring) has no position in it",
    "suspects": "the single-change search moves finite joints / axes only",
    "reach": "the reach limit applies to revolute joints and line springs; a prismatic joint or a torsional "
             "spring is at infinity by type, not far",
}


def _typed_degeneracy(kind, names, frame, E, types):
    """The degeneracy of a mechanism with components at infinity: the smallest ``|det|`` over the
    triples of the whitened elements scaled to norm 1 (homogeneous vectors: a point or line at
    infinity is one like any other; docs/definitions.md), with its triple; the degeneracies named
    among the revolute joints / line springs (:func:`degeneracies`, the reach limit theirs only)
    and, between components at infinity, those that coincide (parallel prismatic joints, two
    torsional springs)."""
    with np.errstate(all="ignore"):
        deg, tri = degeneracy(frame.Uw)
    finite = [i for i, t in enumerate(types) if t not in AT_INFINITY_TYPES]
    found = []
    if finite:
        sub = [names[i] for i in finite]
        with np.errstate(all="ignore"):
            Us = kind.unit(frame.Uw[finite])
        found = degeneracies(kind, sub, Us, E[finite], far_distances(kind, Us))
    infinite = [i for i, t in enumerate(types) if t in AT_INFINITY_TYPES]
    for a, b in itertools.combinations(infinite, 2):
        gap = min(float(norm(frame.Uw[a] - frame.Uw[b])), float(norm(frame.Uw[a] + frame.Uw[b])))
        if gap <= INCIDENCE_TOL:
            what = "prismatic joints along one direction" if kind.element is POINTS else "torsional springs"
            found.append(Degeneracy("coincident", [names[a], names[b]],
                                    f"{names[a]} and {names[b]} coincide at infinity: {what} act as one "
                                    f"(degeneracy 0)"))
    return float(deg), int(tri), found


def _typed_diagnosis(kind, names, eps, tau, negative, att, beyond, found, deg, equality=None):
    """Why a mechanism with a prismatic joint or a torsional spring is not realized, one line each
    (the Props. 3/4 wording is the paper's, of revolute joints / line springs only): ε against τ,
    whether any values at this geometry would realize it (the equality, Eq. 20/23), negative values,
    attachments, components beyond the reach limit, degeneracies."""
    out = []
    if not eps <= tau:
        out.append(f"the achieved {kind.form} differs from the target: ε = {eps:.3g} > τ = {tau:.3g} "
                   f"(Eq. {8 if kind.element is POINTS else 10}, from the written numbers exactly)")
        closest = None if equality is None else equality.error
        if closest is not None and np.isfinite(closest):
            out.append(f"the geometry realizes the target with other values (smallest ε of any values "
                       f"{closest:.3g} ≤ τ): a value is wrong" if equality.holds else
                       f"no {kind.value_name} values at this geometry realize the target (Eq. "
                       f"{kind.equality_eq}: the closest any values come is ε = {closest:.3g} > τ): an "
                       f"element's place, direction or type is wrong")
    if negative:
        out.append(f"{', '.join(negative)}: negative value (a {kind.component} cannot have one)")
    out += [f"{a.spring}: its attachment points do not lie on its axis or coincide" for a in att if not a.holds]
    out += [d.text for d in beyond]
    if deg < DEGENERACY_MIN:
        out += [d.text for d in found if d.kind != "far"] or [
            f"degenerate: three of the whitened elements are dependent (degeneracy {deg:.3g})"]
    return out


def _equality_and_values(kind, names, frame, determined):
    """``(pairing, equality, computed_unit, computed)``: for five components the Eq. 25/26 pairings
    and the equality Eq. 20/23 from the two best-conditioned ones; for another n (the pairings are
    the paper's, for five) no pairings and least squares instead."""
    if len(names) != 5:
        return (None,) + general_equality(frame, determined)
    pairing = pairings(frame.M_w, frame.Uw)
    eq = equality(kind, names, frame, pairing, determined)
    return (pairing, eq) + computed_values(frame, eq)


def _culprits(kind, frame, known, target, target_form, written, v, names):
    """Which single component or value, moved back, realizes the target (values held as written);
    none named for a target or a geometry out of range."""
    from .suspects import suspects  # only for a failure (start-up of a realized run)

    try:
        whole = known if known is not None else target_of(target, target_form)
        return suspects(kind, frame, whole, written, v, names)
    except (CsynthError, ArithmeticError, ValueError):
        return []


def _value_source(count):
    """How a geometry-only file's values were found."""
    if count == 5:
        return "computed from the geometry (the values with the smallest ε; Eq. 25/26 pairings beside them)"
    if count > 6:
        return ("computed from the geometry (non-negative least squares; with more than six components "
                "they are not unique: the Lawson-Hanson solution, at most six non-zero)")
    return "computed from the geometry (non-negative least squares)"


def _degeneracy(kind, names, frame, E):
    """The degeneracy (docs/definitions.md, "Degeneracy") with its triple, and the degeneracies named by component."""
    with np.errstate(all="ignore"):
        Us = kind.unit(frame.Uw)  # whitened unit screws (points: third component 1; lines: |n| = 1)
        # the degeneracy of docs/definitions.md: the unit elements of the whitened frame as mapped (B e), the same
        # numbers the writer records; non-finite (a component 1e300 away) counts as not degenerate
        deg, tri = degeneracy(kind.unit(matvec(frame.B, E)))
    found = degeneracies(kind, names, Us, E, far_distances(kind, Us))
    return float(deg), int(tri), found


def _components(kind, names, frame, pairing, v, computed, lev):
    """The components block, with the best-conditioned usable pairing of each element: returns
    ``(components, best, best_ok, paired)`` (``paired``: that pairing's value as written)."""
    count = len(names)
    if pairing is None:  # n ≠ 5: no Eq. 25/26 pairings
        best, best_ok, paired = np.zeros(count, int), np.zeros(count, bool), np.full(count, np.nan)
    else:
        pv, inc, usable, _ = pairing
        best = np.argmax(np.where(usable, inc, -1.0), axis=-1)
        best_ok = usable[np.arange(count), best]
        paired = np.where(best_ok, frame.to_file(pv[np.arange(count), best]), np.nan)
    components = []
    for i, nm in enumerate(names):
        status = "ok"
        if v[i] == 0:
            status = kind.zero_status
        elif v[i] < 0:
            status = "negative"
        components.append(ComponentCheck(name=nm, value=float(v[i]), computed=float(computed[i]),
                                         pairing=float(paired[i]) if best_ok[i] else None,
                                         leverage=float(lev[i]), status=status))
    return components, best, best_ok, paired


def _equality_block(eq, tau, names, frame):
    """The equality block of the report: τ applied, both sides as values of the element in the
    file's units."""
    block = finish_equality({key: val for key, val in eq.items() if key not in ("W", "W_eig")}, tau)
    if block["lhs"] is not None:
        r_el = names.index(block["element"])
        unit = float(frame.to_file(np.ones(len(names)))[r_el])
        block["lhs"], block["rhs"] = block["lhs"] * unit, block["rhs"] * unit
    return EqualityCheck(**block)


def _inequalities(names, frame, best, best_ok, paired, computed):
    """Eq. 21/24: each element's value from its best pairing (or, where every pairing is 0/0, the
    value the geometry implies) and its margin relative to the target's scale."""
    out = []
    for rr in range(len(names)):
        if best_ok[rr]:
            i, j, p, q = PAIRINGS[rr, best[rr]]
            value, pair = float(paired[rr]), [names[i] + names[j], names[p] + names[q]]
        else:  # every pairing of this element is 0/0: the value the geometry implies instead
            value, pair = float(computed[rr]), None
        out.append(InequalityCheck(element=names[rr], pairing=pair, value=value,
                                   margin=float(value / frame.scale), holds=bool(value >= 0)))
    return out


def _exact_epsilon(exact, target, target_form, own, given=None):
    """ε formed exactly (docs/definitions.md) from the exact achieved matrix; ``inf`` where it leaves the
    float range (a component some 1e300 away with a non-zero value) or is unknown (``exact``
    None: values not finite)."""
    if exact is None:
        return float("inf")
    try:
        eps = exact_error(target, target_form, exact, own, None if given is None else given.normalization)
    except (OverflowError, ZeroDivisionError):  # exact_error calls no LAPACK: no LinAlgError
        return float("inf")
    return float(eps) if np.isfinite(eps) else float("inf")
