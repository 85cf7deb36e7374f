# csynth mechanism file (docs/formats.md): achieved and quality are recomputed from the numbers as written
mechanism: parallel
# the behaviour to realize, as the spec gave it; its centre, characteristic length ℓ and κ
target:
  stiffness:
  - [1.0, 0.0, 0.0]
  - [0.0, 1.0, 30.0]
  - [0.0, 30.0, 901.0]
  centre: [30.0, 0.0]
  characteristic_length: 1.4142135623730951
  kappa: 1.0
# S1..Sn: a point on the axis, its unit direction, the stiffness and two mounting points
springs:
- name: S1
  point: [30.0, 0.0]
  direction: [1.0, 0.0]
  stiffness: 1.0
  fixed: true
  attachments:
  - [29.292893218813454, 0.0]
  - [30.707106781186546, 0.0]
- name: S2
  point: [30.000000000001, 0.0]
  direction: [0.0, 1.0]
  stiffness: 1.0
  fixed: true
  attachments:
  - [30.000000000001, -0.7071067811865476]
  - [30.000000000001, 0.7071067811865476]
- name: S3
  point: [-1001690308548.8466, -0.0]
  direction: [0.0, -1.0]
  stiffness: 9.966279349945017e-25
  fixed: false
  attachments:
  - [-1001690308548.8466, 0.7071067811865476]
  - [-1001690308548.8466, -0.7071067811865476]
# Σ v e eᵀ of the numbers above, exactly; ε against the target (realized when ε ≤ τ)
achieved:
  matrix:
  - [1.0, 0.0, 0.0]
  - [0.0, 1.0, 30.0]
  - [0.0, 30.0, 901.0]
  error: 9.63648756170949e-17
  tolerance: 1.0e-09
  min_value: 9.966279349945017e-25
  degeneracy: 708302009844.9476
  warnings:
  - springs S1 and S2 cross at (30, 0) (their segments between attachments)
# margins, sensitivities (per ℓ of displacement) and the effect of rounding the values
quality:
  enclosing_radius: 500845154289.0697
  value_ratio: 1.003383474300785e+24
  margin: 0.9999999999999999
  sensitivity:
    S1: 1.4142135623730951
    S2: 1.414213562374507
    S3: 2.823654277696902e-12
  rounding:
    digits: 3
    values: [1.0, 1.0, 9.97e-25]
    error: 0.00037332387788241493
# the paper's construction (Secs. 5.1-5.3) as this mechanism instantiates it
construction:
  roles: null
  lines:
    w12: null
    w13:
      point: [30.000000000001, 0.0]
      direction: [0.0, -1.0]
    w23:
      point: [0.0, -0.0]
      direction: [1.0, 0.0]
  points:
    T12: [30.000000000001, 0.0]
    T13: null
    T23: null
  ratio: null
  statement: "three springs: each w_ij = K·t_ij (t_ij where axes i and j meet) is the third axis"
# what produced it: the seed and the sampler settings
seed: 0
settings:
  components: 3
  objective: spread
  min_spring_length: 0.3535533905932738
written_by: csynth 0.1.0
