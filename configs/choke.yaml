# The paper's chamber (Table 1, CSS 15 mm, 300 rpm) run choke fed (docs/choke.md):
# the feed bin kept filled 60 mm above the concave top with balls of 14-28 mm,
# breakage with Table 4 strengths (triple split, memory relaxation), E = 5 GPa (the
# old fast preset; the batch sweeps' preset is configs/fast.yaml's E = 70 GPa, 4.5x
# slower here, too slow for the 20 minutes a choke case may take) and dt 0.5 of the
# critical step. Measured at 70 GPa (results/choke/stiffness_check.csv, docs/choke.md):
# the trends of capacity and product (P50, P80) from 150 to 500 rpm are the stiff rock's
# within the seed scatter, and capacity, hold-up and P80 within 3.1 % of its values;
# mantle power and kWh/t are 6.8-10.7x the stiff rock's. The run stops
# once the exit mass flow and the hold-up are steady and 20 more gyrations have been
# measured (capacity, power, specific energy, hold-up, window PSD), or at 12 s.
# Run time (measured with relaxation expand, the default then): 500 s serial on the
# 2-core Xeon VM, 800-900 s on the AMD EPYC one (docs/choke.md, Cost).
scene: crusher
geometry: {css_mm: 15}
motion: {speed_rpm: 300}
feed: {mode: choke, choke_level_mm: 60, d_min_mm: 14, d_max_mm: 28, seed: 1,
       top_up_every_s: 0.01}
material: {density: 2650, youngs_modulus_gpa: 5.0}
breakage: {enabled: true, split: triple, relaxation: memory}
numerics: {dt_safety: 0.5}
stop: {time_s: 12.0, stall_s: 1.0}
steady: {batch_gyrations: 1, min_batches: 10, window_gyrations: 20}
output: {every_s: 0.01}
