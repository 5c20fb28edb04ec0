# Choke-fed capacity and product against CSS at 300 rpm (issue 17), 3 seeds.
base: ../choke.yaml
axes:
  geometry.css_mm: [12, 15, 18, 21]
seeds: [1, 2, 3]
