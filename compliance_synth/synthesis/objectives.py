"""Objectives and workspace limits for choosing among admissible candidates, in bulk.

Candidates arrive as whitened homogeneous elements ``E`` ``(S, N, n, 3)`` with values ``v``
``(S, N, n)`` (``M_w = Σ v e eᵀ``).  Metrics are "larger is better":

* ``spread`` (the default, :func:`sampler.score`): degeneracy over reach² — well-spread and near
  the centre;
* ``compact``: minus the radius of the smallest circle containing the joints (serial) or the
  attachment points (parallel), in the given frame;
* ``balanced``: minus the ratio of the largest to the smallest value;
* ``robust``: the smallest leverage ``v_i e_iᵀ M⁻¹ e_i`` — the margin to the nearest boundary of
  the realization inequalities (Eq. 21/24), see :mod:`quality`.
"""
from __future__ import annotations

import math

import numpy as np

from compliance_synth.behaviour.duality import PARALLEL, SERIAL
from compliance_synth.design.attachments import least_spring_length, spring_attachments
from compliance_synth.design.conflicts import clearance_of, folded_back, near_pairs, segment_pairs_meet
from compliance_synth.design.options import OBJECTIVES
from compliance_synth.design.quality import enclosing_radius
from compliance_synth.errors import NoMechanismError
from compliance_synth.geometry.screws import line_from_wrench, point_from_twist
from compliance_synth.numerics.linalg3 import cholesky3, solve_lower3
from compliance_synth.synthesis.naming import candidate_order, given_frame
from compliance_synth.synthesis.sliding import SLIDE_PASSES, SLIDE_STEPS, pair_conflicts, slide_candidates
from compliance_synth.tolerances import CROSSING_MARGIN

__all__ = ["metric", "within_workspace",
           "check_budget", "candidate_units", "crossing_units", "WORK_BUDGET", "CHUNK_UNITS", "conflict_counts", "occupied_points"]

# Candidates are evaluated in chunks of at most this many units (a unit: one component of one
# candidate against one workspace vertex), so that the temporary arrays stay near 100 MB whatever
# the spec asks (an evaluation holds some ten float arrays of that many entries).  The chunks do
# not change any number: every candidate is computed by itself, in the same order of operations.
CHUNK_UNITS = 1 << 20
# The largest work a spec may ask, in units of about one candidate evaluation of five components
# (or one candidate-vertex test against a workspace): a count, never a time, so that the answer
# is the same on every machine.  A spec's work is its candidates (9 × samples × designs) times the
# units each costs (:func:`candidate_units`: components, workspace vertices, the compact
# objective, avoid_crossings).  The default rounds against a polygon of 256 vertices (the most a
# spec may give) are 0.6 million; ``samples: 8000`` there is 18.4 million, ``samples: 1000000``
# without a workspace 9 million.  Measured on a shared 2-core machine: some 1.2 million a second
# (serial), 0.6 million (parallel), 0.7 to 1 million with avoid_crossings.
WORK_BUDGET = 20_000_000


def workspace_vertices(workspace) -> int:
    """The vertices a candidate is tested against.

    Parameters
    ----------
    workspace : Workspace or None
        The region candidates must fit in (None: no limit).

    Returns
    -------
    int
        A polygon's vertex count; 1 for a box's or disk's closed-form test, or no workspace.
    """
    if workspace is None or workspace.vertices is None:
        return 1
    return int(len(workspace.vertices))


def compact_units(points: int) -> int:
    """The work of the ``compact`` metric per candidate, in candidate evaluations.

    The smallest enclosing circle of ``points`` points, tested over their triples against every
    point, grows like points⁴; five joints are one unit, ten attachment points (five springs) 16,
    sixteen (eight springs) 105 (measured: about 3,200 such candidates a second on a shared 2-core
    machine).

    Parameters
    ----------
    points : int
        The points a candidate occupies (:func:`occupied_points`).

    Returns
    -------
    int
        At least 1.
    """
    return max(1, round((points / 5) ** 4))


def occupied_points(kind, components: int) -> int:
    """The points ``components`` components occupy (the ``compact`` metric's).

    Parameters
    ----------
    kind : ElementKind
    components : int

    Returns
    -------
    int
        One per joint, two attachment points per spring.
    """
    return components * _POINTS_PER[kind]


