"""An error-free product: ``a · b = p + e`` exactly, in floats, elementwise over arrays.

Used where a small result is the difference of large terms, as the translational compliance at
the centre ``D = A − b bᵀ / c33`` (Eq. 27) of a behaviour given in a frame far from its centre
(``frames``): with the product split exactly, the large parts cancel exactly (Sterbenz's lemma)
and the result is accurate to a few units of roundoff of *itself*, where the plain expression is
accurate only to roundoff of its largest term.

:func:`two_product` is Dekker's (1971) algorithm with Veltkamp's splitting: exact for ``|a|, |b|``
below about 1e300 (the splitting multiplies by 2²⁷ + 1) and ``|a · b|`` above about 1e-276 (where
the error ``e`` would be subnormal) — the normalization calls it in units where the matrix's
diagonal is near 1 (``frames.prescaled``).
"""
from __future__ import annotations

__all__ = ["two_product"]

_SPLITTER = 134217729.0  # 2**27 + 1: splits a double into two 26-bit halves


def _split(a):
    t = _SPLITTER * a
    hi = t - (t - a)
    return hi, a - hi


def two_product(a, b):
    """``(p, e)`` with ``p = fl(a · b)`` and ``p + e = a · b`` exactly (Dekker's algorithm).

    Parameters
    ----------
    a, b : float or ndarray
        Broadcast against each other; exact within the range of the module docstring.

    Returns
    -------
    p : float or ndarray
        The rounded product.
    e : float or ndarray
        Its rounding error.

    Examples
    --------
    >>> a = 1.0 + 2.0 ** -30
    >>> p, e = two_product(a, 2.0 - a)  # (1 + δ)(1 − δ) = 1 − δ²: 1.0 in double
    >>> p, e == -(2.0 ** -60)
    (1.0, True)
    """
    p = a * b
    ah, al = _split(a)
    bh, bl = _split(b)
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl
