"""The paper's synthesis construction (Secs. 5.1, 5.2, 5.3), once for both mechanisms.

Serial (Sec. 5.1) and parallel (Sec. 5.2) are the same steps on dual elements; in the
scale-free form of ``paper/NOTES.md``, with ``M`` the target (C or K), ``e5`` the element
J5 (a twist) or l5 (a wrench), and ``f12, f34, f23`` the chosen co-elements (lines l12, l34,
l23, or points T12, T34, T23):

    γ′ = (f34ᵀ M f12)(f23ᵀ e5) / ((f12ᵀ e5)(f34ᵀ e5))          (Eq. 58 / Eq. 64, scale-free)
    p  = M f23 − γ′ e5                                          (P of Eq. 59 / l_t of Eq. 66)

and the last co-element ``f14`` must be incident with ``p``: ``f14 = p × h`` for a chosen
element ``h`` — a point at infinity giving l14's direction, or the fixed J1 (Sec. 5.3); a
line meeting l_t at T14, or the fixed axis S1.  The elements follow by joins:

    e1 = f12 × f14,  e2 = f12 × f23,  e3 = f23 × f34,  e4 = f34 × f14.

Differences to the paper: Eq. 58 is misprinted (its denominator's last factor is
``w23ᵀ t_c``), Eq. 59's twist is ``[y_p, −x_p, 1]``; the scale-free form needs neither the
centre nor unit screws.  Step 5a's choice between the two solutions of Eq. 59 is automatic
here: ``p`` is the homogeneous point, whose sign carries that choice.
"""
from __future__ import annotations

import numpy as np

__all__ = ["ratio", "incidence_element", "construct"]


def _dot(a, b):
    return np.einsum("...i,...i->...", a, b)


def _quad(a, M, b):
    return np.einsum("...i,...ij,...j->...", a, M, b)


