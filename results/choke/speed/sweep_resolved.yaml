# sweep /work/main/configs/sweeps/choke_speed.yaml (base /work/main/configs/sweeps/../choke.yaml); rerun with taichi-crusher sweep --resume
sweep:
  base: ../choke.yaml
  mode: product
  axes:
    motion.speed_rpm:
    - 150
    - 200
    - 250
    - 300
    - 350
    - 400
    - 500
  seeds:
  - 1
  - 2
  - 3
  set:
    stop.time_s: 20.0
cases:
- case: case_000
  seed: 1
  motion.speed_rpm: 150
- case: case_001
  seed: 2
  motion.speed_rpm: 150
- case: case_002
  seed: 3
  motion.speed_rpm: 150
- case: case_003
  seed: 1
  motion.speed_rpm: 200
- case: case_004
  seed: 2
  motion.speed_rpm: 200
- case: case_005
  seed: 3
  motion.speed_rpm: 200
- case: case_006
  seed: 1
  motion.speed_rpm: 250
- case: case_007
  seed: 2
  motion.speed_rpm: 250
- case: case_008
  seed: 3
  motion.speed_rpm: 250
- case: case_009
  seed: 1
  motion.speed_rpm: 300
- case: case_010
  seed: 2
  motion.speed_rpm: 300
- case: case_011
  seed: 3
  motion.speed_rpm: 300
- case: case_012
  seed: 1
  motion.speed_rpm: 350
- case: case_013
  seed: 2
  motion.speed_rpm: 350
- case: case_014
  seed: 3
  motion.speed_rpm: 350
- case: case_015
  seed: 1
  motion.speed_rpm: 400
- case: case_016
  seed: 2
  motion.speed_rpm: 400
- case: case_017
  seed: 3
  motion.speed_rpm: 400
- case: case_018
  seed: 1
  motion.speed_rpm: 500
- case: case_019
  seed: 2
  motion.speed_rpm: 500
- case: case_020
  seed: 3
  motion.speed_rpm: 500
