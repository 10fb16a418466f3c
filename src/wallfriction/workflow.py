"""Pure-Python helpers shared by the Snakefile and the command line: case ids, config checks.

Nothing heavy is imported here (no numpy, numba or xarray), so that parsing the Snakefile and
dry runs stay fast.
"""

from __future__ import annotations

import json
import math
from importlib import resources

from wallfriction.settings import (
    CASE_OPTIONS,
    CASE_SOLVER_KEYS,
    RETIRED_OPTIONS,
    SIMULATE_KEYS,
    SOLVER_OPTIONS,
    CaseSpec,
    case_defaults,
    effective,
    run_steps,
    step_dt,
)


def fmt(x: float) -> str:
    """Shortest readable decimal for a config value: 0.1 -> '0.1', 10.0 -> '10' (never a float
    repr such as 0.30000000000000004)."""
    return f"{float(x):.6g}"


def case_id(V: float, M: float, mu_pw: float) -> str:
    """Readable case id, e.g. 'V1_M0.2_mu0.3'."""
    return f"V{fmt(V)}_M{fmt(M)}_mu{fmt(mu_pw)}"


def cases(config: dict) -> dict:
    """Case id -> {V, M, mu_pw} for every configured case, in config order."""
    out, index = {}, {}
    for k, c in enumerate(config["cases"]):
        cid = case_id(c["V"], c["M"], c["mu_pw"])
        if cid in out:
            j = index[cid]
            same = all(float(c[q]) == out[cid][q] for q in ("V", "M", "mu_pw"))
            why = "" if same else (": case ids keep 6 significant digits, so cases must differ in them "
                                   f"(cases.{j} {config['cases'][j]}, cases.{k} {c})")
            raise ValueError(f"config: cases.{k}: case {cid} is configured twice{why}")
        out[cid] = {"V": float(c["V"]), "M": float(c["M"]), "mu_pw": float(c["mu_pw"])}
        index[cid] = k
    return out


def realisations(config: dict) -> dict:
    """Realisation id ('<case>_seed<k>') -> {'case': the configured case it repeats, 'seed':
    its packing's seed}, for every case and seed of ``config['realisations']``, in config
    order (none when the section is absent)."""
    section = config.get("realisations") or {}
    out = {}
    for c in section.get("cases", []):
        cid = case_id(c["V"], c["M"], c["mu_pw"])
        for seed in section.get("seeds", []):
            out[f"{cid}_seed{int(seed)}"] = {"case": cid, "seed": int(seed)}
    return out


def check_realisations(config: dict) -> None:
    """Each realisation repeats a configured case from another packing (ValueError naming the
    key)."""
    section = config["realisations"]
    configured = cases(config)
    for k, c in enumerate(section["cases"]):
        cid = case_id(c["V"], c["M"], c["mu_pw"])
        if cid not in configured:
            raise ValueError(f"config: realisations.cases.{k}: {cid} is not a configured case")
    for k, seed in enumerate(section["seeds"]):
        if int(seed) == int(config["seed"]):
            raise ValueError(f"config: realisations.seeds.{k}: {seed} is the config's own seed "
                             "(a realisation starts from another packing)")


def spread_runs(config: dict) -> list[str]:
    """The runs that results/spread.nc compares: each repeated case, then its realisations."""
    out = []
    for rid, v in realisations(config).items():
        out += [r for r in (v["case"], rid) if r not in out]
    return out


def run_ids(config: dict) -> list[str]:
    """Every simulation the config asks for: its cases, then their realisations."""
    return list(cases(config)) + list(realisations(config))


def base_case(config: dict, run: str) -> str:
    """The configured case that ``run`` (a case id or a realisation id) is a run of."""
    extra = realisations(config)
    return extra[run]["case"] if run in extra else run


def run_seed(config: dict, run: str) -> int:
    """The seed of the packing that ``run`` starts from."""
    extra = realisations(config)
    return extra[run]["seed"] if run in extra else int(config["seed"])


def check_yaml_file(path) -> None:
    """Raise ValueError with the line and column of a YAML syntax error in ``path`` (Snakemake
    says only that the file is not valid JSON or YAML)."""
    import yaml

    try:
        with open(path) as f:
            yaml.safe_load(f)
    except yaml.YAMLError as err:
        from wallfriction.validation import yaml_error

        raise ValueError(yaml_error(path, err)) from None


