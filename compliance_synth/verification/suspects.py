"""Which single component or value explains a realization error: the suspects of a diagnosis.

A mechanism file that does not realize its target was most often realized once and then edited:
a joint moved, a spring's axis shifted or turned, a value retyped.  For each component alone this
module finds the smallest change of its geometry that explains the error with the values *as
written* — two parameters for a joint (its position), two for a spring (the normal offset of its
axis at the written point and the turn of its direction about that point) — and for each value
alone the change that explains it, and ranks them by the exact ε that is left.

Why the values stay as written during the fit: with every value free, any one of five or more
components can be moved onto a realizing position (5 values + 2 coordinates ≥ 6 conditions), so
the error alone cannot tell them apart; the written values are the realizing values of the
geometry they came with, and only the displaced component, moved back, makes them realize the
target again (6 conditions, 2 unknowns: generically no other component can).

The fit is Gauss–Newton in the whitened frame of the target (:class:`.frame.WhitenedFrame`), on
the residual ``sym_vec(Σ v̂_i u_i u_iᵀ − I)`` (the Frobenius norm of the whitened deviation), each
step a 6×2 least-squares solve by :func:`linalg3.lstsq_columns`, a spring's direction turned by
its tangent (elementwise arithmetic and ``sqrt`` only): the moved geometry is the same on every
CPU, so a refit file written from it is too (``--refit``).  The ε reported after each move is the
exact ε (:func:`accuracy.exact_error`).
"""
from __future__ import annotations

import math

import numpy as np

from compliance_synth.behaviour.accuracy import exact_error
from compliance_synth.behaviour.achieved import achieved_exact_matrix
from compliance_synth.behaviour.duality import LINES, POINTS
from compliance_synth.behaviour.realization import sym_vec, whitened_deviation
from compliance_synth.geometry.screws import line_from_wrench, point_from_twist
from compliance_synth.numerics.linalg3 import eigvalsh_extremes3, lstsq_columns, matvec, solve_lower3
from compliance_synth.tolerances import REFIT_PROGRESS

__all__ = ["suspects", "component_fit", "value_fit", "realizing_row", "on_axis", "rotation_degrees"]

_ITERATIONS = 12


class _JointRows:
    """How the fit moves a written joint ``(x, y)``: by x and y."""

    move = "position"  # the suspect's kind

    @staticmethod
    def element(row):
        """The twist of the row and its derivatives by x and y: ``(e, de)``, de ``(2, 3)``."""
        x, y = row
        return np.array([y, -x, 1.0]), np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0]])

    @staticmethod
    def unit_row(row):
        """The row as it is."""
        return row

    @staticmethod
    def moved(row, step):
        """The joint moved by ``step = (dx, dy)``."""
        return row + step

    @staticmethod
    def from_screw(e):
        """The position of the point ``e`` (up to scale; :func:`screws.point_from_twist`)."""
        return point_from_twist(e)

    @staticmethod
    def realizing(written_row, row):
        """``(row, written minus it, None)``."""
        return row, written_row - row, None


