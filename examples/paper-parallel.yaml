# Huang & Schimmels (2019), Section 6.2: a five-spring parallel mechanism from the paper's own
# construction choices. Reproduces k = (14/3, 5/3, 22/7, 425/63, 16/9) N/m
# = (4.6666667, 1.6666667, 3.1428571, 6.7460317, 1.7777778) (the paper prints 4.6677, ...).
# This configuration is singular (S2, S4, S5 meet at (0.25, -0.5); S1 ∥ S3): csynth writes it
# with a warning, as the user chose it; it never chooses such a mechanism itself.
mechanism: parallel
stiffness:             # K of Eq. 67
  - [6, -4, 2]
  - [-4, 12, 10]
  - [2, 10, 18]
construction:
  T12: [1, -2]
  T34: [2, -2]
  l5: {point: [0, -0.5], direction: [1, 0]}     # the horizontal line y = -0.5
  T23: [2, -4]
  T14: {x: 1}                                   # where l_t meets x = 1, so S1 is vertical
units: {length: m, force: N}
