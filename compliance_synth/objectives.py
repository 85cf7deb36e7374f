"""Objectives and workspace limits for choosing among admissible candidates, in bulk.

Candidates arrive as whitened homogeneous elements ``E`` ``(S, N, 5, 3)`` with values ``v``
``(S, N, 5)`` (``M_w = Σ v e eᵀ``).  Metrics are "larger is better":

* ``spread`` (the default, :func:`sampler.score`): degeneracy over reach² — well-spread and near
  the centre;
* ``compact``: minus the radius of the smallest circle containing the joints (serial) or the
  attachment points (parallel), in the given frame;
* ``balanced``: minus the ratio of the largest to the smallest value;
* ``robust``: the smallest leverage ``v_i e_iᵀ M⁻¹ e_i`` — the margin to the nearest boundary of
  the realization inequalities (Eq. 21/24), see :mod:`quality`.
"""
from __future__ import annotations

import numpy as np

from .quality import enclosing_radius
from .linalg3 import cholesky3, solve_lower3
from .screws import line_from_wrench, point_from_twist

__all__ = ["OBJECTIVES", "metric", "within_workspace", "spring_attachments", "DEFAULT_SPRING_LENGTH"]

OBJECTIVES = ("spread", "compact", "balanced", "robust")
# Default minimum distance between a spring's attachment points, in characteristic lengths.
DEFAULT_SPRING_LENGTH = 0.25
# Without a workspace, attachments lie this many ℓ either side of the axis point.
ATTACHMENT_HALF_SPAN = 0.5


def _raw(kind, n, E):
    B_inv = kind.element_map_inv(n)  # (S, 3, 3)
    return np.einsum("sij,snmj->snmi", B_inv, E)


def spring_attachments(points, directions, ell, workspace=None, min_length=None):
    """Two attachment points per axis ``(..., 2, 2)`` and whether they are acceptable ``(...)``.

    The half span is ``ATTACHMENT_HALF_SPAN`` ℓ, or half of ``min_length`` when that is longer, so
    the points are always at least ``min_length`` apart.  Without a workspace: the half span either
    side of the axis point.  With one: the middle of the longest chord of the axis inside it, at
    most the half span either side, and the chord must be at least ``min_length`` long.
    """
    p = np.asarray(points, float)
    d = np.asarray(directions, float)
    ell = np.asarray(ell, float)[..., None]
    half = ATTACHMENT_HALF_SPAN * ell
    if min_length is not None:
        half = np.maximum(half, 0.5 * np.asarray(min_length, float)[..., None])
    if workspace is None:
        a, b = p - half * d, p + half * d
        ok = np.ones(p.shape[:-1], bool)
    else:
        start, end, length = workspace.chord(p, d)
        mid = 0.5 * (start + end)
        h = np.minimum(0.5 * length[..., None], half)
        a, b = mid - h * d, mid + h * d
        ok = length >= min_length
    return np.stack([a, b], axis=-2), ok


def _axes(kind, n, E):
    """Raw axis points (foot from the centre) and unit directions of candidate springs."""
    Er = _raw(kind, n, E)
    foot, d = line_from_wrench(Er)
    c = n.centre[:, None, None, :]
    along = np.einsum("...i,...i->...", c - foot, d)
    return foot + along[..., None] * d, d


def _min_length(n, min_spring_length):
    """Minimum spring length per spec, shaped (S, 1, 1) to broadcast over candidates and springs."""
    if min_spring_length is None:
        return DEFAULT_SPRING_LENGTH * n.ell[:, None, None]
    return np.full((n.ell.shape[0], 1, 1), float(min_spring_length))


def within_workspace(kind, n, E, workspace, min_spring_length=None):
    """``(S, N)`` bool: every joint inside / every spring mountable inside the workspace."""
    if workspace is None:
        return np.ones(E.shape[:2], bool)
    if kind.element == "point":
        return np.all(workspace.contains(point_from_twist(_raw(kind, n, E))), axis=-1)
    p, d = _axes(kind, n, E)
    _, ok = spring_attachments(p, d, n.ell[:, None, None], workspace, _min_length(n, min_spring_length))
    return np.all(ok, axis=-1)


def metric(objective, kind, n, Mn, E, v, workspace=None, min_spring_length=None):
    """``(S, N)`` metric of each candidate for ``objective`` (larger is better)."""
    if objective == "robust":
        L = cholesky3(Mn)[:, None, None]  # (S, 1, 1, 3, 3)
        U = solve_lower3(L, E)
        return np.min(v * np.einsum("...i,...i->...", U, U), axis=-1)
    if objective == "balanced":
        Er = _raw(kind, n, E)
        raw_v = v * kind.scale(Er) ** 2
        return -(raw_v.max(-1) / raw_v.min(-1))
    if objective == "compact":
        if kind.element == "point":
            pts = point_from_twist(_raw(kind, n, E))
        else:
            p, d = _axes(kind, n, E)
            att, _ = spring_attachments(p, d, n.ell[:, None, None], workspace,
                                        _min_length(n, min_spring_length))
            pts = att.reshape(*att.shape[:2], -1, 2)
        return -enclosing_radius(pts)
    raise ValueError(f"unknown objective {objective!r} (expected one of {', '.join(OBJECTIVES)})")
