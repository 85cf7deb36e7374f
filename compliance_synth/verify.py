"""Independent verification and diagnosis of a mechanism against its target (Secs. 3, 4).

:func:`verify` recomputes the achieved matrix (Eq. 8 or Eq. 10) exactly from the elements
and values as written, judges it by the realization error ε against τ (``accuracy``),
evaluates the conditions of Proposition 1/2 (the equality Eq. 20/23 and the five
inequalities Eq. 21/24 with their margins), the degeneracy, each component's leverage, and
where the centre lies relative to the region Section 4.4 requires; when the configuration
fails it says why in the language of Propositions 3/4.  Files without values are judged as
geometry: the values are computed (least squares in the whitened frame, cross-checked with
the best-conditioned Eq. 25/26 pairing).
"""
from __future__ import annotations

import numpy as np

from .accuracy import element_outer_exact, exact_error, tolerance
from .duality import KINDS
from .frames import normalization
from .realization import (PAIRINGS, degeneracy, leverages, pairing_values, values_by_solve)
from .sampler import DEGENERACY_MIN
from .screws import point_from_twist, twist_from_point, wrench_from_line

__all__ = ["verify", "achieved_exact", "centre_region", "written_elements"]


def achieved_exact(kind, written, values):
    """``Σ v_i e_i e_iᵀ`` as 3×3 Fractions from the written floats (Eq. 8 / Eq. 10).

    ``written`` rows: ``(x, y)`` per joint, or ``(px, py, dx, dy)`` per spring.
    """
    from fractions import Fraction

    total = [[Fraction(0)] * 3 for _ in range(3)]
    for e, v in zip(written, values):
        outer = element_outer_exact(kind.element, e)
        fv = Fraction(float(v))
        for i in range(3):
            for j in range(3):
                total[i][j] += fv * outer[i][j]
    return total


def _in_triangle(p, a, b, c):
    def cross(o, u, w):
        return (u[0] - o[0]) * (w[1] - o[1]) - (u[1] - o[1]) * (w[0] - o[0])

    s = [cross(a, b, p), cross(b, c, p), cross(c, a, p)]
    return all(x >= 0 for x in s) or all(x <= 0 for x in s)


def centre_region(kind, elements, centre):
    """Section 4.4: serial — the centre lies in the convex hull of the joints; parallel — in the
    union of the triangles formed by any three axes.  Returns (holds: bool, description)."""
    import itertools

    E = np.asarray(elements, float)
    if kind.element == "point":
        pts = point_from_twist(E)
        inside = any(_in_triangle(centre, *pts[list(t)]) for t in itertools.combinations(range(5), 3))
        return inside, "inside the convex hull of the joints"
    tri_found = False
    for t in itertools.combinations(range(5), 3):
        corners = []
        for a, b in ((t[0], t[1]), (t[1], t[2]), (t[0], t[2])):
            x = np.cross(E[a], E[b])
            if abs(x[2]) < 1e-14 * np.linalg.norm(x):
                break
            corners.append(point_from_twist(x))
        else:
            if _in_triangle(centre, *corners):
                tri_found = True
                break
    return tri_found, "inside the union of the triangles formed by three spring axes"


def written_elements(mechanism, written):
    """Unit elements ``(5, 3)`` from written geometry: positions ``(5, 2)`` (serial) or
    ``(5, 4)`` rows ``(px, py, dx, dy)`` (parallel)."""
    W = np.asarray(written, float)
    if mechanism == "serial":
        return twist_from_point(W)
    return wrench_from_line(W[:, :2], W[:, 2:])


