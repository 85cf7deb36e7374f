# A compact mount, stiff in rotation: translational stiffnesses 20 and 10 N/mm (at 30°) about
# (40, 10) mm and 5e4 N·mm/rad in rotation (l = 86.6 mm), inside a disk of radius 25 mm about that
# centre. Line springs alone cannot fit it (they need a disk of at least 42.2 mm: csynth says
# "impossible"); a torsional spring takes the rotation, so the last two slots may each be a line or
# a torsional spring (LT) and csynth picks the mix: two line springs through the centre and a
# torsional spring. The two springs cross at the centre (csynth warns): mount them in two planes.
# Units: mm and N.
mechanism: parallel
units: {length: mm, force: N}
stiffness: {centre: [40, 10], translational: [20, 10], angle: 30, rotational: 50000}
types: [L, LT, LT]
workspace: {disk: {centre: [40, 10], radius: 25}}
seed: 0
