# csynth mechanism file (docs/formats.md): achieved and quality are recomputed from the numbers as written
mechanism: parallel
units:
  length: m
  force: N
  stiffness: N/m
# the behaviour to realize, as the spec gave it; its centre, characteristic length ℓ and κ
target:
  stiffness:
  - [6.0, -4.0, 2.0]
  - [-4.0, 12.0, 10.0]
  - [2.0, 10.0, 18.0]
  centre: [1.2142857142857142, -1.1428571428571428]
  characteristic_length: 1.0714285714285712
  kappa: 3.499999999999999
# S1..Sn: a point on the axis, its unit direction, the stiffness and two mounting points
springs:
- name: S1
  point: [1.0, -1.1428571428571428]
  direction: [-1.2140535317058197e-16, -1.0]
  stiffness: 4.666666666666665
  fixed: false
  attachments:
  - [1.0, -0.6071428571428572]
  - [0.9999999999999999, -1.6785714285714284]
- name: S2
  point: [0.7000000000000002, -1.4]
  direction: [0.447213595499958, -0.8944271909999159]
  stiffness: 1.6666666666666652
  fixed: false
  attachments:
  - [0.46042128812502275, -0.9208425762500452]
  - [0.9395787118749777, -1.8791574237499546]
- name: S3
  point: [2.0, -1.1428571428571428]
  direction: [4.856214126823279e-17, 1.0]
  stiffness: 3.1428571428571432
  fixed: false
  attachments:
  - [2.0, -1.6785714285714284]
  - [2.0, -0.6071428571428572]
- name: S4
  point: [1.1235294117647059, -1.2487394957983193]
  direction: [0.7592566023652967, -0.6507913734559685]
  stiffness: 6.746031746031742
  fixed: false
  attachments:
  - [0.7167848033547256, -0.9001012600183362]
  - [1.5302740201746863, -1.5973777315783024]
- name: S5
  point: [1.2142857142857142, -0.4999999999999999]
  direction: [1.0, 6.867723879941301e-17]
  stiffness: 1.7777777777777775
  fixed: false
  attachments:
  - [0.6785714285714286, -0.49999999999999994]
  - [1.7499999999999998, -0.49999999999999983]
# Σ v e eᵀ of the numbers above, exactly; ε against the target (realized when ε ≤ τ)
achieved:
  matrix:
  - [5.999999999999997, -3.9999999999999964, 2.0000000000000004]
  - [-3.9999999999999964, 11.999999999999995, 10.0]
  - [2.0000000000000004, 10.0, 18.000000000000004]
  error: 7.371789497624715e-16
  tolerance: 1.0e-09
  min_value: 1.6666666666666652
  degeneracy: 2.7755575615628914e-16
  warnings:
  - "degenerate configuration: S2, S4, S5 are concurrent or parallel (degeneracy ≈ 0 < 0.001); the chosen construction is singular (Section 5.3): values are unique but some Eq. 25/26 pairings are 0/0"
  - springs S1 and S4 cross at (1, -1.143) m (their segments between attachments)
# margins, sensitivities (per ℓ of displacement) and the effect of rounding the values
quality:
  enclosing_radius: 0.8855182244637345
  value_ratio: 4.047619047619048
  margin: 0.2733333333333331
  sensitivity:
    S1: 1.2165151389911677
    S2: 0.670154318135083
    S3: 1.6836734693877549
    S4: 1.5142444035357236
    S5: 0.9218546344217394
  rounding:
    digits: 3
    values: [4.67, 1.67, 3.14, 6.75, 1.78]
    error: 0.0011128869098288845
# the paper's construction (Secs. 5.1-5.3) as this mechanism instantiates it
construction:
  roles:
    S1: S1
    S2: S2
    S3: S3
    S4: S4
    S5: S5
  lines:
    l5:
      point: [5.551115123125785e-17, -0.5000000000000001]
      direction: [1.0, 1.1102230246251568e-16]
    w12:
      point: [0.3333333333333335, 0.3333333333333334]
      direction: [-0.7071067811865475, 0.7071067811865476]
    w34:
      point: [0.9, -0.30000000000000004]
      direction: [-0.31622776601683794, -0.9486832980505138]
    w23:
      point: [-0.10000000000000002, -0.7]
      direction: [-0.9899494936611665, 0.14142135623730953]
    l_t:
      point: [-0.21362940275650844, -0.830781010719755]
      direction: [-0.9684929325968495, 0.24904103981061848]
  points:
    T12: [1.0, -1.9999999999999998]
    T34: [2.0, -2.0]
    T23: [2.0, -3.9999999999999996]
    T14: [1.0, -1.142857142857143]
  ratio: -6.222222222222222
# what produced it: the seed and the sampler settings
seed: 0
settings:
  components: 5
  objective: spread
  min_spring_length: 0.2678571428571428
  construction:
    T12: [1.0, -2.0]
    T34: [2.0, -2.0]
    T23: [2.0, -4.0]
    l5:
      point: [0.0, -0.5]
      direction: [1.0, 0.0]
    T14:
      x: 1.0
written_by: csynth 0.1.0
