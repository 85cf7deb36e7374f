# Remote-centre-compliance device with the compliance centre at the peg tip, built as a parallel
# suspension of five springs (elastomer shear pads) between the robot flange and the peg holder.
# Frame: origin at the flange centre, y along the peg axis (pointing back to the robot), x lateral.
# Units: mm and N (stiffness entries in N/mm, N and N·mm/rad).
# The peg tip is 150 mm below the flange. In that centre frame the device has
# K0 = diag(40 N/mm lateral, 300 N/mm axial, 8e4 N·mm/rad (80 N·m/rad));
# below is K = T⁻ᵀ K0 T⁻¹ with T the translation to (0, -150) mm (ℓ = 48 mm, κ = 7.5).
# As in the classic RCC, two inclined pads are already placed: their axes run from the flange
# edge (x = ∓40 mm) through the peg tip.
mechanism: parallel
stiffness:
  - [  40,   0,   6000]
  - [   0, 300,      0]
  - [6000,   0, 980000]
fixed:
  S1: {point: [-40, 0], direction: [40, -150]}
  S5: {point: [40, 0], direction: [-40, -150]}
units: {length: mm, force: N}
