# csynth mechanism file (docs/formats.md): achieved and quality are recomputed from the numbers as written
mechanism: serial
units:
  length: m
  force: N
  compliance: rad/(N·m)
# the behaviour to realize, as the spec gave it; its centre, characteristic length ℓ and κ
target:
  compliance:
  - [0.58, 0.46, -0.32]
  - [0.46, 0.52, -0.34]
  - [-0.32, -0.34, 0.28]
  centre: [1.2142857142857142, -1.1428571428571428]
  characteristic_length: 1.0714285714285714
  kappa: 3.5000000000000018
# J1..Jn from the base to the end effector: position [x, y] and joint compliance
joints:
- name: J1
  position: [-2.0, -2.0]
  compliance: 0.0022222222222222257
  fixed: true
- name: J2
  position: [-0.5000000000000002, -0.5]
  compliance: 0.008888888888888856
  fixed: false
- name: J3
  position: [0.9999999999999999, -0.5000000000000002]
  compliance: 0.1667432950191572
  fixed: false
- name: J4
  position: [1.0, -3.058823529411762]
  compliance: 0.022145593869731847
  fixed: false
- name: J5
  position: [2.0, -2.0]
  compliance: 0.08
  fixed: true
# Σ v e eᵀ of the numbers above, exactly; ε against the target (realized when ε ≤ τ)
achieved:
  matrix:
  - [0.5800000000000001, 0.46000000000000013, -0.3200000000000002]
  - [0.46000000000000013, 0.5200000000000001, -0.34000000000000014]
  - [-0.3200000000000002, -0.34000000000000014, 0.28000000000000014]
  error: 4.750089336050819e-16
  tolerance: 1.0e-09
  min_value: 0.0022222222222222257
  degeneracy: 2.357244153667582
  warnings: []
# margins, sensitivities (per ℓ of displacement) and the effect of rounding the values
quality:
  enclosing_radius: 2.0
  value_ratio: 75.03448275862061
  margin: 0.28888888888888786
  sensitivity:
    J1: 0.21926632778894103
    J2: 0.3734201333027508
    J3: 1.889919116179379
    J4: 0.8467959498314802
    J5: 1.4622709041927602
  rounding:
    digits: 3
    values: [0.00222, 0.00889, 0.167, 0.0221, 0.08]
    error: 0.0015044650267158623
# the paper's construction (Secs. 5.1-5.3) as this mechanism instantiates it
construction:
  roles:
    J1: J1
    J2: J2
    J3: J3
    J4: J4
    J5: J5
  lines:
    l12:
      point: [-2.0218031667870277e-16, 2.0218031667870277e-16]
      direction: [0.7071067811865476, 0.7071067811865476]
    l34:
      point: [0.9999999999999997, 7.284321190234916e-17]
      direction: [-7.284321190234918e-17, 1.0]
    l23:
      point: [0.0, -0.49999999999999994]
      direction: [1.0, 0.0]
    l14:
      point: [-0.8492307692307673, -2.406153846153846]
      direction: [0.9429903335828899, -0.33282011773513687]
  points:
    T12: [1.4848484848484849, -1.5757575757575752]
    T34: [2.9999999999999996, -2.3333333333333326]
    T23: [1.611111111111111, -2.333333333333333]
    P: [0.8333333333333339, -2.999999999999998]
  ratio: -0.12
# what produced it: the seed and the sampler settings
seed: 0
settings:
  components: 5
  objective: spread
  construction:
    l12:
      point: [-2.0, -2.0]
      direction: [1.0, 1.0]
    l34:
      point: [1.0, 0.0]
      direction: [0.0, 1.0]
    l23:
      point: [0.0, -0.5]
      direction: [1.0, 0.0]
written_by: csynth 0.1.0
