# The engine's settling-box scene: the paper's feed (14-28 mm) settling in a box.
# taichi-crusher run configs/settle_box.yaml --out out/settle_box
# Units as the key names say (mm, GPa).
scene: settle
box_mm: [150, 150, 400]
feed:
  n: 300
  d_min_mm: 14
  d_max_mm: 28
  seed: 1
material:
  density: 2650
  youngs_modulus_gpa: 70
contact:
  damping_ratio: 0.11
  friction: 0.37
  wall_friction: 0.37
numerics:
  dt_safety: 0.2
  kernel_mode: auto
stop:
  time_s: 0.6
  kinetic_ratio: 1.0e-6
output:
  every_s: 0.02
