"""``avoid_crossings``: free springs' segments slid along their axes away from conflicts.

A spring's mechanics is its line of action: any segment on the axis realizes the same stiffness.
The segment :func:`attachments.spring_attachments` places (centred near the stiffness centre, or on
the middle of the axis' chord inside a workspace) is moved along the axis by one of
:data:`SLIDE_STEPS` times its half length, spring by spring (greedily, :data:`SLIDE_PASSES`
passes over the springs in name order): a free one moves when an offset has fewer conflicts
against the others as they stand than its present one, to the offset with the fewest (ties: the
smallest, then the positive one).  A move changes only the pairs
the spring is in, so the count never grows.  Inside a workspace an offset is cut to the room the
chord leaves (the segment, of unchanged length, stays on the chord).  Fixed springs keep their
segments around the given point.  Elementwise arithmetic only (portable, the same bits anywhere);
the tests are the sampler's conservative ones (:func:`conflicts.segment_pairs_meet`,
:func:`conflicts.near_pairs`), the exact check on the written file stays the judge.
"""
from __future__ import annotations

import numpy as np

from compliance_synth.design.attachments import least_spring_length, spring_attachments
from compliance_synth.design.conflicts import clearance_of, near_pairs, segment_pairs_meet
from compliance_synth.synthesis.naming import candidate_order
from compliance_synth.tolerances import CROSSING_MARGIN

__all__ = ["SLIDE_STEPS", "SLIDE_PASSES", "slide_room", "pair_conflicts", "slide_segments", "slide_candidates",
           "mounted_attachments"]

# Offsets tried per free spring, in its half lengths, smallest first (argmin keeps the first).
SLIDE_STEPS = (0.0, 1.0, -1.0, 2.0, -2.0, 3.0, -3.0)
# Passes over the free springs (the second catches moves the first made possible).
SLIDE_PASSES = 2


def slide_room(points, directions, attachments, workspace):
    """How far each segment may slide either way along its axis and stay inside the workspace.

    Parameters
    ----------
    points, directions : ndarray, shape (..., 2)
        A point and the unit direction of each axis (as :func:`attachments.spring_attachments` took them).
    attachments : ndarray, shape (..., 2, 2)
        The segments it placed.
    workspace : Workspace or None

    Returns
    -------
    ndarray, shape (...)
        Length units; infinite without a workspace, 0 where the axis misses it.
    """
    if workspace is None:
        return np.full(np.shape(points)[:-1], np.inf)
    _, _, length = workspace.chord(points, directions)
    e = attachments[..., 1, :] - attachments[..., 0, :]
    half = 0.5 * np.sqrt(e[..., 0] * e[..., 0] + e[..., 1] * e[..., 1])
    room = 0.5 * length - half
    return np.where(room > 0, room, 0.0)


def pair_conflicts(A, B, clearance, margin):
    """Whether two springs' segments conflict: attachment points closer than the clearance, or
    segments that meet (conservative, :mod:`conflicts`).

    Parameters
    ----------
    A, B : ndarray, shape (..., 2, 2)
        The two segments.
    clearance, margin : float or ndarray, shape (...)
        Length units.

    Returns
    -------
    ndarray of bool, shape (...)
    """

    out = segment_pairs_meet(A[..., 0, :], A[..., 1, :], B[..., 0, :], B[..., 1, :], margin)
    for x in range(2):
        for y in range(2):
            out = out | near_pairs(A[..., x, :], B[..., y, :], clearance)
    return out


