"""The archive of shipped results (archive/paper): the reduced profiles of finished cases and the
packing they started from, with a manifest that the workflow reads when it parses (JSON: no
netCDF or numpy import at parse time; the writer imports them when it runs).

A case is added when its run is finished (``write_archive``, the ``archive`` command), one or
several at a time; the manifest keeps what is already there. The raw records are not kept: the
profile file carries its run's attributes (``run_*``: case spec, code commit, warm-up and
steadiness, drift, balances, cost) and the solver's statistics (reduce/profiles.run_attrs).
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from wallfriction.scenes.walls import as_attr, construction

MANIFEST = "manifest.json"
# what makes a case the same physical case; the numerical settings may differ (and are listed)
PHYSICAL_KEYS = ("V", "M", "mu_pw", "mu")


def read_manifest(folder) -> dict:
    path = Path(folder) / MANIFEST
    if not path.is_file():
        raise ValueError(f"no {MANIFEST} in {folder} (an archive is written by "
                         "`python -m wallfriction archive`)")
    with open(path) as f:
        return json.load(f)


def _summary(prof_attrs: dict, label: str, folder_file: str) -> dict:
    """The manifest's line for one case: enough to check it and to tabulate it (README)."""
    spec = json.loads(prof_attrs["run_case_spec"])
    return {
        "file": folder_file,
        "case_spec": spec,
        "n_grains": int(prof_attrs["run_n_grains"]),
        "regime": label,
        "warmup_steady": int(prof_attrs["run_warmup_steady"]),
        "warmup_done_displacement": float(prof_attrs["run_warmup_done_displacement"]),
        "production_displacement": float(spec["production_displacement"]),
        "n_samples": int(prof_attrs["n_samples"]),
        "cpu_hours": float(prof_attrs["run_cpu_seconds_total"]) / 3600.0,
        "run_parts": int(prof_attrs["run_run_parts"]),
        "commit": str(prof_attrs["run_version_wallfriction_commit"]),
        # every process's commit (absent before 2026-12-24: the last one's alone is known)
        "part_commits": str(prof_attrs.get("run_run_part_commits", "")),
        # profiles reduced before the option have no attribute: their walls were the random layer
        "walls": json.loads(str(prof_attrs.get("run_wall_construction", as_attr(None)))),
        "solver_sweeps_median": float(prof_attrs["solver_sweeps_median"]),
        "vx_trend_flagged_z": flagged_z(prof_attrs),
        "vx_trend_relative_max": float(prof_attrs.get("vx_trend_relative_max", float("nan"))),
    }


def _walls_text(manifest: dict) -> str:
    """The walls' construction of the archived packing (scenes/walls.py), as prose."""
    c = construction(manifest["packing"]["spec"].get("walls"))
    if c["kind"] == "square":
        return f"square lattice of {c['diameter']:g} d spheres at pitch {c['pitch']:g} d"
    return f"random layer of {c['diameter']:g} d spheres at least {c['min_distance']:g} d apart"


def flagged_z(prof_attrs: dict) -> list | None:
    """The heights the production's trend test flagged (reduce/profiles.trend_attrs), as a list;
    None for a profile reduced before the test existed. netCDF gives a one-element list back as
    a scalar."""
    import numpy as np

    if "vx_trend_alarm" not in prof_attrs:
        return None
    return [float(h) for h in np.atleast_1d(prof_attrs.get("vx_trend_flagged_z", ()))]


def _trend_text(line: dict) -> str:
    flagged = line.get("vx_trend_flagged_z")
    if flagged is None:
        return "not tested"
    if not flagged:
        return "none found"
    return (f"up to {100 * line['vx_trend_relative_max']:.0f} % at z = "
            + ", ".join(f"{h:g}" for h in flagged) + " d")


def _fit_and_spread(folder, manifest: dict, selection: dict | None) -> str:
    """summary.md's scaling fit over the archived cases (one run each: the packing seed's
    own), and where a case has runs from other seeds, their spread against the block errors."""
    import xarray as xr

    from wallfriction.analysis.paper_check import fit_section
    from wallfriction.analysis.scaling_fit import fit_profiles
    from wallfriction.analysis.spread import spread, table
    from wallfriction.reduce.combine import combine

    seed = manifest["packing"]["spec"]["seed"]
    runs = {cid: xr.load_dataset(Path(folder) / line["file"], engine="netcdf4")
            for cid, line in manifest["cases"].items()}
    own = {cid: ds for cid, ds in runs.items() if manifest["cases"][cid].get("seed", seed) == seed}
    text = fit_section(fit_profiles(combine(own), selection)) if own else ""
    try:
        between = spread(list(runs.values()), selection)
    except ValueError:  # no case has a second realisation
        return text
    return (text + "\n## The spread between realisations\n\nPer quantity, over a case's interior "
            "slices: sqrt(sum of the runs' variance / sum of their squared block errors) "
            "(analysis/spread.py): about 1 where the block errors say how far runs differ, above 1 "
            "where they understate it.\n\n" + table(between))


