"""A target of rank 1 or 2 as a mechanism holds it: its rank test, and its rigid or free direction in
words (docs/definitions.md, "Rank-deficient targets"; docs/formats.md, ``target.rank``).

A rank-deficient compliance is rigid along its kernel, a wrench: a force line (serial, rank 2,
``c_φ > 0``) or a pure couple (``c_φ = 0``: rigid in rotation).  A rank-deficient stiffness is free
along its kernel, a twist: a rotation about a point (a virtual pivot) or a translation (a twist at
infinity).  At rank 1 the one direction the target is compliant (stiff) in is named instead, which
fixes the kernel: a rotation about a point or a translation (serial), a line or a couple (parallel).

Such a target has no compliance / stiffness centre, characteristic length ℓ or κ (they need a
positive definite target); what stands in for them, only to place what has no place of its own (a
prismatic joint's or a torsional spring's drawing point, the springs' feet) and to size the drawing
and the springs' mounting, is the direction's **anchor** (its point: on the force line, the point of
rotation, the pivot, on the line; the origin for a direction or a couple) and the **design length**
(:func:`design_length`).  Arithmetic and square roots only: the same bits on every CPU.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from compliance_synth.behaviour.rank import RankedTarget, original_kernel, out_of_range, ranked_target
from compliance_synth.tolerances import INCIDENCE_TOL, SHOWN_ZERO

__all__ = ["RankedBehaviour", "ranked_behaviour", "Direction", "direction_of", "design_length"]

# The words of each family (``kind``: the key of the report's ``kernel.kind``).
_WORDS = {
    "force line": "rigid along the force line through ({x}, {y}) along ({dx}, {dy})",
    "couple": "rigid in rotation (compliant in translation only)",
    "rotation": "compliant only in rotation about ({x}, {y})",
    "translation": "compliant only in translation along ({dx}, {dy})",
    "pivot": "free to rotate about ({x}, {y})",
    "guide": "free to translate along ({dx}, {dy})",
    "line": "stiff only along the line through ({x}, {y}) along ({dx}, {dy})",
    "torsion": "stiff only in rotation (free to translate)",
}


@dataclass(frozen=True)
class Direction:
    """The rigid or free direction of a rank-deficient target.

    Attributes
    ----------
    kind : str
        ``force line``, ``couple`` (serial rank 2); ``rotation``, ``translation`` (serial rank 1);
        ``pivot``, ``guide`` (parallel rank 2); ``line``, ``torsion`` (parallel rank 1).
    point : tuple of float or None
        Its point (the foot of a line from the origin, the point of rotation, the pivot); None for
        a direction or a couple.
    direction : tuple of float or None
        Its unit direction (of a line or a translation, its first non-zero component positive);
        None for a point or a couple.
    text : str
        In words (:data:`_WORDS`), numbers to 6 significant digits.
    """

    kind: str
    point: tuple | None
    direction: tuple | None
    text: str

    def as_dict(self):
        """``{"kind", "point", "direction", "text"}`` as plain data."""
        return {"kind": self.kind, "point": None if self.point is None else list(self.point),
                "direction": None if self.direction is None else list(self.direction), "text": self.text}


def _unit2(v):
    """``v`` (2,) of norm 1, its first non-zero component positive (one sign for a direction)."""
    d = np.asarray(v, float) / np.sqrt(v[0] * v[0] + v[1] * v[1])
    if d[0] < 0 or (d[0] == 0 and d[1] < 0):
        d = -d
    return tuple(float(x) + 0.0 for x in d)


def _foot(w):
    """The foot (from the origin) and unit direction of the line of a wrench ``[n, m]`` with
    ``n ≠ 0`` (Eq. 4: ``m = pₓn_y − p_yn_x``)."""
    nn = w[0] * w[0] + w[1] * w[1]
    p = (float(w[2] * w[1] / nn) + 0.0, float(-w[2] * w[0] / nn) + 0.0)
    return p, _unit2(w[:2])


def _point(t):
    """The point of a twist ``[y, −x, 1]`` scaled (Eq. 2), ``t₃ ≠ 0``."""
    return (float(-t[1] / t[2]) + 0.0, float(t[0] / t[2]) + 0.0)


def direction_of(target: RankedTarget) -> Direction:
    """The rigid or free direction of ``target`` (module docstring), computed from its kernel (rank
    2) or its range (rank 1).  Whether an element is at infinity is judged as the synthesis judges
    it (:func:`compliance_synth.synthesis.typed.ranked_elements`): serial, the rotational row of the
    factor ``Fᵀe₃`` against the incidence tolerance; parallel, the couple ``e₃`` in the range.

    Examples
    --------
    >>> direction_of(ranked_target(np.diag([0.01, 0.005, 0.0]), "compliance", 2)).text
    'rigid in rotation (compliant in translation only)'
    >>> e = np.array([1.0, 0.0, -2.0])  # the line y = 2 along x
    >>> direction_of(ranked_target(3.0 * np.outer(e, e), "stiffness", 1)).text
    'stiff only along the line through (0, 2) along (1, 0)'
    """
    F = target.F
    if target.form == "compliance":
        rotates = np.sqrt(np.sum(F[2] * F[2])) > INCIDENCE_TOL * np.sqrt(np.sum(F * F))
    else:
        rotates = out_of_range(target, np.array([[0.0, 0.0, 1.0]]))[0] <= INCIDENCE_TOL  # the couple in range
    if target.rank == 2:
        k = original_kernel(target)[:, 0]
        if target.form == "compliance":  # the kernel: a wrench
            kind, geo = ("force line", _foot(k)) if rotates else ("couple", (None, None))
        else:  # the kernel: a twist
            kind, geo = ("guide", (None, _unit2(k[:2]))) if rotates else ("pivot", (_point(k), None))
    else:
        e = F[:, 0]
        if target.form == "compliance":  # the range: one twist
            kind, geo = ("rotation", (_point(e), None)) if rotates else ("translation", (None, _unit2(e[:2])))
        else:  # the range: one wrench
            kind, geo = ("torsion", (None, None)) if rotates else ("line", _foot(e))
    point, direction = geo
    numbers = {}
    if point is not None:
        numbers.update(zip("xy", _shown(point)))
    if direction is not None:
        numbers.update(zip(("dx", "dy"), _shown(direction)))
    return Direction(kind, point, direction, _WORDS[kind].format(**numbers))


def _shown(v):
    """The two numbers of ``v`` to 6 significant digits, one below ``SHOWN_ZERO`` of the larger
    shown as 0 (the rounding of the eigenvectors: ``(1, 1.5e-16)`` reads ``(1, 0)``)."""
    big = max(abs(v[0]), abs(v[1]))
    return [f"{(0.0 if abs(x) <= SHOWN_ZERO * big else x):.6g}" for x in v]


@dataclass(frozen=True, eq=False)
class RankedBehaviour:
    """A validated target of rank 1 or 2, as a :class:`~compliance_synth.design.mechanism.Mechanism`
    holds it (in place of a :class:`~compliance_synth.behaviour.target.Target`, which needs a
    positive definite one).

    Attributes
    ----------
    ranked : rank.RankedTarget
        Its rank test, factor, kernel and τ_r.
    given : ndarray or None
        The matrix exactly as the user gave it (what a file records), or None when it is the
        symmetric one.

    ``normalization``, ``centre``, ``ell`` and ``kappa`` are None: not defined below rank 3.
    """

    ranked: RankedTarget
    given: np.ndarray | None = None

    normalization = None
    centre = None
    ell = None
    kappa = None

    @property
    def matrix(self):
        """The symmetric target (3, 3) in :attr:`form`."""
        return self.ranked.M

    @property
    def form(self):
        return self.ranked.form

    @property
    def rank(self):
        return self.ranked.rank

    @property
    def tau(self):
        """τ_r (docs/definitions.md)."""
        return self.ranked.tau

    @property
    def as_given(self):
        """The matrix as the user gave it."""
        return self.matrix if self.given is None else self.given

    @cached_property
    def direction(self) -> Direction:
        """Its rigid or free direction (:func:`direction_of`)."""
        return direction_of(self.ranked)

    @property
    def anchor(self):
        """The direction's point, else the origin: where what has no place of its own is drawn."""
        return self.direction.point if self.direction.point is not None else (0.0, 0.0)


