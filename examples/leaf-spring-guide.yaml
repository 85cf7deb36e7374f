# Linear guide of leaf springs: free to translate along x, stiff across it and in rotation (a
# stiffness of rank 2 whose range holds the couple). Three parallel springs along y, at x = -20, 0
# and 20 mm, realize it; csynth chooses its own three. Units: mm and N (N/mm, N, N·mm/rad).
mechanism: parallel
units: {length: mm, force: N}
stiffness:
  - [0.0, 0.0, 0.0]
  - [0.0, 200.0, 0.0]
  - [0.0, 0.0, 40000.0]
rank: 2
components: 3
seed: 0