def crossing_units(kind, components: int, fixed_names=()) -> int:
    """What counting a candidate's conflicts (``avoid_crossings``) costs, in candidate evaluations.

    Springs: their segments slid over every pair, ``2 n²`` (measured: 48 µs a candidate of five
    springs, 140 µs of eight, where a plain candidate costs 1–2.5 µs).  A chain: ``2``, its
    clearances only; when a fixed joint takes an inner name (J2..J(n−1)) its links are tested over
    the orders of the free joints, ``2 + (n − k)!/10`` for ``k`` fixed (measured: 550 µs a
    candidate of eight joints, one fixed).

    Parameters
    ----------
    kind : ElementKind
    components : int
    fixed_names : sequence of str
        The fixed components' names.

    Returns
    -------
    int
        At least 2.

    Examples
    --------
    >>> crossing_units(PARALLEL, 8), crossing_units(SERIAL, 8), crossing_units(SERIAL, 8, ("J2",))
    (128, 2, 506)
    """
    from math import factorial

    if kind is PARALLEL:
        return 2 * components * components
    names = kind.names_of(components)
    if any(nm in names[1:-1] for nm in fixed_names):
        return 2 + factorial(components - len(fixed_names)) // 10
    return 2


def candidate_units(workspace, objective=None, points=5, components=5, crossings=1):
    """The work of one candidate, in :data:`WORK_BUDGET`'s units (a Fraction).

    ``max(n, 5) / 5 × compact × (vertices + crossings − 1)``: the components beyond five (every
    test is elementwise over them), the ``compact`` metric's units (:func:`compact_units`), the
    workspace's vertices (a disk, or none, counts as one) and the conflicts counted with
    ``avoid_crossings`` (:func:`crossing_units`; 1 without), which add to the workspace test.

    Parameters
    ----------
    workspace : Workspace or None
    objective : str or None
    points : int
        :func:`occupied_points` of the mechanism.
    components : int
    crossings : int
        :func:`crossing_units` with avoid_crossings, else 1.

    Returns
    -------
    fractions.Fraction

    Examples
    --------
    >>> candidate_units(None), candidate_units(None, components=8, crossings=128)
    (Fraction(1, 1), Fraction(1024, 5))
    """
    from fractions import Fraction

    compact = compact_units(points) if objective == "compact" else 1
    return Fraction(max(int(components), 5), 5) * compact * (workspace_vertices(workspace) + int(crossings) - 1)


def check_budget(candidates, workspace, errors, objective=None, points=5, components=5, crossings=1,
                 designs=1) -> None:
    """Refuse a search whose work exceeds :data:`WORK_BUDGET` (a count, the same on every machine).

    The work is ``candidates`` evaluations times :func:`candidate_units`, whatever the options
    (with a workspace or without).

    Parameters
    ----------
    candidates : int
        Candidate evaluations over all rounds (and designs).
    workspace : Workspace or None
        The region candidates must fit in (None: no limit).
    errors : list
        Per spec, None while pending; every pending spec gets the :class:`NoMechanismError` (exit 3,
        field ``samples``) in place.
    objective : str or None
    points : int
        :func:`occupied_points` of the mechanism.
    components : int
    crossings : int
        :func:`crossing_units` with ``avoid_crossings``, else 1.
    designs : int
        The designs asked (``candidates`` counts them): the largest ``samples`` named is per design.

    Returns
    -------
    None
    """

    units = candidate_units(workspace, objective, points, components, crossings)
    work = int(candidates) * units
    if work <= WORK_BUDGET:
        return
    why = _budget_reason(int(candidates), units, workspace, objective, points, components, crossings, designs)
    largest = int(WORK_BUDGET / (9 * int(designs) * units))
    fix = (f"lower samples: (each sample is 9 candidates over the two rounds: at most {largest} here)"
           if largest >= 1 else "even samples: 1 exceeds it: ask fewer designs or components")
    hint = " or give the workspace fewer vertices" if workspace_vertices(workspace) > 1 else ""
    for s in range(len(errors)):
        if errors[s] is None:
            errors[s] = NoMechanismError(f"{why}; {fix}{hint}", "samples")


