# sweep configs/sweeps/choke_hertz.yaml (base /work/wR3/configs/sweeps/../choke.yaml); rerun with taichi-crusher sweep --resume
sweep:
  base: ../choke.yaml
  mode: product
  axes:
    contact.model:
    - hertz_mindlin
  seeds:
  - 1
  set:
    material.youngs_modulus_gpa: 70.0
    material.poisson_ratio: 0.25
    contact.wall_youngs_modulus_gpa: 210
    contact.wall_poisson_ratio: 0.3
    stop.time_s: 20.0
cases:
- case: case_000
  seed: 1
  contact.model: hertz_mindlin
