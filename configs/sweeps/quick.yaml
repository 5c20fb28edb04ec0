# A small sweep to try the sweep runner: the quick case at two CSS values.
base: ../quick.yaml
axes:
  geometry.css_mm: [12, 18]
