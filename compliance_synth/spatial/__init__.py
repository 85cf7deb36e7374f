"""Spatial behaviours (6×6 compliance and stiffness; definitions and
classification).  docs/definitions.md, "Spatial behaviours (6×6): definitions", states every
definition and the results O1–O4 these modules implement:

- :mod:`~compliance_synth.spatial.screws6` — the element screws, ``Q``, rigid motions and units;
- :mod:`~compliance_synth.spatial.target6` — a validated 6×6 target: symmetry, PD or declared rank,
  the factor, D₆, p₀, ℓ₆, κ₆, γ₆, τ and ε;
- :mod:`~compliance_synth.spatial.classify` — ρ, tr QK, the eigenvalues of LᵀQL, j* (O3),
  ε_min = |ρ| and the nearest line-spring target (O2, O4);
- :mod:`~compliance_synth.spatial.lines` — the O1 construction (line and torsional springs from a
  trace-zero K; revolute and prismatic joints from a trace-zero C) and the degeneracy over r-subsets.

Numpy and the portable numerics only: no LAPACK, the same bits on every CPU.
"""
