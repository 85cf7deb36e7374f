"""The equality of Proposition 1/2 made quantitative: Eq. 25/26 pairings, ε_min, and the values
the geometry implies (minimax or minimum-norm least squares).

For a fixed geometry the matrices the five elements can realize are the span ``V`` of the
``e_i e_iᵀ``.  The two sides of Eq. 20/23 for an element r differ by a linear functional
``⟨G, M⟩`` vanishing on V; with ``M = L Lᵀ`` and ``W = Lᵀ G L``, ``ε_min = |lhs − rhs| / ‖W‖_*``
(nuclear norm) is the whitened spectral distance from M to V (see :mod:`compliance_synth.verification`).

The linear algebra here (rank, minimum-norm and minimax values, the normal of the realizable set)
is portable like the engine's (README, "Same bits on every machine"): singular values by one-sided
Jacobi, the symmetric 3×3 eigen-decomposition by cyclic Jacobi and products in a fixed order
(:mod:`compliance_synth.numerics.linalg3`), so ``verify``'s report is the same bits on every CPU too.
"""
from __future__ import annotations


import numpy as np

from compliance_synth.behaviour.realization import PAIRINGS, pairing_terms, sym_unvec, sym_vec, whitened_deviation
from compliance_synth.numerics.jacobi import eigh3, lstsq_min_norm, numerical_rank, svd_jacobi
from compliance_synth.numerics.linalg3 import lstsq_columns, matmul, nonnegative_least_squares, norm
from compliance_synth.tolerances import INCIDENCE_TOL, SCALE_FLOOR, ZERO_LEVERAGE

__all__ = ["pairings", "rank", "equality", "finish_equality", "computed_values", "general_equality"]


def pairings(M, U):
    """Every Eq. 25/26 ratio for norm-1 elements with its incidence.

    Parameters
    ----------
    M : ndarray, shape (3, 3)
        The (whitened) target.
    U : ndarray, shape (5, 3)
        Norm-1 elements (:func:`realization.pairing_terms`).

    Returns
    -------
    values : ndarray (5, 3)
        The ratios ``f_ijᵀ M f_pq / ((f_ijᵀ e_r)(f_pqᵀ e_r))``.
    incidence : ndarray (5, 3)
        The smaller of ``|f̂_ijᵀ ê_r|`` and ``|f̂_pqᵀ ê_r|`` (unit vectors): at most the incidence
        tolerance where the ratio is 0/0 or x/0 (element r lies on a co-element).
    usable : ndarray of bool (5, 3)
        Incidence above :data:`tolerances.INCIDENCE_TOL` and a finite ratio.
    terms : tuple
        ``(f_a, f_b, d_a, d_b)``: the co-elements (5, 3, 3) and their products with e_r (5, 3).
    """
    values, f_a, f_b, d_a, d_b = pairing_terms(M, U)
    with np.errstate(all="ignore"):
        inc = np.minimum(np.abs(d_a) / norm(f_a),
                         np.abs(d_b) / norm(f_b))
    inc = np.nan_to_num(inc)
    usable = (inc > INCIDENCE_TOL) & np.isfinite(values)
    return values, inc, usable, (f_a, f_b, d_a, d_b)


def _pairing_functional(f_a, f_b, d_a, d_b):
    """``G`` with ``⟨G, M⟩ = f_aᵀ M f_b / (d_a d_b)`` (one side of Eq. 20/23 as a linear map of M)."""
    return (np.outer(f_a, f_b) + np.outer(f_b, f_a)) / (2.0 * d_a * d_b)


def _numerical_rank(A, svd=None):
    """Rank of the scaled design matrix, relative to its largest singular value (``svd``: its
    :func:`jacobi.svd_jacobi`, if already computed)."""
    return int(numerical_rank(A, INCIDENCE_TOL, svd=svd))


def _minimum_norm_values(frame):
    """The minimum-norm least-squares values on the norm-1 whitened elements (values not determined)."""
    return lstsq_min_norm(frame.design, sym_vec(np.eye(3)), rcond=INCIDENCE_TOL, svd=frame.design_svd) / frame.col


def _spectral_norm(S):
    """``‖S‖₂`` of a symmetric matrix, in double, from its Jacobi eigenvalues (:func:`jacobi.eigh3`:
    to working accuracy also where the extreme eigenvalue is repeated, as at the minimax values,
    whose deviation has eigenvalues ±ε_min — a root that Laguerre's iteration finds only to √u)."""
    return float(np.max(np.abs(eigh3(S)[0])))


