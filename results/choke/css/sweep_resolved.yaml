# sweep /work/main/configs/sweeps/choke_css.yaml (base /work/main/configs/sweeps/../choke.yaml); rerun with taichi-crusher sweep --resume
sweep:
  base: ../choke.yaml
  mode: product
  axes:
    geometry.css_mm:
    - 12
    - 15
    - 18
    - 21
  seeds:
  - 1
  - 2
  - 3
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
  seed: 1
  geometry.css_mm: 15
- case: case_004
  seed: 2
  geometry.css_mm: 15
- case: case_005
  seed: 3
  geometry.css_mm: 15
- case: case_006
  seed: 1
  geometry.css_mm: 18
- case: case_007
  seed: 2
  geometry.css_mm: 18
- case: case_008
  seed: 3
  geometry.css_mm: 18
- case: case_009
  seed: 1
  geometry.css_mm: 21
- case: case_010
  seed: 2
  geometry.css_mm: 21
- case: case_011
  seed: 3
  geometry.css_mm: 21
