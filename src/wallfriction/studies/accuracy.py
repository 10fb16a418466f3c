"""Run time against error: each setting's profiles against a tightly converged reference.

Observables (the paper's): at the sidewall v_x / V, mu_w / mu_pw and sqrt(T_x) / V; in the
bulk mu_xz. For each, the error of a run is the root mean square over the slices both runs
have of (run - reference). A run and the reference differ by their statistics too, so no
setting can do better than their statistical scatter, the noise floor, estimated two ways:
the same measure between the reference and the reference on another seed's packing (a
statistically independent run of the same case), and the scatter the block standard errors
of the two runs predict, sqrt(mean over slices of (se_run^2 + se_ref^2)) (which follows each
run's own window: a shorter average has a higher floor). A single second-seed run is itself
one draw of the noise, so the floor of a run is the larger of the two estimates; a setting is
within the noise floor when every observable's error is at most its floor. Cost: CPU seconds
per unit (d) of bottom-wall displacement, from the run itself.
"""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import xarray as xr

OBSERVABLES = ("vx", "mu_w", "sqrt_Tx", "mu_xz")
LABELS = {"vx": "v_x / V", "mu_w": "mu_w / mu_pw", "sqrt_Tx": "sqrt(T_x) / V", "mu_xz": "mu_xz"}


def observables(prof: xr.Dataset, V: float, mu_pw: float) -> dict:
    """The compared profiles of one run, as DataArrays along z."""
    return {k: v for k, (v, _) in observables_with_errors(prof, V, mu_pw).items()}


def observables_with_errors(prof: xr.Dataset, V: float, mu_pw: float) -> dict:
    """(profile, block standard error) of each observable along z."""
    scale_w = mu_pw if mu_pw > 0 else 1.0
    sqrt_t = np.sqrt(prof["Tx"].clip(min=0.0))
    out = {"vx": (prof["vx"] / V, _err(prof, "vx") / V),
           # d sqrt(T) = dT / (2 sqrt(T))
           "sqrt_Tx": (sqrt_t / V, _err(prof, "Tx") / (2.0 * sqrt_t.where(sqrt_t > 0)) / V),
           "mu_xz": (prof["mu_xz"], _err(prof, "mu_xz")),
           "mu_w": (prof["mu_w"] / scale_w, _err(prof, "mu_w") / scale_w)}
    return out


def _err(prof, name):
    key = f"{name}_err"
    return prof[key] if key in prof else xr.zeros_like(prof[name])


def expected_scatter(se_a: xr.DataArray, se_b: xr.DataArray) -> float:
    """The rms difference two runs' block errors predict: sqrt(mean_z(se_a^2 + se_b^2))."""
    z = np.intersect1d(se_a["z"].values, se_b["z"].values)
    v = se_a.sel(z=z).values ** 2 + se_b.sel(z=z).values ** 2
    v = v[np.isfinite(v)]
    return float(np.sqrt(np.mean(v))) if v.size else math.nan


def rms_difference(a: xr.DataArray, b: xr.DataArray) -> float:
    z = np.intersect1d(a["z"].values, b["z"].values)
    d = a.sel(z=z).values - b.sel(z=z).values
    d = d[np.isfinite(d)]
    return float(np.sqrt(np.mean(d**2))) if d.size else math.nan


def run_cost(raw: xr.Dataset) -> dict:
    """CPU seconds per d of displacement and solver statistics of one raw file."""
    steps = int(raw.attrs["steps_timed"])
    V = float(raw["V"])
    disp = steps * float(raw.attrs["dt"]) * V
    return {
        "cpu_s_per_d": float(raw.attrs["cpu_seconds"]) / disp if disp > 0 else math.nan,
        "sweeps_median": float(np.median(raw["sweeps"].values)),
        "nonconverged_share": float(1.0 - raw["converged"].values.mean()),
        "residual_median": float(np.median(raw["residual"].values)),
        "max_overlap": float(raw["max_overlap"].values.max()),
        "top_z_change": float(raw["top_z"].values[-1] - raw["top_z"].values[0]),
    }


