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

__all__ = ["SITE_LP_FEASIBLE", "SITE_LP_COST_TOL", "SITE_LP_PIVOT_TOL", "SITE_LP_DRIVE_OUT", "SITE_LP_WEIGHT_FLOOR",
           "INCIDENCE_TOL", "CLOSURE_RESIDUAL", "CONJUGATE_TOL", "DEGENERACY_MIN", "NEAR_COINCIDENT", "REACH_LIMIT",
           "AT_INFINITY", "PARALLEL_MEET", "HOMOGENEOUS_ZERO", "SCALE_FLOOR", "KAPPA_LIMIT", "TAU_LIMIT", "TAU_FLOOR",
           "ENTRY_RANGE", "ORDINARY_RANGE", "ASYMMETRY_NAMED", "NEARLY_SINGULAR", "CROSSING_MARGIN",
           "CLEARANCE_MARGIN", "BOUNDARY_TOL", "DEGENERACY_SHOWN_ZERO", "STALE_TOLERANCE", "RELATIVE_TIE",
           "EIGEN_BRACKET_MARGIN", "NNLS_TOL", "NNLS_DROP", "REFIT_PROGRESS",
           "LOW_LEVERAGE", "ZERO_LEVERAGE", "LABEL_TIE", "LABEL_SAME_POINT", "LABEL_OWN_MARGIN", "LABEL_RANK_STEP",
           "TICK_VIEW_MARGIN", "DRAWN_DEGENERACY", "SHOWN_ZERO", "PRINCIPAL_AXIS_SNAP",
           "SPATIAL_AT_INFINITY", "RHO_ROUNDING_FACTOR"]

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
# The whitened residual of the least-squares values (Eq. 8 / Eq. 10) of a completed construction
# above which the construction is singular (coincident, parallel or concurrent choices): a proper
# construction closes to rounding (~1e-15), a singular one has no finite values (residual inf).
CLOSURE_RESIDUAL = 1e-8
# Two fixed elements of a three-component mechanism must be conjugate (their whitened directions
# orthogonal) to this relative accuracy; a mechanism that realizes M has them orthogonal to
# within rounding (a few units of 1e-16 times the condition of the whitening).
CONJUGATE_TOL = 1e-9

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
# A homogeneous point (a twist) whose third component is this small relative to its norm is at
# infinity: it would be more than 1e9 units away, far beyond REACH_LIMIT.  A construction point
# (whitened frame) is then recorded as null; the diagram (length units) draws no point, clip or
# corner there; a panel spans a few ℓ, so a point 1e9 units out is off it whatever the units.
AT_INFINITY = 1e-9
# Two spring axes whose meet (a homogeneous twist) has a third component below this fraction of
# its norm are parallel (or identical) for the Section 4.4 region: their "corner" is at infinity.
# (relative to the axes' own scale, a crossing some 1e14 times farther away counts as parallel).
PARALLEL_MEET = 1e-14
# The absolute zero of a homogeneous third component in Props. 3/4 (ii): below it the point is at
# infinity (dividing by it would overflow), e.g. T_ij = C·w_ij when l_ij passes through the centre.
HOMOGENEOUS_ZERO = 1e-300
# The floor put under a norm, a scale or a magnitude that divides or scales a relative test, so
# that an exact zero gives 0/floor = 0 (not NaN) and "x ≤ tol · scale" a test against ~0: above
# the subnormals (2.2e-308), below every non-zero entry csynth accepts (ENTRY_RANGE).
SCALE_FLOOR = 1e-300

# ---------------------------------------------------------------------------------------------
# The behaviours csynth accepts (the spec's matrix)

