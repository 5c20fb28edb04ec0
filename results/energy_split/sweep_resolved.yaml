# sweep configs/sweeps/energy_split.yaml (base /work/main/configs/sweeps/../paper.yaml); rerun with taichi-crusher sweep --resume
sweep:
  base: ../paper.yaml
  mode: product
  axes:
    contact.model:
    - hertz_mindlin
    - linear
  seeds:
  - 1
  - 2
  - 3
  set:
    material.poisson_ratio: 0.25
    contact.wall_youngs_modulus_gpa: 210
    contact.wall_poisson_ratio: 0.3
    output.energy_ledger: true
    numerics.kernel_mode: serial
cases:
- case: case_000
  seed: 1
  contact.model: hertz_mindlin
- case: case_001
  seed: 2
  contact.model: hertz_mindlin
- case: case_002
  seed: 3
  contact.model: hertz_mindlin
- case: case_003
  seed: 1
  contact.model: linear
- case: case_004
  seed: 2
  contact.model: linear
- case: case_005
  seed: 3
  contact.model: linear
