"""Five-spring parallel mechanisms: springs are lines, the target is a stiffness (Sec. 5.2).

``K = Σ k_i w_i w_iᵀ`` (Eq. 10) with unit spring wrenches ``w_i = [n, p × n]`` (Eq. 4) and
spring rates ``k_i > 0`` in force/length.  The dual of :mod:`serial`: the same shared
mathematics with lines as elements.
"""
from __future__ import annotations

import numpy as np

from .duality import PARALLEL
from .errors import guarded
from .options import spec_form
from .screws import line_from_wrench, wrench_from_line
from .synthesis import Synthesis, synthesize

__all__ = ["ParallelResult", "synthesize_parallel", "fixed_springs"]


class ParallelResult(Synthesis):
    """A parallel synthesis: ``points``, unit ``directions`` (..., 5, 2), ``stiffnesses`` (..., 5).

    ``points`` is the foot of the perpendicular from the stiffness centre on each axis (for a
    fixed spring: the point the user gave).
    """

    @property
    def directions(self):
        return line_from_wrench(self.elements)[1]

    @property
    def points(self):
        n = self.normalization
        w = self.elements
        centre = n.centre.reshape(*w.shape[:-2], 1, 2)
        d = line_from_wrench(w)[1]
        foot, _ = line_from_wrench(w)
        # move the foot point (closest to the origin) to the one closest to the centre
        along = np.einsum("...i,...i->...", centre - foot, d)
        pts = foot + along[..., None] * d
        for i, name in enumerate(self.kind.names_of(w.shape[-2])):
            if name in self.given_points:
                pts[..., i, :] = self.given_points[name]
        return pts

    @property
    def stiffnesses(self):
        return self.values

    @property
    def attachments(self):
        """Two attachment points per spring ``(..., 5, 2, 2)`` (``objectives.spring_attachments``)."""
        from .objectives import DEFAULT_SPRING_LENGTH, spring_attachments

        workspace, min_length = self.mounting
        ell = self.normalization.ell.reshape(*self.elements.shape[:-2], 1)
        if min_length is None:
            min_length = DEFAULT_SPRING_LENGTH * ell
        att, _ = spring_attachments(self.points, self.directions, ell, workspace, min_length)
        # attachments that rounding put outside the workspace as written: moved in by a few ulps
        # (off the axis by as much: far within the incidence tolerance)
        return att if workspace is None else workspace.inward(att)


def fixed_springs(fixed):
    """``{name: {point, direction}}`` (validated, :func:`options.spec_form`) -> (``{name: unit
    wrench}`` (Eq. 4), ``{name: point}``)."""
    wrenches, points = {}, {}
    for name, axis in (fixed or {}).items():
        points[name] = np.asarray(axis["point"], dtype=float)
        wrenches[name] = wrench_from_line(points[name], np.asarray(axis["direction"], dtype=float))
    return wrenches, points


@guarded
def synthesize_parallel(K, fixed=None, seed=0, construction=None, **options) -> ParallelResult:
    """Synthesize a five-spring parallel mechanism realizing the stiffness ``K``.

    Parameters
    ----------
    K : array_like, (3, 3) or a stack (..., 3, 3)
        Symmetric positive-definite stiffness.
    fixed : dict, optional
        Spring axes already placed, ``{"S1": {"point": (x, y), "direction": (dx, dy)}}``: up to
        ``components − 1`` of S1..Sn, in the form of a spec file's ``fixed:`` (tuples and numpy
        arrays are taken as lists), validated by the spec file's model with its messages.
    seed : int or int array of the leading shape
    construction : dict, optional
        Explicit choices of Sec. 5.2 by role name (``T12``, ``T34``, ``T23``, ``l5``, ``T14``), in the
        form of a spec file's ``construction:`` and validated as it is.
    **options
        ``workspace``, ``min_spring_length``, ``objective``, ``samples``, ``designs``,
        ``min_clearance``, ``avoid_crossings`` (see :func:`synthesis.synthesize`).

    >>> K = [[6, -4, 2], [-4, 12, 10], [2, 10, 18]]
    >>> r = synthesize_parallel(K, fixed={"S1": {"point": (0, 0), "direction": (1, 0)}}, seed=0)
    >>> r.directions.shape, bool((r.stiffnesses > 0).all())
    ((5, 2), True)
    """
    fixed, construction, options = spec_form(PARALLEL, fixed, construction, options)
    wrenches, points = fixed_springs(fixed)
    result = synthesize(PARALLEL, K, wrenches, construction, seed, **options, fixed_points=points)
    return ParallelResult(**{**vars(result), "given_points": points,
                             "mounting": (options.get("workspace"), options.get("min_spring_length"))})
