"""What the diagram draws of one mechanism: :class:`Mech`, from a :class:`~compliance_synth.design.mechanism.Mechanism`.

The scene (:mod:`.scene`), the regions (:mod:`.regions`) and the drawing (:mod:`.drawing`) read
only this object: its components are typed (:class:`_Joint`, :class:`_Spring`, one per component
type of the Mechanism), its construction is read from the Mechanism's record.  The diagram takes
a Mechanism and nothing else (a mechanism file is read by ``schemas``).  Numpy only.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from compliance_synth.design.mechanism import Mechanism
from compliance_synth.geometry import screws
from compliance_synth.numerics.linalg3 import norm
from compliance_synth.tolerances import AT_INFINITY


# What a diagram can show: the paper's construction, the build view, or both side by side.
VIEWS = ("construction", "build", "both")


def _vec2(value):
    """A finite 2-vector as a float array, or None (missing, null, malformed, infinite)."""
    if value is None:
        return None
    try:
        v = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        return None
    if v.shape != (2,) or not np.all(np.isfinite(v)):
        return None
    return v


def _number(value):
    if value is None or isinstance(value, bool):
        return None
    try:
        x = float(value)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def decimals_for(scale):
    """Decimals that show 4 significant digits of ``scale`` (> 0): 200 -> 1, 4 -> 3, 0.16 -> 4.
    The exponent is read from the number's own decimal form (no logarithm: the same on every CPU)."""
    if not (scale > 0 and math.isfinite(scale)):
        return 3
    exponent = int(f"{scale:.3e}".split("e")[1])
    return min(max(3 - exponent, 0), 15)


def fixed_text(v, decimals):
    """``v`` with ``decimals`` decimals, ASCII minus, never "-0.0"."""
    text = f"{float(v):.{decimals}f}"
    return text[1:] if text.startswith("-") and float(text) == 0 else text


def decimal_step(decimals):
    """The resolution of ``decimals`` decimals as text: 0 -> "1", 2 -> "0.01"."""
    return "1" if decimals <= 0 else "0." + "0" * (decimals - 1) + "1"


def finite_point(twist):
    """Point of a homogeneous twist, or None at (or numerically near) infinity."""
    t = np.asarray(twist, dtype=float)
    if not np.all(np.isfinite(t)) or abs(t[2]) <= AT_INFINITY * norm(t):
        return None
    p = screws.point_from_twist(t)
    return p if np.all(np.isfinite(p)) else None


def spread_of(points):
    """The larger side of the bounding box of ``points`` (0 for none), in length units."""
    if not points:
        return 0.0
    arr = np.asarray(points, dtype=float)
    return float(np.max(np.ptp(arr, axis=0)))


@dataclass(frozen=True)
class _Joint:
    """A joint as the diagram draws it: ``position`` (ndarray shape (2,), length units), its
    ``value`` (finite compliance or None), ``fixed``."""

    type: ClassVar[str] = "revolute"
    name: str
    fixed: bool
    value: float | None
    position: np.ndarray

    def points(self):
        """The points it occupies: its position."""
        return [self.position]

    def whitened(self, pt, line):
        """This joint with its position mapped by ``pt``."""
        return dataclasses.replace(self, position=pt(self.position))


@dataclass(frozen=True)
class _Spring:
    """A spring as the diagram draws it: its axis (``point``, unit ``direction``, unit ``wrench``),
    its ``value`` (finite stiffness or None), ``fixed``, its attachment points as given (or None)
    and the ``ends`` drawn (the attachment points, or the axis point ± half a length:
    ``ends_given`` says which)."""

    type: ClassVar[str] = "line"
    name: str
    fixed: bool
    value: float | None
    point: np.ndarray
    direction: np.ndarray
    wrench: np.ndarray
    attachments: tuple | None
    ends: tuple = ()
    ends_given: bool = False

    def points(self):
        """The points it occupies: its axis point and its two ends."""
        return [self.point, *self.ends]

    def whitened(self, pt, line):
        """This spring with its axis mapped by ``line`` and its points by ``pt``."""
        wrench = line(self.wrench)
        ends = (pt(self.ends[0]), pt(self.ends[1]))
        return dataclasses.replace(self, wrench=wrench, direction=screws.line_from_wrench(wrench)[1],
                                   point=pt(self.point), ends=ends,
                                   attachments=None if self.attachments is None else ends)


