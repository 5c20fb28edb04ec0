# The sweep preset (what the batch sweeps in results/ use): configs/paper.yaml with
# Hertz-Mindlin contacts instead of PFC's linear springs, at the same E = 70 GPa (nu 0.25
# for granite, walls of steel: E 210 GPa, nu 0.3, the defaults) and the time step at 0.5
# of the critical one instead of 0.2. Chosen on effects, not on one case
# (results/fidelity_memory/, "The preset for the sweeps"; bench/fidelity.py, 3 seeds at
# each extreme setting of the six sweeps, fragments at full size): it keeps every finding
# the best linear candidate (the paper's law at dt 0.5, E70_dt05) keeps, and b, which
# that one loses, at about 15x less CPU time than the paper's fidelity (E70_dt05: 2.5x).
# Its fines differ by the law (Hertz's softer contacts re-break fewer fragments): they
# are reported there, not required (issue 29 item 7). paper.yaml keeps the paper's
# linear law.
scene: crusher
feed: {n: 200, d_min_mm: 14, d_max_mm: 28, seed: 1}
material: {youngs_modulus_gpa: 70.0}
contact: {model: hertz_mindlin}
breakage: {relaxation: memory, seed: 1}
numerics: {dt_safety: 0.5}
settle: {max_time_s: 0.3}
stop: {time_s: 5.0, stall_s: 0.5}
output: {every_s: 0.02}
