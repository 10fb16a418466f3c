# The numerical studies' settings (rules/studies.smk reads this file with `--config
# studies=true`; the paper pipeline reads none of it). Their keys, types and defaults:
# docs/config.md, from src/wallfriction/schemas/studies.schema.yaml.
# Numerical studies, run by hand: `snakemake -j2 accuracy` and `snakemake -j2 stability`
# (docs/studies.md, "Run time against error" and "Stability"). Reduced sizes, so that a tightly
# converged reference is affordable.
accuracy:
  n_grains: 1000
  seeds: [1, 2]
  cases:
    - {V: 1, M: 0.2, mu_pw: 0.3}
    - {V: 10, M: 0.2, mu_pw: 0.1}
  warmup_displacement: 2.0
  production_displacement: 8.0
  sample_displacement: 0.2
  reference: {displacement_per_step: 1.0e-3, tol: 5.0e-5, max_sweeps: 20000}
  vary:
    displacement_per_step: [2.0e-3, 1.0e-2]
    tol: [3.0e-4, 3.0e-3]
    max_sweeps: [100, 300]
    production_displacement: [2.0, 4.0]
    momentum: [0.0]
  reduce: {width: 1.0, n_blocks: 8, pdf_heights: [1.5], pdf_width: 1.0}
stability:
  n_grains: 300
  seed: 1
  steps: 300
  base: {V: 1, M: 0.2, mu_pw: 0.3, mu: 0.5, displacement_per_step: 2.0e-3, overlap: 0.0}
  vary:
    displacement_per_step: [1.0e-2, 3.0e-2, 0.1, 0.3]
    V: [0.01, 0.1, 10, 30]
    M: [2, 20]
    mu_pw: [0, 1]
    mu: [0, 1]
    overlap: [0.02, 0.1]
  cross_M: [2, 20]
