# Huang & Schimmels (2019), Section 6.1: a five-joint serial mechanism with the base joint J1
# and the end-effector joint J5 placed by the designer (Section 5.3), and the paper's own
# construction choices. Reproduces J2 = (-0.5, -0.5), J3 = (1, -0.5), J4 = (1, -52/17) and
# c = (0.0022222, 0.0088889, 0.1667433, 0.0221456, 0.08) rad/(N·m).
mechanism: serial
compliance:            # C = K⁻¹ of Eq. 67, exactly
  - [0.58, 0.46, -0.32]
  - [0.46, 0.52, -0.34]
  - [-0.32, -0.34, 0.28]
fixed:
  J1: [-2.0, -2.0]
  J5: [2.0, -2.0]
construction:
  l12: {point: [-2, -2], direction: [1, 1]}     # through J1 with slope 1
  l34: {point: [1, 0], direction: [0, 1]}       # the vertical line x = 1
  l23: {point: [0, -0.5], direction: [1, 0]}    # the horizontal line y = -0.5
units: {length: m, force: N}
