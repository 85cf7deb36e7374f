# XY-θ flexure stage (a precision positioning stage on five wire/leaf flexures).
# Frame: origin at the corner of the base plate, x and y along its edges.
# Units: mm and N (stiffness entries in N/mm, N and N·mm/rad).
# The stiffness centre is the stage centre at (30, 20) mm. In that centre frame
# K0 = diag(12 N/mm, 15 N/mm, 2e4 N·mm/rad); below is K = T⁻ᵀ K0 T⁻¹ with T the translation
# to (30, 20) mm (ℓ = 55 mm, κ = 1.25). Two flexures are fixed by the layout: S1 along the
# bottom edge (y = 0), S5 along the left edge (x = 0).
mechanism: parallel
stiffness:
  - [  12,   0,  -240]
  - [   0,  15,   450]
  - [-240, 450, 38300]
fixed:
  S1: {point: [30, 0], direction: [1, 0]}
  S5: {point: [0, 20], direction: [0, 1]}
units: {length: mm, force: N}
