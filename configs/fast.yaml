# The paper's case with the fast settings used for the sweeps in results/:
# everything as configs/paper.yaml except a 70x softer ball (E = 1 GPa, so a
# dt 8.4x longer). The error this costs is measured in results/ (issue 7 work);
# here it is a stated assumption.
scene: crusher
feed: {n: 200, d_min_mm: 14, d_max_mm: 28, seed: 1}
material: {youngs_modulus_gpa: 1.0}
breakage: {relaxation: grow, grow_speed_m_s: 0.5, seed: 1}
settle: {max_time_s: 0.3}
stop: {time_s: 5.0, stall_s: 0.5}
output: {every_s: 0.02}
