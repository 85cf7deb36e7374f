"""Stage 3 of :func:`synthesis.synthesize`: choosing the free components in bulk.

Seeded rounds of tight-frame candidates (:mod:`sampler`), each judged for spread (degeneracy,
:func:`sampler.score`), the workspace and an objective (:mod:`objectives`); the best acceptable
one is kept, or the reason none was (exit 3) is said in the user's terms.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from compliance_synth.behaviour.duality import PARALLEL, SERIAL
from compliance_synth.design.attachments import least_spring_length
from compliance_synth.design.options import disk_radius_needed
from compliance_synth.errors import NoMechanismError
from compliance_synth.geometry.circle import circle_chains, tangent_suspensions
from compliance_synth.geometry import moment_sites
from compliance_synth.numerics.linalg3 import cholesky3, matvec, solve_lower3
from compliance_synth.synthesis import objectives, sampler
from compliance_synth.synthesis.remainder import (cone_directions_at, cone_matrix, conjugate_pair,
                                                  four_component_condition, last_row_margins, orthonormal_pair)
from compliance_synth.tolerances import CONJUGATE_TOL, REACH_LIMIT
__all__ = ["ROUNDS", "BLOCK", "Selection", "rounds_of", "choose_free", "search_last", "AT_INFINITY_TYPE"]

# Candidates per spec in successive rounds; a spec moves on only while no candidate of the
# previous round was acceptable.  16 suffice for nearly every spec in the envelope.
ROUNDS = (16, 256, 4096)


def rounds_of(options):
    """Candidates per round (:data:`ROUNDS`, or ``samples`` then 8 × ``samples``; 256 then 2048 with
    an objective or a workspace) of a synthesis' :class:`~compliance_synth.design.options.SynthesisOptions`."""
    if options.samples is not None:
        return (int(options.samples), 8 * int(options.samples))
    if options.objective not in (None, "spread") or options.workspace is not None:
        return (256, 2048)
    return ROUNDS


@dataclass(frozen=True)
class Selection:
    """How the free sampler chooses among admissible candidates: the synthesis' options
    (:class:`~compliance_synth.design.options.SynthesisOptions`) and what the stages found before it."""

    options: object
    ranks: np.ndarray | None = None
    fixed_names: tuple = ()  # in slot order
    fixed_points: np.ndarray | None = None  # parallel: the fixed springs' given points (k, 2), slot order

    @property
    def objective(self):
        """The objective (None for ``spread``, the default)."""
        return None if self.options.objective == "spread" else self.options.objective

    @property
    def workspace(self):
        return self.options.workspace

    @property
    def min_spring_length(self):
        return self.options.min_spring_length

    @property
    def min_clearance(self):
        """In length units (None: conflicts.DEFAULT_CLEARANCE ℓ)."""
        return self.options.min_clearance

    @property
    def avoid_crossings(self):
        """Prefer candidates without conflicts (objectives.conflict_counts)."""
        return bool(self.options.avoid_crossings)

    @property
    def rounds(self):
        return rounds_of(self.options)