class _AxisRows:
    """How the fit moves a written spring ``(px, py, dx, dy)`` (direction made unit here): by the
    offset ``s`` along the normal ``d⊥ = (−dy, dx)`` and the tangent ``t`` of the turn about the
    written point (``d → (d + t d⊥)/√(1 + t²)``)."""

    move = "axis"

    @staticmethod
    def element(row):
        """The wrench of the row and its derivatives by ``s`` and ``t``: ``(e, de)``, de ``(2, 3)``."""
        px, py, dx, dy = row
        nx, ny = -dy, dx
        e = np.array([dx, dy, px * dy - py * dx])
        de = np.array([[0.0, 0.0, nx * dy - ny * dx], [nx, ny, px * ny - py * nx]])
        return e, de

    @staticmethod
    def unit_row(row):
        """The row with its direction of norm 1."""
        row[2:] = _unit_row_direction(row[2:])
        return row

    @staticmethod
    def moved(row, step):
        """The axis offset by ``s`` and turned by ``t``, ``step = (s, t)``."""
        px, py, dx, dy = row
        s, t = step
        nx, ny = -dy, dx
        qx, qy = dx + t * nx, dy + t * ny
        h = math.sqrt(qx * qx + qy * qy)
        return np.array([px + s * nx, py + s * ny, qx / h, qy / h])

    @staticmethod
    def from_screw(e):
        """The row of the line ``e`` (up to scale): its foot from the origin and unit direction
        (:func:`screws.line_from_wrench`)."""
        return np.concatenate(line_from_wrench(e))

    @staticmethod
    def realizing(written_row, row):
        """``(foot and direction, displacement, rotation)`` (:func:`realizing_row`)."""
        foot, d, disp = _axis_move(written_row, row)
        return np.concatenate([foot, d]), disp, rotation_degrees(d, _unit_row_direction(written_row[2:]))


_ROWS = {POINTS: _JointRows, LINES: _AxisRows}  # written rows of each geometry


def _element(kind, row):
    """The unit screw of one written row (joint ``(x, y)`` or spring ``(px, py, dx, dy)``) and its
    derivatives by the two parameters of a move: ``(e, de)`` with ``de`` ``(2, 3)``
    (:class:`_JointRows`, :class:`_AxisRows`)."""
    return _ROWS[kind.element].element(row)


def _unit_row(kind, row):
    """A spring row with its direction of norm 1 (joints as they are)."""
    return _ROWS[kind.element].unit_row(np.array(row, float))


def _moved(kind, row, step):
    """``row`` moved by the parameters ``step`` (see :func:`_element`)."""
    return _ROWS[kind.element].moved(row, step)


def _whitened(frame, j, e):
    """``e`` (an element of component j, or a derivative of one) in the whitened problem, at the
    scale of ``frame.Ul[j]`` (so that the written value of j applies unchanged)."""
    return solve_lower3(frame.L, matvec(frame.B, np.ldexp(e, -int(frame.k[j])))) / frame.r[j]


def _residual(U, vh):
    """``sym_vec(Σ v̂_i u_i u_iᵀ − I)`` and its squared norm."""
    s = sym_vec(whitened_deviation(U, vh))
    return s, float(np.sum(s * s))


def _gauss_newton(kind, frame, U, vh, j, row):
    """Damped Gauss–Newton on component j's two parameters from ``row``: ``(row, f)`` with ``f``
    the squared Frobenius residual at the end."""
    U = np.array(U, float)
    e, _ = _element(kind, row)
    U[j] = _whitened(frame, j, e)
    s, f = _residual(U, vh)
    for _ in range(_ITERATIONS):
        _, de = _element(kind, row)
        u, du = U[j], np.stack([_whitened(frame, j, d) for d in de])  # U[j]: this row's, whitened
        J = vh[j] * sym_vec(du[:, :, None] * u[None, None, :] + u[None, :, None] * du[:, None, :])  # (2, 6)
        step = lstsq_columns(J.T, -s)
        if not np.all(np.isfinite(step)):
            break
        for _halving in range(30):  # damped: never accept a step that makes the residual worse
            trial = _moved(kind, row, step)
            Ut = U.copy()
            Ut[j] = _whitened(frame, j, _element(kind, trial)[0])
            st, ft = _residual(Ut, vh)
            if np.isfinite(ft) and ft < f:
                break
            step = step / 2.0
        else:
            break
        done = ft >= f * (1.0 - REFIT_PROGRESS)  # no further progress worth a step
        row, U, s, f = trial, Ut, st, ft
        if done or f == 0.0:
            break
    return row, f


