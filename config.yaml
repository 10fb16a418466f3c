# The paper's 16 cases at N = 10000: (M~, V~) in {(0.2, 0.1), (0.2, 1), (0.2, 10), (2, 1)}
# times mu_pw in {0.05, 0.1, 0.2, 0.3}. Keys are documented in
# src/wallfriction/schemas/config.schema.yaml. The numerical defaults (displacement per step,
# dt_max, tol) come from the paper-scale study against LAMMPS (docs/studies.md, "Accuracy at
# paper scale"): at N = 10000 they gave the same v_x profiles as the reference within 2 % of V,
# and the same regime labels, for a twentieth of the old settings' CPU time. mu_w misses the
# 0.03 target where grains creep or stick (0.09-0.13), a difference of the contact models.
# phi at V~ = 0.1 needs the position projection (the slow-shear group's settings below): from one
# state its bed mean is 0.24 % above LAMMPS's and every slice within 0.71 %, where the plain
# scheme stores overlaps that a soft bed pushes out (2.1-2.5 % in a slice; "Where the targets
# stand").
n_grains: 10000
seed: 1
grain_friction: 0.5
# numba threads per simulate job: 1 for -j2 over many cases, 2 to run one case on both cores
threads_per_simulation: 1
# The slow-shear group (V~ = 0.1) runs with the position projection (slop 1e-4 d, projection_tol
# 1): without it the rigid bed stores overlaps (0.51 % of its volume after 300 d), which a soft
# bed pushes out, and phi misses the target (docs/studies/accuracy_paper.md, "Where the targets stand")
cases:
  - {V: 0.1, M: 0.2, mu_pw: 0.05, settings: &slow_shear {projection_slop: 1.0e-4, projection_tol: 1.0}}
  - {V: 0.1, M: 0.2, mu_pw: 0.1, settings: *slow_shear}
  - {V: 0.1, M: 0.2, mu_pw: 0.2, settings: *slow_shear}
  - {V: 0.1, M: 0.2, mu_pw: 0.3, settings: *slow_shear}
  - {V: 1, M: 0.2, mu_pw: 0.05}
  - {V: 1, M: 0.2, mu_pw: 0.1}
  - {V: 1, M: 0.2, mu_pw: 0.2}
  - {V: 1, M: 0.2, mu_pw: 0.3}
  # the plug case warms up for at least 1600 d, then until steady: in LAMMPS its plug formed
  # after about 1600 d, and here at 903 d the block above 15 d still sped up by 10 % of its
  # speed per 200 d (0.07 V, 30 sigma), just at the trend test's relevance threshold, with the
  # block at 0.68 V and the floor at 0.9 V (docs/notes/2026-12-17-paper-scale.md at commit 2276497, "2026-12-17, 17:26 UTC")
  # It met the test at 1700 d, the plug at 0.83 V (archive/paper; docs/paper/README.md)
  - {V: 10, M: 0.2, mu_pw: 0.05, settings: {warmup_displacement: 1600.0}}
  - {V: 10, M: 0.2, mu_pw: 0.1}
  - {V: 10, M: 0.2, mu_pw: 0.2}
  - {V: 10, M: 0.2, mu_pw: 0.3}
  - {V: 1, M: 2, mu_pw: 0.05}
  - {V: 1, M: 2, mu_pw: 0.1}
  - {V: 1, M: 2, mu_pw: 0.2}
  - {V: 1, M: 2, mu_pw: 0.3}
preparation:
  reference_load: 0.2
  coarse_dt: 1.0e-2
  settle_time: 5.0
  fine_steps: 100
  # the final stage comes to rest at the production's solver settings: its tol and sweep cap,
  # and the V~ = 1 step. It was dt 2e-3 at tol 1.666e-4 (the old production settings): at
  # N = 10000 that took 231 s per time unit on two threads with the bed far from rest (the top
  # wall sinking 7e-3 d per time unit after one), so up to hours for rest_max_time
  # (docs/notes/2026-12-16-paper-runs.md at commit 2276497)
  fine_dt: 5.0e-3
  fine_tol: 1.0e-3
  fine_max_sweeps: 1000
  # the final stage goes on until the bed is at rest (N = 1000: about 22 time units, docs/notes/2026-12-15.md at commit 2276497)
  rest_sink_rate: 1.0e-4
  rest_mean_speed: 1.0e-4
  rest_max_time: 100.0
  # the bumpy walls: a square lattice of touching d spheres (scenes/walls.py; escape depth
  # 0.159 d, three times the random layer's 0.048 d). From one packing, LAMMPS gives the paper's
  # regime B at V~ = 10, mu_pw = 0.05 with these walls and C with the random layer, which
  # archive/paper's cases ran with (docs/paper/README.md, "The walls"). Pitch and diameter are at
  # their defaults, 1 d (spheres touching); spelled out here they would also merge into
  # archive/paper/walls.yaml's random layer, where they do not belong
  walls: {kind: square}
