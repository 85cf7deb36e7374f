# Passive compliant handle of a haptic device: the user's grip rides on a serial chain of five
# elastic pivots above the base, so it yields like a soft joystick.
# Frame: origin at the base pivot, y up along the handle, x to the right.
# Units: m and N (compliance entries in m/N, rad/N and rad/(N·m)).
# The compliance centre is the grip point, 150 mm above the base. In that centre frame the
# translational block is [[2e-3, 4e-4], [4e-4, 1.5e-3]] m/N (about 500 N/m, principal axes
# tilted) and the rotational compliance 0.4 rad/(N·m) (2.5 N·m/rad); below is C = T C0 Tᵀ with T
# the translation to (0, 0.15) m (ℓ = 94 mm, κ = 1.7). J1 is the base pivot, J5 the pivot in
# the grip, 30 mm to the right of the grip point.
mechanism: serial
compliance:
  - [0.011,   4.0e-4, 0.06]
  - [ 4.0e-4, 0.0015,    0]
  - [ 0.06,      0,  0.4]
fixed:
  J1: [0.0, 0.0]
  J5: [0.03, 0.15]
units: {length: m, force: N}
