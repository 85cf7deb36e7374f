# A spatial remote-centre compliance (6×6 stiffness: csynth classify, csynth parallel): lateral
# stiffness 2000 N/m, angular stiffness 30 N·m/rad about the axis, 40 about the lateral axes, coupled
# so that its centre is p₀ = (0, 0, 0.1) m.
units: {length: m, force: N}
stiffness:
  - [2000, 0, 0, 0, 200, 0]
  - [0, 2000, 0, -200, 0, 0]
  - [0, 0, 5000, 0, 0, 0]
  - [0, -200, 0, 40, 0, 0]
  - [200, 0, 0, 0, 40, 0]
  - [0, 0, 0, 0, 0, 30]
