# sweep /work/main/configs/sweeps/weibull_modulus.yaml (base /work/main/configs/sweeps/../fast.yaml); rerun with taichi-crusher sweep --resume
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
  - 3
  - 4
  - 5
  set: {}
cases:
- case: case_000
  seed: 1
  breakage.weibull_modulus: 2.65
- case: case_001
  seed: 2
  breakage.weibull_modulus: 2.65
- case: case_002
  seed: 3
  breakage.weibull_modulus: 2.65
- case: case_003
  seed: 4
  breakage.weibull_modulus: 2.65
- case: case_004
  seed: 5
  breakage.weibull_modulus: 2.65
- case: case_005
  seed: 1
  breakage.weibull_modulus: 2.95
- case: case_006
  seed: 2
  breakage.weibull_modulus: 2.95
- case: case_007
  seed: 3
  breakage.weibull_modulus: 2.95
- case: case_008
  seed: 4
  breakage.weibull_modulus: 2.95
- case: case_009
  seed: 5
  breakage.weibull_modulus: 2.95
- case: case_010
  seed: 1
  breakage.weibull_modulus: 5.0
- case: case_011
  seed: 2
  breakage.weibull_modulus: 5.0
- case: case_012
  seed: 3
  breakage.weibull_modulus: 5.0
- case: case_013
  seed: 4
  breakage.weibull_modulus: 5.0
- case: case_014
  seed: 5
  breakage.weibull_modulus: 5.0
