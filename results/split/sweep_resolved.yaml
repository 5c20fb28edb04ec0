# sweep /work/main/configs/sweeps/split.yaml (base /work/main/configs/sweeps/../fast.yaml); rerun with taichi-crusher sweep --resume
sweep:
  base: ../fast.yaml
  mode: product
  axes:
    breakage.split:
    - triple
    - equal
  seeds:
  - 1
  - 2
  - 3
  - 4
  - 5
  set: {}
cases:
- case: case_000
  seed: 1
  breakage.split: triple
- case: case_001
  seed: 2
  breakage.split: triple
- case: case_002
  seed: 3
  breakage.split: triple
- case: case_003
  seed: 4
  breakage.split: triple
- case: case_004
  seed: 5
  breakage.split: triple
- case: case_005
  seed: 1
  breakage.split: equal
- case: case_006
  seed: 2
  breakage.split: equal
- case: case_007
  seed: 3
  breakage.split: equal
- case: case_008
  seed: 4
  breakage.split: equal
- case: case_009
  seed: 5
  breakage.split: equal
