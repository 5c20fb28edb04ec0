# sweep /work/sw/configs/sweeps/sigma0.yaml (base /work/sw/configs/sweeps/../fast.yaml); rerun with taichi-crusher sweep --resume
sweep:
  base: ../fast.yaml
  mode: product
  axes:
    breakage.sigma0_ref_mpa:
    - 0.8
    - 10
    - 20
    - 80
  seeds:
  - 1
  - 2
  set: {}
cases:
- case: case_000
  seed: 1
  breakage.sigma0_ref_mpa: 0.8
- case: case_001
  seed: 2
  breakage.sigma0_ref_mpa: 0.8
- case: case_002
  seed: 1
  breakage.sigma0_ref_mpa: 10
- case: case_003
  seed: 2
  breakage.sigma0_ref_mpa: 10
- case: case_004
  seed: 1
  breakage.sigma0_ref_mpa: 20
- case: case_005
  seed: 2
  breakage.sigma0_ref_mpa: 20
- case: case_006
  seed: 1
  breakage.sigma0_ref_mpa: 80
- case: case_007
  seed: 2
  breakage.sigma0_ref_mpa: 80
