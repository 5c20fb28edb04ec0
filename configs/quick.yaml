# Default case for the README's main command (the 2-core AMD EPYC VM: results/quick/):
# the paper's chamber (Table 1, CSS 15 mm, 300 rpm) and feed (200 balls of
# 14-28 mm) with breakage (Table 4 strengths, triple split, fragments at full size:
# relaxation memory), with the sweep preset of configs/fast.yaml: Hertz-Mindlin
# contacts at the paper's E = 70 GPa and dt = 0.5 of the critical step
# (results/fidelity_memory/: every finding the linear law keeps, about 15x less CPU
# than configs/paper.yaml). Units as the key names say (mm, deg, rpm, GPa).
# ParaView snapshots every 0.05 s of simulated time (drop snapshot_every_s: none).
scene: crusher
geometry: {css_mm: 15}
motion: {speed_rpm: 300}
feed: {n: 200, d_min_mm: 14, d_max_mm: 28, seed: 1}
material: {density: 2650, youngs_modulus_gpa: 70.0}
contact: {model: hertz_mindlin}
breakage: {enabled: true, split: triple, relaxation: memory}
numerics: {dt_safety: 0.5}
settle: {max_time_s: 0.3}
stop: {time_s: 3.0, stall_s: 0.5}
output: {every_s: 0.02, snapshot_every_s: 0.05}   # ParaView: out/quick/balls.pvd, walls.pvd
