"""Replays the warm-up's steadiness test (steadiness.SteadinessTest) over the samples of a
finished run's production, to see what a setting of the test would have said there: the raw
records keep the production's samples only, so each window is ``--window-samples`` samples
(25 samples = 50 d at the paper runs' 2 d per sample).

    python benchmarks/steadiness_replay.py RAW.nc [RAW.nc ...] --trend-windows 0 2 3 4 \
        [--relevant-drift 0.1 0.03]

Prints one line per run and setting: for each window, whether the test held, the window test's
largest slice change (V), and the trend test's flagged slices (z in d) and largest relative
drift.

    python benchmarks/steadiness_replay.py --checkpoints CKPT.npz [...] --relevant-drift 0.1 0.03

redoes the warm-up's trend test held in each checkpoint (copies taken while a case warmed up:
its last trend_windows windows) with each relevance threshold, one line per checkpoint. The
last line printed is one JSON object.
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import xarray as xr

from wallfriction.steadiness import RELEVANT_DRIFT, SteadinessTest


def replay(ds: xr.Dataset, window: int, trend_windows: int, velocity_tol: float,
           relevant_drift: float = RELEVANT_DRIFT) -> list[dict]:
    V = float(ds["V"])
    start = np.concatenate([[0], np.cumsum(ds["side_count"].values)])
    grain = ds["side_grain"].values
    z, vx = ds["position"].values[:, :, 2], ds["velocity"].values[:, :, 0]
    test = SteadinessTest(V=V, z_max=float(z.max()) + 10.0, velocity_tol=velocity_tol, top_tol=np.inf,
                          trend_windows=trend_windows, window_steps=window,
                          relevant_drift=relevant_drift)
    out = []
    for s in range(ds.sizes["sample"]):
        test.add_step(0.0)  # the top wall is left out: its steps are not in the samples
        g = np.unique(grain[start[s]:start[s + 1]])
        test.add_sample(z[s, g], vx[s, g])
        if (s + 1) % window == 0:
            held = test.end_window()
            out.append({"window": test.windows, "steady": held,
                        "velocity_change": test.last_velocity_change,
                        "trend_flagged_z": [] if test.last_trend_z is None or test.last_trend_flagged <= 0
                        else [float(h) for h in test.last_trend_z],
                        "trend_relative_max": test.last_trend_relative})
    return out


def checkpoint_verdicts(path, relevant: list[float]) -> dict:
    """The trend test held in a warm-up's checkpoint, redone with each relevance threshold."""
    from wallfriction.simulate import checkpoint_steadiness

    case, test, _ = checkpoint_steadiness(path)
    out = {"case": case.case, "window": test.windows,
           "window_end_d": test.windows * case.steady_window, "verdicts": {}}
    if test.windows < test.trend_windows:
        return out
    for r in relevant:
        test.relevant_drift = r
        flagged, rel = test.trend_verdict()
        out["verdicts"][str(r)] = {"flagged_z": [float(z) for z in (np.flatnonzero(flagged) + 0.5)
                                                 * test.slice_width],
                                   "relative_max": float(rel[flagged].max()) if flagged.any() else 0.0}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("raw", nargs="*")
    ap.add_argument("--checkpoints", nargs="+", default=[])
    ap.add_argument("--relevant-drift", type=float, nargs="+", default=[RELEVANT_DRIFT])
    ap.add_argument("--window-samples", type=int, default=25)
    ap.add_argument("--trend-windows", type=int, nargs="+", default=[0, 2, 3, 4])
    ap.add_argument("--velocity-tol", type=float, default=0.03)
    args = ap.parse_args()
    result = {}
    for path in args.raw:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            ds.load()
        for k, rel in ((k, rel) for k in args.trend_windows for rel in args.relevant_drift):
            rows = replay(ds, args.window_samples, k, args.velocity_tol, rel)
            result[f"{path} :: trend_windows {k} :: relevant_drift {rel:g}"] = rows
            print(path, f"trend_windows {k}, relevant_drift {rel:g}:", "; ".join(
                f"w{r['window']} {'steady' if r['steady'] else '-'} dv {r['velocity_change']:.3g}"
                + (f" flagged z {r['trend_flagged_z']} ({100 * r['trend_relative_max']:.0f} %)"
                   if r["trend_flagged_z"] else "") for r in rows))
    for path in args.checkpoints:
        v = checkpoint_verdicts(path, args.relevant_drift)
        result[f"{path} :: checkpoint"] = v
        print(f"{path}: {v['case']} window {v['window']} ({v['window_end_d']:g} d): " + (" | ".join(
            f"{100 * float(r):g} %: {len(x['flagged_z'])} flagged"
            + (f" ({min(x['flagged_z']):g}-{max(x['flagged_z']):g} d, up to "
               f"{100 * x['relative_max']:.1f} %)" if x["flagged_z"] else "")
            for r, x in v["verdicts"].items()) or "not enough windows"))
    print(json.dumps(result))


if __name__ == "__main__":
    main()
