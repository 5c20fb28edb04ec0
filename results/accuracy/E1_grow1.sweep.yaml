base: ../configs/paper.yaml
seeds:
- 1
- 2
- 3
set:
  material.youngs_modulus_gpa: 1.0
  breakage.grow_speed_m_s: 1.0