def choose_free(kind, M_w, n, fw, seeds, waived, mask, errors, selection, components=5, warnings=None):
    """Tight-frame candidates, the best acceptable kept (``sampler``, ``objectives``).

    ``mask`` ``(S, C(n, 3))``: triples (slot order) whose degeneracy is not judged.  Returns the
    chosen whitened unit elements ``(S, n, 3)``, slots in fixed-first order, and their values on
    those unit elements ``(S, n)`` (in the frame of ``M_w / trace``).

    With ``selection.avoid_crossings`` candidates without conflicts come first; a spec moves on to
    the next round while its pick has conflicts, and when none of its rounds has a candidate
    without, it keeps the one with the fewest, saying so in ``warnings[s]``.

    Parameters
    ----------
    kind : ElementKind
    M_w : ndarray, shape (S, 3, 3)
        The whitened targets.
    n : Normalization
        Of the ``S`` specs.
    fw : ndarray, shape (S, k, 3)
        The whitened fixed unit elements.
    seeds : sequence of int, length S
    waived : ndarray of bool, shape (S,)
        Specs whose degeneracy bar is waived (near-coincident fixed components).
    mask : ndarray of bool, shape (S, C(n, 3))
    errors : list, length S
        None while pending; a spec without an acceptable candidate gets its
        :class:`NoMechanismError` (exit 3) in place.
    selection : Selection
    components : int
    warnings : list of list of str, length S, or None

    Returns
    -------
    elements : ndarray, shape (S, components, 3)
        NaN for a spec that failed.
    values : ndarray, shape (S, components)
    """
    S = M_w.shape[0]
    k = fw.shape[1]
    scale = np.trace(M_w, axis1=-2, axis2=-1)[:, None, None]
    Mn = M_w / scale
    free_mask = np.arange(components) >= k
    masked = bool(mask.any())
    rngs = [np.random.default_rng(int(sd)) for sd in seeds]
    chosen = np.full((S, components, 3), np.nan)
    chosen_v = np.full((S, components), np.nan)
    tried = np.zeros(S, int)
    finite_seen = np.zeros(S, int)
    far_seen = np.zeros(S, int)  # usable candidates refused for an element beyond the reach limit
    pending = np.array([errors[s] is None for s in range(S)])
    ranks = selection.ranks if selection.ranks is not None else np.zeros(S, dtype=int)
    judge = _Judge(kind, n, Mn, fw, mask if masked else None, free_mask, waived, selection,
                   determined=k == components - 1 and k <= 3)
    width = k + 1 if components - k <= 2 else max(2, k)  # uniform draws per candidate
    fallback = np.full(S, _UNCOUNTED)  # avoid_crossings: conflicts of the pick kept so far

    def keep(s, found):
        """Spec ``s``'s pick from a search or construction ``(elements, values, conflicts)``, if any."""
        if found is not None:
            chosen[s], chosen_v[s], conf = found
            pending[s] = bool(selection.avoid_crossings and conf > 0)
            fallback[s] = conf

    constructed = np.zeros(S, int)  # chains built: on the circle of R_min (a disk), from a polygon's moments
    circle = kind is SERIAL and k == 0 and _is_disk(selection.workspace)
    if circle:  # a tight disk: the circle's chains first, where the seeded rounds seldom find one
        for s in np.nonzero(pending)[0]:
            if selection.workspace.radius < CIRCLE_FIRST * disk_radius_needed(n.centre[s], float(n.ell[s]),
                                                                                selection.workspace.centre):
                found, constructed[s] = on_circle(judge, s, n, Mn[s], components, selection.workspace, rngs[s],
                                                  int(ranks[s]))
                keep(s, found)
    for count in selection.rounds:
        idx = np.nonzero(pending)[0]
        if idx.size == 0:
            break
        R = int(ranks[idx].max()) + 1
        best = _draw_round(judge, rngs, idx, count, components, width, R, tried, finite_seen, far_seen)
        sc, Eu, v_unit = best[:3]
        pick = np.minimum(ranks[idx], sc.shape[1] - 1)
        ok = np.isfinite(np.take_along_axis(sc, pick[:, None], axis=1)[:, 0])
        if selection.avoid_crossings:  # a pick with conflicts is kept only until a better one is found
            conf = np.take_along_axis(best[4], pick[:, None], axis=1)[:, 0]
            ok &= conf < fallback[idx]
            fallback[idx[ok]] = conf[ok]
        chosen[idx[ok]] = np.take_along_axis(Eu, pick[:, None, None, None], axis=1)[:, 0][ok]
        chosen_v[idx[ok]] = np.take_along_axis(v_unit, pick[:, None, None], axis=1)[:, 0][ok]
        pending[idx[ok]] = fallback[idx[ok]] > 0 if selection.avoid_crossings else False
    searched = np.zeros(S, int)  # directions of the geometric search of the last element
    if components - k == 1 and k >= 4:  # the seeded rounds found no last element at all: search its geometry
        for s in np.nonzero(pending & np.isnan(chosen).all(axis=(-1, -2)))[0]:
            found, searched[s] = search_last(judge, s, Mn[s], fw[s], components, width, int(ranks[s]))
            keep(s, found)
    if circle:
        for s in np.nonzero(pending & np.isnan(chosen).all(axis=(-1, -2)) & (constructed == 0))[0]:
            found, constructed[s] = on_circle(judge, s, n, Mn[s], components, selection.workspace, rngs[s],
                                              int(ranks[s]))
            keep(s, found)
    if kind is PARALLEL and k == 0 and selection.workspace is not None:  # lines touching one circle
        for s in np.nonzero(pending & np.isnan(chosen).all(axis=(-1, -2)))[0]:
            found, constructed[s] = on_tangent_circle(judge, s, n, components, selection.workspace,
                                                      selection.min_spring_length, rngs[s], int(ranks[s]))
            keep(s, found)
    site_lp = np.zeros(S, int)  # polygons: 1 where the site LP found a measure, −1 where it found none
    if kind is SERIAL and k == 0 and _is_polygon(selection.workspace):
        for s in np.nonzero(pending & np.isnan(chosen).all(axis=(-1, -2)))[0]:
            found, constructed[s], site_lp[s] = on_polygon(judge, s, n, Mn[s], components, selection.workspace,
                                                           rngs[s], int(ranks[s]))
            keep(s, found)
    if selection.avoid_crossings:
        _keep_fewest_conflicts(kind, pending, fallback, tried, warnings, judge.determined)
    for s in np.nonzero(pending)[0]:
        errors[s] = NoMechanismError(_not_found(kind, n, s, Mn[s], fw[s], components, selection, int(ranks[s]),
                                                int(tried[s]), int(finite_seen[s]), int(far_seen[s]),
                                                int(searched[s]), int(constructed[s]), int(site_lp[s])))
    return chosen, chosen_v


def _is_disk(workspace):
    return workspace is not None and workspace.kind == "disk"


