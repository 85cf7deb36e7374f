"""What a written mechanism achieves, shared by the design code (rounding, quality) and the verifier:
its elements from the written geometry (Eqs. 3/4), the exact achieved matrix ``Σ v_i e_i e_iᵀ``
(Eq. 8 / Eq. 10) and its double in the target's form, the whitened problem (target normalized once,
elements of norm 1, the target made the identity) and the values that fit a written geometry."""
from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from compliance_synth.behaviour.accuracy import weighted_sum_exact
from compliance_synth.behaviour.duality import KINDS
from compliance_synth.behaviour.frames import (Normalization, compliance_from_stiffness, normalization,
                                               stiffness_from_compliance)
from compliance_synth.behaviour.realization import design_matrix, nonnegative_values
from compliance_synth.errors import CsynthError
from compliance_synth.numerics.jacobi import svd_jacobi
from compliance_synth.numerics.linalg3 import cholesky3, matvec, norm, solve_lower3

__all__ = ["written_elements", "achieved_exact", "achieved_exact_matrix", "achieved_float", "own_form",
           "WhitenedFrame", "whitened_frame", "refit_values"]


def written_elements(mechanism, written, types=None):
    """Unit elements from the geometry as written.

    Parameters
    ----------
    mechanism : {"serial", "parallel"}
    written : array_like, shape (n, 2) or (n, 4)
        Joint positions ``(x, y)`` (serial) or spring rows ``(px, py, dx, dy)``: a point on the
        axis and its direction (parallel); ``n`` components, 3 to 8 (the paper's 5).

    types : sequence of str, optional
        Per row its component type: a ``"prismatic"`` row is a direction ``(nx, ny)``, its twist
        ``[n̂; 0]`` (Eq. 1); a ``"torsional"`` row is ignored, its wrench ``[0, 0, 1]`` (Eq. 4).
        None: every row revolute / line.

    Returns
    -------
    ndarray, shape (n, 3)
        Unit twists of the joints (Eq. 3) or unit wrenches of the axes (Eq. 4).

    Examples
    --------
    >>> written_elements("serial", [[1.0, 2.0]] * 5)[0].tolist()
    [2.0, -1.0, 1.0]
    >>> written_elements("serial", [[1.0, 2.0], [0.0, 2.0]], ["revolute", "prismatic"]).tolist()
    [[2.0, -1.0, 1.0], [0.0, 1.0, 0.0]]
    """
    written = np.asarray(written, float)
    if types is None or not any(t in _AT_INFINITY for t in types):
        return KINDS[mechanism].element.from_written(written)
    E = np.empty((len(written), 3))
    for i, (row, ty) in enumerate(zip(written, types)):
        if ty == "prismatic":  # [n̂; 0] (Eq. 1)
            E[i] = np.array([row[0], row[1], 0.0]) / np.sqrt(row[0] * row[0] + row[1] * row[1])
        elif ty == "torsional":  # [0, 0, 1] (Eq. 4)
            E[i] = (0.0, 0.0, 1.0)
        else:
            E[i] = KINDS[mechanism].element.from_written(row[None, :])[0]
    return E


# The component types whose screw is at infinity (design.components.AT_INFINITY_TYPES, which is
# above this layer).
_AT_INFINITY = frozenset({"prismatic", "torsional"})


def achieved_exact(kind, written, values):
    """``Σ v_i e_i e_iᵀ`` as 3×3 Fractions from the written floats (Eq. 8 / Eq. 10).

    Parameters
    ----------
    kind : duality.ElementKind
    written : array_like, shape (n, 2) or (n, 4)
        As for :func:`written_elements`.
    values : array_like, shape (n,)

    Returns
    -------
    list of list of fractions.Fraction, 3×3

    Examples
    --------
    >>> from compliance_synth.behaviour.duality import SERIAL, PARALLEL
    >>> A = achieved_exact(SERIAL, [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], [1.0, 1.0, 1.0])
    >>> [[str(x) for x in row] for row in A]
    [['1', '0', '1'], ['0', '1', '-1'], ['1', '-1', '3']]
    """
    return achieved_exact_matrix(kind, written, values).fractions()


def achieved_exact_matrix(kind, written, values, types=None):
    """:func:`achieved_exact` as an :class:`accuracy.ExactMatrix` (integers over one denominator).

    Parameters
    ----------
    kind : duality.ElementKind
    written : array_like, shape (n, 2) or (n, 4)
    values : array_like, shape (n,)
    types : sequence of str, optional
        As for :func:`written_elements`.

    Returns
    -------
    accuracy.ExactMatrix
    """
    return weighted_sum_exact(kind.element, np.asarray(written, float), np.asarray(values, float), types)