def ranked_behaviour(M, form: str, rank: int, field: str | None = None) -> RankedBehaviour:
    """The :class:`RankedBehaviour` of ``M`` given as ``form`` with the declared ``rank`` (1 or 2):
    :func:`~compliance_synth.behaviour.rank.ranked_target` (SpecError naming ``field`` when the
    rank test refuses it), the matrix as given kept.

    Examples
    --------
    >>> b = ranked_behaviour([[0.01, 0, 0], [0, 0.005, 0], [0, 0, 0]], "compliance", 2)
    >>> b.rank, b.ell, b.anchor, b.direction.kind
    (2, None, (0.0, 0.0), 'couple')
    """
    given = np.asarray(M, float)
    target = ranked_target(given, form, rank, field)
    return RankedBehaviour(target, None if np.array_equal(given, target.M) else given)


def design_length(points, anchor) -> float:
    """The length a rank-deficient design is drawn and its springs mounted by (no ℓ below rank 3):
    the largest distance between two of ``points`` (the finite components' points, length units)
    when they are not one point (to the incidence tolerance, relative to their size), else the anchor's distance from the origin, else 1 (one length unit: every component at the
    origin or at infinity).

    Examples
    --------
    >>> design_length([(0.0, 0.0), (3.0, 4.0)], (0.0, 0.0)), design_length([], (0.0, 2.0))
    (5.0, 2.0)
    """
    P = np.asarray(points, float).reshape(-1, 2)
    P = P[np.all(np.isfinite(P), -1)]
    if len(P) > 1:
        dx = P[:, None, 0] - P[None, :, 0]
        dy = P[:, None, 1] - P[None, :, 1]
        size = float(np.sqrt(np.max(dx * dx + dy * dy)))
        if size > INCIDENCE_TOL * float(np.sqrt(np.max(P[:, 0] * P[:, 0] + P[:, 1] * P[:, 1]))):
            return size
    a = float(np.sqrt(anchor[0] * anchor[0] + anchor[1] * anchor[1]))
    return a if a > 0 else 1.0
