"""The walls study: how each construction's runs approach their steady state, in both codes.

Every run (the project's ``simulate`` or LAMMPS's ``reference-dem``, from one packing with the
walls of scenes/walls.py) samples the whole shear-in, from the packing on, at a fixed spacing.
Its raw records are cut into consecutive windows of ``window`` d of bottom-wall travel, and each
window is reduced with the workflow's own reduction (reduce/profiles.reduce_case) and labelled
with its classifier (analysis/regimes.classify). Per window:

- ``plug``: v_x / V at the sidewalls, averaged over the slices between 0.35 and 0.65 of the
  bed's height (where a plug of B or C sits);
- ``floor``: v_x / V in the lowest slice; ``floor_sqrt_tx``: sqrt(T_x) / V there;
- ``top_z``: the top wall's displacement at the window's end;
- ``regime``: the label of the window's profile;
- ``drive_ratio``: the sidewalls' full friction above the bottom band over the shear the band
  passes up (analysis/sidewall_drive.py; below 1 a plug can slide), where the window has
  stresses (samples, not a warm-up's sidewall profile).

A project run warmed up until steady (config.yaml's cases) has no samples in its warm-up; its
steadiness test keeps each warm-up window's sidewall profile instead (the grains with a
sidewall contact, looked at 50 times a window: ``warmup_profile_*`` in the raw records,
``steady_window_profiles`` in a running case's checkpoint). Those windows give the same four
numbers (``source`` "warm-up"), the production's samples the rest (``source`` "samples").

``python -m wallfriction.studies.walls approach RAW... -o CSV --plot PDF`` writes the table and
one plot of the four against d travelled, a line per run; ``rewall`` lays another construction
around a packing, ``order`` prints the order near the walls, ``drive`` whether the bed could
slide on the sidewalls (analysis/sidewall_drive.py) (docs/studies/walls.md).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import xarray as xr

PLUG_BAND = (0.35, 0.65)


def sample_window(ds: xr.Dataset, start: int, stop: int) -> xr.Dataset:
    """Samples ``start`` to ``stop`` (exclusive) of raw records, with their sidewall contacts
    (stored one after another, ``side_count`` per sample) and nothing else per step."""
    counts = ds["side_count"].values
    bounds = np.concatenate([[0], np.cumsum(counts)])
    out = ds.isel(sample=slice(start, stop), side_contact=slice(int(bounds[start]), int(bounds[stop])))
    return out.drop_dims([d for d in ("step",) if d in out.dims])


def window_row(ds: xr.Dataset, width: float = 2.0) -> dict:
    """The approach numbers (module docstring) of one window of raw records, and its drive ratio
    (analysis/sidewall_drive.py; NaN where the bed has no band to drive it)."""
    from wallfriction.analysis.sidewall_drive import drive_ratio
    from wallfriction.reduce.profiles import reduce_case, run_attrs

    prof = reduce_case(ds, width=width, n_blocks=1, pdf_heights=(), z_max=None)
    prof.attrs.update(run_attrs(ds))
    try:
        drive = drive_ratio(prof)["drive_ratio"]
    except ValueError:
        drive = float("nan")
    return {**profile_numbers(prof, float(ds["V"])), "drive_ratio": drive}


def profile_row(path) -> dict:
    """The approach numbers of a finished case's profile (reduce's output, an archived case):
    one point at the end of its production, for the runs whose shear-in was not sampled."""
    from wallfriction.analysis.sidewall_drive import drive_ratio

    with xr.open_dataset(path, engine="netcdf4") as prof:
        prof = prof.load()
    a = prof.attrs
    spec = json.loads(a["run_case_spec"])
    return {"d_end": float(a["run_warmup_done_displacement"]) + float(spec["production_displacement"]),
            "source": "steady profile",
            **profile_numbers(prof, float(a["V"])), "drive_ratio": drive_ratio(prof)["drive_ratio"]}


def profile_numbers(prof: xr.Dataset, V: float) -> dict:
    """plug, floor, floor_sqrt_tx and regime (module docstring) of a profile along z."""
    from wallfriction.analysis.regimes import classify

    z, vx = prof["z"].values, prof["vx"].values / V
    tx = prof["Tx"].values
    ok = np.isfinite(vx)
    z_ok = z[ok]
    lo, hi = z_ok[0] + np.multiply(PLUG_BAND, z_ok[-1] - z_ok[0])
    band = ok & (z >= lo) & (z <= hi)
    label, _ = classify(z, vx)
    first = np.flatnonzero(ok)[0]
    plug = float(vx[band].mean()) if band.any() else float("nan")  # a bed too thin for a band
    return {"plug": plug, "floor": float(vx[first]),
            "floor_sqrt_tx": float(np.sqrt(tx[first])) / V, "regime": label}


def warmup_rows(ds: xr.Dataset) -> list[dict]:
    """The approach numbers of each warm-up window a project run logged (``warmup_profile_*``;
    none for a run without them), from its mean v_x and v_x^2 per slice. Windows not recorded
    (by a version before the profiles) are left out."""
    if "warmup_profile_vx" not in ds:
        return []
    V = float(ds["V"])
    z = ds["warmup_slice_z"].values
    rows = []
    for k, end in enumerate(ds["warmup_window_end"].values):
        vx, vx2 = ds["warmup_profile_vx"].values[k], ds["warmup_profile_vx2"].values[k]
        if not np.isfinite(vx).any():
            continue
        prof = xr.Dataset({"vx": ("z", vx), "Tx": ("z", np.maximum(vx2 - vx ** 2, 0.0))}, coords={"z": z})
        rows.append({"d_end": float(end), "source": "warm-up", **profile_numbers(prof, V)})
    return rows


def _project_checkpoint(held: dict, packing) -> xr.Dataset:
    """A running project case's checkpoint as a dataset of its warm-up profiles so far."""
    from wallfriction.io.packing import read_packing
    from wallfriction.steadiness import SteadinessTest

    spec = json.loads(str(held["spec"]))
    if "steady_window_profiles" not in held:
        raise ValueError("the checkpoint holds no warm-up profiles (a fixed warm-up, or a version "
                         "before 2026-12-24)")
    p = np.asarray(held["steady_window_profiles"], float)
    window = float(spec["steady_window"])
    z = (np.arange(p.shape[2]) + 0.5) * SteadinessTest.slice_width
    dims = ("warmup_window", "warmup_slice")
    ds = xr.Dataset({f"warmup_profile_{name}": (dims, p[:, k]) for k, name in enumerate(("vx", "vx2"))}
                    | {"V": float(spec["V"])},
                    coords={"warmup_window_end": ("warmup_window", window * np.arange(1, len(p) + 1)),
                            "warmup_slice_z": ("warmup_slice", z)})
    walls = "" if packing is None else str(read_packing(packing).get("wall_construction", ""))
    ds.attrs.update(case=spec["case"], mu_pw=spec["mu_pw"], partial=1, wall_construction=walls)
    return ds


def open_run(path, packing=None) -> xr.Dataset:
    """A run's raw records, loaded: a raw file, or the samples so far of a running LAMMPS
    reference (its checkpoint .npz, written every 10 min; ``packing``, the file it started
    from, gives the radii and the box), which can so be looked at before the run ends, or the
    warm-up profiles so far of a running project case (its checkpoint). A checkpoint's dataset
    has the spec's case and mu_pw, and ``partial`` = 1."""
    from wallfriction.io.packing import box_of, read_packing
    from wallfriction.studies.reference_dem import _dataset, _samples_from_arrays

    if Path(path).suffix == ".npz":
        if packing is None:
            raise ValueError(f"{path}: a reference's checkpoint needs the packing it started from")
        with np.load(path) as d:
            held = {k: d[k] for k in d.files}
        if "state_x" in held:  # the project's own checkpoint
            return _project_checkpoint(held, packing)
        spec = json.loads(str(held["spec"]))
        p = read_packing(packing)
        lx, ly = box_of(p)
        ds = _dataset(_samples_from_arrays(held), p["radii"], V=spec["V"], M=spec["M"], mu_pw=spec["mu_pw"],
                      lx=lx, ly=ly)
        ds.attrs.update(case=spec["case"], lammps_dt=spec.get("dt", 1e-4), mu_pw=spec["mu_pw"], partial=1,
                        box_lx=lx, box_ly=ly, wall_construction=str(p.get("wall_construction", "")))
        return ds
    with xr.open_dataset(path, engine="netcdf4") as ds:
        return ds.load()


def approach(raw, window: float, width: float = 2.0) -> list[dict]:
    """Rows of :func:`window_row`, one per whole window of ``window`` d, for one run (a path
    for :func:`open_run`, or its dataset)."""
    ds = raw if isinstance(raw, xr.Dataset) else open_run(raw)
    rows = warmup_rows(ds)
    if "time" not in ds:  # a running case's warm-up
        return rows
    V = float(ds["V"])
    travel = ds["time"].values * V
    spacing = float(np.median(np.diff(travel))) if len(travel) > 1 else window
    per = max(1, int(round(window / spacing)))
    for start in range(0, len(travel) - per + 1, per):
        w = sample_window(ds, start, start + per)
        row = {"d_end": float(travel[start + per - 1]), "source": "samples", **window_row(w, width)}
        if "top_z" in ds and ds["top_z"].dims == ("step",) and ds.sizes["step"] == len(travel):
            row["top_z"] = float(ds["top_z"].values[start + per - 1])  # LAMMPS: one per sample
        rows.append(row)
    return rows


def order_near_walls(path, layers: int = 3, packing=None) -> list[dict]:
    """Bond-orientational order (analysis/structure.py) of one state by height: the first
    ``layers`` 1 d slices above the bottom wall's top and below the top wall's bottom, and the
    bulk between 15 and 30 d above the floor. ``path``: a packing file, or raw records (their
    last sample; the walls then come from the packing they name, or are taken where the grains
    end). Rows: where, z range, q4, q6, crystal-like share, grains."""
    from wallfriction.analysis.structure import order_by_height
    from wallfriction.io.packing import box_of

    if Path(path).suffix == ".npz":  # a running reference: its last sample so far
        ds = open_run(path, packing)
    else:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            ds = ds.load()
    if "position" in ds:  # raw records
        x, r = ds["position"].values[-1].astype(float), ds["radius"].values
    else:
        x, r = ds["positions"].values, ds["radii"].values
    lx, _ = box_of(ds.attrs if "box_lx" in ds.attrs else {k: float(ds[k]) for k in ("box_lx", "box_ly")})
    lo, hi = float((x[:, 2] - r).min()), float((x[:, 2] + r).max())
    rows = []
    named = ([(f"bottom layer {k + 1}", lo + k, lo + k + 1) for k in range(layers)]
             + [("bulk", lo + 15.0, lo + 30.0)]
             + [(f"top layer {k + 1}", hi - k - 1, hi - k) for k in range(layers)])
    for name, a, b in named:
        o = order_by_height(x, r, lx, np.array([a, b]))
        rows.append({"where": name, "z_from": a, "z_to": b, "q4": float(o["q4"][0]),
                     "q6": float(o["q6"][0]), "crystal_like": float(o["crystal_like"][0]),
                     "grains": int(o["grains"][0])})
    return rows


def compare_profiles(a, b, wall_margin: float = 3.0) -> dict:
    """How two profiles of one case differ (reduce's output; for example one between each
    construction): their regimes, the largest |v_x| difference over the slices in units of V
    (and where), the same beyond ``wall_margin`` from the bumpy walls, the largest difference of
    mu_w / mu_pw there, and the block errors of both at those slices."""
    from wallfriction.analysis.regimes import classify

    out = {}
    profs = []
    for path in (a, b):
        with xr.open_dataset(path, engine="netcdf4") as p:
            profs.append(p.load())
    pa, pb = profs
    V = float(pa.attrs.get("V", pa.attrs.get("run_V")))
    mu_pw = float(pa.attrs.get("mu_pw", pa.attrs.get("run_mu_pw")))
    n = min(pa.sizes["z"], pb.sizes["z"])
    z = pa["z"].values[:n]
    dv = np.abs(pa["vx"].values[:n] - pb["vx"].values[:n]) / V
    dmu = np.abs(pa["mu_w"].values[:n] - pb["mu_w"].values[:n]) / mu_pw
    inner = (z >= wall_margin) & (z <= z[-1] - wall_margin)
    k, ki = int(np.nanargmax(dv)), int(np.nanargmax(np.where(inner, dv, -1.0)))
    km = int(np.nanargmax(np.where(inner, dmu, -1.0)))
    for name, p in (("a", pa), ("b", pb)):
        out[f"regime_{name}"] = classify(p["z"].values, p["vx"].values / V)[0]
    out.update(vx_max_diff=float(dv[k]), vx_max_diff_z=float(z[k]), vx_max_diff_inner=float(dv[ki]),
               vx_max_diff_inner_z=float(z[ki]),
               vx_err_there=[float(pa["vx_err"].values[ki] / V), float(pb["vx_err"].values[ki] / V)],
               mu_ratio_max_diff_inner=float(dmu[km]), mu_ratio_max_diff_inner_z=float(z[km]),
               mu_ratio_err_there=[float(pa["mu_w_err"].values[km] / mu_pw),
                                   float(pb["mu_w_err"].values[km] / mu_pw)])
    return out


