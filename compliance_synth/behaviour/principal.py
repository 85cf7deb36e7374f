"""A behaviour written the way designers think: principal values at a centre, turned by an angle.

``compliance: {centre: [x, y], translational: [a, b], angle: θ, rotational: r}`` means principal
translational compliances ``a`` along the unit direction ``(cos θ, sin θ)`` (θ in degrees) and ``b``
perpendicular to it, and the rotational compliance ``r``, at the compliance centre ``(x, y)``:

    C₀ = [[R diag(a, b) Rᵀ, 0], [0, r]],   C = T C₀ Tᵀ,   T = [[1, 0, y], [0, 1, −x], [0, 0, 1]]

(the matrix that moves the centre from the origin to ``(x, y)``; docs/conventions.md).
``stiffness: {…}`` gives principal stiffnesses the same way: ``K = T⁻ᵀ K₀ T⁻¹`` with
``T⁻¹ = [[1, 0, −y], [0, 1, x], [0, 0, 1]]`` — the inverse of the compliance with the reciprocal
values, so both forms of one design describe one behaviour.

The angle is reduced exactly in degrees and its cosine and sine are a fixed polynomial evaluated in
a fixed order (:func:`cos_sin_degrees`): the same bits on every CPU, exact at multiples of 90°.
"""
from __future__ import annotations

import math

from compliance_synth.tolerances import PRINCIPAL_AXIS_SNAP

__all__ = ["cos_sin_degrees", "atan2_degrees", "compliance_from_principal", "stiffness_from_principal",
           "matrix_from_principal", "principal_form"]

# Taylor coefficients of sin and cos on |x| ≤ π/4: the terms beyond these are below 1e-19.
_SIN = (1.0, -1.0 / 6, 1.0 / 120, -1.0 / 5040, 1.0 / 362880, -1.0 / 39916800, 1.0 / 6227020800,
        -1.0 / 1307674368000, 1.0 / 355687428096000)
_COS = (1.0, -1.0 / 2, 1.0 / 24, -1.0 / 720, 1.0 / 40320, -1.0 / 3628800, 1.0 / 479001600,
        -1.0 / 87178291200, 1.0 / 20922789888000)


# tan 15° = 2 − √3: arguments above it are reduced by 30° (:func:`atan2_degrees`).
_TAN15 = 2.0 - math.sqrt(3.0)
_SQRT3 = math.sqrt(3.0)
# arctan's Taylor series on |t| ≤ tan 15°: t·Σ (−1)ᵏ t²ᵏ/(2k + 1); the terms beyond k = 14 are below 1e-18.
_ATAN = tuple((-1.0) ** k / (2 * k + 1) for k in range(15))


def _horner(coefficients, x2):
    total = 0.0
    for c in reversed(coefficients):
        total = total * x2 + c
    return total


def cos_sin_degrees(theta: float) -> tuple[float, float]:
    """``(cos θ, sin θ)`` of an angle in degrees, the same bits on every machine.

    θ is reduced exactly (``math.fmod`` by 360, then to the nearest multiple of 90: both exact in
    floating point), and the remainder, at most 45° in magnitude, goes through fixed Taylor
    polynomials in Horner form — no library trigonometry, whose last bits differ between CPUs.

    Parameters
    ----------
    theta : float
        Degrees.

    Returns
    -------
    (float, float)

    Examples
    --------
    >>> cos_sin_degrees(90.0), cos_sin_degrees(-180.0), cos_sin_degrees(720.0)
    ((0.0, 1.0), (-1.0, 0.0), (1.0, 0.0))
    >>> c, s = cos_sin_degrees(30.0)
    >>> abs(s - 0.5) < 1e-16, abs(c - 3 ** 0.5 / 2) < 2e-16
    (True, True)
    """
    r = math.fmod(float(theta), 360.0)  # exact
    quarter = int(round(r / 90.0))
    rest = r - 90.0 * quarter  # exact: r and 90·quarter are within a factor of two or rest is tiny
    x = rest * (math.pi / 180.0)
    x2 = x * x
    s, c = x * _horner(_SIN, x2), _horner(_COS, x2)
    if rest == 0.0:
        s, c = 0.0, 1.0
    for _ in range(quarter % 4):  # turn by 90° each: (c, s) -> (−s, c), exact
        c, s = -s, c
    return c + 0.0, s + 0.0  # no negative zeros


def atan2_degrees(y: float, x: float) -> float:
    """The angle of ``(x, y)`` in degrees, in (−180, 180], the same bits on every machine.

    Octant reduction (exact: absolute values and a swap), then ``atan t = 30° + atan((√3t − 1)/(√3 + t))``
    above tan 15°, then a fixed Taylor polynomial in Horner form: no library trigonometry.

    Examples
    --------
    >>> atan2_degrees(1.0, 0.0), atan2_degrees(0.0, -1.0), atan2_degrees(-1.0, 0.0), atan2_degrees(0.0, 0.0)
    (90.0, 180.0, -90.0, 0.0)
    >>> abs(atan2_degrees(1.0, 3 ** 0.5) - 30.0) < 1e-13, abs(atan2_degrees(-1.0, -1.0) + 135.0) < 1e-13
    (True, True)
    """
    x, y = float(x), float(y)
    if x == 0.0 and y == 0.0:
        return 0.0
    ax, ay = abs(x), abs(y)
    swap = ay > ax
    t = ax / ay if swap else ay / ax  # in [0, 1]
    base = 0.0
    if t > _TAN15:
        t, base = (_SQRT3 * t - 1.0) / (_SQRT3 + t), 30.0
    a = base + t * _horner(_ATAN, t * t) * (180.0 / math.pi)
    if swap:
        a = 90.0 - a
    if x < 0.0:
        a = 180.0 - a
    return (a if y >= 0.0 else -a) + 0.0


