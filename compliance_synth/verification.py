"""Independent verification and diagnosis of a mechanism against its target (Secs. 3, 4).

:func:`verify` recomputes the achieved matrix (Eq. 8 or Eq. 10) exactly from the elements
and values as written, judges it by the realization error ε against τ (``accuracy``),
evaluates the conditions of Proposition 1/2 (the equality Eq. 20/23 and the five
inequalities Eq. 21/24 with their margins), the degeneracy, each component's leverage, the
springs' attachments, and where the centre lies relative to the region Section 4.4 requires;
when the configuration fails it says why in the language of Propositions 3/4.

The equality, made quantitative.  For a fixed geometry the matrices the five elements can
realize are the span ``V`` of the ``e_i e_iᵀ`` (Eq. 8 / Eq. 10): five-dimensional in the six
of symmetric 3×3 matrices unless the configuration is degenerate.  The two sides of Eq. 20/23
for an element r — two Eq. 25/26 pairings ``f_ijᵀ M f_pq / ((f_ijᵀ e_r)(f_pqᵀ e_r))`` — differ
by a linear functional ``⟨G, M⟩`` that vanishes on V, so with ``M = L Lᵀ`` and ``W = Lᵀ G L``

    ε_min = min over all values of ε = |lhs − rhs| / ‖W‖_*          (‖·‖_*: nuclear norm)

exactly: the spectral distance, whitened by the target, from M to the hyperplane V.  The
equality "holds" when ``ε_min ≤ τ`` (some values, of any sign, realize the target within τ);
the relative mismatch of the two sides this allows is ``τ ‖W‖_* / max(|lhs|, |rhs|)``.  Files
without values are judged as geometry: the values computed are the ones that reach ε_min
(the target moved onto V by the smallest whitened change), and the best-conditioned Eq. 25/26
pairing of each element is reported beside them.
"""
from __future__ import annotations

import itertools

import numpy as np

from .accuracy import exact_error, tolerance, weighted_sum_exact
from .duality import KINDS
from .errors import CsynthError
from .frames import normalization
from .linalg3 import cholesky3, dot, matvec, norm, solve_lower3
from .realization import PAIRINGS, TRIPLES, degeneracy, design_matrix, pairing_terms, sym_unvec, sym_vec
from .regions import condition_ii
from .regions import side as _side
from .sampler import DEGENERACY_MIN
from .screws import join, meet, point_from_twist, twist_from_point, wrench_from_line

__all__ = ["verify", "achieved_exact", "achieved_exact_matrix", "centre_region", "written_elements",
           "geometric_condition", "attachment_checks", "INCIDENCE_TOLERANCE", "LOW_LEVERAGE"]

# DESIGN.md "Incidence and equality tolerances": within 1e-9 ℓ in the whitened frame two
# components are "the same", a point "lies on" a line.  Used for coincident, collinear and
# concurrent components, for the 0/0 Eq. 25/26 pairings (an element lying on a co-element), for
# the rank of Eq. 8 / Eq. 10 (values not determined) and for spring attachments off their axis.
INCIDENCE_TOLERANCE = 1e-9
# Issue 4: a relative change δ of one value moves ε by about δ times its leverage, so a 1e-6
# change on a component whose leverage is below this may pass; the report names those components.
LOW_LEVERAGE = 1e-3
# A component farther than this from the centre (in ℓ, whitened) is numerically at infinity:
# its coordinates keep fewer than half of double's digits at the scale of ℓ (1/sqrt(u) ≈ 1e8).
FAR = 1e8
# A value computed from the geometry whose leverage is below this is the rounding noise of a zero
# value: setting it to 0 moves ε by less than 1e-12, far below any τ (≥ 1e-9).
ZERO_LEVERAGE = 1e-12
_U = 2.0 ** -53  # unit roundoff of double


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
    E = np.asarray(elements, float)
    if kind.element == "point":
        pts = point_from_twist(E)
        inside = any(_in_triangle(centre, *pts[list(t)]) for t in itertools.combinations(range(5), 3))
        return inside, "inside the convex hull of the joints"
    tri_found = False
    for t in itertools.combinations(range(5), 3):
        corners = []
        for a, b in ((t[0], t[1]), (t[1], t[2]), (t[0], t[2])):
            x = meet(E[a], E[b])
            if not abs(x[2]) >= 1e-14 * norm(x):  # parallel (or identical) axes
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


# ----------------------------------------------------------------------------------------------
# The whitened frame, with every element scaled to norm 1

