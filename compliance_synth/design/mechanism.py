"""The Mechanism: one synthesized (or read) mechanism as every later layer sees it.

The path runs one way: spec → model → :func:`synthesis.synthesize` → :class:`Mechanism`
→ verify / quality → file and diagram, and back: the mechanism file's reader returns one.  A
Mechanism holds its components (:mod:`.components`: joints or springs, each with its geometry
*as written*, the floats a mechanism file carries -- YAML writes them by ``repr``, which reads back
to the same float -- its value and its fixed flag), the target with its one normalization (:class:`~compliance_synth.behaviour.target.Target`), the
construction record, the warnings and the settings that produced it.  ``schemas/`` maps it to and
from the mechanism file; nothing downstream recomputes what it holds.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from compliance_synth.behaviour.duality import KINDS, LINES, POINTS, ElementKind
from compliance_synth.behaviour.kernel import RankedBehaviour, design_length, ranked_behaviour
from compliance_synth.behaviour.target import Target
from compliance_synth.design.attachments import ATTACHMENT_BEYOND, least_spring_length, spring_attachments
from compliance_synth.design.components import AT_INFINITY_TYPES, PLANAR, component_of
from compliance_synth.design.conflicts import with_conflict_warnings
from compliance_synth.design.options import SynthesisOptions
from compliance_synth.design.record import construction_record
from compliance_synth.geometry.screws import line_from_wrench, point_from_twist

__all__ = ["Mechanism", "from_synthesis"]


@dataclass(frozen=True, eq=False)
class Mechanism:
    """A serial chain of joints or a parallel suspension of springs, with its target.

    The one model of a mechanism past the file edge: synthesis results become one
    (:func:`from_synthesis`), the mechanism file's reader returns one, and verification, quality,
    rounding, conflicts, the file's document and the diagram take one.  It holds its components
    (:mod:`~compliance_synth.design.components`); the arrays its consumers read (``geometry``,
    ``values``, ``elements``, ``fixed``, ``attachments``, ``names``) are derived from them.

    Attributes
    ----------
    kind : duality.ElementKind
        :data:`~duality.SERIAL` or :data:`~duality.PARALLEL`.
    target : target.Target
        The behaviour to realize, validated and normalized once.
    components : tuple of Joint or tuple of Spring
        In name order (``J1..Jn`` / ``S1..Sn``); every one's screws of the kind's element geometry
        (points for a chain, lines for a suspension), every one in ``space``; either every one has
        a value or none does (geometry only).
    space : str
        ``"planar"`` (3×3 behaviours, homogeneous 3-vector screws).
    construction : dict or None
        The construction record (file form, :func:`record.construction_record`), or None.
    warnings : tuple of str
        What the synthesis warned of, then the conflicts (:func:`from_synthesis`); for a
        mechanism read from a file, its ``achieved.warnings`` as written.
    settings : options.SynthesisOptions or None
        None for a mechanism read from a file without them.
    units : dict or None
        ``{"length": ..., "force": ...}`` (a file's value unit kept as read beside them).
    extra : dict
        What a file carried beyond these fields (``achieved``, ``deviation``, ``quality``,
        ``written_by``), kept verbatim as plain data; empty for a synthesized mechanism.

    Examples
    --------
    >>> from compliance_synth import synthesize_serial
    >>> C = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
    >>> mech = from_synthesis(synthesize_serial(C, seed=0))
    >>> mech.mechanism, mech.n, mech.names, mech.geometry.shape, mech.elements.shape
    ('serial', 5, ('J1', 'J2', 'J3', 'J4', 'J5'), (5, 2), (5, 3))
    >>> mech.space, mech.components[0].type, mech.components[0].name
    ('planar', 'revolute', 'J1')
    >>> mech.centre.round(6).tolist(), round(mech.ell, 6), round(mech.kappa, 6)
    ([1.214286, -1.142857], 1.071429, 3.5)
    """

    kind: ElementKind
    target: Target
    components: tuple
    space: str = PLANAR
    construction: dict | None = None
    warnings: tuple = ()
    settings: SynthesisOptions | None = None
    units: dict | None = None
    extra: dict = field(default_factory=dict)  # what a file carried beyond these (kept verbatim)

    def __post_init__(self):
        comps = tuple(self.components)
        object.__setattr__(self, "components", comps)
        for c in comps:  # any component type whose screws are the kind's elements, in this space
            if getattr(c, "geometry", None) is not self.kind.element or getattr(c, "space", None) != self.space:
                raise TypeError(f"a {self.space} {self.kind.mechanism} mechanism has {self.kind.components}, "
                                f"got {type(c).__name__} ({getattr(c, 'space', None)})")
        given = [c.value is not None for c in comps]
        if any(given) and not all(given):
            raise ValueError("give a value for every component or for none (geometry only)")
        object.__setattr__(self, "components", _drawn(comps, self.kind, self.target))
        object.__setattr__(self, "warnings", tuple(self.warnings))

    @property
    def mechanism(self) -> str:
        """"serial" or "parallel"."""
        return self.kind.mechanism

    @property
    def n(self) -> int:
        """The number of components (a count; a normalization is ``target.normalization``)."""
        return len(self.components)

    @property
    def names(self):
        """The components' names, ``J1..Jn`` / ``S1..Sn`` (tuple of str)."""
        return tuple(c.name for c in self.components)

    @property
    def types(self):
        """The components' types (tuple of str: ``"revolute"``, ``"prismatic"``, ``"line"``,
        ``"torsional"``)."""
        return tuple(c.type for c in self.components)

    @property
    def typed(self) -> bool:
        """Whether a component is at infinity (a prismatic joint or a torsional spring)."""
        return any(t in AT_INFINITY_TYPES for t in self.types)

    @property
    def finite(self) -> tuple:
        """Per component whether it is a revolute joint / line spring (tuple of bool): the ones
        judged for reach, conflicts, crossings and a workspace."""
        return tuple(t not in AT_INFINITY_TYPES for t in self.types)

    @cached_property
    def geometry(self) -> np.ndarray:
        """Joint positions ``(n, 2)``, or spring rows ``(px, py, dx, dy)`` ``(n, 4)``, length
        units, as written (read-only).  Typed rows (:attr:`types` says which): a prismatic joint's
        row is its direction ``(nx, ny)`` as written, a torsional spring's row is four NaN (it has
        no geometry); their drawing positions are the components' ``position`` / ``point``."""
        width = 2 if self.kind.element is POINTS else 4
        return _read_only(np.array([c.row for c in self.components], dtype=float).reshape(self.n, width))

    @cached_property
    def values(self) -> np.ndarray | None:
        """Compliances (rad/(force·length)) or stiffnesses (force/length) ``(n,)``, read-only;
        None for geometry only."""
        if not self.components or self.components[0].value is None:
            return None
        return _read_only(np.array([c.value for c in self.components], dtype=float))

    @property
    def fixed(self) -> tuple:
        """Which components the designer placed (tuple of bool, length n)."""
        return tuple(c.fixed for c in self.components)

    @cached_property
    def attachments(self) -> np.ndarray | None:
        """The springs' attachment points ``(n, 2, 2)``, length units (read-only), when every
        spring has them; None for a chain, or when a spring has none (:meth:`attachment_list`
        gives them per spring)."""
        att = [getattr(c, "attachments", None) for c in self.components]
        if not att or any(a is None for a in att):
            return None
        return _read_only(np.array(att, dtype=float))

    @cached_property
    def elements(self) -> np.ndarray:
        """Unit screws ``(n, 3)`` of the geometry as written (Eqs. 1, 4), read-only; a prismatic
        joint's ``[n̂; 0]``, a torsional spring's ``[0, 0, 1]``."""
        if self.typed:
            return _read_only(np.array([c.element for c in self.components], dtype=float).reshape(self.n, 3))
        return _read_only(self.kind.element.from_written(self.geometry))

    @property
    def centre(self):
        """The target's compliance / stiffness centre (Eqs. 54, 60), ndarray shape (2,), in length
        units; None for a rank-deficient target."""
        return self.target.centre

    @property
    def ell(self):
        """The target's characteristic length ℓ (float, length units); None for a rank-deficient target."""
        return None if self.target.ell is None else float(self.target.ell)

    @property
    def kappa(self):
        """The target's intrinsic condition number κ (float); None for a rank-deficient target."""
        return None if self.target.kappa is None else float(self.target.kappa)

    @property
    def rank(self) -> int:
        """The target's rank: 3, or 1 or 2 for a :class:`~compliance_synth.behaviour.kernel.RankedBehaviour`."""
        return getattr(self.target, "rank", 3)

    @cached_property
    def length(self) -> float:
        """The length the mechanism is sized by: ℓ, or below rank 3 the design length of its finite
        components' points (:func:`~compliance_synth.behaviour.kernel.design_length`)."""
        if self.rank == 3:
            return float(self.target.ell)
        finite = [c.row[:2] for c in self.components if c.type not in AT_INFINITY_TYPES]
        return design_length(finite, self.target.anchor)

    def attachment_list(self):
        """Per spring its two attachment points as nested lists.

        Returns
        -------
        list or None
            ``[[[x, y], [x, y]], ...]`` (an entry None where a spring has none), or None for a
            serial chain.
        """
        if not self.kind.attached:
            return None
        return [None if c.attachments is None else [list(a) for a in c.attachments] for c in self.components]

    @classmethod
    def of(cls, mechanism: str, target: Target, geometry, values=None, fixed=(), attachments=None, types=None,
           drawn=None, **fields):
        """A Mechanism from plain arrays (its components built from their rows).

        Parameters
        ----------
        mechanism : {"serial", "parallel"}
        target : target.Target
        geometry : array_like, shape (n, 2) or (n, 4)
            Joint positions, or spring rows ``(px, py, dx, dy)``, length units.
        values : array_like, shape (n,), optional
            Compliances or stiffnesses; None for geometry only.
        fixed : sequence of bool, length n, optional
            Which components the designer placed (empty: none).
        attachments : array_like, shape (n, 2, 2), or sequence of (2, 2) or None, optional
            The springs' attachment points (an entry None where a spring has none).
        types : sequence of str, length n, optional
            Per slot ``"revolute"`` / ``"prismatic"`` or ``"line"`` / ``"torsional"`` (None: all
            revolute / line).  A prismatic joint's geometry row is its direction ``(nx, ny)``; a
            torsional spring's row is ignored (NaN will do).
        drawn : sequence of (x, y) or None, length n, optional
            The drawing positions of prismatic joints / torsional springs (None: the default,
            :class:`Mechanism`).
        **fields
            The other attributes of :class:`Mechanism`.

        Returns
        -------
        Mechanism

        Examples
        --------
        >>> from compliance_synth.behaviour.target import target_of
        >>> K = [[6, -4, 2], [-4, 12, 10], [2, 10, 18]]
        >>> mech = Mechanism.of("parallel", target_of(K, "stiffness"), [[0.0, 1.0, 1.0, 0.0]] * 5)
        >>> mech.kind, mech.elements[0].tolist(), mech.values, mech.types[0]
        (PARALLEL, [1.0, 0.0, -1.0], None, 'line')
        >>> C = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
        >>> chain = Mechanism.of("serial", target_of(C, "compliance"), [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
        ...                      types=["revolute", "prismatic", "prismatic"])
        >>> chain.typed, chain.elements[1].tolist(), chain.components[1].position
        (True, [1.0, 0.0, 0.0], (0.0, 0.0))
        """
        kind = KINDS[mechanism]
        geometry = np.array(geometry, dtype=float)
        n = len(geometry)
        values = None if values is None else np.array(values, dtype=float)
        fixed = tuple(fixed) if len(fixed) else (False,) * n
        att = [None] * n if attachments is None else list(attachments)
        types = [None] * n if types is None else list(types)
        drawn = [None] * n if drawn is None else list(drawn)
        components = tuple(component_of(kind.element, name, geometry[i],
                                        None if values is None else values[i], fixed[i], att[i], types[i], drawn[i])
                           for i, name in enumerate(kind.names_of(n)))
        return cls(kind, target, components, **fields)


def _drawn(components, kind, target):
    """The components with the default drawing positions given: a prismatic joint without one at
    the midpoint of its nearest revolute neighbours along the chain (the one neighbour's position
    when only one side has one; the compliance centre without neighbours), a torsional spring
    without one at the stiffness centre (below rank 3: at the anchor of the target's direction,
    :class:`~compliance_synth.behaviour.kernel.RankedBehaviour`; a chain of prismatic joints only
    from there one design length apart along x, in chain order).  Untouched when none is missing."""
    missing = [i for i, c in enumerate(components)
               if c.type in AT_INFINITY_TYPES and (c.position if kind.element is POINTS else c.point) is None]
    if not missing:
        return components
    # the compliance and stiffness centre coincide (Eqs. 54, 60); below rank 3, the direction's anchor
    centre = tuple(float(x) for x in (target.centre if getattr(target, "rank", 3) == 3 else target.anchor))
    out = list(components)
    for i in missing:
        c = components[i]
        if kind.element is POINTS:
            before = next((components[j].position for j in range(i - 1, -1, -1)
                           if components[j].type == "revolute"), None)
            after = next((components[j].position for j in range(i + 1, len(components))
                          if components[j].type == "revolute"), None)
            sides = [p for p in (before, after) if p is not None]
            where = (tuple((a + b) / 2 for a, b in zip(*sides)) if len(sides) == 2
                     else sides[0] if sides else centre)
            if not sides and getattr(target, "rank", 3) < 3:  # an XY stage: its sliders one length apart along x
                where = (centre[0] + i * design_length([], centre), centre[1])
            out[i] = dataclasses.replace(c, position=where)
        else:
            out[i] = dataclasses.replace(c, point=centre)
    return tuple(out)


def _read_only(a):
    """``a`` made read-only (a derived array of a frozen Mechanism)."""
    a.setflags(write=False)
    return a


def from_synthesis(result, target: Target | None = None, settings: SynthesisOptions | None = None,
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
    settings : options.SynthesisOptions, optional
        What to record as having produced it (default: the result's own options).
    units : dict, optional
        ``{"length": ..., "force": ...}``.

    Returns
    -------
    Mechanism
    """
    if getattr(result, "rank", None) is not None:  # a target of rank 1 or 2: no normalization
        return _ranked_of(result, target, settings, units)
    if target is None:
        target = result.target_object
    types = getattr(result, "types", None)
    if types is not None:  # typed slots: the components built from the result's elements
        return with_conflict_warnings(_typed_of(result, target, tuple(types), settings, units), result.min_clearance)
    geometry, attachments = _WRITTEN[result.kind.element](result)
    mech = Mechanism.of(result.kind.mechanism, target, geometry, result.values,
                        fixed=tuple(bool(f) for f in result.fixed), attachments=attachments,
                        construction=construction_record(result), warnings=tuple(result.warnings),
                        settings=settings if settings is not None else result.options, units=units)
    return with_conflict_warnings(mech, result.min_clearance)


def _typed_of(result, target, types, settings, units):
    """The Mechanism of a result with typed slots (``result.types``: ``"revolute"`` /
    ``"prismatic"`` or ``"line"`` / ``"torsional"`` per slot; ``result.elements`` (n, 3) unit
    homogeneous vectors in the given frame: a prismatic joint's ``[nx, ny, 0]``, a torsional
    spring's ``[0, 0, 1]``).  Revolute joints and line springs are written as an untyped result's;
    a prismatic joint's row is its direction ``(nx, ny)``.  The paper's construction record is for
    revolute joints / line springs only: a mechanism with a prismatic joint or a torsional spring
    has none (its diagram says so)."""
    kind = result.kind
    E = np.asarray(result.elements, dtype=float)
    n = len(E)
    if len(types) != n:
        raise ValueError(f"{len(types)} types for {n} elements")
    at_infinity = [t in AT_INFINITY_TYPES for t in types]
    with np.errstate(all="ignore"):  # the finite rows only are kept; the others are NaN here
        geometry, attachments = _WRITTEN[kind.element](result)
    geometry = np.array(geometry, dtype=float)
    rows = [E[i, :2] if at_infinity[i] and kind.element is POINTS else geometry[i] for i in range(n)]
    att = None
    if attachments is not None:
        att = [None if at_infinity[i] else attachments[i] for i in range(n)]
    record = None if any(at_infinity) else construction_record(result)
    return Mechanism.of(kind.mechanism, target, rows, result.values, fixed=tuple(bool(f) for f in result.fixed),
                        attachments=att, types=types, construction=record, warnings=tuple(result.warnings),
                        settings=settings if settings is not None else result.options, units=units)


def _ranked_of(result, target, settings, units):
    """The Mechanism of a result of rank 1 or 2 (``result.rank``; ``result.types`` set): its target
    a :class:`~compliance_synth.behaviour.kernel.RankedBehaviour` (``target``: one, the matrix as
    the spec gave it, or None: the result's own).  Joints are written as a typed result's; a line
    spring's point is the foot from the anchor of the target's direction, its attachment points at
    least the design length apart (or ``min_spring_length``), centred there, or for lines through
    a virtual pivot beyond it (from a quarter of the length on: they meet at the pivot).  No
    construction record (the paper's construction is for positive definite targets), no conflicts
    judged (:func:`conflicts.mechanism_conflicts`)."""
    kind = result.kind
    if not isinstance(target, RankedBehaviour):
        target = ranked_behaviour(result.target if target is None else target, kind.form, result.rank, "rank")
    types = tuple(result.types)
    E = np.asarray(result.elements, dtype=float)
    inf = np.array([t in AT_INFINITY_TYPES for t in types])
    settings = settings if settings is not None else result.options
    att = None
    if kind.element is POINTS:
        with np.errstate(all="ignore"):  # a prismatic joint's point is at infinity: its row is its direction
            rows = np.where(inf[:, None], E[:, :2], point_from_twist(E))
    else:
        foot, d = line_from_wrench(np.where(inf[:, None], [1.0, 0.0, 0.0], E))
        anchor = np.array(target.anchor, dtype=float)
        along = (anchor[0] - foot[:, 0]) * d[:, 0] + (anchor[1] - foot[:, 1]) * d[:, 1]
        pts = foot + along[:, None] * d
        length = design_length(pts[~inf], target.anchor)
        least = least_spring_length(getattr(settings, "min_spring_length", None), length)
        ends, _ = spring_attachments(pts, d, np.full(len(E), length), None, np.full(len(E), least))
        if target.direction.kind == "pivot":  # every axis through the pivot: mounted beyond it
            half = 0.5 * (ends[:, 1] - ends[:, 0])
            shift = half + ATTACHMENT_BEYOND * length * d
            ends = ends + shift[:, None, :]
        rows = np.concatenate([pts, d], axis=-1)
        att = [None if inf[i] else ends[i] for i in range(len(E))]
    return Mechanism.of(kind.mechanism, target, rows, result.values, fixed=tuple(bool(f) for f in result.fixed),
                        attachments=att, types=types, construction=None, warnings=tuple(result.warnings),
                        settings=settings, units=units)


def _joint_rows(result):
    """A chain's geometry as written: joint positions ``(n, 2)``; no attachments."""
    return result.positions, None


def _spring_rows(result):
    """A suspension's geometry as written: rows ``(px, py, dx, dy)`` ``(n, 4)`` and the attachment
    points ``(n, 2, 2)``."""
    return (np.concatenate([result.points, result.directions], axis=-1),
            np.array(result.attachments, dtype=float))


_WRITTEN = {POINTS: _joint_rows, LINES: _spring_rows}
