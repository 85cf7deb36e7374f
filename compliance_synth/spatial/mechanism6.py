"""A spatial mechanism as the engine sees it: its 6×6 target, its elements in file order, their names
and attachments (docs/formats.md, "Spatial mechanism files"; read by
``schemas.spatial_mechanism``, judged by ``compliance_synth.service.verify6``)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from compliance_synth.spatial.target6 import Target6

__all__ = ["SpatialMechanism"]


@dataclass(frozen=True, eq=False)
class SpatialMechanism:
    """``mechanism`` "serial" (joints, C = Σ c t tᵀ) or "parallel" (springs, K = Σ k w wᵀ);
    ``target`` the validated 6×6 target; ``names`` and ``elements``
    (:class:`~compliance_synth.spatial.lines.Element6`: kind, value, unit axis, point, pitch) in
    file order; ``attachments`` per element (two points, or None); ``units`` as written (or None);
    ``source`` the file's name; ``written`` the target's matrix as written (before its symmetric part);
    ``fixed`` the 0-based positions of the elements marked ``fixed: true`` (informative; a refit keeps it);
    ``directions`` each element's axis (direction) as written, before it is made unit (a refit
    writes it back as read; empty: the unit axes)."""

    mechanism: str
    target: Target6
    names: tuple
    elements: tuple
    attachments: tuple
    units: dict | None
    source: str
    written: np.ndarray
    fixed: tuple = ()
    directions: tuple = ()

    @property
    def form(self):
        """The form the elements' sum is: compliance (serial) or stiffness (parallel)."""
        return "compliance" if self.mechanism == "serial" else "stiffness"
