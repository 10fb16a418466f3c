"""The numerical studies' plan: the runs of the accuracy study, the stability map and the
paper-scale comparison with LAMMPS, by readable id, from the config's ``accuracy``,
``stability`` and ``accuracy_paper`` sections, and the checks of those sections.

The paper pipeline (workflow.py, the rules that make the figures) plans none of this: only
rules/studies.smk, included with ``--config studies=true``, and the study commands of the CLI
call it.
"""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path

from wallfriction.settings import CaseSpec
from wallfriction.studies import study_archive
from wallfriction.workflow import (
    STUDY_SECTIONS,
    case_id,
    fill_defaults,
    fmt,
    packing_path,
    setting_overrides,
    spec_cost,
)

# LAMMPS's cell at N = 10000 on one core: 13-20 s per time unit sqrt(d / g) (docs/studies.md)
LAMMPS_SECONDS_PER_TIME_UNIT_N10000 = 20.0


def studies_schema() -> dict:
    """schemas/studies.schema.yaml, with each set of settings over the simulate and solver
    sections (a reference's, a shear-in's, a named setting's) filled in from settings.py, and
    the accuracy study's factors given the ranges of their settings."""
    import yaml

    text = resources.files("wallfriction").joinpath("schemas/studies.schema.yaml").read_text()
    schema = yaml.safe_load(text)
    overrides = setting_overrides()
    acc = schema["properties"]["accuracy"]["properties"]
    acc["reference"]["properties"] = dict(overrides)
    vary = acc["vary"]["properties"]  # the factors the YAML names
    acc["vary"]["properties"] = {k: {"type": "array", "items": overrides[k]} for k in vary}
    paper = schema["properties"]["accuracy_paper"]["properties"]
    paper["shear_in"]["properties"] = dict(overrides)
    paper["cases"]["items"]["properties"]["shear_in"]["properties"] = dict(overrides)
    paper["settings"]["additionalProperties"]["properties"] = dict(overrides)
    return schema


def validate_studies(config: dict) -> None:
    """The studies' sections of ``config`` (studies.yaml, after the pipeline's validate_config
    has checked the rest): ValueError naming the key path of the first problem, then their
    defaults filled in and the paper-scale study's settings checked (check_paper_settings)."""
    from wallfriction.validation import first_nonfinite, first_schema_error

    schema = studies_schema()
    sections = {k: config[k] for k in STUDY_SECTIONS if k in config}
    message = first_schema_error(schema, sections) or first_nonfinite(sections)
    if message:
        raise ValueError(f"config: {message}")
    fill_defaults(sections, schema)
    config.update(sections)
    check_paper_settings(config)


def paper_case_label(case: dict) -> str:
    """A study case's name: its case id, with its ``variant`` (its own shear-in) after it."""
    cid = case_id(case["V"], case["M"], case["mu_pw"])
    return f"{cid}_{case['variant']}" if "variant" in case else cid


def paper_case_settings(acc: dict, case: dict) -> list[str]:
    """The names of accuracy_paper.settings that a study case runs: its own ``settings`` list,
    else every one, in the order of accuracy_paper.settings."""
    listed = case.get("settings", list(acc["settings"]))
    return [name for name in acc["settings"] if name in listed]


def check_paper_settings(config: dict) -> None:
    """every_seed and each study case name known settings, and no two of a case's give the same run: dt =
    min(displacement_per_step / V, dt_max), so settings that differ only in how they reach one
    dt (tol1e-3_dps5e-3 and the defaults at V~ = 1) would spend hours on one run twice."""
    acc = config.get("accuracy_paper")
    if not acc:
        return
    named = {f"cases.{k}.settings": c.get("settings", []) for k, c in enumerate(acc["cases"])}
    for key, names in {"every_seed": acc.get("every_seed", []), **named}.items():
        unknown = sorted(set(names) - set(acc["settings"]))
        if unknown:
            raise ValueError(f"config: accuracy_paper.{key}: {', '.join(unknown)} is not one of "
                             "accuracy_paper.settings")
    labels = [paper_case_label(c) for c in acc["cases"]]
    twice = sorted({lab for lab in labels if labels.count(lab) > 1})
    if twice:
        raise ValueError(f"config: accuracy_paper.cases: {', '.join(twice)} is listed twice; give "
                         "each entry of one (V, M, mu_pw) its own variant")
    base = {**config["simulate"], **config["solver"]}
    for k, c in enumerate(acc["cases"]):
        seen = {}
        for name in paper_case_settings(acc, c):
            run = {**base, **acc["settings"][name]}
            dt = min(run.pop("displacement_per_step") / float(c["V"]), run.pop("dt_max"))
            key = json.dumps({**run, "dt": dt}, sort_keys=True, default=str)
            if key in seen:
                raise ValueError(
                    f"config: accuracy_paper.cases.{k}: settings {seen[key]} and {name} give the same "
                    f"run at V~ = {fmt(c['V'])} (dt = {dt:g}); list one of them in the case's settings")
            seen[key] = name