def config_schema() -> dict:
    """The config schema: schemas/config.schema.yaml, with the ``solver`` properties and the
    ``simulate`` properties of the case filled in from settings.py's tables (each setting is
    declared there once; the YAML names none of them)."""
    import yaml

    text = resources.files("wallfriction").joinpath("schemas/config.schema.yaml").read_text()
    schema = yaml.safe_load(text)
    for section, table, keys in (("solver", SOLVER_OPTIONS, CASE_SOLVER_KEYS),
                                 ("simulate", CASE_OPTIONS, SIMULATE_KEYS)):
        node = schema["properties"][section]
        required = set(node.get("required", []))
        for k in keys:
            if k in node["properties"]:
                raise ValueError(f"config schema: {section}.{k} is declared in the YAML and in settings.py")
            # a required key has no default: the config must say it
            node["properties"][k] = table[k].schema(with_default=k not in required)
    schema["properties"]["cases"]["items"]["properties"]["settings"]["properties"] = setting_overrides()
    return schema


def setting_overrides() -> dict:
    """The schema of a set of settings laid over the simulate and solver sections (a case's
    own, a study's): any of their keys, without defaults (the sections' apply)."""
    return {**{k: CASE_OPTIONS[k].schema(with_default=False) for k in SIMULATE_KEYS},
            **{k: SOLVER_OPTIONS[k].schema(with_default=False) for k in CASE_SOLVER_KEYS}}


# the numerical studies' sections (studies.yaml): read and checked only by studies/plan.py,
# so the pipeline leaves them alone wherever a merged config holds them
STUDY_SECTIONS = ("accuracy", "stability", "accuracy_paper")


def fill_defaults(config: dict, schema: dict | None = None) -> dict:
    """Fill the schema's defaults into ``config`` in place, once, after validation: every
    missing key that has a default, in every section present, and sections that are missing but
    need nothing (``reduce``, ``fit``, ``figures``). Returns ``config``."""
    import copy

    def fill(node: dict, value: dict) -> None:
        for k, sub in node.get("properties", {}).items():
            if k not in value:
                if "default" in sub:
                    value[k] = copy.deepcopy(sub["default"])
                elif sub.get("type") == "object" and not sub.get("required") and _has_defaults(sub):
                    value[k] = {}
            if isinstance(value.get(k), dict) and sub.get("type") == "object":
                fill(sub, value[k])

    fill(schema or config_schema(), config)
    return config


def _has_defaults(node: dict) -> bool:
    return any("default" in s or (s.get("type") == "object" and _has_defaults(s))
               for s in node.get("properties", {}).values())


# A step may move the bottom wall by at most this (d): the largest overlap grows as about
# 0.45 V dt (docs/studies.md, "Stability"), so 0.1 d keeps it near the 0.05 d that the stability map
# calls unstable.
MAX_DISPLACEMENT_PER_STEP = 0.1
# and a run takes fewer steps than this: 1e10 steps of the cheapest case (N = 1000, a few ms
# each) are years of CPU, so a count beyond it is a typo (dt_max = 1e-30), not a run
MAX_STEPS = 1e10


def check_settings(config: dict) -> None:
    """Refuse, before any job, numerical settings that cannot give a result (ValueError naming
    the key and the case)."""
    n_blocks = int(config["reduce"]["n_blocks"])
    for k, (cid, c) in enumerate(cases(config).items()):
        sim = case_spec(config, cid)  # the simulate section with the case's own settings
        own = case_settings(config, cid)
        key = {n: f"cases.{k}.settings.{n}" if n in own else f"simulate.{n}"  # where it came from
               for n in ("sample_displacement", "production_displacement")}
        disp = c["V"] * step_dt(c["V"], sim["displacement_per_step"], sim["dt_max"])
        longest = max(sim["warmup_displacement"], sim["max_warmup_displacement"],
                      sim["production_displacement"])
        if not longest / disp < MAX_STEPS:  # also an overflow to infinity (a step of 1e-308 d)
            capped = sim["dt_max"] * c["V"] < sim["displacement_per_step"]
            name = "dt_max" if capped else "displacement_per_step"
            where = f"cases.{k}.settings.{name}" if name in own else f"simulate.{name}"
            raise ValueError(f"config: {where}: case {cid} would move the bottom wall by "
                             f"{disp:g} d per step, so {longest:g} d would take more than "
                             f"{MAX_STEPS:.0e} steps")
        _, _, n_prod, every = run_steps(c["V"], sim["displacement_per_step"], sim["dt_max"],
                                         sim["warmup_displacement"], sim["production_displacement"],
                                         sim["sample_displacement"])
        if disp > MAX_DISPLACEMENT_PER_STEP:
            raise ValueError(f"config: simulate: case {cid} moves the bottom wall by {disp:g} d per "
                             f"step, above {MAX_DISPLACEMENT_PER_STEP:g} d (overlaps grow as 0.45 V dt)")
        if disp > sim["sample_displacement"] * (1 + 1e-9):
            raise ValueError(f"config: {key['sample_displacement']}: {sim['sample_displacement']:g} d "
                             f"is shorter than one step of case {cid} ({disp:g} d)")
        n_samples = n_prod // every
        if n_samples < max(2, n_blocks):
            raise ValueError(f"config: {key['production_displacement']}: case {cid} would have "
                             f"{n_samples} samples, fewer than reduce.n_blocks = {n_blocks} (and at "
                             "least 2 are needed for an uncertainty)")


