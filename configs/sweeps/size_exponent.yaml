# Paper Fig. 19: size effect exponent b in sigma0(d) = sigma0_ref (d / d0)^b.
base: ../fast.yaml
axes:
  breakage.size_exponent_b: [-0.5, -1.1, -1.7]
seeds: [1, 2, 3, 4, 5]
