# Remote-centre-compliance (RCC) device for peg-in-hole insertion, as a serial chain of five
# elastic pivots between the robot flange and the peg gripper.
# Frame: origin at the flange centre, y along the peg axis (pointing back to the robot), x lateral.
# Units: m and N (compliance entries in m/N, rad/N and rad/(N·m)).
# The compliance centre is the peg tip, 120 mm below the flange, so a lateral contact force at the
# chamfer moves the tip sideways without tilting it. In that centre frame the device has
# C0 = diag(2e-5 m/N lateral (50 N/mm), 2.5e-6 m/N axial (400 N/mm), 0.01 rad/(N·m) (100 N·m/rad));
# below is C = T C0 Tᵀ with T the translation to (0, -0.12) m (ℓ = 47 mm, κ = 8).
# J1 is the pivot on the flange plate, J5 the pivot on the gripper body, both already placed.
mechanism: serial
compliance:
  - [1.64e-4,      0, -0.0012]
  - [      0, 2.5e-6,       0]
  - [-0.0012,      0,    0.01]
fixed:
  J1: [-0.03, 0.0]
  J5: [0.0, -0.07]
units: {length: m, force: N}
