"""The construction record of a synthesized mechanism (for files, diagrams and audits).

Every realizing mechanism *is* an instance of the paper's construction: with roles assigned
to its components, l12 = J1J2, l34 = J3J4, l23 = J2J3, T12 = C·w12, T34 = C·w34,
T23 = C·w23 and P = C·w23 − γ′ t5 on l14 (Sec. 5.1), or dually T12 = w1 × w2, …,
w12 = K·t12, l_t = K·t23 − γ′ w5 through T14 (Sec. 5.2).  For a mechanism the sampler drew
directly, the roles are the assignment whose construction points are best conditioned
(farthest from infinity); for an explicit construction they are the paper's own.
"""
from __future__ import annotations

import itertools

import numpy as np

from compliance_synth.behaviour.duality import LINES, PARALLEL, POINTS, SERIAL
from compliance_synth.geometry.construction import construct, ratio
from compliance_synth.numerics.linalg3 import matvec

__all__ = ["construction_record"]

_PERMS = np.array(list(itertools.permutations(range(5))))


def _items_for_roles(M_w, E_w, perm):
    e = E_w[..., perm, :]
    f12 = np.cross(e[..., 0, :], e[..., 1, :])
    f34 = np.cross(e[..., 2, :], e[..., 3, :])
    f23 = np.cross(e[..., 1, :], e[..., 2, :])
    f14 = np.cross(e[..., 0, :], e[..., 3, :])
    _, items = construct(M_w, f12, f34, e[..., 4, :], f23, f14=f14)
    items["e5"] = e[..., 4, :]
    return items


def _best_roles(kind, M_w, E_w):
    items = _items_for_roles(M_w, E_w, _PERMS)  # vectorized over the 120 role assignments
    el, co = kind.element, kind.co_element
    quality = np.min(np.stack([
        el.finiteness(items["g12"]), el.finiteness(items["g34"]), el.finiteness(items["g23"]),
        el.finiteness(items["p"]), co.finiteness(items["f12"]), co.finiteness(items["f34"]),
        co.finiteness(items["f23"]), co.finiteness(items["f14"])]), axis=0)
    return _PERMS[int(np.argmax(np.nan_to_num(quality, nan=-1.0)))]


# What the literature states for three and four components (the seed paper's introduction, its
# refs. [6] and [30]), for every pair (i, j): the serial statements; the parallel ones are dual.
_STATEMENTS = {
    (SERIAL, 3): "three joints: each T_ij = C·w_ij (w_ij the line through J_i and J_j) is the third joint",
    (SERIAL, 4): "four joints: each T_ij = C·w_ij lies on the line through the other two joints",
    (PARALLEL, 3): "three springs: each w_ij = K·t_ij (t_ij where axes i and j meet) is the third axis",
    (PARALLEL, 4): "four springs: each w_ij = K·t_ij passes through the point where the other two axes meet",
}
# The names of a pair's co-element f and of its image g by the target: serial l_ij and T_ij = C·w_ij,
# parallel T_ij and w_ij = K·t_ij.
_PAIR_NAMES = {SERIAL: ("l", "T"), PARALLEL: ("T", "w")}
# The five-component record's entries: (name, construction item), recorded by the item's geometry.
_RECORDED = {
    SERIAL: (("l12", "f12"), ("l34", "f34"), ("l23", "f23"), ("l14", "f14"),
             ("T12", "g12"), ("T34", "g34"), ("T23", "g23"), ("P", "p")),
    PARALLEL: (("l5", "e5"), ("w12", "g12"), ("w34", "g34"), ("w23", "g23"), ("l_t", "p"),
               ("T12", "f12"), ("T34", "f34"), ("T23", "f23"), ("T14", "f14")),
}
_CO_ITEMS = ("f12", "f34", "f23", "f14")  # the co-element items of construct(); the rest are elements