def _rank_one_start(kind, frame, vh, j):
    """Where component j would have to be for the others, values as written, to leave exactly its
    own term: the residual of the others ``I − Σ_{i≠j} v̂_i u_i u_iᵀ`` is ``v̂_j u_j u_jᵀ`` there, so
    ``u_j`` is its dominant eigenvector (of the sign of ``v̂_j``), mapped back to the plane (a
    point or a line: up to scale).  None when that is not defined.  A start for Gauss–Newton that
    does not depend on how far the component moved (large moves at large κ are far from linear)."""
    others = np.where(np.arange(len(vh)) == j, 0.0, vh)
    D = np.eye(3) - np.einsum("k,ki,kj->ij", others, frame.Ul, frame.Ul)
    lo, hi = eigvalsh_extremes3(D)
    lam = float(hi) if vh[j] > 0 else float(lo)
    A = D - lam * np.eye(3)
    crosses = [np.cross(A[a], A[b]) for a, b in ((0, 1), (0, 2), (1, 2))]
    q = max(crosses, key=lambda c: float(np.sum(c * c)))
    # u = L⁻¹ B ẽ / r: ẽ ∝ B⁻¹ L q (the adjugate: the scale does not matter here)
    B = frame.B
    adj = np.stack([np.cross(B[1], B[2]), np.cross(B[2], B[0]), np.cross(B[0], B[1])], axis=-1)
    e = matvec(adj, matvec(frame.L, q))
    with np.errstate(all="ignore"):
        row = _ROWS[kind.element].from_screw(e)
    return row if np.all(np.isfinite(row)) else None


def component_fit(kind, frame, written, vh, j):
    """The geometry of component ``j`` alone that best explains the error with the values held.

    Gauss–Newton from two starts, the better end kept: the written geometry, and the position
    where the others leave exactly a term of component j (:func:`_rank_one_start`).

    Parameters
    ----------
    kind : duality.ElementKind
    frame : frame.WhitenedFrame
        Of the written geometry.
    written : ndarray (n, 2) or (n, 4)
    vh : ndarray (n,)
        The values on the norm-1 whitened elements (``frame.to_unit`` of the values as written).
    j : int

    Returns
    -------
    ndarray or None
        The row of component j at the realizing position found (a spring's direction of norm 1),
        or None when the fit is not defined (a value 0, a component at infinity).
    """
    if not (np.isfinite(vh[j]) and vh[j] != 0):
        return None
    best, best_f = None, np.inf
    start = _rank_one_start(kind, frame, vh, j)
    for row in (_unit_row(kind, written[j]), start):
        if row is None:
            continue
        row, f = _gauss_newton(kind, frame, frame.Ul, vh, j, row)
        if np.all(np.isfinite(row)) and f < best_f:
            best, best_f = row, f
    return best


def value_fit(frame, vh, j):
    """The change of value ``j`` alone that best explains the error (on the norm-1 whitened element).

    ``−⟨a_j, s⟩ / ⟨a_j, a_j⟩`` with ``a_j = sym_vec(u_j u_jᵀ)`` and ``s`` the residual's
    ``sym_vec`` (linear: exact in one step).

    Parameters
    ----------
    frame : frame.WhitenedFrame
        Of the written geometry.
    vh : ndarray, shape (n,)
        The values on the norm-1 whitened elements (:meth:`WhitenedFrame.to_unit`).
    j : int
        The component whose value moves.

    Returns
    -------
    float or None
        The change of ``vh[j]``; None where its column of ``frame.Phi`` is zero or not finite.

    Examples
    --------
    >>> from compliance_synth.behaviour.duality import SERIAL
    >>> from compliance_synth.behaviour.target import target_of
    >>> C = np.array([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])
    >>> P = [[-2, -2], [-0.5, -0.5], [1, -0.5], [1, -52 / 17], [2, -2]]
    >>> from compliance_synth.behaviour.achieved import refit_values, whitened_frame, written_elements
    >>> frame = whitened_frame(SERIAL, C, "compliance", written_elements("serial", P))
    >>> vh = frame.to_unit(refit_values(SERIAL, target_of(C, "compliance"), P))
    >>> vh[2] *= 1.1
    >>> round(value_fit(frame, vh, 2) / float(vh[2]) * 1.1, 9)
    -0.1
    """
    s, _ = _residual(frame.Ul, vh)
    a = frame.Phi[:, j]
    aa = float(np.sum(a * a))
    if not (np.isfinite(aa) and aa > 0):
        return None
    return -float(np.sum(a * s)) / aa


