# Issue 29 item 5: the choke-fed case (configs/choke.yaml: CSS 15 mm, 300 rpm) under
# Hertz-Mindlin at the rock's own E = 70 GPa (nu 0.25 for granite, walls of steel:
# configs/paper_hertz.yaml's moduli), beside the linear law at 70 GPa of choke_stiffness.yaml
# and the choke preset's 5 GPa: capacity, power, kWh/t (against Bond's law), CPU time.
base: ../choke.yaml
axes:
  contact.model: [hertz_mindlin]
seeds: [1]
set: {material.youngs_modulus_gpa: 70.0, material.poisson_ratio: 0.25,
      contact.wall_youngs_modulus_gpa: 210, contact.wall_poisson_ratio: 0.3, stop.time_s: 20.0}
