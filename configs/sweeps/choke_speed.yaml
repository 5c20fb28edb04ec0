# Choke-fed capacity against eccentric speed (issue 17): 7 speeds at CSS 15 mm, wide
# enough to show or rule out a capacity maximum (Evertsson's model has one), 3 seeds.
# The window is 20 gyrations after at least 10 steady ones (configs/choke.yaml), so at
# 150 rpm (0.4 s a gyration) a run needs at least 12 s of simulated time besides its
# transient: the cap is raised to 20 s (a run stops as soon as its window is measured).
base: ../choke.yaml
axes:
  motion.speed_rpm: [150, 200, 250, 300, 350, 400, 500]
seeds: [1, 2, 3]
set: {stop.time_s: 20.0}
