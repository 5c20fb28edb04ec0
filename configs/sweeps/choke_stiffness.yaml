# Does the choke preset's E = 5 GPa (configs/choke.yaml) keep what the choke sweeps
# measure? The speed sweep's two extreme speeds at the batch sweeps' preset stiffness
# (E = 70 GPa, configs/fast.yaml; dt 0.5 of the critical step as in choke.yaml), seed 1,
# against the same cases at E = 5 GPa (results/choke/speed, seeds 1-3):
# results/choke_report.py compares capacity, power, hold-up and P80 (issue 17).
# Measured: 51-56 CPU-minutes a case on the 2-core Xeon VM (session 11), 4.6-6.4x an
# E = 5 case; on the 2-core AMD EPYC VM 98 CPU-minutes at 150 rpm (session 14) and 81 at
# 500 rpm (session 13), 4.5x the mean of the three E = 5 seeds at each speed.
base: ../choke.yaml
axes:
  motion.speed_rpm: [150, 500]
seeds: [1]
set: {material.youngs_modulus_gpa: 70.0, stop.time_s: 20.0}