def ratio(M, f12, f34, e5, f23):
    """Scale-free ``γ′ = (f34ᵀ M f12)(f23ᵀ e5) / ((f12ᵀ e5)(f34ᵀ e5))`` (Eq. 58 / Eq. 64).

    The paper's γs / γp written for homogeneous vectors of any scale (``paper/NOTES.md``): its
    value changes with their scaling, the incidence of :func:`incidence_element` does not.

    Parameters
    ----------
    M : array_like, shape (..., 3, 3)
        The target, C (serial) or K (parallel), in the frame of the vectors.
    f12, f34 : array_like, shape (..., 3)
        The chosen co-elements l12, l34 (serial: lines) or T12, T34 (parallel: points).
    e5 : array_like, shape (..., 3)
        The element J5 (a twist) or l5 (a wrench).
    f23 : array_like, shape (..., 3)
        The chosen co-element l23 or T23.

    Returns
    -------
    ndarray, shape (...)
        γ′; inf or NaN, without a floating-point warning, where ``e5`` is incident with ``f12``
        or ``f34``.

    Examples
    --------
    The paper's Sec. 6.1 with unit wrenches (its γs = 2/3 is for the unit screws of Eq. 58):

    >>> from compliance_synth.geometry.screws import point_from_twist, twist_from_point, wrench_from_line
    >>> C = np.array([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])
    >>> J1, J5 = twist_from_point([-2.0, -2.0]), twist_from_point([2.0, -2.0])
    >>> l12 = wrench_from_line([-2.0, -2.0], [1.0, 1.0])  # through J1, slope 1
    >>> l34 = wrench_from_line([1.0, 0.0], [0.0, 1.0])    # x = 1
    >>> l23 = wrench_from_line([0.0, -0.5], [1.0, 0.0])   # y = -0.5
    >>> round(float(ratio(C, l12, l34, J5, l23)), 12)
    -0.12
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        return _quad(f34, M, f12) * _dot(f23, e5) / (_dot(f12, e5) * _dot(f34, e5))


def incidence_element(M, f23, e5, gamma):
    """``p = M f23 − γ′ e5``: the point P (serial, Eq. 59) or the line l_t (parallel, Eq. 66).

    The last co-element f14 must be incident with it (l14 through P; T14 on l_t).

    Parameters
    ----------
    M : array_like, shape (..., 3, 3)
        The target, in the frame of the vectors.
    f23 : ndarray, shape (..., 3)
        The co-element l23 (serial) or T23 (parallel).
    e5 : ndarray, shape (..., 3)
        The element J5 or l5.
    gamma : ndarray, shape (...)
        γ′ of :func:`ratio` for the same vectors.

    Returns
    -------
    ndarray, shape (..., 3)
        Homogeneous: a twist (serial) or a wrench (parallel).

    Examples
    --------
    >>> from compliance_synth.geometry.screws import point_from_twist, twist_from_point, wrench_from_line
    >>> C = np.array([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])
    >>> J1, J5 = twist_from_point([-2.0, -2.0]), twist_from_point([2.0, -2.0])
    >>> l12 = wrench_from_line([-2.0, -2.0], [1.0, 1.0])  # through J1, slope 1
    >>> l34 = wrench_from_line([1.0, 0.0], [0.0, 1.0])    # x = 1
    >>> l23 = wrench_from_line([0.0, -0.5], [1.0, 0.0])   # y = -0.5
    >>> p = incidence_element(C, l23, J5, ratio(C, l12, l34, J5, l23))
    >>> point_from_twist(p).round(6).tolist()  # P of Sec. 6.1
    [0.833333, -3.0]
    """
    return np.einsum("...ij,...j->...i", M, f23) - gamma[..., None] * e5


def construct(M, f12, f34, e5, f23, h=None, f14=None):
    """Run the construction of Secs. 5.1-5.3; return the five elements and the construction's items.

    ``γ′`` (:func:`ratio`), ``p`` (:func:`incidence_element`), ``f14 = p × h`` unless given,
    then ``e1 = f12 × f14``, ``e2 = f12 × f23``, ``e3 = f23 × f34``, ``e4 = f34 × f14`` (Eqs. 13, 22).

    Parameters
    ----------
    M : array_like, shape (..., 3, 3)
        The target, C (serial) or K (parallel), in the frame of the vectors; broadcast against
        the vectors' leading shape.
    f12, f34 : array_like, shape (..., 3)
        The co-elements (lines for serial, points for parallel), of the same shape as ``f23``:
        it is the shape of the result.
    e5 : array_like, shape (..., 3)
        The element J5 / l5; broadcast to the shape of ``f12``.
    f23 : array_like, shape (..., 3)
        The third co-element.
    h : array_like, shape (..., 3), optional
        The element defining ``f14 = p × h``: the direction of l14 as a point at infinity, the
        fixed J1 / S1, or the line on which T14 must lie.  Required unless ``f14`` is given.
    f14 : array_like, shape (..., 3), optional
        The co-element f14 itself (a given T14); used instead of ``h``.

    Returns
    -------
    E : ndarray, shape (..., 5, 3)
        The elements e1..e5 (homogeneous, arbitrary scale; non-finite or zero where the choices
        make the construction singular).
    items : dict of str to ndarray
        ``f12``, ``f34``, ``f23``, ``f14``, ``p``, ``g12 = M f12``, ``g34 = M f34``,
        ``g23 = M f23`` (each ``(..., 3)``) and ``gamma`` (``(...)``).

    Examples
    --------
    The paper's Sec. 6.1, with l14 through the fixed J1 (Sec. 5.3):

    >>> from compliance_synth.geometry.screws import point_from_twist, twist_from_point, wrench_from_line
    >>> C = np.array([[0.58, 0.46, -0.32], [0.46, 0.52, -0.34], [-0.32, -0.34, 0.28]])
    >>> J1, J5 = twist_from_point([-2.0, -2.0]), twist_from_point([2.0, -2.0])
    >>> l12 = wrench_from_line([-2.0, -2.0], [1.0, 1.0])  # through J1, slope 1
    >>> l34 = wrench_from_line([1.0, 0.0], [0.0, 1.0])    # x = 1
    >>> l23 = wrench_from_line([0.0, -0.5], [1.0, 0.0])   # y = -0.5
    >>> E, items = construct(C, l12, l34, J5, l23, h=J1)
    >>> point_from_twist(E).round(6).tolist()
    [[-2.0, -2.0], [-0.5, -0.5], [1.0, -0.5], [1.0, -3.058824], [2.0, -2.0]]
    """
    M = np.asarray(M, float)
    f12, f34, e5, f23 = (np.asarray(a, float) for a in (f12, f34, e5, f23))
    gamma = ratio(M, f12, f34, e5, f23)
    p = incidence_element(M, f23, e5, gamma)
    if f14 is None:
        f14 = np.cross(p, np.asarray(h, float))
    else:
        f14 = np.asarray(f14, float)
    E = np.stack([np.cross(f12, f14), np.cross(f12, f23), np.cross(f23, f34),
                  np.cross(f34, f14), np.broadcast_to(e5, f12.shape)], axis=-2)
    mv = lambda f: np.einsum("...ij,...j->...i", M, f)  # noqa: E731
    items = {"f12": f12, "f34": f34, "f23": f23, "f14": f14, "p": p,
             "g12": mv(f12), "g34": mv(f34), "g23": mv(f23), "gamma": gamma}
    return E, items
