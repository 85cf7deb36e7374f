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
    seed : int
        The sampler's seed.
    components : int
        The number of joints or springs.
    objective, samples, min_spring_length : str, int, float or None
        The spec's sampler settings (None: defaults).
    workspace : dict or None
        The spec's workspace as written (``{box: ...}``, ``{disk: ...}`` or ``{polygon: ...}``).
    construction : dict or None
        The explicit construction choices the spec gave (role name -> choice as written).
    min_clearance, avoid_crossings : float, bool or None
        The spec's conflict settings (None: not given; :mod:`conflicts`).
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
    kind : duality.ElementKind
        :data:`~duality.SERIAL` or :data:`~duality.PARALLEL`.
    target : target.Target
        The behaviour to realize, validated and normalized once.
    geometry : ndarray, shape (n, 2) or (n, 4)
        Joint positions, or spring rows ``(px, py, dx, dy)``, as written (read-only).
    values : ndarray, shape (n,), or None
        Compliances (rad/(N·length)) or stiffnesses (N/length), read-only; None for geometry only.
    fixed : tuple of bool, length n
        Which components the designer placed (``()``: none recorded).
    attachments : ndarray, shape (n, 2, 2), or None
        The springs' attachment points (parallel), or None.
    construction : dict or None
        The construction record (file form, :func:`record.construction_record`), or None.
    warnings : tuple of str
        What the synthesis warned of, then the conflicts (:func:`from_synthesis`).
    settings : Settings or None
        None for a mechanism read from a file without them.
    units : dict or None
        ``{"length": ..., "force": ...}``.
    extra : dict
        What a file carried beyond these fields, kept verbatim.

    Examples
    --------
    >>> from compliance_synth import synthesize_serial
    >>> C = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
    >>> mech = from_synthesis(synthesize_serial(C, seed=0))
    >>> mech.mechanism, mech.n, mech.names, mech.geometry.shape, mech.elements.shape
    ('serial', 5, ('J1', 'J2', 'J3', 'J4', 'J5'), (5, 2), (5, 3))
    >>> mech.centre.round(6).tolist(), round(mech.ell, 6), round(mech.kappa, 6)
    ([1.214286, -1.142857], 1.071429, 3.5)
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
        """The number of components (a count; a normalization is ``target.normalization``)."""
        return int(self.geometry.shape[0])

    @property
    def names(self):
        """``J1..Jn`` / ``S1..Sn`` (tuple of str)."""
        return self.kind.names_of(self.n)

    @property
    def elements(self):
        """Unit screws ``(n, 3)`` of the geometry as written (Eqs. 1, 4)."""
        return self.kind.element.from_written(self.geometry)

    @property
    def centre(self):
        """The target's compliance / stiffness centre (Eqs. 54, 60), ndarray shape (2,), in length units."""
        return self.target.centre

    @property
    def ell(self):
        """The target's characteristic length ℓ (float, length units)."""
        return float(self.target.ell)

    @property
    def kappa(self):
        """The target's intrinsic condition number κ (float)."""
        return float(self.target.kappa)

    def attachment_list(self):
        """Per spring its two attachment points as nested lists.

        Returns
        -------
        list or None
            ``[[[x, y], [x, y]], ...]`` (an entry None where a spring has none), or None for a
            serial chain.
        """
        if self.attachments is None:
            return None
        return [None if a is None else np.asarray(a, float).tolist() for a in self.attachments]

    @classmethod
    def of(cls, mechanism: str, target: Target, geometry, values=None, **fields):
        """A Mechanism from plain arrays (copied and made read-only).

        Parameters
        ----------
        mechanism : {"serial", "parallel"}
        target : target.Target
        geometry : array_like, shape (n, 2) or (n, 4)
            Joint positions, or spring rows ``(px, py, dx, dy)``.
        values : array_like, shape (n,), optional
        **fields
            The other attributes of :class:`Mechanism`.

        Returns
        -------
        Mechanism

        Examples
        --------
        >>> from compliance_synth.target import target_of
        >>> K = [[6, -4, 2], [-4, 12, 10], [2, 10, 18]]
        >>> mech = Mechanism.of("parallel", target_of(K, "stiffness"), [[0.0, 1.0, 1.0, 0.0]] * 5)
        >>> mech.kind, mech.elements[0].tolist(), mech.values
        (PARALLEL, [1.0, 0.0, -1.0], None)
        """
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
