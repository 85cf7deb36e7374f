"""The centre of an elastic behaviour, its characteristic length, κ and the whitened frame.

A behaviour is given either as a compliance ``C`` (acting on wrenches) or as a stiffness
``K = C⁻¹`` (acting on twists), both ``(..., 3, 3)``.  For ``C = [[A, b], [bᵀ, c33]]`` the
compliance centre is ``r_c = S b / c33`` (Eq. 54); in the centre frame ``C`` is
``diag(D, c_φ)`` (Eq. 27) with ``D = A − b bᵀ / c33`` and ``c_φ = c33``.  For
``K = [[D_K, v], [vᵀ, k33]]`` the stiffness centre is ``r_c = −S D_K⁻¹ v`` (Eq. 60), the same
point, and by block inversion ``D = D_K⁻¹``, ``c_φ = 1 / (k33 − vᵀ D_K⁻¹ v)``.  Only 2×2
blocks are ever inverted: a raw 3×3 matrix is never inverted before it is normalized.  The whitened
target is formed from the behaviour at the centre, not as ``A M Aᵀ`` (whose terms cancel when the
centre is far from the origin), and for a compliance the sum that cancels the same way,
``D = A − b bᵀ / c33``, is compensated (``compensated``): D and the whitened target are then as
accurate wherever the centre is, and a translated compliance gives the same whitened problem.

Definitions (docs/definitions.md): characteristic length ``ℓ = sqrt(tr D / c_φ)``; intrinsic condition
number ``κ = λ_max(D) / λ_min(D)``; the *whitened frame* is the affine map of the plane taking the
centre to the origin and ``D`` to ``(c_φ/2)·I`` (so ``ℓ = 1`` there).  On twists this map is

    A = [[H, H τ], [0, 0, 1]],   H = sqrt(c_φ/2) · D^(-1/2),   τ = (−y_c, x_c),

points map by ``A`` and lines by ``A⁻ᵀ`` (both keep incidences, so Eq. 8 / Eq. 10 keep their
values up to the change of scale of each element).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from compliance_synth.errors import guarded
from compliance_synth.numerics.compensated import two_product
from compliance_synth.numerics.linalg3 import congruence, matmul, spd_inverse3
from compliance_synth.tolerances import ORDINARY_RANGE

__all__ = [
    "Normalization",
    "normalization",
    "compliance_from_stiffness",
    "stiffness_from_compliance",
    "inverse_in_frame",
    "eigvalsh2",
]

_FORMS = ("compliance", "stiffness")


def _sqrtm2(X):
    """Symmetric square root of SPD 2×2 matrices ``(..., 2, 2)`` in closed form."""
    a, b, d = X[..., 0, 0], X[..., 0, 1], X[..., 1, 1]
    s = np.sqrt(np.maximum(a * d - b * b, 0.0))
    t = np.sqrt(a + d + 2.0 * s)
    out = np.empty_like(X)
    out[..., 0, 0] = (a + s) / t
    out[..., 1, 1] = (d + s) / t
    out[..., 0, 1] = out[..., 1, 0] = b / t
    return out


def _inv2(X):
    """Inverse of 2×2 matrices ``(..., 2, 2)``."""
    a, b, c, d = X[..., 0, 0], X[..., 0, 1], X[..., 1, 0], X[..., 1, 1]
    det = a * d - b * c
    out = np.empty_like(X)
    out[..., 0, 0], out[..., 1, 1] = d / det, a / det
    out[..., 0, 1], out[..., 1, 0] = -b / det, -c / det
    return out


def eigvalsh2(X):
    """Eigenvalues (λ_min, λ_max) of symmetric 2×2 matrices, λ_min from the determinant."""
    a, b, d = X[..., 0, 0], X[..., 0, 1], X[..., 1, 1]
    half = 0.5 * (a + d)
    rad = np.hypot(0.5 * (a - d), b)
    lmax = half + rad
    with np.errstate(divide="ignore", invalid="ignore"):
        lmin = np.where(lmax > 0, (a * d - b * b) / lmax, half - rad)
    return lmin, lmax


@dataclass(frozen=True)
class Normalization:
    """Centre-frame quantities of a behaviour (all with the behaviour's leading shape).

    Attributes
    ----------
    centre : (..., 2)  compliance / stiffness centre (Eqs. 54, 60), length units
    D : (..., 2, 2)    translational block of C in the centre frame (Eq. 27), length²·compliance
    c_phi : (...)      principal rotational compliance (Eq. 27), rad/(N·length)
    ell : (...)        characteristic length sqrt(tr D / c_φ)
    kappa : (...)      intrinsic condition number λ_max(D)/λ_min(D)
    lambda_min : (...) λ_min(D) (≤ 0 when the matrix is not positive definite)
    twist_map : (..., 3, 3)   A, the whitening map on twists (points)
    twist_map_inv : (..., 3, 3)  A⁻¹
    whitened : (..., 3, 3)  the target in the whitened frame, in its own form (A C Aᵀ or A⁻ᵀ K A⁻¹,
                            ≈ diag(c_φ/2, c_φ/2, c_φ) or its inverse), computed from the behaviour
                            at the centre: accurate wherever the centre is
    """

    centre: np.ndarray
    D: np.ndarray
    c_phi: np.ndarray
    ell: np.ndarray
    kappa: np.ndarray
    lambda_min: np.ndarray
    twist_map: np.ndarray
    twist_map_inv: np.ndarray
    whitened: np.ndarray

    @property
    def wrench_map(self):
        """A⁻ᵀ: the whitening map on wrenches (lines)."""
        return np.swapaxes(self.twist_map_inv, -1, -2)

    @property
    def wrench_map_inv(self):
        """Aᵀ: from whitened wrenches back to the given frame."""
        return np.swapaxes(self.twist_map, -1, -2)

    def take(self, idx):
        """The normalization of the elements ``idx`` of a stack.

        Parameters
        ----------
        idx : int, slice or array_like of int
            Index into the stack's leading axis, applied to every field.

        Returns
        -------
        Normalization
            Of shape ``()`` for an integer, ``(k,)`` for ``k`` indices.

        Examples
        --------
        >>> n = normalization(np.stack([np.diag([2.0, 1.0, 0.5])] * 3), "compliance")
        >>> np.shape(n.take(0).c_phi), n.take([0, 2]).c_phi.shape
        ((), (2,))
        """
        return Normalization(*(getattr(self, f)[idx] for f in self.__dataclass_fields__))


def _prescale_exponents(M):
    """Exponents ``(e_a, e_q)`` of the exact change of units ``M' = a P M P``, ``a = 2^e_a``,
    ``P = diag(1, 1, 2^e_q)``, that brings the translational and rotational diagonal entries
    near 1.  Powers of two keep every entry exact (barring underflow of entries some 10^300
    below the diagonal), and the scaled matrix is the same behaviour in other length and value
    units (docs/conventions.md, "Units of each entry"), so no square or product of entries leaves the float range."""
    # frexp gives exponent 0 for 0, ±inf and NaN (no scaling of a matrix that is refused anyway);
    # the floor of the half exponent difference moves by exactly s for a change of units by 2^s,
    # so the prescaled matrix does not depend on such a change at all.
    _, et = np.frexp(np.maximum(np.abs(M[..., 0, 0]), np.abs(M[..., 1, 1])))
    _, ec = np.frexp(np.abs(M[..., 2, 2]))
    et, ec = et.astype(np.int64), ec.astype(np.int64)
    return -et, (et - ec) >> 1


def ordinary(M) -> bool:
    """Every entry within 1e100 and every diagonal entry at least 1e-100 in magnitude
    (:data:`~compliance_synth.tolerances.ORDINARY_RANGE`): products of two entries (and of their
    square roots) stay well inside the float range."""
    with np.errstate(invalid="ignore"):
        diag = np.abs(np.diagonal(M, axis1=-2, axis2=-1))
        return bool(np.all(np.abs(M) <= ORDINARY_RANGE[1]) and np.all(diag >= ORDINARY_RANGE[0]))


def prescaled(M):
    """``(a P M P, e_a, e_q)``: the exact change of units of :func:`_prescale_exponents`."""
    e_a, e_q = _prescale_exponents(M)
    E = np.zeros(M.shape, dtype=np.int64) + e_a[..., None, None]
    E[..., 2, :2] += e_q[..., None]
    E[..., :2, 2] += e_q[..., None]
    E[..., 2, 2] += 2 * e_q
    return np.ldexp(M, E), e_a, e_q


def normalization(M, form: str) -> Normalization:
    """Centre, D, c_φ, ℓ, κ and the whitened frame of ``M`` given as ``form``.

    Every matrix is first brought to units where its diagonal is near 1 by an exact power-of-two
    change of units (:func:`_prescale_exponents`) and the results are mapped back exactly, so
    behaviours whose entries span the whole float range (lengths in units of 10^±150) are as
    accurate as any other, and a change of the given units by powers of two changes nothing but
    those exponents: the synthesis of ``α·S C S`` (``S = diag(s, s, 1)``, ``α``, ``s`` powers of
    two) is that of ``C`` with positions ×s and values ×α, bit for bit (docs/conventions.md, "Units of each entry").

    Parameters
    ----------
    M : array_like, shape (..., 3, 3)
        Symmetric compliance (``form="compliance"``) or stiffness (``form="stiffness"``).
    form : {"compliance", "stiffness"}

    Returns
    -------
    Normalization
        Of leading shape ``(...)``, in the given units.

    Raises
    ------
    ValueError
        An unknown ``form``.

    >>> n = normalization([[6, -4, 2], [-4, 12, 10], [2, 10, 18]], "stiffness")
    >>> [round(float(v), 12) for v in n.centre]
    [1.214285714286, -1.142857142857]
    """
    if form not in _FORMS:
        raise ValueError(f"form must be one of {_FORMS}, got {form!r}")
    M = np.asarray(M, dtype=float)
    M_scaled, e_a, e_q = prescaled(M)
    n = _normalization_unit_scale(M_scaled, form)
    # back to the given units: compliance C = P⁻¹C'P⁻¹/a, points x = q·x';
    # stiffness K = P⁻¹K'P⁻¹/a, points x = x'/q (q = 2^e_q, a = 2^e_a)
    sign = _FORM[form].sign
    eq = sign * e_q
    ea = -sign * e_a
    A = n.twist_map.copy()
    with np.errstate(over="ignore", under="ignore"):  # beyond the range: refused by the caller's checks
        return _scaled_back(n, A, eq, ea, e_a, e_q)


def _scaled_back(n, A, eq, ea, e_a, e_q):
    """:func:`normalization`'s results in the given units (exact powers of two; a behaviour whose
    entries leave the float range over- or underflows here and is refused by target.assess_behaviours)."""
    A[..., :, :2] = np.ldexp(A[..., :, :2], -eq[..., None, None])
    A_inv = n.twist_map_inv.copy()
    A_inv[..., :2, :] = np.ldexp(A_inv[..., :2, :], eq[..., None, None])
    return Normalization(
        centre=np.ldexp(n.centre, eq[..., None]),
        D=np.ldexp(n.D, ea[..., None, None]),
        c_phi=np.ldexp(n.c_phi, ea - 2 * eq),
        ell=np.ldexp(n.ell, eq),
        kappa=n.kappa,
        lambda_min=np.ldexp(n.lambda_min, ea),
        twist_map=A,
        twist_map_inv=A_inv,
        whitened=np.ldexp(n.whitened, (-(e_a + 2 * e_q))[..., None, None]),
    )


def _normalization_unit_scale(M, form: str) -> Normalization:
    """:func:`normalization` of a matrix whose entries' products stay in the float range."""
    top = M[..., :2, :2]
    col = M[..., :2, 2]
    corner = M[..., 2, 2]
    with np.errstate(all="ignore"):
        c_phi, tau, D, root_D, inv_root_D, (T, t, k) = _FORM[form].at_centre(top, col, corner)
        centre = np.stack([tau[..., 1], -tau[..., 0]], axis=-1)
        lmin, lmax = eigvalsh2(D)
        kappa = lmax / lmin
        ell = np.sqrt((D[..., 0, 0] + D[..., 1, 1]) / c_phi)
        scale = np.sqrt(c_phi / 2.0)
        H = scale[..., None, None] * inv_root_D
        H_inv = root_D / scale[..., None, None]
        A = np.zeros(M.shape)
        A[..., :2, :2] = H
        A[..., :2, 2] = np.einsum("...ij,...j->...i", H, tau)
        A[..., 2, 2] = 1.0
        A_inv = np.zeros(M.shape)
        A_inv[..., :2, :2] = H_inv
        A_inv[..., :2, 2] = -tau
        A_inv[..., 2, 2] = 1.0
        # The whitened target from the behaviour at the centre (not A M Aᵀ, whose terms cancel):
        # compliance A C Aᵀ = [[H Y Hᵀ, H z], [·, c33]], stiffness A⁻ᵀ K A⁻¹ = [[H⁻¹ D_K H⁻¹, H⁻¹ r],
        # [·, k']] (H, H⁻¹ symmetric).
        P = H_inv if _FORM[form].by_inverse else H
        W = np.zeros(M.shape)
        W[..., :2, :2] = matmul(matmul(P, T), P)
        W[..., :2, 2] = W[..., 2, :2] = np.einsum("...ij,...j->...i", P, t)
        W[..., 2, 2] = k
        W = symmetric_part(W)
    return Normalization(centre, D, c_phi, ell, kappa, lmin, A, A_inv, W)


