"""Where a spring is mounted: its two attachment points on its axis (centred near the stiffness
centre, or on the axis' chord inside a workspace), at least the minimum spring length apart.
Used alike by the sampler's checks (:mod:`objectives`), the slide that avoids crossings
(:mod:`sliding`), the workspace's checks of fixed springs (:mod:`options`) and the file's record."""
from __future__ import annotations

import numpy as np

__all__ = ["spring_attachments", "least_spring_length", "DEFAULT_SPRING_LENGTH", "ATTACHMENT_HALF_SPAN",
           "ATTACHMENT_BEYOND"]

# Default minimum distance between a spring's attachment points, in characteristic lengths.
DEFAULT_SPRING_LENGTH = 0.25
# Without a workspace, attachments lie this many ℓ either side of the axis point.
ATTACHMENT_HALF_SPAN = 0.5
# Springs through a virtual pivot (a rank-2 stiffness) are mounted beyond it: the nearer attachment
# this many design lengths from the pivot (design.mechanism).
ATTACHMENT_BEYOND = 0.25


def least_spring_length(min_spring_length, ell):
    """The least distance between a spring's attachment points, in length units: the spec's
    ``min_spring_length`` when it gives one, else ``DEFAULT_SPRING_LENGTH`` ℓ (ℓ/4).

    Parameters
    ----------
    min_spring_length : float or None
        The spec's value (length units), or None.
    ell : float or array_like
        The characteristic length ℓ (broadcasting).

    Returns
    -------
    float or ndarray
        ``min_spring_length`` itself when given; ``DEFAULT_SPRING_LENGTH * ell`` otherwise.

    Examples
    --------
    >>> least_spring_length(None, 2.0), least_spring_length(0.3, 2.0)
    (0.5, 0.3)
    """
    if min_spring_length is None:
        return DEFAULT_SPRING_LENGTH * ell
    return min_spring_length


def spring_attachments(points, directions, ell, workspace=None, min_length=None):
    """Two attachment points per spring axis, and whether they are acceptable.

    The half span is ``ATTACHMENT_HALF_SPAN`` ℓ, or half of ``min_length`` when that is longer, so
    the points are always at least ``min_length`` apart.  Without a workspace: the half span either
    side of the axis point.  With one: the middle of the longest chord of the axis inside it, at
    most the half span either side, and the chord must be at least ``min_length`` long.

    Parameters
    ----------
    points : array_like, shape (..., 2)
        A point on each axis.
    directions : array_like, shape (..., 2)
        Unit directions of the axes.
    ell : array_like, shape (...)
        The characteristic length ℓ (broadcasting).
    workspace : Workspace or None
    min_length : array_like, shape (...), or None
        The minimum spring length (length units); required with a workspace.

    Returns
    -------
    attachments : ndarray, shape (..., 2, 2)
        The two points of each spring.
    ok : ndarray of bool, shape (...)
        Whether each spring can be mounted so (always, without a workspace).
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
