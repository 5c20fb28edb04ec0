# The sweep preset (what the sweeps in results/ use): configs/paper.yaml with the
# time step at 0.5 of the critical one instead of 0.2, the paper's stiffness kept
# (E = 70 GPa). Chosen on effects, not on one case (results/fidelity/, "The preset
# for the sweeps"; bench/fidelity.py, 3 seeds at each extreme setting of the six
# sweeps, with relaxation expand, the default then; chosen again with memory by the
# rerun of results/, results/README.md): it kept every finding that the paper's
# fidelity shows, with its fines (% passing 8 mm and at the finest sieve) inside the
# paper's seed ranges at every setting, at 2.5x less CPU time. The softer candidates
# are faster but make too few fines: E = 40 GPa (3.8x) at CSS 12 mm and b -1.7, E = 20
# (5.8x) and E = 10 (9.5x) at most settings; E = 5 (the old preset, measured at
# b069ddf) also lost the css, sigma0 and b findings on the fines; a softer rock
# re-breaks fewer fragments at one wall (results/paper_checks.md, "What a softer
# preset changes").
scene: crusher
feed: {n: 200, d_min_mm: 14, d_max_mm: 28, seed: 1}
material: {youngs_modulus_gpa: 70.0}
breakage: {relaxation: memory, seed: 1}
numerics: {dt_safety: 0.5}
settle: {max_time_s: 0.3}
stop: {time_s: 5.0, stall_s: 0.5}
output: {every_s: 0.02}
