# Paper Fig. 17: 37 % strength sigma0 at d0 = 28 mm. The paper runs 0.8, 10, 20 and
# 80 MPa; this sweep runs 10, 20 and 80. At 0.8 MPa and this preset's E = 70 GPa the
# feed breaks on landing on wall 2 before the mantle moves, into thousands of fragments
# whose time step falls more than 20x (bench/weak_rock.py; the numbers are in
# bench/results/weak_rock_case_000.csv and results/paper_checks.md): one case
# costs more CPU than a session on the 2-core VM has, so its 5 seeds cannot run here.
# They are bench/weak_rock.yaml (the same base, 0.8 MPa, seeds 1-5), for a faster machine.
base: ../fast.yaml
axes:
  breakage.sigma0_ref_mpa: [10, 20, 80]
seeds: [1, 2, 3, 4, 5]