# Grains per d of bed height in the paper's 20 d x 10 d box: n = phi / (pi/6 <d^3>) = 1.13 per
# d^3 at phi = 0.6 (diameters uniform on [0.9, 1.1] d, <d^3> = 1.01), times 200 d^2.
GRAINS_PER_D_OF_HEIGHT = 227.0


def check_figures(config: dict) -> None:
    """The figures' case selections match configured cases, and the bed is tall enough for
    slices beyond the fit's wall margin (ValueError naming the key)."""
    fig = config["figures"]
    group = fig["velocity_group"]
    if not matching_cases(config, **group):
        raise ValueError(f"config: figures.velocity_group: V = {fmt(group['V'])}, M = {fmt(group['M'])} "
                         "matches no configured case (figures 1 and 2 show its mu_pw)")
    for k, c in enumerate(fig["pdf_cases"]):
        if not matching_cases(config, **c):
            raise ValueError(f"config: figures.pdf_cases.{k}: {case_id(c['V'], c['M'], c['mu_pw'])} is "
                             "not a configured case (figure 3 shows it)")
    height = config["n_grains"] / GRAINS_PER_D_OF_HEIGHT
    margin = float(config["fit"]["wall_margin"])
    width = float(config["reduce"]["width"])
    if height - 2.0 * margin < width:
        raise ValueError(f"config: n_grains: {config['n_grains']} grains make a bed of about {height:.1f} d, "
                         f"too thin for one {width:g} d slice farther than fit.wall_margin = {margin:g} d "
                         "from both bumpy walls (figures 4 and 5 and the fit use only those)")


def validate_config(config: dict) -> None:
    """Raise ValueError naming the key path of the first problem; then fill in the schema's
    defaults (fill_defaults), so that every later reader finds every key."""
    from wallfriction.validation import first_nonfinite, first_schema_error

    schema = config_schema()
    # `--config studies=true` arrives as the string 'true' (Snakemake reads only True as a bool)
    for key, prop in schema["properties"].items():
        if prop.get("type") == "boolean" and str(config.get(key)).lower() in ("true", "false"):
            config[key] = str(config[key]).lower() == "true"
    pipeline = {k: v for k, v in config.items() if k not in STUDY_SECTIONS}
    message = first_schema_error(schema, pipeline) or first_nonfinite(pipeline)
    if message:
        raise ValueError(f"config: {message}")
    fill_defaults(config, schema)
    cases(config)
    check_realisations(config)
    check_tested_ranges(config)
    check_settings(config)
    check_figures(config)


# The physical inputs over which the engine has been run and checked: the stability map's
# ranges (studies.yaml's stability section; docs/studies.md, "Stability"), which hold the
# paper's (V~ 0.1-10, M~ 0.2-2, mu_pw 0.05-0.3, grain friction 0.5). Beyond them a run may
# still work (a case at mu_pw = 2 ran, with 6.9 % of its steps at the sweep cap), unchecked.
TESTED_RANGES = {"V": (0.01, 30.0), "M": (0.2, 20.0), "mu_pw": (0.0, 1.0)}
TESTED_GRAIN_FRICTION = (0.0, 1.0)


