# The paper's weakest rock (Fig. 17: sigma0 = 0.8 MPa at d0 = 28 mm) under the paper's
# linear law at the sweep preset's E and step, 5 seeds: the setting the linear sweep
# preset could not afford (configs/sweeps/sigma0.yaml runs it under Hertz-Mindlin, the
# preset's law since the one rerun; bench/weak_rock_hertz.yaml is this under Hertz).
# bench/weak_rock.py runs one of its cases and logs what it costs as it goes.
# bench/results/weak_rock_case_000.csv was logged at 33e35f5 (its commit column) as
# case_000 of configs/sweeps/sigma0.yaml, then 0.8-80 MPa: the same resolved
# configuration as this file's case_000 (0.8 MPa, seed 1), stopped after 2,476 s of CPU.
base: ../configs/fast.yaml
axes:
  breakage.sigma0_ref_mpa: [0.8]
seeds: [1, 2, 3, 4, 5]
set: {contact.model: linear}
