# Paper Fig. 15: triple against equal split at CSS 15 mm, 300 rpm.
base: ../fast.yaml
axes:
  breakage.split: [triple, equal]
seeds: [1, 2, 3, 4, 5]
