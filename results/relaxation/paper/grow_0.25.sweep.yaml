base: ../../../configs/paper.yaml
seeds:
- 1
- 2
- 3
set:
  numerics.kernel_mode: serial
  breakage.relaxation: grow
  breakage.grow_speed_m_s: 0.25
