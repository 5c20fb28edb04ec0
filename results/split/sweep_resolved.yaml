# sweep /work/sw/configs/sweeps/split.yaml (base /work/sw/configs/sweeps/../fast.yaml); rerun with taichi-crusher sweep --resume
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
  set: {}
cases:
- case: case_000
  seed: 1
  breakage.split: triple
- case: case_001
  seed: 2
  breakage.split: triple
- case: case_002
  seed: 1
  breakage.split: equal
- case: case_003
  seed: 2
  breakage.split: equal
