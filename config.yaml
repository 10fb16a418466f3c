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
  # Between the random walls it met the test at 1700 d, the plug at 0.83 V (archive/paper_random);
  # between the lattices at 1700 d too, the plug at 0.99 V (archive/paper; docs/paper/README.md)
  - {V: 10, M: 0.2, mu_pw: 0.05, settings: {warmup_displacement: 1600.0}}
  - {V: 10, M: 0.2, mu_pw: 0.1}
  - {V: 10, M: 0.2, mu_pw: 0.2}
  - {V: 10, M: 0.2, mu_pw: 0.3}
  - {V: 1, M: 2, mu_pw: 0.05}
  - {V: 1, M: 2, mu_pw: 0.1}
  - {V: 1, M: 2, mu_pw: 0.2}
  - {V: 1, M: 2, mu_pw: 0.3}
# Second realisations, from the packing of seed 2, of one shear band (figure 2's group) and one
# plug (regime B at V~ = 1): block errors see the noise within one run, and at mu_pw = 0.3 a
# second run from the same state differed by about 3 block errors in mu_w / mu_pw
# (docs/paper/README.md). Figures 2 and 5 draw them beside the seed-1 runs, results/spread.nc
# compares the spread between runs with the block errors (analysis/spread.py); the fit keeps one
# run per case. The plug is V~ = 1's (1.2 CPU h) rather than V~ = 10's figure-1 case (7.4 CPU h,
# 1600 d of warm-up at least), whose second run is not a paper case (docs/status.md)
realisations:
  seeds: [2]
  cases:
    - {V: 10, M: 0.2, mu_pw: 0.3}
    - {V: 1, M: 0.2, mu_pw: 0.05}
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
  # archive/paper_random's cases ran with (docs/studies/walls.md). Pitch and diameter are at
  # their defaults, 1 d (spheres touching); spelled out here they would also merge into
  # archive/paper_random/walls.yaml's random layer, where they do not belong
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