def _whitened_unit(E, B):
    """Elements mapped to the whitened frame (``B e``) and scaled to norm 1, without overflow.

    Returns ``(U, r, k)`` with ``B e_i = r_i 2^k_i U_i``: a value ``v`` on the element as written
    is ``v r² 4^k`` on ``U_i`` (Eq. 8 / Eq. 10 are quadratic in the element).
    """
    E = np.asarray(E, float)
    _, k = np.frexp(np.max(np.abs(E), axis=-1))
    Ew = matvec(B, np.ldexp(E, -k[:, None]))
    r = norm(Ew)
    return Ew / r[:, None], r, k


def _unit_screws(kind, U):
    """Whitened unit screws (points: third component 1; lines: |n| = 1) from norm-1 elements."""
    with np.errstate(all="ignore"):
        return kind.unit(U)


def _pairings(M, U):
    """Every Eq. 25/26 ratio for norm-1 elements ``U`` (5, 3) and matrix ``M``
    (:func:`realization.pairing_terms`), with its incidence: the smaller of ``|f̂_ijᵀ ê_r|`` and
    ``|f̂_pqᵀ ê_r|`` (unit vectors), at most the incidence tolerance where the ratio is 0/0 or
    x/0 (element r lies on a co-element, three elements dependent).

    Returns ``values`` (5, 3), ``incidence`` (5, 3), ``usable`` (5, 3) and the terms
    ``f_a, f_b`` (5, 3, 3), ``d_a, d_b`` (5, 3).
    """
    values, f_a, f_b, d_a, d_b = pairing_terms(M, U)
    with np.errstate(all="ignore"):
        inc = np.minimum(np.abs(d_a) / norm(f_a),
                         np.abs(d_b) / norm(f_b))
    inc = np.nan_to_num(inc)
    usable = (inc > INCIDENCE_TOLERANCE) & np.isfinite(values)
    return values, inc, usable, (f_a, f_b, d_a, d_b)


def _pairing_functional(f_a, f_b, d_a, d_b):
    """``G`` with ``⟨G, M⟩ = f_aᵀ M f_b / (d_a d_b)`` (one side of Eq. 20/23 as a linear map of M)."""
    return (np.outer(f_a, f_b) + np.outer(f_b, f_a)) / (2.0 * d_a * d_b)


# The diagnosis's own linear algebra (rank, minimum-norm and minimax values, the normal of the
# realizable set, Prop. 3 (ii) barycentrics): independent checks through LAPACK, allowed to differ
# in last bits between CPUs because nothing they compute is written into a mechanism file
# (tests/test_portable.py lists them; the numbers that are written come from ``linalg3``).

def _numerical_rank(A):
    """Rank of the scaled design matrix, relative to its largest singular value."""
    sv = np.linalg.svd(A, compute_uv=False)
    return int(np.sum(sv > INCIDENCE_TOLERANCE * sv[0]))


def _minimum_norm_values(Phi, col):
    """The minimum-norm least-squares values on the norm-1 whitened elements (values not determined)."""
    return np.linalg.lstsq(Phi / col, sym_vec(np.eye(3)), rcond=INCIDENCE_TOLERANCE)[0] / col


def _spectral_norm(S):
    """``‖S‖₂`` of a symmetric matrix, in double."""
    return float(np.max(np.abs(np.linalg.eigvalsh(S))))


def _minimax_values(Phi, col, W):
    """Values on the norm-1 whitened elements reaching ``ε_min = |tr W| / ‖W‖_*``: the target
    (the identity after whitening) plus ``Δ = −tr(W) sign(W) / ‖W‖_*``, the smallest spectral
    change that satisfies ``⟨W, ·⟩ = 0``, decomposed exactly on Eq. 8 / Eq. 10."""
    lam, Q = np.linalg.eigh(0.5 * (W + W.T))
    nuclear = float(np.sum(np.abs(lam)))
    delta = -(np.trace(W) / nuclear) * (Q * np.where(lam >= 0, 1.0, -1.0)) @ Q.T
    rhs = sym_vec(np.eye(3) + delta)
    return np.linalg.lstsq(Phi / col, rhs, rcond=None)[0] / col


# ----------------------------------------------------------------------------------------------
# Degeneracies named by component

def _join_names(names, ks):
    ks = sorted(ks)
    return ", ".join(names[k] for k in ks[:-1]) + " and " + names[ks[-1]] if len(ks) > 1 else names[ks[0]]


