"""The deviation of an achieved behaviour from its target in physical terms, and its verdict
against a physical tolerance (``--within P%``, ``--within-angle A``).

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

import math
from dataclasses import dataclass

import numpy as np

from compliance_synth.behaviour.frames import eigvalsh2, normalization

__all__ = ["QUANTITIES", "Deviation", "Within", "atan2_degrees", "deviation", "deviation_quantities", "deviation_score", "deviation_report", "judge", "verdict",
           "worst_text", "bound_text"]


@dataclass(frozen=True)
class Deviation:
    """An achieved behaviour against its target in compliance terms (:func:`deviation_report`).

    Attributes
    ----------
    centre : dict
        ``target``, ``achieved``, ``shift`` (length units), ``distance``, ``distance_ell`` (over the
        target's ℓ).
    translational : dict
        ``target``, ``achieved``, ``relative_error``, each ``[major, minor]`` (the eigenvalues of D).
    rotational : dict
        ``target``, ``achieved``, ``relative_error`` of c_φ.
    direction : dict or None
        ``target``, ``achieved`` (unit major eigenvectors), ``rotation`` (degrees); None when a
        translational compliance is isotropic (``note`` says which).
    note : str or None
        Why ``direction`` is None; None otherwise (then no key in the block).
    """

    centre: dict
    translational: dict
    rotational: dict
    direction: dict | None
    note: str | None = None

    def as_dict(self):
        """The block as plain data (a mechanism file's ``deviation``, ``verify --json``'s), ``note``
        only when there is one.

        Returns
        -------
        dict
        """
        block = {"centre": self.centre, "translational": self.translational, "rotational": self.rotational,
                 "direction": self.direction}
        if self.note is not None:
            block["note"] = self.note
        return block

# The quantities a physical tolerance bounds, in the order reports list them.
QUANTITIES = ("centre shift", "major translational compliance", "minor translational compliance",
              "rotational compliance", "principal directions")

_DEGREES = 180.0 / math.pi
# atan(t) = Σ (−1)^k t^(2k+1)/(2k+1) for |t| ≤ tan(π/32) after three halvings: twelve terms leave
# less than t^25/25 < 1e-26 (below a double's roundoff).
_ATAN_SERIES = tuple((-1.0) ** k / (2 * k + 1) for k in range(12))


@dataclass(frozen=True)
class Within:
    """A deviation judged against a physical tolerance (:func:`verdict`).

    Attributes
    ----------
    percent : float
        The bound on the centre shift (over ℓ) and the three relative errors, in percent.
    angle : float or None
        The bound on the principal directions' rotation, in degrees (None: not bounded).
    holds : bool
        Every quantity within its bound (the caller may add conditions: never within with a
        negative value).
    worst : dict or None
        ``quantity``, ``value``, ``bound``, ``unit`` of the quantity with the largest ratio to
        its bound; None without a deviation.
    """

    percent: float
    angle: float | None
    holds: bool
    worst: dict | None

    def as_dict(self):
        """The verdict as plain data (a file's ``deviation.within``, ``verify --json``'s ``within``).

        Returns
        -------
        dict
        """
        return {"percent": self.percent, "angle": self.angle, "holds": self.holds, "worst": self.worst}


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


def deviation_quantities(target, n_hat):
    """The deviation of behaviours (normalization ``n_hat``, any leading shape) from ``target``:
    a dict of arrays (see :func:`deviation`)."""
    n = target.normalization
    lo, hi = eigvalsh2(n.D)
    lo_h, hi_h = eigvalsh2(n_hat.D)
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


def deviation_score(q, percent, angle):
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
    >>> from compliance_synth.behaviour.target import target_of
    >>> t = target_of(np.diag([2.0, 1.0, 1.0]), "compliance")
    >>> d = deviation(t, np.diag([2.02, 1.0, 1.0]), "compliance")
    >>> round(d["translational"]["relative_error"][0], 12), d["direction"]["rotation"]
    (0.01, 0.0)
    """
    return deviation_report(target, achieved, form).as_dict()


def deviation_report(target, achieved, form: str) -> Deviation:
    """:func:`deviation` as a typed value.

    Parameters
    ----------
    target : target.Target
    achieved : array_like, shape (3, 3)
    form : {"compliance", "stiffness"}
        As for :func:`deviation`.

    Returns
    -------
    Deviation
    """
    q = deviation_quantities(target, normalization(np.asarray(achieved, float), form))
    parts = {"centre": {"target": [float(c) + 0.0 for c in target.centre],
                        "achieved": [float(c) + 0.0 for c in q["n_hat"].centre],
                        "shift": [float(c) + 0.0 for c in q["shift"]], "distance": float(q["distance"]),
                        "distance_ell": float(q["distance_ell"])},
             "translational": {key: [float(q["major"][k]), float(q["minor"][k])]
                               for k, key in enumerate(("target", "achieved", "relative_error"))},
             "rotational": {key: float(q["rotational"][k])
                            for k, key in enumerate(("target", "achieved", "relative_error"))}}
    if q["target_isotropic"]:
        return Deviation(**parts, direction=None,
                         note=("the target's translational compliance is isotropic (within its τ): its principal "
                               "directions are not defined, so their rotation is not stated"))
    if not np.isfinite(q["rotation"]):
        return Deviation(**parts, direction=None,
                         note=("the achieved translational compliance is isotropic (within the target's τ): its "
                               "principal directions are not defined, so their rotation is not stated"))
    v, w = q["directions"]
    return Deviation(**parts, direction={"target": _major_direction(v), "achieved": _major_direction(w),
                                         "rotation": float(q["rotation"]) + 0.0})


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
    >>> from compliance_synth.behaviour.target import target_of
    >>> t = target_of(np.diag([2.0, 1.0, 1.0]), "compliance")
    >>> d = deviation(t, np.diag([2.03, 1.0, 1.0]), "compliance")
    >>> judge(d)["holds"], judge(d, percent=5.0)["holds"], judge(d)["worst"]["quantity"]
    (False, True, 'major translational compliance')
    """
    return verdict(block, percent, angle).as_dict()


def verdict(block, percent: float = 1.0, angle: float | None = None) -> Within:
    """:func:`judge` as a typed value.

    Parameters
    ----------
    block : dict
    percent : float, optional
    angle : float, optional
        As for :func:`judge`.

    Returns
    -------
    Within
    """
    q = _block_quantities(block)
    percent, angle = float(percent), None if angle is None else float(angle)
    rows = _ratios(q, percent, angle)
    name, value, bound, _ = max(rows, key=lambda row: float(np.where(np.isfinite(row[3]), row[3], np.inf)))
    return Within(percent=percent, angle=angle, holds=bool(float(deviation_score(q, percent, angle)) <= 1.0),
                  worst={"quantity": name, "value": float(value), "bound": float(bound),
                         "unit": "degrees" if name == QUANTITIES[4] else ("ℓ" if name == QUANTITIES[0] else "relative")})


def bound_text(percent: float, angle: float | None = None) -> str:
    """A physical tolerance in words, ``1 %`` or ``1 % and 2°``.

    Parameters
    ----------
    percent : float
        ``--within``.
    angle : float, optional
        ``--within-angle`` (None: not given).

    Returns
    -------
    str

    Examples
    --------
    >>> bound_text(1.0), bound_text(0.5, 2.0)
    ('1 %', '0.5 % and 2°')
    """
    return f"{percent:g} %" + ("" if angle is None else f" and {angle:g}°")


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
    >>> from compliance_synth.behaviour.target import target_of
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