def check_tested_ranges(config: dict) -> None:
    """ValueError for a case or grain friction outside the tested ranges, unless the config
    says ``allow_untested_inputs: true``."""
    if config.get("allow_untested_inputs"):
        return
    found = [(f"cases.{k}.{name}", c[name], TESTED_RANGES[name])
             for k, c in enumerate(config["cases"]) for name in TESTED_RANGES
             if not TESTED_RANGES[name][0] <= float(c[name]) <= TESTED_RANGES[name][1]]
    mu = float(config["grain_friction"])
    if not TESTED_GRAIN_FRICTION[0] <= mu <= TESTED_GRAIN_FRICTION[1]:
        found.append(("grain_friction", mu, TESTED_GRAIN_FRICTION))
    if found:
        key, value, (low, high) = found[0]
        raise ValueError(f"config: {key} = {value:g} is outside the range the engine has been "
                         f"tested over ({low:g} to {high:g}: the stability map, docs/studies.md); "
                         "set allow_untested_inputs: true to run it anyway")


def matching_cases(config: dict, **values) -> list[str]:
    """Ids of the configured cases whose V, M (and mu_pw) equal the given values."""
    out = []
    for cid, c in cases(config).items():
        if all(abs(c[k] - float(v)) < 1e-12 for k, v in values.items()):
            out.append(cid)
    return out


def figure_cases(config: dict, number: int) -> list[str]:
    """The cases a figure shows: 1 and 2 the velocity group (all its mu_pw), 3 the PDF cases,
    4 and 5 every case (``config`` validated, so with the schema's defaults)."""
    fig = config["figures"]
    if number in (1, 2):
        return matching_cases(config, **fig["velocity_group"])
    if number == 3:
        picked = []
        for c in fig["pdf_cases"]:
            picked += matching_cases(config, **c)
        return picked
    return list(cases(config))


def case_settings(config: dict, cid: str) -> dict:
    """The settings that case ``cid`` sets for itself (its ``settings`` entry; {} if none)."""
    for c in config["cases"]:
        if case_id(c["V"], c["M"], c["mu_pw"]) == cid:
            return dict(c.get("settings", {}))
    raise KeyError(cid)


def case_spec(config: dict, cid: str) -> dict:
    """Everything the simulate step of one case reads (the config slice passed to the rule):
    the simulate and solver sections, with the case's own settings over them. A realisation id
    gets its case's spec under its own id (the packing is what differs)."""
    base = base_case(config, cid)
    c = cases(config)[base]
    sim = config["simulate"]
    return {"case": cid, **c, "mu": config["grain_friction"], **sim, **config["solver"],
            **case_settings(config, base)}


def packing_spec(config: dict) -> dict:
    return {"n": config["n_grains"], "seed": config["seed"], "mu": config["grain_friction"],
            **config["preparation"]}


def as_json(d: dict) -> str:
    return json.dumps(d, sort_keys=True)


def same_walls_spelled(spec: dict) -> dict:
    """A packing spec with its ``walls`` written out in full (scenes/walls.construction): a
    spec without the key (the config leaves it out, or the packing predates the option) is the
    random layer, so that equal constructions compare equal however they were written."""
    from wallfriction.scenes.walls import construction

    return {**spec, "walls": construction(spec.get("walls"))}


def packing_spec_for(config: dict, n: int, seed: int) -> dict:
    """The preparation of a packing of ``n`` grains with ``seed`` (the studies use their own)."""
    return {**packing_spec(config), "n": int(n), "seed": int(seed)}


def packing_path(n: int, seed: int) -> str:
    return f"results/prepared/N{int(n)}_seed{int(seed)}.nc"


def figure_realisations(config: dict, number: int) -> list[str]:
    """The realisations a figure draws beside its cases' runs: figure 2 those of its velocity
    group, figure 5 all; the others none."""
    if number not in (2, 5):
        return []
    shown = set(figure_cases(config, number))
    return [r for r, v in realisations(config).items() if v["case"] in shown]


