# A spatial remote-centre-compliance (RCC) device, the 6×6 version of rcc-peg-tip.yaml: a parallel
# suspension of six line springs (elastomer pads) between the robot flange and the peg holder, whose
# compliance centre is the peg tip, so that a lateral or angular misalignment at the hole's chamfer
# is corrected without jamming.
# Frame: origin at the flange centre, z along the peg axis pointing back to the robot; the peg tip
# is 150 mm below the flange, p₀ = (0, 0, -150) mm. Units: mm and N.
# In the centre frame the device has K₀ = diag(40, 40, 300 N/mm lateral, lateral, axial;
# 8e4, 8e4, 5e4 N·mm/rad bending, bending, torsion); below is K = Tᵀ K₀ T with T the twist map to
# the peg tip (v_tip = v + ω × p₀). tr(QK) = 0 (no coupling at the centre): line springs realize it
# (`csynth classify` says so, O1).
mechanism: parallel
units: {length: mm, force: N}
stiffness:
  - [   40,    0,   0,      0, -6000,     0]
  - [    0,   40,   0,   6000,     0,     0]
  - [    0,    0, 300,      0,     0,     0]
  - [    0, 6000,   0, 980000,     0,     0]
  - [-6000,    0,   0,      0, 980000,     0]
  - [    0,    0,   0,      0,     0, 50000]