def _is_polygon(workspace):
    return workspace is not None and workspace.kind == "polygon"


# Chains built on the circle of radius R_min about a disk's centre (:mod:`circle`), per batch, when
# the seeded rounds found no admissible candidate in the disk: one batch, a second only if none of
# the first is admissible.
CIRCLE_BATCHES = (256, 2048)

# Below this R / R_min the circle's chains come before the seeded rounds: there the rounds seldom
# find a chain inside the disk (measured: 5 of 25 targets at 1.10 with five joints, 3 of 25 at 1.25
# with eight) and cost the most.
CIRCLE_FIRST = 1.25


def on_circle(judge, s, n, Mn, components, workspace, rng, rank):
    """Chains of spec ``s`` (serial, no fixed joints, a disk workspace) whose joints lie on the circle
    of radius R_min about the disk's centre (:func:`circle.circle_chains`: exact realizations, every
    compliance positive), each judged as a drawn candidate is (:class:`_Judge`: values, degeneracy,
    reach, workspace as written, objective, conflicts).  ``rng`` the spec's own, continued.

    Returns
    -------
    found : tuple or None
        ``(unit elements (n, 3), values (n,), conflicts)`` of the best acceptable chain.
    count : int
        The chains judged.
    """

    count = 0
    for size in CIRCLE_BATCHES:
        d, _, w, _ = circle_chains(n.centre[s], n.D[s], float(n.c_phi[s]), workspace.centre, components, rng, size,
                                  workspace.radius)
        count += size
        found = _judged_chains(judge, s, n, Mn, d, w, rank)
        if found is not None:
            return found, count
    return None, count


def on_tangent_circle(judge, s, n, components, workspace, min_spring_length, rng, rank):
    """Suspensions of spec ``s`` (parallel, no fixed springs, a disk or polygon workspace) whose lines
    touch one circle (:func:`circle.tangent_suspensions`: exact realizations, every stiffness
    positive): about a disk's centre, where each line crosses a disk of at least the necessary radius
    over at least the minimum spring length (batches of :data:`CIRCLE_BATCHES`); about a polygon's
    bounding-box centre and its vertices' mean (one batch each), where the judge keeps those whose
    every chord fits.  Judged as drawn candidates are.  Returns ``(found, count)`` as :func:`on_circle`."""

    count = 0
    A = PARALLEL.element_map(n.take(np.array([s])))[0]
    length = float(least_spring_length(min_spring_length, n.ell[s]))
    if workspace.kind == "disk":
        tries = [(workspace.centre, workspace.radius, size) for size in CIRCLE_BATCHES]
    else:
        V = np.asarray(workspace.vertices, float)
        tries = []
        for c in (0.5 * (np.min(V, axis=0) + np.max(V, axis=0)), np.mean(V, axis=0)):
            tries.append((c, float(np.sqrt(np.max((V[:, 0] - c[0]) ** 2 + (V[:, 1] - c[1]) ** 2))),
                          CIRCLE_BATCHES[0]))
    for c, radius, size in tries:
        W, k = tangent_suspensions(n.centre[s], n.D[s], float(n.c_phi[s]), c, components, rng, size, radius, length)
        count += size
        E = np.einsum("ij,cnj->cni", A, W)[None]
        v = (k / np.sum(k * np.sum(E[0] * E[0], axis=-1), axis=-1, keepdims=True))[None]
        found = _judged_elements(judge, s, E, v, rank)
        if found is not None:
            return found, count
    return None, count


# Chains built from the target's moments in a polygon (:mod:`moment_sites`), per batch, when the
# seeded rounds found no admissible candidate in it: (site-LP chains, completion chains) of one
# batch, a second batch only if none of the first is admissible.
POLYGON_BATCHES = ((32, 64), (128, 256))


def on_polygon(judge, s, n, Mn, components, workspace, rng, rank):
    """Chains of spec ``s`` (serial, no fixed joints, a polygon workspace) built from the target's
    moments (:mod:`moment_sites`: the site LP's basic solutions with the least weight maximized for
    six joints or more, and the Christoffel completion for every count), each judged as a drawn
    candidate is (:class:`_Judge`: values, degeneracy, reach, workspace as written, objective,
    conflicts).  ``rng`` the spec's own, continued.

    Returns
    -------
    found : tuple or None
        ``(unit elements (n, 3), values (n,), conflicts)`` of the best acceptable chain.
    count : int
        The chains judged.
    lp : int
        1 when the site LP found a measure (a realization by at most six joints at the sites), −1
        when it found none.
    """

    p0, ell = np.asarray(n.centre[s], float), float(n.ell[s])
    sites = moment_sites.candidate_sites(workspace)
    rows = moment_sites.moment_rows(sites, p0, ell)
    b = moment_sites.target_moments(n.D[s], float(n.c_phi[s]), ell)
    tab = moment_sites.site_lp(rows, b)
    lp = 1 if tab is not None else -1
    count = 0
    for lp_count, completion_count in POLYGON_BATCHES:
        chains = []
        support = None
        if tab is not None:
            support = np.nonzero(tab.solution() > 0)[0]  # the phase-1 basic solution: seeds for the completion
            if components >= 6:
                chains += [(sites[i] - p0, w) for i, w in moment_sites.lp_chains(rows, b, tab, components, rng,
                                                                                 lp_count)]
        chains += moment_sites.completion_chains(sites, p0, ell, b, components, workspace, rng, completion_count,
                                                 support)
        if not chains:
            continue
        size = len(chains)
        d = np.stack([c[0] for c in chains])
        w = np.stack([c[1] for c in chains])
        count += size
        found = _judged_chains(judge, s, n, Mn, d, w, rank)
        if found is not None:
            return found, count, lp
    return None, count, lp


