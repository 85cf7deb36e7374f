"""Rounding as a design step (issue 20): a mechanism rounded to numbers a designer can make, and
its deviation from the target in physical terms.

A realized mechanism carries full-precision floats; a part is made to a drawing's grid (hole
positions to 0.1 mm) and bought with a catalogue's values (springs to 3 significant digits).
:func:`round_mechanism` rounds the free components' positions to multiples of a length ``D``
(a joint's position; a spring's two attachment points, its axis then the line through them) and
the values to ``N`` significant digits, choosing among the grid neighbours: for each position it
starts from the nearest grid point inside the workspace and keeps the other corner of its grid
cell where that makes the deviation smaller (one pass, in component order), and for each
geometry it re-fits the values to the rounded geometry (the non-negative least squares of
``verify --refit values``, :func:`verification.suspects.refit_values`) and picks, among the
N-digit neighbours of the re-fitted (and of the original) values, the combination whose
deviation is smallest.  Fixed components keep their geometry (their values are rounded).

The **deviation** (:func:`deviation`) is stated in compliance terms for both kinds of mechanism
(a stiffness K is the compliance C = K⁻¹): with the target and the achieved behaviour each taken
to its own compliance centre (Eqs. 27, 54, 60: ``C = diag(D, c_φ)`` there, where rotation and
translation decouple; :func:`frames.normalization`), the centre's shift (length units and over the
target's ℓ), the relative errors of the two principal translational compliances (the eigenvalues
of D) and of the rotational compliance c_φ, and the rotation of the principal directions (the
eigenvectors of D) in degrees — omitted when the target's D is isotropic, i.e. when its
anisotropy ``(λ_max − λ_min)/(λ_max + λ_min)`` is within the target's τ (its own digits do not fix
a direction).  :func:`judge` bounds these by ``P %`` (and the rotation by ``A`` degrees).

Everything here is elementwise arithmetic and ``sqrt`` (angles by :func:`atan2_degrees`, a
series, not libm's or numpy's arctangent): the same bits on every CPU.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from decimal import ROUND_FLOOR, Decimal
from fractions import Fraction

import numpy as np

from .duality import PARALLEL, SERIAL
from .frames import _eig2, normalization
from .mechanism import Mechanism

__all__ = ["Rounded", "atan2_degrees", "deviation", "judge", "round_mechanism", "finer_roundings", "worst_text",
           "rounding_text",
           "grid_step", "QUANTITIES"]

# The quantities a physical tolerance bounds, in the order reports list them.
QUANTITIES = ("centre shift", "major translational compliance", "minor translational compliance",
              "rotational compliance", "principal directions")

_DEGREES = 180.0 / math.pi
# atan(t) = Σ (−1)^k t^(2k+1)/(2k+1) for |t| ≤ tan(π/32) after three halvings: twelve terms leave
# less than t^25/25 < 1e-26 (below a double's roundoff).
_ATAN_SERIES = tuple((-1.0) ** k / (2 * k + 1) for k in range(12))


def atan2_degrees(y, x):
    """The angle of ``(x, y)`` in degrees, in (−180, 180], elementwise, from ``+ − × ÷`` and ``sqrt``.

    The same bits on every CPU (libm's and numpy's arctangents are not).  The octant is reduced to
    ``t = min/max ∈ [0, 1]``, halved three times by ``atan t = 2 atan(t / (1 + sqrt(1 + t²)))`` and
    summed as its series; accurate to a few units of roundoff.

    Parameters
    ----------
    y, x : array_like, shape (...)
        Coordinates (broadcast against each other), as for ``numpy.arctan2``.

    Returns
    -------
    ndarray, shape (...)
        The angles in degrees; ``(0, 0)`` gives 0.

    Examples
    --------
    >>> [round(float(atan2_degrees(y, x)), 12) for y, x in ((1, 1), (1, 0), (0, -1), (-1, -1))]
    [45.0, 90.0, 180.0, -135.0]
    """
    y, x = np.asarray(y, float), np.asarray(x, float)
    ax, ay = np.abs(x), np.abs(y)
    big, small = np.maximum(ax, ay), np.minimum(ax, ay)
    with np.errstate(all="ignore"):
        t = np.where(big > 0, small / np.where(big > 0, big, 1.0), 0.0)
        for _ in range(3):
            t = t / (1.0 + np.sqrt(1.0 + t * t))
        t2, s = t * t, np.zeros(t.shape)
        for c in reversed(_ATAN_SERIES):
            s = c + t2 * s
        a = 8.0 * t * s
    a = np.where(ay > ax, 0.5 * math.pi - a, a)
    a = np.where(x < 0, math.pi - a, a)
    a = np.where(np.signbit(y) & (a != math.pi), -a, a)
    return a * _DEGREES


def _anisotropy(lo, hi):
    with np.errstate(all="ignore"):
        return (hi - lo) / (hi + lo)


def _quantities(target, n_hat):
    """The deviation of behaviours (normalization ``n_hat``, any leading shape) from ``target``:
    a dict of arrays (see :func:`deviation`)."""
    n = target.normalization
    lo, hi = _eig2(n.D)
    lo_h, hi_h = _eig2(n_hat.D)
    shift = n_hat.centre - n.centre
    with np.errstate(all="ignore"):
        distance = np.sqrt(shift[..., 0] * shift[..., 0] + shift[..., 1] * shift[..., 1])
        v = (n.D[..., 0, 0] - n.D[..., 1, 1], 2.0 * n.D[..., 0, 1])  # (cos 2φ, sin 2φ) · (λ_max − λ_min)
        w = (n_hat.D[..., 0, 0] - n_hat.D[..., 1, 1], 2.0 * n_hat.D[..., 0, 1])
        cross, dot = v[0] * w[1] - v[1] * w[0], v[0] * w[0] + v[1] * w[1]
        tau = float(target.tau)
        defined = (_anisotropy(lo, hi) > tau) & (_anisotropy(lo_h, hi_h) > tau)
        return {"shift": shift, "distance": distance, "distance_ell": distance / float(n.ell),
                "major": (hi, hi_h, (hi_h - hi) / hi), "minor": (lo, lo_h, (lo_h - lo) / lo),
                "rotational": (n.c_phi, n_hat.c_phi, (n_hat.c_phi - n.c_phi) / n.c_phi),
                "rotation": np.where(defined, 0.5 * atan2_degrees(cross, dot), np.nan),
                "target_isotropic": bool(_anisotropy(lo, hi) <= tau), "directions": (v, w), "n_hat": n_hat}


def _ratios(q, percent, angle):
    """``[(quantity, value, bound, ratio)]`` of the quantities a tolerance bounds (values as
    arrays or floats): the centre shift over ℓ and the three relative errors against ``percent``
    %, the principal directions' rotation against ``angle`` degrees when given and defined."""
    bound = percent / 100.0
    values = [q["distance_ell"], np.abs(q["major"][2]), np.abs(q["minor"][2]), np.abs(q["rotational"][2])]
    out = [(name, value, bound, value / bound) for name, value in zip(QUANTITIES, values)]
    if angle is not None:
        rot = np.abs(q["rotation"])
        out.append((QUANTITIES[4], rot, angle, np.where(np.isfinite(rot), rot / angle, 0.0)))
    return out