def _compliance_at_centre(top, col, corner):
    """A compliance ``[[A, b], [bᵀ, c33]]`` ``(..., 3, 3)`` in blocks at its centre: ``c_φ``, ``τ``
    ``(..., 2)`` (``(−y_c, x_c)`` of the centre ``S b / c33``, Eq. 54), ``D``, ``D^(1/2)``,
    ``D^(-1/2)`` and the blocks ``(Y, z, c33)`` of the behaviour moved to the centre."""
    c_phi = corner
    tau = -col / corner[..., None]  # (−y_c, x_c) of the centre S b / c33 (Eq. 54)
    D, z = _at_centre(top, col, corner, tau)
    Y = D + z[..., :, None] * z[..., None, :] / corner[..., None, None]
    root_D = _sqrtm2(D)
    inv_root_D = _inv2(root_D)
    return c_phi, tau, D, root_D, inv_root_D, (Y, z, corner)


def _stiffness_at_centre(top, col, corner):
    """A stiffness ``[[D_K, v], [vᵀ, k33]]`` in blocks at its centre, as :func:`_compliance_at_centre`
    (``τ = D_K⁻¹ v``, Eq. 60; ``D = D_K⁻¹``; the blocks ``(D_K, r, k')``)."""
    DK_inv = _inv2(top)
    tau = np.einsum("...ij,...j->...i", DK_inv, col)  # D_K⁻¹ v = (−y_c, x_c) of −S D_K⁻¹ v (Eq. 60)
    x = tau
    # The behaviour moved to that centre: K' = [[D_K, r], [rᵀ, k']] with r = v − D_K x
    # (zero but for the rounding of x) and the Schur complement k33 − vᵀ D_K⁻¹ v as the
    # minimum of the quadratic k' = k33 − 2vᵀx + xᵀ D_K x: stationary in x, so the error of
    # the solve (κ·u relative, large when the centre is far from the origin) enters only
    # to second order.  (Not compensated as the compliance form is: for a stiffness that
    # also needs a refined solve, some 60 more numpy operations a spec; README, limits.)
    r = col - np.einsum("...ij,...j->...i", top, x)
    schur = (corner - np.einsum("...i,...i->...", col, x)) - np.einsum("...i,...i->...", x, r)
    c_phi = 1.0 / schur
    D = DK_inv
    inv_root_D = _sqrtm2(top)
    root_D = _inv2(inv_root_D)
    return c_phi, tau, D, root_D, inv_root_D, (top, r, schur)


