# resolved configuration of this run (rerun with taichi-crusher run)
scene: crusher
geometry:
  feed_opening_mm: 55.0
  css_mm: 15.0
  throw_mm: 4.5
  bite_angle_deg: 20.0
  cone_angle_deg: 45.0
  eccentric_angle_deg: 2.0
  parallel_length_mm: 50.0
  mantle_bottom_diameter_mm: 300.0
  eccentric_offset: s
motion:
  speed_rpm: 150.0
  spin: paper
  spin_rpm: 0.0
feed:
  n: 200
  d_min_mm: 14.0
  d_max_mm: 28.0
  seed: 1
  mode: choke
  choke_level_mm: 60.0
  top_up_every_s: 0.01
  psd_sizes_mm: null
  psd_passing_pct: null
material:
  density: 2650.0
  youngs_modulus_gpa: 70.0
  stiffness_ratio: 1.0
  poisson_ratio: 0.25
contact:
  damping_ratio: 0.11
  friction: 0.37
  wall_friction: 0.37
  wall_stiffness: 10000000000000.0
  local_damping: 0.0
  model: linear
  wall_youngs_modulus_gpa: 210.0
  wall_poisson_ratio: 0.3
  reference_speed_m_s: 5.0
breakage:
  enabled: true
  criterion: q
  split: triple
  sigma0_ref_mpa: 18.2
  d0_mm: 28.0
  size_exponent_b: -1.1
  weibull_modulus: 2.65
  d_min_mm: 4.0
  relaxation: memory
  freeze_max_cycles: 5000
  freeze_energy_tolerance: 1.0
  grow_speed_m_s: 0.5
  seed: 1
  max_events: null
numerics:
  dt: null
  dt_safety: 0.5
  skin_ratio: 0.2
  kernel_mode: auto
  arch: cpu
  precision: f64
  threads: 1
  max_speed_m_s: 50.0
settle:
  max_time_s: 0.6
  kinetic_ratio: 0.001
stop:
  time_s: 20.0
  stall_s: 1.0
output:
  every_s: 0.01
  sieves_mm:
  - 1.0
  - 1.18
  - 1.4
  - 1.7
  - 2.0
  - 2.36
  - 2.8
  - 3.35
  - 4.0
  - 4.75
  - 5.6
  - 6.7
  - 8.0
  - 9.5
  - 11.2
  - 13.2
  - 16.0
  - 19.0
  - 22.4
  - 26.5
  - 31.5
  snapshot_every_s: null
  checkpoint_every_s: null
  checkpoint_every_wall_s: 600.0
  energy_ledger: false
steady:
  batch_gyrations: 1
  min_batches: 10
  window_gyrations: 20