def verify(mechanism: str, target, target_form: str, written, values=None, tol=None,
           names=None):
    """Verify one mechanism.

    Parameters
    ----------
    mechanism : "serial" or "parallel"
    target : (3, 3) target matrix in ``target_form`` ("compliance" or "stiffness")
    written : the geometry as written: joint positions ``(5, 2)``, or spring rows
              ``(px, py, dx, dy)`` ``(5, 4)`` (a point on the axis and its direction)
    values : (5,) or None (geometry only: computed here)
    tol : override of τ

    Returns
    -------
    dict — see ``docs/verify-json.md``; the keys: realized, epsilon, tolerance, values,
    computed_values, value_source, components, equality, inequalities, degeneracy,
    centre, centre_region, diagnosis.
    """
    kind = KINDS[mechanism]
    names = list(names or kind.names)
    E = written_elements(mechanism, written)
    target = np.asarray(target, float)
    own = kind.form
    # The target in the mechanism's own form, computed in a normalized frame.
    if target_form == own:
        M = target
    else:
        from .frames import compliance_from_stiffness, stiffness_from_compliance

        M = compliance_from_stiffness(target) if own == "compliance" else stiffness_from_compliance(target)
    n = normalization(M, own)
    B = kind.element_map(n)
    M_w = B @ M @ B.T
    scale = np.trace(M_w)
    M_w = 0.5 * (M_w + M_w.T) / scale
    E_w = E @ B.T  # elements in the whitened frame (values unchanged)
    computed = values_by_solve(M_w, E_w) * scale
    pv, quality = pairing_values(M_w, E_w)
    best = np.argmax(quality, axis=-1)
    pairing = np.take_along_axis(pv, best[:, None], axis=-1)[:, 0] * scale
    given = values is not None
    v = np.asarray(values, float) if given else computed
    exact = achieved_exact(kind, np.asarray(written, float), v)
    eps = exact_error(target, target_form, exact, own)
    tau = float(tolerance(target, target_form)) if tol is None else float(tol)
    deg, tri = degeneracy(kind.unit(E_w))
    lev = leverages(M_w, E_w, v / scale)

    components = []
    for i, nm in enumerate(names):
        status = "ok"
        if v[i] == 0:
            status = "rigid joint" if kind.element == "point" else "absent spring"
        elif v[i] < 0:
            status = "negative"
        components.append({"name": nm, "value": float(v[i]), "computed": float(computed[i]),
                           "pairing": float(pairing[i]), "leverage": float(lev[i]), "status": status})

    # Equality (Eq. 20/23) for (i, j, p, q, r) = (1, 2, 3, 4, 5): pairings (12|34) and (13|24).
    sides = pv[4, :2] * scale
    denom = max(abs(sides[0]), abs(sides[1]), 1e-300)
    equality = {"lhs": float(sides[0]), "rhs": float(sides[1]),
                "relative_difference": float(abs(sides[0] - sides[1]) / denom),
                "holds": bool(abs(sides[0] - sides[1]) <= 1e-6 * denom)}
    inequalities = []
    for r in range(5):
        i, j, p, q = PAIRINGS[r, best[r]]
        inequalities.append({"element": names[r], "pairing": [names[i] + names[j], names[p] + names[q]],
                             "value": float(pairing[r]), "margin": float(pairing[r] / scale),
                             "holds": bool(pairing[r] >= 0)})

    holds, region = centre_region(kind, E, n.centre)
    negative = [c["name"] for c in components if c["status"] == "negative"]
    realized = bool(eps <= tau and not negative)
    diagnosis = []
    if not realized:
        diagnosis = _diagnose(kind, names, M, E, v, computed, given, eps, tau, equality,
                              inequalities, holds, region, lev)
    from .realization import TRIPLES

    achieved = np.array([[float(x) for x in row] for row in exact])
    if target_form != own:
        from .frames import compliance_from_stiffness, stiffness_from_compliance

        with np.errstate(all="ignore"):
            achieved = (stiffness_from_compliance(achieved) if own == "compliance"
                        else compliance_from_stiffness(achieved))
    return {
        "mechanism": mechanism,
        "achieved_matrix": ([[float(x) for x in row] for row in achieved]
                            if np.all(np.isfinite(achieved)) else None),
        "realized": realized,
        "epsilon": eps,
        "tolerance": tau,
        "value_source": "file" if given else "computed from the geometry (Eq. 25/26, least squares)",
        "components": components,
        "min_value": float(np.min(v)),
        "equality": equality,
        "inequalities": inequalities,
        "degeneracy": float(deg),
        "degenerate_triple": [names[k] for k in TRIPLES[int(tri)]],
        "degenerate": bool(deg < DEGENERACY_MIN),
        "centre": [float(c) for c in n.centre],
        "centre_region": {"holds": bool(holds), "requirement": region},
        "characteristic_length": float(n.ell),
        "kappa": float(n.kappa),
        "diagnosis": diagnosis,
    }


