# sweep ../results/fidelity_memory/E70_dt05_css_hi.sweep.yaml (base /work/main/results/fidelity_memory/../../configs/paper.yaml); rerun with taichi-crusher sweep --resume
sweep:
  base: ../../configs/paper.yaml
  mode: product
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
cases:
- case: case_000
  seed: 1
  geometry.css_mm: 18
- case: case_001
  seed: 2
  geometry.css_mm: 18
- case: case_002
  seed: 3
  geometry.css_mm: 18