def _judged_chains(judge, s, n, Mn, d, w, rank):
    """The best acceptable of constructed chains of spec ``s`` — joints ``d`` ``(size, m, 2)``
    relative to the compliance centre, compliance shares ``w`` ``(size, m)`` — judged as drawn
    candidates are (:class:`_Judge`), or None: ``(unit elements, values, conflicts)``."""
    A = n.twist_map[s]
    size, components = d.shape[:2]
    E = np.empty((1, size, components, 3))
    # the whitened twist of a joint at p: [H R₉₀(p − p₀), 1] (frames: A = [[H, Hτ], [0, 1]])
    E[0, ..., 0] = A[0, 0] * d[..., 1] - A[0, 1] * d[..., 0]
    E[0, ..., 1] = A[1, 0] * d[..., 1] - A[1, 1] * d[..., 0]
    E[0, ..., 2] = 1.0
    v = (w * Mn[2, 2])[None]
    return _judged_elements(judge, s, E, v, rank)


def _judged_elements(judge, s, E, v, rank):
    """The best acceptable of constructed whitened elements ``E`` ``(1, size, m, 3)`` with values ``v``
    ``(1, size, m)`` (``Mn = Σ v e eᵀ``) of spec ``s``, judged as drawn candidates are, or None."""
    good = np.all(np.isfinite(E), axis=(-1, -2)) & np.all(np.isfinite(v), axis=-1)
    E = np.where(good[..., None, None], E, np.nan)
    v = np.where(good[..., None], v, np.nan)
    sc, Eu, v_unit, _, conflicts, _ = judge.elements(np.array([s]), E, v)
    best = _merge(None, sc, Eu, v_unit, 0, rank + 1, conflicts)
    pick = min(rank, best[0].shape[1] - 1)
    if not np.isfinite(best[0][0, pick]):
        return None
    conf = int(best[4][0, pick]) if conflicts is not None else 0
    return best[1][0, pick], best[2][0, pick], conf


def _draw_round(judge, rngs, idx, count, components, width, R, tried, finite_seen, far_seen):
    """One round of ``count`` candidates for the specs ``idx``, drawn and judged in blocks of at most
    :data:`BLOCK`; the ``R`` best kept (:func:`_merge`); ``tried``, ``finite_seen`` and ``far_seen``
    counted in place."""
    best = None
    for start in range(0, count, BLOCK):  # one block for every round of at most BLOCK candidates
        c = min(BLOCK, count - start)
        gauss = np.empty((idx.size, c, components, 3))
        unif = np.empty((idx.size, c, width))
        for j, s in enumerate(idx):
            rngs[s].standard_normal(out=gauss[j])
            rngs[s].random(out=unif[j])
        sc, Eu, v_unit, finite, conflicts, far = judge(idx, gauss, unif)
        tried[idx] += c
        finite_seen[idx] += finite
        far_seen[idx] += far
        best = _merge(best, sc, Eu, v_unit, start, R, conflicts)
    return best


# The geometric search of the last element (one free of n ≥ 5, when the seeded rounds found none):
# a grid over every direction its whitened row can take (the hemisphere, k ≥ 5 fixed; the real
# cone dᵀQd = 0, k = 4), then zooms around the directions nearest to admissible.
LAST_GRID = (64, 4096)  # cube-face points per axis (3·64² = 12,288 directions); points on the cone
LAST_ZOOMS = 6  # zoom levels after the grid, each cell a quarter of the last
LAST_KEEP = 8  # directions zoomed around per level (the largest margins)
_ZOOM_POINTS = 9  # per axis of a zoom cell (81 directions; 4 × 9 + 1 = 37 on the cone)