ACCURACY_FACTORS = {"displacement_per_step": "dps", "tol": "tol", "max_sweeps": "cap",
                    "production_displacement": "avg", "momentum": "mom"}


def accuracy_runs(config: dict) -> dict:
    """'<case>/<variant>' -> {'spec': simulate spec, 'packing': path, 'factor', 'value', 'seed'}.

    Variants: 'reference' (tight settings, seed 1), 'reference_seed2' (the same on the second
    seed's packing: the statistical noise floor), 'default' (config.yaml's simulate and solver
    settings) and one run per listed value of each factor, the others at their defaults. Every
    run has the study's own warm-up, window and sampling.
    """
    acc = config.get("accuracy")
    if not acc:
        return {}
    seeds = acc.get("seeds", [1, 2])
    window = {k: acc[k] for k in ("warmup_displacement", "production_displacement", "sample_displacement")}
    # a capped sweep count is one of the factors whose error the study measures: its steps at
    # the cap are the point, not a failure
    base = {**config["simulate"], **config["solver"], **window, "mu": config["grain_friction"],
            "progress_seconds": 60, "checkpoint_seconds": 600, "max_nonconverged_share": 1.0}
    out = {}
    for c in acc["cases"]:
        cid = case_id(c["V"], c["M"], c["mu_pw"])
        triple = {"V": float(c["V"]), "M": float(c["M"]), "mu_pw": float(c["mu_pw"])}

        def add(variant, settings, factor, value, seed, cid=cid, triple=triple):
            key = f"{cid}/{variant}"
            spec = {**base, **settings, **triple, "case": key}
            # the time step follows the displacement per step: no cap below it
            spec["dt_max"] = max(spec["dt_max"], spec["displacement_per_step"] / triple["V"])
            out[key] = {"spec": spec, "packing": packing_path(acc["n_grains"], seed), "factor": factor,
                        "value": value, "seed": seed, "case": cid, "variant": variant}

        ref = acc["reference"]
        add("reference", ref, "reference", None, seeds[0])
        add(f"reference_seed{seeds[1]}", ref, "noise", None, seeds[1])
        add("default", {}, "default", None, seeds[0])
        for factor, values in acc.get("vary", {}).items():
            for value in values:
                add(f"{ACCURACY_FACTORS[factor]}{fmt(value)}", {factor: value}, factor, value, seeds[0])
    return out


# -- accuracy at paper scale, against the LAMMPS reference --------------------------------------
def accuracy_paper_runs(config: dict, basedir=".") -> dict:
    """The paper-scale study's jobs (studies/accuracy_paper.py), by readable id:

    - '<case>_seed<s>/shear_in': the case sheared from the packing into its steady state, once,
      with config.yaml's settings and the steadiness test, and the study's and the case's
      ``shear_in`` over them (its end state is every other run's start: a plug case is sheared
      into the plug once). A case with a ``variant`` is '<case>_<variant>' throughout;
    - '<case>_seed<s>/lammps': the LAMMPS reference from that state;
    - '<case>_seed<s>/<setting>': the project with each named setting of the case (its
      ``settings`` list, else all) from that state, over the study's window or the case's own;
      from the second seed on, only the settings of
      ``every_seed`` (where given), which with the reference measure the run-to-run spread
      between two starting states.

    Each entry: kind ('shear_in', 'reference', 'run'), case id, seed, spec (simulate's or the
    reference's), start (the packing or shear-in state file it starts from) and state (the
    shear-in's end state); a reference's or setting's also its profile file.

    With ``accuracy_paper.archive`` (studies/study_archive.py), a state shipped there whose shear-in
    spec is the configured one replaces the shear-in (start and state name the shipped file), and
    a shipped profile replaces its run (profile names it; ``shipped`` is True). A shipped piece
    that does not match is not used, and the group's shear-in entry says why (``archive_notes``).
    """
    acc = config.get("accuracy_paper")
    if not acc:
        return {}
    folder = acc.get("archive")
    if folder is not None:
        folder = Path(folder) if Path(folder).is_absolute() else Path(basedir) / folder
        if not folder.is_dir():
            raise ValueError(f"config: accuracy_paper.archive: no folder {folder}")
        manifest = study_archive.read_manifest(folder)
    base = {**config["simulate"], **config["solver"], "mu": config["grain_friction"],
            "progress_seconds": 300, "checkpoint_seconds": 600}
    out = {}
    for c in acc["cases"]:
        # the study's window, or the case's own (the same for the reference and every setting)
        window = {k: c.get(k, acc[k]) for k in ("warmup_displacement", "production_displacement",
                                                "sample_displacement")}
        cid = paper_case_label(c)
        triple = {"V": float(c["V"]), "M": float(c["M"]), "mu_pw": float(c["mu_pw"])}
        for seed_index, seed in enumerate(c.get("seeds", acc.get("seeds", [1]))):
            group = f"{cid}_seed{int(seed)}"
            shear = {**base, **acc.get("shear_in", {}), **c.get("shear_in", {}), **triple,
                     "case": f"{group}/shear_in"}
            shear["production_displacement"] = shear["sample_displacement"] = max(
                shear.get("sample_displacement", 1.0), 1.0)
            runs = {"lammps": ("reference", {**triple, "mu": config["grain_friction"],
                                             **acc.get("reference", {}), **window,
                                             "case": f"{group}/lammps"})}
            for name in paper_case_settings(acc, c):
                if seed_index > 0 and name not in acc.get("every_seed", acc["settings"]):
                    continue
                settings = acc["settings"][name]
                # dt = min(displacement_per_step / V, dt_max): a setting names both
                runs[name] = ("run", {**base, **settings, **window, **triple, "case": f"{group}/{name}",
                                      "steady_window": 0.0})
            shear_case = CaseSpec.from_job(shear)[0]
            use = study_archive.nothing_used()
            if folder is not None:  # the spec each run's profile records
                recorded = {name: (CaseSpec.from_job(spec)[0].__dict__ if kind == "run" else spec)
                            for name, (kind, spec) in runs.items()}
                use = study_archive.usable(folder, manifest, group, shear_case.__dict__, recorded)
            state = use["state"] or f"results/accuracy_paper/state/{group}.nc"
            tag = {"group": group, "case": cid, "seed": seed, "state": state}
            out[f"{group}/shear_in"] = {
                "kind": "shear_in", **tag, "spec": shear, "shipped": use["state"] is not None,
                "start": packing_path(acc["n_grains"], seed),
                "archive_notes": [f"accuracy_paper.archive: {n}" for n in use["notes"]]}
            for name, (kind, spec) in runs.items():
                key = f"{group}/{name}"
                shipped = use["profiles"].get(name)
                out[key] = {"kind": kind, **tag, "spec": spec, "start": state, "shipped": bool(shipped),
                            "profile": shipped or f"results/accuracy_paper/profiles/{key}.nc",
                            **({"setting": name} if kind == "run" else {})}
    return out