# -- shipped results ---------------------------------------------------------------------------
def archive_index(config: dict, basedir) -> dict:
    """With ``config['archive']`` set: {'packing': its path, 'packings': {seed: path} (the
    config's seed and the realisations' it holds), 'cases': {case or realisation id: profile
    path} for the configured runs it holds, 'differences': {case id: {setting: (archived,
    configured)}}, 'gaps': {figure number: the case ids it shows that the archive lacks}}.
    The archive must hold this config's packing (N, seed, grain friction and preparation alike)
    and its cases the same (V~, M~, mu_pw, grain friction), else ValueError; numerical settings
    may differ and are listed. Without it: no cases, no packing, no gaps."""
    from pathlib import Path

    from wallfriction.archive import PHYSICAL_KEYS, read_manifest

    if config["archive"] is None:  # validated: the schema's default is filled in
        return {"packing": None, "packings": {}, "cases": {}, "differences": {}, "gaps": {}}
    folder = Path(config["archive"])
    folder = folder if folder.is_absolute() else Path(basedir) / folder
    try:
        manifest = read_manifest(folder)
    except ValueError as err:
        raise ValueError(f"config: archive: {err}") from None
    def check_packing(archived, wanted, which):  # the same preparation, however its walls are spelled
        archived, wanted = same_walls_spelled(archived), same_walls_spelled(wanted)
        if archived != wanted:
            keys = sorted(k for k in set(archived) | set(wanted) if archived.get(k) != wanted.get(k))
            raise ValueError(f"config: archive: {folder}'s {which} was prepared with "
                             + ", ".join(f"{k} = {archived.get(k)}" for k in keys) + "; this config has "
                             + ", ".join(f"{k} = {wanted.get(k)}" for k in keys))

    check_packing(manifest["packing"]["spec"], packing_spec(config), "packing")
    packings = {int(config["seed"]): str(folder / manifest["packing"]["file"])}
    wanted_seeds = {run_seed(config, r) for r in realisations(config)}
    for seed_text, pack in manifest.get("realisation_packings", {}).items():
        seed = int(seed_text)
        if seed in wanted_seeds:
            check_packing(pack["spec"], packing_spec_for(config, config["n_grains"], seed),
                          f"packing of seed {seed}")
            packings[seed] = str(folder / pack["file"])
    found, differences = {}, {}
    defaults = case_defaults()
    for cid in run_ids(config):
        entry = manifest["cases"].get(cid)
        seed = run_seed(config, cid)
        # a case line without a seed was run from the archive's own packing
        if entry is None or seed not in packings or int(entry.get("seed", config["seed"])) != seed:
            continue
        ran, spec = entry["case_spec"], case_spec(config, cid)
        off = [k for k in PHYSICAL_KEYS if float(ran[k]) != float(spec[k])]
        if off:
            raise ValueError(f"config: archive: {cid} in {folder} was run with "
                             + ", ".join(f"{k} = {ran[k]}" for k in off) + ", this config has "
                             + ", ".join(f"{k} = {spec[k]}" for k in off))
        found[cid] = str(folder / entry["file"])
        # as the engine runs them (settings.effective: an option the archived run's version did
        # not have ran at its default, an inert one is left out); run options are not settings
        ran, wanted_spec = effective(ran), effective({k: v for k, v in spec.items() if k in defaults})
        changed = {k: (ran.get(k), wanted_spec.get(k)) for k in set(ran) | set(wanted_spec)
                   if (k in defaults or k in RETIRED_OPTIONS) and ran.get(k) != wanted_spec.get(k)}
        if changed:
            differences[cid] = changed
    # what a figure built "from the archive" would still simulate
    gaps = {n: missing for n in range(1, 6)
            if (missing := [c for c in figure_cases(config, n) + figure_realisations(config, n)
                            if c not in found])}
    return {"packing": packings[int(config["seed"])], "packings": packings, "cases": found,
            "differences": differences, "gaps": gaps}