# Accuracy at paper scale, against LAMMPS soft-sphere DEM (`snakemake -c 2 accuracy_paper`, needs
# the lammps extra; docs/studies/accuracy_paper.md). Hours of CPU per run.
accuracy_paper:
  n_grains: 10000
  # two packings: the second seed's run-to-run spread, in both codes, is the study's noise floor
  seeds: [1, 2]
  every_seed: [tol1e-3_dps5e-3_dt1e-2]  # the defaults; the other settings run from seed 1 only
  # each case runs the settings it lists (all where it lists none); no two may give the same run:
  # at V~ = 1 tol1e-3_dps5e-3 is the defaults (dt 5e-3), at V~ = 0.1 tol1e-3_dps1e-2 is (dt 1e-2).
  # The old settings (400 CPU s per d: 13 h for 120 d) run only where they set the speed-up
  cases:
    - {V: 1, M: 0.2, mu_pw: 0.3, settings: [old, tol1e-3_dps1e-2, tol3e-4_dps5e-3, tol1e-3_dps5e-3_dt1e-2,
                                           tol1e-3_dps5e-3_dt1e-2_active2]}
    - {V: 1, M: 0.2, mu_pw: 0.05, settings: [tol1e-3_dps1e-2, tol1e-3_dps5e-3_dt1e-2,
                                            tol1e-3_dps5e-3_dt1e-2_active2]}
    # 50 d of production at V~ = 0.1: its LAMMPS reference costs 198 CPU s per d (its step is set
    # by the contact time), so 20 d + 100 d would be 6.6 h on one core; 20 d + 50 d is 3.9 h.
    # Per d of shear the noise is about rate-independent here: the combined block error of the
    # wall v_x was 0.007 V over 20 d at V~ = 0.1 and 0.004 V over 100 d at V~ = 1 (0.008 scaled to
    # 20 d). Over 50 d that gives 0.005 V for v_x and 0.015 for mu_w / mu_pw, so twice sigma is
    # at most about the 0.03 targets: the window still resolves them (docs/studies.md)
    # the lever here is the step: dt 5e-3 (the old cap), 1e-2 (the defaults) and 2e-2
    - {V: 0.1, M: 0.2, mu_pw: 0.3, production_displacement: 50.0,
       settings: [tol1e-3_dps5e-3, tol1e-3_dt2e-2, tol1e-3_dps5e-3_dt1e-2, tol1e-3_dps5e-3_dt1e-2_active2]}
    # the same case sheared in from rest with the position projection (slop 1e-4 d), so that
    # its bed never stores overlaps: 0.51 % of the volume after the plain 300 d, phi 2.5 % above
    # LAMMPS's. Does it stay at LAMMPS's density? One packing (docs/studies.md, "Slow shear in
    # its steady state, against LAMMPS"). projection_tol 1 (now the default): at 0.1 the projection
    # took its 50-sweep cap every step, 5.2 times the plain scheme's CPU per d, and at 1.0 it
    # takes 9 sweeps, 1.6 times (benchmarks/projection.py from the 35 d state, 2026-12-22)
    # Its shear-in met the steadiness test at 350 d; its setting and its LAMMPS reference ran
    # (state and profiles shipped in the archive; phi within 0.24 % in the bed mean, 2026-12-23).
    # The same setting at tol 3e-4: at 1e-3 the rigid bed goes on compacting under this shear
    # (its top wall sank 0.13 d in 70 d) where LAMMPS's rose 0.07 d; at 3e-4 it stayed level over
    # the 9 d tried (docs/studies.md). About 140 s per d on two threads: 2.8 h
    - {V: 0.1, M: 0.2, mu_pw: 0.3, variant: proj1e-4, seeds: [1], production_displacement: 50.0,
       shear_in: {projection_slop: 1.0e-4, projection_tol: 1.0},
       settings: [tol1e-3_dps5e-3_dt1e-2_proj1e-4, tol3e-4_dps5e-3_dt1e-2_proj1e-4]}
  # each state is sheared in by the simulate section's steadiness test (50 d windows, the trend
  # test), as the paper runs were whose checkpoints gave the seed-1 states (docs/studies.md)
  shear_in: {}
  warmup_displacement: 20.0
  production_displacement: 100.0
  sample_displacement: 1.0
  reference: {kn: 2.0e+5, dt: 1.0e-4}
  # LAMMPS's OPENMP styles on 2 threads: 1.65x faster in wall time than 1 thread on idle cores, for
  # 1.2x the CPU (N = 10000, 2026-12-19, benchmarks/lammps_cell.py --threads 1,2). From the steady
  # V~ = 0.1 state it gains 1.56x, and that reference took 3.3 h for 20 d + 50 d (docs/studies.md)
  reference_threads: 2
  # what earlier machines finished (shear-in states, run profiles; `python -m wallfriction
  # ship-study`), used where it matches these settings
  # (docs/studies.md)
  archive: archive/accuracy_paper
  settings:
    old: {tol: 1.666e-4, displacement_per_step: 2.0e-3, dt_max: 2.0e-3, max_sweeps: 1000}
    tol1e-3_dps5e-3: {tol: 1.0e-3, displacement_per_step: 5.0e-3, dt_max: 5.0e-3}
    tol1e-3_dps1e-2: {tol: 1.0e-3, displacement_per_step: 1.0e-2, dt_max: 1.0e-2}
    tol3e-4_dps5e-3: {tol: 3.0e-4, displacement_per_step: 5.0e-3, dt_max: 5.0e-3}
    tol1e-3_dt2e-2: {tol: 1.0e-3, displacement_per_step: 2.0e-3, dt_max: 2.0e-2}
    # the defaults since 2026-12-16 (dt 1e-2 at V~ = 0.1; the same as tol1e-3_dps5e-3 elsewhere)
    tol1e-3_dps5e-3_dt1e-2: {tol: 1.0e-3, displacement_per_step: 5.0e-3, dt_max: 1.0e-2}
    # the active-set schedule (opt-in; 9-17 % less CPU per d at V~ = 1 and 0.1; from the steady
    # V~ = 1 state as accurate as the default, about 10 % cheaper, not yet run at V~ = 10:
    # docs/studies.md, "Skipping converged contacts" and "The active-set schedule")
    tol1e-3_dps5e-3_dt1e-2_active2: {tol: 1.0e-3, displacement_per_step: 5.0e-3, dt_max: 1.0e-2, active_every: 2}
    # the defaults with the position projection (opt-in: engine/projection.py)
    tol1e-3_dps5e-3_dt1e-2_proj1e-4: {tol: 1.0e-3, displacement_per_step: 5.0e-3, dt_max: 1.0e-2,
                                      projection_slop: 1.0e-4, projection_tol: 1.0}
    tol3e-4_dps5e-3_dt1e-2_proj1e-4: {tol: 3.0e-4, displacement_per_step: 5.0e-3, dt_max: 1.0e-2,
                                      projection_slop: 1.0e-4, projection_tol: 1.0}
