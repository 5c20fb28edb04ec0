# Does the choke preset's law (configs/choke.yaml: Hertz-Mindlin at E = 70 GPa) keep what
# the paper's law would measure? The speed sweep's two extreme speeds under PFC's linear
# springs at the same E (dt 0.5 of the critical step as in choke.yaml), seed 1, against
# the preset's seeds at those speeds (results/choke/speed): results/choke_report.py
# compares capacity, power, hold-up, P80 and P50 (linear_check.csv). Its cost, measured
# under relaxation expand at these two speeds (the old choke_stiffness.yaml): 51-56
# CPU-minutes a case on the 2-core Xeon VM, 81-98 on the AMD EPYC one, where the one
# Hertz case with memory at 300 rpm took 16 (results/choke/hertz, AMD EPYC).
base: ../choke.yaml
axes:
  motion.speed_rpm: [150, 500]
seeds: [1]
set: {contact.model: linear, stop.time_s: 20.0}
