# XY positioning stage: compliant in x and y, rigid in rotation (a target of rank 2, c_φ = 0).
# Three prismatic flexure joints (parallelogram flexures) in series realize it; a revolute joint
# cannot (it would add rotation). Units: mm and N; the compliance is in mm/N.
mechanism: serial
units: {length: mm, force: N}
compliance:
  - [0.010, 0.002, 0.0]
  - [0.002, 0.005, 0.0]
  - [0.0, 0.0, 0.0]
rank: 2
types: [P, P, P]
seed: 0
