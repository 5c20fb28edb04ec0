# sweep results/relaxation/paper/grow_1.0.sweep.yaml (base /work/main/results/relaxation/paper/../../../configs/paper.yaml); rerun with taichi-crusher sweep --resume
sweep:
  base: ../../../configs/paper.yaml
  mode: product
  axes: {}
  seeds:
  - 1
  - 2
  - 3
  set:
    numerics.kernel_mode: serial
    breakage.relaxation: grow
    breakage.grow_speed_m_s: 1.0
cases:
- case: case_000
  seed: 1
- case: case_001
  seed: 2
- case: case_002
  seed: 3