def run_label(ds: xr.Dataset) -> dict:
    """Which code and walls made a run (its attributes)."""
    a = ds.attrs
    code = "LAMMPS" if "lammps_dt" in a else "project"
    walls = json.loads(a.get("wall_construction") or '{"kind": "random"}')
    return {"code": code, "walls": walls["kind"], "case": str(a.get("case", "")),
            "partial": int(a.get("partial", 0))}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m wallfriction.studies.walls",
                                description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("rewall", help="the same packing between walls of another construction "
                       "(shear_cell.rewalled_packing)")
    r.add_argument("packing")
    r.add_argument("--walls", required=True, help='JSON construction, e.g. \'{"kind": "square"}\'')
    r.add_argument("--seed", type=int, default=1, help="seed of a random layer (the top one: seed + 1)")
    r.add_argument("-o", "--output", required=True)
    a = sub.add_parser("approach", help="the runs' approach to steady state by windows (CSV, plot)")
    a.add_argument("raw", nargs="*", help="raw records of the runs (simulate or reference-dem), or a "
                   "running reference's or case's checkpoint (.npz, with --packing)")
    a.add_argument("--packing", help="the packing a reference's checkpoint started from")
    a.add_argument("--window", type=float, default=50.0, help="window of bottom-wall travel (d)")
    a.add_argument("-o", "--output", required=True, help="CSV, one row per run and window")
    a.add_argument("--plot", help="PDF of the approach (PNG beside it)")
    a.add_argument("--profiles", nargs="*", default=[], help="finished cases' profiles (an archive's), "
                   "each one point at the end of its production")
    a.add_argument("--rows", nargs="*", default=[], help="earlier tables of this command (CSV), for runs "
                   "whose records are gone; a run also given as RAW is taken from RAW")
    o = sub.add_parser("order", help="bond-orientational order near the walls (JSON lines)")
    o.add_argument("files", nargs="+", help="packing files, or raw records (their last sample), or a "
                   "running reference's checkpoint (with --packing)")
    o.add_argument("--packing", help="the packing a reference's checkpoint started from")
    c = sub.add_parser("compare", help="two profiles of one case (reduce's output): regimes and the "
                       "largest differences (JSON)")
    c.add_argument("a")
    c.add_argument("b")
    c.add_argument("--wall-margin", type=float, default=3.0, help="slices nearer a bumpy wall (d) "
                   "are left out of the inner differences")
    d = sub.add_parser("drive", help="can the bed slide on the sidewalls: the drive ratio and the x "
                       "balance it rests on, per profile (analysis/sidewall_drive.py; JSON lines)")
    d.add_argument("profiles", nargs="+", help="profiles of reduce (an archive's)")
    d.add_argument("--z-band", type=float, default=3.0, help="height of the band's shear (d)")
    args = p.parse_args(argv)
    if args.command == "drive":
        from wallfriction.analysis.regimes import classify
        from wallfriction.analysis.sidewall_drive import balance, drive_ratio

        for path in args.profiles:
            with xr.open_dataset(path, engine="netcdf4") as prof:
                prof = prof.load()
            label = classify(prof["z"].values, prof["vx"].values / float(prof.attrs["V"]))[0]
            print(json.dumps({"profile": str(path), "case": prof.attrs.get("case", ""), "regime": label,
                              **drive_ratio(prof, args.z_band), "balance": balance(prof, args.z_band)}))
        return 0
    if args.command == "compare":
        print(json.dumps({"a": args.a, "b": args.b, **compare_profiles(args.a, args.b, args.wall_margin)}))
        return 0
    if args.command == "rewall":
        return _rewall(args)
    if args.command == "order":
        for path in args.files:
            print(json.dumps({"file": str(path), "order": order_near_walls(path, packing=args.packing)}))
        return 0
    import csv

    from wallfriction.io.atomic import atomic_path

    table = []
    for raw in args.raw:
        ds = open_run(raw, args.packing)
        info = run_label(ds)
        for row in approach(ds, args.window):
            table.append({"run": f"{info['case']} ({info['code']}, {info['walls']} walls)", **info, **row})
    for path in args.profiles:
        with xr.open_dataset(path, engine="netcdf4") as prof:
            attrs = {k[4:]: v for k, v in prof.attrs.items() if k.startswith("run_")}
        info = run_label(xr.Dataset(attrs=attrs))
        table.append({"run": f"{info['case']} ({info['code']}, {info['walls']} walls, steady profile)",
                      **info, **profile_row(path)})
    fresh = {row["run"] for row in table}
    for path in args.rows:
        table += [row for row in read_rows(path) if row["run"] not in fresh]
    keys = ["run", "code", "walls", "case", "partial", "source", "d_end", "plug", "floor", "floor_sqrt_tx",
            "regime", "top_z", "drive_ratio"]
    with atomic_path(args.output) as tmp, open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, keys, extrasaction="ignore")
        w.writeheader()
        for row in table:
            w.writerow({k: (f"{v:.5g}" if isinstance(v, float) else v) for k, v in row.items()})
    if args.plot:
        plot(table, args.plot)
    return 0


def read_rows(path) -> list[dict]:
    """The rows of an approach table (CSV) as ``approach`` made them: numbers as floats, the
    partial flag as an int, empty cells left out."""
    import csv

    out = []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            row = {k: v for k, v in row.items() if v not in ("", None)}
            for k in ("d_end", "plug", "floor", "floor_sqrt_tx", "top_z", "drive_ratio"):
                if k in row:
                    row[k] = float(row[k])
            row["partial"] = int(row.get("partial", 0))
            out.append(row)
    return out


def _rewall(args) -> int:
    from wallfriction.io.packing import read_packing, write_packing
    from wallfriction.io.provenance import provenance_attrs
    from wallfriction.scenes.shear_cell import rewalled_packing
    from wallfriction.scenes.walls import packing_wall_attrs

    with xr.open_dataset(args.packing, engine="netcdf4") as ds:
        attrs = {k: v for k, v in ds.attrs.items() if k in ("packing_spec",)}
    out = rewalled_packing(read_packing(args.packing), json.loads(args.walls), args.seed)
    attrs = provenance_attrs(rewalled_from=str(args.packing), **attrs) | packing_wall_attrs(out)
    write_packing(out, args.output, attrs)
    print(f"wrote {args.output}: {attrs['wall_construction']}, "
          f"escape depth {attrs['wall_escape_depth']:.3f} d")
    return 0


def plot(table: list[dict], out) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import re

    import matplotlib.pyplot as plt

    from wallfriction.io.atomic import atomic_path

    runs = sorted({r["run"] for r in table})
    fig, axes = plt.subplots(4, 1, figsize=(7.5, 9.5), sharex=True)
    codes = {"regime": {"A": 0, "ambiguous": 1, "C": 2, "B": 3}}
    # colour: the case (V~, M~, mu_pw); line: the code; marker: the walls
    cases = sorted({re.sub(r"_square$|_random$", "", r["case"]) for r in table})
    colour = {c: f"C{k}" for k, c in enumerate(cases)}
    for run in runs:
        rows = [r for r in table if r["run"] == run]
        d = [r["d_end"] for r in rows]
        style = "-" if rows[0]["code"] == "project" else "--"
        marker = "o" if rows[0]["walls"] == "square" else "s"
        c = colour[re.sub(r"_square$|_random$", "", rows[0]["case"])]
        for ax, key in zip(axes, ("plug", "floor", "floor_sqrt_tx", "regime"), strict=True):
            y = [codes[key][r[key]] if key in codes else r[key] for r in rows]
            ax.plot(d, y, style, marker=marker, ms=3 if len(rows) > 1 else 7, color=c, label=run,
                    mfc="none" if rows[0]["walls"] == "random" else c)
    axes[0].set_ylabel("plug $v_x/V$")
    axes[1].set_ylabel("floor slice $v_x/V$")
    axes[2].set_ylabel(r"floor $\sqrt{T_x}/V$")
    axes[2].set_yscale("log")
    axes[3].set_yticks(range(4), ["A", "ambiguous", "C", "B"])
    axes[3].set_ylabel("regime")
    axes[3].set_xlabel("bottom-wall travel (d)")
    # above the panels, where it covers no point
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper center", ncol=2, fontsize=7, frameon=False)
    fig.tight_layout(rect=(0.0, 0.0, 1.0, 1.0 - 0.012 * (len(runs) + 1)))
    for suffix in (".pdf", ".png"):
        target = Path(out).with_suffix(suffix)
        with atomic_path(target) as tmp:
            fig.savefig(tmp, format=suffix[1:], dpi=120, metadata={"CreationDate": None} if suffix == ".pdf"
                        else None)
    plt.close(fig)


if __name__ == "__main__":
    raise SystemExit(main())