def _minimax_values(frame, W, W_eig):
    """Values on the norm-1 whitened elements reaching ``ε_min = |tr W| / ‖W‖_*``: the target
    (the identity after whitening) plus ``Δ = −tr(W) sign(W) / ‖W‖_*``, the smallest spectral
    change that satisfies ``⟨W, ·⟩ = 0``, decomposed exactly on Eq. 8 / Eq. 10 (``W_eig``: the
    eigen-decomposition of W's symmetric part, from :func:`equality`)."""
    lam, Q = W_eig
    nuclear = float(np.sum(np.abs(lam)))
    delta = -(np.trace(W) / nuclear) * matmul(Q * np.where(lam >= 0, 1.0, -1.0), Q.T)
    rhs = sym_vec(np.eye(3) + delta)
    return lstsq_min_norm(frame.design, rhs, svd=frame.design_svd) / frame.col


def rank(frame):
    """Numerical rank of Eq. 8 / Eq. 10 at this geometry (5: the values are determined).

    Parameters
    ----------
    frame : frame.WhitenedFrame

    Returns
    -------
    int
    """
    return _numerical_rank(frame.design, frame.design_svd)


def _degenerate_pairings(names, usable):
    """The Eq. 25/26 pairings that are 0/0 (not usable), named."""
    return [{"element": names[rr], "pairing": [names[i] + names[j], names[p] + names[q]]}
            for rr in range(5) for kk, (i, j, p, q) in enumerate(PAIRINGS[rr])
            if not usable[rr, kk]]


def _best_pair(inc, usable):
    """``(r, a, b)``: the element and two usable pairings whose worse incidence is largest
    (element 5, the paper's, first on ties), or None."""
    choice, score = None, 0.0
    for rr in (4, 0, 1, 2, 3):
        for a, b in ((0, 1), (0, 2), (1, 2)):
            if usable[rr, a] and usable[rr, b] and min(inc[rr, a], inc[rr, b]) > score:
                choice, score = (rr, a, b), min(inc[rr, a], inc[rr, b])
    return choice


def _equality(kind, names, pv, inc, usable, f_a, f_b, d_a, d_b, L, Phi, col, determined):
    """Eq. 20/23 from the two best-conditioned usable pairings of one element (:func:`_best_pair`).

    ``error`` is ε_min, ``tolerance`` the relative mismatch of the two sides that ε ≤ τ allows
    (here ``‖W‖_* / max|side|``, times τ in :func:`finish_equality`), ``holds`` is decided there.
    Without two usable pairings anywhere the normal of Eq. 8 / Eq. 10 is taken from the linear
    system itself (its left null vector) and lhs/rhs are null.
    """
    choice = _best_pair(inc, usable)
    out = {"lhs": None, "rhs": None, "relative_difference": None, "holds": False, "element": None,
           "pairings": None, "error": None, "tolerance": None, "nuclear": None,
           "degenerate_pairings": _degenerate_pairings(names, usable), "W": None, "W_eig": None}
    if not determined:
        return out
    if choice is not None:
        rr, a, b = choice
        G = (_pairing_functional(f_a[rr, a], f_b[rr, a], d_a[rr, a], d_b[rr, a])
             - _pairing_functional(f_a[rr, b], f_b[rr, b], d_a[rr, b], d_b[rr, b]))
        W = matmul(matmul(L.T, G), L)
        lhs, rhs = float(pv[rr, a]), float(pv[rr, b])
        diff = abs(lhs - rhs)
        pairs = [[names[x] + names[y] for x, y in (PAIRINGS[rr, c][:2], PAIRINGS[rr, c][2:])] for c in (a, b)]
        out.update(lhs=lhs, rhs=rhs, element=names[rr], pairings=pairs)
    else:  # the normal of the realizable set from the linear system (its left null vector)
        _, _, V = svd_jacobi((Phi / col).T)  # V's last column: the null vector of (Φ/col)ᵀ
        W = sym_unvec(V[:, 5])
        diff = abs(float(np.trace(W)))
    out["W_eig"] = eigh3(0.5 * (W + W.T))  # the nuclear norm here, the minimax values later
    nuclear = float(np.sum(np.abs(out["W_eig"][0])))
    out["W"] = W
    out["nuclear"] = nuclear
    out["error"] = float(diff / nuclear)
    if out["lhs"] is not None:
        big = max(abs(out["lhs"]), abs(out["rhs"]), SCALE_FLOOR)
        out["relative_difference"] = float(diff / big)
        out["tolerance"] = float(nuclear / big)  # times τ: see finish_equality
    return out


def equality(kind, names, frame, pairing, determined):
    """The equality block (before τ) of a geometry.

    Parameters
    ----------
    kind : duality.ElementKind
    names : list of str, length 5
    frame : frame.WhitenedFrame
    pairing : tuple
        :func:`pairings` of ``(frame.M_w, frame.Uw)``.
    determined : bool
        Eq. 8 / Eq. 10 has rank 5.

    Returns
    -------
    dict
        ``lhs``, ``rhs``, ``relative_difference``, ``holds``, ``element``, ``pairings``,
        ``error`` (ε_min), ``tolerance`` (relative, per unit τ), ``nuclear``,
        ``degenerate_pairings`` and ``W`` (the whitened normal, or None).
    """
    pv, inc, usable, (f_a, f_b, d_a, d_b) = pairing
    return _equality(kind, names, pv, inc, usable, f_a, f_b, d_a, d_b, frame.L, frame.Phi, frame.col,
                     determined)