def achieved_float(exact, own, target_form, known=None):
    """The achieved matrix ``Σ v_i e_i e_iᵀ`` (Eq. 8 / Eq. 10) in the target's form, in double.

    Parameters
    ----------
    exact : accuracy.ExactMatrix or None
        The exact achieved matrix in the mechanism's own form (:func:`achieved_exact_matrix`).
    own : {"compliance", "stiffness"}
        The mechanism's own form (compliance for serial, stiffness for parallel).
    target_form : {"compliance", "stiffness"}
        The target's form: the achieved matrix is inverted when it differs from ``own``.
    known : compliance_synth.behaviour.target.Target, optional
        The target normalized once: the inverse is then taken in its whitened frame.

    Returns
    -------
    ndarray, shape (3, 3), or None
        None where it is not representable (``exact`` None, overflow, or not invertible).

    Examples
    --------
    >>> from compliance_synth.behaviour.duality import SERIAL
    >>> exact = achieved_exact_matrix(SERIAL, [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], [1.0, 1.0, 1.0])
    >>> achieved_float(exact, "compliance", "compliance").tolist()
    [[1.0, 0.0, 1.0], [0.0, 1.0, -1.0], [1.0, -1.0, 3.0]]
    >>> achieved_float(None, "compliance", "stiffness") is None
    True
    """
    if exact is None:
        return None
    try:
        achieved = exact.to_float()
    except OverflowError:
        return None
    if target_form != own:
        try:
            if known is not None:  # inverted in the target's whitened frame: no second normalization
                return known.inverse(achieved, own)
            achieved = (stiffness_from_compliance(achieved) if own == "compliance"
                        else compliance_from_stiffness(achieved))
        except (ValueError, CsynthError):
            return None
    return achieved


def own_form(kind, target, target_form):
    """The target in the mechanism's own form (compliance for serial, stiffness for parallel),
    converted by :mod:`frames` when written in the other.

    Parameters
    ----------
    kind : duality.ElementKind
    target : array_like, shape (3, 3)
    target_form : {"compliance", "stiffness"}

    Returns
    -------
    ndarray, shape (3, 3)

    Examples
    --------
    >>> from compliance_synth.behaviour.duality import SERIAL, PARALLEL
    >>> own_form(PARALLEL, np.diag([2.0, 4.0, 0.5]), "compliance").round(12).tolist()
    [[0.5, 0.0, 0.0], [0.0, 0.25, 0.0], [0.0, 0.0, 2.0]]
    """
    target = np.asarray(target, float)
    if target_form == kind.form:
        return target
    return _FROM_OTHER[kind.form](target)


_FROM_OTHER = {"compliance": compliance_from_stiffness, "stiffness": stiffness_from_compliance}


def _whitened_unit(E, B):
    """Elements mapped to the whitened frame (``B e``) and scaled to norm 1, without overflow.

    Returns ``(U, r, k)`` with ``B e_i = r_i 2^k_i U_i``: a value ``v`` on the element as written
    is ``v r² 4^k`` on ``U_i`` (Eq. 8 / Eq. 10 are quadratic in the element).
    """
    E = np.asarray(E, float)
    _, k = np.frexp(np.max(np.abs(E), axis=-1))
    Ew = matvec(B, np.ldexp(E, -k[:, None]))
    r = norm(Ew)
    return Ew / r[:, None], r, k


@dataclass(frozen=True)
class WhitenedFrame:
    """One verification problem in the whitened frame, the target normalized once.

    Attributes
    ----------
    M : ndarray (3, 3)
        The target in the mechanism's own form.
    n : frames.Normalization
        Its normalization (centre, ℓ, κ, whitening maps).
    B : ndarray (3, 3)
        The element map of the whitened frame (``kind.element_map(n)``).
    M_w : ndarray (3, 3)
        ``n.whitened`` (formed at the centre) divided by ``scale``: trace 1.
    scale : float
        ``tr n.whitened``.
    L : ndarray (3, 3)
        Cholesky factor of ``M_w``.
    Uw : ndarray (n, 3)
        Whitened elements of norm 1 (``B e_i = r_i 2^k_i Uw_i``).
    r, k : ndarray (n,)
        Their norms and binary exponents.
    Ul : ndarray (n, 3)
        ``L⁻¹ Uw_i``: the elements of the problem whose target is the identity.
    col : ndarray (n,)
        ``|L⁻¹ Uw_i|²`` (a value's leverage is its value on ``Uw`` times this).
    Phi : ndarray (6, n)
        Eq. 8 / Eq. 10 on ``Ul`` as a linear system (:func:`realization.design_matrix`).
    """

    M: np.ndarray
    n: Normalization
    B: np.ndarray
    M_w: np.ndarray
    scale: float
    L: np.ndarray
    Uw: np.ndarray
    r: np.ndarray
    k: np.ndarray
    Ul: np.ndarray
    col: np.ndarray
    Phi: np.ndarray

    @functools.cached_property
    def design(self):
        """``Phi / col`` ``(6, n)``: Eq. 8 / Eq. 10 on the norm-1 whitened elements (the rank, the
        minimum-norm, minimax and non-negative values are all solved on it)."""
        return self.Phi / self.col

    @functools.cached_property
    def design_svd(self):
        """:func:`jacobi.svd_jacobi` of :attr:`design`, computed once per verification."""
        return svd_jacobi(self.design)

    def to_file(self, vh):
        """Values on the norm-1 whitened elements as values on the elements as written.

        Parameters
        ----------
        vh : array_like, shape (n,)
            Values on :attr:`Uw`.

        Returns
        -------
        ndarray, shape (n,)
            ``vh · scale / r² · 2^(−2k)``; may underflow to 0 (a component numerically at infinity).

        Examples
        --------
        >>> from compliance_synth.behaviour.duality import SERIAL
        >>> C = np.array([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])
        >>> P = [[-2, -2], [-0.5, -0.5], [1, -0.5], [1, -52 / 17], [2, -2]]
        >>> frame = whitened_frame(SERIAL, C, "compliance", written_elements("serial", P))
        >>> v = np.array([0.1, 0.2, 0.3, 0.4, 0.5])
        >>> frame.Phi.shape, bool(np.allclose(frame.to_file(frame.to_unit(v)), v, rtol=1e-15))
        ((6, 5), True)
        """
        with np.errstate(all="ignore"):
            return np.ldexp(np.asarray(vh, float) * self.scale / self.r ** 2, -2 * self.k)

    def to_unit(self, v):
        """Values as written as values on the norm-1 whitened elements (the inverse of :meth:`to_file`).

        Parameters
        ----------
        v : array_like, shape (n,)
            Values on the elements as written.

        Returns
        -------
        ndarray, shape (n,)
            May overflow to ±inf (a large value on a component 1e300 away).
        """
        with np.errstate(all="ignore"):
            return np.ldexp(np.asarray(v, float) * self.r ** 2 / self.scale, 2 * self.k)


