"""Rounding as a design step: a mechanism rounded to numbers a designer can make, and
its deviation from the target in physical terms.

A realized mechanism carries full-precision floats; a part is made to a drawing's grid (hole
positions to 0.1 mm) and bought with a catalogue's values (springs to 3 significant digits).
:func:`round_mechanism` rounds the free components' positions to multiples of a length ``D``
(a joint's position; a spring's two attachment points, its axis then the line through them) and
the values to ``N`` significant digits, choosing among the grid neighbours: for each position it
starts from the nearest grid point inside the workspace and keeps the other corner of its grid
cell where that makes the deviation smaller (one pass, in component order), and for each
geometry it re-fits the values to the rounded geometry (the non-negative least squares of
``verify --refit values``, :func:`achieved.refit_values`) and picks, among the
N-digit neighbours of the re-fitted (and of the original) values, the combination whose
deviation is smallest.  Fixed components keep their geometry (their values are rounded).

Components at infinity: a prismatic joint's direction has no grid points to round (its position
only draws it), so it is rounded by its angle — to multiples of ``directions`` degrees (the angle
of ``(nx, ny)`` by :func:`~compliance_synth.behaviour.principal.atan2_degrees`, written as
``(cos θ, sin θ)`` by :func:`~compliance_synth.behaviour.principal.cos_sin_degrees`), its two
neighbours searched like a point's grid cell; without ``directions`` it is kept.  A torsional
spring has only its value (rounded as every value).  Their drawing positions, which do not change
the behaviour, are moved to the nearest grid point (not searched, not judged for the workspace).

The deviation of the rounded design and its verdict are :mod:`deviation`'s.

Everything here is exact (fractions, decimals) or elementwise arithmetic and ``sqrt``: the same
bits on every CPU.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from decimal import ROUND_FLOOR, Decimal
from fractions import Fraction

import numpy as np

from compliance_synth.behaviour.achieved import achieved_exact_matrix, achieved_float, refit_values, written_elements
from compliance_synth.behaviour.deviation import deviation, deviation_quantities, deviation_score, judge
from compliance_synth.behaviour.duality import PARALLEL, POINTS, SERIAL
from compliance_synth.behaviour.frames import normalization
from compliance_synth.behaviour.principal import atan2_degrees, cos_sin_degrees
from compliance_synth.design.components import AT_INFINITY_TYPES
from compliance_synth.design.conflicts import mechanism_conflicts, with_conflict_warnings
from compliance_synth.design.mechanism import Mechanism
from compliance_synth.errors import NoMechanismError

__all__ = ["Rounded", "round_mechanism", "finer_roundings", "rounding_text", "rounding_words", "grid_step"]


def grid_step(step) -> Fraction:
    """A position grid's step as an exact fraction.

    ``"0.1"`` and ``0.1`` are both 1/10 (a float is read by its shortest repr), so multiples of it
    are written as the decimals a drawing gives.

    Parameters
    ----------
    step : str, float, int or Fraction
        The step ``D``.

    Returns
    -------
    Fraction
        The step, positive.

    Raises
    ------
    ValueError
        The step is zero or negative (or, from ``Fraction``, a string that is not a number).

    Examples
    --------
    >>> grid_step("0.1"), grid_step(0.1), grid_step(0.25)
    (Fraction(1, 10), Fraction(1, 10), Fraction(1, 4))
    """
    if isinstance(step, Fraction):
        f = step
    else:
        f = Fraction(repr(float(step)) if isinstance(step, float) else str(step))
    if not f > 0:
        raise ValueError(f"a grid step must be positive, got {step!r}")
    return f


def _angle_candidates(direction, step: Fraction):
    """A prismatic joint's direction rounded by its angle: ``(cos θ, sin θ)`` for the multiples θ of
    ``step`` degrees either side of its angle, nearer first (one when it is on the grid)."""
    theta = atan2_degrees(direction[1], direction[0])
    return [np.array(cos_sin_degrees(t)) for t in _grid_neighbours(theta, step)]


def _nearest_grid_point(p, step: Fraction):
    """The grid point nearest ``p`` (each coordinate to its nearer multiple, ties the lower)."""
    return (_grid_neighbours(float(p[0]), step)[0], _grid_neighbours(float(p[1]), step)[0])


def _grid_neighbours(x: float, step: Fraction):
    """The multiples of ``step`` either side of ``x`` as floats (correctly rounded), nearer first
    (ties: the lower); one when ``x`` is on the grid."""
    f = Fraction(x)
    k = math.floor(f / step)
    lo, hi = k * step, (k + 1) * step
    if lo == f:
        return [float(lo)]
    return [float(lo), float(hi)] if f - lo <= hi - f else [float(hi), float(lo)]


def _point_candidates(p, step, workspace):
    """Grid points for a point ``p``: the corners of its grid cell nearest first, those outside
    the workspace (a reader's exact test) left out; if none is inside, the nearest grid points
    inside within three cells ("rounded inward").  Returns ``(candidates, inward)``; no candidate
    (an empty list) when no grid point near ``p`` is inside."""
    xs, ys = _grid_neighbours(float(p[0]), step), _grid_neighbours(float(p[1]), step)
    corners = sorted(itertools.product(xs, ys), key=lambda c: (c[0] - p[0]) ** 2 + (c[1] - p[1]) ** 2)
    if workspace is None:
        return [np.array(c) for c in corners], False
    inside = [c for c in corners if bool(workspace.contains(np.array(c), exact=True))]
    if inside and inside[0] == corners[0]:
        return [np.array(c) for c in inside], False
    if not inside:
        kx, ky = math.floor(Fraction(float(p[0])) / step), math.floor(Fraction(float(p[1])) / step)
        ring = [(float((kx + i) * step), float((ky + j) * step)) for i in range(-2, 4) for j in range(-2, 4)]
        ring.sort(key=lambda c: (c[0] - p[0]) ** 2 + (c[1] - p[1]) ** 2)
        inside = [c for c in ring if bool(workspace.contains(np.array(c), exact=True))][:4]
    return [np.array(c) for c in inside], True


def _significant_neighbours(x: float, digits: int):
    """The numbers of ``digits`` significant digits either side of ``x`` > 0, nearer first."""
    d = Decimal(float(x))
    if d <= 0:
        return [float(x)]
    quantum = Decimal(1).scaleb(d.adjusted() - digits + 1)
    lo = d.quantize(quantum, rounding=ROUND_FLOOR)
    if lo == d:
        return [float(lo)]
    hi = lo + quantum
    return [float(lo), float(hi)] if d - lo <= hi - d else [float(hi), float(lo)]


def _spring_row(a, direction):
    """The axis through two attachment points: ``(a0, unit(a1 − a0))``, turned to ``direction``'s
    side; None when they coincide."""
    dx, dy = float(a[1][0] - a[0][0]), float(a[1][1] - a[0][1])
    h = math.sqrt(dx * dx + dy * dy)
    if not h > 0:
        return None
    dx, dy = dx / h, dy / h
    if dx * direction[0] + dy * direction[1] < 0:
        dx, dy = -dx, -dy
    return np.array([a[0][0], a[0][1], dx, dy])


@dataclass(frozen=True)
class Rounded:
    """A rounded mechanism.

    Attributes
    ----------
    mechanism : Mechanism — the rounded design (no construction record: it was the unrounded one's)
    deviation : dict — :func:`deviation` of its achieved matrix (formed exactly, as verify forms it)
    within : dict — :func:`judge` of it
    inward : tuple — the components a point of which was rounded inward (to stay in the workspace)
    """

    mechanism: Mechanism
    deviation: dict
    within: dict
    inward: tuple = ()


def _slots(mech, step, workspace, turn=None):
    """The rows to round: ``[(component, attachment or None, candidates)]`` for every free revolute
    joint's position, both attachment points of every free line spring (grid ``step``, None: none)
    and every free prismatic joint's direction (angle step ``turn``, None: none), and the names
    rounded inward."""
    slots, inward = [], []
    for i, c in enumerate(mech.components):
        if c.fixed or c.type == "torsional":
            continue  # placed by the designer: never rounded; a couple has no geometry
        if c.type == "prismatic":
            if turn is not None:
                slots.append((i, None, _angle_candidates(c.direction, turn)))
            continue
        if step is None:
            continue
        if mech.kind.attached and c.attachments is None:
            raise ValueError("a parallel mechanism's positions are rounded at its springs' attachment points: "
                             f"{c.name} has none")
        name = c.name
        for j, p in _POSITIONS[mech.kind](c):
            candidates, moved = _point_candidates(p, step, workspace)
            if not candidates:
                raise NoMechanismError(f"no multiple of {float(step):g} near {name} lies in the workspace")
            slots.append((i, j, candidates))
            if moved and name not in inward:
                inward.append(name)
    return slots, tuple(inward)


def _joint_position(joint):
    """The point rounded of a revolute joint: its position (attachment None)."""
    return [(None, np.asarray(joint.position, float))]


def _attachment_positions(spring):
    """The points rounded of a line spring: both attachment points (attachment 0 and 1)."""
    return [(j, np.asarray(spring.attachments[j], float)) for j in (0, 1)]


_POSITIONS = {SERIAL: _joint_position, PARALLEL: _attachment_positions}  # what a file's positions are


def _build(mech, slots, choice):
    """The geometry and attachments of one choice of grid points and angles (None: a spring's two
    attachment points coincide).  ``A`` is ``(n, 2, 2)``, NaN for a spring without attachments (a
    torsional one)."""
    G = np.array(mech.geometry, float)
    A = None
    if mech.kind.attached:
        A = np.array([np.full((2, 2), np.nan) if a is None else a for a in mech.attachment_list()], float)
    for (i, j, candidates), c in zip(slots, choice):
        if j is None:  # a revolute joint's position, a prismatic joint's direction: its row
            G[i] = candidates[c]
        else:
            A[i, j] = candidates[c]
    for i in sorted({i for i, j, _ in slots if j is not None}):
        row = _spring_row(A[i], G[i, 2:])
        if row is None:
            return None
        G[i] = row
    return G, A


def _best_values(mech, G, digits, percent, angle):
    """``(score, values)``: among the ``digits``-digit neighbours of the values re-fitted to ``G``
    and of the original values (all values as they are for ``digits`` None), the combination whose
    deviation is smallest (the first of equal ones)."""

    kind, target, types = mech.kind, mech.target, _types(mech)
    bases = [np.asarray(mech.values, float)]
    with np.errstate(all="ignore"):
        refit = refit_values(kind, target, G, types)
    if np.all(np.isfinite(refit)) and np.all(refit > 0):
        bases.insert(0, refit)
    combos = []
    for base in bases:
        lists = [_significant_neighbours(v, digits) if digits else [float(v)] for v in base]
        combos.extend(itertools.product(*lists))
    V = np.array(combos, float)
    E = written_elements(kind.mechanism, G, types)
    M = np.zeros((len(V), 3, 3))
    for i in range(len(E)):  # Eq. 8 / Eq. 10, in a fixed order
        M = M + V[:, i, None, None] * (E[i][:, None] * E[i][None, :])
    with np.errstate(all="ignore"):
        score = deviation_score(deviation_quantities(target, normalization(M, kind.form)), percent, angle)
    k = int(np.argmin(np.where(np.isfinite(score), score, np.inf)))
    return float(score[k]), V[k]


def _types(mech):
    """The component types to give the element functions: None for revolute joints / line springs
    only (their untyped path, unchanged)."""
    return mech.types if mech.typed else None


def _drawn_rounded(mech, step):
    """The drawing positions of the components at infinity (None for the others): on the nearest
    grid point when free and ``step`` is given, else as they are."""
    drawn = []
    for c in mech.components:
        if c.type not in AT_INFINITY_TYPES:
            drawn.append(None)
            continue
        where = c.position if mech.kind.element is POINTS else c.point
        drawn.append(where if c.fixed or step is None else _nearest_grid_point(where, step))
    return drawn


def _search(mech, slots, digits, percent, angle):
    """The nearest grid points, then one pass keeping, point by point, the cell corner whose best
    values give the smallest deviation: ``(score, G, A, values)`` or None."""
    def evaluate(choice):
        built = _build(mech, slots, choice)
        if built is None:
            return None
        score, values = _best_values(mech, built[0], digits, percent, angle)
        return score, built[0], built[1], values

    choice = [0] * len(slots)
    best = evaluate(choice)
    for s, (_, _, candidates) in enumerate(slots):
        for c in range(1, len(candidates)):
            trial = choice.copy()
            trial[s] = c
            found = evaluate(trial)
            if found is not None and (best is None or found[0] < best[0]):
                best, choice = found, trial
    return best


def round_mechanism(mech: Mechanism, positions=None, values: int | None = None, workspace=None,
                    percent: float = 1.0, angle: float | None = None, *, directions=None) -> Rounded:
    """``mech`` rounded: free positions to multiples of ``positions`` (a length in the mechanism's
    units; None: not rounded), prismatic joints' directions to angles that are multiples of
    ``directions`` degrees (None: not rounded), values to ``values`` significant digits (None:
    re-fitted to the rounded geometry, not rounded), choosing among the grid neighbours the numbers
    whose deviation is smallest against the bounds ``percent`` % and ``angle`` degrees (module
    docstring).

    Parameters
    ----------
    mech : Mechanism
        A synthesized mechanism (values > 0; springs with attachment points).
    positions : str, float or Fraction, optional
        The grid step ``D`` (``"0.1"``; a float is taken by its shortest repr).
    values : int, optional
        Significant digits ``N`` (1 to 17).
    workspace : workspace.Workspace, optional
        A rounded point outside it (a reader's exact test) is replaced by the nearest grid point
        inside ("rounded inward").
    directions : str, float or Fraction, optional
        The angle step ``A`` in degrees for prismatic joints' directions (as ``positions`` is read).

    Returns
    -------
    Rounded

    Raises
    ------
    NoMechanismError
        No grid point near a component lies in the workspace, or every choice merges a spring's
        attachment points.
    ValueError
        A target of rank 1 or 2: the deviation is measured at the compliance centre and in ℓ,
        which it does not have (docs/definitions.md, "Deviation of a rounded design").
    """

    if mech.rank < 3:
        raise ValueError(f"a target of rank {mech.rank} has no compliance centre or ℓ to measure a rounded "
                         "design's deviation by")
    step = None if positions is None else grid_step(positions)
    turn = None if directions is None else grid_step(directions)
    slots, inward = _slots(mech, step, workspace, turn)
    best = _search(mech, slots, values, percent, angle)
    if best is None:
        raise NoMechanismError(f"rounding the positions to multiples of {float(step):g} merges a spring's "
                               "two attachment points")
    _, G, A, V = best
    notes = tuple(f"{name} rounded inward: the nearest multiple of {float(step):g} lies outside the workspace"
                  for name in inward)
    typed = {}
    if mech.typed:  # the types kept, and where the components at infinity are drawn
        typed = {"types": mech.types, "drawn": _drawn_rounded(mech, step)}
        if A is not None:
            A = [None if np.isnan(a).any() else a for a in A]
    rounded = Mechanism.of(mech.mechanism, mech.target, G, V, fixed=mech.fixed, attachments=A,
                           warnings=tuple(mech.warnings) + notes, settings=mech.settings, units=mech.units, **typed)
    # its conflicts judged again on the rounded numbers: those of the unrounded geometry replaced
    rounded = with_conflict_warnings(rounded, replacing=mechanism_conflicts(mech)[1])
    target = mech.target
    achieved = achieved_float(achieved_exact_matrix(mech.kind, G, V, _types(mech)), mech.kind.form, target.form,
                              target)
    block = deviation(target, achieved, target.form)
    return Rounded(rounded, block, judge(block, percent, angle), inward)


def finer_roundings(mech: Mechanism, positions=None, values: int | None = None, workspace=None,
                    percent: float = 1.0, angle: float | None = None, tries: int = 4, *, directions=None):
    """The first finer roundings that meet the bounds.

    The grid halved (D/2, D/4 … up to ``tries`` times, and the angle step A/2, A/4 … with it when
    ``directions`` is given; the values' digits kept), ``values`` with more digits (N+1 … up to 17,
    the grid kept), and, when neither alone does, both together (D/2 and N+1, D/4 and N+2 …).  A
    rounding that raises :class:`~compliance_synth.errors.NoMechanismError` counts as not meeting
    them.

    Parameters
    ----------
    mech, positions, values, workspace, percent, angle, directions
        As for :func:`round_mechanism`.
    tries : int, optional
        The most refinements tried in each direction.

    Returns
    -------
    list of dict
        ``{"positions": D' (Fraction) or None, "values": N' or None, "directions": A' (Fraction) or
        None}``, at most two (the finer grid first, then more digits) or the one combined; empty
        when none meets the bounds.
    """

    grid = tuple(None if g is None else grid_step(g) for g in (positions, directions))
    gridded = any(g is not None for g in grid)

    def finer(k):
        """The grid (D, A) halved ``k`` times (each one given)."""
        return tuple(None if g is None else g / 2 ** k for g in grid)

    def meets(k, n):
        d, a = finer(k)
        try:
            return round_mechanism(mech, d, n, workspace, percent, angle, directions=a).within["holds"]
        except NoMechanismError:
            return False

    def rounding(k, n):
        d, a = finer(k)
        return {"positions": d, "values": n, "directions": a}

    found = []
    if gridded:
        k = next((k for k in range(1, tries + 1) if meets(k, values)), None)
        if k is not None:
            found.append(rounding(k, values))
    if values is not None:
        n = next((values + k for k in range(1, tries + 1) if values + k <= 17 and meets(0, values + k)), None)
        if n is not None:
            found.append(rounding(0, n))
    if not found and gridded and values is not None:
        k = next((k for k in range(1, tries + 1) if values + k <= 17 and meets(k, values + k)), None)
        if k is not None:
            found.append(rounding(k, values + k))
    return found


def rounding_text(positions, values, directions=None) -> str:
    """The ``--round`` argument of a rounding: ``positions=0.05,values=3``.

    Parameters
    ----------
    positions : float or Fraction, optional
        The grid step (None: positions not rounded).
    values : int, optional
        The significant digits (None: values not rounded).
    directions : float or Fraction, optional
        The angle step in degrees of prismatic joints' directions (None: not rounded).

    Returns
    -------
    str
        The parts given, comma-separated (empty when none is).

    Examples
    --------
    >>> rounding_text(0.05, 3), rounding_text(None, 4), rounding_text(0.1, None, 0.5)
    ('positions=0.05,values=3', 'values=4', 'positions=0.1,directions=0.5')
    """
    parts = []
    if positions is not None:
        parts.append(f"positions={float(positions):.12g}")
    if values is not None:
        parts.append(f"values={int(values)}")
    if directions is not None:
        parts.append(f"directions={float(directions):.12g}")
    return ",".join(parts)


def rounding_words(rounding: dict) -> str:
    """:func:`rounding_text` of a rounding given as a mapping (``--round``'s, or one of
    :func:`finer_roundings`): its ``positions``, ``values`` and ``directions`` (each may be absent).

    Examples
    --------
    >>> rounding_words({"positions": "0.1", "values": 3, "percent": 1.0})
    'positions=0.1,values=3'
    """
    return rounding_text(rounding.get("positions"), rounding.get("values"), rounding.get("directions"))
