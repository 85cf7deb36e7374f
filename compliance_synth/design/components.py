"""The components of a :class:`~compliance_synth.design.mechanism.Mechanism`: one frozen class per geometry.

Every component has the same interface -- ``name``, ``type``, ``value``, ``fixed``, ``space``,
``row`` (its geometry as a mechanism file writes it) and ``element`` (its unit screw) -- so a
mechanism, its file and its consumers handle a list of them without knowing the geometry.  A
planar component's screw is a homogeneous 3-vector (a twist for a point, a wrench for a line,
:mod:`~compliance_synth.behaviour.duality`); a spatial one (6-vectors, for 6×6 behaviours) is a separate
class with the same interface, so neither forks the Mechanism.

Planar components (the paper's four elements, Eqs. 1 and 4):

* :class:`Joint` -- a revolute joint (``type="revolute"``) at a position, twist ``[y, −x, 1]``;
  its value is a compliance, rad/(force·length); or a prismatic joint (``type="prismatic"``)
  along a unit direction n̂, twist ``[n̂; 0]`` (a point at infinity); its value is a compliance,
  length/force, and its ``position`` is only where it is drawn;
* :class:`Spring` -- a line spring (``type="line"``) on an axis (a point on it and its unit
  direction), with its two attachment points, wrench ``[n̂; d]``; its value is a stiffness,
  force/length; or a torsional spring (``type="torsional"``), wrench ``[0, 0, 1]`` (a pure couple:
  the line at infinity); its value is a stiffness, force·length/rad, and its ``point`` is only
  where it is drawn.

``row`` is the component's geometry as the Mechanism's ``geometry`` array holds it: a revolute
joint's position ``(x, y)``, a prismatic joint's direction ``(nx, ny)`` as written, a line
spring's ``(px, py, dx, dy)``, a torsional spring's four NaN (it has no geometry); ``type`` says
which is which.  A revolute joint or line spring is exactly what it was before the other types.

Coordinates are held as tuples of Python floats, exactly the floats a file carries (YAML writes
them by ``repr``, which reads back to the same float).  Numpy only.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Protocol

import numpy as np

from compliance_synth.behaviour.duality import LINES, POINTS, Geometry

__all__ = ["Component", "Joint", "Spring", "PLANAR", "COMPONENTS", "component_of", "JOINT_TYPES",
           "SPRING_TYPES", "AT_INFINITY_TYPES"]

# The space a planar component lives in (screws are homogeneous 3-vectors; behaviours 3×3).
PLANAR = "planar"

JOINT_TYPES = ("revolute", "prismatic")  # Eq. 1: t = [y, −x, 1] or [n̂; 0]
SPRING_TYPES = ("line", "torsional")  # Eq. 4: w = [n̂; d] or [0, 0, 1]
# The types whose screw is at infinity (a point at infinity, the line at infinity): no position,
# no reach limit, not judged for conflicts, crossings or a workspace.
AT_INFINITY_TYPES = frozenset({"prismatic", "torsional"})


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


def _unit_pair(p, name):
    """A written direction as a tuple of two Python floats (refused when zero)."""
    d = _pair(p)
    if d == (0.0, 0.0):
        raise ValueError(f"{name}: a direction must not be zero")
    return d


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
    position : tuple of float, length 2, or None
        ``(x, y)``, length units: a revolute joint's axis; a prismatic joint's drawing position
        only (None until a :class:`~compliance_synth.design.mechanism.Mechanism` gives it the
        default, the midpoint of its chain neighbours or the centre).
    value : float or None
        The joint compliance: rad/(force·length) for a revolute joint, length/force for a
        prismatic one; None for geometry only.
    fixed : bool
        Whether the designer placed it.
    type : str
        ``"revolute"`` or ``"prismatic"``.
    direction : tuple of float, length 2, or None
        A prismatic joint's direction of translation as written (None for a revolute joint).

    Examples
    --------
    >>> j = Joint("J1", (-2.0, -2.0), 0.5)
    >>> j.row, j.element.tolist(), j.type, j.space
    ((-2.0, -2.0), [-2.0, 2.0, 1.0], 'revolute', 'planar')
    >>> p = Joint.prismatic("J2", (3.0, 4.0), 0.01)
    >>> p.row, p.element.tolist(), p.type, p.position
    ((3.0, 4.0), [0.6, 0.8, 0.0], 'prismatic', None)
    """

    name: str
    position: tuple | None
    value: float | None = None
    fixed: bool = False
    type: str = "revolute"
    direction: tuple | None = None
    space: ClassVar[str] = PLANAR
    geometry: ClassVar[Geometry] = POINTS  # its screw is a point's twist (at infinity for a prismatic joint)

    def __post_init__(self):
        if self.type not in JOINT_TYPES:
            raise ValueError(f"{self.name}: a joint's type is one of {', '.join(JOINT_TYPES)}, got {self.type!r}")
        if self.type == "revolute":
            if self.direction is not None:
                raise ValueError(f"{self.name}: a revolute joint has no direction")
            object.__setattr__(self, "position", _pair(self.position))
        else:
            if self.direction is None:
                raise ValueError(f"{self.name}: a prismatic joint needs its direction")
            object.__setattr__(self, "direction", _unit_pair(self.direction, self.name))
            if self.position is not None:
                object.__setattr__(self, "position", _pair(self.position))
        object.__setattr__(self, "value", _value(self.value))
        object.__setattr__(self, "fixed", bool(self.fixed))

    @classmethod
    def prismatic(cls, name, direction, value=None, fixed=False, position=None):
        """A prismatic joint along ``direction`` (drawn at ``position``, or where the Mechanism puts it)."""
        return cls(name, position, value, fixed, "prismatic", direction)

    @property
    def row(self) -> tuple:
        """Its geometry as written: ``(x, y)`` for a revolute joint, the direction ``(nx, ny)``
        for a prismatic one (tuple of float)."""
        return self.position if self.type == "revolute" else self.direction

    @property
    def element(self) -> np.ndarray:
        """Its unit twist, ndarray shape (3,): ``[y, −x, 1]`` (Eq. 1), or ``[n̂; 0]`` for a
        prismatic joint (Eq. 1, a point at infinity)."""
        if self.type == "prismatic":
            d = np.array(self.direction, float)
            return np.array([d[0], d[1], 0.0]) / np.sqrt(d[0] * d[0] + d[1] * d[1])
        return POINTS.from_written(np.array([self.row], float))[0]

    @classmethod
    def from_row(cls, name, row, value=None, fixed=False, attachments=None, type="revolute", drawn=None):
        """A joint from its written row: ``(x, y)``, or a prismatic joint's direction ``(nx, ny)``
        (drawn at ``drawn``); ``attachments`` must be None: joints have none."""
        if attachments is not None:
            raise ValueError(f"{name}: a joint has no attachment points")
        if type == "prismatic":
            return cls.prismatic(name, row, value, fixed, drawn)
        return cls(name, row, value, fixed, type)


