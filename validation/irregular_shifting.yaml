# The irregular-generation flume (validation/irregular_generation.py, its experiment file at Hm0/dx = 5)
# with particle shifting (plugins/terms.py, Shifting; the two surface layers, div r < 1.9, not shifted),
# at Hm0/dx = 5 and 10 (dx 0.01 and 0.005 m), against the recommended physics of the committed records
# (docs/irregular.md, "Where the short components go"):
#   sphframe sweep validation/irregular_shifting.yaml --out validation/results/irregular_shifting
#   python validation/irregular_generation.py --resolution 5 --analyse-run validation/results/irregular_shifting/runs/KEY.h5
#   (--resolution 10 for the dx = 0.005 m point; the keys are in results.csv)
experiment: irregular_generation_r5.yaml
grid:
  dx: [0.01, 0.005]
methods:
  shifting: ["terms=[{type: sponge, x_start: 1.7802358370342166, length: 0.942477796076938, strength: 10.0, power: 2.0}, {type: shifting, surface_divergence: 1.9}]"]
metrics: [wall_time, n_lost]
workers: 1
threads_per_worker: 2
