# Does the choke preset's law (configs/choke.yaml: Hertz-Mindlin at E = 70 GPa) keep what
# the paper's law would measure? The speed sweep's two extreme speeds under PFC's linear
# springs at the same E (dt 0.5 of the critical step as in choke.yaml), seed 1, against
# the preset's seeds at those speeds (results/choke/speed): results/choke_report.py
# compares capacity, power, hold-up, P80 and P50 (linear_check.csv). The linear law at
# 70 GPa costs about 5x the CPU of a Hertz case: measured, under relaxation expand, 51-56
# CPU-minutes a case on the 2-core Xeon VM and 81-98 on the AMD EPYC one.
base: ../choke.yaml
axes:
  motion.speed_rpm: [150, 500]
seeds: [1]
set: {contact.model: linear, stop.time_s: 20.0}
