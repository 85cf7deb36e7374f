"""The Mechanism: one synthesized (or read) mechanism as every later layer sees it.

The path runs one way (issue 18): spec → model → :func:`synthesis.synthesize` → :class:`Mechanism`
→ verify / quality → file and diagram.  A Mechanism holds the geometry *as written* (the floats a
mechanism file carries: YAML writes them by ``repr``, which reads back to the same float), the
values, the target with its one normalization (:class:`~compliance_synth.target.Target`), the
construction record, the warnings and the settings that produced it.  ``schemas/`` maps it to and
from the mechanism file; nothing downstream recomputes what it holds.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .duality import KINDS, LINES, POINTS, ElementKind
from .target import Target

__all__ = ["Mechanism", "Settings", "from_synthesis"]


@dataclass(frozen=True)
class Settings:
    """What produced a synthesized mechanism (recorded in its file).

    Attributes
    ----------
    seed : the sampler's seed
    components : the number of joints or springs
    objective, samples, min_spring_length : the spec's sampler settings (None: defaults)
    workspace : the spec's workspace as written (``{box: ...}``, ``{disk: ...}`` or ``{polygon: ...}``)
    min_clearance, avoid_crossings : the spec's conflict settings (None: not given; :mod:`conflicts`)
    """

    seed: int
    components: int = 5
    objective: str | None = None
    samples: int | None = None
    min_spring_length: float | None = None
    workspace: dict | None = None
    construction: dict | None = None  # the explicit choices the spec gave (role -> choice)
    min_clearance: float | None = None
    avoid_crossings: bool | None = None


@dataclass(frozen=True, eq=False)
class Mechanism:
    """A serial chain of joints or a parallel suspension of springs, with its target.

    Attributes
    ----------
    kind : duality.SERIAL or duality.PARALLEL
    target : Target — the behaviour to realize, validated and normalized once
    geometry : (n, 2) joint positions, or (n, 4) spring rows ``(px, py, dx, dy)``, as written
    values : (n,) compliances (rad/(N·length)) or stiffnesses (N/length); None for geometry only
    fixed : (n,) which components the designer placed
    attachments : (n, 2, 2) the springs' attachment points (parallel), or None
    construction : the construction record (file form; five components only), or None
    warnings : what the synthesis warned of
    settings : Settings, or None for a mechanism read from a file without them
    units : ``{"length": ..., "force": ...}`` or None
    """

    kind: ElementKind
    target: Target
    geometry: np.ndarray
    values: np.ndarray | None
    fixed: tuple = ()
    attachments: np.ndarray | None = None
    construction: dict | None = None
    warnings: tuple = ()
    settings: Settings | None = None
    units: dict | None = None
    extra: dict = field(default_factory=dict)  # what a file carried beyond these (kept verbatim)

    @property
    def mechanism(self) -> str:
        """"serial" or "parallel"."""
        return self.kind.mechanism

    @property
    def n(self) -> int:
        """The number of components."""
        return int(self.geometry.shape[0])

    @property
    def names(self):
        """``J1..Jn`` / ``S1..Sn``."""
        return self.kind.names_of(self.n)

    @property
    def elements(self):
        """Unit screws ``(n, 3)`` of the geometry as written (Eqs. 1, 4)."""
        return self.kind.element.from_written(self.geometry)

    @property
    def centre(self):
        return self.target.centre

    @property
    def ell(self):
        return float(self.target.ell)

    @property
    def kappa(self):
        return float(self.target.kappa)

    def attachment_list(self):
        """Per spring its two attachment points as nested lists (None for a serial chain)."""
        if self.attachments is None:
            return None
        return [None if a is None else np.asarray(a, float).tolist() for a in self.attachments]

    @classmethod
    def of(cls, mechanism: str, target: Target, geometry, values=None, **fields):
        """A Mechanism from plain arrays (``mechanism`` "serial" or "parallel")."""
        geometry = np.array(geometry, dtype=float)
        values = None if values is None else np.array(values, dtype=float)
        for a in (geometry, values):
            if a is not None:
                a.setflags(write=False)
        return cls(KINDS[mechanism], target, geometry, values, **fields)


def from_synthesis(result, target: Target | None = None, settings: Settings | None = None,
                   units: dict | None = None) -> Mechanism:
    """The Mechanism of a single synthesis result (``synthesize_serial`` / ``synthesize_parallel``).

    ``target``: the target as the spec gave it (its form may be the other one); default the
    result's own.  The geometry is what a file writes: joint positions, or each spring's axis point
    (the foot from the centre, or the given point of a fixed spring) and unit direction.  Its
    warnings are the synthesis' and then its conflicts as written (:func:`conflicts.with_conflict_warnings`,
    with the settings' ``min_clearance``, else the result's, else the default).

    Parameters
    ----------
    result : synthesis.Synthesis
        Of one target (elements shape (n, 3)).
    target : target.Target, optional
    settings : Settings, optional
    units : dict, optional
        ``{"length": ..., "force": ...}``.

    Returns
    -------
    Mechanism
    """
    from .conflicts import with_conflict_warnings

    from .record import construction_record

    if target is None:
        target = result.target_object
    geometry, attachments = _WRITTEN[result.kind.element](result)
    mech = Mechanism.of(result.kind.mechanism, target, geometry, result.values,
                        fixed=tuple(bool(f) for f in result.fixed), attachments=attachments,
                        construction=construction_record(result), warnings=tuple(result.warnings),
                        settings=settings, units=units)
    return with_conflict_warnings(mech, getattr(result, "min_clearance", None))


def _joint_rows(result):
    """A chain's geometry as written: joint positions ``(n, 2)``; no attachments."""
    return result.positions, None


def _spring_rows(result):
    """A suspension's geometry as written: rows ``(px, py, dx, dy)`` ``(n, 4)`` and the attachment
    points ``(n, 2, 2)``."""
    return (np.concatenate([result.points, result.directions], axis=-1),
            np.array(result.attachments, dtype=float))


_WRITTEN = {POINTS: _joint_rows, LINES: _spring_rows}
