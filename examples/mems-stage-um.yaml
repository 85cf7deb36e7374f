# MEMS positioning stage (a silicon shuttle on five folded-beam flexures), in micrometres and
# millinewtons: the numbers are tiny or huge in SI, but the behaviour is well conditioned.
# Frame: origin at the corner of the die, x and y along its edges.
# Units: µm and mN (stiffness entries in mN/µm, mN and mN·µm/rad).
# The stiffness centre is the shuttle centre at (500, 500) µm. In that centre frame
# K0 = diag(0.4 mN/µm, 0.4 mN/µm (400 N/m each), 2.5e5 mN·µm/rad); below is K = T⁻ᵀ K0 T⁻¹ with
# T the translation to (500, 500) µm (ℓ = 1.1 mm, κ = 1). S1 is the comb drive's suspension beam,
# whose axis passes through the shuttle centre.
mechanism: parallel
stiffness:
  - [ 0.4,   0,   -200]
  - [   0, 0.4,    200]
  - [-200, 200, 450000]
fixed:
  S1: {point: [0, 500], direction: [1, 0]}
units: {length: µm, force: mN}
