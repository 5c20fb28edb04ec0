# sweep ../results/fidelity_memory/E70_dt05_speed_hi.sweep.yaml (base /work/wR3/results/fidelity_memory/../../configs/paper.yaml); rerun with taichi-crusher sweep --resume
sweep:
  base: ../../configs/paper.yaml
  mode: product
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
cases:
- case: case_000
  seed: 1
  motion.speed_rpm: 350
- case: case_001
  seed: 2
  motion.speed_rpm: 350
- case: case_002
  seed: 3
  motion.speed_rpm: 350