def principal_form(centre, D, c_phi, form: str) -> dict:
    """A behaviour in principal form (module docstring) from its centre frame: ``{centre, translational,
    angle, rotational}`` in ``form``'s values, the larger translational value first, ``angle`` (degrees,
    in (−90, 90]) its direction.

    ``D`` is the translational compliance block at the centre and ``c_φ`` the rotational compliance
    (Eq. 27); the stiffness form has the reciprocal values on the same directions (``K₀ = C₀⁻¹``).

    Examples
    --------
    >>> C = compliance_from_principal((1.0, 2.0), (0.5, 0.2), 30.0, 0.1)
    >>> import numpy as np
    >>> from compliance_synth.behaviour.frames import normalization
    >>> n = normalization(np.array(C), "compliance")
    >>> f = principal_form(n.centre, n.D, float(n.c_phi), "compliance")
    >>> [round(v, 12) for v in (*f["centre"], *f["translational"], f["angle"], f["rotational"])]
    [1.0, 2.0, 0.5, 0.2, 30.0, 0.1]
    >>> k = principal_form(n.centre, n.D, float(n.c_phi), "stiffness")  # 1/0.2 along 30° + 90°
    >>> round(k["translational"][0], 12), round(k["angle"], 12)
    (5.0, -60.0)
    """
    a, b, d = float(D[0][0]), 0.5 * (float(D[0][1]) + float(D[1][0])), float(D[1][1])
    mid, rad = 0.5 * (a + d), math.sqrt(0.25 * (a - d) * (a - d) + b * b)
    big, small = mid + rad, mid - rad
    if abs(b) <= PRINCIPAL_AXIS_SNAP * (abs(a) + abs(d)):  # roundoff of an axis-aligned D: 0° or 90° exactly
        b = 0.0
    theta = 0.5 * atan2_degrees(2.0 * b, a - d)  # the direction of the larger compliance
    if form == "compliance":
        values, rotational = [big, small], float(c_phi)
    else:  # the larger stiffness lies along the smaller compliance
        values, rotational = [1.0 / small, 1.0 / big], 1.0 / float(c_phi)
        theta = theta - 90.0 if theta > 0.0 else theta + 90.0
    if theta <= -90.0:
        theta += 180.0
    if rad == 0.0:  # isotropic: every direction is principal
        theta = 0.0
    return {"centre": [float(centre[0]) + 0.0, float(centre[1]) + 0.0], "translational": values,
            "angle": theta + 0.0, "rotational": rotational}


def _block(a, b, r, theta):
    """``C₀`` (or ``K₀``): ``R diag(a, b) Rᵀ`` and ``r`` on the diagonal."""
    c, s = cos_sin_degrees(theta)
    xx = a * c * c + b * s * s
    xy = (a - b) * c * s
    yy = a * s * s + b * c * c
    return [[xx, xy, 0.0], [xy, yy, 0.0], [0.0, 0.0, float(r)]]


def _congruence(T, M):
    """``T M Tᵀ`` of 3×3 lists, each entry summed in a fixed order."""
    TM = [[sum(T[i][k] * M[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
    return [[sum(TM[i][k] * T[j][k] for k in range(3)) for j in range(3)] for i in range(3)]


def compliance_from_principal(centre, translational, angle, rotational):
    """``C = T C₀ Tᵀ`` of principal compliances at a centre (module docstring).

    Parameters
    ----------
    centre : (float, float)
        The compliance centre ``(x, y)``, length units.
    translational : (float, float)
        Principal translational compliances (length/force), the first along ``angle``.
    angle : float
        Degrees of the first principal direction from the x axis.
    rotational : float
        Rotational compliance, rad/(force·length).

    Returns
    -------
    list of list of float, 3×3

    Examples
    --------
    >>> compliance_from_principal((10.0, -5.0), (0.02, 0.005), 0.0, 1e-4)[0]
    [0.0225, 0.005, -0.0005]
    """
    x, y = float(centre[0]), float(centre[1])
    T = [[1.0, 0.0, y], [0.0, 1.0, -x], [0.0, 0.0, 1.0]]
    return _congruence(T, _block(float(translational[0]), float(translational[1]), rotational, angle))


def stiffness_from_principal(centre, translational, angle, rotational):
    """``K = T⁻ᵀ K₀ T⁻¹`` of principal stiffnesses at a centre (module docstring).

    Parameters
    ----------
    centre : (float, float)
        The stiffness centre ``(x, y)``.
    translational : (float, float)
        Principal translational stiffnesses (force/length), the first along ``angle``.
    angle : float
        Degrees.
    rotational : float
        Rotational stiffness, force·length/rad.

    Returns
    -------
    list of list of float, 3×3
    """
    x, y = float(centre[0]), float(centre[1])
    Tinv_T = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-y, x, 1.0]]  # (T⁻¹)ᵀ
    return _congruence(Tinv_T, _block(float(translational[0]), float(translational[1]), rotational, angle))


def matrix_from_principal(form: str, centre, translational, angle, rotational):
    """The matrix of a principal form, ``form`` being ``"compliance"`` or ``"stiffness"``."""
    make = compliance_from_principal if form == "compliance" else stiffness_from_principal
    return make(centre, translational, angle, rotational)
