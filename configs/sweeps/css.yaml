# Paper Fig. 13: CSS 12 to 18 mm at 300 rpm (fast settings, 5 replicate seeds).
base: ../fast.yaml
axes:
  geometry.css_mm: [12, 14, 16, 18]
seeds: [1, 2, 3, 4, 5]
