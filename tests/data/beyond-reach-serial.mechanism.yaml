# csynth mechanism file (docs/formats.md): achieved and quality are recomputed from the numbers as written
mechanism: serial
# the behaviour to realize, as the spec gave it; its centre, characteristic length ℓ and κ
target:
  compliance:
  - [1.0, 0.0, 0.0]
  - [0.0, 902.0, -30.0]
  - [0.0, -30.0, 1.0]
  centre: [30.0, 0.0]
  characteristic_length: 1.7320508075688772
  kappa: 2.0
# J1..Jn from the base to the end effector: position [x, y] and joint compliance
joints:
- name: J1
  position: [30.000000000001, 0.0]
  compliance: 1.0000000000000002
  fixed: true
- name: J2
  position: [-2003380617127.6936, 1305996397289.1948]
  compliance: 2.6936799390314277e-25
  fixed: false
- name: J3
  position: [-2003380617127.6938, -1536579237712.2463]
  compliance: 2.2894597359410773e-25
  fixed: false
# Σ v e eᵀ of the numbers above, exactly; ε against the target (realized when ε ≤ τ)
achieved:
  matrix:
  - [0.9999999999999998, 1.4929287795900195e-16, 1.1739156930323203e-28]
  - [1.4929287795900195e-16, 902.0000000000002, -30.000000000000007]
  - [1.1739156930323203e-28, -30.000000000000007, 1.0000000000000002]
  error: 3.2358070937226694e-16
  tolerance: 1.0e-09
  min_value: 2.2894597359410773e-25
  degeneracy: 2.0134020354077999e+24
  warnings: []
# margins, sensitivities (per ℓ of displacement) and the effect of rounding the values
quality:
  enclosing_radius: 1506952198562.1038
  value_ratio: 4.3678427023699215e+24
  margin: 0.9999999999999996
  sensitivity:
    J1: 1.7320508075688776
    J2: 1.6077037142879449e-12
    J3: 1.512939682864783e-12
  rounding:
    digits: 3
    values: [1.0, 2.69e-25, 2.29e-25]
    error: 0.0013661381881735506
# the paper's construction (Secs. 5.1-5.3) as this mechanism instantiates it
construction:
  roles: null
  lines:
    l12:
      point: [8.946907121921, 13.724433198109065]
      direction: [-0.8377169943379703, 0.546104602981294]
    l13:
      point: [11.111625101979058, -14.487254420781449]
      direction: [-0.7934812515747994, -0.6085946955070259]
    l23: null
  points:
    T12: null
    T13: null
    T23: [30.000000000000995, -4.287109292249629e-29]
  ratio: null
  statement: "three joints: each T_ij = C·w_ij (w_ij the line through J_i and J_j) is the third joint"
# what produced it: the seed and the sampler settings
seed: 0
settings:
  components: 3
  objective: spread
written_by: csynth 0.1.0