# -- cost model (cluster resources and the `estimate` command) ------------------------------------
# One thread, nothing else running. A step is its NLGS sweeps plus the rest (contacts, Delassus
# blocks, diagnostics, records); both scale as N. Measured at N = 10000, V~ = 1, M~ = 0.2,
# mu_pw = 0.3 with config.yaml's settings, from a steady state (benchmarks/cost_vs_lammps.py,
# benchmarks/results/cost_vs_lammps_2026-12-24.json; docs/studies.md, "Where a step's time
# goes"): 16.25 s per d in the sweeps at 200 steps per d and a median of 73 sweeps per step,
# 1.57 s per d in the rest. The sheared runs of archive/paper, most beside another run on a
# 2-core machine, cost 0.99-1.27 times the model, median 1.09 (benchmarks/cost_model.py).
SWEEP_SECONDS_PER_GRAIN = 16.25 / (200 * 73) / 10000
STEP_SECONDS_PER_GRAIN = 1.57 / 200 / 10000
TWO_THREAD_SPEEDUP = 1.72  # the sweep on two threads (benchmarks/results/threads_2026-12-15.json)
# Median sweeps per step at N = 10000 and tol 1e-3 in the productions of archive/paper (its
# manifest's solver_sweeps_median), for the sheared cases: V~ = 1, M~ = 0.2, mu_pw 0.1-0.3: 74, 74,
# 76; V~ = 1, M~ = 2: 59, 57. A plug (mu_pw = 0.05) needs fewer (33 at V~ = 1), which the model,
# knowing no regime, overestimates.
SWEEPS_N10000 = {0.2: 74.0, 2.0: 58.0}
MEASURED_TOL = 1.0e-3
# Slow and fast shear need fewer sweeps per step than V~ = 1: medians of 22 at V~ = 0.1
# (docs/studies.md, "Where a step's time goes") and of 39, 40, 41 and 45 at V~ = 10 (archive/paper,
# mu_pw 0.1-0.3 and the second realisation) against 74 at V~ = 1; interpolated in log V between
# these and held beyond them
SWEEP_FACTOR_BY_V = {0.1: 22.0 / 74.0, 1.0: 1.0, 10.0: 40.5 / 74.0}


# The position projection (engine/projection.py; the V~ = 0.1 cases' default since 2026-12-23)
# adds its own Gauss-Seidel sweeps to each step, and a few NLGS sweeps. Measured from
# archive/accuracy_paper's steady projection state at V~ = 0.1, N = 10000, one thread, with
# nothing else running, since its passes are written out (2026-12-24): medians of two rounds,
# 30.6 / 35.3 / 31.6 CPU s per d plain against 38.0 at projection_tol 0.1, 38.7 at 0.5 and
# 34.1 at 1.0 (benchmarks/projection.py; benchmarks/results/projection_tol_2026-12-24.json;
# docs/studies.md, "Where a step's time goes"). Before, from a 35 d shear-in state: 5.2, 2.05
# and 1.65. Interpolated in log projection_tol, held at the ends
PROJECTION_STEP_FACTOR_BY_TOL = {0.1: 38.0 / 30.6, 0.5: 38.7 / 35.3, 1.0: 34.1 / 31.6}


def _log_interpolated(table: dict, x: float) -> float:
    """Piecewise-linear in log x between a table's measured points; held beyond its ends."""
    points = sorted(table.items())
    if x <= points[0][0]:
        return points[0][1]
    for (x0, f0), (x1, f1) in zip(points, points[1:], strict=False):
        if x <= x1:
            return f0 + math.log(x / x0) / math.log(x1 / x0) * (f1 - f0)
    return points[-1][1]


def sweep_factor(V: float) -> float:
    return _log_interpolated(SWEEP_FACTOR_BY_V, V)


def projection_factor(projection_slop: float, projection_tol: float) -> float:
    """The step's cost with the position projection over the plain scheme's (1 where it is off)."""
    return _log_interpolated(PROJECTION_STEP_FACTOR_BY_TOL, projection_tol) if projection_slop > 0 else 1.0


def sweeps_per_step(n: int, M: float, max_sweeps: int, tol: float = MEASURED_TOL, V: float = 1.0) -> float:
    """Median sweeps per step. The warm sheared cell's Quad falls about as 1 / sweeps
    (benchmarks/convergence.png), so the sweeps scale as MEASURED_TOL / tol (at tol 1.666e-4
    the cell took 449, six times the 74 at tol 1e-3), and as the bed height^0.5 (N^0.5 at a
    fixed box); times ``sweep_factor(V)`` for slow and fast shear."""
    base = SWEEPS_N10000[2.0] if M >= 1.0 else SWEEPS_N10000[0.2]
    return min(base * (n / 10000) ** 0.5 * MEASURED_TOL / tol * sweep_factor(V), float(max_sweeps))


def least_warmup_displacement(spec: dict) -> float:
    """The shortest warm-up a simulate spec can end with (d): ``CaseSpec.warmup_bounds``' least
    (``warmup_displacement``, and with a warm-up until steady at least the windows its
    steadiness test needs)."""
    case, _ = CaseSpec.from_job(spec)
    return case.warmup_bounds()[0] * case.dt * case.V


