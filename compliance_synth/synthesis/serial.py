"""Serial mechanisms (five joints, the paper's, by default): joints are points, the target is a
compliance (Sec. 5.1).

``C = Σ c_i t_i t_iᵀ`` (Eq. 8) with unit joint twists ``t_i = [y_i, −x_i, 1]`` (Eq. 1) and
joint compliances ``c_i > 0`` in rad/(N·length).  All the mathematics is in the shared
modules; this one only says that the elements are points.
"""
from __future__ import annotations

import numpy as np

from compliance_synth.behaviour.duality import SERIAL
from compliance_synth.design.options import options_of
from compliance_synth.errors import guarded
from compliance_synth.geometry.screws import point_from_twist, twist_from_point
from compliance_synth.synthesis.core import Synthesis, SynthesisStack, fields_of, synthesize

__all__ = ["SerialResult", "SerialStack", "synthesize_serial", "fixed_joints"]


class _Joints:
    """What a serial result says in its own words (single or stack alike)."""

    @property
    def positions(self):
        """The joint positions ``(x, y)``, ndarray shape (..., n, 2), rows J1..Jn (Eq. 2)."""
        return point_from_twist(self.elements)

    @property
    def compliances(self):
        """The joint compliances, ndarray shape (..., n), in rad/(N·length)."""
        return self.values


class SerialResult(_Joints, Synthesis):
    """A serial synthesis of one target: ``positions`` (n, 2) rows J1..Jn, ``compliances`` (n,)."""


class SerialStack(_Joints, SynthesisStack):
    """A serial synthesis of a stack: ``positions`` (..., n, 2), ``compliances`` (..., n), ``ok``."""

    single = SerialResult


def fixed_joints(fixed):
    """The fixed joints as unit twists (Eq. 1).

    Parameters
    ----------
    fixed : dict or None
        ``{name: [x, y]}`` (a revolute joint) or ``{name: {"type": "prismatic", "direction": [dx, dy]}}``,
        validated (:class:`~compliance_synth.design.options.SynthesisOptions`).

    Returns
    -------
    dict of str to ndarray, shape (3,)
        ``{name: unit twist}``: ``[y, −x, 1]``, or ``[n̂; 0]`` for a prismatic joint (Eq. 1).

    Examples
    --------
    >>> fixed_joints({"J1": [1.0, 2.0]})["J1"].tolist()
    [2.0, -1.0, 1.0]
    >>> fixed_joints({"J2": {"type": "prismatic", "direction": [3.0, 4.0]}})["J2"].tolist()
    [0.6, 0.8, 0.0]
    """
    return {name: _prismatic_twist(entry["direction"]) if isinstance(entry, dict)
            else twist_from_point(np.asarray(entry, dtype=float)) for name, entry in (fixed or {}).items()}


def _prismatic_twist(direction):
    """``[n̂; 0]``: a prismatic joint along ``direction`` (Eq. 1, a point at infinity)."""
    d = np.asarray(direction, dtype=float)
    return np.array([d[0], d[1], 0.0]) / np.sqrt(d[0] * d[0] + d[1] * d[1])


@guarded
def synthesize_serial(C, fixed=None, seed=0, construction=None, *, options=None, **keywords):
    """Synthesize a serial mechanism of five joints (or ``components``) realizing the compliance ``C``.

    ``C = Σ c_i t_i t_iᵀ`` (Eq. 8) with ``c_i > 0``: the paper's construction (Secs. 5.1, 5.3)
    for explicit choices, its tight-frame parametrization (:mod:`sampler`) otherwise.

    Parameters
    ----------
    C : array_like, shape (3, 3) or (..., 3, 3)
        Symmetric positive-definite compliance, in a frame with lengths in any unit.
    fixed : SpecBlock, optional
        Joints already placed, ``{"J1": [x, y], "J5": [x, y]}``: up to ``components − 1`` of J1..Jn,
        a spec file's ``fixed:`` validated by its model (:class:`~compliance_synth.design.options.SpecBlock`;
        ``compliance_synth.synthesize_serial`` validates plain data and calls this).
    seed : int or array_like of int, shape (...)
        The sampler's seed, or one per target of a stack.
    construction : dict, optional
        Explicit choices of Sec. 5.1/5.3 by role name (``l12``, ``l34``, ``l23``, ``l14``, ``J5``): a
        spec file's ``construction:`` validated by its model (a ``SpecBlock``, as ``fixed``).
    options : options.SynthesisOptions, optional
        Every option at once (made and validated already; then ``fixed``, ``seed``,
        ``construction`` and the keywords must not be given).
    **keywords
        ``workspace``, ``objective``, ``samples``, ``designs``, ``components`` (3 to 8),
        ``min_clearance``, ``avoid_crossings`` (the attributes of
        :class:`~compliance_synth.design.options.SynthesisOptions`).

    Returns
    -------
    SerialResult or SerialStack
        One target: a :class:`SerialResult` (``(n, 2)`` / ``(n,)`` arrays); a stack (or ``designs >
        1``): a :class:`SerialStack` with the leading shape, which reports per element (``ok``,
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
    >>> C = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
    >>> from compliance_synth.design.options import SpecBlock
    >>> r = synthesize_serial(C, fixed=SpecBlock({"J1": [-2.0, -2.0], "J5": [2.0, -2.0]}), seed=0)
    >>> r.positions.shape, bool((r.compliances > 0).all())
    ((5, 2), True)
    """
    options = options_of(SERIAL, options, fixed, seed, construction, keywords)
    result = synthesize(SERIAL, C, options, fixed_joints(options.fixed))
    return (SerialStack if isinstance(result, SynthesisStack) else SerialResult)(**fields_of(result))
