# Choke-fed capacity against eccentric speed (issue 17): 7 speeds at CSS 15 mm, wide
# enough to show or rule out a capacity maximum (Evertsson's model has one), 3 seeds.
base: ../choke.yaml
axes:
  motion.speed_rpm: [150, 200, 250, 300, 350, 400, 500]
seeds: [1, 2, 3]
