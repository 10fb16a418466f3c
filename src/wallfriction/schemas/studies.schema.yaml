$schema: "https://json-schema.org/draft/2020-12/schema"
title: wallfriction numerical studies' configuration
description: >
  The settings of the numerical studies (studies.yaml, read with `--config studies=true`):
  run time against error, the stability map and the paper-scale comparison with LAMMPS. The
  other keys of the config are the pipeline's (config.schema.yaml). Lengths in d, times in
  sqrt(d/g).
type: object
properties:
  accuracy:
    type: object
    additionalProperties: false
    description: run time against error (`snakemake accuracy`); one factor varied at a time
    required: [n_grains, cases, warmup_displacement, production_displacement, sample_displacement, reference]
    properties:
      n_grains: {type: integer, minimum: 10, description: "grains of the study's packings"}
      seeds:
        type: array
        minItems: 2
        maxItems: 2
        items: {type: integer, minimum: 0}
        description: "packing seeds: the first for every run, the second for the noise floor"
      cases:
        type: array
        minItems: 1
        items:
          type: object
          additionalProperties: false
          required: [V, M, mu_pw]
          properties: {V: {type: number, exclusiveMinimum: 0}, M: {type: number, exclusiveMinimum: 0},
                       mu_pw: {type: number, minimum: 0}}
      warmup_displacement: {type: number, minimum: 0}
      production_displacement: {type: number, exclusiveMinimum: 0}
      sample_displacement: {type: number, exclusiveMinimum: 0}
      reference:
        type: object
        additionalProperties: false
        description: "the tight settings of the reference runs: simulate and solver keys"
        properties: {}  # filled in from wallfriction/settings.py
      vary:
        type: object
        additionalProperties: false
        description: "values tried for each factor, the others at config.yaml's defaults"
        # the factors of studies/plan.ACCURACY_FACTORS (a test checks), each an array of values
        # in its range from wallfriction/settings.py
        properties: {displacement_per_step: {}, tol: {}, max_sweeps: {}, production_displacement: {},
                     momentum: {}}
      reduce:
        type: object
        description: "reduce settings of the study's runs (keys as in `reduce`)"
  accuracy_paper:
    type: object
    additionalProperties: false
    description: >
      accuracy at paper scale against the LAMMPS reference (`snakemake accuracy_paper`, the
      lammps extra; studies/accuracy_paper.py): each case sheared into its steady state once,
      then the reference and each named setting from that state
    required: [n_grains, cases, warmup_displacement, production_displacement, sample_displacement, settings]
    properties:
      n_grains: {type: integer, minimum: 10}
      seeds: {type: array, minItems: 1, items: {type: integer, minimum: 0}, description: "packings (starting states)"}
      every_seed:
        type: array
        items: {type: string}
        description: "settings run from every seed's state (the noise floor); the others run from the
          first seed's only. Absent: every setting from every seed"
      cases:
        type: array
        minItems: 1
        items:
          type: object
          additionalProperties: false
          required: [V, M, mu_pw]
          description: "a case, optionally with its own window (the reference and every setting alike)"
          properties: {V: {type: number, exclusiveMinimum: 0}, M: {type: number, exclusiveMinimum: 0},
                       mu_pw: {type: number, minimum: 0},
                       warmup_displacement: {type: number, minimum: 0},
                       production_displacement: {type: number, exclusiveMinimum: 0},
                       sample_displacement: {type: number, exclusiveMinimum: 0},
                       settings: {type: array, minItems: 1, uniqueItems: true, items: {type: string},
                                  description: "the names of accuracy_paper.settings this case runs
                                    (absent: all); no two may give the same run (the same dt)"},
                       seeds: {type: array, minItems: 1, uniqueItems: true,
                               items: {type: integer, minimum: 0},
                               description: "the packings this case runs from (absent: the study's seeds)"},
                       variant: {type: string, pattern: "^[A-Za-z0-9.-]+$",
                                 description: "names a second entry of the same (V, M, mu_pw) with
                                   its own shear-in: its groups are <case>_<variant>_seed<n>, with
                                   their own state and reference"},
                       shear_in: {type: object, additionalProperties: false,
                                  description: "simulate and solver keys of this case's shear-in,
                                    over accuracy_paper.shear_in",
                                  properties: {}}}  # filled in from wallfriction/settings.py
      shear_in:
        type: object
        additionalProperties: false
        description: "simulate and solver keys of the shear-in run (the config's by default), e.g. the steadiness test"
        properties: {}  # filled in from wallfriction/settings.py
      warmup_displacement: {type: number, minimum: 0, description: "each run's warm-up from the sheared state"}
      production_displacement: {type: number, exclusiveMinimum: 0}
      sample_displacement: {type: number, exclusiveMinimum: 0}
      reference:
        type: object
        additionalProperties: false
        properties:
          kn: {type: number, exclusiveMinimum: 0, description: "normal stiffness (m g / d)"}
          dt: {type: number, exclusiveMinimum: 0, description: "LAMMPS time step (sqrt(d / g))"}
      archive:
        type: [string, "null"]
        description: "folder of shipped shear-in states and run profiles (studies/study_archive.py, written by
          `python -m wallfriction ship-study`): each is used instead of its run where its spec is the
          configured one; one that differs is not used, and the workflow says why. Relative to the
          workflow's folder"
      reference_threads:
        type: integer
        minimum: 1
        description: "OpenMP threads of each LAMMPS reference (its OPENMP styles); they spin at their
          barriers, so the rule asks for as many cores"
      settings:
        type: object
        minProperties: 1
        description: "named settings: simulate and solver keys (name both displacement_per_step and dt_max)"
        additionalProperties:
          type: object
          additionalProperties: false
          properties: {}  # filled in from wallfriction/settings.py
  stability:
    type: object
    additionalProperties: false
    description: the stability map (`snakemake stability`); short runs, one factor at a time
    required: [n_grains, steps]
    properties:
      n_grains: {type: integer, minimum: 10}
      seed: {type: integer, minimum: 0, default: 1}
      steps: {type: integer, minimum: 2, description: "steps per point"}
      base:
        type: object
        additionalProperties: false
        properties:
          V: {type: number, exclusiveMinimum: 0}
          M: {type: number, exclusiveMinimum: 0}
          mu_pw: {type: number, minimum: 0}
          mu: {type: number, minimum: 0}
          displacement_per_step: {type: number, exclusiveMinimum: 0}
          overlap: {type: number, minimum: 0, description: "initial overlap: grain diameters grown by this (d)"}
      vary:
        type: object
        additionalProperties: false
        properties:
          V: {type: array, items: {type: number, exclusiveMinimum: 0}}
          M: {type: array, items: {type: number, exclusiveMinimum: 0}}
          mu_pw: {type: array, items: {type: number, minimum: 0}}
          mu: {type: array, items: {type: number, minimum: 0}}
          displacement_per_step: {type: array, items: {type: number, exclusiveMinimum: 0}}
          overlap: {type: array, items: {type: number, minimum: 0}}
      cross_M:
        type: array
        items: {type: number, exclusiveMinimum: 0}
        description: "M~ values crossed with every time step of vary.displacement_per_step"
