base: ../../configs/paper.yaml
axes:
  breakage.weibull_modulus:
  - 5.0
seeds:
- 1
- 2
- 3
set:
  numerics.kernel_mode: serial
  numerics.dt_safety: 0.5