def _budget_reason(candidates, units, workspace, objective, points, components, crossings, designs):
    """Why a search is beyond the work budget: what each of its candidates costs, in words."""
    vertices = workspace_vertices(workspace)
    compact = compact_units(points) if objective == "compact" else 1
    if compact == 1 and crossings == 1 and components <= 5:  # the workspace alone
        return (f"the search would test {candidates} candidates against a workspace of {vertices} "
                f"{'vertices' if vertices > 1 else 'vertex'}, {float(candidates * units):.3g} candidate-vertex "
                f"tests: beyond the work budget of {WORK_BUDGET:.3g}")
    costs = []
    if components > 5:
        costs.append(f"{components} components (×{components / 5:g})")
    if compact > 1:
        costs.append(f"the compact objective, whose enclosing circle of {points} points costs {compact} "
                     "candidate evaluations each")
    if vertices > 1:
        costs.append(f"a workspace of {vertices} vertices")
    if crossings > 1:
        costs.append(f"avoid_crossings ({crossings} candidate evaluations each)")
    asked = f" ({designs} designs)" if designs > 1 else ""
    return (f"the search would evaluate {candidates} candidates{asked} with " + ", ".join(costs)
            + f": {math.ceil(candidates * units):,} units, beyond the work budget of {WORK_BUDGET:,}")