def _degeneracies(kind, names, Us, E, far_distance):
    """Coincident, collinear (joints) / concurrent or parallel (axes) and far components, each
    within the incidence tolerance in the whitened frame (DESIGN.md).  Returns a list of
    ``{"kind", "components", "text"}``; ``text`` is one line."""
    tol = INCIDENCE_TOLERANCE
    point = kind.element == "point"
    out = []
    # components numerically at infinity are named as such, not compared with the others
    finite = np.all(np.isfinite(Us), axis=-1) & (far_distance <= FAR)
    size = np.where(finite, norm(np.where(finite[:, None], Us, 0.0)), np.inf)

    def slack(*ks):  # rounding of the whitened coordinates of components far from the centre
        return tol + 16 * _U * sum(size[k] for k in ks)

    # coincident components (union-find)
    group = list(range(5))

    def root(i):
        while group[i] != i:
            i = group[i]
        return i

    for i, j in itertools.combinations(range(5), 2):
        if not (finite[i] and finite[j]):
            continue
        d = norm(Us[i] - Us[j])
        if not point:
            d = min(d, norm(Us[i] + Us[j]))
        if d <= slack(i, j):
            group[root(j)] = root(i)
    groups = {}
    for i in range(5):
        groups.setdefault(root(i), []).append(i)
    for members in groups.values():
        if len(members) > 1:
            if point:
                x, y = point_from_twist(E[members[0]])
                text = (f"{_join_names(names, members)} coincide at ({x:.6g}, {y:.6g}): joints at one "
                        f"point act as one (degeneracy 0)")
            else:
                text = (f"{_join_names(names, members)} lie on the same axis: springs on one line act "
                        f"as one (degeneracy 0)")
            out.append({"kind": "coincident", "components": [names[k] for k in members], "text": text})
    reps = [m[0] for m in groups.values() if finite[m[0]]]
    mates = {m[0]: m for m in groups.values()}

    # three or more distinct components on one line (joints) or through one point (axes)
    found = []
    for a, b in itertools.combinations(reps, 2):
        f = join(Us[a], Us[b])  # the line through two joints, or where two axes meet
        if point:
            f = f / norm(f[:2])  # the unit line through the two joints (Eq. 13)
            members = [k for k in reps if abs(dot(f, Us[k])) <= slack(a, b, k)]
            what, where = "collinear", None
        elif abs(f[2]) <= tol:  # parallel axes meet at infinity
            members = [k for k in reps if abs(Us[a][0] * Us[k][1] - Us[a][1] * Us[k][0]) <= tol]
            what, where = "parallel", None
        else:
            t = f / f[2]  # the unit twist where the two axes meet (Eq. 22)
            members = [k for k in reps if abs(dot(Us[k], t)) <= slack(a, b, k) * max(1.0, norm(t))]
            what, where = "concurrent", (a, b)
        if len(members) >= 3 and not any(set(members) <= set(s) for _, s, _ in found):
            found = [x for x in found if not set(x[1]) < set(members)]
            found.append((what, members, where))
    for what, members, where in found:
        everyone = sorted(k for m in members for k in mates[m])
        listed = _join_names(names, everyone)
        if what == "collinear":
            text = f"{listed} are collinear (degeneracy 0; Proposition 3 assumes no three joints collinear)"
        elif what == "parallel":
            text = f"{listed} are parallel (they meet at infinity; degeneracy 0, a singular mechanism, Sec. 5.3)"
        else:
            with np.errstate(all="ignore"):
                x, y = point_from_twist(meet(E[where[0]], E[where[1]]))
            at = f" at ({x:.6g}, {y:.6g})" if np.isfinite(x) and np.isfinite(y) else ""
            text = f"{listed} are concurrent{at} (degeneracy 0; a singular mechanism, Sec. 5.3)"
        out.append({"kind": what, "components": [names[k] for k in everyone], "text": text})

    for i in range(5):
        if far_distance[i] > FAR:
            where = "from the compliance centre" if point else "from the stiffness centre"
            text = (f"{names[i]} lies {far_distance[i]:.3g} ℓ {where}: numerically "
                    f"{'a point' if point else 'a line'} at infinity (beyond {FAR:.0e} ℓ)")
            out.append({"kind": "far", "components": [names[i]], "text": text})
    return out


# ----------------------------------------------------------------------------------------------
# Springs: the attachments must lie on the axis