@dataclass(frozen=True)
class Spring:
    """A planar line spring.

    Attributes
    ----------
    name : str
        ``S1`` .. ``Sn``.
    point : tuple of float, length 2, or None
        A point on its axis, length units (the foot from the stiffness centre, or the point a
        fixed spring was given at); a torsional spring's drawing point only (None until a
        :class:`~compliance_synth.design.mechanism.Mechanism` gives it the stiffness centre).
    direction : tuple of float, length 2, or None
        Its axis direction as written (unit for what csynth writes); None for a torsional spring.
    value : float or None
        The stiffness: axial, force/length, for a line spring; force·length/rad for a torsional
        one; None for geometry only.
    fixed : bool
        Whether the designer placed it.
    attachments : tuple of two (x, y) tuples, or None
        Its two attachment points, length units; None where none are written (always for a
        torsional spring).
    type : str
        ``"line"`` or ``"torsional"``.

    Examples
    --------
    >>> s = Spring("S1", (0.0, 1.0), (1.0, 0.0), 2.0, attachments=[[-0.5, 1.0], [0.5, 1.0]])
    >>> s.row, s.element.tolist(), s.attachments
    ((0.0, 1.0, 1.0, 0.0), [1.0, 0.0, -1.0], ((-0.5, 1.0), (0.5, 1.0)))
    >>> t = Spring.torsional("S2", 3.0)
    >>> t.element.tolist(), t.type, t.point, len(t.row)
    ([0.0, 0.0, 1.0], 'torsional', None, 4)
    """

    name: str
    point: tuple | None
    direction: tuple | None
    value: float | None = None
    fixed: bool = False
    attachments: tuple | None = None
    type: str = "line"
    space: ClassVar[str] = PLANAR
    geometry: ClassVar[Geometry] = LINES  # its screw is a line's wrench (the line at infinity for a torsional spring)

    def __post_init__(self):
        if self.type not in SPRING_TYPES:
            raise ValueError(f"{self.name}: a spring's type is one of {', '.join(SPRING_TYPES)}, got {self.type!r}")
        if self.type == "torsional":
            if self.direction is not None or self.attachments is not None:
                raise ValueError(f"{self.name}: a torsional spring has no axis and no attachment points")
            if self.point is not None:
                object.__setattr__(self, "point", _pair(self.point))
        else:
            object.__setattr__(self, "point", _pair(self.point))
            object.__setattr__(self, "direction", _pair(self.direction))
        object.__setattr__(self, "value", _value(self.value))
        object.__setattr__(self, "fixed", bool(self.fixed))
        if self.attachments is not None:
            a = self.attachments
            if len(a) != 2:
                raise ValueError(f"{self.name}: expected two attachment points, got {len(a)}")
            object.__setattr__(self, "attachments", (_pair(a[0]), _pair(a[1])))

    @classmethod
    def torsional(cls, name, value=None, fixed=False, point=None):
        """A torsional spring (drawn at ``point``, or where the Mechanism puts it)."""
        return cls(name, point, None, value, fixed, None, "torsional")

    @property
    def row(self) -> tuple:
        """Its geometry as written: ``(px, py, dx, dy)`` (tuple of float); four NaN for a
        torsional spring (no geometry)."""
        if self.type == "torsional":
            return (float("nan"),) * 4
        return self.point + self.direction

    @property
    def element(self) -> np.ndarray:
        """Its unit wrench, ndarray shape (3,): ``[n, m]`` (Eq. 4), or ``[0, 0, 1]`` for a
        torsional spring (Eq. 4, the line at infinity)."""
        if self.type == "torsional":
            return np.array([0.0, 0.0, 1.0])
        return LINES.from_written(np.array([self.row], float))[0]

    @classmethod
    def from_row(cls, name, row, value=None, fixed=False, attachments=None, type="line", drawn=None):
        """A spring from its written row ``(px, py, dx, dy)`` and its attachment points (or None);
        a torsional spring ignores the row and is drawn at ``drawn``."""
        if type == "torsional":
            return cls.torsional(name, value, fixed, drawn)
        return cls(name, row[:2], row[2:], value, fixed, attachments, type)


# The planar component class of each geometry (a mechanism's elements).
COMPONENTS = {POINTS: Joint, LINES: Spring}


def component_of(geometry: Geometry, name: str, row, value=None, fixed=False, attachments=None, type=None,
                 drawn=None):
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
    type : str, optional
        One of :data:`JOINT_TYPES` / :data:`SPRING_TYPES` (default revolute / line); a prismatic
        joint's row is its direction, a torsional spring's row is ignored.
    drawn : array_like, shape (2,), or None
        A prismatic joint's or torsional spring's drawing position.

    Returns
    -------
    Joint or Spring
    """
    cls = COMPONENTS[geometry]
    if type is None or type in ("revolute", "line"):
        return cls.from_row(name, [float(x) for x in row], value, fixed, attachments)
    return cls.from_row(name, [float(x) for x in row], value, fixed, attachments, type, drawn)
