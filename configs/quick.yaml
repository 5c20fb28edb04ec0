# Quick default case for the README's main command (under a minute on 2 cores):
# the paper's chamber (Table 1, CSS 15 mm, 300 rpm) and feed (200 balls of
# 14-28 mm) with breakage (Table 4 strengths, triple split, expand relaxation),
# with the fast preset of configs/fast.yaml: E = 5 GPa (14x softer than the
# paper's rock) and dt = 0.5 of the critical step (with expand: P50 16.7 mm
# against 16.5 at the full-fidelity configs/paper.yaml, in about a tenth of its
# CPU time; results/relaxation/). Units as the key names say (mm, deg, rpm, GPa).
# ParaView snapshots every 0.05 s of simulated time (drop snapshot_every_s: none).
scene: crusher
geometry: {css_mm: 15}
motion: {speed_rpm: 300}
feed: {n: 200, d_min_mm: 14, d_max_mm: 28, seed: 1}
material: {density: 2650, youngs_modulus_gpa: 5.0}
breakage: {enabled: true, split: triple, relaxation: expand}
numerics: {dt_safety: 0.5}
settle: {max_time_s: 0.3}
stop: {time_s: 3.0, stall_s: 0.5}
output: {every_s: 0.02, snapshot_every_s: 0.05}   # ParaView: out/quick/snapshots.pvd