def _score(q, percent, angle):
    """The largest ratio of a quantity to its bound (``inf`` where not finite): what the rounding
    minimizes and what :func:`judge` compares with 1."""
    worst = np.zeros(np.shape(q["distance"]))
    for _, _, _, ratio in _ratios(q, percent, angle):
        worst = np.maximum(worst, np.where(np.isfinite(ratio), ratio, np.inf))
    return worst


def _major_direction(v):
    """The unit major eigenvector ``(x, y)`` (x > 0, or x = 0 and y > 0) from ``v = (a − d, 2b)``
    of a 2×2 block ``[[a, b], [b, d]]``, in closed form (no angle)."""
    c, s = float(v[0]), float(v[1])
    big = max(abs(c), abs(s))
    if not big > 0:
        return None
    c, s = c / big, s / big
    h = math.sqrt(c * c + s * s)
    c, s = c / h, s / h  # (cos 2φ, sin 2φ)
    if c >= 0:
        x = math.sqrt(0.5 * (1.0 + c))
        y = s / (2.0 * x)
    else:
        y = math.sqrt(0.5 * (1.0 - c))
        x = s / (2.0 * y)
    if x < 0 or (x == 0 and y < 0):
        x, y = -x, -y
    return [x + 0.0, y + 0.0]


def deviation(target, achieved, form: str) -> dict:
    """The deviation block of a mechanism file: ``achieved`` against ``target``, in compliance terms.

    Parameters
    ----------
    target : target.Target
        The target behaviour (its centre, ℓ and τ).
    achieved : array_like, shape (3, 3)
        The achieved matrix, in the form ``form``.
    form : {"compliance", "stiffness"}
        The form of ``achieved`` (a stiffness is taken as the compliance ``K⁻¹``).

    Returns
    -------
    dict
        ``centre`` {target, achieved, shift (length units), distance, distance_ell (over the
        target's ℓ)}; ``translational`` {target, achieved, relative_error} as [major, minor]
        (the eigenvalues of D, Eq. 27); ``rotational`` {target, achieved, relative_error} (c_φ);
        ``direction`` {target, achieved (unit major eigenvectors), rotation (degrees, achieved
        minus target, in (−90, 90])} or None with ``note`` saying why.

    Examples
    --------
    >>> from compliance_synth.target import target_of
    >>> t = target_of(np.diag([2.0, 1.0, 1.0]), "compliance")
    >>> d = deviation(t, np.diag([2.02, 1.0, 1.0]), "compliance")
    >>> round(d["translational"]["relative_error"][0], 12), d["direction"]["rotation"]
    (0.01, 0.0)
    """
    q = _quantities(target, normalization(np.asarray(achieved, float), form))
    block = {"centre": {"target": [float(c) + 0.0 for c in target.centre],
                        "achieved": [float(c) + 0.0 for c in q["n_hat"].centre],
                        "shift": [float(c) + 0.0 for c in q["shift"]], "distance": float(q["distance"]),
                        "distance_ell": float(q["distance_ell"])},
             "translational": {key: [float(q["major"][k]), float(q["minor"][k])]
                               for k, key in enumerate(("target", "achieved", "relative_error"))},
             "rotational": {key: float(q["rotational"][k])
                            for k, key in enumerate(("target", "achieved", "relative_error"))},
             "direction": None}
    if q["target_isotropic"]:
        block["note"] = ("the target's translational compliance is isotropic (within its τ): its principal "
                         "directions are not defined, so their rotation is not stated")
    elif not np.isfinite(q["rotation"]):
        block["note"] = ("the achieved translational compliance is isotropic (within the target's τ): its "
                         "principal directions are not defined, so their rotation is not stated")
    else:
        v, w = q["directions"]
        block["direction"] = {"target": _major_direction(v), "achieved": _major_direction(w),
                              "rotation": float(q["rotation"]) + 0.0}
    return block