def attachment_checks(written, attachments, n, names=None):
    """Each spring's attachment points against its axis (parallel files).

    A spring mounted between two points acts along the line through them, so the file realizes
    what it claims only if both points lie on the axis written (``point``, ``direction``) within
    the incidence tolerance of DESIGN.md (1e-9 ℓ in the whitened frame, plus the rounding of the
    written coordinates) and are distinct.  The whitened distance of a point from a unit line
    ``w`` is ``wᵀt / |n_w|`` with ``n_w`` the first two components of the whitened ``A⁻ᵀ w``.

    Returns a list of ``{"spring", "distances" (ℓ), "separation" (ℓ), "tolerance" (ℓ), "holds"}``
    for the springs that have attachments.
    """
    names = list(names or KINDS["parallel"].names)
    if attachments is None:
        return []
    W = np.asarray(written, float)
    A = n.twist_map
    out = []
    for i, att in enumerate(attachments):
        if att is None:
            continue
        a = np.asarray(att, float)
        p, d = W[i, :2], W[i, 2:]
        w = wrench_from_line(p, d)  # unit wrench of the axis (Eq. 4)
        with np.errstate(all="ignore"):
            n_w = float(norm(matvec(n.wrench_map, w)[:2]))
            rel = a - p
            s = np.abs(rel[:, 0] * w[1] - rel[:, 1] * w[0])  # distance in length units (Eq. 6)
            dist = s / n_w
            slack = 8 * _U * (norm(a) + norm(p)) / n_w
            gap = a[1] - a[0]
            sep = float(norm(matvec(A[:2, :2], np.array([gap[1], -gap[0]]))))
            sep_slack = 8 * _U * float(np.sqrt(np.sum(A[:2, :2] ** 2)) * np.abs(a).sum())  # ‖·‖_F ≥ ‖·‖₂
        on_axis = bool(np.all(dist <= INCIDENCE_TOLERANCE + slack))
        apart = bool(sep > INCIDENCE_TOLERANCE + sep_slack)
        out.append({"spring": names[i], "attachments": [[float(c) for c in x] for x in a],
                    "distances": [float(x) for x in dist], "separation": sep,
                    "tolerance": INCIDENCE_TOLERANCE, "holds": on_axis and apart})
    return out


# ----------------------------------------------------------------------------------------------

def verify(mechanism: str, target, target_form: str, written, values=None, tol=None,
           names=None, attachments=None):
    """Verify one mechanism.

    Parameters
    ----------
    mechanism : "serial" or "parallel"
    target : (3, 3) target matrix in ``target_form`` ("compliance" or "stiffness")
    written : the geometry as written: joint positions ``(5, 2)``, or spring rows
              ``(px, py, dx, dy)`` ``(5, 4)`` (a point on the axis and its direction)
    values : (5,) or None (geometry only: computed here)
    tol : override of τ
    attachments : parallel only, optional: per spring None or its two attachment points

    Returns
    -------
    dict — see ``docs/verify-json.md``; the keys: realized, epsilon, tolerance, values,
    computed_values, value_source, components, equality, inequalities, degeneracy,
    degeneracies, values_determined, attachments, centre, centre_region, diagnosis.
    """
    # components far away overflow intermediate products; every such case is judged explicitly
    with np.errstate(all="ignore"):
        return _verify(mechanism, target, target_form, written, values, tol, names, attachments)


