# The paper's chamber (Table 1, CSS 15 mm, 300 rpm) run choke fed (docs/choke.md):
# the feed bin kept filled 60 mm above the concave top with balls of 14-28 mm,
# breakage with Table 4 strengths (triple split, memory relaxation), under the batch
# sweeps' law (configs/fast.yaml): Hertz-Mindlin at the rock's own E = 70 GPa (nu 0.25
# for granite, walls of steel: E 210 GPa, nu 0.3, the defaults), dt 0.5 of the
# critical step. Until the one rerun (issue 30 item 5) this was PFC's linear law at
# E = 5 GPa, a softer rock chosen for its cost, whose kW and kWh/t were not the rock's
# (results/choke/stiffness_check.csv, made so); under Hertz at 70 GPa the case costs
# about the same: 935 s of CPU at 300 rpm, 0.16 of Bond's law's kWh/t
# (results/choke/hertz, configs/sweeps/choke_linear.yaml holds the linear law against it).
# The run stops once the exit mass flow and the hold-up are steady and 20 more gyrations
# have been measured (capacity, power, specific energy, hold-up, window PSD), or at 12 s.
scene: crusher
geometry: {css_mm: 15}
motion: {speed_rpm: 300}
feed: {mode: choke, choke_level_mm: 60, d_min_mm: 14, d_max_mm: 28, seed: 1,
       top_up_every_s: 0.01}
material: {density: 2650, youngs_modulus_gpa: 70.0}
contact: {model: hertz_mindlin}
breakage: {enabled: true, split: triple, relaxation: memory}
numerics: {dt_safety: 0.5}
stop: {time_s: 12.0, stall_s: 1.0}
steady: {batch_gyrations: 1, min_batches: 10, window_gyrations: 20}
output: {every_s: 0.01}
