# Paper Fig. 17: 37 % strength sigma0 at d0 = 28 mm: the paper's 0.8, 10, 20 and 80 MPa
# (sweep preset, 5 replicate seeds). Under the linear law the 0.8 MPa rock broke on
# landing into thousands of fragments whose time step fell more than 20x, and one case
# did not finish in 2,476 s of CPU (bench/results/weak_rock_case_000.csv); under
# Hertz-Mindlin, the preset's law since the one rerun, its step stays within 5x of the
# stronger rock's and a case takes a few minutes (issue 29 item 6).
base: ../fast.yaml
axes:
  breakage.sigma0_ref_mpa: [0.8, 10, 20, 80]
seeds: [1, 2, 3, 4, 5]
