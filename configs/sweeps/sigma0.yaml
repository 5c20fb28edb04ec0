# Paper Fig. 17: 37 % strength sigma0 at d0 = 28 mm (0.8, 10, 20, 80 MPa).
base: ../fast.yaml
axes:
  breakage.sigma0_ref_mpa: [0.8, 10, 20, 80]
seeds: [1, 2, 3, 4, 5]
