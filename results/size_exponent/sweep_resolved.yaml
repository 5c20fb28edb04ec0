# sweep /work/sw/configs/sweeps/size_exponent.yaml (base /work/sw/configs/sweeps/../fast.yaml); rerun with taichi-crusher sweep --resume
sweep:
  base: ../fast.yaml
  mode: product
  axes:
    breakage.size_exponent_b:
    - -0.5
    - -1.1
    - -1.7
  seeds:
  - 1
  - 2
  set: {}
cases:
- case: case_000
  seed: 1
  breakage.size_exponent_b: -0.5
- case: case_001
  seed: 2
  breakage.size_exponent_b: -0.5
- case: case_002
  seed: 1
  breakage.size_exponent_b: -1.1
- case: case_003
  seed: 2
  breakage.size_exponent_b: -1.1
- case: case_004
  seed: 1
  breakage.size_exponent_b: -1.7
- case: case_005
  seed: 2
  breakage.size_exponent_b: -1.7