def _block_quantities(block):
    """The arrays :func:`_ratios` reads, from a deviation block (plain data)."""
    t, r = block["translational"], block["rotational"]
    rotation = block["direction"]["rotation"] if block.get("direction") else float("nan")
    return {"distance": block["centre"]["distance"], "distance_ell": block["centre"]["distance_ell"],
            "major": (t["target"][0], t["achieved"][0], t["relative_error"][0]),
            "minor": (t["target"][1], t["achieved"][1], t["relative_error"][1]),
            "rotational": (r["target"], r["achieved"], r["relative_error"]), "rotation": rotation}


def judge(block, percent: float = 1.0, angle: float | None = None) -> dict:
    """Whether a deviation block is within ``percent`` % (and ``angle`` degrees).

    Parameters
    ----------
    block : dict
        A :func:`deviation` block (plain data, as a mechanism file holds it).
    percent : float, optional
        The bound on the centre shift (over ℓ) and on the three relative errors, in percent.
    angle : float, optional
        The bound on the principal directions' rotation, in degrees; None: not bounded (nor is
        a rotation that is not defined).

    Returns
    -------
    dict
        ``{percent, angle, holds, worst: {quantity, value, bound, unit}}``: ``holds`` whether every
        quantity is within its bound, ``worst`` the quantity with the largest ratio to its bound
        (relative values as fractions, the rotation in degrees; ``unit`` ``"relative"``, ``"ℓ"`` or
        ``"degrees"``).

    Examples
    --------
    >>> from compliance_synth.target import target_of
    >>> t = target_of(np.diag([2.0, 1.0, 1.0]), "compliance")
    >>> d = deviation(t, np.diag([2.03, 1.0, 1.0]), "compliance")
    >>> judge(d)["holds"], judge(d, percent=5.0)["holds"], judge(d)["worst"]["quantity"]
    (False, True, 'major translational compliance')
    """
    q = _block_quantities(block)
    percent, angle = float(percent), None if angle is None else float(angle)
    rows = _ratios(q, percent, angle)
    name, value, bound, _ = max(rows, key=lambda row: float(np.where(np.isfinite(row[3]), row[3], np.inf)))
    return {"percent": percent, "angle": angle, "holds": bool(float(_score(q, percent, angle)) <= 1.0),
            "worst": {"quantity": name, "value": float(value), "bound": float(bound),
                      "unit": "degrees" if name == QUANTITIES[4] else ("ℓ" if name == QUANTITIES[0] else "relative")}}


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


