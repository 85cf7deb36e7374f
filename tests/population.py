"""Seeded random behaviours covering the supported envelope (docs/definitions.md)."""
from __future__ import annotations

import numpy as np


def compliance_with(rng, kappa, origin_distance, length_scale=1.0, value_scale=1.0):
    """A compliance with intrinsic condition number ``kappa`` whose centre lies
    ``origin_distance`` characteristic lengths from the frame origin, in random units.

    Returns (C, centre, ell).
    """
    th = rng.uniform(0, np.pi)
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    lam = np.array([1.0, 1.0 / kappa])
    D = R @ np.diag(lam) @ R.T
    c_phi = rng.uniform(0.5, 2.0)
    ell = np.sqrt(lam.sum() / c_phi)
    C = np.zeros((3, 3))
    C[:2, :2] = D
    C[2, 2] = c_phi
    u = rng.normal(size=2)
    centre = u / np.linalg.norm(u) * origin_distance * ell
    T = np.array([[1, 0, centre[1]], [0, 1, -centre[0]], [0, 0, 1.0]])  # moves the centre to `centre`
    C = T @ C @ T.T
    S = np.diag([length_scale, length_scale, 1.0])
    C = value_scale * S @ C @ S
    return 0.5 * (C + C.T), centre * length_scale, ell * length_scale


def stiffness_with(rng, kappa, origin_distance, length_scale=1.0, value_scale=1.0):
    """Like :func:`compliance_with` but built exactly as a stiffness (no inversion of
    a compliance): K = T⁻ᵀ diag(D⁻¹, 1/c_φ) T⁻¹ in the given frame, then units.

    Returns (K, centre, ell).
    """
    th = rng.uniform(0, np.pi)
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    lam = np.array([1.0, 1.0 / kappa])
    c_phi = rng.uniform(0.5, 2.0)
    ell = np.sqrt(lam.sum() / c_phi)
    u = rng.normal(size=2)
    centre = u / np.linalg.norm(u) * origin_distance * ell
    K0 = np.zeros((3, 3))
    K0[:2, :2] = R @ np.diag(1.0 / lam) @ R.T
    K0[2, 2] = 1.0 / c_phi
    Ti = np.array([[1, 0, -centre[1]], [0, 1, centre[0]], [0, 0, 1.0]])  # T⁻¹ for twists
    K = Ti.T @ K0 @ Ti
    # lengths ×s: K' = T K T with T = diag(1, 1, s) up to a value factor (docs/conventions.md, "Units of each entry")
    Tk = np.diag([1.0 / length_scale, 1.0 / length_scale, 1.0])
    K = value_scale * Tk @ K @ Tk
    return 0.5 * (K + K.T), centre * length_scale, ell * length_scale


def envelope_case(rng, kind, klass):
    """(C, fixed) for one class of the envelope; ``fixed`` in the kind's API form."""
    s = 10 ** rng.uniform(-3, 3)
    a = 10 ** rng.uniform(-3, 3)
    if klass in ("free", "one", "two", "centre"):
        kappa, reach = 10 ** rng.uniform(0, 6), 3.0
    elif klass == "ill":
        kappa, reach = 10 ** rng.uniform(4, 6), 3.0
    else:  # "far"
        kappa, reach = 10 ** rng.uniform(0, 2), 30.0
    C, centre, ell = compliance_with(rng, kappa, rng.uniform(0, 5), s, a)
    nfix = {"free": 0, "one": 1, "two": 2, "ill": int(rng.integers(0, 3)), "far": int(rng.integers(1, 3)),
            "centre": int(rng.integers(1, 3))}[klass]
    names = rng.permutation(5)[:nfix] + 1
    fixed = {}
    for k, i in enumerate(names):
        r = rng.uniform(0, reach) * ell
        phi = rng.uniform(0, 2 * np.pi)
        p = centre + r * np.array([np.cos(phi), np.sin(phi)])
        if klass == "centre" and k == 0:
            p = centre.copy()
        if kind == "serial":
            fixed[f"J{i}"] = (float(p[0]), float(p[1]))
        else:
            d = rng.normal(size=2)
            fixed[f"S{i}"] = {"point": (float(p[0]), float(p[1])), "direction": (float(d[0]), float(d[1]))}
    return C, fixed


CLASSES = ("free", "one", "two", "ill", "far", "centre")


