# The irregular-generation flume (validation/irregular_generation.py, its experiment file at Hm0/dx = 5)
# with the kernel gradient correction of the pressure force (plugins/terms.py, KernelCorrection), at
# Hm0/dx = 5 and 10 (dx 0.01 and 0.005 m), against the recommended physics of the committed records
# (docs/irregular.md, "Where the short components go"):
#   sphframe sweep validation/irregular_kernel_correction.yaml --out validation/results/irregular_kernel_correction
#   python validation/irregular_generation.py --resolution 5 --analyse-run validation/results/irregular_kernel_correction/runs/KEY.h5
#   (--resolution 10 for the dx = 0.005 m point; the keys are in results.csv)
experiment: irregular_generation_r5.yaml
grid:
  dx: [0.01, 0.005]
methods:
  kernel_correction: ["terms=[{type: sponge, x_start: 1.7802358370342166, length: 0.942477796076938, strength: 10.0, power: 2.0}, {type: kernel_correction}]"]
metrics: [wall_time, n_lost]
workers: 1
threads_per_worker: 1
