base: ../configs/paper.yaml
seeds:
- 1
- 2
- 3
set:
  material.youngs_modulus_gpa: 1.0
  numerics.dt_safety: 0.4
