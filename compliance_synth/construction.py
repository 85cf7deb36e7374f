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
    """Scale-free γ′ (Eqs. 58/64 as in NOTES.md), shape ``(...)``."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return _quad(f34, M, f12) * _dot(f23, e5) / (_dot(f12, e5) * _dot(f34, e5))


def incidence_element(M, f23, e5, gamma):
    """``p = M f23 − γ′ e5``: the point P (serial) or the line l_t (parallel)."""
    return np.einsum("...ij,...j->...i", M, f23) - gamma[..., None] * e5


def construct(M, f12, f34, e5, f23, h=None, f14=None):
    """Run the construction; return the five elements and the construction's items.

    Parameters
    ----------
    M : (..., 3, 3)  target in the frame of the vectors
    f12, f34, f23 : (..., 3)  co-elements (lines for serial, points for parallel)
    e5 : (..., 3)  element J5 / l5
    h : (..., 3)   element defining f14 = p × h (direction of l14 as a point at infinity,
                   the fixed J1 / S1, or the line on which T14 must lie)
    f14 : (..., 3) the co-element f14 itself (given T14); used instead of ``h``

    Returns
    -------
    E : (..., 5, 3)  elements e1..e5 (homogeneous, arbitrary scale)
    items : dict of (..., 3) arrays: f12, f34, f23, f14, g12 = M f12, g34 = M f34,
            g23 = M f23, p, and "gamma" (...)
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
