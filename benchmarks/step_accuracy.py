"""The step against LAMMPS: runs of one case at several displacements per step, from one state,
each compared with a LAMMPS reference from the same state by the paper-scale study's target.

For each ``--dps`` the project's case runs (`python -m wallfriction simulate`, one thread, the
spec of ``--base-spec`` with that step) and LAMMPS runs once (`reference-dem`, kn 2e5, dt 1e-4),
all for ``--warmup`` d then ``--production`` d sampled every ``--sample`` d, from ``--state``.
Each raw file is reduced with config.yaml's ``reduce`` settings and compared with
studies/accuracy_paper.compare (v_x / V at the sidewall and in the bulk and mu_w / mu_pw within
0.03, phi within 0.5 %, the regime label; a slice passes within max(target, 2 sigma)). The
smallest step's profiles are also compared with each larger step's (the step's own error,
without the contact model's difference). What a folder already holds (raw files, profiles) is
reused, so the runs can be started separately, two at a time on two cores, with ``--only-run``.

    python benchmarks/step_accuracy.py --state STATE.nc --base-spec SPEC.json --out DIR \\
        --dps 5e-3 1e-2 2e-2 [--variant NAME:DPS:JSON ...] [--only-run lammps|DPS|NAME]

The last line printed is one JSON object.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
REPORTED = ("vx", "vx_bulk", "mu_w", "phi", "sqrt_Tx")


def run(cmd: list[str], log: Path) -> None:
    with open(log, "w") as f:
        subprocess.run(cmd, check=True, stdout=f, stderr=subprocess.STDOUT, cwd=ROOT)


def project_run(args, dps: str, out: Path, variant: tuple | None = None) -> Path:
    """The case at ``dps`` (raw/dps{dps}.nc), or a variant of it: (name, extra settings)."""
    name = variant[0] if variant else f"dps{dps}"
    raw = out / "raw" / f"{name}.nc"
    if not raw.exists():
        spec = dict(json.loads(Path(args.base_spec).read_text()), case=f"{args.name}_{name}",
                    displacement_per_step=float(dps), warmup_displacement=args.warmup, steady_window=0.0,
                    production_displacement=args.production, sample_displacement=args.sample,
                    **(variant[1] if variant else {}))
        run([sys.executable, "-m", "wallfriction", "--threads", "1", "simulate", "--spec", json.dumps(spec),
             "--packing", args.state, "--checkpoint", str(out / "ckpt" / f"{name}.npz"), "-o", str(raw)],
            out / f"{name}.log")
    return raw


def parse_variant(text: str) -> tuple[str, str, dict]:
    """'NAME:DPS:JSON' -> (name, dps, settings)."""
    name, dps, settings = text.split(":", 2)
    return name, dps, json.loads(settings)


def lammps_run(args, out: Path) -> Path:
    raw = out / "raw" / "lammps.nc"
    if not raw.exists():
        base = json.loads(Path(args.base_spec).read_text())
        spec = {"case": f"{args.name}_lammps", **{k: base[k] for k in ("V", "M", "mu_pw", "mu")},
                "warmup_displacement": args.warmup, "production_displacement": args.production,
                "sample_displacement": args.sample, "kn": 2.0e5, "dt": 1.0e-4}
        run([sys.executable, "-m", "wallfriction", "reference-dem", "--spec", json.dumps(spec), "--packing",
             args.state, "--checkpoint", str(out / "ckpt" / "lammps.npz"), "-o", str(raw)],
            out / "lammps.log")
    return raw


def profiles(raw: Path, reduce_spec: dict) -> Path:
    prof = raw.parent.parent / "profiles" / raw.name
    if not prof.exists():
        run([sys.executable, "-m", "wallfriction", "reduce", "--spec", json.dumps(reduce_spec),
             "--raw", str(raw), "-o", str(prof)], prof.with_suffix(".log"))
    return prof


def summary(raw: Path, V: float) -> dict:
    import xarray as xr

    from wallfriction.studies.accuracy_paper import cost

    with xr.open_dataset(raw) as ds:
        out = cost(dict(ds.attrs), V)
        if "sweeps" in ds:
            out["median_sweeps"] = float(statistics.median(ds["sweeps"].values))
    return out


def comparison(a: Path, b: Path, V: float, mu_pw: float) -> dict:
    import xarray as xr

    from wallfriction.studies.accuracy_paper import compare

    with xr.open_dataset(a) as run_, xr.open_dataset(b) as ref:
        c = compare(run_.load(), ref.load(), V, mu_pw)
    keep = ["meets_target", "regime_run", "regime_ref", "phi_bed_max_diff"]
    keep += [f"{q}_{s}" for q in REPORTED for s in ("max_diff", "max_sigma", "ok")]
    return {k: c[k] for k in keep if k in c}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--state", required=True, help="packing file of the state every run starts from")
    ap.add_argument("--base-spec", required=True,
                    help="JSON file: the case's simulate spec (config.yaml's settings)")
    ap.add_argument("--out", required=True, help="folder for raw files, profiles and logs")
    ap.add_argument("--dps", nargs="+", default=["5e-3", "1e-2", "2e-2"], help="displacements per step")
    ap.add_argument("--warmup", type=float, default=10.0)
    ap.add_argument("--production", type=float, default=60.0)
    ap.add_argument("--sample", type=float, default=1.0)
    ap.add_argument("--name", default="step")
    ap.add_argument("--variant", action="append", default=[], metavar="NAME:DPS:JSON",
                    help="also run the case at step DPS with these settings (e.g. "
                         "'active2:2e-2:{\"active_every\": 2}'), compared with LAMMPS and with the "
                         "plain run at DPS")
    ap.add_argument("--only-run", help="run only this one (lammps, one --dps value or a variant's "
                                       "name), then stop")
    ap.add_argument("--config", default=str(ROOT / "config.yaml"), help="for its reduce settings")
    args = ap.parse_args(argv)
    out = Path(args.out)
    for sub in ("raw", "ckpt", "profiles"):
        (out / sub).mkdir(parents=True, exist_ok=True)
    variants = {v[0]: v for v in map(parse_variant, args.variant)}
    if args.only_run:
        if args.only_run == "lammps":
            lammps_run(args, out)
        elif args.only_run in variants:
            name, dps, extra = variants[args.only_run]
            project_run(args, dps, out, (name, extra))
        else:
            project_run(args, args.only_run, out)
        return
    from wallfriction import workflow as wf

    reduce_spec = wf.load_config([args.config])["reduce"]
    base = json.loads(Path(args.base_spec).read_text())
    V, mu_pw = float(base["V"]), float(base["mu_pw"])
    ref_raw = lammps_run(args, out)
    ref = profiles(ref_raw, reduce_spec)
    result = {"state": args.state, "warmup": args.warmup, "production": args.production,
              "reduce": reduce_spec, "lammps": summary(ref_raw, V), "runs": {}}
    finest = None
    for dps in sorted(args.dps, key=float):
        raw = project_run(args, dps, out)
        prof = profiles(raw, reduce_spec)
        row = {**summary(raw, V), "against_lammps": comparison(prof, ref, V, mu_pw)}
        if finest is None:
            finest = (dps, prof)
        else:
            row[f"against_dps{finest[0]}"] = comparison(prof, finest[1], V, mu_pw)
        result["runs"][dps] = row
        c = row["against_lammps"]
        sweeps = row.get("median_sweeps", float("nan"))
        print(f"dps {dps}: {row['cpu_s_per_d']:.1f} CPU s per d, sweeps {sweeps:.0f}; against LAMMPS: "
              f"v_x {c['vx_max_diff']:.3f} (bulk {c['vx_bulk_max_diff']:.3f}), "
              f"mu_w {c['mu_w_max_diff']:.3f}, phi {c['phi_max_diff']:.4f} "
              f"(bed {c['phi_bed_max_diff']:.4f}), "
              f"regime {c['regime_run']}/{c['regime_ref']}, meets target: {c['meets_target']}",
              file=sys.stderr)
    for name, dps, extra in variants.values():
        raw = project_run(args, dps, out, (name, extra))
        prof = profiles(raw, reduce_spec)
        plain = profiles(project_run(args, dps, out), reduce_spec)
        row = {"dps": dps, "settings": extra, **summary(raw, V),
               "against_lammps": comparison(prof, ref, V, mu_pw),
               f"against_dps{dps}": comparison(prof, plain, V, mu_pw)}
        result.setdefault("variants", {})[name] = row
        c = row["against_lammps"]
        print(f"{name} (dps {dps}, {extra}): {row['cpu_s_per_d']:.1f} CPU s per d; against LAMMPS: "
              f"v_x {c['vx_max_diff']:.3f} (bulk {c['vx_bulk_max_diff']:.3f}), "
              f"mu_w {c['mu_w_max_diff']:.3f}, phi {c['phi_max_diff']:.4f}, "
              f"regime {c['regime_run']}/{c['regime_ref']}, meets target: {c['meets_target']}",
              file=sys.stderr)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
