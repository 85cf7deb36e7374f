"""Behaviours: a compliance or stiffness and what is computed of it -- centres, D, c_φ, ℓ, κ and the
whitened frame (:mod:`.frames`, Eqs. 27, 54, 60), the target checked and normalized once
(:mod:`.target`, :mod:`.accuracy`: τ), principal forms and units (:mod:`.principal`, :mod:`.units`),
the serial/parallel duality as data (:mod:`.duality`), values and the Eq. 25/26 ratios
(:mod:`.realization`), the exact achieved matrix (:mod:`.achieved`), Props. 3/4 (ii)
(:mod:`.propositions`), the deviation in compliance terms (:mod:`.deviation`) and which element
mixes realize a behaviour (:mod:`.mixes`, Sec. 2.3).  Imports geometry and numerics."""
