# A tiny crusher case for the sweep tests: 8 soft, weak balls (breakage on,
# sigma0 0.2 MPa, grow relaxation), half a second of mantle motion.
scene: crusher
feed: {n: 8, d_min_mm: 16, d_max_mm: 22, seed: 1}
material: {youngs_modulus_gpa: 0.05}
breakage: {sigma0_ref_mpa: 0.2, relaxation: grow, grow_speed_m_s: 0.5}
settle: {max_time_s: 0.15}
stop: {time_s: 0.4, stall_s: 0.4}
output: {every_s: 0.05}