def finish_equality(equality, tau):
    """τ-dependent parts of the equality: ``holds`` ⟺ ε_min ≤ τ ⟺ relative_difference ≤ tolerance.

    Parameters
    ----------
    equality : dict
        From :func:`equality` (without ``W``); changed in place.
    tau : float

    Returns
    -------
    dict
        ``equality`` with ``holds`` set, ``tolerance`` times τ and ``nuclear`` removed.

    Examples
    --------
    >>> finish_equality({"error": 2e-9, "tolerance": 4.0, "holds": False, "nuclear": 1.0}, 0.5e-9)
    {'error': 2e-09, 'tolerance': 2e-09, 'holds': False}
    """
    if equality["error"] is not None:
        equality["holds"] = bool(equality["error"] <= tau)
    if equality["tolerance"] is not None:
        equality["tolerance"] = float(equality["tolerance"] * tau)
    equality.pop("nuclear", None)
    return equality


def computed_values(frame, eq):
    """The values the geometry implies: those reaching ε_min (:func:`_minimax_values`), or the
    minimum-norm least-squares ones where the values are not determined.

    Parameters
    ----------
    frame : frame.WhitenedFrame
    eq : dict
        From :func:`equality`; where ``W`` is None its ``error`` is set here to the ε of the
        least-squares values in double (``‖Σ v̂ ûûᵀ − I‖₂``).

    Returns
    -------
    computed_unit : ndarray (5,)
        On the norm-1 whitened elements; a value whose leverage is below
        :data:`tolerances.ZERO_LEVERAGE` is 0.
    computed : ndarray (5,)
        The same values on the elements as written (no −0).
    """
    with np.errstate(all="ignore"):
        if eq["W"] is not None:
            computed_unit = _minimax_values(frame, eq["W"], eq["W_eig"])
        else:  # values not determined: the minimum-norm least-squares values
            computed_unit = _minimum_norm_values(frame)
        # a computed value whose leverage is rounding noise is a zero value (no −1e-17 "negatives")
        computed_unit = np.where(np.abs(computed_unit * frame.col) <= ZERO_LEVERAGE, 0.0, computed_unit)
        computed = frame.to_file(computed_unit) + 0.0  # + 0.0: no −0
        if eq["W"] is None:
            eq["error"] = _spectral_norm(whitened_deviation(frame.Ul, computed_unit))
    return computed_unit, computed


def general_equality(frame, determined):
    """The equality block and the values the geometry implies for ``n ≠ 5`` components.

    Where no Eq. 25/26 pairings exist (they are the paper's, for five): ε_min as the ε of the
    least-squares values (unconstrained: does any set of values realize the target at this
    geometry?), and as the implied values the non-negative least-squares ones
    (:func:`~compliance_synth.numerics.linalg3.nonnegative_least_squares`).

    Parameters
    ----------
    frame : frame.WhitenedFrame
        Of the written geometry, ``n`` components.
    determined : bool
        Eq. 8 / Eq. 10 has full column rank ``n``: the least-squares values are unique (else the
        minimum-norm ones are taken).

    Returns
    -------
    equality : dict
        The block of :func:`equality` with ``error`` (ε_min) set, ``holds`` False and the
        pairing fields None (:func:`finish_equality` judges it against τ).
    computed_unit : ndarray, shape (n,)
        The non-negative least-squares values on the norm-1 whitened elements, as
        :func:`computed_values`.
    computed : ndarray, shape (n,)
        The same values on the elements as written (no −0).
    """
    rhs = sym_vec(np.eye(3))
    A = frame.design
    with np.errstate(all="ignore"):
        if determined:
            free = lstsq_columns(A, rhs) / frame.col
        else:
            free = _minimum_norm_values(frame)
        error = _spectral_norm(whitened_deviation(frame.Ul, free))
        computed_unit = nonnegative_least_squares(A, rhs) / frame.col
        computed_unit = np.where(np.abs(computed_unit * frame.col) <= ZERO_LEVERAGE, 0.0, computed_unit)
        computed = frame.to_file(computed_unit) + 0.0
    eq = {"lhs": None, "rhs": None, "relative_difference": None, "holds": False, "element": None,
          "pairings": None, "error": float(error), "tolerance": None, "nuclear": None,
          "degenerate_pairings": [], "W": None, "W_eig": None}
    return eq, computed_unit, computed