# --- Extra envelope classes (test_population.py): near-coincident fixed pairs and two fixed
# components far away on the same side of the centre.

EXTRA_CLASSES = ("near", "far_side")


def _whitening(C):
    """(A, A⁻¹) of the whitened frame of compliance ``C`` (docs/definitions.md, "The whitened frame"), numpy only."""
    A_ = np.asarray(C, float)[:2, :2]
    b = np.asarray(C, float)[:2, 2]
    c33 = float(C[2][2])
    D = A_ - np.outer(b, b) / c33
    centre = np.array([-b[1], b[0]]) / c33
    lam, V = np.linalg.eigh(D)
    H = np.sqrt(c33 / 2.0) * (V / np.sqrt(lam)) @ V.T  # sqrt(c_φ/2) D^(-1/2)
    tau = np.array([-centre[1], centre[0]])
    A = np.eye(3)
    A[:2, :2], A[:2, 2] = H, H @ tau
    return A, np.linalg.inv(A), centre


def extra_case(rng, kind, klass):
    """(C, fixed) for an extra class: ``near`` — two fixed components whose whitened gap is
    10^U(-6, -1) (both sides of the 0.05 waiver bar); ``far_side`` — κ ≤ 1e2, two fixed components
    10–30 ℓ from the centre within ±0.2 rad of the same bearing."""
    s = 10 ** rng.uniform(-3, 3)
    a = 10 ** rng.uniform(-3, 3)
    if klass == "near":
        kappa = 10 ** rng.uniform(0, 6)
    else:
        kappa = 10 ** rng.uniform(0, 2)
    C, centre, ell = compliance_with(rng, kappa, rng.uniform(0, 5), s, a)
    A, A_inv, _ = _whitening(C)
    names = rng.permutation(5)[:2] + 1
    fixed = {}
    if klass == "near":
        r = rng.uniform(0, 3) * ell
        phi = rng.uniform(0, 2 * np.pi)
        p1 = centre + r * np.array([np.cos(phi), np.sin(phi)])
        gap = 10 ** rng.uniform(-6, -1)
        g = rng.normal(size=3)
        if kind == "serial":
            t1 = A @ np.array([p1[1], -p1[0], 1.0])
            g[2] = 0.0
            t2 = A_inv @ (t1 + gap * g / np.linalg.norm(g))
            p2 = np.array([-t2[1], t2[0]]) / t2[2]
            pts = [p1, p2]
            for nm, p in zip(names, pts):
                fixed[f"J{nm}"] = (float(p[0]), float(p[1]))
        else:
            d1 = rng.normal(size=2)
            n1 = d1 / np.linalg.norm(d1)
            w1 = np.array([n1[0], n1[1], p1[0] * n1[1] - p1[1] * n1[0]])
            ww = A_inv.T @ w1
            ww /= np.linalg.norm(ww[:2])
            ww2 = ww + gap * g / np.linalg.norm(g)
            w2 = A.T @ ww2
            n2 = w2[:2] / np.linalg.norm(w2[:2])
            m2 = w2[2] / np.linalg.norm(w2[:2])
            # the point of the second axis nearest to the first one's point
            foot = m2 * np.array([n2[1], -n2[0]])
            p2 = foot + np.dot(p1 - foot, n2) * n2
            for nm, (p, d) in zip(names, ((p1, d1), (p2, n2 * rng.uniform(0.5, 2.0)))):
                fixed[f"S{nm}"] = {"point": (float(p[0]), float(p[1])), "direction": (float(d[0]), float(d[1]))}
    else:
        phi = rng.uniform(0, 2 * np.pi)
        for k, nm in enumerate(names):
            bearing = phi + (0.0 if k == 0 else rng.uniform(-0.2, 0.2))
            radial = np.array([np.cos(bearing), np.sin(bearing)])
            p = centre + rng.uniform(10, 30) * ell * radial
            if kind == "serial":
                fixed[f"J{nm}"] = (float(p[0]), float(p[1]))
            else:
                turn = rng.uniform(-0.3, 0.3)  # nearly tangent: the axis stays far from the centre
                d = np.array([-radial[1], radial[0]]) * np.cos(turn) + radial * np.sin(turn)
                fixed[f"S{nm}"] = {"point": (float(p[0]), float(p[1])), "direction": (float(d[0]), float(d[1]))}
    return C, fixed