def _verify(mechanism, target, target_form, written, values, tol, names, attachments):
    kind = KINDS[mechanism]
    names = list(names or kind.names)
    written = np.asarray(written, float)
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
    M_w = n.whitened  # B M Bᵀ, formed at the centre (frames.normalization)
    scale = float(np.trace(M_w))
    M_w = M_w / scale
    L = cholesky3(M_w)

    # Norm-1 whitened elements: a value v as written is v̂ = v r² 4^k / scale on them.
    Uw, r, k = _whitened_unit(E, B)
    def to_file(vh):  # may underflow to 0 (a component numerically at infinity)
        with np.errstate(all="ignore"):
            return np.ldexp(np.asarray(vh, float) * scale / r ** 2, -2 * k)

    def to_unit(v):  # may overflow to ±inf (a large value on a component 1e300 away)
        with np.errstate(all="ignore"):
            return np.ldexp(np.asarray(v, float) * r ** 2 / scale, 2 * k)

    Ul = solve_lower3(L, Uw)  # L⁻¹ ê_i: the target becomes the identity
    col = np.sum(Ul * Ul, axis=-1)  # |L⁻¹ ê_i|²
    Phi = design_matrix(Ul)  # (6, 5): Eq. 8 / Eq. 10 as a linear system
    rank = _numerical_rank(Phi / col)
    determined = rank == 5

    # Eq. 25/26 pairings; the equality Eq. 20/23 from the two best-conditioned ones.
    pv, inc, usable, (f_a, f_b, d_a, d_b) = _pairings(M_w, Uw)
    eq = _equality(kind, names, pv, inc, usable, f_a, f_b, d_a, d_b, L, Phi, col, determined)

    given = values is not None
    with np.errstate(all="ignore"):
        if eq["W"] is not None:
            computed_unit = _minimax_values(Phi, col, eq["W"])
        else:  # values not determined: the minimum-norm least-squares values
            computed_unit = _minimum_norm_values(Phi, col)
        # a computed value whose leverage is rounding noise is a zero value (no −1e-17 "negatives")
        computed_unit = np.where(np.abs(computed_unit * col) <= ZERO_LEVERAGE, 0.0, computed_unit)
        computed = to_file(computed_unit) + 0.0  # + 0.0: no −0
        if eq["W"] is None:
            S = np.einsum("k,ki,kj->ij", computed_unit, Ul, Ul) - np.eye(3)
            eq["error"] = _spectral_norm(S)
    v = np.asarray(values, float) if given else computed
    # Eq. 8 / Eq. 10 from the written numbers, exactly (once: for ε and the achieved matrix)
    exact = achieved_exact_matrix(kind, written, v) if np.all(np.isfinite(v)) else None
    eps = _exact_epsilon(exact, target, target_form, own)
    own_tau = float(tolerance(target, target_form))  # the finest the file's own floats can be judged
    tau = own_tau if tol is None else float(tol)
    v_unit = to_unit(v) if given else computed_unit
    with np.errstate(all="ignore"):
        lev = v_unit * col
    lev = np.where(v == 0, 0.0, lev)

    Us = _unit_screws(kind, Uw)
    with np.errstate(all="ignore"):
        # DESIGN.md degeneracy: the unit elements of the whitened frame as mapped (B e), the same
        # numbers the writer records; non-finite (a component 1e300 away) counts as not degenerate
        deg, tri = degeneracy(kind.unit(matvec(B, E)))
    deg, tri = float(deg), int(tri)
    with np.errstate(all="ignore"):
        far = (np.hypot(Us[:, 0], Us[:, 1]) if kind.element == "point"
               else np.abs(Us[:, 2]))  # whitened distance of a joint / an axis from the centre
    degeneracies = _degeneracies(kind, names, Us, E, np.where(np.isnan(far), np.inf, far))

    components = []
    best = np.argmax(np.where(usable, inc, -1.0), axis=-1)
    best_ok = usable[np.arange(5), best]
    pairing = np.where(best_ok, to_file(pv[np.arange(5), best]), np.nan)
    for i, nm in enumerate(names):
        status = "ok"
        if v[i] == 0:
            status = "rigid joint" if kind.element == "point" else "absent spring"
        elif v[i] < 0:
            status = "negative"
        components.append({"name": nm, "value": float(v[i]), "computed": float(computed[i]),
                           "pairing": float(pairing[i]) if best_ok[i] else None,
                           "leverage": float(lev[i]), "status": status})

    equality = _finish_equality({key: val for key, val in eq.items() if key != "W"}, tau)
    if equality["lhs"] is not None:  # both sides as values of the element, in the file's units
        r_el = names.index(equality["element"])
        unit = float(to_file(np.ones(5))[r_el])
        equality["lhs"], equality["rhs"] = equality["lhs"] * unit, equality["rhs"] * unit
    inequalities = []
    for rr in range(5):
        if best_ok[rr]:
            i, j, p, q = PAIRINGS[rr, best[rr]]
            value, pair = float(pairing[rr]), [names[i] + names[j], names[p] + names[q]]
        else:  # every pairing of this element is 0/0: the value the geometry implies instead
            value, pair = float(computed[rr]), None
        inequalities.append({"element": names[rr], "pairing": pair, "value": value,
                             "margin": float(value / scale), "holds": bool(value >= 0)})

    att = attachment_checks(written, attachments, n, names) if mechanism == "parallel" else []
    holds, region = centre_region(kind, E, n.centre)
    negative = [c["name"] for c in components if c["status"] == "negative"]
    realized = bool(eps <= tau and not negative and all(a["holds"] for a in att))
    diagnosis = []
    if not realized and tol is not None and tau < own_tau and eps <= own_tau:
        # --tol asks for more than the file's numbers can show: say that, not a geometric failure
        diagnosis = [f"ε = {eps:.3e} exceeds --tol {tau:.3e}, which is finer than τ = {own_tau:.3e}, the "
                     "finest this file's own floats can be judged (the rounding of the target's entries "
                     "alone changes the behaviour by about u·γ): within τ the mechanism realizes its target"]
    elif not realized:
        diagnosis = _diagnose(kind, names, M, E, v, computed, v_unit, computed_unit, col, given, eps,
                              tau, equality, determined, rank, degeneracies, att, holds, region, lev)

    achieved = _achieved_float(exact, own, target_form)
    return {
        "mechanism": mechanism,
        "achieved_matrix": ([[float(x) for x in row] for row in achieved]
                            if achieved is not None and np.all(np.isfinite(achieved)) else None),
        "realized": realized,
        "epsilon": eps,
        "tolerance": tau,
        "value_source": "file" if given else ("computed from the geometry (the values with the smallest "
                                              "ε; Eq. 25/26 pairings beside them)"),
        "components": components,
        "min_value": float(np.min(v)),
        "equality": equality,
        "inequalities": inequalities,
        "degeneracy": deg,
        "degenerate_triple": [names[kk] for kk in TRIPLES[tri]],
        "degenerate": bool(deg < DEGENERACY_MIN),
        "degeneracies": degeneracies,
        "values_determined": bool(determined),
        "attachments": att,
        "centre": [float(c) for c in n.centre],
        "centre_region": {"holds": bool(holds), "requirement": region},
        "characteristic_length": float(n.ell),
        "kappa": float(n.kappa),
        "diagnosis": diagnosis,
    }


