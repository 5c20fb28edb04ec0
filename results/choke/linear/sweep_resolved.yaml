# sweep /work/main/configs/sweeps/choke_linear.yaml (base /work/main/configs/sweeps/../choke.yaml); rerun with taichi-crusher sweep --resume
sweep:
  base: ../choke.yaml
  mode: product
  axes:
    motion.speed_rpm:
    - 150
    - 500
  seeds:
  - 1
  set:
    contact.model: linear
    stop.time_s: 20.0
cases:
- case: case_000
  seed: 1
  motion.speed_rpm: 150
- case: case_001
  seed: 1
  motion.speed_rpm: 500