def search_last(judge, s, Mn, fw, components, width, rank):
    """The last free element of spec ``s`` (``m = 1``, ``k ≥ 4`` fixed) by the geometry of where its
    row may lie, for a spec whose seeded rounds found none: every direction of a grid (the
    hemisphere of directions for ``k ≥ 5``; the real cone ``dᵀ Q d = 0`` for ``k = 4``), each judged
    as a drawn candidate is (:class:`_Judge`: values, degeneracy, reach, workspace, objective,
    conflicts), then :data:`LAST_ZOOMS` zooms around the :data:`LAST_KEEP` directions of the largest
    margin (:func:`remainder.last_row_margins`: the smallest trace share of any component, > 0
    exactly where every value is).  Deterministic, the same bits on every CPU (no random draws, no
    trigonometry).

    Returns
    -------
    found : tuple or None
        ``(unit elements (n, 3), values (n,), conflicts)`` of the best acceptable direction.
    count : int
        The directions judged.
    """

    u = solve_lower3(cholesky3(Mn)[None, None], fw[None])  # (1, k, 3)
    k = fw.shape[0]
    if k == 4:
        Q = cone_matrix(u)[0]
        t = np.linspace(-1.0, 1.0, LAST_GRID[1] // 2)
        params = np.stack([np.concatenate([t, t]), np.repeat([1.0, -1.0], t.size)], axis=-1)
        directions = lambda p: cone_directions_at(Q, p[:, 0], p[:, 1])  # noqa: E731
        step = 2.0 / (t.size - 1)
    else:
        Q = None
        a, b = np.meshgrid(np.linspace(-1.0, 1.0, LAST_GRID[0]), np.linspace(-1.0, 1.0, LAST_GRID[0]))
        a, b, one = a.reshape(-1), b.reshape(-1), np.ones(a.size)
        params = np.concatenate([np.stack(f, axis=-1) for f in ((a, b, one), (a, one, b), (one, a, b))])
        params = params / np.sqrt(np.sum(params * params, axis=-1, keepdims=True))
        directions = lambda p: p  # noqa: E731
        step = 2.0 / (LAST_GRID[0] - 1)
    count = 0
    for level in range(LAST_ZOOMS + 1):
        d = directions(params)
        gauss, unif = _last_draws(d, k, components, width, Q)
        sc, Eu, v_unit, _, conflicts, _ = judge(np.array([s]), gauss[None], unif[None])
        count += len(d)
        best = _merge(None, sc, Eu, v_unit, 0, rank + 1, conflicts)
        pick = min(rank, best[0].shape[1] - 1)
        if np.isfinite(best[0][0, pick]):
            conf = int(best[4][0, pick]) if conflicts is not None else 0
            return (best[1][0, pick], best[2][0, pick], conf), count
        margins = np.nan_to_num(last_row_margins(u, d[None])[0], nan=-np.inf)
        centres = params[np.argsort(-margins, kind="stable")[:LAST_KEEP]]
        params = _zoom(centres, step, k, orthonormal_pair)
        step /= 4.0
    return None, count


def _zoom(centres, step, k, orthonormal_pair):
    """Grid points within ``step`` of each centre: ``(t, half)`` on the cone (``k = 4``), or unit
    directions of a square cell in the tangent plane (``k ≥ 5``)."""
    offsets = np.linspace(-1.0, 1.0, _ZOOM_POINTS if k > 4 else 4 * _ZOOM_POINTS + 1) * step
    if k == 4:
        t = (centres[:, :1] + offsets[None, :]).reshape(-1)
        return np.stack([t, np.repeat(centres[:, 1], offsets.size)], axis=-1)
    t1, t2 = orthonormal_pair(centres)
    al, be = np.meshgrid(offsets, offsets)
    p = (centres[:, None, :] + al.reshape(1, -1, 1) * t1[:, None, :] + be.reshape(1, -1, 1) * t2[:, None, :])
    p = p.reshape(-1, 3)
    return p / np.sqrt(np.sum(p * p, axis=-1, keepdims=True))


def _last_draws(d, k, components, width, Q=None):
    """The draws that make :func:`sampler.free_candidates` put the last row along ``d`` ``(N, 3)``:
    the first normal draw is ``d`` (``k ≥ 5``; the ``k − 5`` values drawn first at the middle share),
    or, on the cone (``k = 4``), the great circle through ``d`` and ``Q d``'s part orthogonal to it,
    whose root ``d`` is the second (``uniforms[..., 0] ≥ 0.5``)."""
    gauss = np.zeros((len(d), components, 3))
    gauss[:, 0] = d
    if Q is not None:
        qd = d[:, 0:1] * Q[:, 0] + d[:, 1:2] * Q[:, 1] + d[:, 2:3] * Q[:, 2]  # Q d (Q symmetric)
        gauss[:, 1] = qd - np.sum(qd * d, axis=-1, keepdims=True) * d
    unif = np.full((len(d), width), 0.5)
    if Q is not None:
        unif[:, 0] = 0.75
    return gauss, unif


def _keep_fewest_conflicts(kind, pending, fallback, tried, warnings, determined):
    """avoid_crossings: a spec still pending whose rounds found candidates, all with conflicts,
    keeps the one with the fewest, saying so (``pending`` cleared and ``warnings`` added in place)."""
    for s in np.nonzero(pending & (fallback < _UNCOUNTED))[0]:
        pending[s] = False
        warnings[s].append(f"avoid_crossings: none of the {int(tried[s])} candidates searched keeps its free "
                           f"{kind.component}s clear of crossings and of min_clearance; kept the one with the "
                           f"fewest conflicts ({int(fallback[s])}, listed below); "
                           + ("the fixed components determine the rest" if determined
                              else "raise samples: to search further"))


# Candidates drawn and judged at once per spec: a round of more (samples: up to 1,000,000, so
# rounds of up to 8,000,000) is drawn in blocks of this many, each block's normals then its
# uniforms, and only the best candidates are kept between blocks — memory stays near 100 MB per
# spec whatever the budget.  Rounds of at most BLOCK candidates (every default round) draw in one
# block: their numbers are those of drawing the round at once.
BLOCK = 1 << 16
# A conflict count that ranks after any real one (candidates not acceptable; no pick kept yet).
_UNCOUNTED = np.iinfo(np.int64).max


class _Judge:
    """Scores of a block of candidates: admissible (finite, values > 0, every element within the
    reach limit Λ), spread (degeneracy ≥ the bar unless waived or determined by the fixed
    components), inside the workspace, and ranked by the objective.  Returns ``(score, unit
    elements, values on them, finite count, conflict counts, far count)``, score −inf where not
    acceptable, the conflict counts None without ``avoid_crossings`` (:data:`_UNCOUNTED` for
    candidates not acceptable), the far count that of usable candidates with an element beyond Λ."""

    def __init__(self, kind, n, Mn, fw, mask, free_mask, waived, selection, determined):
        self.kind, self.n, self.Mn, self.fw, self.mask = kind, n, Mn, fw, mask
        self.free_mask, self.waived, self.selection, self.determined = free_mask, waived, selection, determined

    def __call__(self, idx, gauss, unif):
        E, v = sampler.free_candidates(self.Mn[idx], self.fw[idx], gauss, unif)
        return self.elements(idx, E, v)

    def elements(self, idx, E, v):
        """The scores of given candidates: whitened elements ``E`` ``(len(idx), N, n, 3)`` with values
        ``v`` ``(len(idx), N, n)`` (``Mn = Σ v e eᵀ``), judged as drawn ones are."""
        kind, selection = self.kind, self.selection
        Eu = kind.unit(E)
        w = self.mask[idx][:, None, :] if self.mask is not None else None
        # Scoring only ranks candidates and compares with DEGENERACY_MIN: single precision suffices.
        sc, deg = sampler.score(kind, Eu.astype(np.float32), self.free_mask, w)
        finite = np.all(np.isfinite(Eu), axis=(-1, -2))
        usable = finite & np.all(v > 0, axis=-1)  # always, for n − k ≥ 3
        far = usable & ~np.all(kind.element.within_reach(Eu), axis=-1)  # docs/definitions.md: reach limit
        usable &= ~far
        if self.determined:  # determined by the fixed components: degeneracy is warned
            acceptable = usable
        else:
            acceptable = ((deg >= sampler.DEGENERACY_MIN) | self.waived[idx][:, None]) & usable
        needed = selection.objective is not None or selection.workspace is not None or selection.avoid_crossings
        sub = self.n.take(idx) if needed else None
        if selection.objective is not None or selection.workspace is not None:
            acceptable &= objectives.within_workspace(kind, sub, E, selection.workspace, selection.min_spring_length)
            if selection.objective is not None:
                sc = objectives.metric(selection.objective, kind, sub, self.Mn[idx], E, v,
                                       selection.workspace, selection.min_spring_length)
        conflicts = None
        if selection.avoid_crossings:  # unacceptable candidates last, whatever their conflicts
            count = objectives.conflict_counts(kind, sub, E, selection)
            conflicts = np.where(acceptable, count, _UNCOUNTED)
        return np.where(acceptable, sc, -np.inf), Eu, v * kind.scale(E) ** 2, finite.sum(-1), conflicts, far.sum(-1)


def _merge(best, sc, Eu, v_unit, start, R, conflicts=None):
    """The ``R`` best candidates so far per spec, in the order a stable sort of all of them by
    descending score gives (ties: the earlier drawn first); with ``conflicts`` (avoid_crossings) by
    fewest conflicts first, then so (the counts carried as a fifth array).  A first block is kept
    whole (its candidates sorted), so a round of one block picks as a sort of the round does."""
    take = lambda a, idx: np.take_along_axis(a, idx.reshape(idx.shape + (1,) * (a.ndim - 2)), axis=1)  # noqa: E731
    order = np.argsort(-sc, axis=1, kind="stable") if conflicts is None else np.lexsort((-sc, conflicts), axis=1)
    keep = order if best is None else order[:, :R]
    block = tuple(take(a, keep) for a in (sc, Eu, v_unit)) + (keep + start,)
    if conflicts is not None:
        block += (take(conflicts, keep),)
    if best is None:
        return block
    both = tuple(np.concatenate([a, b], axis=1) for a, b in zip(best, block))
    keys = (both[3], -both[0]) + (() if conflicts is None else (both[4],))
    rank = np.lexsort(keys, axis=1)[:, :R]
    return tuple(take(a, rank) for a in both)


_WORDS = {3: "three", 4: "four", 5: "five", 6: "six", 7: "seven", 8: "eight"}


def _not_found(kind, n, s, Mn, fw, components, selection, rank, tried, finite, far=0, searched=0, constructed=0,
               site_lp=0):
    """Why no candidate of spec ``s`` was admissible (exit 3), in the user's terms (``far``: usable
    candidates refused for an element beyond the reach limit; ``constructed``: chains built on the
    circle of radius R_min, :func:`on_circle`, or from the moments in a polygon, :func:`on_polygon`,
    whose site LP found a measure, ``site_lp`` 1, or none, −1)."""
    k = fw.shape[0]
    m = components - k
    count = _WORDS[components]
    where = " inside the workspace" if selection.workspace is not None else ""
    why = ""
    if m == 1 and k == 3:
        return _four_component_reason(kind, Mn, fw)
    if m == 1 and k == 2:
        L = cholesky3(Mn)
        _, r, cos = conjugate_pair(solve_lower3(L[None, None], fw[None]))
        head = f"no admissible three-{kind.component} mechanism with these two fixed {kind.component}s: "
        if abs(float(cos[0])) <= CONJUGATE_TOL:  # conjugate: the third is beyond the reach limit
            return (head + f"they are conjugate (e1ᵀ {kind.dual.matrix_symbol} e2 = 0), but the third "
                    + _last_beyond(kind, L, r[0]))
        return (head + f"with three, the fixed ones must be conjugate (e1ᵀ {kind.dual.matrix_symbol} e2 = 0: "
                "whitened elements orthogonal), "
                f"and here the cosine between them is {float(cos[0]):.3g} (tolerance {CONJUGATE_TOL:.0e}); "
                "move one, or fix only one")
    if m == 1:
        shape = "curve" if k == 4 else "region"
        how = (f"{tried} drawn positions and a search of {searched} directions over its whole {shape}"
               if searched else f"{tried} positions searched")
        return (f"no admissible position of the last {kind.component} found{where}: {how} "
                f"on the {shape} where the {k} fixed {kind.component}s leave a rank-one remainder (Eq. "
                f"{kind.sum_eq}); each gave a value ≤ 0, a degenerate configuration or a {kind.component} "
                f"beyond the reach limit Λ = {REACH_LIMIT:.0e} ℓ; move a fixed component or leave one more free")
    if m == 2 and (finite == 0 or far) and not _reachable(finite, far):
        return _AT_INFINITY[kind].format(k=k, fixed=_named(selection.fixed_names), tried=tried,
                                         limit=f"{REACH_LIMIT:.0e}")
    if selection.workspace is not None:
        ws = selection.workspace
        size = (2 * ws.scale if ws.kind == "disk" else ws.scale) / float(n.ell[s])
        why = (_INSIDE[kind].format(count=count) + (f"; the workspace measures {size * float(n.ell[s]):.3g} across [{size:.3g} ℓ, "
                f"ℓ = {float(n.ell[s]):.3g}]") + _disk_feasible(kind, n, s, ws, k, constructed)
               + _polygon_feasible(kind, ws, components, constructed, site_lp))
    elif far:
        why = (f" ({far} of them would put a {kind.component} beyond the reach limit Λ = {REACH_LIMIT:.0e} ℓ "
               "from the centre)")
    elif k:
        why = " (the fixed components leave too little room)"
    return (f"no admissible non-degenerate mechanism{where} found in {sum(selection.rounds)} candidates"
            + why + (f" (design {rank + 1})" if rank else ""))


def _disk_feasible(kind, n, s, ws, k, constructed=0):
    """For a chain in a disk the sampler did not fit: what the exact test says (the disk passed it,
    :func:`options.disk_radius_needed`) — a mechanism exists without fixed joints, so searching
    further can succeed (``constructed``: the chains on the circle of radius R_min judged too, none
    acceptable: degenerate, or refused by the objective's or the workspace's rounding); with fixed
    joints the test is necessary only."""
    if kind is not SERIAL or ws.kind != "disk":
        return ""

    need = disk_radius_needed(n.centre[s], float(n.ell[s]), ws.centre)
    if k:
        return (f"; the disk's radius {ws.radius:.6g} is at least R_min = {need:.6g} (necessary; with fixed joints "
                "not sufficient): not found, not shown impossible")
    built = (f"; none of the {constructed} chains built with their joints on that circle was acceptable"
             if constructed else "")
    return (f"; a mechanism exists (the disk's radius {ws.radius:.6g} ≥ R_min = {need:.6g}: three joints on the circle "
            f"of radius R_min about its centre realize the target){built}, so this is not found, not impossible: "
            "raise samples: to search further")


def _polygon_feasible(kind, ws, components, constructed, site_lp):
    """For a chain without fixed joints in a polygon the sampler did not fit: what the construction
    from the moments found (:func:`on_polygon`) — the site LP's measure is a realization by at most
    six joints in the workspace (Eq. 8), so a miss is not found, never impossible; with fewer than six
    joints such a measure does not always give a chain of that many."""
    if kind is not SERIAL or ws.kind != "polygon" or not site_lp:
        return ""
    if site_lp < 0:
        return (f"; no measure on the workspace's boundary and grid sites has the target's moments either "
                f"(the site LP, Eq. 8), and none of the {constructed} chains built otherwise was acceptable: "
                "not found, not shown impossible")
    built = (f"none of the {constructed} chains of {components} joints built from its moments was acceptable "
             "(degenerate, or refused by the objective's or the workspace's rounding)" if constructed
             else f"no chain of {components} joints could be built from its moments")
    if components < 6:
        return (f"; a chain of six joints exists (compliances on at most six sites in the workspace realize the "
                f"target: the site LP, Eq. 8), but {built}, and one of {components} joints may not exist: "
                "not found, not shown impossible")
    return (f"; a chain exists (compliances on at most six sites in the workspace realize the target: the "
            f"site LP, Eq. 8; near the workspace's limit only degenerate ones may), but {built}: not found, "
            "not impossible; raise samples: to search further")


def _reachable(finite, far):
    """Whether some finite candidate was not refused for the reach limit (``far`` counts the finite
    ones beyond it): then the reason of a failure is not the reach."""
    return finite > far


def _named(names):
    """``"J1"``, ``"J1 and J2"``: the fixed components in a sentence."""
    names = list(names)
    return " and ".join(names) if len(names) <= 2 else ", ".join(names[:-1]) + " and " + names[-1]


def _last_beyond(kind, L, r):
    """Where the last element would be when the fixed components' condition holds but it lies
    beyond the reach limit (or at infinity), from its whitened row ``r`` ``(3,)`` on the Cholesky
    factor ``L``: ``"joint would lie … ℓ from …: it would have to be …"``."""

    with np.errstate(all="ignore"):
        d = float(kind.element.reach(kind.unit(matvec(L, r))))
    at = (f"would lie {d:.3g} ℓ from the {kind.form} centre (whitened), beyond the reach limit Λ = "
          f"{REACH_LIMIT:.0e} ℓ" if np.isfinite(d) else "would be at infinity")
    element, what = AT_INFINITY_TYPE[kind]
    return (f"{kind.component} {at}: it would have to be a {element} ({what}), which csynth does not place yet; "
            f"move a fixed {kind.component} away from the centre")


# What an element at infinity is, and what it is called: the element types csynth does not place yet.
AT_INFINITY_TYPE = {SERIAL: ("prismatic joint", "a point at infinity"),
                    PARALLEL: ("torsional spring", "a pure couple: a line at infinity")}
# Why two free components of a spec were not found when every candidate put one at infinity or
# beyond the reach limit (serial: a fixed joint of a three-joint chain at or near the centre).
_AT_INFINITY = {
    SERIAL: ("no admissible mechanism with revolute joints: with {fixed} this close to the compliance centre "
             "the two free joints would have to be prismatic (points at infinity: each of the {tried} "
             "candidates searched put one beyond the reach limit Λ = {limit} ℓ or at infinity); csynth does not "
             "place prismatic joints yet; move the fixed joint away from the centre"),
    PARALLEL: ("no admissible mechanism with line springs: with {fixed} placed so, each of the {tried} "
               "candidates searched put a free spring beyond the reach limit Λ = {limit} ℓ or at infinity "
               "(a torsional spring, which csynth does not place yet); move a fixed spring")}
# What the workspace asks of the components (the "why" of a workspace search that found none).
_INSIDE = {
    SERIAL: ("; the {count} joints must lie in it around the compliance centre with all "
             "compliances positive (Eq. 21, Sec. 4.4)"),
    PARALLEL: ("; each spring needs both attachment points in it, at least the minimum spring "
               "length apart, with all {count} stiffnesses positive (Eq. 24)")}
def _four_component_reason(kind, Mn, fw):
    """The violated closed-form condition of three fixed components of four (``remainder``)."""

    L = cholesky3(Mn)
    u = solve_lower3(L[None, None], fw[None])
    w, p, unit, product = four_component_condition(u)
    head = (f"no admissible four-{kind.component} mechanism with these three fixed {kind.component}s: "
            "with G the inverse Gram matrix of their whitened unit elements, a fourth exists only if "
            "G12·G13·G23 > 0 and every w_i = G_ii − G_ij·G_ik/G_jk > 0")
    if not product[0] > 0:
        return head + f"; here G12·G13·G23 = {product[0]:.3g}"
    bad = [f"w{i + 1} = {w[0, i]:.3g}" for i in range(3) if not w[0, i] > 0]
    if bad:
        return head + "; here " + ", ".join(bad)
    return head + "; it holds, but the fourth " + _last_beyond(kind, L, np.einsum("k,ki->i", p[0], unit[0]))