def _slots(mech, step, workspace):
    """The points to round: ``[(component, attachment or None, candidates)]`` for every free joint,
    or both attachment points of every free spring, and the names rounded inward."""
    slots, inward = [], []
    if mech.kind.attached and mech.attachments is None:
        raise ValueError("a parallel mechanism's positions are rounded at its springs' attachment points: "
                         "this one has none")
    for i, name in enumerate(mech.names):
        if mech.fixed and mech.fixed[i]:
            continue  # placed by the designer: never rounded
        for j, p in _POSITIONS[mech.kind](mech, i):
            candidates, moved = _point_candidates(p, step, workspace)
            if not candidates:
                from .errors import NoMechanismError

                raise NoMechanismError(f"no multiple of {float(step):g} near {name} lies in the workspace")
            slots.append((i, j, candidates))
            if moved and name not in inward:
                inward.append(name)
    return slots, tuple(inward)


def _joint_position(mech, i):
    """The point rounded of joint ``i``: its position (attachment None)."""
    return [(None, mech.geometry[i])]


def _attachment_positions(mech, i):
    """The points rounded of spring ``i``: both attachment points (attachment 0 and 1)."""
    return [(j, np.asarray(mech.attachments[i][j], float)) for j in (0, 1)]


_POSITIONS = {SERIAL: _joint_position, PARALLEL: _attachment_positions}  # what a file's positions are


def _build(mech, slots, choice):
    """The geometry and attachments of one choice of grid points (None: a spring's two
    attachment points coincide)."""
    G = np.array(mech.geometry, float)
    A = None if mech.attachments is None else np.array(mech.attachments, float)
    for (i, j, candidates), c in zip(slots, choice):
        if j is None:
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
    from .verification import written_elements
    from .verification.suspects import refit_values

    kind, target = mech.kind, mech.target
    bases = [np.asarray(mech.values, float)]
    with np.errstate(all="ignore"):
        refit = refit_values(kind, target, G)
    if np.all(np.isfinite(refit)) and np.all(refit > 0):
        bases.insert(0, refit)
    combos = []
    for base in bases:
        lists = [_significant_neighbours(v, digits) if digits else [float(v)] for v in base]
        combos.extend(itertools.product(*lists))
    V = np.array(combos, float)
    E = written_elements(kind.mechanism, G)
    M = np.zeros((len(V), 3, 3))
    for i in range(len(E)):  # Eq. 8 / Eq. 10, in a fixed order
        M = M + V[:, i, None, None] * (E[i][:, None] * E[i][None, :])
    with np.errstate(all="ignore"):
        score = _score(_quantities(target, normalization(M, kind.form)), percent, angle)
    k = int(np.argmin(np.where(np.isfinite(score), score, np.inf)))
    return float(score[k]), V[k]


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
                    percent: float = 1.0, angle: float | None = None) -> Rounded:
    """``mech`` rounded: free positions to multiples of ``positions`` (a length in the mechanism's
    units; None: not rounded), values to ``values`` significant digits (None: re-fitted to the
    rounded geometry, not rounded), choosing among the grid neighbours the numbers whose deviation
    is smallest against the bounds ``percent`` % and ``angle`` degrees (module docstring).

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

    Returns
    -------
    Rounded

    Raises
    ------
    NoMechanismError
        No grid point near a component lies in the workspace, or every choice merges a spring's
        attachment points.
    """
    from .conflicts import mechanism_conflicts, with_conflict_warnings
    from .errors import NoMechanismError
    from .verification.frame import achieved_exact_matrix
    from .verification.orchestration import _achieved_float

    step = None if positions is None else grid_step(positions)
    slots, inward = _slots(mech, step, workspace) if step is not None else ([], ())
    best = _search(mech, slots, values, percent, angle)
    if best is None:
        raise NoMechanismError(f"rounding the positions to multiples of {float(step):g} merges a spring's "
                               "two attachment points")
    _, G, A, V = best
    notes = tuple(f"{name} rounded inward: the nearest multiple of {float(step):g} lies outside the workspace"
                  for name in inward)
    rounded = Mechanism.of(mech.mechanism, mech.target, G, V, fixed=mech.fixed, attachments=A,
                           warnings=tuple(mech.warnings) + notes, settings=mech.settings, units=mech.units)
    # its conflicts judged again on the rounded numbers: those of the unrounded geometry replaced
    rounded = with_conflict_warnings(rounded, replacing=mechanism_conflicts(mech)[1])
    target = mech.target
    achieved = _achieved_float(achieved_exact_matrix(mech.kind, G, V), mech.kind.form, target.form, target)
    block = deviation(target, achieved, target.form)
    return Rounded(rounded, block, judge(block, percent, angle), inward)


