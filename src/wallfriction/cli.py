"""Command line: python -m wallfriction <command> ... (one subcommand per workflow step)."""

from __future__ import annotations

import argparse
import json
import os
import sys


def _run_scene(args) -> int:
    from wallfriction.engine import Simulation
    from wallfriction.io.atomic import check_writable
    from wallfriction.scenes.run import run_scene
    from wallfriction.scenes.scenefile import load_scene

    scene, settings, run, text = load_scene(args.scene)
    dt = args.dt if args.dt is not None else run.get("dt")
    steps = args.steps if args.steps is not None else run.get("steps")
    every = args.sample_every
    if every is None:
        every = run.get("sample_every", max(1, (steps or 1) // 10))
    if dt is None or steps is None:
        print("error: give --dt and --steps (or run.dt and run.steps in the scene file)", file=sys.stderr)
        return 2
    if dt <= 0 or steps < 1 or every < 1:
        print("error: --dt must be > 0, --steps and --sample-every >= 1", file=sys.stderr)
        return 2
    check_writable(args.output)  # before the run, not after its last step
    sim = Simulation(scene, settings)
    log = (lambda s: print(s, file=sys.stderr)) if not args.quiet else None
    ds = run_scene(sim, steps, dt, every, args.output, log=log,
                   attrs={"scene_file": str(args.scene), "scene_yaml": text,
                          "solver_settings": json.dumps(settings.__dict__)})
    not_conv = int((ds["converged"] == 0).sum())
    print(f"wrote {args.output}: {ds.sizes['sample']} samples, {steps} steps, "
          f"{not_conv} non-converged steps, median sweeps {float(ds['sweeps'].median()):.0f}",
          file=sys.stderr)
    return 0


def _export(args) -> int:
    import xarray as xr

    from wallfriction.io import export
    from wallfriction.io.packing import read_packing

    needs = {"extxyz": "ase", "vtu": "meshio"}[args.format]
    try:
        __import__(needs)
    except ImportError:
        print(f"error: the {args.format} export needs {needs}, which is not installed: "
              "pip install -e '.[export]'", file=sys.stderr)
        return 2
    with xr.open_dataset(args.raw, engine="netcdf4") as raw:
        raw = raw.load()
    packing = None
    if not args.no_walls and (args.packing or raw.attrs.get("packing")):
        packing_path = args.packing or export.named_packing(args.raw, raw.attrs["packing"])
        try:
            packing = read_packing(packing_path)
        except FileNotFoundError:
            print(f"error: packing {packing_path} not found (give --packing, or --no-walls)", file=sys.stderr)
            return 2
    try:
        samples = (None if args.samples == "all"
                   else export.picked(raw, [int(k) for k in args.samples.split(",")]))
    except ValueError as err:
        print(f"error: --samples {args.samples}: {err}", file=sys.stderr)
        return 2
    if args.format == "extxyz":
        n = export.write_extxyz(raw, packing, args.output, samples)
        _log(f"wrote {args.output}: {n} frames")
    else:
        paths = export.write_vtu(raw, packing, args.output, samples)
        _log(f"wrote {len(paths)} files {paths[0]} ... {paths[-1]}")
    return 0


def _config_reference(args) -> int:
    """docs/config.md from the config schemas (config_reference.py)."""
    from wallfriction import workflow as wf
    from wallfriction.config_reference import markdown
    from wallfriction.studies.plan import studies_schema

    text = markdown(wf.config_schema(), studies_schema())
    if args.output is None:
        sys.stdout.write(text)
        return 0
    from pathlib import Path

    from wallfriction.io.atomic import atomic_path

    with atomic_path(args.output) as tmp:
        Path(tmp).write_text(text)
    return 0


def _estimate(args) -> int:
    """The cost model's estimate per case and in total, before anything runs."""
    from wallfriction import workflow as wf

    config = wf.load_config(args.configfile)
    try:
        wf.validate_config(config)
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    rows = [wf.case_cost(config, cid) for cid in wf.run_ids(config)]  # realisations too
    threads = rows[0]["threads"]
    steady = config["simulate"]["steady_window"] > 0
    print(f"{'case':<26} {'steps':>9} {'s/step':>7} {'hours':>8} {'SLURM runtime (min)':>20}"
          + (f" {'hours, warm-up at its cap':>26}" if steady else ""))
    for r in rows:
        print(f"{r['case']:<26} {r['steps']:>9} {r['seconds_per_step']:>7.3f} {r['hours']:>8.2f} "
              f"{wf.simulate_runtime_minutes(config, r['case']):>20}"
              + (f" {r['hours_cap']:>26.2f}" if steady else ""))
    total = sum(r["hours"] for r in rows)
    if steady:
        from collections import Counter

        sim = config["simulate"]
        least = {r["case"]: wf.least_warmup_displacement(wf.case_spec(config, r["case"])) for r in rows}
        common = Counter(least.values()).most_common(1)[0][0]  # the simulate section's, as a rule
        own = ", ".join(f"{c}: {d:g} d" for c, d in least.items() if d != common)
        print(f"warm-ups until steady are counted at their least ({common:g} d"
              + (f"; {own}" if own else "") + f"); at their cap ({sim['max_warmup_displacement']:g} d) "
              f"the total would be {sum(r['hours_cap'] for r in rows):.3g} hours")
    prep = wf.prepare_runtime_minutes(config, int(config["n_grains"]), safety=1.0) / 60.0
    packings = 1 + len(config["realisations"]["seeds"])
    print(f"total: {total:.3g} hours of simulate jobs on {threads} thread(s) each "
          f"({total * threads:.3g} core-hours), N = {config['n_grains']}; before them the "
          + ("packing's preparation" if packings == 1 else f"{packings} packings' preparations")
          + f", up to {prep:.2g} hours each on one thread (cost model: wallfriction/workflow.py)")
    return 0


def _scene_schema(args) -> int:
    from wallfriction.scenes.scenefile import scene_schema

    print(json.dumps(scene_schema(), indent=2))
    return 0


def _log(msg):
    print(msg, file=sys.stderr, flush=True)


def _prepare(args) -> int:
    from wallfriction.io.packing import write_packing
    from wallfriction.io.provenance import provenance_attrs
    from wallfriction.scenes.shear_cell import prepare_packing

    spec = json.loads(args.spec)
    p = prepare_packing(spec.pop("n"), spec.pop("seed"), log=_log, checkpoint=args.checkpoint, **spec)
    # what the rest criterion reached (settle_to_rest), also as attributes for a quick look
    attrs = provenance_attrs(packing_spec=args.spec) | {k: p[k] for k in p if k.startswith("rest_")}
    write_packing(p, args.output, attrs)
    _log(f"wrote {args.output}")
    return 0


def _simulate(args) -> int:
    from wallfriction.io.packing import read_packing, read_packing_spec
    from wallfriction.simulate import CaseSpec, run_case

    case, options = CaseSpec.from_job(json.loads(args.spec))
    # the packing's preparation (its seed: which realisation this run is), beside its path
    provenance = {"packing": str(args.packing), "packing_spec": read_packing_spec(args.packing)}
    run_case(case, read_packing(args.packing), args.output, checkpoint=args.checkpoint, log=_log,
             provenance=provenance, final_state=args.final_state, **options)
    return 0


def _state_from_checkpoint(args) -> int:
    from wallfriction.io.packing import read_packing
    from wallfriction.simulate import state_from_checkpoint

    state_from_checkpoint(args.checkpoint, read_packing(args.packing), args.output,
                          spec=json.loads(args.spec) if args.spec else None, log=_log,
                          provenance={"packing": str(args.packing)})
    return 0


def _warmup_progress(args) -> int:
    from wallfriction.simulate import warmup_progress

    heights = [float(h) for h in args.heights.split(",")] if args.heights else None
    print(warmup_progress(args.checkpoint, spec=json.loads(args.spec) if args.spec else None,
                          heights=heights))
    return 0


def _compile(args) -> int:
    """Write the flag file: main() has compiled every kernel (engine/warmup.py) if this cache
    folder did not have them yet, so that parallel jobs only read the cache."""
    from pathlib import Path

    import numba

    folder = numba.config.CACHE_DIR or "numba's default cache"
    Path(args.output).parent.mkdir(parents=True, exist_ok=True)
    Path(args.output).write_text(f"numba kernels compiled in {folder}\n")
    return 0


def _reduce(args) -> int:
    import netCDF4
    import xarray as xr

    from wallfriction.io.atomic import atomic_path
    from wallfriction.io.cf import conform
    from wallfriction.io.provenance import provenance_attrs
    from wallfriction.reduce.combine import encoding
    from wallfriction.reduce.profiles import reduce_case, run_attrs

    opts = json.loads(args.spec)
    # Memory is bounded by one sample only if neither xarray (cache=False: no whole-variable
    # copy on first access) nor HDF5 (its per-variable chunk cache, 64 MiB by default here,
    # keeps every decompressed sample it has read) holds on to what was read.
    netCDF4.set_chunk_cache(4 * 2**20)
    with xr.open_dataset(args.raw, engine="netcdf4", cache=False) as raw:
        out = reduce_case(raw, **opts)
        out.attrs.update(run_attrs(raw))
    out.attrs.update(provenance_attrs(raw=str(args.raw), reduce_spec=args.spec))
    conform(out, title=f"Profiles along z of the shear-cell case {out.attrs.get('case', '')}".strip())
    with atomic_path(args.output) as tmp:
        out.to_netcdf(tmp, engine="netcdf4", encoding=encoding(out))
    return 0


def _combine(args) -> int:
    from pathlib import Path

    import xarray as xr

    from wallfriction.analysis.run_health import profile_warnings
    from wallfriction.io.atomic import atomic_path
    from wallfriction.io.cf import conform
    from wallfriction.io.provenance import provenance_attrs
    from wallfriction.reduce.combine import combine, encoding

    per_case = {}
    for path in args.profiles:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            per_case[Path(path).stem] = ds.load()
    out = combine(per_case, {c: profile_warnings(ds.attrs) for c, ds in per_case.items()})
    out.attrs.update(provenance_attrs(inputs=" ".join(args.profiles)))
    conform(out, title="Profiles along z of every shear-cell case, on (case, z)")
    with atomic_path(args.output) as tmp:
        out.to_netcdf(tmp, engine="netcdf4", encoding=encoding(out))
    return 0


def _archive(args) -> int:
    from wallfriction.archive import write_archive

    write_archive(args.profiles, args.packing, args.output, log=_log, selection=json.loads(args.fit_spec))
    return 0


def _regimes(args) -> int:
    import xarray as xr

    from wallfriction.analysis import regimes

    with xr.open_dataset(args.profiles, engine="netcdf4") as ds:
        rows = regimes.table(ds)
    regimes.write_table(rows, args.output)
    return 0


def _fit(args) -> int:
    import xarray as xr

    from wallfriction.analysis import scaling_fit
    from wallfriction.io.atomic import atomic_path

    with xr.open_dataset(args.profiles, engine="netcdf4") as ds:
        result = scaling_fit.fit_profiles(ds, json.loads(args.spec))
    with atomic_path(args.output) as tmp:
        tmp.write_text(json.dumps(result, indent=2) + "\n")
    return 0


def _spread(args) -> int:
    import xarray as xr

    from wallfriction.analysis.spread import spread, table
    from wallfriction.io.atomic import atomic_path
    from wallfriction.io.cf import conform
    from wallfriction.io.provenance import provenance_attrs
    from wallfriction.reduce.combine import encoding

    runs = []
    for path in args.profiles:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            runs.append(ds.load())
    out = spread(runs, json.loads(args.spec))
    out.attrs.update(provenance_attrs(inputs=" ".join(args.profiles)))
    conform(out, title="Spread between independent realisations of shear-cell cases, against block errors")
    with atomic_path(args.output) as tmp:
        out.to_netcdf(tmp, engine="netcdf4", encoding=encoding(out))
    print(table(out), end="")
    return 0


def _figure(args) -> int:
    import xarray as xr

    from wallfriction.figures import figs

    def per_case(paths):
        out = []
        for path in paths:
            with xr.open_dataset(path, engine="netcdf4") as ds:
                out.append(ds.load())
        return out

    from pathlib import Path

    Path(args.output).parent.mkdir(parents=True, exist_ok=True)
    if args.number in (1, 2, 3):
        cases = per_case(args.profiles)
        if args.number == 1:
            with xr.open_dataset(args.packing, engine="netcdf4") as p:
                packing = {k: p[k].values for k in p.data_vars}
            figs.fig1(cases, packing, args.output)
        elif args.number == 2:
            figs.fig2(cases, args.output, realisations=per_case(args.realisations))
        else:
            figs.fig3(cases, args.output)
    else:
        with xr.open_dataset(args.profiles[0], engine="netcdf4") as ds:
            ds = ds.load()
        if args.number == 4:
            figs.fig4(ds, args.output)
        else:
            figs.fig5(ds, figs.load_fit(args.fit), args.output, realisations=per_case(args.realisations))
    return 0


def _accuracy(args) -> int:
    from pathlib import Path

    from wallfriction.io.atomic import atomic_path
    from wallfriction.studies import accuracy, plan

    runs = plan.accuracy_runs(json.loads(args.config))
    raw = {k: Path(args.raw_dir) / f"{k}.nc" for k in runs}
    prof = {k: Path(args.profile_dir) / f"{k}.nc" for k in runs}
    rows = accuracy.evaluate(runs, raw, prof)
    with atomic_path(args.output) as tmp:
        accuracy.write_csv(rows, tmp)
    with atomic_path(args.summary) as tmp:
        accuracy.write_summary(rows, tmp)
    accuracy.pareto_plot(rows, args.plot)
    for case, best in accuracy.recommend(rows).items():
        _log(f"{case}: cheapest within the noise floor: {best}")
    return 0


def _reference_dem(args) -> int:
    from wallfriction.io.packing import read_packing
    from wallfriction.studies.reference_dem import run_reference

    spec = json.loads(args.spec)
    run_reference(read_packing(args.packing), args.output, **spec, log=_log, checkpoint=args.checkpoint,
                  threads=args.threads or 1,
                  provenance={"packing": str(args.packing), "reference_spec": args.spec})
    return 0


def _accuracy_paper(args) -> int:
    from pathlib import Path

    import xarray as xr

    from wallfriction.io.atomic import atomic_path
    from wallfriction.studies import accuracy_paper as ap
    from wallfriction.studies import plan

    if (args.config is None) == (args.runs is None):
        raise SystemExit("accuracy-paper: give --config or --runs (one of them)")
    # the workflow passes the runs it scheduled, so that both read the same shipped profiles
    runs = (json.loads(args.runs) if args.runs is not None
            else plan.accuracy_paper_runs(json.loads(args.config), args.basedir))

    def profile_of(key):
        run = runs[key]
        return run["profile"] if run["shipped"] else Path(args.profile_dir) / f"{key}.nc"

    def run_cost(prof, V):  # from the run's attributes, which its profile file keeps (run_*)
        return ap.cost({k[4:]: v for k, v in prof.attrs.items() if k.startswith("run_")}, V)

    rows = []
    plots = []
    by_group = {}  # group -> {name: profile}: the reference's, every setting's and --also's
    for group in dict.fromkeys(k.split("/")[0] for k in runs):
        ref_key = f"{group}/lammps"
        spec = runs[ref_key]["spec"]
        V, mu_pw = spec["V"], spec["mu_pw"]
        ref = xr.load_dataset(profile_of(ref_key))
        rows.append({"group": group, "setting": "lammps", **run_cost(ref, V), "regime": ap.regime(ref, V),
                     "shipped": runs[ref_key]["shipped"]})
        profiles = {}
        for key, run in runs.items():
            if not key.startswith(group + "/") or run["kind"] != "run":
                continue
            prof = xr.load_dataset(profile_of(key))
            s = run["spec"]
            rows.append({"group": group, "setting": run["setting"], **run_cost(prof, V),
                         "shipped": run["shipped"], "tol": s["tol"],
                         "displacement_per_step": s["displacement_per_step"], "dt": min(
                             s["displacement_per_step"] / V, s["dt_max"]), "max_sweeps": s["max_sweeps"],
                         **ap.compare(prof, ref, V, mu_pw)})
            profiles[run["setting"]] = prof
        for item in args.also or []:  # other project runs of this case from the same state
            key, _, path = item.partition("=")
            also_group, _, name = key.partition("/")
            if also_group != group:
                continue
            prof = xr.load_dataset(path)
            rows.append({"group": group, "setting": name, **run_cost(prof, V),
                         **ap.compare(prof, ref, V, mu_pw)})
            profiles[name] = prof
        plots.append((group, profiles, ref, V, mu_pw))
        by_group[group] = {"lammps": ref, **profiles}
    rows += ap.seed_floor_rows(runs, by_group)
    for item in args.pair or []:  # any two profiles, e.g. two project runs from different packings
        label, _, paths = item.partition("=")
        run_path, _, ref_path = paths.partition(",")
        group, _, name = label.partition("/")
        spec = runs[f"{group}/lammps"]["spec"]
        rows.append({"group": group, "setting": name, **ap.compare(
            xr.load_dataset(run_path), xr.load_dataset(ref_path), spec["V"], spec["mu_pw"])})
    with atomic_path(args.output) as tmp:
        ap.table(rows, tmp)
    for k, (group, profiles, ref, V, mu_pw) in enumerate(plots):
        path = Path(args.plot) if k == 0 else Path(args.plot).with_name(f"{Path(args.plot).stem}_{group}.pdf")
        ap.plot(profiles, ref, V, mu_pw, path, title=group)
    for r in rows:
        _log(f"{r['group']} {r['setting']}: "
             + ", ".join(([f"{r['cpu_s_per_d']:.3g} CPU s per d"] if "cpu_s_per_d" in r else [])
                         + ([f"meets the target: {r['meets_target']}"] if "meets_target" in r else [])))
    return 0


def _ship_study(args) -> int:
    from wallfriction.studies.study_archive import ship

    if args.shear_in_raw and not args.state:
        raise SystemExit("ship-study: --shear-in-raw goes with --state")
    profiles = dict(item.partition("=")[::2] for item in args.profile)
    if any(not name or not path for name, path in profiles.items()):
        raise SystemExit("ship-study: --profile takes NAME=PATH")
    ship(args.folder, args.group, state=args.state, profiles=profiles, commit=args.commit,
         shear_in_raw=args.shear_in_raw, log=_log)
    return 0


def _stability_point(args) -> int:
    import xarray as xr

    from wallfriction.io.atomic import atomic_path
    from wallfriction.io.provenance import provenance_attrs
    from wallfriction.studies.stability import run_point

    point = json.loads(args.spec)
    with xr.open_dataset(args.packing, engine="netcdf4") as ds:
        packing = {k: ds[k].values for k in ds.data_vars}
    metrics = run_point(point["spec"], packing, point["overlap"], log=_log)
    out = {**point["settings"], "changed": point["changed"], "steps": point["steps"], **metrics,
           "provenance": provenance_attrs(packing=str(args.packing))}
    with atomic_path(args.output) as tmp:
        tmp.write_text(json.dumps(out, indent=1))
    _log(f"{point['spec']['case']}: {metrics}")
    return 0


def _stability(args) -> int:
    from wallfriction.io.atomic import atomic_path
    from wallfriction.studies import stability

    rows = []
    for p in args.points:
        with open(p) as f:
            d = json.load(f)
        d.pop("provenance", None)
        rows.append(d)
    with atomic_path(args.output) as tmp:
        stability.write_csv(rows, tmp)
    stability.plot(rows, args.plot)
    return 0


def main(argv=None) -> int:
    from wallfriction import __version__

    parser = argparse.ArgumentParser(
        prog="wallfriction",
        description="The shear-cell workflow's steps (Artoni & Richard, PRL 115, 158001) and scene "
                    "runs of the contact-dynamics engine. Snakemake runs the steps; "
                    "`<command> --help` gives each one's options.")
    parser.add_argument("--version", action="version", version=f"wallfriction {__version__}")
    parser.add_argument("--threads", type=int, default=None,
                        help="numba threads (sets NUMBA_NUM_THREADS; Snakemake passes the rule's)")
    parser.add_argument("--numba-cache", default=None,
                        help="numba cache folder (sets NUMBA_CACHE_DIR; default: numba's own)")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run-scene", help="run a scene file and write sampled states to NetCDF")
    p.add_argument("scene", help="scene YAML file (see `wallfriction scene-schema`)")
    p.add_argument("--steps", type=int, help="number of time steps")
    p.add_argument("--dt", type=float, help="time step, in sqrt(d/g)")
    p.add_argument("--sample-every", type=int, help="steps between samples")
    p.add_argument("-o", "--output", required=True, help="NetCDF file to write")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines (the summary only)")
    p.set_defaults(func=_run_scene)
    p = sub.add_parser("export", help="grain and wall snapshots of a raw file for OVITO (extxyz) or "
                       "ParaView (vtu); needs the export extra")
    p.add_argument("raw", help="raw records of a case (results/raw/<case>.nc)")
    p.add_argument("--format", choices=("extxyz", "vtu"), default="extxyz",
                   help="extxyz: one multi-frame file (OVITO, ase); vtu: one file per sample, "
                        "<stem>_<sample>.vtu (ParaView)")
    p.add_argument("-o", "--output", required=True, help="extxyz file, or the stem of the vtu files")
    p.add_argument("--packing", help="packing the case started from, for the walls' spheres "
                   "(default: the one the raw file names)")
    p.add_argument("--no-walls", action="store_true", help="grains only")
    p.add_argument("--samples", default="all", help="'all' or comma-separated sample indices (-1: last)")
    p.set_defaults(func=_export)

    p = sub.add_parser("estimate", help="the cost model's hours per case and in total (nothing runs)")
    p.add_argument("--configfile", nargs="+", default=["config.yaml"],
                   help="config files, merged as Snakemake merges them (default: config.yaml)")
    p.set_defaults(func=_estimate)
    p = sub.add_parser("config-reference", help="the config reference (docs/config.md), from the schemas")
    p.add_argument("-o", "--output", help="file to write (default: print it)")
    p.set_defaults(func=_config_reference)
    p = sub.add_parser("scene-schema", help="print the JSON schema of scene files")
    p.set_defaults(func=_scene_schema)
    p = sub.add_parser("compile", help="compile and cache the numba kernels")
    p.add_argument("-o", "--output", required=True, help="flag file written when done")
    p.set_defaults(func=_compile)
    p = sub.add_parser("prepare", help="prepare a shear-cell packing (deposit, lay the top wall, settle)")
    p.add_argument("--spec", required=True, help="JSON: n, seed, mu and the preparation settings")
    p.add_argument("-o", "--output", required=True, help="NetCDF file of the packing")
    p.add_argument("--checkpoint", help="checkpoint of the rest stage (resumed from when it exists)")
    p.set_defaults(func=_prepare)
    p = sub.add_parser("simulate", help="run one shear-cell case")
    p.add_argument("--spec", required=True, help="JSON: the case and its numerical settings "
                   "(the keys are the config's simulate and solver settings: "
                   "src/wallfriction/schemas/config.schema.yaml, settings.py)")
    p.add_argument("--packing", required=True, help="prepared packing (NetCDF)")
    p.add_argument("--checkpoint", help="checkpoint file (resumed from when it exists)")
    p.add_argument("-o", "--output", required=True, help="raw records (NetCDF)")
    p.add_argument("--final-state", help="also write the end state as a packing file (to start "
                   "other runs from this sheared state)")
    p.set_defaults(func=_simulate)
    p = sub.add_parser("state-from-checkpoint", help="a running case's checkpointed state as a "
                       "packing file (to start other runs, or the LAMMPS reference, from it)")
    p.add_argument("--spec", help="JSON: the case's spec as given to simulate (only for checkpoints "
                   "written before 2026-12-17, which do not hold it)")
    p.add_argument("--packing", required=True, help="the packing the case started from")
    p.add_argument("--checkpoint", required=True, help="a case's checkpoint (simulate --checkpoint)")
    p.add_argument("-o", "--output", required=True, help="the state, a packing file (NetCDF)")
    p.set_defaults(func=_state_from_checkpoint)
    p = sub.add_parser("warmup-progress", help="a running case's approach to steadiness, from its "
                       "checkpoint: every window's test and the trend test's block profiles")
    p.add_argument("checkpoint", help="the case's checkpoint (results/checkpoints/<case>.npz)")
    p.add_argument("--spec", help="JSON: the case's spec (only for checkpoints written before "
                   "2026-12-17, which do not hold it)")
    p.add_argument("--heights", help="comma-separated heights in d (default: every third slice)")
    p.set_defaults(func=_warmup_progress)
    p = sub.add_parser("reduce", help="profiles along z of one case")
    p.add_argument("--spec", default="{}", help="JSON: width, n_blocks, pdf_heights, pdf_width")
    p.add_argument("--raw", required=True, help="a case's raw records (simulate's output)")
    p.add_argument("-o", "--output", required=True, help="the case's profiles along z (NetCDF)")
    p.set_defaults(func=_reduce)
    p = sub.add_parser("combine", help="all cases' profiles in one (case, z) dataset")
    p.add_argument("profiles", nargs="+", help="per-case profiles (reduce's output)")
    p.add_argument("-o", "--output", required=True, help="one (case, z) dataset (NetCDF)")
    p.set_defaults(func=_combine)
    p = sub.add_parser("archive", help="ship finished cases: copy their profiles and packing into an "
                       "archive folder (archive/paper) and update its manifest")
    p.add_argument("profiles", nargs="+", help="profile files of finished cases (results/profiles/<case>.nc)")
    p.add_argument("--packing", required=True, help="the packing they were simulated from")
    p.add_argument("-o", "--output", required=True, help="archive folder")
    p.add_argument("--fit-spec", default="{}", help="JSON: the slices summary.md averages over "
                   "(config fit: wall_margin, min_contacts)")
    p.set_defaults(func=_archive)
    p = sub.add_parser("regimes", help="regime A/B/C of every case (CSV)")
    p.add_argument("profiles", help="the combined profiles.nc")
    p.add_argument("-o", "--output", required=True, help="the table (CSV)")
    p.set_defaults(func=_regimes)
    p = sub.add_parser("fit", help="scaling fit of mu_w / mu_pw against v_x / sqrt(T_x) (JSON)")
    p.add_argument("profiles", help="the combined profiles.nc")
    p.add_argument("--spec", default="{}", help="JSON: slice selection (wall_margin, min_contacts)")
    p.add_argument("-o", "--output", required=True, help="the fit (JSON)")
    p.set_defaults(func=_fit)
    p = sub.add_parser("spread", help="the spread between realisations of a case against its "
                       "block errors (NetCDF; a Markdown table on stdout)")
    p.add_argument("profiles", nargs="+",
                   help="per-case profiles of the runs, grouped by their (V~, M~, mu_pw)")
    p.add_argument("--spec", default="{}", help="JSON: the interior slices (wall_margin, min_contacts)")
    p.add_argument("-o", "--output", required=True, help="the spread on (case, z) (NetCDF)")
    p.set_defaults(func=_spread)
    p = sub.add_parser("figure", help="one of the paper's figures (PDF and PNG)")
    p.add_argument("number", type=int, choices=range(1, 6), help="the paper's figure number")
    p.add_argument("--profiles", nargs="+", required=True,
                   help="per-case profiles (figures 1-3) or the combined profiles.nc (4, 5)")
    p.add_argument("--packing", help="prepared packing (figure 1)")
    p.add_argument("--fit", help="scaling_fit.json (figure 5)")
    p.add_argument("--realisations", nargs="*", default=[],
                   help="per-case profiles of other realisations of shown cases (figures 2 and 5)")
    p.add_argument("-o", "--output", required=True, help="PDF path; the PNG is written beside it")
    p.set_defaults(func=_figure)
    p = sub.add_parser("accuracy", help="run time against error: errors, noise floor, cost (CSV, plot)")
    p.add_argument("--config", required=True,
                   help="JSON: the accuracy, simulate, solver and grain_friction config sections")
    p.add_argument("--raw-dir", required=True, help="folder of the runs' raw records")
    p.add_argument("--profile-dir", required=True, help="folder of the runs' profiles")
    p.add_argument("-o", "--output", required=True, help="CSV, one row per run")
    p.add_argument("--summary", required=True, help="JSON: the cheapest run within the noise floor")
    p.add_argument("--plot", required=True, help="PDF of cost against error (PNG beside it)")
    p.set_defaults(func=_accuracy)
    p = sub.add_parser("reference-dem", help="the shear cell in LAMMPS soft-sphere DEM (the lammps "
                       "extra), raw records in the project's format")
    p.add_argument("--spec", required=True, help="JSON: case, V, M, mu_pw, mu, warmup_displacement, "
                   "production_displacement, sample_displacement, kn, dt")
    p.add_argument("--packing", required=True, help="packing or final-state file to start from")
    p.add_argument("-o", "--output", required=True, help="the reference's raw records (NetCDF)")
    p.add_argument("--checkpoint", help="saved every 10 min and on SIGINT/SIGTERM; a rerun resumes from it")
    p.set_defaults(func=_reference_dem)

    p = sub.add_parser("accuracy-paper", help="the paper-scale study's table and profile plots")
    p.add_argument("--config", help="JSON: the config's accuracy_paper, simulate, solver and "
                   "grain_friction (the study's runs are derived from it)")
    p.add_argument("--runs", help="JSON: the study's runs as studies/plan.accuracy_paper_runs gives them "
                   "(the workflow's rule passes them; instead of --config)")
    p.add_argument("--profile-dir", default="results/accuracy_paper/profiles",
                   help="the runs' profiles, GROUP/NAME.nc (those not shipped in accuracy_paper.archive)")
    p.add_argument("--basedir", default=".", help="the workflow's folder (accuracy_paper.archive is "
                   "relative to it)")
    p.add_argument("-o", "--output", required=True, help="CSV, one row per run")
    p.add_argument("--plot", required=True, help="PDF of the first case's profiles (the others beside it)")
    p.add_argument("--also", action="append", metavar="GROUP/NAME=PROFILE",
                   help="another run's profiles (reduce's output) compared with GROUP's reference, "
                   "for example a paper run's production window from the state the study started "
                   "from (repeatable)")
    p.add_argument("--pair", action="append", metavar="GROUP/NAME=RUN,REFERENCE",
                   help="two profiles compared with each other, RUN against REFERENCE, in GROUP's "
                   "terms: for example two project runs from different packings (repeatable). "
                   "The table always compares each later seed's runs with the first seed's")
    p.set_defaults(func=_accuracy_paper)

    p = sub.add_parser("ship-study", help="keep a paper-scale study's shear-in state and finished "
                       "runs' profiles in the repository (accuracy_paper.archive)")
    p.add_argument("--folder", required=True, help="the archive folder, e.g. archive/accuracy_paper")
    p.add_argument("--group", required=True, help="<case>_seed<k>, e.g. V0.1_M0.2_mu0.3_seed1")
    p.add_argument("--state", help="the group's shear-in end state (results/accuracy_paper/state/GROUP.nc)")
    p.add_argument("--profile", action="append", metavar="NAME=PROFILE", default=[],
                   help="a finished run's profiles, started from the group's state (repeatable)")
    p.add_argument("--commit", help="the code's commit, recorded for files whose provenance says "
                   "'unknown' (a run from an exported tree without .git)")
    p.add_argument("--shear-in-raw", help="with --state: the shear-in's raw file, whose warm-up and "
                   "cost the manifest keeps (only for states written before 2026-12-20, which do "
                   "not hold them)")
    p.set_defaults(func=_ship_study)

    p = sub.add_parser("stability-point", help="one short run of the stability map (JSON)")
    p.add_argument("--spec", required=True, help="JSON: spec, settings, overlap, changed, steps")
    p.add_argument("--packing", required=True, help="prepared packing (NetCDF)")
    p.add_argument("-o", "--output", required=True, help="the point's result (JSON)")
    p.set_defaults(func=_stability_point)
    p = sub.add_parser("stability", help="the stability map from its points (CSV, plot)")
    p.add_argument("points", nargs="+", help="the points' results (stability-point's output)")
    p.add_argument("-o", "--output", required=True, help="the map (CSV)")
    p.add_argument("--plot", required=True, help="the map's plot (PDF)")
    p.set_defaults(func=_stability)
    args = parser.parse_args(argv)
    # Before numba is imported: it reads both variables once, at import.
    if args.threads is not None:
        os.environ["NUMBA_NUM_THREADS"] = str(args.threads)
    if args.numba_cache is not None:
        os.environ["NUMBA_CACHE_DIR"] = args.numba_cache
    from wallfriction.errors import SceneError, SimulationError  # not via the engine: no numba for light jobs

    if args.func in (_compile, _run_scene, _prepare, _simulate, _stability_point):
        from wallfriction.engine.jit import compile_once
        from wallfriction.engine.warmup import compile_all

        compile_once(compile_all)  # after an edit of the package: one job compiles, the others wait
    from wallfriction.io.stopping import StopRequested

    try:
        return args.func(args)
    except (SceneError, SimulationError, OSError) as err:  # OSError: a missing input, an unwritable output
        print(f"error: {err}", file=sys.stderr)
        return 1
    except StopRequested as stop:  # a signal; the checkpoint is written: rerun to resume
        print(f"stopped: {stop}", file=sys.stderr)
        return stop.exit_status


if __name__ == "__main__":
    raise SystemExit(main())