def _exact_eps(kind, target, written, values):
    try:
        with np.errstate(all="ignore"):
            exact = achieved_exact_matrix(kind, written, values)
            eps = exact_error(target.as_given, target.form, exact, kind.form, target.normalization)
    except (OverflowError, ZeroDivisionError, ValueError):  # exact_error calls no LAPACK
        return float("inf")
    return float(eps) if np.isfinite(eps) else float("inf")


def rotation_degrees(d_from, d_to):
    """The signed angle from one direction to another, in degrees.

    For the report only (a refit file carries the direction itself); from ``+ − × ÷ sqrt`` only
    (:func:`deviation.atan2_degrees`): the same bits on every CPU.

    Parameters
    ----------
    d_from, d_to : sequence of float, length 2
        Directions (any non-zero lengths).

    Returns
    -------
    float
        In (−180, 180], counter-clockwise positive.

    Examples
    --------
    >>> rotation_degrees([1.0, 0.0], [0.0, 2.0]), rotation_degrees([1.0, 0.0], [1.0, -1.0])
    (90.0, -45.0)
    """
    from compliance_synth.behaviour.deviation import atan2_degrees  # only for a suspect spring (start-up of a realized run)

    cross = d_from[0] * d_to[1] - d_from[1] * d_to[0]
    dot = d_from[0] * d_to[0] + d_from[1] * d_to[1]
    return float(atan2_degrees(cross, dot))


def _axis_move(written_row, fitted_row):
    """A spring's realizing axis ``fitted_row`` against the written one: ``(foot, direction,
    displacement)``: the foot of the written point on the realizing axis, the realizing direction
    turned to the written one's side, and the written point minus that foot (normal to the axis)."""
    p = np.asarray(written_row[:2], float)
    q, d = np.asarray(fitted_row[:2], float), np.asarray(fitted_row[2:], float)
    dw = _unit_row_direction(written_row[2:])
    if d[0] * dw[0] + d[1] * dw[1] < 0:
        d = -d
    along = (p[0] - q[0]) * d[0] + (p[1] - q[1]) * d[1]
    foot = q + along * d
    return foot, d, p - foot


def _unit_row_direction(d):
    d = np.asarray(d, float)
    d = d / max(abs(d[0]), abs(d[1]))
    return d / math.sqrt(d[0] * d[0] + d[1] * d[1])


def realizing_row(kind, frame, written, vh, j):
    """Component ``j``'s realizing row with the values held (:func:`component_fit`), as a file
    writes it, or None: ``(row, displacement, rotation)`` — a joint's position and the written one
    minus it (rotation None); for a spring the foot of the written point on the realizing axis and
    its unit direction (on the written one's side), the written point minus that foot, and the
    turn from the realizing direction to the written one in degrees.

    Parameters
    ----------
    kind : duality.ElementKind
    frame : frame.WhitenedFrame
        Of the written geometry.
    written : ndarray, shape (n, 2) or (n, 4)
    vh : ndarray, shape (n,)
        The values on the norm-1 whitened elements.
    j : int

    Returns
    -------
    tuple or None
        ``row`` (shape (2,) or (4,)), ``displacement`` (shape (2,), length units) and ``rotation``
        (degrees, or None for a joint).
    """
    written = np.asarray(written, float)
    with np.errstate(all="ignore"):
        row = component_fit(kind, frame, written, vh, j)
    if row is None:
        return None
    return _ROWS[kind.element].realizing(written[j], row)


