# A compliant wrist with translation–rotation coupling: K = [[aI, cI], [cI, bI]] with a = 1000 N/m,
# b = 10 N·m/rad and c = 30 N, so that a force along an axis also turns the hand about it (a
# handedness line springs cannot give). tr(QK) = 6c ≠ 0, and r = c/√(ab) = 0.3: it needs two
# screw springs among six (j* = 2, O3), which csynth places where the target needs them; with
# `types` allowing fewer it exits 3 with the certificate (O2: no line-spring stiffness comes
# closer than ε = |ρ|). Frame: origin at the wrist centre. Units: m and N.
mechanism: parallel
units: {length: m, force: N}
stiffness:
  - [1000, 0, 0, 30, 0, 0]
  - [0, 1000, 0, 0, 30, 0]
  - [0, 0, 1000, 0, 0, 30]
  - [30, 0, 0, 10, 0, 0]
  - [0, 30, 0, 0, 10, 0]
  - [0, 0, 30, 0, 0, 10]
