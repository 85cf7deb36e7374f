"""The components of a :class:`~compliance_synth.design.mechanism.Mechanism`: one frozen class per geometry.

Every component has the same interface -- ``name``, ``type``, ``value``, ``fixed``, ``space``,
``row`` (its geometry as a mechanism file writes it) and ``element`` (its unit screw) -- so a
mechanism, its file and its consumers handle a list of them without knowing the geometry.  A
planar component's screw is a homogeneous 3-vector (a twist for a point, a wrench for a line,
:mod:`~compliance_synth.behaviour.duality`); a spatial one (6-vectors, for 6×6 behaviours) is a separate
class with the same interface, so neither forks the Mechanism.

Planar components today:

* :class:`Joint` -- a revolute joint (``type="revolute"``) at a position; its value is a
  compliance, rad/(force·length);
* :class:`Spring` -- a line spring (``type="line"``) on an axis (a point on it and its unit
  direction), with its two attachment points; its value is a stiffness, force/length.

Coordinates are held as tuples of Python floats, exactly the floats a file carries (YAML writes
them by ``repr``, which reads back to the same float).  Numpy only.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Protocol

import numpy as np

from compliance_synth.behaviour.duality import LINES, POINTS, Geometry

__all__ = ["Component", "Joint", "Spring", "PLANAR", "COMPONENTS", "component_of"]

# The space a planar component lives in (screws are homogeneous 3-vectors; behaviours 3×3).
PLANAR = "planar"


class Component(Protocol):
    """What every component of a mechanism has (planar or spatial, any type)."""

    name: str
    type: str
    value: float | None
    fixed: bool
    space: ClassVar[str]
    geometry: ClassVar[Geometry]

    @property
    def row(self) -> tuple: ...

    @property
    def element(self) -> np.ndarray: ...


def _pair(p):
    """``p`` as a tuple of two Python floats."""
    return (float(p[0]), float(p[1]))


def _value(v):
    """A component's value as a Python float, or None (geometry only)."""
    return None if v is None else float(v)


@dataclass(frozen=True)
class Joint:
    """A planar joint.

    Attributes
    ----------
    name : str
        ``J1`` .. ``Jn``, from the base to the end effector.
    position : tuple of float, length 2
        ``(x, y)``, length units.
    value : float or None
        The joint compliance, rad/(force·length); None for geometry only.
    fixed : bool
        Whether the designer placed it.
    type : str
        ``"revolute"`` (the one planar joint type so far).

    Examples
    --------
    >>> j = Joint("J1", (-2.0, -2.0), 0.5)
    >>> j.row, j.element.tolist(), j.type, j.space
    ((-2.0, -2.0), [-2.0, 2.0, 1.0], 'revolute', 'planar')
    """

    name: str
    position: tuple
    value: float | None = None
    fixed: bool = False
    type: str = "revolute"
    space: ClassVar[str] = PLANAR
    geometry: ClassVar[Geometry] = POINTS  # its screw is a point's twist

    def __post_init__(self):
        object.__setattr__(self, "position", _pair(self.position))
        object.__setattr__(self, "value", _value(self.value))
        object.__setattr__(self, "fixed", bool(self.fixed))

    @property
    def row(self) -> tuple:
        """Its geometry as written: ``(x, y)`` (tuple of float)."""
        return self.position

    @property
    def element(self) -> np.ndarray:
        """Its unit twist ``[y, −x, 1]``, ndarray shape (3,) (Eq. 1)."""
        return POINTS.from_written(np.array([self.row], float))[0]

    @classmethod
    def from_row(cls, name, row, value=None, fixed=False, attachments=None):
        """A joint from its written row ``(x, y)`` (``attachments`` must be None: joints have none)."""
        if attachments is not None:
            raise ValueError(f"{name}: a joint has no attachment points")
        return cls(name, row, value, fixed)


@dataclass(frozen=True)
class Spring:
    """A planar line spring.

    Attributes
    ----------
    name : str
        ``S1`` .. ``Sn``.
    point : tuple of float, length 2
        A point on its axis, length units (the foot from the stiffness centre, or the point a
        fixed spring was given at).
    direction : tuple of float, length 2
        Its axis direction as written (unit for what csynth writes).
    value : float or None
        The axial stiffness, force/length; None for geometry only.
    fixed : bool
        Whether the designer placed it.
    attachments : tuple of two (x, y) tuples, or None
        Its two attachment points, length units; None where none are written.
    type : str
        ``"line"`` (the one planar spring type so far).

    Examples
    --------
    >>> s = Spring("S1", (0.0, 1.0), (1.0, 0.0), 2.0, attachments=[[-0.5, 1.0], [0.5, 1.0]])
    >>> s.row, s.element.tolist(), s.attachments
    ((0.0, 1.0, 1.0, 0.0), [1.0, 0.0, -1.0], ((-0.5, 1.0), (0.5, 1.0)))
    """

    name: str
    point: tuple
    direction: tuple
    value: float | None = None
    fixed: bool = False
    attachments: tuple | None = None
    type: str = "line"
    space: ClassVar[str] = PLANAR
    geometry: ClassVar[Geometry] = LINES  # its screw is a line's wrench

    def __post_init__(self):
        object.__setattr__(self, "point", _pair(self.point))
        object.__setattr__(self, "direction", _pair(self.direction))
        object.__setattr__(self, "value", _value(self.value))
        object.__setattr__(self, "fixed", bool(self.fixed))
        if self.attachments is not None:
            a = self.attachments
            if len(a) != 2:
                raise ValueError(f"{self.name}: expected two attachment points, got {len(a)}")
            object.__setattr__(self, "attachments", (_pair(a[0]), _pair(a[1])))

    @property
    def row(self) -> tuple:
        """Its geometry as written: ``(px, py, dx, dy)`` (tuple of float)."""
        return self.point + self.direction

    @property
    def element(self) -> np.ndarray:
        """Its unit wrench ``[n, m]``, ndarray shape (3,) (Eq. 4)."""
        return LINES.from_written(np.array([self.row], float))[0]

    @classmethod
    def from_row(cls, name, row, value=None, fixed=False, attachments=None):
        """A spring from its written row ``(px, py, dx, dy)`` and its attachment points (or None)."""
        return cls(name, row[:2], row[2:], value, fixed, attachments)


# The planar component class of each geometry (a mechanism's elements).
COMPONENTS = {POINTS: Joint, LINES: Spring}


def component_of(geometry: Geometry, name: str, row, value=None, fixed=False, attachments=None):
    """The planar component of ``geometry`` from its written row.

    Parameters
    ----------
    geometry : duality.Geometry
        :data:`~duality.POINTS` (a :class:`Joint`) or :data:`~duality.LINES` (a :class:`Spring`).
    name : str
    row : array_like, shape (2,) or (4,)
        ``(x, y)`` or ``(px, py, dx, dy)``, length units.
    value : float or None
    fixed : bool
    attachments : array_like, shape (2, 2), or None

    Returns
    -------
    Joint or Spring
    """
    return COMPONENTS[geometry].from_row(name, [float(x) for x in row], value, fixed, attachments)
