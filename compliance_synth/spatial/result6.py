"""What ``compliance_synth.synthesize_serial`` / ``synthesize_parallel`` return for a 6×6 target
(docs/formats.md, "The Python API on 6×6 targets"): one design as arrays (:class:`SpatialResult`),
or a stack of them with the leading shape and an ``ok`` mask (:class:`SpatialStack`), the
elements of the sampler (:mod:`compliance_synth.spatial.synthesis6`) in slot order.

Serial results name their joints' arrays ``axes`` and ``compliances``, parallel ones their springs'
``directions`` and ``stiffnesses``; both have ``points`` (NaN rows for prismatic joints and
torsional springs, which have no axis position), ``pitches`` (0 but for helical joints and screw
springs), ``values`` and ``types`` (each slot's element kind).
"""
from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from compliance_synth.spatial.lines import reach6
from compliance_synth.spatial.mechanism6 import SpatialMechanism
from compliance_synth.spatial.target6 import Target6, target6

__all__ = ["SpatialResult", "SpatialStack", "element_arrays", "default_attachments", "API_SOURCE"]

# the source name of a mechanism made from an API result (its messages' prefix)
API_SOURCE = "<synthesis>"


def element_arrays(elements):
    """``(values (n,), axes (n, 3), points (n, 3), pitches (n,))`` of lines.Element6 in order: NaN
    points for an element at infinity (torsional spring, prismatic joint)."""
    n = len(elements)
    values, pitches = np.empty(n), np.empty(n)
    axes, points = np.empty((n, 3)), np.full((n, 3), np.nan)
    for i, e in enumerate(elements):
        values[i], pitches[i], axes[i] = e.value, e.pitch, e.axis
        if e.point is not None:
            points[i] = e.point
    return values, axes, points, pitches


def default_attachments(target: Target6, kind: str, elements):
    """The attachment points a synthesized spatial file gives each line or screw spring: ℓ₆/2
    either side of its point along its axis (positive definite targets; None for joints, torsional
    springs and targets of a declared rank)."""
    out = []
    for e in elements:
        if kind != "parallel" or e.kind not in ("line", "screw") or target.ell is None:
            out.append(None)
            continue
        half = 0.5 * target.ell
        out.append(([p - half * a for p, a in zip(e.point, e.axis)], [p + half * a for p, a in zip(e.point, e.axis)]))
    return tuple(out)


class _Words:
    """The arrays (``_arrays``: values, axes, points, pitches) and their names on each side (single
    or stack alike)."""

    @property
    def values(self):
        """Each element's value k or c."""
        return self._arrays[0]

    @property
    def axes(self):
        return self._arrays[1]

    @property
    def points(self):
        return self._arrays[2]

    @property
    def pitches(self):
        return self._arrays[3]

    @property
    def compliances(self):
        """The joints' compliances (serial), in the compliance's units per joint screw."""
        return self._side("serial", "compliances", self.values)

    @property
    def stiffnesses(self):
        """The springs' stiffnesses (parallel)."""
        return self._side("parallel", "stiffnesses", self.values)

    @property
    def directions(self):
        """The springs' unit directions (parallel), rows S1..Sn."""
        return self._side("parallel", "directions", self.axes)

    def _side(self, kind, name, value):
        if self.kind != kind:
            other = {"compliances": "values", "stiffnesses": "values", "directions": "axes"}[name]
            raise AttributeError(f"a {self.kind} result has no {name} (its {other}: .{other})")
        return value