def write_summary(folder, manifest: dict, selection: dict | None = None) -> str:
    """summary.md: what every archived case shows of the paper's statements on figures 1-3
    (analysis/paper_check.py), with its warm-up, run length and cost."""
    import xarray as xr

    from wallfriction.analysis.paper_check import case_statements, summary_table
    from wallfriction.analysis.run_health import profile_warnings
    from wallfriction.steadiness import TREND_ALARM

    rows, extra = [], {}
    for cid, line in manifest["cases"].items():
        with xr.open_dataset(Path(folder) / line["file"], engine="netcdf4") as ds:
            rows.append(case_statements(ds.load(), selection))
            warnings = "; ".join(profile_warnings(ds.attrs)) or "none"
        steady = {1: "met", 0: "NOT met", -1: "no test"}[line["warmup_steady"]]
        extra[cid] = {"packing seed": str(line.get("seed", manifest["packing"]["spec"]["seed"])),
                      "warm-up d (steadiness)": f"{line['warmup_done_displacement']:.0f} ({steady})",
                      "production d": f"{line['production_displacement']:.0f}",
                      "v_x trend in production": _trend_text(line),
                      "run warnings": warnings,
                      "CPU h": f"{line['cpu_hours']:.2f}",
                      "commit": line["commit"][:10] + ("-dirty" if line["commit"].endswith("-dirty") else "")}
    text = ("# What the archived cases show\n\nWritten by `python -m wallfriction archive` from "
            f"the files in this folder ({manifest['packing']['spec']['n']} grains; bumpy walls: "
            f"{_walls_text(manifest)}). Error bars: the "
            "profiles' block standard errors (analysis/paper_check.py). \"v_x trend in production\": "
            "the sidewall slices whose v_x drifted over the production beyond its noise (a line "
            f"through the block means, {100 * TREND_ALARM:g} % false-alarm rate over all slices; "
            "reduce/profiles.trend_attrs), with the largest drift relative to the slice's mean "
            "v_x.\n\n" + summary_table(rows, extra) + "\n" + _fit_and_spread(folder, manifest, selection))
    from wallfriction.io.atomic import atomic_path

    with atomic_path(Path(folder, "summary.md")) as tmp:  # like the manifest: never half-written
        Path(tmp).write_text(text)
    return text


def write_archive(profiles: list, packing, folder, log=print, selection: dict | None = None) -> dict:
    """Copy the profile files ``profiles`` (reduce's output, named <case>.nc) and the packing
    they were all simulated from into ``folder``, each profile with its regime label, and
    update the manifest and summary.md (``selection``: the fit's slice selection, config
    ``fit``). Refuses a profile whose run started from another packing or had
    another N, and a packing other than the one already archived, unless it differs from it in
    its seed alone: then it is another realisation's, kept under ``realisation_packings``
    (each case line says its packing's seed; the first archived packing is the archive's
    own)."""
    import xarray as xr

    from wallfriction.analysis.regimes import classify
    from wallfriction.io.atomic import atomic_path
    from wallfriction.reduce.combine import encoding

    folder, packing = Path(folder), Path(packing)
    with xr.open_dataset(packing, engine="netcdf4") as p:
        pack = {"file": f"prepared/{packing.name}", "spec": json.loads(p.attrs["packing_spec"]),
                "commit": str(p.attrs.get("version_wallfriction_commit", "unknown"))}
    manifest = read_manifest(folder) if (folder / MANIFEST).is_file() else {"packing": pack, "cases": {}}
    primary = manifest["packing"]
    seed = int(pack["spec"]["seed"])
    if seed != int(primary["spec"]["seed"]):
        # another realisation: the same preparation from another seed, kept beside the first
        same_but_seed = {**primary["spec"], "seed": seed} == pack["spec"]
        if not same_but_seed or pack["file"] == primary["file"]:
            raise ValueError(f"{folder} holds cases from {primary['file']} prepared with "
                             f"{primary['spec']}; {pack['file']} differs in more than its seed: "
                             f"{pack['spec']}")
        held = manifest.setdefault("realisation_packings", {}).setdefault(str(seed), pack)
        if held["spec"] != pack["spec"] or held["file"] != pack["file"]:
            raise ValueError(f"{folder} holds seed {seed}'s cases from {held['file']}, not {pack['file']}")
    elif primary["spec"] != pack["spec"] or primary["file"] != pack["file"]:
        raise ValueError(f"{folder} holds cases from {primary['file']} prepared with "
                         f"{primary['spec']}, not {pack['file']} with {pack['spec']}")
    staged = []
    for path in map(Path, profiles):
        with xr.open_dataset(path, engine="netcdf4") as ds:
            ds = ds.load()
        a = ds.attrs
        if "run_case_spec" not in a:
            raise ValueError(f"{path}: no run_* attributes (reduced before 2026-12-16?): reduce it again")
        same_start = Path(str(a["run_packing"])).name == packing.name
        if int(a["run_n_grains"]) != int(pack["spec"]["n"]) or not same_start:
            raise ValueError(f"{path}: run from {a['run_packing']} with N = {a['run_n_grains']}, "
                             f"not from {packing}")
        label, info = classify(ds["z"].values, ds["vx"].values / float(a["V"]))
        ds.attrs.update(regime=label, **{f"regime_{k}": float(v) for k, v in info.items()})
        staged.append((path.stem, ds, {**_summary(ds.attrs, label, f"profiles/{path.name}"), "seed": seed}))
    (folder / "profiles").mkdir(parents=True, exist_ok=True)
    (folder / "prepared").mkdir(exist_ok=True)
    target = folder / pack["file"]
    if not target.exists():
        with atomic_path(target) as tmp:
            shutil.copyfile(packing, tmp)
    for cid, ds, line in staged:
        with atomic_path(folder / line["file"]) as tmp:
            ds.to_netcdf(tmp, engine="netcdf4", encoding=encoding(ds))
        manifest["cases"][cid] = line
        log(f"archived {cid}: regime {line['regime']}, warm-up {line['warmup_done_displacement']:g} d "
            f"(steady: {line['warmup_steady']}), {line['cpu_hours']:.2f} CPU h")
    manifest["cases"] = dict(sorted(manifest["cases"].items()))
    with atomic_path(folder / MANIFEST) as tmp:
        Path(tmp).write_text(json.dumps(manifest, indent=1) + "\n")
    write_summary(folder, manifest, selection)
    return manifest
