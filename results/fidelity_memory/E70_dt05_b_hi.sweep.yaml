base: ../../configs/paper.yaml
axes:
  breakage.size_exponent_b:
  - -1.7
seeds:
- 1
- 2
- 3
set:
  numerics.kernel_mode: serial
  numerics.dt_safety: 0.5
