base: ../../configs/paper.yaml
axes:
  geometry.css_mm:
  - 18
seeds:
- 1
- 2
- 3
set:
  numerics.kernel_mode: serial
  numerics.dt_safety: 0.5
