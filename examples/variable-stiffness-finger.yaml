# Variable-stiffness robot finger, one setting of its stiffness (antagonistic springs preloaded
# to the middle of their range), as a parallel suspension of five springs at the fingertip.
# Frame: origin at the knuckle, y along the finger, x the grasp normal.
# Units: mm and N (stiffness entries in N/mm, N and N·mm/rad).
# The stiffness centre is the fingertip contact, 45 mm from the knuckle. In that centre frame
# the translational block is [[0.8, 0.3], [0.3, 2.4]] N/mm (principal axes about 10° off the
# finger) and the rotational stiffness 150 N·mm/rad; below is K = T⁻ᵀ K0 T⁻¹ with T the
# translation to (0, 45) mm (ℓ = 16 mm, κ = 3.3). No spring is placed in advance.
mechanism: parallel
stiffness:
  - [0.8,   0.3,   -36]
  - [0.3,   2.4, -13.5]
  - [-36, -13.5,  1770]
seed: 3
units: {length: mm, force: N}