@dataclass(frozen=True)
class _Form:
    """What differs between a behaviour given as a compliance and as a stiffness, for this module.

    (``duality.FORMS`` composes the kinds from the point/line geometries, which need this module's
    :class:`Normalization`: so the forms' numerics are a table here, keyed by the form's name.)

    Attributes
    ----------
    sign : points scale by ``q^sign`` when the matrix is prescaled by ``q`` (1 for C, −1 for K)
    at_centre : the behaviour in blocks at its centre (:func:`_compliance_at_centre`)
    by_inverse : whether the whitened target's 2×2 block is formed with ``H⁻¹`` (K) or ``H`` (C)
    whitening, back : the :class:`Normalization` maps that whiten the matrix (``A`` for C, ``A⁻ᵀ``
        for K) and that take its whitened inverse back (``Aᵀ``, ``A⁻¹``)
    """

    sign: int
    at_centre: object
    by_inverse: bool
    whitening: str
    back: str


_FORM = {"compliance": _Form(1, _compliance_at_centre, False, "twist_map", "wrench_map_inv"),
         "stiffness": _Form(-1, _stiffness_at_centre, True, "wrench_map", "twist_map_inv")}


def inverse_in_frame(n: Normalization, X, form: str):
    """``X⁻¹`` for behaviours ``X`` ``(..., 3, 3)`` given as ``form``, inverted in the whitened frame
    of ``n`` (where it is well conditioned): ``K = Aᵀ (A C Aᵀ)⁻¹ A`` or ``C = A⁻¹ (A⁻ᵀ K A⁻¹)⁻¹ A⁻ᵀ``.

    Parameters
    ----------
    n : Normalization
        Of ``X`` or of a behaviour near it (leading shape that of ``X``, or broadcasting to it).
    X : ndarray, shape (..., 3, 3)
    form : {"compliance", "stiffness"}
        The form ``X`` is given in; the result is in the other.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        The symmetric part of the inverse.
    """
    F = _FORM[form]
    W = spd_inverse3(congruence(getattr(n, F.whitening), X))
    return _sym(congruence(getattr(n, F.back), W))


