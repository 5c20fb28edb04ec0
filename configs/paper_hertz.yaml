# The paper's case (configs/paper.yaml: Table 1 chamber, CSS 15 mm, 300 rpm, 200 balls
# of 14-28 mm, Table 4 strengths, triple split, memory relaxation, dt 0.2 of the
# critical step) with Hertz-Mindlin contacts in place of PFC's linear springs: the
# rock's E = 70 GPa (Table 4) with nu = 0.25 for granite (range 0.2-0.3, Gercek 2007,
# Int. J. Rock Mech. Min. Sci. 44:1-13), walls of steel (E 210 GPa, nu 0.3), the same
# damping ratio 0.11 (restitution 0.706) and friction 0.37. docs/engine.md states the
# law and its time step; docs/breakage.md when to choose which law.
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
material: {density: 2650, youngs_modulus_gpa: 70, poisson_ratio: 0.25}
contact: {model: hertz_mindlin, damping_ratio: 0.11, friction: 0.37, wall_friction: 0.37,
          wall_youngs_modulus_gpa: 210, wall_poisson_ratio: 0.3}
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