def finer_roundings(mech: Mechanism, positions=None, values: int | None = None, workspace=None,
                    percent: float = 1.0, angle: float | None = None, tries: int = 4):
    """The first finer roundings that meet the bounds.

    ``positions`` halved (D/2, D/4 … up to ``tries`` times, the values' digits kept), ``values``
    with more digits (N+1 … up to 17, the grid kept), and, when neither alone does, both together
    (D/2 and N+1, D/4 and N+2 …).  A rounding that raises :class:`~compliance_synth.errors.NoMechanismError`
    counts as not meeting them.

    Parameters
    ----------
    mech, positions, values, workspace, percent, angle
        As for :func:`round_mechanism`.
    tries : int, optional
        The most refinements tried in each direction.

    Returns
    -------
    list of dict
        ``{"positions": D' (Fraction) or None, "values": N' or None}``, at most two (the finer grid
        first, then more digits) or the one combined; empty when none meets the bounds.
    """
    from .errors import NoMechanismError

    step = None if positions is None else grid_step(positions)

    def meets(d, n):
        try:
            return round_mechanism(mech, d, n, workspace, percent, angle).within["holds"]
        except NoMechanismError:
            return False

    found = []
    if step is not None:
        d = next((step / 2 ** k for k in range(1, tries + 1) if meets(step / 2 ** k, values)), None)
        if d is not None:
            found.append({"positions": d, "values": values})
    if values is not None:
        n = next((values + k for k in range(1, tries + 1) if values + k <= 17 and meets(step, values + k)), None)
        if n is not None:
            found.append({"positions": step, "values": n})
    if not found and step is not None and values is not None:
        k = next((k for k in range(1, tries + 1) if values + k <= 17 and meets(step / 2 ** k, values + k)), None)
        if k is not None:
            found.append({"positions": step / 2 ** k, "values": values + k})
    return found


def worst_text(within: dict, block: dict, ell: float, unit: str | None = None) -> str:
    """The worst quantity of a verdict in words, with its bound.

    E.g. ``centre shift 0.31 % of ℓ (0.062 mm; ℓ = 20 mm; bound 1 %)``, ``major translational
    compliance +1.8 % (bound 1 %)``, ``principal directions turned +2.5° (bound 2°)``.

    Parameters
    ----------
    within : dict
        A :func:`judge` verdict.
    block : dict
        The :func:`deviation` block it judged.
    ell : float
        The target's characteristic length ℓ.
    unit : str, optional
        The length unit to print after lengths.

    Returns
    -------
    str

    Examples
    --------
    >>> from compliance_synth.target import target_of
    >>> t = target_of(np.diag([2.0, 1.0, 1.0]), "compliance")
    >>> d = deviation(t, np.diag([2.03, 1.0, 1.0]), "compliance")
    >>> worst_text(judge(d), d, t.ell, "mm")
    'major translational compliance +1.5 % (bound 1 %)'
    """
    worst = within["worst"]
    name, u = worst["quantity"], f" {unit}" if unit else ""
    if name == QUANTITIES[4]:
        return f"{name} turned {block['direction']['rotation']:+.3g}° (bound {worst['bound']:g}°)"
    bound = f"bound {100 * worst['bound']:g} %"
    if name == QUANTITIES[0]:
        return (f"{name} {100 * worst['value']:.3g} % of ℓ ({block['centre']['distance']:.3g}{u}; "
                f"ℓ = {ell:.4g}{u}; {bound})")
    signed = {QUANTITIES[1]: block["translational"]["relative_error"][0],
              QUANTITIES[2]: block["translational"]["relative_error"][1],
              QUANTITIES[3]: block["rotational"]["relative_error"]}[name]
    return f"{name} {100 * signed:+.3g} % ({bound})"


def rounding_text(positions, values) -> str:
    """The ``--round`` argument of a rounding: ``positions=0.05,values=3``.

    Parameters
    ----------
    positions : float or Fraction, optional
        The grid step (None: positions not rounded).
    values : int, optional
        The significant digits (None: values not rounded).

    Returns
    -------
    str
        The parts given, comma-separated (empty when neither is).

    Examples
    --------
    >>> rounding_text(0.05, 3), rounding_text(None, 4)
    ('positions=0.05,values=3', 'values=4')
    """
    parts = []
    if positions is not None:
        parts.append(f"positions={float(positions):.12g}")
    if values is not None:
        parts.append(f"values={int(values)}")
    return ",".join(parts)
