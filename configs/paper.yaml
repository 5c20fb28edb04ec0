# The paper's case at its own fidelity: Table 1 chamber (CSS 15 mm, 300 rpm),
# 200 balls of 14-28 mm, Table 4 material and strengths (E = 70 GPa, triple split,
# q criterion). Relaxation: 'memory' (fragments at full size where the split
# puts them, each contact they are born with pushing only beyond its birth overlap:
# no knob, no energy injected; docs/breakage.md says why it is the default); set
# breakage.relaxation: freeze for the paper's own freeze state, or expand or grow.
# Units as the key names say (mm, deg, rpm, GPa, MPa).
scene: crusher
geometry:
  feed_opening_mm: 55
  css_mm: 15
  throw_mm: 4.5
  bite_angle_deg: 20
  cone_angle_deg: 45
  eccentric_angle_deg: 2
  parallel_length_mm: 50
  mantle_bottom_diameter_mm: 300
motion: {speed_rpm: 300, spin: paper}
feed: {n: 200, d_min_mm: 14, d_max_mm: 28, seed: 1}
material: {density: 2650, youngs_modulus_gpa: 70}
contact: {damping_ratio: 0.11, friction: 0.37, wall_friction: 0.37}
breakage:
  enabled: true
  criterion: q
  split: triple
  sigma0_ref_mpa: 18.2
  d0_mm: 28
  size_exponent_b: -1.1
  weibull_modulus: 2.65
  d_min_mm: 4
  relaxation: memory
  seed: 1
numerics: {dt_safety: 0.2}
settle: {max_time_s: 0.3}
stop: {time_s: 5.0, stall_s: 0.5}
output: {every_s: 0.02}
