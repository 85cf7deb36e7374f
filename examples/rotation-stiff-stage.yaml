# A near-translational XY stage: principal compliances 0.01 and 0.005 mm/N about (30, 20) mm, and
# stiff in rotation (1e-6 rad/(N·mm), l = 122 mm). Revolute joints alone would spread some 280 mm
# from the centre; one revolute joint at the centre and two prismatic (parallelogram) joints realize
# it exactly, inside a 10 mm box. Units: mm and N.
mechanism: serial
units: {length: mm, force: N}
compliance: {centre: [30, 20], translational: [0.01, 0.005], angle: 0, rotational: 1.0e-6}
types: [R, P, P]
workspace: {box: {min: [25, 15], max: [35, 25]}}
seed: 0