# -- stability map ---------------------------------------------------------------------------
STABILITY_FACTORS = {"displacement_per_step": "dps", "V": "V", "M": "M", "mu_pw": "mupw", "mu": "mu",
                     "overlap": "ov"}


def stability_points(config: dict) -> dict:
    """Point id -> settings of one short run of the stability map.

    One factor at a time around ``base`` (the time step, i.e. the displacement per step, V~,
    M~, mu_pw, mu and an initial overlap of the grains), plus the time step crossed with M~.
    Each point runs ``steps`` steps from the study's packing.
    """
    st = config.get("stability")
    if not st:
        return {}
    base = {"V": 1.0, "M": 0.2, "mu_pw": 0.3, "mu": config["grain_friction"],
            "displacement_per_step": config["simulate"]["displacement_per_step"], "overlap": 0.0,
            **st.get("base", {})}
    out = {}

    def add(changes):
        p = {**base, **changes}
        pid = "_".join(f"{STABILITY_FACTORS[k]}{fmt(p[k])}" for k in STABILITY_FACTORS)
        out.setdefault(pid, {**p, "changed": ",".join(sorted(changes)) or "base"})

    add({})
    for factor, values in st.get("vary", {}).items():
        for value in values:
            add({factor: value})
    for dps in st.get("vary", {}).get("displacement_per_step", []):
        for M in st.get("cross_M", []):
            add({"displacement_per_step": dps, "M": M})
    return out


def stability_spec(config: dict, pid: str) -> dict:
    """The simulate spec and the overlap of one stability point."""
    p = stability_points(config)[pid]
    st = config["stability"]
    # the production rule dt = min(dps / V, dt_max), except on the time-step axis
    dt = p["displacement_per_step"] / p["V"]
    if "displacement_per_step" not in p["changed"]:
        dt = min(dt, config["simulate"]["dt_max"])
    steps = int(st["steps"])
    spec = {"case": pid, "V": p["V"], "M": p["M"], "mu_pw": p["mu_pw"], "mu": p["mu"],
            "displacement_per_step": dt * p["V"], "dt_max": dt,
            "warmup_displacement": 0.0, "production_displacement": steps * dt * p["V"],
            "sample_displacement": steps * dt * p["V"], **config["solver"],
            "progress_seconds": 600, "checkpoint_seconds": 1e9}
    settings = {k: p[k] for k in STABILITY_FACTORS}
    return {"spec": spec, "overlap": p["overlap"], "changed": p["changed"], "steps": steps,
            "settings": settings}


def paper_run_minutes(config: dict, key: str, safety: float = 2.0) -> int:
    """SLURM ``runtime`` of one job of the paper-scale accuracy study (checkpointed jobs resume
    when a retry follows a kill at the limit)."""
    run = accuracy_paper_runs(config)[key]
    n = int(config["accuracy_paper"]["n_grains"])
    spec = run["spec"]
    if run["kind"] == "reference":
        time_units = (spec["warmup_displacement"] + spec["production_displacement"]) / spec["V"]
        hours = time_units * LAMMPS_SECONDS_PER_TIME_UNIT_N10000 * n / 10000 / 3600.0
    else:
        hours = spec_cost(spec, n, 2 if run["kind"] == "shear_in" else 1)["hours"]
    return max(10, int(60.0 * safety * hours) + 1)