def slide_segments(attachments, directions, room, moves, clearance, margin):
    """The free springs' segments slid along their axes to the fewest conflicts (the module's rule).

    Parameters
    ----------
    attachments : ndarray, shape (..., m, 2, 2)
        The segments as placed.
    directions : ndarray, shape (..., m, 2)
        Unit directions of the axes.
    room : ndarray, shape (..., m)
        How far each may slide (:func:`slide_room`).
    moves : ndarray of bool, broadcasting against ``(..., m)``
        Which springs are free to slide (fixed springs keep their segments).  They are taken in
        index order: name order (the sampler permutes its slots so), as the result does.
    clearance, margin : float or ndarray, broadcasting against ``(...)``
        Length units.

    Returns
    -------
    ndarray, shape (..., m, 2, 2)
        The slid segments (a new array).
    """
    start = np.asarray(attachments, float)  # offsets are from the segments as placed
    att = start.copy()
    d = np.asarray(directions, float)
    m = att.shape[-3]
    moves = np.broadcast_to(np.asarray(moves, bool), att.shape[:-2])
    e = att[..., 1, :] - att[..., 0, :]
    half = 0.5 * np.sqrt(e[..., 0] * e[..., 0] + e[..., 1] * e[..., 1])  # (..., m)
    steps = np.asarray(SLIDE_STEPS)
    clearance = np.asarray(clearance, float)[..., None, None]
    margin = np.asarray(margin, float)[..., None, None]
    for _ in range(SLIDE_PASSES):
        changed = False
        for i in range(m):
            if not moves[..., i].any():  # a fixed spring (everywhere): nothing to try
                continue
            others = [j for j in range(m) if j != i]
            base = att[..., i, :, :]  # where it stands now
            shift = np.clip(steps * half[..., i, None], -room[..., i, None], room[..., i, None])  # (..., T)
            trial = start[..., i, None, :, :] + (shift[..., None] * d[..., i, None, :])[..., None, :]  # (..., T, 2, 2)
            rest = att[..., others, :, :]  # (..., m-1, 2, 2)
            hits = pair_conflicts(trial[..., :, None, :, :], rest[..., None, :, :, :], clearance, margin).sum(-1)
            now = pair_conflicts(base[..., None, :, :], rest, clearance[..., 0], margin[..., 0]).sum(-1)
            best = np.argmin(hits, axis=-1)
            better = (np.take_along_axis(hits, best[..., None], -1)[..., 0] < now) & moves[..., i]
            pick = np.take_along_axis(trial, best[..., None, None, None], -3)[..., 0, :, :]
            att[..., i, :, :] = np.where(better[..., None, None], pick, base)
            changed = changed or bool(better.any())
        if not changed:  # another pass would find what this one did
            break
    return att


def slide_candidates(kind, n, E, selection, points, directions, attachments, clearance, margin):
    """The sampler's candidates' segments slid (:func:`slide_segments`), in slot order.

    The springs are taken in the order of the names they will have (:func:`naming.assign_free_names`),
    so that the result's attachments (:func:`mounted_attachments`) slide them alike.

    Parameters
    ----------
    kind : ElementKind
    n : Normalization
        Of the ``S`` specs.
    E : ndarray, shape (S, N, m, 3)
        Whitened candidate elements, slots in fixed-first order.
    selection : choice.Selection
    points, directions : ndarray, shape (S, N, m, 2)
        The axes in the given frame (fixed springs: their given points).
    attachments : ndarray, shape (S, N, m, 2, 2)
        Their segments as :func:`attachments.spring_attachments` placed them.
    clearance, margin : ndarray, shape (S, 1)
        Length units.

    Returns
    -------
    ndarray, shape (S, N, m, 2, 2)
    """

    k = len(selection.fixed_names)
    room = slide_room(points, directions, attachments, selection.workspace)
    order = candidate_order(kind, n, E, selection.fixed_names)
    by_name = lambda a, extra: np.take_along_axis(a, order.reshape(order.shape + (1,) * extra), axis=2)  # noqa: E731
    slid = slide_segments(by_name(attachments, 2), by_name(directions, 1), by_name(room, 0), order >= k,
                          clearance, margin)
    back = np.argsort(order, axis=-1, kind="stable")
    return np.take_along_axis(slid, back[..., None, None], axis=2)


def mounted_attachments(points, directions, ell, fixed, min_clearance, workspace, min_length, avoid_crossings):
    """Two attachment points per spring, once, with the final geometry: centred on each axis point
    (:func:`attachments.spring_attachments`, inside the workspace when one is given), with
    ``avoid_crossings`` the free springs' segments slid off conflicts as the sampler counted them
    (:func:`slide_segments`), and points that rounding put outside the workspace as written moved in
    by a few ulps (off the axis by as much: far within the incidence tolerance).

    Parameters
    ----------
    points, directions : ndarray, shape (..., n, 2)
        A point on each axis and its unit direction, in name order.
    ell : ndarray, shape (..., 1)
        The targets' characteristic lengths.
    fixed : ndarray of bool, shape (n,)
        Fixed springs are not slid.
    min_clearance : float or None
        In length units (None: :data:`conflicts.DEFAULT_CLEARANCE` ℓ).
    workspace : Workspace or None
    min_length : float or None
        The least distance between a spring's attachment points (None: :func:`~compliance_synth.design.attachments.least_spring_length`, ℓ/4).
    avoid_crossings : bool

    Returns
    -------
    ndarray, shape (..., n, 2, 2)
    """

    with np.errstate(invalid="ignore"):  # the NaN rows of a stack's failed elements stay NaN
        att, _ = spring_attachments(points, directions, ell, workspace, least_spring_length(min_length, ell))
        if avoid_crossings:
            room = slide_room(points, directions, att, workspace)
            att = slide_segments(att, directions, room, ~np.asarray(fixed, bool),
                                 clearance_of(min_clearance, ell[..., 0]), CROSSING_MARGIN * ell[..., 0])
        return att if workspace is None else workspace.inward(att)
