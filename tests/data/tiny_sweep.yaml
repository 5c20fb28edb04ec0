base: tiny_base.yaml
axes:
  geometry.css_mm: [14, 16]
seeds: [3]