def _at_centre(top, col, corner, tau):
    """A compliance ``[[A, b], [bᵀ, c33]]`` moved to the float centre ``τ = −b / c33``: its translational
    part ``D = A − b bᵀ / c33`` (Eq. 27) and what is left of ``b``, ``z = b + c33 τ`` (zero but for
    the rounding of τ).

    ``c33 τ = p + e`` and ``b_i τ_j = p_ij + e_ij`` exactly (``compensated.two_product``); then
    ``z = (b + p) + e``, the first sum exact (b ≈ −p, Sterbenz), and
    ``D_ij = ((A_ij + p_ij) + e_ij) − b_i z_j / c33`` (= ``A_ij − b_i b_j / c33``), whose first sum is
    exact where A and b τᵀ cancel (a centre far from the origin) and otherwise rounds to the result:
    D is accurate to its own roundoff wherever the centre is, where ``A − b bᵀ / c33`` in floats is
    accurate only to the roundoff of A.  ``D₁₀`` is ``D₀₁`` (symmetric by construction).
    """
    p, e = two_product(corner[..., None], tau)
    z = (col + p) + e
    b, c = col[..., :, None], corner[..., None, None]
    p, e = two_product(b, tau[..., None, :])
    D = ((top + p) + e) - b * z[..., None, :] / c
    D[..., 1, 0] = D[..., 0, 1]
    return D, z