@dataclass(frozen=True, eq=False)
class SpatialResult(_Words):
    """One 6×6 synthesis (:func:`compliance_synth.synthesize_serial` / ``synthesize_parallel``).

    Attributes
    ----------
    kind : "serial" (joints) or "parallel" (springs)
    target : Target6
        The validated target (its ``matrix`` the symmetric part of ``given``).
    given : ndarray (6, 6)
        The matrix as given (a file written from the result records it).
    elements : tuple of lines.Element6
        Slot order (J1.. / S1..).
    fixed : tuple of int
        The slots (0-based) that were given fixed.
    degeneracy, epsilon : float
        The sampler's degeneracy (by elimination) and ε (in floats); a written file is judged exactly.
    seed : int
    screws : int
        The screw columns (screw springs or helical joints) of O3.
    values, axes, points, pitches : ndarray
        ``(n,)``, ``(n, 3)`` unit, ``(n, 3)`` (NaN rows at infinity), ``(n,)``.
    """

    kind: str
    target: Target6
    given: np.ndarray
    elements: tuple
    fixed: tuple
    degeneracy: float
    epsilon: float
    seed: int
    screws: int

    ok = True  # a single call that returns has succeeded (a failure raises)

    @functools.cached_property
    def _arrays(self):
        return element_arrays(self.elements)

    @property
    def reach(self):
        """The largest distance of an element's axis from the centre p₀, in ℓ₆ (None without one:
        elements at infinity only, or a target of a declared rank)."""
        reaches = [r for r in (reach6(self.target, e) for e in self.elements) if r is not None]
        return max(reaches) if reaches else None

    @property
    def names(self):
        """``("J1", …)`` or ``("S1", …)``."""
        prefix = "S" if self.kind == "parallel" else "J"
        return tuple(f"{prefix}{k}" for k in range(1, len(self.elements) + 1))

    @property
    def types(self):
        """Each slot's element kind: line / torsional / screw, or revolute / prismatic / helical."""
        return tuple(e.kind for e in self.elements)

    @functools.cached_property
    def mechanism(self):
        """The :class:`~compliance_synth.spatial.mechanism6.SpatialMechanism` of this result, as the
        file written from it reads back (attachments ℓ₆/2 either side of each spring's point)."""
        return SpatialMechanism(self.kind, self.target, self.names, tuple(self.elements),
                                default_attachments(self.target, self.kind, self.elements), None, API_SOURCE,
                                np.asarray(self.given, float), fixed=tuple(self.fixed))


@dataclass(frozen=True, eq=False)
class SpatialStack(_Words):
    """A stack of 6×6 syntheses (a ``(..., 6, 6)`` input, or ``designs > 1``): every array carries
    the leading shape; an element that failed has ``ok`` False, NaN arrays and its message.

    Attributes
    ----------
    kind : "serial" or "parallel"
    given : ndarray (..., 6, 6)
    form : "compliance" or "stiffness"
    rank : int or None
        A declared rank (every element's).
    elements : list
        Each element's tuple of lines.Element6 (C order; None where it failed).
    ok : ndarray of bool (...)
    messages : ndarray of object (...)
        Why an element failed; None where ok.
    errors : list
        Each element's CsynthError (C order), None where ok.
    degeneracy, epsilon : ndarray (...)
    seeds : ndarray of int (...)
    screws : ndarray of int (...)
    fixed : tuple of int
    values, axes, points, pitches : ndarray
        ``(..., n)``, ``(..., n, 3)``, ``(..., n, 3)``, ``(..., n)``; NaN where an element failed.
    """

    kind: str
    given: np.ndarray
    form: str
    rank: int | None
    elements: list
    ok: np.ndarray
    messages: np.ndarray
    errors: list
    degeneracy: np.ndarray
    epsilon: np.ndarray
    seeds: np.ndarray
    screws: np.ndarray
    components: int
    fixed: tuple = ()

    @functools.cached_property
    def _arrays(self):
        lead, n = self.ok.shape, self.components
        out = (np.full((len(self.elements), n), np.nan), np.full((len(self.elements), n, 3), np.nan),
               np.full((len(self.elements), n, 3), np.nan), np.full((len(self.elements), n), np.nan))
        for i, elements in enumerate(self.elements):
            if elements is not None:
                for a, b in zip(out, element_arrays(elements)):
                    a[i] = b
        return tuple(a.reshape(lead + a.shape[1:]) for a in out)

    def take(self, i: int) -> SpatialResult:
        """Element ``i`` (its flat index, C order) as a :class:`SpatialResult`.

        Raises
        ------
        CsynthError
            The element's own error when it failed.
        """
        if self.errors[i] is not None:
            raise self.errors[i]
        given = np.reshape(self.given, (-1, 6, 6))[i] if np.ndim(self.given) > 2 else np.asarray(self.given)
        target = target6(given, self.form, self.rank)
        flat = lambda a: np.reshape(a, (-1,))[i]  # noqa: E731
        return SpatialResult(self.kind, target, given, tuple(self.elements[i]), self.fixed, float(flat(self.degeneracy)),
                             float(flat(self.epsilon)), int(flat(self.seeds)), int(flat(self.screws)))