def _chunked(fn, units, n, *arrays):
    """``fn(n_part, *array_parts)`` ``(s, m)`` over blocks of specs and candidates, joined ``(S, N)``:
    each block at most :data:`CHUNK_UNITS` units, ``units`` per candidate."""
    S, N = arrays[0].shape[:2]
    per = max(1, CHUNK_UNITS // max(int(units), 1))  # candidates per block
    if S * N <= per:
        return fn(n, *arrays)
    rows = max(1, min(S, per // max(N, 1)))  # whole specs at once when they fit
    cols = N if rows > 1 else min(N, per)
    out = None
    for a in range(0, S, rows):
        idx = np.arange(a, min(a + rows, S))
        sub = n.take(idx)
        for b in range(0, N, cols):
            part = fn(sub, *(x[a:a + rows, b:b + cols] for x in arrays))
            if out is None:
                out = np.empty((S, N), dtype=part.dtype)
            out[a:a + rows, b:b + cols] = part
    return out


def _units(workspace, per_component=1, components=5):
    return components * per_component * (workspace_vertices(workspace) + 8)


def _raw(kind, n, E):
    return given_frame(kind, n, E)


def _axes(kind, n, E):
    """Raw axis points (foot from the centre) and unit directions of candidate springs."""
    Er = _raw(kind, n, E)
    foot, d = line_from_wrench(Er)
    c = n.centre[:, None, None, :]
    along = np.einsum("...i,...i->...", c - foot, d)
    return foot + along[..., None] * d, d


def _min_length(n, min_spring_length):
    """Minimum spring length per spec, shaped (S, 1, 1) to broadcast over candidates and springs."""
    return np.zeros((n.ell.shape[0], 1, 1)) + least_spring_length(min_spring_length, n.ell[:, None, None])


def within_workspace(kind, n, E, workspace, min_spring_length=None):
    """Whether every joint lies inside, or every spring can be mounted inside, the workspace.

    Evaluated in chunks of at most :data:`CHUNK_UNITS` units (the numbers do not depend on them).

    Parameters
    ----------
    kind : ElementKind
    n : Normalization
        Of the ``S`` specs.
    E : ndarray, shape (S, N, m, 3)
        Whitened candidate elements.
    workspace : Workspace or None
        The region candidates must fit in (None: no limit).
    min_spring_length : float or None
        Springs: length units (None: :func:`~compliance_synth.design.attachments.least_spring_length`, ℓ/4).

    Returns
    -------
    ndarray of bool, shape (S, N)
    """
    if workspace is None:
        return np.ones(E.shape[:2], bool)
    return _chunked(lambda sub, Ep: _within(kind, sub, Ep, workspace, min_spring_length),
                    _units(workspace, _WORKSPACE_UNITS[kind], E.shape[2]), n, E)


def _within(kind, n, E, workspace, min_spring_length):
    return _INSIDE[kind](kind, n, E, workspace, min_spring_length)


def _joints_inside(kind, n, E, workspace, min_spring_length):
    """``(S, N)``: every joint inside the workspace."""
    return np.all(workspace.contains(point_from_twist(_raw(kind, n, E))), axis=-1)


def _springs_inside(kind, n, E, workspace, min_spring_length):
    """``(S, N)``: every spring has both attachment points inside, at least the minimum length apart."""
    p, d = _axes(kind, n, E)
    _, ok = spring_attachments(p, d, n.ell[:, None, None], workspace, _min_length(n, min_spring_length))
    return np.all(ok, axis=-1)


def _joint_points(kind, n, E, workspace, min_spring_length):
    """The joints ``(S, N, m, 2)``: what a chain occupies."""
    return point_from_twist(_raw(kind, n, E))


def _attachment_points(kind, n, E, workspace, min_spring_length):
    """The attachment points ``(S, N, 2 m, 2)``: what a suspension occupies."""
    p, d = _axes(kind, n, E)
    att, _ = spring_attachments(p, d, n.ell[:, None, None], workspace, _min_length(n, min_spring_length))
    return att.reshape(*att.shape[:2], -1, 2)


def _compact_work(kind, workspace):
    """Units per component of the ``compact`` metric: every pair and triple of the joints, or of
    the attachment points as :func:`spring_attachments` finds them (a chord per vertex)."""
    return _COMPACT_WORK[kind](workspace)


def metric(objective, kind, n, Mn, E, v, workspace=None, min_spring_length=None):
    """The metric of each candidate for ``objective`` (larger is better), in chunks.

    Parameters
    ----------
    objective : {"compact", "balanced", "robust"}
        (``spread`` is :func:`sampler.score`.)
    kind : ElementKind
    n : Normalization
        Of the ``S`` specs.
    Mn : ndarray, shape (S, 3, 3)
        The whitened targets over their trace.
    E : ndarray, shape (S, N, m, 3)
        Whitened candidate elements.
    v : ndarray, shape (S, N, m)
        Their values (``Mn = Σ v e eᵀ``).
    workspace : Workspace or None
    min_spring_length : float or None

    Returns
    -------
    ndarray, shape (S, N)

    Raises
    ------
    ValueError
        An unknown objective.
    """
    if objective not in OBJECTIVES[1:]:
        raise ValueError(f"unknown objective {objective!r} (expected one of {', '.join(OBJECTIVES)})")
    per = _compact_work(kind, workspace) if objective == "compact" else 1
    Mi = np.broadcast_to(np.arange(E.shape[0])[:, None], E.shape[:2])  # which spec: Mn follows the chunk

    def part(sub, Ep, vp, ip):
        return _metric(objective, kind, sub, Mn[ip[:, 0]], Ep, vp, workspace, min_spring_length)

    return _chunked(part, E.shape[2] * per, n, E, v, Mi)


def _metric(objective, kind, n, Mn, E, v, workspace, min_spring_length):
    if objective == "robust":
        L = cholesky3(Mn)[:, None, None]  # (S, 1, 1, 3, 3)
        U = solve_lower3(L, E)
        return np.min(v * np.einsum("...i,...i->...", U, U), axis=-1)
    if objective == "balanced":
        Er = _raw(kind, n, E)
        raw_v = v * kind.scale(Er) ** 2
        return -(raw_v.max(-1) / raw_v.min(-1))
    if objective == "compact":
        return -enclosing_radius(_OCCUPIED[kind](kind, n, E, workspace, min_spring_length))
    raise ValueError(f"unknown objective {objective!r} (expected one of {', '.join(OBJECTIVES)})")


def conflict_counts(kind, n, E, selection):
    """The conflicts of each candidate, in chunks.

    Pairs of joints, or of two springs' attachment points, closer than the clearance; crossing
    links or springs (:mod:`conflicts`).  Conflicts among fixed components only are the designer's
    choice and not counted (the file still warns of them).  ``selection`` gives the clearance
    (``min_clearance``, default :data:`conflicts.DEFAULT_CLEARANCE` ℓ), the springs' mounting
    (workspace, minimum length, the fixed springs' given points) and the fixed joints' names.  A
    chain's links follow the names :func:`naming.assign_free_names` gives (the shortest chain).  When
    no fixed joint takes an inner name (J2..J(n−1)) they are not tested: a shortest chain whose inner
    joints may be renamed never crosses itself (two crossing links uncrossed, by reversing the
    stretch between them, make it shorter), and three collinear joints are below the degeneracy bar.

    Parameters
    ----------
    kind : ElementKind
    n : Normalization
        Of the ``S`` specs.
    E : ndarray, shape (S, N, m, 3)
        Whitened candidate elements, slots in fixed-first order.
    selection : choice.Selection

    Returns
    -------
    ndarray of int, shape (S, N)
    """
    m = E.shape[2]
    units, count = _CONFLICTS[kind](kind, selection, m)
    return _chunked(lambda sub, Ep: count(kind, sub, Ep, selection), units, n, E)


def _chain_conflict_plan(kind, selection, m):
    """The work per candidate and the counting function of a chain's conflicts: its links are
    tested only when a fixed joint takes an inner name (:func:`conflict_counts`)."""
    from functools import partial
    from math import factorial

    names = kind.names_of(m)
    inner = any(nm in names[1:-1] for nm in selection.fixed_names)
    units = m * m * (factorial(m - len(selection.fixed_names)) if inner else 1)
    return units, partial(_chain_conflicts, inner=inner)


def _suspension_conflict_plan(kind, selection, m):
    """The work per candidate and the counting function of a suspension's conflicts: the
    attachments as :func:`within_workspace` finds them (a chord per spring and vertex), then pairs."""

    slide = 4 * m * m * (1 + SLIDE_PASSES * (len(SLIDE_STEPS) + 1))  # the pairs of each trial offset
    return max(slide, _units(selection.workspace, 4, m)), _suspension_conflicts


def _conflict_frame(n, E, selection):
    """What both kinds' counts share: clearance and crossing margin ``(S, 1, 1)``, the pairs
    ``i < j`` of slots and which of them count (not both fixed)."""

    ell = n.ell[:, None, None]
    m, k = E.shape[2], len(selection.fixed_names)
    i, j = np.triu_indices(m, 1)
    free = j >= k  # pairs of fixed components only are the designer's choice: not counted
    return clearance_of(selection.min_clearance, ell), CROSSING_MARGIN * ell, m, k, i, j, free


def _chain_conflicts(kind, n, E, selection, inner):
    """``(S, N)``: joints closer than the clearance, and (``inner``) crossing or folded-back links."""

    clearance, margin, m, k, i, j, free = _conflict_frame(n, E, selection)
    raw = _raw(kind, n, E)
    pts = point_from_twist(raw)  # (S, N, m, 2), slot order
    count = (near_pairs(pts[..., i, :], pts[..., j, :], clearance) & free).sum(-1)
    if inner:
        order = candidate_order(kind, n, E, selection.fixed_names, raw)
        chain = np.take_along_axis(pts, order[..., None], axis=-2)
        moved = order >= k  # the joints of the chain that are free
        a, b = np.triu_indices(m - 1, 2)  # links a and b, not consecutive
        some = moved[..., a] | moved[..., a + 1] | moved[..., b] | moved[..., b + 1]
        count = count + (segment_pairs_meet(chain[..., a, :], chain[..., a + 1, :], chain[..., b, :],
                                            chain[..., b + 1, :], margin) & some).sum(-1)
        some = moved[..., :-2] | moved[..., 1:-1] | moved[..., 2:]
        count = count + (folded_back(chain[..., :-2, :], chain[..., 1:-1, :], chain[..., 2:, :],
                                     margin) & some).sum(-1)
    return count


def _suspension_conflicts(kind, n, E, selection):
    """``(S, N)``: pairs of springs whose attachment points are closer than the clearance, or
    whose segments between them meet, the free springs' segments slid off conflicts first
    (:mod:`sliding`, as the result's attachments are)."""

    clearance, margin, m, k, i, j, free = _conflict_frame(n, E, selection)
    ell = n.ell[:, None, None]
    p, d = _axes(kind, n, E)
    if selection.fixed_points is not None and len(selection.fixed_points):
        p = p.copy()
        p[..., :len(selection.fixed_points), :] = selection.fixed_points  # the given points, as written
    att, _ = spring_attachments(p, d, ell, selection.workspace, _min_length(n, selection.min_spring_length))
    att = slide_candidates(kind, n, E, selection, p, d, att, clearance[..., 0], margin[..., 0])
    return (pair_conflicts(att[..., i, :, :], att[..., j, :, :], clearance, margin) & free).sum(-1)


# What differs between the kinds: which test says a candidate fits the workspace, and its work
# per component (a joint against each vertex; a spring's chord and two attachment points); what
# a candidate occupies (the compact metric's points) and its work; how conflicts are counted.
_INSIDE = {SERIAL: _joints_inside, PARALLEL: _springs_inside}
_WORKSPACE_UNITS = {SERIAL: 1, PARALLEL: 4}
_OCCUPIED = {SERIAL: _joint_points, PARALLEL: _attachment_points}
_POINTS_PER = {SERIAL: 1, PARALLEL: 2}
_COMPACT_WORK = {SERIAL: lambda workspace: 40, PARALLEL: lambda workspace: 4 * (workspace_vertices(workspace) + 8) + 200}
_CONFLICTS = {SERIAL: _chain_conflict_plan, PARALLEL: _suspension_conflict_plan}
