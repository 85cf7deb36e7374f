"""Quality of a mechanism: size, value spread, margin, sensitivity, and rounding error.

* **enclosing radius** — the smallest circle containing the joints (serial) or the springs'
  attachment points (parallel), in length units;
* **value ratio** — largest over smallest value (dimensionless);
* **margin** — the smallest *leverage* ``v_i e_iᵀ M⁻¹ e_i`` (leverages sum to 3, so the smallest of
  five is at most 0.6, reached when all are equal).  A value reaches its realization-condition boundary (Eq. 21/24: v_i = 0) exactly when
  its leverage does, so the smallest leverage is the margin to the nearest boundary; it is frame-
  and unit-free;
* **sensitivity** — the relative change of the achieved matrix, ``‖L⁻¹ ΔM L⁻ᵀ‖₂`` (the ε of
  ``docs/definitions.md``), per characteristic length ℓ of displacement of each component, to first order
  (worst direction for a joint; a normal offset of the axis for a spring);
* **rounding error** — ε after rounding every value to a number of significant digits, as a
  designer buying springs would.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from compliance_synth.behaviour.accuracy import exact_error
from compliance_synth.behaviour.achieved import achieved_exact_matrix, own_form, written_elements
from compliance_synth.behaviour.duality import KINDS, LINES, POINTS
from compliance_synth.behaviour.frames import normalization
from compliance_synth.behaviour.realization import leverages
from compliance_synth.behaviour.target import Target
from compliance_synth.numerics.linalg3 import cholesky3, dot, lower_inverse3, matmul, matvec, norm
from compliance_synth.tolerances import RELATIVE_TIE, SCALE_FLOOR

__all__ = ["QualityReport", "enclosing_radius", "value_ratio", "sensitivities", "round_significant",
           "quality_report", "quality_of", "mechanism_quality"]


@dataclass(frozen=True)
class QualityReport:
    """The ``quality`` block of a mechanism file and of ``csynth verify`` (the module's measures).

    Attributes
    ----------
    enclosing_radius : float or None
        The smallest circle containing the joints, or the springs' attachment points, in length
        units; None for springs without attachments.
    value_ratio : float or None
        Largest over smallest value; None unless every value is > 0.
    margin : float
        The smallest leverage (≤ 0 when a value is).
    sensitivity : dict of str to float
        Per component (by name, in order): ε per ℓ of displacement, first order.
    rounding : dict
        ``digits``, the rounded ``values`` and the ε they give (``error``).
    """

    enclosing_radius: float | None
    value_ratio: float | None
    margin: float
    sensitivity: dict
    rounding: dict

    def as_dict(self):
        """The block as plain data, keys in the order of the fields (the file's and the JSON's).

        Returns
        -------
        dict
        """
        return {"enclosing_radius": self.enclosing_radius, "value_ratio": self.value_ratio,
                "margin": self.margin, "sensitivity": self.sensitivity, "rounding": self.rounding}


def enclosing_radius(points):
    """Radius of the smallest circle containing the points (brute force over pairs and triples).

    The points are first moved to the centre of their bounding box and scaled by a power of two
    to unit size, so that the squared norms of the circumcircle formula stay in range for any
    units.

    Parameters
    ----------
    points : array_like, shape (..., n, 2)
        ``n ≥ 2`` points per set (cost grows as n⁴: meant for n ≤ 16, two attachment points per
        spring of up to eight springs).

    Returns
    -------
    ndarray, shape (...)
        The radii (inf where no candidate circle is finite).

    Examples
    --------
    >>> float(enclosing_radius([[0.0, 0.0], [2.0, 0.0], [1.0, 1.0]]))
    1.0
    >>> float(enclosing_radius([[1e200, 0.0], [-1e200, 0.0], [0.0, 1e199]]))
    1e+200
    """
    P = np.asarray(points, float)
    with np.errstate(all="ignore"):
        mid = 0.5 * P.max(-2, keepdims=True) + 0.5 * P.min(-2, keepdims=True)
        P = P - mid
        size = np.abs(P).max(axis=(-2, -1))
        _, e = np.frexp(np.where(np.isfinite(size) & (size > 0), size, 1.0))
    return np.ldexp(_enclosing_radius_unit(np.ldexp(P, -e[..., None, None])), e)


def _enclosing_radius_unit(P):
    """Smallest enclosing circle by brute force over every pair (diameter circles) and triple
    (circumcircles) of points at once: the smallest candidate that contains all points."""
    n = P.shape[-2]
    pairs = np.array(list(itertools.combinations(range(n), 2)), dtype=int).reshape(-1, 2)
    triples = np.array(list(itertools.combinations(range(n), 3)), dtype=int).reshape(-1, 3)
    pi, pj = P[..., pairs[:, 0], :], P[..., pairs[:, 1], :]
    centres = [0.5 * (pi + pj)]
    radii = [0.5 * norm(pi - pj)]
    if len(triples):
        a, b, c = (P[..., triples[:, k], :] for k in range(3))
        d = 2 * (a[..., 0] * (b[..., 1] - c[..., 1]) + b[..., 0] * (c[..., 1] - a[..., 1])
                 + c[..., 0] * (a[..., 1] - b[..., 1]))
        with np.errstate(divide="ignore", invalid="ignore"):
            na, nb, nc = (np.sum(q * q, axis=-1) for q in (a, b, c))
            ux = (na * (b[..., 1] - c[..., 1]) + nb * (c[..., 1] - a[..., 1]) + nc * (a[..., 1] - b[..., 1])) / d
            uy = (na * (c[..., 0] - b[..., 0]) + nb * (a[..., 0] - c[..., 0]) + nc * (b[..., 0] - a[..., 0])) / d
        u = np.stack([ux, uy], axis=-1)
        centres.append(u)
        radii.append(norm(a - u))
    C = np.concatenate(centres, axis=-2)  # (..., m, 2)
    R = np.concatenate(radii, axis=-1)  # (..., m)
    with np.errstate(invalid="ignore"):
        far = norm(P[..., None, :, :] - C[..., :, None, :]).max(-1)
        ok = np.isfinite(R) & (far <= R * (1 + RELATIVE_TIE) + SCALE_FLOOR)
    return np.min(np.where(ok, R, np.inf), axis=-1)


def value_ratio(values):
    """Largest over smallest value (dimensionless; meaningful for positive values).

    Parameters
    ----------
    values : array_like, shape (..., n)

    Returns
    -------
    ndarray, shape (...)

    Examples
    --------
    >>> float(value_ratio([0.5, 2.0, 1.0]))
    4.0
    """
    v = np.asarray(values, float)
    return v.max(-1) / v.min(-1)


def sensitivities(mechanism, M_w_chol, E_w, v, ell_w_per_length):
    """First-order sensitivity per component (see module docstring), in the whitened frame.

    ``E_w`` are the elements in the whitened frame with values ``v`` (so ``M_w = Σ v e eᵀ``),
    ``M_w_chol`` the Cholesky factor of ``M_w`` and ``ell_w_per_length`` the whitened length of
    one ℓ of displacement along each plane direction: a ``(3, 2)`` matrix taking a plane
    displacement (in ℓ) to the change of a *unit* element's twist (serial) — for springs the
    change of the moment per ℓ of normal offset is a scalar in the whitened frame.

    Parameters
    ----------
    mechanism : {"serial", "parallel"}
    M_w_chol : ndarray, shape (3, 3)
        The lower Cholesky factor ``L`` of the whitened target ``M_w``.
    E_w : ndarray, shape (n, 3)
        The elements in the whitened frame.
    v : ndarray, shape (n,)
        Their values.
    ell_w_per_length : ndarray, shape (3, 2) (serial) or (n, 3) (parallel)
        The change of a unit element per ℓ of displacement (see above).

    Returns
    -------
    ndarray, shape (n,)
        ``‖L⁻¹ ΔM L⁻ᵀ‖₂`` per ℓ of the worst displacement of each component.
    """
    Li = lower_inverse3(M_w_chol)
    du = _DISPLACEMENTS[KINDS[mechanism].element](Li, ell_w_per_length)  # the same for every component
    return np.array([_worst(v[i], du, matvec(Li, E_w[i])) for i in range(len(E_w))])


def _worst(v, du, u):
    """The largest ``v (|du| |u| + |du·u|)`` over the displacements ``du`` ``(..., 3)``."""
    return float(np.max(v * (norm(du) * norm(u) + np.abs(dot(du, u)))))


# The whitened displacements a component is judged over: a joint every direction of the plane
# (``ell_w_per_length`` ``(3, 2)``), an axis its normal offset (every row of ``(n, 3)`` the same).
_DISPLACEMENTS = {POINTS: lambda Li, per: matvec(matmul(Li, per), _DIRECTIONS),
                  LINES: lambda Li, per: matvec(Li, per[0])}


# 181 unit directions over a half-turn (a displacement and its opposite count the same), from the
# rational parametrization ((1 − t²), 2t)/(1 + t²) of the circle: no trigonometry, so the same bits
# on every machine (README, "Same bits on every machine").
_T = np.linspace(-1.0, 1.0, 181)
_DIRECTIONS = np.stack([(1.0 - _T * _T) / (1.0 + _T * _T), 2.0 * _T / (1.0 + _T * _T)], axis=-1)
_DIRECTIONS.setflags(write=False)


def round_significant(values, digits: int):
    """Round each value to ``digits`` significant digits (through its decimal ``repr``).

    Parameters
    ----------
    values : array_like, shape (n,)
    digits : int
        At least 1.

    Returns
    -------
    ndarray, shape (n,)

    Examples
    --------
    >>> round_significant([0.0123456, 123456.0, -2.5e-7], 3).tolist()
    [0.0123, 123000.0, -2.5e-07]
    """
    return np.array([float(f"{x:.{digits - 1}e}") for x in np.asarray(values, float)])


def quality_report(kind, target, target_form, written, values, attachments=None, digits=3):
    """The ``quality`` block of a mechanism file and of ``verify`` (plain data).

    A component numerically at infinity makes some entries non-finite (reported as such), so
    floating-point exceptions are not warned of, as in :func:`verification.verify`.

    Parameters
    ----------
    kind : {"serial", "parallel"}
    target : array_like, shape (3, 3), or target.Target
        The behaviour (a Target: normalized once already, ``target_form`` then unused).
    target_form : {"compliance", "stiffness"}
    written : array_like, shape (n, 2) or (n, 4)
        Joint positions or spring rows ``(px, py, dx, dy)``, as written.
    values : array_like, shape (n,)
        Compliances (rad/(N·length)) or stiffnesses (N/length).
    attachments : array_like, shape (n, 2, 2), optional
        The springs' attachment points (the enclosing radius is then theirs).
    digits : int
        Significant digits of the rounding error.

    Returns
    -------
    dict
        ``enclosing_radius`` (None for springs without attachments), ``value_ratio`` (None
        unless every value is positive), ``margin``, ``sensitivity`` (name -> per ℓ) and
        ``rounding`` (``digits``, ``values``, ``error``).

    Examples
    --------
    The paper's Sec. 6.1 mechanism:

    >>> C = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
    >>> J = [[-2, -2], [-0.5, -0.5], [1, -0.5], [1, -52 / 17], [2, -2]]
    >>> c = [2 / 900, 8 / 900, 0.16674329501915702, 0.022145593869731774, 0.08]
    >>> q = quality_report("serial", C, "compliance", J, c)
    >>> q["enclosing_radius"], round(q["margin"], 4), q["rounding"]["values"]
    (2.0, 0.2889, [0.00222, 0.00889, 0.167, 0.0221, 0.08])
    """
    with np.errstate(all="ignore"):
        return _quality_report(kind, target, target_form, written, values, attachments, digits).as_dict()


def quality_of(mech, values=None, digits=3):
    """The ``quality`` block of a :class:`~compliance_synth.design.mechanism.Mechanism` (:func:`quality_report`
    of its numbers as written; its springs' attachment points when every spring has them).

    Parameters
    ----------
    mech : Mechanism
    values : array_like, shape (n,), optional
        The values to judge (default the mechanism's: a file of geometry only is judged with the
        values its verification computed).
    digits : int
        Significant digits of the rounding error.

    Returns
    -------
    dict
        As for :func:`quality_report`.
    """
    return mechanism_quality(mech, values, digits).as_dict()


def mechanism_quality(mech, values=None, digits=3) -> QualityReport:
    """:func:`quality_of` as a typed value.

    Parameters
    ----------
    mech : Mechanism
    values : array_like, shape (n,), optional
    digits : int
        As for :func:`quality_of`.

    Returns
    -------
    QualityReport
    """
    att = mech.attachment_list()
    if att is not None and mech.typed:  # a torsional spring has no attachments: the line springs' bound it
        att = [a if f else att[next(j for j, g in enumerate(mech.finite) if g)] for a, f in zip(att, mech.finite)]
    whole = att if att is not None and all(a is not None for a in att) else None  # all or none
    with np.errstate(all="ignore"):
        return _quality_report(mech.mechanism, mech.target, mech.target.form, mech.geometry,
                               mech.values if values is None else values, whole, digits,
                               mech.types if mech.typed else None)


def _quality_report(kind, target, target_form, written, values, attachments, digits, types=None):
    """With ``types`` (a prismatic joint or torsional spring present): the enclosing radius of the
    revolute joints only, the sensitivities of the revolute joints / line springs only (a component
    at infinity has no position to move by ℓ)."""
    kind_ = KINDS[kind]
    W = np.asarray(written, float)
    E = written_elements(kind, W, types)
    v = np.asarray(values, float)
    own = kind_.form
    given = target if isinstance(target, Target) else None  # normalized once already
    if given is not None:
        target, target_form = given.as_given, given.form
        n = given.normalization_in(own)
    else:
        n = normalization(own_form(kind_, target, target_form), own)
    B = kind_.element_map(n)
    M_w = n.whitened  # B M Bᵀ, formed at the centre (frames.normalization)
    E_w = matvec(B, E)
    L = cholesky3(M_w)
    lev = leverages(M_w, E_w, v)
    finite = np.ones(len(W), bool) if types is None else np.array([t in ("revolute", "line") for t in types])
    per_length, pts = _MOVES[kind_.element](B, float(n.ell), W, attachments)
    if types is not None and kind_.element is POINTS:  # the revolute joints bound the chain
        pts = W[finite] if np.any(finite) else None
        if pts is not None and len(pts) < 3:  # the same set, repeated to the three the radius takes
            pts = np.concatenate([pts, pts[:1].repeat(3 - len(pts), axis=0)])
    sens = sensitivities(kind, L, E_w, v, per_length)
    rounded = round_significant(v, digits)
    eps_round = exact_error(target, target_form, achieved_exact_matrix(kind_, W, rounded, types), own,
                            None if given is None else given.normalization)
    names = kind_.names_of(len(E))
    return QualityReport(
        enclosing_radius=float(enclosing_radius(pts)) if pts is not None else None,
        value_ratio=_typed_ratio(v, finite) if np.all(v > 0) else None,
        margin=float(np.min(lev)),
        sensitivity={nm: float(s) for nm, s, f in zip(names, sens, finite) if f},
        rounding={"digits": int(digits), "values": [float(x) for x in rounded], "error": float(eps_round)},
    )


def _typed_ratio(v, finite):
    """:func:`value_ratio` of each type's values, the larger (the values of two types are in two
    units: a ratio across them would change with the units)."""
    return float(max(value_ratio(v[sel]) for sel in (finite, ~finite) if np.any(sel)))


def _joint_moves(B, ell, W, attachments):
    """A joint moved by ℓ·d changes its twist by ℓ [d_y, -d_x, 0]: the whitened change per ℓ
    ``(3, 2)``; the joints ``W`` ``(n, 2)`` bound the mechanism."""
    return matmul(B, ell * np.array([[0.0, 1.0], [-1.0, 0.0], [0.0, 0.0]])), W


def _axis_moves(B, ell, W, attachments):
    """An axis offset by ℓ along its normal changes its unit wrench by [0, 0, -ℓ]: the whitened
    change per ℓ ``(n, 3)``; the attachment points ``(2n, 2)`` bound the mechanism (None: unknown)."""
    per_length = np.broadcast_to(matvec(B, np.array([0.0, 0.0, -ell])), (len(W), 3))
    return per_length, np.asarray(attachments, float).reshape(-1, 2) if attachments is not None else None


_MOVES = {POINTS: _joint_moves, LINES: _axis_moves}  # how a component moves, and what bounds it