def spec_cost(spec: dict, n: int, threads: int = 1) -> dict:
    """The cost model's estimate for one simulate spec (a case_spec, or a study's run): steps,
    seconds per step and wall hours on ``threads``. A warm-up until steady is counted at its
    least (``CaseSpec.warmup_bounds``); ``hours_cap`` counts it at its cap."""
    case, _ = CaseSpec.from_job(spec)
    least, most, _ = case.warmup_bounds()
    prod = case.steps()[1]
    sweeps = sweeps_per_step(n, case.M, case.max_sweeps, case.tol, case.V)
    step = sweeps * n * SWEEP_SECONDS_PER_GRAIN
    step /= TWO_THREAD_SPEEDUP if threads >= 2 else 1.0  # the sweep has 2 slabs: no gain beyond
    step += n * STEP_SECONDS_PER_GRAIN
    step *= projection_factor(case.projection_slop, case.projection_tol)
    return {"steps": least + prod, "seconds_per_step": step, "hours": (least + prod) * step / 3600.0,
            "hours_cap": (most + prod) * step / 3600.0, "threads": threads}


def case_cost(config: dict, cid: str, threads: int | None = None) -> dict:
    """The cost model's estimate for one case on ``threads`` (default: the config's
    ``threads_per_simulation``)."""
    threads = int(threads or config["threads_per_simulation"])
    return {"case": cid, **spec_cost(case_spec(config, cid), int(config["n_grains"]), threads)}


def simulate_runtime_minutes(config: dict, cid: str, threads: int | None = None, safety: float = 2.0) -> int:
    """SLURM ``runtime`` of a simulate job: the model's estimate times ``safety`` (the archived
    sheared runs cost up to 1.27 times the model, the V~ = 10 plug 1.3 times; and a warm-up until
    steady can run longer than the least the model counts), at least 10 minutes. A job killed
    at its limit resumes from its checkpoint."""
    return max(10, int(60.0 * safety * case_cost(config, cid, threads)["hours"]) + 1)


def load_config(paths) -> dict:
    """Config files merged as Snakemake's --configfile does: dicts recursively, lists replaced."""
    import yaml

    def merge(a, b):
        for k, v in b.items():
            if isinstance(v, dict) and isinstance(a.get(k), dict):
                merge(a[k], v)
            else:
                a[k] = v

    config: dict = {}
    for path in paths:
        with open(path) as f:
            merge(config, yaml.safe_load(f) or {})
    return config


def prepare_runtime_minutes(config: dict, n: int, safety: float = 2.0) -> int:
    """SLURM ``runtime`` of a prepare job: deposition and settling (measured: 104 s at
    N = 10000, 20 s at 1000, so 0.02 s per grain with margin), then at most
    30 time units of the rest stage (beds came to rest after 8 to 22; ``rest_max_time`` caps
    it), whose steps cost about 2.5x a sheared step of the model at the stage's tolerance while
    the bed compacts (measured at N = 1000: 36 ms against 14), times ``safety``. The rest stage
    is checkpointed, so a job killed at its limit resumes when retried. (At tol 1e-3, dt 5e-3
    this overestimates: N = 10000 was at rest after 8 time units, 152 CPU s in all,
    docs/notes/2026-12-16-paper-runs.md at commit 2276497.)"""
    prep = config["preparation"]
    step = sweeps_per_step(n, 0.2, prep["fine_max_sweeps"], tol=prep["fine_tol"]) * n \
        * SWEEP_SECONDS_PER_GRAIN * 2.5
    rest_steps = min(30.0, float(prep["rest_max_time"])) / float(prep["fine_dt"])
    seconds = 0.02 * n + (rest_steps + prep["fine_steps"]) * step
    return max(10, int(safety * seconds / 60.0) + 1)


def end_of_run(profiles: dict[str, str]) -> str:
    """What a user reads when a Snakemake run ends: the cases whose checks flagged something
    (analysis/run_health.py; of ``profiles``, {case: profile path}, those that exist), and where
    the figures are (Snakemake runs in its -d folder: the path is under it)."""
    from pathlib import Path

    from wallfriction.analysis.run_health import profile_warnings_of, summary

    found = {case: profile_warnings_of(path) for case, path in profiles.items() if Path(path).exists()}
    lines = [summary(found)]
    figures = sorted(Path("results/figures").glob("fig*.pdf"))
    if figures:
        lines.append(f"figures in {Path('results/figures').resolve()}: " + ", ".join(f.name for f in figures))
    return "\n".join(line for line in lines if line)

