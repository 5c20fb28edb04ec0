# Paper Fig. 14: eccentric speed at CSS 15 mm (fast settings, 5 replicate seeds).
base: ../fast.yaml
axes:
  motion.speed_rpm: [200, 250, 300, 350]
seeds: [1, 2, 3, 4, 5]
