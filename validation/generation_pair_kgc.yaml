# The bichromatic twin (validation/generation_pair.yaml) with the kernel gradient correction of the
# pressure force (plugins/terms.py, KernelCorrection): does the short wave still lose 10 points more
# when the peak wave passes through it?  The pair and the short wave alone, against the recommended
# rows of validation/results/generation_pair (docs/irregular.md, "Where the short components go"):
#   sphframe sweep validation/generation_pair_kgc.yaml --out validation/results/generation_pair_kgc
experiment: generation_pair.yaml
grid:
  wavemakers.0.signal_file: [generation_pair/pair.csv, generation_pair/short.csv]
methods:
  kernel_correction: ["terms=[{type: sponge, x_start: 1.7802, length: 0.9425, strength: 10.0, power: 2.0}, {type: kernel_correction}]"]
metrics:
  - {type: gauge_harmonic, column: eta_x0.2618, period: 0.89697, n_periods: 2, name: P_025L}
  - {type: gauge_harmonic, column: eta_x0.5236, period: 0.89697, n_periods: 2, name: P_05L}
  - {type: gauge_harmonic, column: eta_x1.047, period: 0.89697, n_periods: 2, name: P_1L}
  - {type: gauge_harmonic, column: eta_x1.571, period: 0.89697, n_periods: 2, name: P_15L}
  - {type: gauge_harmonic, column: eta_x0.2618, period: 0.59798, n_periods: 3, name: S_025L}
  - {type: gauge_harmonic, column: eta_x0.5236, period: 0.59798, n_periods: 3, name: S_05L}
  - {type: gauge_harmonic, column: eta_x1.047, period: 0.59798, n_periods: 3, name: S_1L}
  - {type: gauge_harmonic, column: eta_x1.571, period: 0.59798, n_periods: 3, name: S_15L}
  - wall_time
  - n_lost
workers: 2
threads_per_worker: 1
