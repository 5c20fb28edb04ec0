# sweep results/relaxation/fast/freeze.sweep.yaml (base /work/main/results/relaxation/fast/../../../configs/paper.yaml); rerun with taichi-crusher sweep --resume
sweep:
  base: ../../../configs/paper.yaml
  mode: product
  axes: {}
  seeds:
  - 1
  - 2
  - 3
  set:
    material.youngs_modulus_gpa: 5
    numerics.dt_safety: 0.5
    numerics.kernel_mode: serial
    breakage.relaxation: freeze
cases:
- case: case_000
  seed: 1
- case: case_001
  seed: 2
- case: case_002
  seed: 3
