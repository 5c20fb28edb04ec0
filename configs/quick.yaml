# Quick default case for the README's main command (about a minute on 2 cores).
# The paper's chamber (Table 1, CSS 15 mm, 300 rpm) fed with 100 balls of 6-10 mm,
# finer than the CSS, so they flow through without breakage (breakage: issue 4).
# Units as the key names say (mm, deg, rpm, GPa).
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
motion:
  speed_rpm: 300
  spin: paper
feed:
  n: 100
  d_min_mm: 6
  d_max_mm: 10
  seed: 1
material:
  density: 2650
  youngs_modulus_gpa: 70
contact:
  damping_ratio: 0.11
  friction: 0.37
  wall_friction: 0.37
breakage:
  enabled: false     # breakage in the full crusher run is still being made robust (issue 4)
numerics:
  dt_safety: 0.2
settle:
  max_time_s: 0.3
stop:
  time_s: 3.0
  stall_s: 0.5
output:
  every_s: 0.02