def on_axis(row, points):
    """Points projected orthogonally onto the axis of a spring row: attachments carried to a refit axis.

    Parameters
    ----------
    row : sequence of float, length 4
        ``(px, py, dx, dy)``: a point on the axis and its unit direction.
    points : array_like, shape (m, 2)

    Returns
    -------
    ndarray, shape (m, 2)
        The feet of the points on the axis.

    Examples
    --------
    >>> on_axis([0.0, 0.0, 1.0, 0.0], [[2.0, 3.0], [-1.0, -1.0]]).tolist()
    [[2.0, 0.0], [-1.0, 0.0]]
    """
    q, d = np.asarray(row[:2], float), np.asarray(row[2:], float)
    pts = np.asarray(points, float)
    along = (pts[:, 0] - q[0]) * d[0] + (pts[:, 1] - q[1]) * d[1]
    return q[None, :] + along[:, None] * d[None, :]


def suspects(kind, frame, target, written, values, names):
    """Every single component and value, with the move that best explains the error, best first.

    Parameters
    ----------
    kind : duality.ElementKind
    frame : frame.WhitenedFrame
        Of the written geometry.
    target : compliance_synth.behaviour.target.Target
    written : ndarray (n, 2) or (n, 4)
    values : ndarray (n,)
        As written (the fit holds them).
    names : list of str

    Returns
    -------
    list of dict
        ``name``, ``kind`` (``"position"``, ``"axis"`` or ``"value"``), ``displacement`` (written
        minus realizing: ``[dx, dy]`` in length units for a joint or for the normal shift of an
        axis at its written point; the value change for a value), ``rotation`` (axis: the turn
        from the realizing direction to the written one, degrees; else null), ``distance``
        (``|displacement|`` in length units; null for a value), ``distance_ell`` (the same over
        ℓ), ``relative_change`` (value: the change over the realizing value; else null),
        ``epsilon_after`` (the exact ε with the move undone and every other number as written)
        and ``realizing`` (the realizing row or value, as a refit writes it).  Sorted by
        ``epsilon_after``, then ``distance_ell``; moves that cannot be fitted are left out.
    """
    written = np.asarray(written, float)
    values = np.asarray(values, float)
    ell = float(target.ell)
    with np.errstate(all="ignore"):
        vh = frame.to_unit(values)
    out = []
    geometric = _ROWS[kind.element].move
    for j, name in enumerate(names):
        found = realizing_row(kind, frame, written, vh, j)
        if found is None:
            continue
        realizing, disp, rotation = found
        moved = written.copy()
        moved[j] = realizing
        dist = math.hypot(float(disp[0]), float(disp[1]))
        out.append({"name": name, "kind": geometric, "displacement": [float(disp[0]), float(disp[1])],
                    "rotation": rotation, "distance": dist, "distance_ell": dist / ell,
                    "relative_change": None, "epsilon_after": _exact_eps(kind, target, moved, values),
                    "realizing": [float(x) for x in realizing]})
    for j, name in enumerate(names):
        with np.errstate(all="ignore"):
            dv = value_fit(frame, vh, j)
        if dv is None:
            continue
        with np.errstate(all="ignore"):
            change = float(frame.to_file(np.where(np.arange(len(names)) == j, dv, 0.0))[j])
        new = values.copy()
        new[j] = values[j] + change
        if not np.isfinite(new[j]):
            continue
        rel = abs(change) / abs(new[j]) if new[j] != 0 else float("inf")
        out.append({"name": name, "kind": "value", "displacement": -change, "rotation": None,
                    "distance": None, "distance_ell": None, "relative_change": -change / new[j] if new[j] else None,
                    "epsilon_after": _exact_eps(kind, target, written, new), "realizing": float(new[j]),
                    "_rank": rel})
    out.sort(key=lambda s: (s["epsilon_after"], s["distance_ell"] if s["kind"] != "value" else s["_rank"]))
    for s in out:
        s.pop("_rank", None)
    return out
