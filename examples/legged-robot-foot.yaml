# Compliant foot of a legged robot: a parallel suspension of five springs between the ankle and
# the sole, given by its measured compliance.
# Frame: origin at the ankle axis, x forward, y up. Units: m and N (compliance entries in m/N,
# rad/N and rad/(N·m)).
# The compliance centre is the sole's contact point, 20 mm forward of and 60 mm below the ankle.
# In that centre frame C0 = diag(1.25e-4 m/N horizontal (8 kN/m), 5e-5 m/N vertical (20 kN/m),
# 0.008 rad/(N·m) (125 N·m/rad)); below is C = T C0 Tᵀ with T the translation to (0.02, -0.06) m
# (ℓ = 148 mm, κ = 2.5). S1 is the vertical leaf spring through the ankle, already in the design.
mechanism: parallel
compliance:
  - [1.538e-4,  9.6e-6, -4.8e-4]
  - [  9.6e-6, 5.32e-5, -1.6e-4]
  - [ -4.8e-4, -1.6e-4,   0.008]
fixed:
  S1: {point: [0.0, 0.0], direction: [0, 1]}
units: {length: m, force: N}