# κ beyond which a behaviour is refused as numerically singular.  Measured (README,
# "Numerical limits"): up to this κ every seeded spec of the population synthesizes and
# verifies with ε ≤ τ; beyond it the Schur complement D = A − b bᵀ/c33 loses all digits
# of its small eigenvalue for ordinary frames.
KAPPA_LIMIT = 1e10
# docs/definitions.md, "Symmetry and numerical singularity": a behaviour whose own digits fix it
# to worse than this τ (1 %) is numerically singular in its frame (e.g. four cable axes through
# one point: rank 2 in exact arithmetic, positive definite only by rounding) and is refused
# instead of "realized" within τ.
TAU_LIMIT = 1e-2
# τ's floor (τ = max(TAU_FLOOR, 100 u γ(M))): the finest realization csynth judges, far above the
# rounding of a well-conditioned spec (100 u ≈ 1.1e-14) and below any tolerance a user asks for.
TAU_FLOOR = 1e-9
# Entries (and non-zero diagonal entries) csynth computes with: beyond, sums of two entries or of
# the whitened values can leave the double range (measured: 1e306·I synthesizes, 1e308·I cannot).
ENTRY_RANGE = (1e-300, 1e300)
# A matrix with every entry within the upper bound and every diagonal entry at least the lower
# one in magnitude is "ordinary": products of two entries (and of their square roots) stay well
# inside the float range, so τ's bound γ(M) is computed in it without prescaling.
ORDINARY_RANGE = (1e-100, 1e100)
# Two entries M[i][j] and M[j][i] are "a pair that differs" when they differ by more than this
# fraction of the larger (far beyond the rounding of K = inv(C), a few units of 1e-16 times κ).
ASYMMETRY_NAMED = 1e-6
# A symmetric matrix with positive diagonal whose unit-diagonal form D M D (D = diag(M)^(-1/2)) has
# its smallest eigenvalue above −this is singular up to the rounding of its entries, not a typo.
NEARLY_SINGULAR = 1e-9

# ---------------------------------------------------------------------------------------------
# Margins of comparisons

# The sampler's filter: segments within this many ℓ (times their length) of meeting count as
# crossing, points within this relative margin of the clearance as too close.  Far above the
# roundoff between a candidate and its written floats (~1e-15 ℓ), far below any physical size.
CROSSING_MARGIN = 1e-9
CLEARANCE_MARGIN = 1e-9
# A point within this fraction of a workspace's size (its radius or larger side) of the boundary
# counts as inside: a fixed joint placed exactly on the edge is allowed, whatever its rounding.
BOUNDARY_TOL = 1e-12
# A degeneracy (triple determinant, whitened) below this is shown as "≈ 0": a construction singular
# in exact arithmetic leaves only rounding there (~1e-16), and its digits mean nothing.
DEGENERACY_SHOWN_ZERO = 1e-12
# How far a derived target field a mechanism file records (centre, ℓ, κ) may lie from what its
# matrix gives before it is stale: relative to the field (ℓ, κ) or to ℓ (the centre); far above
# the last bits in which csynth versions may differ.
STALE_TOLERANCE = 1e-9
# Two lengths computed along different paths are equal when they agree to this relative margin
# (their rounding is ~1e-15): chain lengths that tie (naming), a point on a circle's rim
# (quality's circumradius), a point on a panel's edge (the diagram's clipping), two mixes' objective
# scores (a choice of types: the earlier mix is kept).
RELATIVE_TIE = 1e-9
# The eigenvalue bracket of a 3×3 symmetric matrix (mean ± the spread √(2(‖S‖²/3 − m²))) widened
# by this relative margin, so that its ends lie strictly outside every eigenvalue despite rounding.
EIGEN_BRACKET_MARGIN = 1e-12
# Non-negative least squares (the refit of a file's values): a gradient below this fraction of
# ‖Aᵀb‖∞ is zero (the optimum), a passive variable below NNLS_DROP times that leaves the set.
NNLS_TOL = 1e-12
NNLS_DROP = 1e-4
# The refit of one component's row stops when a step lowers its residual by less than this
# relative amount: no further progress worth a step.
REFIT_PROGRESS = 1e-6

# ---------------------------------------------------------------------------------------------
# Leverage (verifier reports)

# A relative change δ of one value moves ε by about δ times its leverage, so a 1e-6
# change on a component whose leverage is below this may pass; the report names those components.
LOW_LEVERAGE = 1e-3
# A value computed from the geometry whose leverage is below this is the rounding noise of a zero
# value: setting it to 0 moves ε by less than 1e-12, far below any τ (≥ 1e-9).
ZERO_LEVERAGE = 1e-12

