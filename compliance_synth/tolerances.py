"""The named tolerances of csynth, each with its reason: one module for engine and verifier alike.

The verifier (:mod:`compliance_synth.verification`) stays independent of the engine in *method*
(exact ε, its own linear algebra), not in the spelling of its constants: both judge incidence,
degeneracy and "at infinity" by the numbers defined here.  Every length is in ℓ in the whitened
frame (the centre at the origin, ℓ = 1; ``docs/definitions.md``).

>>> from compliance_synth import tolerances
>>> tolerances.INCIDENCE_TOL, tolerances.DEGENERACY_MIN, tolerances.NEAR_COINCIDENT
(1e-09, 0.001, 0.05)
"""
from __future__ import annotations

__all__ = ["INCIDENCE_TOL", "DEGENERACY_MIN", "NEAR_COINCIDENT", "REACH_LIMIT", "AT_INFINITY", "PARALLEL_MEET",
           "HOMOGENEOUS_ZERO", "LOW_LEVERAGE", "ZERO_LEVERAGE"]

# ---------------------------------------------------------------------------------------------
# Incidence

# docs/definitions.md "Incidence and equality tolerance": within 1e-9 ℓ in the whitened frame two
# components are "the same" and a point "lies on" a line.  The engine uses it for fixed components
# that coincide and for given construction elements that must pass through a fixed one; the
# verifier for coincident, collinear and concurrent components, for the 0/0 Eq. 25/26 pairings (an
# element lying on a co-element), for the rank of Eq. 8 / Eq. 10 (values not determined) and for
# spring attachments off their axis.  (Formerly ``synthesis.INCIDENCE_TOL`` and
# ``verification.INCIDENCE_TOLERANCE``, both still importable under those names.)
INCIDENCE_TOL = 1e-9

# ---------------------------------------------------------------------------------------------
# Degeneracy

# docs/definitions.md: synthesized mechanisms keep the smallest whitened triple determinant
# |det[e_i e_j e_k]| ≥ 1e-3 (twice the smallest triangle of joints in ℓ², or the smallest triple
# product of unit wrenches in ℓ); a mechanism below it is reported as degenerate.
DEGENERACY_MIN = 1e-3
# docs/definitions.md: fixed components closer than this (whitened, ℓ = 1) cannot be spread apart
# by the sampler, so the degeneracy bar is waived for them (with a warning).
NEAR_COINCIDENT = 0.05

# ---------------------------------------------------------------------------------------------
# "At infinity": four tests for four kinds of number, kept apart on purpose

# The reach limit Λ, one for every element, free or fixed: a joint, or a spring's axis, farther
# than this from the centre (whitened distance, in ℓ) is not part of a mechanism one can build.
# An element R ℓ out carries a value ~1/R² of the others' (its lever arm is R): beyond Λ it is, in
# effect, an element at infinity — a prismatic joint or a torsional spring, which is what such
# geometries ask for (three joints with one δ ℓ from the centre put the other two at 1/(2δ) ℓ).
# Synthesis never chooses a candidate beyond it and refuses a fixed component beyond it (exit 3);
# verify judges a file with one NOT REALIZED (exit 1).  Why 1e4 and not 1e3: the supported envelope
# itself (κ ≤ 1e6, fixed components within 3 ℓ) puts a fixed component up to 3·√((κ + 1)/2) ≈ 2.1e3 ℓ
# from the centre in the whitened frame (a point 3 ℓ out along D's stiff direction), and the suite's
# envelope populations reach 1.6e3 ℓ; 1e3 would refuse specs the envelope promises.  Free elements
# csynth places lie far closer (the suite's farthest: 8e2 ℓ; the envelope's: 12 ℓ).
REACH_LIMIT = 1e4
# A construction point (a homogeneous twist, whitened frame) whose third component is this small
# relative to its norm is recorded as at infinity: it would be more than 1e9 ℓ away.
AT_INFINITY = 1e-9
# Two spring axes whose meet (a homogeneous twist) has a third component below this fraction of
# its norm are parallel (or identical) for the Section 4.4 region: their "corner" is at infinity.
# (relative to the axes' own scale, a crossing some 1e14 times farther away counts as parallel).
PARALLEL_MEET = 1e-14
# The absolute zero of a homogeneous third component in Props. 3/4 (ii): below it the point is at
# infinity (dividing by it would overflow), e.g. T_ij = C·w_ij when l_ij passes through the centre.
HOMOGENEOUS_ZERO = 1e-300

# ---------------------------------------------------------------------------------------------
# Leverage (verifier reports)

# A relative change δ of one value moves ε by about δ times its leverage, so a 1e-6
# change on a component whose leverage is below this may pass; the report names those components.
LOW_LEVERAGE = 1e-3
# A value computed from the geometry whose leverage is below this is the rounding noise of a zero
# value: setting it to 0 moves ε by less than 1e-12, far below any τ (≥ 1e-9).
ZERO_LEVERAGE = 1e-12