def _exact_epsilon(exact, target, target_form, own):
    """ε formed exactly (DESIGN.md) from the exact achieved matrix; ``inf`` where it leaves the
    float range (a component some 1e300 away with a non-zero value) or is unknown (``exact``
    None: values not finite)."""
    if exact is None:
        return float("inf")
    try:
        eps = exact_error(target, target_form, exact, own)
    except (OverflowError, ZeroDivisionError, np.linalg.LinAlgError):
        return float("inf")
    return float(eps) if np.isfinite(eps) else float("inf")


def _achieved_float(exact, own, target_form):
    """The achieved matrix in the target's form, in double (None where it is not representable)."""
    if exact is None:
        return None
    try:
        achieved = exact.to_float()
    except OverflowError:
        return None
    if target_form != own:
        from .frames import compliance_from_stiffness, stiffness_from_compliance

        try:
            achieved = (stiffness_from_compliance(achieved) if own == "compliance"
                        else compliance_from_stiffness(achieved))
        except (ValueError, CsynthError):
            return None
    return achieved


def _equality(kind, names, pv, inc, usable, f_a, f_b, d_a, d_b, L, Phi, col, determined):
    """Eq. 20/23 from the two best-conditioned usable pairings of one element (the element and
    pair whose worse incidence is largest; element 5, the paper's, first on ties).

    ``error`` is ε_min (module docstring), ``tolerance`` the relative mismatch of the two sides
    that ε ≤ τ allows (set by the caller from τ: here ``‖W‖_* / max|side|``), ``holds`` is
    decided by the caller.  Without two usable pairings anywhere the normal of Eq. 8 / Eq. 10 is
    taken from the linear system itself (its left null vector) and lhs/rhs are null.
    """
    degenerate_pairings = [{"element": names[rr], "pairing": [names[i] + names[j], names[p] + names[q]]}
                           for rr in range(5) for kk, (i, j, p, q) in enumerate(PAIRINGS[rr])
                           if not usable[rr, kk]]
    choice, score = None, 0.0
    for rr in (4, 0, 1, 2, 3):
        for a, b in ((0, 1), (0, 2), (1, 2)):
            if usable[rr, a] and usable[rr, b] and min(inc[rr, a], inc[rr, b]) > score:
                choice, score = (rr, a, b), min(inc[rr, a], inc[rr, b])
    out = {"lhs": None, "rhs": None, "relative_difference": None, "holds": False, "element": None,
           "pairings": None, "error": None, "tolerance": None, "nuclear": None,
           "degenerate_pairings": degenerate_pairings, "W": None}
    if not determined:
        return out
    if choice is not None:
        rr, a, b = choice
        G = (_pairing_functional(f_a[rr, a], f_b[rr, a], d_a[rr, a], d_b[rr, a])
             - _pairing_functional(f_a[rr, b], f_b[rr, b], d_a[rr, b], d_b[rr, b]))
        W = L.T @ G @ L
        lhs, rhs = float(pv[rr, a]), float(pv[rr, b])
        diff = abs(lhs - rhs)
        pairs = [[names[x] + names[y] for x, y in (PAIRINGS[rr, c][:2], PAIRINGS[rr, c][2:])] for c in (a, b)]
        out.update(lhs=lhs, rhs=rhs, element=names[rr], pairings=pairs)
    else:  # the normal of the realizable set from the linear system (its left null vector)
        Q, _, _ = np.linalg.svd(Phi / col)
        W = sym_unvec(Q[:, 5])
        diff = abs(float(np.trace(W)))
    nuclear = float(np.sum(np.abs(np.linalg.eigvalsh(0.5 * (W + W.T)))))
    out["W"] = W
    out["nuclear"] = nuclear
    out["error"] = float(diff / nuclear)
    if out["lhs"] is not None:
        big = max(abs(out["lhs"]), abs(out["rhs"]), 1e-300)
        out["relative_difference"] = float(diff / big)
        out["tolerance"] = float(nuclear / big)  # times τ: see verify()
    return out


def _finish_equality(equality, tau):
    """τ-dependent parts of the equality: ``holds`` ⟺ ε_min ≤ τ ⟺ relative_difference ≤ tolerance."""
    if equality["error"] is not None:
        equality["holds"] = bool(equality["error"] <= tau)
    if equality["tolerance"] is not None:
        equality["tolerance"] = float(equality["tolerance"] * tau)
    equality.pop("nuclear", None)
    return equality