# ---------------------------------------------------------------------------------------------
# The diagram (length units of the drawing)

# Two label placements whose scores (points² of overlap plus penalties) differ by less than this
# are tied, and the earlier candidate (anchor, then rank) is kept.
LABEL_TIE = 1e-9
# A joint or attachment point within this many points of one a label belongs to is that one (a
# joint drawn where the label's joint is, another spring attached at its point): the label cannot
# be nearer it than its own.  Far below a marker's size (8 points), far above rounding.
LABEL_SAME_POINT = 1e-6
# A component's label should be nearer its own joint, spring or attachment point than any other
# joint or attachment point by this many points (a quarter of a joint's marker), so that it reads
# as its own at a glance.
LABEL_OWN_MARGIN = 1.0
# A label's box one step farther along its candidates' order (farther out, a less preferred
# direction) costs this fraction of its area more: the build view's farthest candidate (step 168)
# costs less than half a construction line across a box (0.35 of its area), so that any fault
# outweighs any preference.
LABEL_RANK_STEP = 1e-3
# matplotlib's own "inside the view" test for a tick: within this fraction of the view's span.
TICK_VIEW_MARGIN = 1e-10
# A triangle drawn for a region whose area is below this times its spread² (three joints), or whose
# triple of unit axes has |det| below it (three springs), is degenerate: no region is drawn for it.
DRAWN_DEGENERACY = 1e-12

# A coordinate of a rank-deficient target's point or direction at most this fraction of the larger
# one is written as 0 in its words (behaviour/kernel.py: the eigenvectors' rounding, not geometry).
SHOWN_ZERO = 1e-12

# An off-diagonal entry of D at most this fraction of its diagonal is taken as the roundoff of an
# axis-aligned behaviour when a target is printed in principal form (verify's target_form): its angle
# is then 0° or 90° exactly, not ±3e-16°.
PRINCIPAL_AXIS_SNAP = 1e-12

# ---------------------------------------------------------------------------------------------
# The site LP of a polygon workspace (geometry/moment_sites.py; moments scaled: trace one, |u| ~ 1)

# The phase-1 sum of artificials at most this: the sites hold a measure with the target's moments
# (the independent check of tests/test_polygon_chains.py asks HiGHS for 1e-9; the chains built are
# judged afterwards and their compliances recomputed, so a looser feasibility only costs a miss).
SITE_LP_FEASIBLE = 1e-10
# Reduced costs below −this enter the basis: well above the tableau's roundoff (entries O(1)).
SITE_LP_COST_TOL = 1e-12
# Pivots at least this large; an artificial left in the basis after phase 1 is swapped for a site
# whose entry in its row is at least SITE_LP_DRIVE_OUT (else the row is dependent and dropped).
SITE_LP_PIVOT_TOL = 1e-10
SITE_LP_DRIVE_OUT = 1e-9
# A weight below this (of the unit mass) is a zero: the atom is left out of a chain.
SITE_LP_WEIGHT_FLOOR = 1e-12

# ---------------------------------------------------------------------------------------------
# Spatial behaviours (6×6; docs/definitions.md, "Spatial behaviours (6×6): definitions")

# A column x = [f; m] of the O1 construction whose force part is below this fraction of its moment
# part over the target's length scale (|f|·s < this·|m|) is a torsional spring (a line more than
# 1e12 length scales away, far beyond REACH_LIMIT; the dual: an angular velocity this small is a
# prismatic joint): replacing it by [0; m] changes K by about this relative amount, below τ's floor.
SPATIAL_AT_INFINITY = 1e-12
# τ_ρ = RHO_ROUNDING_FACTOR·u·γ₆ (no floor): rounding a spec's entries moves ρ by at most about
# u·γ₆, so a hundredfold margin, as τ's; a fixed 1e-12 would refuse honest spring sums 1,000 units out.
RHO_ROUNDING_FACTOR = 100.0
