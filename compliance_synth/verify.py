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

from .accuracy import exact_error, tolerance, weighted_sum_exact
from .duality import KINDS
from .frames import normalization
from .realization import (PAIRINGS, degeneracy, leverages, pairing_values, values_by_solve)
from .sampler import DEGENERACY_MIN
from .screws import point_from_twist, twist_from_point, wrench_from_line

__all__ = ["verify", "achieved_exact", "achieved_exact_matrix", "centre_region", "written_elements",
           "geometric_condition"]


def achieved_exact(kind, written, values):
    """``Σ v_i e_i e_iᵀ`` as 3×3 Fractions from the written floats (Eq. 8 / Eq. 10).

    ``written`` rows: ``(x, y)`` per joint, or ``(px, py, dx, dy)`` per spring.
    """
    return achieved_exact_matrix(kind, written, values).fractions()


def achieved_exact_matrix(kind, written, values):
    """:func:`achieved_exact` as an :class:`accuracy.ExactMatrix` (integers over one denominator)."""
    return weighted_sum_exact(kind.element, np.asarray(written, float), np.asarray(values, float))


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
    exact = achieved_exact_matrix(kind, np.asarray(written, float), v)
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

    achieved = exact.to_float()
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
    for pair in ((0, 1), (2, 3)):
        holds_pair, text = geometric_condition(kind.mechanism, M, E, pair, names)
        if not holds_pair:
            out.append(text)
    if not holds:
        centre = "compliance" if kind.element == "point" else "stiffness"
        out.append(f"the {centre} centre is not {region} (Section 4.4)")
    small = [names[i] for i in range(5) if lev[i] < 1e-3]
    if small:
        out.append("low-leverage components (a change there hardly moves ε): " + ", ".join(
            f"{names[i]} {lev[i]:.2e}" for i in range(5) if lev[i] < 1e-3))
    return out


def _barycentric(p, a, b, c):
    """Barycentric coordinates of point ``p`` in triangle ``abc`` (plane points)."""
    T = np.array([[a[0], b[0], c[0]], [a[1], b[1], c[1]], [1.0, 1.0, 1.0]])
    return np.linalg.solve(T, [p[0], p[1], 1.0])


def _side(w, t):
    """Side of unit point ``t`` relative to line ``w`` (+1, -1, 0)."""
    return np.sign(np.dot(w, t))


def geometric_condition(mechanism, M, E, pair, names=None):
    """Condition (ii) of Proposition 3 (serial) or 4 (parallel) for the pair ``(i, j)``.

    Serial: the line l_ij through J_i, J_j and the twist T_ij = C·w_ij; with the other three
    joints J_p J_q J_r: (a) l_ij misses triangle J_pJ_qJ_r ⇒ T_ij must lie inside it (Fig. 6a);
    (b) l_ij crosses it, leaving J_odd alone on one side ⇒ T_ij must lie outside the triangle in
    the area bounded by lines J_odd J_a and J_odd J_b (Fig. 6b).  Parallel: the point T_ij = w_i ×
    w_j and the line w_ij = K·t_ij; the triangle of the other three axes has vertices T_qr, …:
    (a) T_ij inside it ⇒ w_ij must not cross it (Fig. 8a); (b) outside ⇒ w_ij must cross it
    separating exactly the vertices Proposition 4 names (Fig. 8b).

    Returns ``(holds, text)``; ``holds`` is equivalent to the three other values being ≥ 0
    (for a positive-definite target), which the tests check against Eq. 25/26.
    """
    names = list(names or KINDS[mechanism].names)
    i, j = pair
    others = [k for k in range(5) if k not in pair]
    E = np.asarray(E, float)
    lab = lambda ks: "".join(names[k] for k in ks)  # noqa: E731
    ij = f"{names[i][1:]}{names[j][1:]}"
    if mechanism == "serial":
        t = E / E[:, 2:3]
        w = np.cross(t[i], t[j])
        w = w / np.linalg.norm(w[:2])
        T = M @ w
        if abs(T[2]) < 1e-300:
            return False, f"T{ij} = C·w{ij} is at infinity (l{ij} passes through the compliance centre)"
        T = T / T[2]
        sides = [_side(w, t[k]) for k in others]
        pts = [(-t[k][1], t[k][0]) for k in others]
        lam = _barycentric((-T[1], T[0]), *pts)
        tri = "△" + lab(others)
        if sides[0] == sides[1] == sides[2]:
            holds = bool(np.all(lam >= 0))
            where = "inside" if holds else "outside"
            text = (f"l{ij} misses {tri}, so T{ij} = C·w{ij} must lie inside it (Proposition 3 (ii)a); "
                    f"it lies {where}")
            if not holds:
                text += f", so {', '.join(names[k] for k in others)} cannot all have positive compliances"
            return holds, text
        odd = next(m for m in range(3) if sides[m] != sides[(m + 1) % 3] and sides[m] != sides[(m + 2) % 3])
        a, b = [m for m in range(3) if m != odd]
        holds = bool(lam[a] * lam[b] > 0 and lam[odd] * lam[a] < 0)
        J = names[others[odd]]
        text = (f"l{ij} crosses {tri}, so T{ij} = C·w{ij} must lie outside it, in the area bounded by "
                f"lines {J}{names[others[a]]} and {J}{names[others[b]]} (Proposition 3 (ii)b, Fig. 6b); "
                f"it {'does' if holds else 'does not'}")
        if not holds:
            text += f", so {', '.join(names[k] for k in others)} cannot all have positive compliances"
        return holds, text
    # parallel: lines are elements, points co-elements
    w = E / np.linalg.norm(E[:, :2], axis=1, keepdims=True)
    Tij = np.cross(w[i], w[j])
    if abs(Tij[2]) < 1e-300:
        return False, f"S{names[i][1:]} ∥ S{names[j][1:]}: T{ij} is at infinity"
    Tij = Tij / Tij[2]
    wij = M @ Tij
    verts = {}
    ok = True
    inside = True
    crossing = []
    for m, k in enumerate(others):
        q, r = [o for o in others if o != k]
        V = np.cross(w[q], w[r])
        if abs(V[2]) < 1e-300:
            return False, f"the triangle of axes {', '.join(names[o] for o in others)} is degenerate"
        V = V / V[2]
        same = _side(w[k], Tij) * _side(w[k], V)  # T_ij and the vertex opposite axis k on one side?
        inside &= same > 0
        verts[k] = (V, same)
    signs = {k: _side(wij, V) for k, (V, _) in verts.items()}
    # k_k ≥ 0  ⟺  w_ij · V_opp(k) has the sign of (w_k · t_ij)(w_k · V_opp(k)); up to w_ij's sign
    ref = [signs[k] * verts[k][1] for k in others]
    ok = bool(all(x > 0 for x in ref) or all(x < 0 for x in ref))
    tri = "the triangle of axes " + ", ".join(names[k] for k in others)
    if inside:
        text = (f"T{ij} lies inside {tri}, so w{ij} = K·t{ij} must not cross it (Proposition 4 (ii)a); "
                f"it {'does not' if ok else 'does'}")
    else:
        text = (f"T{ij} lies outside {tri}, so w{ij} = K·t{ij} must cross it without crossing the "
                f"shaded area of Fig. 8b (Proposition 4 (ii)b); it {'does so' if ok else 'does not'}")
    if not ok:
        text += f", so {', '.join(names[k] for k in others)} cannot all have positive stiffnesses"
    return ok, text