def symmetric_part(X):
    """``(X + Xᵀ)/2`` over the last two axes, halving first (no overflow near the float limit).

    Parameters
    ----------
    X : ndarray, shape (..., m, m)

    Returns
    -------
    ndarray, shape (..., m, m)
    """
    return 0.5 * X + 0.5 * np.swapaxes(X, -1, -2)


_sym = symmetric_part


@guarded
def stiffness_from_compliance(C):
    """``K = C⁻¹``, inverted in the whitened frame: ``K = Aᵀ (A C Aᵀ)⁻¹ A``.

    Parameters
    ----------
    C : array_like, shape (..., 3, 3)
        Symmetric positive definite compliances.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        The stiffnesses (symmetric).

    >>> C = [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
    >>> np.round(stiffness_from_compliance(C), 10).tolist()
    [[6.0, -4.0, 2.0], [-4.0, 12.0, 10.0], [2.0, 10.0, 18.0]]
    """
    C = np.asarray(C, dtype=float)
    return inverse_in_frame(normalization(C, "compliance"), C, "compliance")


@guarded
def compliance_from_stiffness(K):
    """``C = K⁻¹``, inverted in the whitened frame: ``C = A⁻¹ (A⁻ᵀ K A⁻¹)⁻¹ A⁻ᵀ``.

    Parameters
    ----------
    K : array_like, shape (..., 3, 3)
        Symmetric positive definite stiffnesses.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        The compliances (symmetric).

    >>> K = [[6, -4, 2], [-4, 12, 10], [2, 10, 18]]
    >>> np.round(compliance_from_stiffness(K), 12).tolist()
    [[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]]
    """
    K = np.asarray(K, dtype=float)
    return inverse_in_frame(normalization(K, "stiffness"), K, "stiffness")