def _diagnose(kind, names, M, E, v, computed, given, eps, tau, equality, inequalities, holds,
              region, lev):
    out = []
    word = kind.value_name
    if eps > tau:
        out.append(f"realization error ε = {eps:.3e} exceeds the tolerance τ = {tau:.3e}")
    if not equality["holds"]:
        prop = "Proposition 3 (i), Fig. 5" if kind.element == "point" else "Proposition 4 (i), Fig. 7"
        out.append(f"the equality condition fails: the ratios of Eq. {'20' if kind.element == 'point' else '23'} "
                   f"differ ({equality['lhs']:.6g} vs {equality['rhs']:.6g}, relative "
                   f"{equality['relative_difference']:.2e}; {prop}): no values at this configuration "
                   f"can realize the target")
    elif given:
        rel = np.abs(v - computed) / np.maximum(np.abs(computed), 1e-300)
        for i in np.nonzero(rel > 1e-9)[0]:
            out.append(f"{names[i]}: {word} {v[i]:.10g} differs from the value the geometry implies "
                       f"({computed[i]:.10g}, relative {rel[i]:.2e})")
    for i, c in enumerate(v):
        if c < 0:
            out.append(f"{names[i]}: {word} {c:.6g} is negative (not passive)")
    for ineq in inequalities:
        if not ineq["holds"]:
            out.append(_geometric_reason(kind, names, M, E, ineq))
    if not holds:
        centre = "compliance" if kind.element == "point" else "stiffness"
        out.append(f"the {centre} centre is not {region} (Section 4.4)")
    small = [names[i] for i in range(5) if lev[i] < 1e-3]
    if small:
        out.append("low-leverage components (a change there hardly moves ε): " + ", ".join(
            f"{names[i]} {lev[i]:.2e}" for i in range(5) if lev[i] < 1e-3))
    return out


def _geometric_reason(kind, names, M, E, ineq):
    """Proposition 3/4 (ii) wording for a failed inequality of element r."""
    r = names.index(ineq["element"])
    others = [k for k in range(5) if k != r]
    i, j = names.index(ineq["pairing"][0][:2]), names.index(ineq["pairing"][0][2:])
    rest = [k for k in others if k not in (i, j)] + [r]
    if kind.element == "point":
        f = np.cross(E[i], E[j])  # line J_i J_j
        t = M @ f  # twist C·w_ij
        return (f"T{names[i][1:]}{names[j][1:]} = C·w{names[i][1:]}{names[j][1:]} is not in the region "
                f"Proposition 3 (ii) requires relative to triangle "
                f"{''.join(names[k] for k in rest)}, so {', '.join(names[k] for k in rest)} cannot all "
                f"have positive compliances ({names[r]} gets {ineq['value']:.4g})")
    return (f"w{names[i][1:]}{names[j][1:]} = K·t{names[i][1:]}{names[j][1:]} crosses the region "
            f"Proposition 4 (ii) forbids relative to the triangle of axes "
            f"{', '.join(names[k] for k in rest)}, so they cannot all have positive stiffnesses "
            f"({names[r]} gets {ineq['value']:.4g})")
