# Remote-centre (virtual pivot) suspension: free to rotate about a pivot 40 mm above the base,
# stiff in translation (a stiffness of rank 2). Three line springs whose axes meet at the pivot
# (0, 40) realize it, each mounted along its axis clear of the pivot. Units: mm and N (N/mm, N, N·mm/rad).
mechanism: parallel
units: {length: mm, force: N}
stiffness:
  - [300.0, 0.0, -12000.0]
  - [0.0, 150.0, 0.0]
  - [-12000.0, 0.0, 480000.0]
rank: 2
components: 3
seed: 0