def whitened_frame(kind, target, target_form, E, given=None):
    """The :class:`WhitenedFrame` of a target and the unit elements ``E`` ``(n, 3)``.

    Parameters
    ----------
    kind : duality.ElementKind
    target : array_like, shape (3, 3)
        In ``target_form``.
    target_form : {"compliance", "stiffness"}
    E : array_like, shape (n, 3)
        Unit elements as written (:func:`written_elements`).

    given : compliance_synth.behaviour.target.Target, optional
        The target validated and normalized once: its normalization is used (nothing is
        normalized again; ``target`` and ``target_form`` are then its own).

    Returns
    -------
    WhitenedFrame
    """
    if given is not None:  # a Target: validated and normalized once already (compliance_synth.behaviour.target)
        M, n = given.matrix_in(kind.form), given.normalization_in(kind.form)
    else:
        M = own_form(kind, target, target_form)
        n = normalization(M, kind.form)
    B = kind.element_map(n)
    M_w = n.whitened  # B M Bᵀ, formed at the centre (frames.normalization)
    scale = float(np.trace(M_w))
    M_w = M_w / scale
    L = cholesky3(M_w)
    Uw, r, k = _whitened_unit(E, B)
    Ul = solve_lower3(L, Uw)  # L⁻¹ ê_i: the target becomes the identity
    col = np.sum(Ul * Ul, axis=-1)  # |L⁻¹ ê_i|²
    return WhitenedFrame(M=M, n=n, B=B, M_w=M_w, scale=scale, L=L, Uw=Uw, r=r, k=k, Ul=Ul, col=col,
                         Phi=design_matrix(Ul))


def refit_values(kind, target, written, types=None):
    """Values for a geometry (``--refit``), on the elements as written; same bits on every CPU.

    The non-negative least-squares values in the whitened frame
    (:func:`~compliance_synth.behaviour.realization.nonnegative_values`: the report's ``computed`` for n ≠ 5 and, where
    the geometry realizes the target with positive values, the realizing ones for any n).

    Parameters
    ----------
    kind : duality.ElementKind
    target : compliance_synth.behaviour.target.Target
        The target, validated and normalized once.
    written : array_like, shape (n, 2) or (n, 4)
        The geometry as written (:func:`written_elements`).
    types : sequence of str, optional
        As for :func:`written_elements` (None: every row revolute / line).

    Returns
    -------
    ndarray, shape (n,)
        Compliances (serial) or stiffnesses (parallel), non-negative.

    Examples
    --------
    >>> from compliance_synth.behaviour.duality import SERIAL
    >>> from compliance_synth.behaviour.target import target_of
    >>> C = np.array([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])
    >>> P = [[-2, -2], [-0.5, -0.5], [1, -0.5], [1, -52 / 17], [2, -2]]
    >>> refit_values(SERIAL, target_of(C, "compliance"), P).round(6).tolist()
    [0.002222, 0.008889, 0.166743, 0.022146, 0.08]
    """
    E = written_elements(kind.mechanism, written, types)
    frame = whitened_frame(kind, target.as_given, target.form, E, target)
    with np.errstate(all="ignore"):
        unit = nonnegative_values(frame.Ul)  # on Ul: the columns frame.design, the values / frame.col
    return frame.to_file(unit) + 0.0
