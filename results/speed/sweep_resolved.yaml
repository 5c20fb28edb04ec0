# sweep /work/sw/configs/sweeps/speed.yaml (base /work/sw/configs/sweeps/../fast.yaml); rerun with taichi-crusher sweep --resume
sweep:
  base: ../fast.yaml
  mode: product
  axes:
    motion.speed_rpm:
    - 200
    - 250
    - 300
    - 350
  seeds:
  - 1
  - 2
  - 3
  set: {}
cases:
- case: case_000
  seed: 1
  motion.speed_rpm: 200
- case: case_001
  seed: 2
  motion.speed_rpm: 200
- case: case_002
  seed: 3
  motion.speed_rpm: 200
- case: case_003
  seed: 1
  motion.speed_rpm: 250
- case: case_004
  seed: 2
  motion.speed_rpm: 250
- case: case_005
  seed: 3
  motion.speed_rpm: 250
- case: case_006
  seed: 1
  motion.speed_rpm: 300
- case: case_007
  seed: 2
  motion.speed_rpm: 300
- case: case_008
  seed: 3
  motion.speed_rpm: 300
- case: case_009
  seed: 1
  motion.speed_rpm: 350
- case: case_010
  seed: 2
  motion.speed_rpm: 350
- case: case_011
  seed: 3
  motion.speed_rpm: 350
