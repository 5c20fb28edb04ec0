# The fast preset (what the sweeps in results/ use): everything as
# configs/paper.yaml except a 14x softer ball (E = 5 GPa instead of 70) and a
# time step of 0.5 instead of 0.2 of the critical one. Measured against the
# paper's fidelity over three seeds (results/accuracy/, bench/accuracy.py,
# variant E5_dt05): 10.9x faster, product PSD within 1.6 points passing of the
# reference (the reference seeds differ by up to 3.2), P50 -0.03 mm, P80
# -0.35 mm (reference seed ranges 0.17 and 0.63 mm).
scene: crusher
feed: {n: 200, d_min_mm: 14, d_max_mm: 28, seed: 1}
material: {youngs_modulus_gpa: 5.0}
breakage: {relaxation: grow, grow_speed_m_s: 0.5, seed: 1}
numerics: {dt_safety: 0.5}
settle: {max_time_s: 0.3}
stop: {time_s: 5.0, stall_s: 0.5}
output: {every_s: 0.02}
