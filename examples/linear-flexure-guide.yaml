# Linear flexure guide: a carriage on five flexure springs that moves freely along x and is
# 2000 times stiffer across it (an ill-conditioned but ordinary behaviour, κ = 2000).
# Frame: origin at the base's mounting hole, x along the guide. Units: mm and N (stiffness
# entries in N/mm, N and N·mm/rad).
# The stiffness centre is the carriage centre at (60, 25) mm. In that centre frame
# K0 = diag(0.5 N/mm along, 1000 N/mm across, 2e4 N·mm/rad); below is K = T⁻ᵀ K0 T⁻¹ with T the
# translation to (60, 25) mm (ℓ = 200 mm).
mechanism: parallel
stiffness:
  - [  0.5,     0,     -12.5]
  - [    0,  1000,     60000]
  - [-12.5, 60000, 3620312.5]
units: {length: mm, force: N}