def evaluate(runs: dict, raw_paths: dict, profile_paths: dict) -> list[dict]:
    """One row per run: its errors, the noise floor, cost and solver statistics.

    ``runs`` is studies/plan.accuracy_runs(config); the path dicts share its keys.
    """
    rows = []
    by_case: dict[str, dict] = {}
    for key, r in runs.items():
        by_case.setdefault(r["case"], {})[r["factor"] if r["factor"] in ("reference", "noise") else key] = key
    for case, keys in by_case.items():
        ref_key, noise_key = keys["reference"], keys["noise"]
        spec = runs[ref_key]["spec"]
        V, mu_pw = spec["V"], spec["mu_pw"]
        with xr.open_dataset(profile_paths[ref_key]) as p:
            ref = {k: (v.load(), e.load()) for k, (v, e) in observables_with_errors(p, V, mu_pw).items()}
        with xr.open_dataset(profile_paths[noise_key]) as p:
            noise_obs = observables(p, V, mu_pw)
            noise = {k: rms_difference(noise_obs[k], ref[k][0]) for k in OBSERVABLES}
        for key, r in runs.items():
            if r["case"] != case:
                continue
            with xr.open_dataset(profile_paths[key]) as p:
                obs = observables_with_errors(p, V, mu_pw)
                err = {k: rms_difference(obs[k][0], ref[k][0]) for k in OBSERVABLES}
                stat = {k: expected_scatter(obs[k][1], ref[k][1]) for k in OBSERVABLES}
            with xr.open_dataset(raw_paths[key]) as raw:
                cost = run_cost(raw)
            floor = {k: np.nanmax([noise[k], stat[k]]) for k in OBSERVABLES}
            ratios = [err[k] / floor[k] for k in OBSERVABLES if floor[k] > 0]
            worst = max(ratios) if ratios else math.nan
            row = {"case": case, "variant": r["variant"], "factor": r["factor"],
                   "value": "" if r["value"] is None else r["value"], "seed": r["seed"],
                   "displacement_per_step": r["spec"]["displacement_per_step"], "tol": r["spec"]["tol"],
                   "max_sweeps": r["spec"]["max_sweeps"],
                   "production_displacement": r["spec"]["production_displacement"], **cost}
            for k in OBSERVABLES:
                row[f"err_{k}"] = err[k]
                row[f"noise_seed_{k}"] = noise[k]
                row[f"noise_blocks_{k}"] = stat[k]
            row["worst_error_over_noise"] = worst
            row["within_noise"] = bool(worst <= 1.0) if r["factor"] != "reference" else True
            rows.append(row)
    return rows


def recommend(rows: list[dict]) -> dict:
    """Per case, the cheapest run (reference and noise runs excluded) within the noise floor."""
    out = {}
    for case in dict.fromkeys(r["case"] for r in rows):
        ok = [r for r in rows if r["case"] == case and r["within_noise"]
              and r["factor"] not in ("reference", "noise")]
        best = min(ok, key=lambda r: r["cpu_s_per_d"]) if ok else None
        out[case] = {"variant": best["variant"], "cpu_s_per_d": best["cpu_s_per_d"],
                     "worst_error_over_noise": best["worst_error_over_noise"]} if best else None
    return out


def write_csv(rows: list[dict], path) -> None:
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})


def pareto_plot(rows: list[dict], path) -> None:
    """Cost against error (worst observable, in units of its noise floor), one panel per case."""
    from wallfriction.figures import style

    cases = list(dict.fromkeys(r["case"] for r in rows))
    fig, axes = style.figure(len(cases), width=3.6 * len(cases), height=3.2)
    axes = np.atleast_1d(axes)
    for ax, case in zip(axes, cases, strict=True):
        rs = [r for r in rows if r["case"] == case and r["factor"] != "reference"]
        x = np.array([r["worst_error_over_noise"] for r in rs])
        y = np.array([r["cpu_s_per_d"] for r in rs])
        ax.scatter(x, y, s=14, c=["#1b9e77" if r["within_noise"] else "#d95f02" for r in rs])
        for r, xi, yi in zip(rs, x, y, strict=True):
            ax.annotate(r["variant"], (xi, yi), fontsize=6, xytext=(2, 2), textcoords="offset points")
        order = np.argsort(y)
        front, best = [], np.inf
        for i in order:  # cheapest first: a point is on the front if it is more accurate
            if x[i] < best:
                front.append(i)
                best = x[i]
        ax.plot(x[front], y[front], "k-", lw=0.8, label="Pareto front")
        ax.axvline(1.0, color="0.5", ls="--", lw=0.8, label="noise floor")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("worst error / noise floor")
        ax.set_ylabel("CPU s per d of displacement")
        ax.set_title(case, fontsize=8)
        ax.legend(loc="upper right")
    style.save(fig, str(path))


def recommend_overall(rows: list[dict]) -> dict:
    """One setting for every case: the cheapest whose worst error over all cases is within the
    noise floor; if none is, the one closest to it (smallest worst ratio), flagged."""
    cases = list(dict.fromkeys(r["case"] for r in rows))
    variants = [v for v in dict.fromkeys(r["variant"] for r in rows)
                if not any(r["variant"] == v and r["factor"] in ("reference", "noise") for r in rows)]
    table = []
    for v in variants:
        rs = [r for r in rows if r["variant"] == v]
        if len(rs) != len(cases):
            continue
        worst = max(r["worst_error_over_noise"] for r in rs)
        cost = sum(r["cpu_s_per_d"] for r in rs)
        table.append({"variant": v, "worst_error_over_noise": worst, "cpu_s_per_d_all_cases": cost})
    ok = [t for t in table if t["worst_error_over_noise"] <= 1.0]
    if ok:
        return {**min(ok, key=lambda t: t["cpu_s_per_d_all_cases"]), "within_noise": True}
    if not table:
        return {}
    return {**min(table, key=lambda t: t["worst_error_over_noise"]), "within_noise": False}


def write_summary(rows: list[dict], path) -> None:
    with open(path, "w") as f:
        json.dump({"recommended": recommend(rows), "all_cases": recommend_overall(rows)}, f, indent=1)
