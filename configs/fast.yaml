# The fast preset (what the sweeps in results/ use): everything as
# configs/paper.yaml except a 14x softer ball (E = 5 GPa instead of 70) and a
# time step of 0.5 instead of 0.2 of the critical one. Chosen with relaxation
# 'grow' on one case (results/accuracy/, made at 97f619e: stale). With the
# default relaxation 'expand' (results/relaxation/, seeds 1-3) it gives P50
# 16.7 mm and 229 events against 16.5 mm and 277 events at the paper's
# fidelity: whether it keeps the sweeps' effects is the issue "Every paper
# finding checked at the paper's fidelity...".
scene: crusher
feed: {n: 200, d_min_mm: 14, d_max_mm: 28, seed: 1}
material: {youngs_modulus_gpa: 5.0}
breakage: {relaxation: expand, seed: 1}
numerics: {dt_safety: 0.5}
settle: {max_time_s: 0.3}
stop: {time_s: 5.0, stall_s: 0.5}
output: {every_s: 0.02}
