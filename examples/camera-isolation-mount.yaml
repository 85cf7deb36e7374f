# Vibration-isolation mount for an on-board camera: five elastomer springs whose stiffness
# centre is the camera's centre of mass, so base vibration does not couple translation into
# rotation (blur).
# Frame: origin at the mounting bracket's bolt, x forward, y up. Units: m and N (stiffness
# entries in N/m, N and N·m/rad).
# Centre of mass at (0.05, 0.08) m. In that centre frame K0 = diag(1.2e4 N/m, 1.8e4 N/m,
# 60 N·m/rad); below is K = T⁻ᵀ K0 T⁻¹ with T the translation to (0.05, 0.08) m
# (ℓ = 91 mm, κ = 1.5).
mechanism: parallel
stiffness:
  - [12000,     0,  -960]
  - [    0, 18000,   900]
  - [ -960,   900, 181.8]
seed: 7
units: {length: m, force: N}
