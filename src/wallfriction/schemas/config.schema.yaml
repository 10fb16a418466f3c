$schema: "https://json-schema.org/draft/2020-12/schema"
title: wallfriction workflow configuration
description: >
  The cases of the shear-cell study and the numerical settings of every step. Lengths in d,
  times in sqrt(d/g). Write exponents with a decimal point (1.0e-4): PyYAML reads 1e-4 as a
  string, which this schema refuses.
type: object
additionalProperties: false
required: [n_grains, seed, grain_friction, cases, preparation, simulate, solver]
properties:
  n_grains:
    type: integer
    minimum: 10
    description: number of grains N (the paper uses 10000)
  seed:
    type: integer
    minimum: 0
    description: seed of the prepared packing (grain sizes, lattice jitter, bumpy walls)
  threads_per_simulation:
    type: integer
    minimum: 1
    default: 1
    description: >
      numba threads of each simulate job (the slab-parallel sweep: 1.8x on two threads at
      N = 10000, nothing at N = 2000); with -j2 and several cases, 1 keeps both cores busy
  allow_untested_inputs:
    type: boolean
    default: false
    description: >
      run cases whose V~, M~ or mu_pw, or a grain friction, lie outside the ranges the engine
      has been tested over (workflow.TESTED_RANGES: V~ 0.01-30, M~ 0.2-20, mu_pw and grain
      friction 0-1, the stability map's); by default such a config is refused
  studies:
    type: boolean
    default: false
    description: >
      plan the numerical studies too (rules/studies.smk: `accuracy`, `stability`,
      `accuracy_paper`; `snakemake --config studies=true -j2 accuracy`), with their settings
      from studies.yaml (studies.schema.yaml). Off, the paper's pipeline neither reads, checks
      nor plans them
  archive:
    type: [string, "null"]
    default: null
    description: >
      a folder of shipped results (archive/paper, relative to the workflow's folder or
      absolute), or null. When set, every configured case found there takes its profiles
      from it, and the packing too, instead of being simulated; each must have been made with
      this config's N, seed, grain friction, preparation and (V~, M~, mu_pw), or the workflow
      refuses to start. `snakemake results/figures/fig1.pdf --config archive=archive/paper`
      then runs no simulation
  grain_friction:
    type: number
    minimum: 0
    description: Coulomb friction between grains and between grains and bumpy walls (paper 0.5)
  cases:
    type: array
    minItems: 1
    description: the (V~, M~, mu_pw) triples to simulate, one simulation each
    items:
      type: object
      additionalProperties: false
      required: [V, M, mu_pw]
      properties:
        V: {type: number, exclusiveMinimum: 0, description: "bottom wall velocity / sqrt(g d)"}
        M: {type: number, exclusiveMinimum: 0, description: "top wall mass / (N m)"}
        mu_pw: {type: number, minimum: 0, description: "grain-sidewall friction coefficient"}
        settings:
          type: object
          additionalProperties: false
          # its properties are the simulate and solver settings (filled in from settings.py)
          description: >
            this case's own values of any simulate or solver setting, over those of the simulate
            and solver sections (for example a longer least warm-up for a case whose flow takes
            long to settle); the case's spec, its cost estimate and its checks use them
  realisations:
    type: object
    additionalProperties: false
    default: {seeds: [], cases: []}
    description: >
      independent realisations of some cases: each listed case runs again from the packing of
      each of these seeds (case id <case>_seed<k>), with the case's own settings. Figures 2 and
      5 draw them beside the seed's run, and `results/spread.nc` compares the spread between
      runs with the block errors, which see only the noise within one run
    properties:
      seeds:
        type: array
        uniqueItems: true
        default: []
        items: {type: integer, minimum: 0}
        description: the other packings' seeds (each unlike `seed`)
      cases:
        type: array
        default: []
        description: the configured cases to run again, by (V~, M~, mu_pw)
        items:
          type: object
          additionalProperties: false
          required: [V, M, mu_pw]
          properties:
            V: {type: number, exclusiveMinimum: 0}
            M: {type: number, exclusiveMinimum: 0}
            mu_pw: {type: number, minimum: 0}
  preparation:
    type: object
    additionalProperties: false
    required: [reference_load, coarse_dt, settle_time, fine_steps, fine_dt]
    properties:
      reference_load: {type: number, exclusiveMinimum: 0, description: "M~ of the top wall while the packing settles"}
      coarse_dt: {type: number, exclusiveMinimum: 0, description: "time step of deposition and settling"}
      settle_time: {type: number, exclusiveMinimum: 0, description: "settling time after the top wall is laid"}
      fine_steps: {type: integer, minimum: 0, description: "least number of final steps at the solver tolerance"}
      fine_dt: {type: number, exclusiveMinimum: 0, description: "time step of the final stage, which goes on until the bed is at rest"}
      fine_max_sweeps: {type: integer, minimum: 1, default: 1000, description: "sweep cap of the final stage (the production solver's)"}
      fine_tol: {type: number, exclusiveMinimum: 0, default: 1.666e-4, description: "solver tolerance of the final stage"}
      rest_sink_rate:
        type: number
        exclusiveMinimum: 0
        default: 1.0e-4
        description: "at rest: the top wall sinks by less than this (d per time unit) over one time unit"
      rest_mean_speed:
        type: number
        exclusiveMinimum: 0
        default: 1.0e-4
        description: "at rest: the grains' mean speed stays below this (sqrt(g d)) at every step of that time unit"
      rest_max_time:
        type: number
        minimum: 0
        default: 100.0
        description: >
          give up after this long (time units) in the final stage (0: no rest stage); the
          packing's attributes say whether the rest criterion was met (rest_reached) and what
          was reached
      walls:
        description: >
          how the bumpy bottom and top walls are built (scenes/walls.py;
          docs/studies/walls.md): kind random, a disordered layer of d spheres by random sequential
          addition at least min_distance apart (shallow bumps); kind square, a square lattice
          of spheres of diameter at pitch (touching at pitch = diameter: deep pockets). Every
          packing, raw record and profile records it (wall_construction) with its grip
          (wall_escape_depth)
        type: object
        additionalProperties: false
        required: [kind]
        properties:
          kind: {enum: [random, square]}
          min_distance: {type: number, exclusiveMinimum: 0, description: "random: least centre distance (d; default 0.6)"}
          pitch: {type: number, exclusiveMinimum: 0, description: "square: lattice pitch (d; default 1); l_x must be a whole number of pitches"}
          diameter: {type: number, exclusiveMinimum: 0, description: "the walls' spheres' diameter (d; default 1)"}
        allOf:
          - if: {properties: {kind: {const: random}}}
            then: {not: {required: [pitch]}}
          - if: {properties: {kind: {const: square}}}
            then: {not: {required: [min_distance]}}
  simulate:
    type: object
    additionalProperties: false
    required: [displacement_per_step, dt_max, warmup_displacement, production_displacement, sample_displacement]
    # the run lengths, time step and warm-up test are filled in from wallfriction/settings.py
    # (CASE_OPTIONS: each declared once, with its default, range and meaning)
    properties:
      progress_seconds: {type: number, exclusiveMinimum: 0, default: 60}
      checkpoint_seconds: {type: number, exclusiveMinimum: 0, default: 600}
      on_failed_balance:
        enum: [stop, keep_going]
        default: stop
        description: >
          what a case does when a balance check of its run fails (NaN, or beyond its tolerance,
          analysis/balance.py): stop (the job fails with the reason and no output; the records
          are kept in <case>.failed_balance.nc) or keep_going (the output is written with the
          failed check in its balance_* attributes); the same holds for the convergence check
          (max_nonconverged_share)
      max_nonconverged_share:
        type: number
        minimum: 0
        maximum: 1
        default: 0.01
        description: >
          the share of a case's production steps that may end at the solver's sweep cap
          (max_sweeps) before its job fails like a failed balance; any share above 0 is a
          warning in the job's log, on the console at the end of the run and in the report.
          The archived N = 10000 cases reach at most 0.085 %
  reduce:
    type: object
    additionalProperties: false
    description: profiles along z (issue on reductions); all optional
    properties:
      width: {type: number, exclusiveMinimum: 0, default: 2.0, description: "slice thickness"}
      n_blocks: {type: integer, minimum: 1, default: 10, description: "blocks of samples for the uncertainties"}
      pdf_heights: {type: array, items: {type: number}, description: "centres of the force-orientation PDF slices"}
      pdf_width: {type: number, exclusiveMinimum: 0, default: 5.0}
      n_angles: {type: integer, minimum: 4, default: 36}
  fit:
    type: object
    additionalProperties: false
    description: which slices enter the scaling fit
    properties:
      wall_margin: {type: number, minimum: 0, default: 3.0, description: "slices closer than this to a bumpy wall are left out"}
      min_contacts: {type: number, minimum: 0, default: 5.0, description: "least sidewall contacts per sample in a slice"}
  figures:
    type: object
    additionalProperties: false
    description: which cases figures 1-3 show (figures 4 and 5 show every case)
    properties:
      velocity_group:
        type: object
        additionalProperties: false
        required: [V, M]
        description: "figures 1 and 2: the (V~, M~) group, all its mu_pw (paper: V~ = 10, M~ = 0.2)"
        default: {V: 10, M: 0.2}
        properties: {V: {type: number}, M: {type: number}}
      pdf_cases:
        type: array
        minItems: 1
        description: "figure 3: the cases of the force-orientation PDFs (paper: V~ = 1, M~ = 0.2, mu_pw = 0.1 and 0.3)"
        default: [{V: 1, M: 0.2, mu_pw: 0.1}, {V: 1, M: 0.2, mu_pw: 0.3}]
        items:
          type: object
          additionalProperties: false
          required: [V, M, mu_pw]
          properties: {V: {type: number}, M: {type: number}, mu_pw: {type: number}}
  solver:
    type: object
    additionalProperties: false
    required: [tol, max_sweeps]
    # filled in from wallfriction/settings.py (SOLVER_OPTIONS: each option declared once)
    properties: {}