def _diagnose(kind, names, M, E, v, computed, v_unit, computed_unit, col, given, eps, tau, equality,
              determined, rank, degeneracies, att, holds, region, lev):
    out = []
    word = kind.value_name
    words = "compliances" if word == "compliance" else "stiffnesses"
    serial = kind.element == "point"
    ineq_eq = "21" if serial else "24"
    if eps > tau:
        out.append(f"realization error ε = {eps:.3e} exceeds the tolerance τ = {tau:.3e}")
    for d in degeneracies:
        out.append(d["text"])
    if not determined:
        out.append(f"the values are not determined: the five terms v_i e_i e_iᵀ of Eq. {'8' if serial else '10'} "
                   f"span only {rank} of the 6 dimensions of symmetric matrices (Eq. 25/26 pairings are 0/0)")
        if equality["error"] is not None and equality["error"] > tau:
            out.append(f"no {words} at this configuration realize the target: the closest (least squares) "
                       f"give ε = {equality['error']:.3e} > τ")
    elif not equality["holds"]:
        out.append(_equality_text(kind, names, equality, tau))
    elif given and eps > tau:
        # ε contribution of each value's difference from the geometry's: |Δv̂_i| |L⁻¹ê_i|²
        with np.errstate(all="ignore"):
            moved = np.abs(v_unit - computed_unit) * col
            rel = np.abs(v - computed) / np.maximum(np.abs(computed), 1e-300)
        moved = np.nan_to_num(moved, nan=np.inf)
        picked = [i for i in np.argsort(-moved) if moved[i] > 0.1 * tau] or [int(np.argmax(moved))]
        for i in picked:
            out.append(f"{names[i]}: {word} {v[i]:.10g} differs from the value the geometry implies "
                       f"({computed[i]:.10g}, relative {rel[i]:.2e}; this difference alone gives "
                       f"ε ≈ {moved[i]:.2e})")
    elif eps > tau:
        out.append(f"the equality of Eq. {'20' if serial else '23'} holds within τ (the smallest ε any "
                   f"{words} reach is {equality['error']:.3e}), but the {words} computed give ε = {eps:.3e}")
    for i in range(5):
        if v[i] < 0:
            out.append(f"{names[i]} = {v[i]:.6g} < 0: Eq. {ineq_eq} violated (a negative {word} is not "
                       f"passive; Proposition {'1' if serial else '2'})")
        elif v[i] == 0 and eps > tau:
            out.append(f"{names[i]} = 0: {'a rigid joint' if serial else 'an absent spring'} (allowed; "
                       f"Eq. {ineq_eq} holds with equality)")
    if determined and not degeneracies:  # Props. 3/4 assume no coincident/collinear/concurrent ones
        for pair in ((0, 1), (2, 3)):
            holds_pair, text = geometric_condition(kind.mechanism, M, E, pair, names)
            if not holds_pair:
                out.append(text)
    for a in att:
        if a["holds"]:
            continue
        bad = [m for m, d in enumerate(a["distances"]) if not d <= a["tolerance"]]
        for m in bad:
            x, y = a["attachments"][m]
            out.append(f"{a['spring']}: attachment {m + 1} ({x:.10g}, {y:.10g}) lies {a['distances'][m]:.3e} ℓ "
                       f"off the axis (tolerance {a['tolerance']:.0e} ℓ): a spring mounted there acts along "
                       f"the line through its attachments, not along the axis verified")
        if not bad:
            out.append(f"{a['spring']}: its two attachments coincide ({a['separation']:.3e} ℓ apart): "
                       f"the spring has no line of action")
    if not holds:
        centre = "compliance" if serial else "stiffness"
        out.append(f"the {centre} centre is not {region} (Section 4.4)")
    small = [i for i in range(5) if v[i] > 0 and lev[i] < LOW_LEVERAGE]
    if small:
        out.append(f"low-leverage components (leverage < {LOW_LEVERAGE:.0e}: a change there hardly moves ε): "
                   + ", ".join(f"{names[i]} {lev[i]:.2e}" for i in small))
    return out


