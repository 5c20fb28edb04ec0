# Issue 29 item 5: where the mantle's work goes in the paper's case (configs/paper.yaml at
# its full fidelity) with PFC's linear springs and with Hertz-Mindlin (the keys of
# contact_law.yaml), the energy ledger on (output.energy_ledger: the dashpots, sliding
# friction, breakages, the exit; docs/engine.md), 3 replicate seeds each (Hertz first:
# its cases cost a seventh of the linear ones).
# bench/energy_split.py reads the folder.
base: ../paper.yaml
axes:
  contact.model: [hertz_mindlin, linear]
seeds: [1, 2, 3]
set: {material.poisson_ratio: 0.25, contact.wall_youngs_modulus_gpa: 210,
      contact.wall_poisson_ratio: 0.3, output.energy_ledger: true,
      numerics.kernel_mode: serial}
