"""Error-free transformations: sums of products as accurate as in twice the working precision.

Used where a small result is the difference of large terms, as the translational compliance at
the centre ``D = A − b bᵀ / c33`` (Eq. 27) of a behaviour given in a frame far from its centre.
Rounded once at the end, such a sum is accurate to a few units of roundoff of *itself*, where
the plain sum is accurate only to roundoff of its largest term.

* :func:`two_sum` (Knuth): ``s + e = a + b`` exactly, ``s = fl(a + b)``;
* :func:`two_product` (Dekker 1971, Veltkamp's splitting): ``p + e = a · b`` exactly,
  ``p = fl(a · b)``, for ``|a|, |b|`` below about 1e300 (the splitting multiplies by 2²⁷ + 1) and
  ``|a · b|`` above about 1e-276 (where the error ``e`` would be subnormal) — the normalization
  uses them in units where the matrix's diagonal is near 1 (``frames.prescaled``);
* :func:`accurate_sum`: Ogita, Rump & Oishi (2005), *Accurate sum and dot product*, Algorithm
  Sum2 — the result is as accurate as if computed in twice the precision and rounded.

All broadcast elementwise over arrays (no per-element Python).
"""
from __future__ import annotations

__all__ = ["two_sum", "two_product", "accurate_sum"]

_SPLITTER = 134217729.0  # 2**27 + 1: splits a double into two 26-bit halves


def two_sum(a, b):
    """``(s, e)`` with ``s = fl(a + b)`` and ``s + e = a + b`` exactly."""
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


def _split(a):
    t = _SPLITTER * a
    hi = t - (t - a)
    return hi, a - hi


def two_product(a, b):
    """``(p, e)`` with ``p = fl(a · b)`` and ``p + e = a · b`` exactly."""
    p = a * b
    ah, al = _split(a)
    bh, bl = _split(b)
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


def accurate_sum(parts):
    """``Σ parts`` (a sequence of arrays of one shape), as if summed in twice the precision and
    rounded once (Sum2): the error of each addition is carried exactly and added at the end."""
    total = parts[0]
    carried = 0.0
    for x in parts[1:]:
        total, e = two_sum(total, x)
        carried = carried + e
    return total + carried
