"""Parallel mechanisms (five springs, the paper's, by default): springs are lines, the target is a
stiffness (Sec. 5.2).

``K = Σ k_i w_i w_iᵀ`` (Eq. 10) with unit spring wrenches ``w_i = [n, p × n]`` (Eq. 4) and
spring rates ``k_i > 0`` in force/length.  The dual of :mod:`serial`: the same shared
mathematics with lines as elements.
"""
from __future__ import annotations

import numpy as np

from compliance_synth.behaviour.duality import PARALLEL
from compliance_synth.design.options import options_of
from compliance_synth.errors import guarded
from compliance_synth.geometry.screws import line_from_wrench, wrench_from_line
from compliance_synth.synthesis.core import Synthesis, SynthesisStack, fields_of, synthesize
from compliance_synth.synthesis.sliding import mounted_attachments

__all__ = ["ParallelResult", "ParallelStack", "synthesize_parallel", "fixed_springs"]


class _Springs:
    """What a parallel result says in its own words (single or stack alike).

    ``points`` is the foot of the perpendicular from the stiffness centre on each axis (for a
    fixed spring: the point the user gave); ``attachments`` (a field) the two attachment points
    of each spring, computed once with the final geometry (:func:`sliding.mounted_attachments`).
    """

    @property
    def directions(self):
        """The unit directions of the spring axes, ndarray shape (..., n, 2)."""
        return line_from_wrench(self.elements)[1]

    @property
    def points(self):
        """A point on each axis, ndarray shape (..., n, 2): the foot from the stiffness centre, or
        a fixed spring's given point."""
        return _axis_points(self.elements, self.normalization.centre, self.kind.names_of(self.elements.shape[-2]),
                            self.given_points)

    @property
    def stiffnesses(self):
        """The spring stiffnesses, ndarray shape (..., n), in force/length."""
        return self.values


class ParallelResult(_Springs, Synthesis):
    """A parallel synthesis of one target: ``points``, unit ``directions`` (n, 2), ``stiffnesses`` (n,),
    ``attachments`` (n, 2, 2)."""


class ParallelStack(_Springs, SynthesisStack):
    """A parallel synthesis of a stack: the arrays of :class:`ParallelResult` with the leading shape."""

    single = ParallelResult


def _axis_points(w, centre, names, given_points):
    """A point on each axis ``(..., n, 2)`` of unit wrenches ``w`` ``(..., n, 3)``: the foot of the
    perpendicular from ``centre`` (the stiffness centre, flat ``(S, 2)`` or ``(2,)``), or a fixed
    spring's given point."""
    centre = centre.reshape(*w.shape[:-2], 1, 2)
    foot, d = line_from_wrench(w)
    # move the foot point (closest to the origin) to the one closest to the centre
    along = np.einsum("...i,...i->...", centre - foot, d)
    pts = foot + along[..., None] * d
    for i, name in enumerate(names):
        if name in given_points:
            pts[..., i, :] = given_points[name]
    return pts


def fixed_springs(fixed):
    """The fixed springs as unit wrenches (Eq. 4), and their given points.

    Parameters
    ----------
    fixed : dict or None
        ``{name: {"point": [x, y], "direction": [dx, dy]}}``, validated
        (:class:`~compliance_synth.design.options.SynthesisOptions`).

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
def synthesize_parallel(K, fixed=None, seed=0, construction=None, *, options=None, **keywords):
    """Synthesize a parallel mechanism of five springs (or ``components``) realizing the stiffness ``K``.

    ``K = Σ k_i w_i w_iᵀ`` (Eq. 10) with ``k_i > 0``: the paper's construction (Secs. 5.2, 5.3)
    for explicit choices, its tight-frame parametrization (:mod:`sampler`) otherwise.

    Parameters
    ----------
    K : array_like, shape (3, 3) or (..., 3, 3)
        Symmetric positive-definite stiffness.
    fixed : SpecBlock, optional
        Spring axes already placed, ``{"S1": {"point": [x, y], "direction": [dx, dy]}}``: up to
        ``components − 1`` of S1..Sn, a spec file's ``fixed:`` validated by its model
        (:class:`~compliance_synth.design.options.SpecBlock`; ``compliance_synth.synthesize_parallel``
        validates plain data and calls this).
    seed : int or array_like of int, shape (...)
        The sampler's seed, or one per target of a stack.
    construction : dict, optional
        Explicit choices of Sec. 5.2 by role name (``T12``, ``T34``, ``T23``, ``l5``, ``T14``): a spec
        file's ``construction:`` validated by its model (a ``SpecBlock``, as ``fixed``).
    options : options.SynthesisOptions, optional
        Every option at once (made and validated already; then ``fixed``, ``seed``,
        ``construction`` and the keywords must not be given).
    **keywords
        ``workspace``, ``min_spring_length``, ``objective``, ``samples``, ``designs``,
        ``components`` (3 to 8), ``min_clearance``, ``avoid_crossings`` (the attributes of
        :class:`~compliance_synth.design.options.SynthesisOptions`).

    Returns
    -------
    ParallelResult or ParallelStack
        One target: a :class:`ParallelResult` (``(n, 2)`` / ``(n,)`` arrays); a stack (or ``designs >
        1``): a :class:`ParallelStack` with the leading shape, which reports per element (``ok``,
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
    >>> from compliance_synth.design.options import SpecBlock
    >>> r = synthesize_parallel(K, fixed=SpecBlock({"S1": {"point": [0.0, 0.0], "direction": [1.0, 0.0]}}), seed=0)
    >>> r.directions.shape, bool((r.stiffnesses > 0).all())
    ((5, 2), True)
    """
    options = options_of(PARALLEL, options, fixed, seed, construction, keywords)
    wrenches, points = fixed_springs(options.fixed)
    result = synthesize(PARALLEL, K, options, wrenches, fixed_points=points)
    fields = fields_of(result)
    w = result.elements
    names = PARALLEL.names_of(w.shape[-2])
    ell = result.normalization.ell.reshape(*w.shape[:-2], 1)
    fields["given_points"] = points
    types = getattr(result, "types", None)
    torsional = np.array([t == "torsional" for t in types]) if types is not None else np.zeros(len(names), bool)
    w = np.where(torsional[:, None], [1.0, 0.0, 0.0], w)  # a torsional spring has no axis to mount on
    attachments = mounted_attachments(
        _axis_points(w, result.normalization.centre, names, points), line_from_wrench(w)[1], ell, result.fixed,
        result.min_clearance, options.workspace, options.min_spring_length, result.avoid_crossings)
    attachments[..., torsional, :, :] = np.nan
    fields["attachments"] = attachments
    return (ParallelStack if isinstance(result, SynthesisStack) else ParallelResult)(**fields)
