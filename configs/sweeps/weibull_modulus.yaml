# Paper Fig. 20: Weibull modulus m (Table 4: 2.65; the text: 2.95; and 5).
base: ../fast.yaml
axes:
  breakage.weibull_modulus: [2.65, 2.95, 5.0]
seeds: [1, 2, 3, 4, 5]
