# Saville's 1:3 seawall (the paper's case 3.1), the four configurations of its Table 1, as a sweep
# for the convergence advisor (docs/records/validation.md, "Saville: convergence"):
#
#   sphframe converge validation/saville_convergence.yaml --dx 0.2 0.14 0.1 \
#       --metric mu:n1=2,n2=6,period=4.73,height=1.0 --out validation/results/saville_convergence
#   python validation/saville_convergence.py validation/results/saville_convergence
#
# Finer levels (--dx ... 0.07 0.05) reuse the finished ones from the sweep's cache.
experiment: ../examples/saville_1to3.yaml
# waves 2-6 end by 42.6 s; a restart file every 5 min of wall time, so a killed sweep resumes its runs
set: [time.end=45.0, output.snapshots=false, checkpoint.wall_interval=300]
methods:
  # the wave-propagation settings of docs/records/validation.md
  recommended: [kernel.type=wendland_c2, h_factor=1.1, boundary.type=dynamic, density_diffusion=0.1]
variants:
  config:   # (ds, Rc) in m; the overtopping section at the crest's seaward edge; 1 and 3 run first
    "1": []                                                                    # (0.75, 0.50)
    "3": [scene.0.segments.1.to_depth=1.5, probes.1.x=23.25]                   # (1.50, 0.50)
    "2": [scene.0.segments.2.to_freeboard=1.0, probes.1.x=30.0]                # (0.75, 1.00)
    # 4 first overtops at 19.7 s (dx 0.2, 2026-12-20): waves 2-6 from there end at 46.9 s, so it runs to 50 s
    "4": [scene.0.segments.1.to_depth=1.5, scene.0.segments.2.to_freeboard=1.0, probes.1.x=24.75, time.end=50.0]
metrics:
  - {type: sigma, n1: 2, n2: 6, period: 4.73, height: 1.0}
  - {type: sigma_over_mu, n1: 2, n2: 6, period: 4.73, height: 1.0}
  - {type: gauge_height, column: eta_x6, n1: 2, n2: 6}
  - n_lost
workers: 2
threads_per_worker: 1