simulate:
  displacement_per_step: 5.0e-3  # was 2e-3 (docs/studies/accuracy_paper.md)
  # so dt = 5e-3 at V~ = 1, 5e-4 at V~ = 10 and 1e-2 at V~ = 0.1 (the cap; was 5e-3): against
  # LAMMPS at N = 10000, V~ = 0.1, dt 1e-2 is as close as 5e-3 in v_x (0.016 V) and mu_w and
  # closer in phi, at 38 CPU s per d instead of 105; 2e-2 misses v_x (0.055 V). Confirmed in the
  # steady state (300 d of shear-in, 20 d + 50 d): v_x within 0.014 V of LAMMPS at 1e-2, 0.047
  # at 2e-2 (docs/studies/accuracy_paper.md, "Slow shear in its steady state, against LAMMPS")
  dt_max: 1.0e-2
  # warm up until steady (steadiness.py): at least 100 d, windows of 50 d compared pairwise, at
  # most 3000 d (was 2000): in LAMMPS the V~ = 10, mu_pw = 0.05 plug formed only after about
  # 1600 d, and the trend test then asks for 200 d more; the window-to-window noise of the test
  # at N = 10000 is about 0.01 V for 50 d windows (docs/studies.md, "Steadiness")
  warmup_displacement: 100.0
  steady_window: 50.0
  steady_velocity_tol: 0.03
  steady_top_tol: 0.1
  # also no trend of the sidewall v_x profile over the last this many windows (steadiness.py;
  # 0 = off). The window test above cannot see a creeping region change by tens of per cent of
  # its own speed; 4 (200 d) would have kept the figure-3 mu_pw = 0.3 case warming up (its band's
  # upper edge widened by 69 % in production) and passed mu_pw = 0.1
  # (docs/notes/2026-12-17-paper-scale.md at commit 2276497, "2026-12-17, 07:27 UTC"). It makes
  # a warm-up at least 200 d, and longer where the flow still changes. On since 2026-12-17; the two archived V~ = 1
  # cases ran before the option existed (their run_case_spec has no such key).
  steady_trend_windows: 4
  # a trend counts beyond 3 % of a slice's own speed over those 200 d (was 10 %, the code's
  # default): about the accuracy target (v_x within 0.03 V). At 10 % the V~ = 10, mu_pw = 0.05
  # warm-up passed at 1100 d with its plug still speeding up by 4.5 % (0.033 V) per 200 d
  # (17 slices flagged at 3 %); the two V~ = 10 shear-band cases' warm-ups and productions get
  # the same verdicts at 10, 5, 3 and 2 % (docs/notes/2026-12-17-paper-scale.md at commit 2276497, "2026-12-17, 20:24 UTC")
  steady_relevant_drift: 0.03
  max_warmup_displacement: 3000.0
  production_displacement: 200.0
  sample_displacement: 2.0
  progress_seconds: 60
  checkpoint_seconds: 600
solver:
  tol: 1.0e-3  # was 1.666e-4: a median of 75 sweeps per step instead of 450-640 at N = 10000
  max_sweeps: 1000
  theta: 0.5
  momentum: 0.9  # heavy ball on the sweeps, 0 = plain NLGS (docs/studies.md, "Solver convergence")
reduce:
  width: 2.0
  n_blocks: 10
  pdf_heights: [3.0, 9.0, 18.0, 36.0]
  pdf_width: 5.0
figures:
  velocity_group: {V: 10, M: 0.2}
  pdf_cases:
    - {V: 1, M: 0.2, mu_pw: 0.1}
    - {V: 1, M: 0.2, mu_pw: 0.3}
fit:
  wall_margin: 3.0
  min_contacts: 5.0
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
