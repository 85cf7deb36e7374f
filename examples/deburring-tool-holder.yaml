# Radially compliant holder for a robotic deburring spindle: the burr follows the edge sideways
# while staying stiff along the tool, as a serial chain of five flexure pivots.
# Frame: origin at the holder's flange, y along the spindle (toward the robot), x radial.
# Units: m and N (compliance entries in m/N, rad/N and rad/(N·m)).
# The compliance centre is the burr tip, 90 mm below the flange. In that centre frame
# C0 = diag(2.5e-4 m/N radial (4 N/mm), 2e-5 m/N axial (50 N/mm), 0.02 rad/(N·m) (50 N·m/rad));
# below is C = T C0 Tᵀ with T the translation to (0, -0.09) m (ℓ = 116 mm, κ = 12.5).
# J1 is on the flange, J5 on the spindle clamp.
mechanism: serial
compliance:
  - [4.12e-4,    0, -0.0018]
  - [      0, 2.0e-5,       0]
  - [-0.0018,    0,    0.02]
fixed:
  J1: [0.0, 0.0]
  J5: [0.02, -0.06]
units: {length: m, force: N}
