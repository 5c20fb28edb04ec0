base: ../../configs/paper.yaml
axes:
  motion.speed_rpm:
  - 350
seeds:
- 1
- 2
- 3
set:
  numerics.kernel_mode: serial
  numerics.dt_safety: 0.5
