"""Parallel mechanisms (five springs, the paper's, by default): springs are lines, the target is a
stiffness (Sec. 5.2).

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
    """A parallel synthesis: ``points``, unit ``directions`` (..., n, 2), ``stiffnesses`` (..., n).

    ``points`` is the foot of the perpendicular from the stiffness centre on each axis (for a
    fixed spring: the point the user gave).
    """

    @property
    def directions(self):
        """The unit directions of the spring axes, ndarray shape (..., n, 2)."""
        return line_from_wrench(self.elements)[1]

    @property
    def points(self):
        """A point on each axis, ndarray shape (..., n, 2): the foot from the stiffness centre, or
        a fixed spring's given point."""
        w = self.elements
        centre = self.normalization.centre.reshape(*w.shape[:-2], 1, 2)
        foot, d = line_from_wrench(w)
        # move the foot point (closest to the origin) to the one closest to the centre
        along = np.einsum("...i,...i->...", centre - foot, d)
        pts = foot + along[..., None] * d
        for i, name in enumerate(self.kind.names_of(w.shape[-2])):
            if name in self.given_points:
                pts[..., i, :] = self.given_points[name]
        return pts

    @property
    def stiffnesses(self):
        """The spring stiffnesses, ndarray shape (..., n), in force/length."""
        return self.values

    @property
    def attachments(self):
        """Two attachment points per spring, ndarray shape (..., n, 2, 2)
        (:func:`objectives.spring_attachments`, inside the workspace when one is given; with
        ``avoid_crossings`` the free springs' segments slid along their axes, :mod:`sliding`)."""
        from .objectives import DEFAULT_SPRING_LENGTH, spring_attachments
        from .sliding import slid_attachments

        workspace, min_length = self.mounting
        ell = self.normalization.ell.reshape(*self.elements.shape[:-2], 1)
        if min_length is None:
            min_length = DEFAULT_SPRING_LENGTH * ell
        att, _ = spring_attachments(self.points, self.directions, ell, workspace, min_length)
        if self.avoid_crossings:  # the free springs' segments slid off conflicts, as the sampler counted them
            att = slid_attachments(self, att, ell[..., 0], workspace)
        # attachments that rounding put outside the workspace as written: moved in by a few ulps
        # (off the axis by as much: far within the incidence tolerance)
        return att if workspace is None else workspace.inward(att)


def fixed_springs(fixed):
    """The fixed springs as unit wrenches (Eq. 4), and their given points.

    Parameters
    ----------
    fixed : dict or None
        ``{name: {"point": [x, y], "direction": [dx, dy]}}``, validated (:func:`options.spec_form`).

    Returns
    -------
    wrenches : dict of str to ndarray, shape (3,)
        ``{name: unit wrench}``.
    points : dict of str to ndarray, shape (2,)
        ``{name: point}`` as given.

    Examples
    --------
    >>> wrenches, points = fixed_springs({"S1": {"point": [0, 1], "direction": [2, 0]}})
    >>> wrenches["S1"].tolist(), points["S1"].tolist()
    ([1.0, 0.0, -1.0], [0.0, 1.0])
    """
    wrenches, points = {}, {}
    for name, axis in (fixed or {}).items():
        points[name] = np.asarray(axis["point"], dtype=float)
        wrenches[name] = wrench_from_line(points[name], np.asarray(axis["direction"], dtype=float))
    return wrenches, points


@guarded
def synthesize_parallel(K, fixed=None, seed=0, construction=None, **options) -> ParallelResult:
    """Synthesize a parallel mechanism of five springs (or ``components``) realizing the stiffness ``K``.

    ``K = Σ k_i w_i w_iᵀ`` (Eq. 10) with ``k_i > 0``: the paper's construction (Secs. 5.2, 5.3)
    for explicit choices, its tight-frame parametrization (:mod:`sampler`) otherwise.

    Parameters
    ----------
    K : array_like, shape (3, 3) or (..., 3, 3)
        Symmetric positive-definite stiffness.
    fixed : dict, optional
        Spring axes already placed, ``{"S1": {"point": (x, y), "direction": (dx, dy)}}``: up to
        ``components − 1`` of S1..Sn, in the form of a spec file's ``fixed:`` (tuples and numpy
        arrays are taken as lists), validated by the spec file's model with its messages.
    seed : int or array_like of int, shape (...)
        The sampler's seed, or one per target of a stack.
    construction : dict, optional
        Explicit choices of Sec. 5.2 by role name (``T12``, ``T34``, ``T23``, ``l5``, ``T14``), in the
        form of a spec file's ``construction:`` and validated as it is.
    **options
        ``workspace``, ``min_spring_length``, ``objective``, ``samples``, ``designs``,
        ``components`` (3 to 8), ``min_clearance``, ``avoid_crossings`` (see
        :func:`synthesis.synthesize`).

    Returns
    -------
    ParallelResult
        Arrays with the target's leading shape; a stack reports per element (``ok``,
        ``messages``) instead of raising.

    Raises
    ------
    SpecError
        An invalid single target or argument (:class:`NumericallySingularError` for a behaviour
        beyond double precision).
    NoMechanismError
        A valid single target for which no admissible mechanism was found.
    InternalError
        Any other exception (a defect of csynth; :func:`errors.guarded`).

    Examples
    --------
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
