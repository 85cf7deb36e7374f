"""Which free component takes which name, after synthesis (serial: the shortest chain; parallel:
axes in order of their angle).

The sampler returns free elements in no particular order; the names J1..Jn / S1..Sn are given here
by a rule that is the same in any frame and units, and on every machine (no trigonometry).
"""
from __future__ import annotations

import functools
import itertools

import numpy as np

from compliance_synth.behaviour.duality import PARALLEL, SERIAL, ElementKind
from compliance_synth.numerics.compensated import two_product
from compliance_synth.tolerances import RELATIVE_TIE

__all__ = ["assign_free_names", "candidate_order", "given_frame"]


def assign_free_names(kind: ElementKind, E_raw, E_w, fixed_names):
    """Which slot takes each name: fixed components keep theirs; free ones take the rest.

    Rule: serial — the assignment giving the shortest chain J1→…→Jn (sum of link lengths); a
    chain and its reverse are equally long, so among chains within a relative 1e-9 of the
    shortest the one whose J1 has the smallest whitened x wins (the whitened frame does not
    move with the given frame, so the choice is the same in any frame and units);
    parallel — free springs in order of axis angle in [0, π).

    Parameters
    ----------
    kind : duality.ElementKind
    E_raw : ndarray, shape (S, n, 3)
        Unit elements in the given frame, in slot order (fixed first).
    E_w : ndarray, shape (S, n, 3)
        The same in the whitened frame.
    fixed_names : sequence of str
        The names of the fixed components, in slot order.

    Returns
    -------
    ndarray of int, shape (S, n)
        The slot index taking J1..Jn / S1..Sn.

    Examples
    --------
    Three joints at (0, 0), (2, 0) and (1, 0.1) chain as slots 0, 2, 1; three springs along
    90°, 0° and 45° take S1..S3 by angle (in this example the whitened frame is the given one):

    >>> from compliance_synth.behaviour.duality import PARALLEL, SERIAL
    >>> from compliance_synth.geometry.screws import twist_from_point, wrench_from_line
    >>> E = twist_from_point([[[0.0, 0.0], [2.0, 0.0], [1.0, 0.1]]])
    >>> assign_free_names(SERIAL, E, E, ()).tolist()
    [[0, 2, 1]]
    >>> W = wrench_from_line(np.zeros((1, 3, 2)), [[[0.0, 1.0], [1.0, 0.0], [1.0, 1.0]]])
    >>> assign_free_names(PARALLEL, W, W, ()).tolist()
    [[1, 2, 0]]
    """
    S, n = E_raw.shape[:2]
    k = len(fixed_names)
    names = list(kind.names_of(n))
    free_idx = [i for i, nm in enumerate(names) if nm not in fixed_names]
    base = np.zeros(n, dtype=int)
    for slot, nm in enumerate(fixed_names):
        base[names.index(nm)] = slot
    return _ORDER[kind](E_raw, E_w, base, free_idx, k)


def _chain_order(E_raw, E_w, base, free_idx, k):
    """Serial: the shortest chain, ties to the smallest whitened x of J1 (:func:`assign_free_names`)."""
    S, n = E_raw.shape[:2]
    pts = np.stack([-E_raw[..., 1], E_raw[..., 0]], axis=-1)  # (S, n, 2)
    table, links = _chain_tables(tuple(base.tolist()), tuple(free_idx), k)
    diff = pts[:, :, None, :] - pts[:, None, :, :]
    dist = np.sqrt(diff[..., 0] ** 2 + diff[..., 1] ** 2).reshape(S, n * n)
    length = dist[:, links].sum(-1)  # (S, P)
    tied = length <= length.min(axis=1, keepdims=True) * (1.0 + RELATIVE_TIE)
    first_x = -E_w[..., 1][:, table[:, 0]]  # whitened x of the joint taking J1, (S, P)
    return table[np.argmin(np.where(tied, first_x, np.inf), axis=1)]


def _angle_order(E_raw, E_w, base, free_idx, k):
    """Parallel: the free springs in order of axis angle in [0, π) (:func:`assign_free_names`)."""
    order = np.tile(base, (E_raw.shape[0], 1))
    order[:, free_idx] = np.argsort(_angle_ranks(E_raw[:, k:, :2]), axis=-1, kind="stable") + k
    return order


def _angle_ranks(d):
    """Rank of each direction ``d`` ``(S, m, 2)`` by its angle in [0, π) (a line's direction up
    to sign), ties by index: the number of directions before it.  Decided by the signs of cross
    products, formed with error-free products (no ``arctan2``, whose last bits depend on the
    CPU's SIMD kernels), so the order is the same on every machine."""
    flip = (d[..., 1] < 0) | ((d[..., 1] == 0) & (d[..., 0] < 0))
    d = np.where(flip[..., None], -d, d)
    a, b = d[:, :, None, :], d[:, None, :, :]  # a: direction j, b: direction i
    p, e = two_product(a[..., 0], b[..., 1])
    q, f = two_product(a[..., 1], b[..., 0])
    cross = (p - q) + (e - f)  # sign of a × b: > 0 when j's angle is smaller than i's
    m = d.shape[1]
    earlier = np.arange(m)[:, None] < np.arange(m)[None, :]
    before = (cross > 0) | ((cross == 0) & earlier)
    return before.sum(axis=1)


@functools.lru_cache(maxsize=None)
def _chain_tables(base, free_idx, k):
    """Every assignment of the free slots to the free names, ``(P, n)``, and the index of each
    of its ``n − 1`` links in a flattened n×n distance table, ``(P, n − 1)``."""
    n = len(base)
    perms = np.array(list(itertools.permutations(range(k, n)))).reshape(-1, n - k)  # (P, n-k)
    table = np.tile(np.array(base), (len(perms), 1))
    table[:, list(free_idx)] = perms
    table.setflags(write=False)
    links = table[:, :-1] * n + table[:, 1:]
    links.setflags(write=False)
    return table, links


_ORDER = {SERIAL: _chain_order, PARALLEL: _angle_order}  # the naming rule of each kind


def given_frame(kind, n, E):
    """Whitened candidate elements ``(S, N, m, 3)`` back in the given frame (the inverse whitening
    map of each spec's normalization ``n``)."""
    B_inv = kind.element_map_inv(n)  # (S, 3, 3)
    return np.einsum("sij,snmj->snmi", B_inv, E)


def candidate_order(kind, n, E, fixed_names, raw=None):
    """The slot of each name the candidates will have (:func:`naming.assign_free_names`).

    Parameters
    ----------
    kind : ElementKind
    n : Normalization
        Of the ``S`` specs.
    E : ndarray, shape (S, N, m, 3)
        Whitened candidate elements, slots in fixed-first order.
    fixed_names : sequence of str
    raw : ndarray, shape (S, N, m, 3), optional
        ``E`` in the given frame, if already computed.

    Returns
    -------
    ndarray of int, shape (S, N, m)
        For each name J1..Jn / S1..Sn in order, its slot.
    """
    m = E.shape[2]
    raw = given_frame(kind, n, E) if raw is None else raw
    return assign_free_names(kind, kind.unit(raw).reshape(-1, m, 3), kind.unit(E).reshape(-1, m, 3),
                             list(fixed_names)).reshape(E.shape[:3])
