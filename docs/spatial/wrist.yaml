# A compliant wrist with coupling K = [[aI, cI], [cI, bI]] (a = 1000 N/m, b = 10 N·m/rad,
# c = 30 N): r = c/√(ab) = 0.3, so it needs two screw springs among six (j* = 2).
units: {length: m, force: N}
stiffness:
  - [1000, 0, 0, 30, 0, 0]
  - [0, 1000, 0, 0, 30, 0]
  - [0, 0, 1000, 0, 0, 30]
  - [30, 0, 0, 10, 0, 0]
  - [0, 30, 0, 0, 10, 0]
  - [0, 0, 30, 0, 0, 10]
