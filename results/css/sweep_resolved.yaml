# sweep /work/main/configs/sweeps/css.yaml (base /work/main/configs/sweeps/../fast.yaml); rerun with taichi-crusher sweep --resume
sweep:
  base: ../fast.yaml
  mode: product
  axes:
    geometry.css_mm:
    - 12
    - 14
    - 16
    - 18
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
  geometry.css_mm: 12
- case: case_001
  seed: 2
  geometry.css_mm: 12
- case: case_002
  seed: 3
  geometry.css_mm: 12
- case: case_003
  seed: 4
  geometry.css_mm: 12
- case: case_004
  seed: 5
  geometry.css_mm: 12
- case: case_005
  seed: 1
  geometry.css_mm: 14
- case: case_006
  seed: 2
  geometry.css_mm: 14
- case: case_007
  seed: 3
  geometry.css_mm: 14
- case: case_008
  seed: 4
  geometry.css_mm: 14
- case: case_009
  seed: 5
  geometry.css_mm: 14
- case: case_010
  seed: 1
  geometry.css_mm: 16
- case: case_011
  seed: 2
  geometry.css_mm: 16
- case: case_012
  seed: 3
  geometry.css_mm: 16
- case: case_013
  seed: 4
  geometry.css_mm: 16
- case: case_014
  seed: 5
  geometry.css_mm: 16
- case: case_015
  seed: 1
  geometry.css_mm: 18
- case: case_016
  seed: 2
  geometry.css_mm: 18
- case: case_017
  seed: 3
  geometry.css_mm: 18
- case: case_018
  seed: 4
  geometry.css_mm: 18
- case: case_019
  seed: 5
  geometry.css_mm: 18
