# Compliant gripper pad (a fingertip pad that conforms to the part), realized as a serial chain
# of five flexure pivots; the behaviour is given as the pad's measured stiffness.
# Frame: origin at the centre of the pad's base, y normal to the pad (into the part), x shear.
# Units: mm and N (stiffness entries in N/mm, N and N·mm/rad).
# The stiffness centre is the contact point on the pad surface, 12 mm above the base. In that
# centre frame K0 = diag(3 N/mm shear, 8 N/mm normal, 600 N·mm/rad); below is K = T⁻ᵀ K0 T⁻¹
# with T the translation to (0, 12) mm (ℓ = 17 mm, κ = 2.7).
mechanism: serial
stiffness:
  - [  3, 0,  -36]
  - [  0, 8,    0]
  - [-36, 0, 1032]
units: {length: mm, force: N}
