# sweep /work/sw/configs/sweeps/weibull_modulus.yaml (base /work/sw/configs/sweeps/../fast.yaml); rerun with taichi-crusher sweep --resume
sweep:
  base: ../fast.yaml
  mode: product
  axes:
    breakage.weibull_modulus:
    - 2.65
    - 2.95
    - 5.0
  seeds:
  - 1
  - 2
  set: {}
cases:
- case: case_000
  seed: 1
  breakage.weibull_modulus: 2.65
- case: case_001
  seed: 2
  breakage.weibull_modulus: 2.65
- case: case_002
  seed: 1
  breakage.weibull_modulus: 2.95
- case: case_003
  seed: 2
  breakage.weibull_modulus: 2.95
- case: case_004
  seed: 1
  breakage.weibull_modulus: 5.0
- case: case_005
  seed: 2
  breakage.weibull_modulus: 5.0