# --- Exactly representable behaviours and frames (test_properties.py): a behaviour assembled from
# short-mantissa centre-frame parts and a dyadic centre, so that the same behaviour in a translated
# frame is again exactly representable and a translation property judges the engine, not the
# rounding of the translated spec (which alone moves the behaviour by up to u·γ).

def short(x, bits=12):
    """``x`` rounded to ``bits`` significant bits (an exact float with a short mantissa)."""
    x = float(x)
    if x == 0.0:
        return 0.0
    m, e = np.frexp(x)
    return float(np.ldexp(np.round(m * 2.0 ** bits), int(e) - bits))


def exact_parts(rng, kind, kappa, length_scale=1.0, value_scale=1.0):
    """Centre-frame parts ``(P, corner, ell)`` of a behaviour with intrinsic condition ≈ ``kappa``:
    serial — D = P (compliance block) and c_φ = corner; parallel — D_K = P (stiffness block, D = P⁻¹)
    and k33 = corner.  All entries have short mantissas; ``ell`` is approximate (for placing things)."""
    from fractions import Fraction

    th = rng.uniform(0, np.pi)
    a = short(np.cos(th), 6)
    b = short(np.sin(th), 6)
    small = short(rng.uniform(0.7, 1.4) / np.sqrt(kappa), 4)
    # P = G Gᵀ with G = [[a, -small b], [b, small a]] (rotated diag(1, small²)) times a scale
    G = [[Fraction(a), Fraction(-small * b)], [Fraction(b), Fraction(small * a)]]
    P = [[sum(G[i][k] * G[j][k] for k in range(2)) for j in range(2)] for i in range(2)]
    if kind == "serial":
        unit = Fraction(short(value_scale * length_scale ** 2, 3))
        corner = Fraction(short(rng.uniform(0.5, 2.0) * value_scale, 5))
    else:
        unit = Fraction(short(value_scale, 3))
        corner = Fraction(short(rng.uniform(0.5, 2.0) * value_scale * length_scale ** 2, 5))
    P = [[unit * x for x in row] for row in P]
    if kind == "serial":
        ell = float(((P[0][0] + P[1][1]) / corner) ** 0.5)
    else:
        det = P[0][0] * P[1][1] - P[0][1] ** 2
        ell = float(((P[0][0] + P[1][1]) / det * corner) ** 0.5)
    return P, corner, ell


def exact_matrix(kind, parts, centre):
    """The behaviour of ``parts`` (``exact_parts``) with its centre at ``centre`` (exact floats),
    in the kind's own form.  Returns ``(M, exact)``: float 3×3 and whether it is exact."""
    from fractions import Fraction

    P, corner, _ = parts
    cx, cy = (Fraction(float(c)) for c in centre)
    M0 = [[P[0][0], P[0][1], 0], [P[1][0], P[1][1], 0], [0, 0, corner]]
    if kind == "serial":
        X = [[1, 0, cy], [0, 1, -cx], [0, 0, 1]]          # twists of points moved by the centre
    else:
        X = [[1, 0, 0], [0, 1, 0], [-cy, cx, 1]]          # X⁻ᵀ: wrenches of lines moved by it
    XM = [[sum(Fraction(X[i][k]) * M0[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
    M = [[sum(XM[i][k] * X[j][k] for k in range(3)) for j in range(3)] for i in range(3)]
    Mf = np.array([[float(x) for x in row] for row in M])
    exact = all(Fraction(float(x)) == x for row in M for x in row)
    return Mf, exact


def exact_translation_pair(kind, parts, centre, shift):
    """The behaviour with its centre at ``centre`` and at ``centre + shift``, both exactly
    representable: ``centre`` and ``shift`` are rounded to ever fewer significant bits until they
    are.  Returns ``(M1, M2, centre, shift)`` with the rounded (exact float) centre and shift, or
    None when even one significant bit is not exact (rare; draw another case)."""
    for bits in (10, 8, 6, 5, 4, 3, 2, 1):
        c = [short(x, bits) for x in centre]
        d = [short(x, bits) for x in shift]
        moved = [c[0] + d[0], c[1] + d[1]]
        if any(moved[i] - d[i] != c[i] for i in range(2)):  # the sum must be exact too
            continue
        M1, ok1 = exact_matrix(kind, parts, c)
        M2, ok2 = exact_matrix(kind, parts, moved)
        if ok1 and ok2:
            return M1, M2, c, d
    return None  # the caller draws another case
