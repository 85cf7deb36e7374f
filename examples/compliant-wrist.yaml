# Compliant wrist for a robot that must yield sideways (contour following, misaligned grasps)
# but resist twist, as a serial chain of five flexure pivots.
# Frame: origin at the forearm's wrist mount, y along the forearm, x sideways.
# Units: m and N (compliance entries in m/N, rad/N and rad/(N·m)).
# The compliance centre is the tool centre point, 100 mm beyond the mount. In that centre frame
# C0 = diag(1e-3 m/N sideways (1 N/mm), 1e-4 m/N along the arm (10 N/mm), 0.05 rad/(N·m)
# (20 N·m/rad: 1 N·m twists it by 2.9°)); below is C = T C0 Tᵀ, T the translation to (0, 0.1) m
# (ℓ = 148 mm, κ = 10). J1 sits on the forearm mount.
mechanism: serial
compliance:
  - [0.0015,    0, 0.005]
  - [     0, 1.0e-4,     0]
  - [ 0.005,    0,  0.05]
fixed:
  J1: [0.0, 0.0]
seed: 1
units: {length: m, force: N}
