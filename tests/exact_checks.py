"""Exact checks of a synthesis result, shared by the typed-synthesis tests."""
from __future__ import annotations

from fractions import Fraction

from compliance_synth.behaviour.accuracy import exact_error


def exact_epsilon(result, form):
    """ε of the result's elements and values as returned (exact sums of their floats)."""
    E = [[Fraction(float(x)) for x in row] for row in result.elements]
    V = [Fraction(float(v)) for v in result.values]
    M = [[sum(v * e[i] * e[j] for v, e in zip(V, E)) for j in range(3)] for i in range(3)]
    return exact_error(result.target, form, M, form)
