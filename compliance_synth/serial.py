"""Five-joint serial mechanisms: joints are points, the target is a compliance (Sec. 5.1).

``C = Σ c_i t_i t_iᵀ`` (Eq. 8) with unit joint twists ``t_i = [y_i, −x_i, 1]`` (Eq. 1) and
joint compliances ``c_i > 0`` in rad/(N·length).  All the mathematics is in the shared
modules; this one only says that the elements are points.
"""
from __future__ import annotations

import numpy as np

from .duality import SERIAL
from .errors import guarded
from .options import spec_form
from .screws import point_from_twist, twist_from_point
from .synthesis import Synthesis, synthesize

__all__ = ["SerialResult", "synthesize_serial", "fixed_joints"]


class SerialResult(Synthesis):
    """A serial synthesis: ``positions`` (..., 5, 2) rows J1..J5, ``compliances`` (..., 5)."""

    @property
    def positions(self):
        return point_from_twist(self.elements)

    @property
    def compliances(self):
        return self.values


def fixed_joints(fixed):
    """``{name: [x, y]}`` (validated, :func:`options.spec_form`) -> ``{name: unit twist}`` (Eq. 1)."""
    return {name: twist_from_point(np.asarray(pos, dtype=float)) for name, pos in (fixed or {}).items()}


@guarded
def synthesize_serial(C, fixed=None, seed=0, construction=None, **options) -> SerialResult:
    """Synthesize a five-joint serial mechanism realizing the compliance ``C``.

    Parameters
    ----------
    C : array_like, (3, 3) or a stack (..., 3, 3)
        Symmetric positive-definite compliance, in a frame with lengths in any unit.
    fixed : dict, optional
        Joints already placed, ``{"J1": (x, y), "J5": (x, y)}``: up to ``components − 1`` of J1..Jn,
        in the form of a spec file's ``fixed:`` (tuples and numpy arrays are taken as lists),
        validated by the spec file's model with its messages.
    seed : int or int array of the leading shape
    construction : dict, optional
        Explicit choices of Sec. 5.1/5.3 by role name (``l12``, ``l34``, ``l23``, ``l14``, ``J5``), in
        the form of a spec file's ``construction:`` and validated as it is.
    **options
        ``workspace``, ``objective``, ``samples``, ``designs``, ``min_clearance``, ``avoid_crossings``
        (see :func:`synthesis.synthesize`).

    >>> C = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
    >>> r = synthesize_serial(C, fixed={"J1": (-2, -2), "J5": (2, -2)}, seed=0)
    >>> r.positions.shape, bool((r.compliances > 0).all())
    ((5, 2), True)
    """
    fixed, construction, options = spec_form(SERIAL, fixed, construction, options)
    return SerialResult(**vars(synthesize(SERIAL, C, fixed_joints(fixed), construction, seed, **options)))