@dataclass(frozen=True)
class _Prismatic:
    """A prismatic joint as the diagram draws it: a slider at its drawing ``position`` (ndarray
    shape (2,), length units: where the file draws it, which does not change C) on a rail along
    its unit ``direction``, its ``value`` (finite compliance, length/force, or None), ``fixed``."""

    type: ClassVar[str] = "prismatic"
    name: str
    fixed: bool
    value: float | None
    position: np.ndarray
    direction: np.ndarray

    def points(self):
        """The points it occupies: its drawing position."""
        return [self.position]

    def whitened(self, pt, line):
        """This joint with its position mapped by ``pt`` and its direction by ``pt``'s linear part."""
        p = pt(self.position)
        d = pt(self.position + self.direction) - p
        return dataclasses.replace(self, position=p, direction=d / norm(d))


@dataclass(frozen=True)
class _Torsional:
    """A torsional spring as the diagram draws it: a spiral at its drawing ``point`` (ndarray shape
    (2,), length units: it acts as a pure couple, wherever it is), its ``value`` (finite stiffness,
    force·length/rad, or None), ``fixed``."""

    type: ClassVar[str] = "torsional"
    name: str
    fixed: bool
    value: float | None
    point: np.ndarray

    def points(self):
        """The points it occupies: its drawing point."""
        return [self.point]

    def whitened(self, pt, line):
        """This spring with its point mapped by ``pt``."""
        return dataclasses.replace(self, point=pt(self.point))


def _drawn_joint(mech, joint):
    """A Mechanism's :class:`~compliance_synth.design.components.Joint` as drawn; None when its position
    is not finite."""
    position = _vec2(joint.position)
    if position is None:
        return None
    return _Joint(joint.name, joint.fixed, _number(joint.value), position)


def _drawn_spring(mech, spring):
    """A Mechanism's :class:`~compliance_synth.design.components.Spring` as drawn (its ends set later);
    None when its axis is not finite.  Its attachment points are drawn as given when every
    spring has them (``mech.attachments``), else every spring gets the default ends."""
    p, d = _vec2(spring.point), _vec2(spring.direction)
    if p is None or d is None or not norm(d) > 0:
        return None
    att = None
    if mech.attachments is not None or (mech.typed and all(  # a torsional spring has none to give
            c.attachments is not None for c in mech.components if c.type == "line")):
        pts = [_vec2(a) for a in spring.attachments]
        att = (pts[0], pts[1]) if all(a is not None for a in pts) else None
    return _Spring(spring.name, spring.fixed, _number(spring.value), p, d / norm(d),
                   screws.wrench_from_line(p, d), att)


def _drawn_prismatic(mech, joint):
    """A prismatic :class:`~compliance_synth.design.components.Joint` as drawn; None when its drawing
    position or its direction is not finite."""
    p, d = _vec2(joint.position), _vec2(joint.direction)
    if p is None or d is None or not norm(d) > 0:
        return None
    return _Prismatic(joint.name, joint.fixed, _number(joint.value), p, d / norm(d))


def _drawn_torsional(mech, spring):
    """A torsional :class:`~compliance_synth.design.components.Spring` as drawn; None when its drawing
    point is not finite."""
    p = _vec2(spring.point)
    return None if p is None else _Torsional(spring.name, spring.fixed, _number(spring.value), p)


# A component as drawn, by its type.
_DRAWN = {"revolute": _drawn_joint, "line": _drawn_spring, "prismatic": _drawn_prismatic,
          "torsional": _drawn_torsional}


def _record_line(spec):
    """A construction record's line ``{point, direction}`` -> unit wrench, or None (at infinity:
    null, or not finite)."""
    if not isinstance(spec, dict):
        return None
    p, d = _vec2(spec.get("point")), _vec2(spec.get("direction"))
    if p is None or d is None or not norm(d) > 0:
        return None
    return screws.wrench_from_line(p, d)


def _workspace_region(region):
    """The settings' workspace (a :class:`~compliance_synth.geometry.workspace.Workspace`) as the drawing's
    dict: ``{"kind": "polygon", "vertices": (n, 2)}`` (a box is its four corners) or ``{"kind":
    "disk", "centre", "radius"}``; None when there is none."""
    if region is None:
        return None
    if region.kind == "disk":
        centre = _vec2(region.centre)
        radius = _number(region.radius)
        if centre is None or radius is None or not radius > 0:
            return None
        return {"kind": "disk", "centre": centre, "radius": radius}
    v = np.asarray(region.vertices, dtype=float)
    if v.ndim != 2 or v.shape[1] != 2 or len(v) < 3 or not np.all(np.isfinite(v)):
        return None
    return {"kind": "polygon", "vertices": v}