def _equality_text(kind, names, equality, tau):
    """Proposition 3 (i) / 4 (i) (Fig. 5 / Fig. 7) for the pairings the equality used."""
    serial = kind.element == "point"
    words = "compliances" if serial else "stiffnesses"
    if equality["lhs"] is None:  # no usable pairing pair: only ε_min is known
        return (f"the equality condition fails (Proposition {'3' if serial else '4'} (i)): no {words} at this "
                f"configuration realize the target; the closest any values come is ε = {equality['error']:.3e} > τ")
    r = equality["element"][1:]
    (a1, a2), (b1, b2) = equality["pairings"]
    if serial:
        co, el, m, prop, fig, eqn = "w", "t", "C", "Proposition 3 (i)", "Fig. 5", "20"
    else:
        co, el, m, prop, fig, eqn = "t", "w", "K", "Proposition 4 (i)", "Fig. 7", "23"
    fa, fb = f"{co}{a1[1]}{a1[3]}", f"{co}{a2[1]}{a2[3]}"
    ga, gb = f"{co}{b1[1]}{b1[3]}", f"{co}{b2[1]}{b2[3]}"
    e = f"{el}{r}"
    what = "joints" if serial else "axes"
    return (f"the equality condition fails ({prop}, {fig}: the distance ratios differ): Eq. {eqn} for "
            f"{equality['element']}, {fa}ᵀ{m}{fb}/(({fa}ᵀ{e})({fb}ᵀ{e})) = {equality['lhs']:.10g} but "
            f"{ga}ᵀ{m}{gb}/(({ga}ᵀ{e})({gb}ᵀ{e})) = {equality['rhs']:.10g} (relative difference "
            f"{equality['relative_difference']:.2e}, ε ≤ τ allows {equality['tolerance']:.2e}): no {words} "
            f"on these {what} realize {m}; the closest any values come is ε = {equality['error']:.3e} > τ")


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
    (for a positive-definite target), which the tests check against Eq. 25/26.  It is decided by
    :func:`compliance_synth.regions.condition_ii`, the sign rule the diagram uses too.  Where the
    Proposition does not apply (J_i = J_j, or the other three joints collinear; parallel or
    identical axes) ``holds`` is False and the text says why.
    """
    with np.errstate(all="ignore"):  # components far away: overflow is judged explicitly
        return _geometric_condition(mechanism, M, E, pair, names)


def _geometric_condition(mechanism, M, E, pair, names):
    names = list(names or KINDS[mechanism].names)
    i, j = pair
    others = [k for k in range(5) if k not in pair]
    E = np.asarray(E, float)
    lab = lambda ks: "".join(names[k] for k in ks)  # noqa: E731
    ij = f"{names[i][1:]}{names[j][1:]}"
    if mechanism == "serial":
        t = E / E[:, 2:3]
        w = join(t[i], t[j])
        if not norm(w[:2]) > 0:
            return False, f"{names[i]} and {names[j]} coincide: l{ij} is undefined (Proposition 3 does not apply)"
        w = w / norm(w[:2])
        T = M @ w
        if abs(T[2]) < 1e-300:
            return False, f"T{ij} = C·w{ij} is at infinity (l{ij} passes through the compliance centre)"
        T = T / T[2]
        sides = [_side(w, t[k]) for k in others]
        tri = "△" + lab(others)
        holds = condition_ii(t[others], w, T)  # the sign rule the diagram uses too
        if holds is None:
            return False, f"{tri} is degenerate (collinear joints): Proposition 3 (ii) does not apply"
        if sides[0] == sides[1] == sides[2]:
            where = "inside" if holds else "outside"
            text = (f"l{ij} misses {tri}, so T{ij} = C·w{ij} must lie inside it (Proposition 3 (ii)a); "
                    f"it lies {where}")
            if not holds:
                text += f", so {', '.join(names[k] for k in others)} cannot all have positive compliances"
            return holds, text
        odd = next(m for m in range(3) if sides[m] != sides[(m + 1) % 3] and sides[m] != sides[(m + 2) % 3])
        a, b = [m for m in range(3) if m != odd]
        J = names[others[odd]]
        text = (f"l{ij} crosses {tri}, so T{ij} = C·w{ij} must lie outside it, in the area bounded by "
                f"lines {J}{names[others[a]]} and {J}{names[others[b]]} (Proposition 3 (ii)b, Fig. 6b); "
                f"it {'does' if holds else 'does not'}")
        if not holds:
            text += f", so {', '.join(names[k] for k in others)} cannot all have positive compliances"
        return holds, text
    # parallel: lines are elements, points co-elements
    w = E / np.linalg.norm(E[:, :2], axis=1, keepdims=True)
    Tij = meet(w[i], w[j])
    if abs(Tij[2]) < 1e-300:
        return False, f"S{names[i][1:]} ∥ S{names[j][1:]}: T{ij} is at infinity"
    Tij = Tij / Tij[2]
    wij = M @ Tij
    inside = True
    for m, k in enumerate(others):
        q, r = [o for o in others if o != k]
        V = meet(w[q], w[r])
        if abs(V[2]) < 1e-300:
            return False, f"the triangle of axes {', '.join(names[o] for o in others)} is degenerate"
        V = V / V[2]
        same = _side(w[k], Tij) * _side(w[k], V)  # T_ij and the vertex opposite axis k on one side?
        inside &= same > 0
    # k_k ≥ 0  ⟺  w_ij · V_opp(k) has the sign of (w_k · t_ij)(w_k · V_opp(k)) (regions.condition_ii)
    ok = condition_ii(w[others], Tij, wij) is True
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
