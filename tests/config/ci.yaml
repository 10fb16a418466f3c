# Reduced config: the whole workflow in minutes. 1000 grains (a bed of about 6 d), two cases,
# short windows. Lists replace lists when merged with config.yaml (Snakemake's --configfile).
n_grains: 1000
seed: 1
cases:
  - {V: 1, M: 0.2, mu_pw: 0.1}
  - {V: 1, M: 0.2, mu_pw: 0.3}
# a second realisation of one case, from the packing of seed 2 (figures 2 and 5, spread.nc)
realisations:
  seeds: [2]
  cases:
    - {V: 1, M: 0.2, mu_pw: 0.3}
preparation:
  reference_load: 0.2
  coarse_dt: 1.0e-2
  settle_time: 1.0
  fine_steps: 10
  # the final stage at config.yaml's settings (tol 1e-3, dt 5e-3): the 1000-grain bed comes to
  # rest in 17 time units, 12 s on one thread (it took 22 time units and 335 s at tol 1.666e-4,
  # dt 2e-3, when this config stopped it after 2)
simulate:
  displacement_per_step: 5.0e-3
  dt_max: 5.0e-3
  warmup_displacement: 2.0
  # the warm-up until steady, on a small scale: windows of 1 d, at most 4 d (config.yaml's
  # 50 d windows would warm this bed up for 100 d or more)
  steady_window: 1.0
  max_warmup_displacement: 4.0
  # config.yaml's trend test needs 4 windows of 5 blocks: more than this bed's 4 d cap holds
  steady_trend_windows: 0
  production_displacement: 4.0
  sample_displacement: 0.5
  progress_seconds: 10
  checkpoint_seconds: 60
figures:
  velocity_group: {V: 1, M: 0.2}
  pdf_cases:
    - {V: 1, M: 0.2, mu_pw: 0.1}
    - {V: 1, M: 0.2, mu_pw: 0.3}
reduce:
  n_blocks: 4  # 8 samples per case: at most as many blocks as samples
  pdf_heights: [1.5, 3.0, 4.5]
  pdf_width: 2.0
fit:
  wall_margin: 1.0
  min_contacts: 2.0
# The studies at toy sizes: `snakemake accuracy stability` runs in CI in about a minute.
studies: true
accuracy:
  n_grains: 150
  seeds: [1, 2]
  cases:
    - {V: 1, M: 0.2, mu_pw: 0.3}
  warmup_displacement: 0.2
  production_displacement: 0.8
  sample_displacement: 0.1
  reference: {displacement_per_step: 2.5e-3, tol: 5.0e-5, max_sweeps: 5000}
  vary:
    displacement_per_step: [1.0e-2]
    tol: [1.0e-3]
  reduce: {width: 1.0, n_blocks: 4, pdf_heights: [1.0], pdf_width: 1.0}
stability:
  n_grains: 150
  seed: 1
  steps: 30
  base: {V: 1, M: 0.2, mu_pw: 0.3, mu: 0.5, displacement_per_step: 5.0e-3, overlap: 0.0}
  vary:
    displacement_per_step: [5.0e-2]
    M: [20]
    overlap: [0.05]
  cross_M: []