def _few_components_record(result, count):
    """For three or four components: every pair's co-element (the line l_ij through two joints, or
    the point T_ij where two axes meet) and its image by the target (T_ij = C·w_ij, or
    w_ij = K·t_ij), with the statement they satisfy (:data:`_STATEMENTS`), in the given frame."""
    kind = result.kind
    E = np.asarray(result.elements, float)
    M = np.asarray(result.target, float)
    names = kind.names_of(count)
    lines, points = {}, {}
    record = {LINES: lines, POINTS: points}
    f_name, g_name = _PAIR_NAMES[kind]
    for i, j in itertools.combinations(range(count), 2):
        f = np.cross(E[i], E[j])  # serial: the line through J_i, J_j; parallel: where axes i, j meet
        g = matvec(M, f)  # serial: T_ij = C·w_ij (a point); parallel: w_ij = K·t_ij (a line)
        ij = names[i][1:] + names[j][1:]
        record[kind.co_element][f"{f_name}{ij}"] = kind.co_element.as_written(f)
        record[kind.element][f"{g_name}{ij}"] = kind.element.as_written(g)
    return {"roles": None, "lines": lines, "points": points, "ratio": None,
            "statement": _STATEMENTS[(kind, count)]}


def construction_record(result):
    """Roles, lines, points and γ′ of a single :class:`~synthesis.Synthesis`, in the given frame
    (a stack's element: ``construction_record(stack.take(i))``).

    Construction points and lines may lie at (or overflow to) infinity; they are recorded as
    None (:meth:`duality.Geometry.as_written`), so floating-point exceptions are not warned of.

    Parameters
    ----------
    result : synthesis.Synthesis
        One target's synthesis; its elements ``(n, 3)``.

    Returns
    -------
    dict or None
        ``roles`` (role name -> component name; None for three or four components), ``lines``
        (name -> ``{point, direction}`` or None), ``points`` (name -> ``[x, y]`` or None),
        ``ratio`` (γ′ of Eq. 58 / Eq. 64 on unit screws, or None) and, for three or four
        components, ``statement``; None for more than five components.

    Examples
    --------
    >>> from compliance_synth import synthesize_serial
    >>> C = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
    >>> record = construction_record(synthesize_serial(C, seed=0))
    >>> sorted(record), sorted(record["lines"]), sorted(record["points"])
    (['lines', 'points', 'ratio', 'roles'], ['l12', 'l14', 'l23', 'l34'], ['P', 'T12', 'T23', 'T34'])
    >>> construction_record(synthesize_serial(C, seed=0, components=4))["statement"]
    'four joints: each T_ij = C·w_ij lies on the line through the other two joints'
    """
    with np.errstate(all="ignore"):
        return _construction_record(result)


def _construction_record(result):
    count = result.elements.shape[-2]
    if count in (3, 4):  # what the earlier papers state for three and four components
        return _few_components_record(result, count)
    if count != 5:  # the paper's construction (Secs. 5.1-5.3) is for five components
        return None
    kind = result.kind
    n = result.normalization
    M_w, E_w = result.whitened
    M_w = M_w / np.trace(M_w)
    names = kind.names
    given = result.construction
    if given is not None:
        perm = np.arange(5)
        items = dict(given)
        items["e5"] = E_w[4]
    else:
        perm = _best_roles(kind, M_w, E_w)
        items = _items_for_roles(M_w, E_w, perm)
    el_inv = kind.element_map_inv(n)
    co_inv = kind.co_element_map_inv(n)
    raw = {}
    for key in ("f12", "f34", "f23", "f14"):
        raw[key] = matvec(co_inv, items[key])
    for key in ("g12", "g34", "g23", "p", "e5"):
        raw[key] = matvec(el_inv, items[key])
    M = np.asarray(result.target, float)
    gamma = float(ratio(M, kind.unit_co(raw["f12"]), kind.unit_co(raw["f34"]), kind.unit(raw["e5"]),
                        kind.unit_co(raw["f23"])))
    roles = {names[r]: names[int(perm[r])] for r in range(5)}
    lines, points = {}, {}
    record = {LINES: lines, POINTS: points}
    for name, key in _RECORDED[kind]:
        geometry = kind.co_element if key in _CO_ITEMS else kind.element
        record[geometry][name] = geometry.as_written(raw[key])
    return {"roles": roles, "lines": lines, "points": points,
            "ratio": gamma if np.isfinite(gamma) else None}