def workspace_points(ws):
    """Points whose bounding box is the workspace's (a disk's four extreme points)."""
    if ws is None:
        return []
    if ws["kind"] == "disk":
        c, r = ws["centre"], ws["radius"]
        return [c + np.array([r, 0.0]), c - np.array([r, 0.0]), c + np.array([0.0, r]), c - np.array([0.0, r])]
    return list(ws["vertices"])


class Mech:
    """The mechanism as the diagram draws it, from a :class:`~compliance_synth.design.mechanism.Mechanism`.

    ``kind`` (:data:`duality.SERIAL` | :data:`duality.PARALLEL`); ``components``: :class:`_Joint`
    or :class:`_Spring` (those with finite geometry), ``count`` (all of them, drawn or not);
    ``normalization`` of the target, and from it ``centre`` and ``ell``; the construction record:
    ``has_construction``, ``roles`` (role -> component name), ``lines`` (name -> unit wrench),
    ``points`` (name -> point), ``ratio``; the units' names; ``workspace``
    (:func:`_workspace_region`, or None).  Nothing is parsed or computed again: the numbers are
    the Mechanism's as written, the normalization its target's.
    """

    def __init__(self, mech):
        if not isinstance(mech, Mechanism):
            raise TypeError(f"expected a compliance_synth.design.mechanism.Mechanism, got {type(mech).__name__}")
        kind = self.kind = mech.kind
        self.count = mech.n  # components in the mechanism, drawn or not
        units = mech.units or {}
        self.length_unit, self.force_unit = units.get("length"), units.get("force")
        self.workspace = _workspace_region(mech.settings.workspace if mech.settings is not None else None)
        self.normalization = mech.target.normalization  # once: the centre, ℓ and the whitened frame
        self.centre = self._centre()
        self.ell = self._ell()
        drawn = [_DRAWN[c.type](mech, c) for c in mech.components]
        self.components = [c for c in drawn if c is not None]
        if kind.attached:
            self.components = self._with_ends(self.components)
        self.by_name = {c.name: c for c in self.components}
        cons = mech.construction or {}
        self.has_construction = mech.construction is not None
        roles = cons.get("roles") or {}
        self.roles = {r: str(roles.get(r, r)) for r in kind.names}
        self.lines = {k: w for k, spec in (cons.get("lines") or {}).items() if (w := _record_line(spec)) is not None}
        self.points = {k: p for k, val in (cons.get("points") or {}).items() if (p := _vec2(val)) is not None}
        self.ratio = _number(cons.get("ratio"))

    def _centre(self):
        if self.normalization is None:  # a target of rank 1 or 2: no centre
            return None
        r = np.asarray(self.normalization.centre, float)
        return r if np.all(np.isfinite(r)) else None

    def _ell(self):
        """Characteristic length sqrt(tr(D)/c_phi) in the centre frame (``docs/definitions.md``), or
        None (also below rank 3: the limits then come from the components)."""
        if self.normalization is None:
            return None
        val = float(self.normalization.ell)
        return val if math.isfinite(val) and val > 0 else None

    def _with_ends(self, springs):
        """Every spring with its ends: its attachment points as given, or its axis point ± half a
        length (ℓ, within 0.15 to 0.6 of the springs' spread)."""
        pts = [c.point for c in springs]
        spread = spread_of(pts)
        length = self.ell if self.ell is not None else (spread if spread > 0 else 1.0)
        if spread > 0:
            length = min(max(length, 0.15 * spread), 0.6 * spread)
        return [c if c.type == "torsional" else  # a couple: no axis, no ends
                dataclasses.replace(c, ends=c.attachments, ends_given=True) if c.attachments is not None else
                dataclasses.replace(c, ends=(c.point - 0.5 * length * c.direction, c.point + 0.5 * length * c.direction))
                for c in springs]

    def whitened_components(self, pt, line):
        """The components with their points mapped by ``pt`` and their lines by ``line``."""
        return [c.whitened(pt, line) for c in self.components]

    def points_of(self, comp):
        """The points component ``comp`` occupies (a joint's position; a spring's axis point and ends)."""
        return comp.points()

    def component_points(self):
        """The points every component occupies, in order."""
        return [p for c in self.components for p in c.points()]

    def role(self, role_name):
        return self.by_name.get(self.roles.get(role_name, role_name))
