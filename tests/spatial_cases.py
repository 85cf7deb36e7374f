"""Independent numpy checks shared by the spatial tests: ε of a 6×6 target (and of a spatial
mechanism document), a random rotation, the elements' screws and seeded trace-zero targets."""
from __future__ import annotations

import numpy as np

from compliance_synth.spatial.classify import classify6
from compliance_synth.spatial.target6 import target6


def np_epsilon(M, M_hat):
    """ε = ‖L⁻¹(M̂ − M)L⁻ᵀ‖₂ in numpy (docs/definitions.md, spatial)."""
    L = np.linalg.cholesky(M)
    X = np.linalg.solve(L, np.linalg.solve(L, M_hat - M).T)
    return float(np.linalg.norm(0.5 * (X + X.T), 2))


def random_rotation(rng):
    """A uniformly random proper rotation (QR of a Gaussian matrix, signs fixed)."""
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    return q * np.sign(np.diag(r))


def np_unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def np_screw(item, serial):
    """The unit screw of a file's element, from its numbers (the definitions' table)."""
    axis = np_unit(item["axis"] if serial else item["direction"])
    kind = item["type"]
    if kind in ("prismatic", "torsional"):
        return np.concatenate([axis, np.zeros(3)]) if serial else np.concatenate([np.zeros(3), axis])
    r = np.asarray(item["point"], float)
    moment = np.cross(r, axis) + item.get("pitch", 0.0) * axis
    return np.concatenate([moment, axis]) if serial else np.concatenate([axis, moment])


def np_epsilon_of(doc):
    """ε = ‖L⁻¹(M̂ − M)L⁻ᵀ‖₂ from a document's numbers (numpy; the target in the mechanism's form)."""
    serial = doc["mechanism"] == "serial"
    (form, M), = ((k, v) for k, v in doc["target"].items() if k in ("compliance", "stiffness"))
    M = np.asarray(M, float)
    M = 0.5 * (M + M.T)
    if form != ("compliance" if serial else "stiffness"):
        M = np.linalg.inv(M)
    items = doc["joints"] if serial else doc["springs"]
    M_hat = sum(float(i["compliance" if serial else "stiffness"]) * np.outer(np_screw(i, serial), np_screw(i, serial))
                for i in items)
    return np_epsilon(M, M_hat)


def np_element_screw(e, serial):
    """The unit screw of an engine element (lines.Element6), in numpy (the definitions' table)."""
    axis = np.asarray(e.axis, float) / np.linalg.norm(e.axis)
    if e.point is None:
        return np.concatenate([axis, np.zeros(3)]) if serial else np.concatenate([np.zeros(3), axis])
    moment = np.cross(np.asarray(e.point, float), axis) + e.pitch * axis
    return np.concatenate([moment, axis]) if serial else np.concatenate([axis, moment])


def np_elements_epsilon(M, elements, serial):
    """ε of engine elements against the target M (in the mechanism's form), all in numpy."""
    M_hat = sum(e.value * np.outer(np_element_screw(e, serial), np_element_screw(e, serial)) for e in elements)
    return np_epsilon(0.5 * (M + M.T), M_hat)


def np_line(n, r):
    n = np_unit(n)
    return np.concatenate([n, np.cross(r, n)])


def np_ell(C):
    D = C[:3, :3] - C[:3, 3:] @ np.linalg.solve(C[3:, 3:], C[3:, :3])
    return float(np.sqrt(np.trace(D) / np.trace(C[3:, 3:])))


def line_sum(rng):
    """A random trace-zero positive definite 6×6: 6..10 lines (up to two at infinity), moved up to
    30 ℓ₆ from the origin, units 10^±3; as a stiffness (lines [n; r × n]) — its block swap is a
    compliance of revolute and prismatic joints."""
    n = int(rng.integers(6, 11))
    W = []
    for i in range(n):
        if i < 2 and rng.random() < 0.5:
            W.append(np.concatenate([np.zeros(3), np_unit(rng.normal(size=3))]))
        else:
            W.append(np_line(rng.normal(size=3), rng.normal(size=3)))
    k = 10.0 ** rng.uniform(-1, 1, n)
    K = sum(k[i] * np.outer(W[i], W[i]) for i in range(n))
    p = rng.normal(size=3)
    p *= 30 * np_ell(np.linalg.inv(K)) * rng.random() / np.linalg.norm(p)
    R, P = random_rotation(rng), np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])
    Y = np.zeros((6, 6))
    Y[:3, :3] = Y[3:, 3:] = R
    Y[3:, :3] = P @ R
    K = Y @ K @ Y.T
    s, a = 10.0 ** rng.uniform(-3, 3), 10.0 ** rng.uniform(-3, 3)
    d = np.array([1, 1, 1, s, s, s])
    return a * K * d[:, None] * d[None, :]


def trace_zero_target(rng):
    """``(matrix, form, mechanism)``: half line sums, half the nearest line-element target (O2) of a
    random positive definite matrix; a quarter of each written as a serial file (the block swap)."""
    if rng.random() < 0.5:
        K = line_sum(rng)
    else:
        A = rng.normal(size=(6, 6))
        K = classify6(target6(A @ A.T + 0.1 * np.eye(6), "stiffness"))["parallel"].nearest
    if rng.random() < 0.5:
        swap = [3, 4, 5, 0, 1, 2]
        return K[np.ix_(swap, swap)], "compliance", "serial"
    return K, "stiffness", "parallel"


def supported_targets(rng, count, make=trace_zero_target):
    """``(case, M, form, mechanism, target)`` of ``count`` draws of ``make``, leaving out those
    beyond the supported κ₆ or τ (not cases of the populations)."""
    for case in range(count):
        M, form, mechanism = make(rng)
        try:
            t = target6(M, form)
        except ValueError:
            continue
        yield case, M, form, mechanism, t
