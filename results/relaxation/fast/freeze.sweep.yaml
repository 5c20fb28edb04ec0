base: ../../../configs/paper.yaml
seeds:
- 1
- 2
- 3
set:
  material.youngs_modulus_gpa: 5
  numerics.dt_safety: 0.5
  numerics.kernel_mode: serial
  breakage.relaxation: freeze
