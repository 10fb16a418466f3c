"""Accuracy at paper scale: each setting's profiles against the LAMMPS soft-DEM reference.

Both codes start from the same state and are reduced by the same code (reduce_case): the
reference's raw records come from studies/reference_dem.py. What is compared is what the paper
plots, along z: the sidewall and bulk v_x / V, mu_w / mu_pw, sqrt(T_x) / V, phi, sigma_zz,
mu_xz, x = v_x / sqrt(T_x) (the fit's abscissa), and the regime label.

The accuracy target, stated before the runs (docs/studies/accuracy_paper.md):

- v_x / V (sidewall and bulk) and mu_w / mu_pw within 0.03 (3 % of the wall speed and of
  mu_pw, the figures' full scales: figures 1 and 2 tell the regimes apart by changes of 0.1 or
  more, and 3 % in x and mu_w moves the fit's A and B by about as much);
- phi within 0.5 % (the plug's and the shear band's phi differ by about 2 %);
- the regime label unchanged (the table also gives each label's share over profiles drawn
  from the run's block errors, and whether two labels that differ are within that noise:
  reported, since at V~ = 0.1 the label hangs on the creep's tail);
- sqrt(T_x), sigma_zz, mu_xz and x within 5 % (relative): reported, not part of the target,
  since the two contact models must differ there (restitution 0.1 against 0, elastic
  compression): the granular temperature is set by the dissipation per collision, which the
  soft model's normal damping and finite contact time make a few per cent different.

A slice passes when |difference| <= max(target, 2 sigma), sigma = sqrt(se_run^2 + se_ref^2)
from the two runs' block standard errors (the noise floor of a single pair of runs). A second
seed gives the floor between starting states: the table compares each later seed's runs (the
reference and the config's every_seed settings) with the first seed's, in the same terms. Only
slices inside the bed (phi >= 0.4 in both runs) count.
"""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import xarray as xr

from wallfriction.analysis.regimes import classify
from wallfriction.studies import accuracy

# name: (label, kind, target): kind "abs" compares differences, "rel" differences / |reference|
TARGETS = {
    "vx": ("v_x / V (sidewall)", "abs", 0.03, True),
    "vx_bulk": ("v_x / V (bulk)", "abs", 0.03, True),
    "mu_w": ("mu_w / mu_pw", "abs", 0.03, True),
    "phi": ("phi", "rel", 0.005, True),
    "sqrt_Tx": ("sqrt(T_x) / V", "rel", 0.05, False),
    "sigma_zz": ("sigma_zz", "rel", 0.05, False),
    "mu_xz": ("mu_xz", "abs", 0.05, False),
    "x": ("x = v_x / sqrt(T_x)", "rel", 0.05, False),
}


# phi_bed leaves out the slices whose centres lie within this of the lowest and highest slice
# inside the bed (d: one slice each side at the default width of 2 d)
BED_MARGIN = 2.0


def observables(prof: xr.Dataset, V: float, mu_pw: float) -> dict:
    """(profile, standard error) along z of every compared quantity: the accuracy study's
    (studies/accuracy.py: v_x, mu_w, sqrt(T_x), mu_xz) and the bulk v_x, phi, sigma_zz and x."""
    out = accuracy.observables_with_errors(prof, V, mu_pw)

    def err(name):
        return prof[f"{name}_err"] if f"{name}_err" in prof else xr.zeros_like(prof[name])

    (vx, se_vx), (sqrt_t, se_sqrt_t) = out["vx"], out["sqrt_Tx"]
    x = vx / sqrt_t.where(sqrt_t > 0)
    out["x"] = (x, abs(x) * np.sqrt((se_vx / vx) ** 2 + (se_sqrt_t / sqrt_t) ** 2))
    out["vx_bulk"] = (prof["vx_bulk"] / V, err("vx_bulk") / V)
    out["phi"] = (prof["phi"], err("phi"))
    out["sigma_zz"] = (prof["sigma_zz"], err("sigma_zz"))
    return out


def regime(prof: xr.Dataset, V: float) -> str:
    return classify(prof["z"].values, prof["vx"].values / V)[0]


# profiles drawn per run to see how its label stands its noise: a share of 0.05 is resolved to
# +-0.01 (binomial, sqrt(0.05 0.95 / 2000) = 0.005)
REGIME_DRAWS = 2000
# a label seen in at least this share of a run's draws is within that run's noise
REGIME_NOISE_SHARE = 0.05


def regime_shares(prof: xr.Dataset, V: float, draws: int = REGIME_DRAWS, seed: int = 0) -> dict:
    """The share of each regime label over ``draws`` profiles v_x + e, e normal with the
    slices' block errors, independent between slices. Where the label hangs on a few slices
    (at V~ = 0.1: creep of 0.001-0.002 V near 0.5 H against errors of 0.0006), both labels
    come up; a label seen in every draw does not hang on the noise. Independent errors are a
    simplification (neighbouring slices share their blocks), so read a share as a guide."""
    rng = np.random.default_rng(seed)
    z, u = prof["z"].values, prof["vx"].values / V
    e = np.nan_to_num(prof["vx_err"].values / V) if "vx_err" in prof else np.zeros_like(u)
    counts: dict[str, int] = {}
    for _ in range(draws):
        label = classify(z, u + e * rng.standard_normal(len(u)))[0]
        counts[label] = counts.get(label, 0) + 1
    return {k: n / draws for k, n in sorted(counts.items())}


def _shares_text(shares: dict) -> str:
    return " ".join(f"{k}:{v:.3f}" for k, v in shares.items())


def compare(run: xr.Dataset, ref: xr.Dataset, V: float, mu_pw: float) -> dict:
    """Per quantity: the largest difference (in the target's terms), the largest in units of
    sigma, and whether every slice passes; and both regime labels."""
    z = np.intersect1d(run["z"].values, ref["z"].values)
    a, b = run.sel(z=z), ref.sel(z=z)
    inside = (a["phi"].values >= 0.4) & (b["phi"].values >= 0.4)
    oa, ob = observables(a, V, mu_pw), observables(b, V, mu_pw)
    out = {"regime_run": regime(run, V), "regime_ref": regime(ref, V)}
    out["regime_same"] = out["regime_run"] == out["regime_ref"]
    # reported beside the target: each label's share under its run's own noise; two labels that
    # differ are within the noise when each is seen in the other run's draws
    shares_run, shares_ref = regime_shares(run, V), regime_shares(ref, V)
    out.update(regime_run_shares=_shares_text(shares_run), regime_ref_shares=_shares_text(shares_ref),
               regime_within_noise=out["regime_same"] or (
                   shares_run.get(out["regime_ref"], 0.0) >= REGIME_NOISE_SHARE
                   and shares_ref.get(out["regime_run"], 0.0) >= REGIME_NOISE_SHARE))
    ok_all = out["regime_same"]
    for name, (_, kind, target, gating) in TARGETS.items():
        (va, sa), (vb, sb) = oa[name], ob[name]
        va, sa, vb, sb = (np.asarray(q.values, float) for q in (va, sa, vb, sb))
        diff = va - vb
        sigma = np.sqrt(np.nan_to_num(sa) ** 2 + np.nan_to_num(sb) ** 2)
        scale = np.abs(vb) if kind == "rel" else np.ones_like(vb)
        use = inside & np.isfinite(diff) & (scale > 0)
        if not use.any():
            out.update({f"{name}_max_diff": math.nan, f"{name}_max_sigma": math.nan, f"{name}_ok": False})
            ok_all &= not gating
            continue
        d = np.abs(diff[use]) / scale[use]
        s = sigma[use] / scale[use]
        with np.errstate(divide="ignore", invalid="ignore"):
            n_sigma = np.where(s > 0, np.abs(diff[use]) / sigma[use], np.inf)
        ok = bool(np.all(d <= np.maximum(target, 2.0 * s)))
        out.update({f"{name}_max_diff": float(d.max()), f"{name}_rms_diff": float(np.sqrt(np.mean(d**2))),
                    f"{name}_max_sigma": float(n_sigma.max()), f"{name}_ok": ok})
        if gating:
            ok_all &= ok
    out["meets_target"] = bool(ok_all)
    # phi away from the walls, reported: the slices next to the floor and the top wall hold the
    # walls' own layers, which the two beds place at different heights in the slice grid (the
    # top slice alone differed by 3-4 % in the steady V~ = 1 comparison)
    bed = inside.copy()
    if inside.any():
        bed &= (z >= z[inside].min() + BED_MARGIN) & (z <= z[inside].max() - BED_MARGIN)
    pa, pb = (np.asarray(o["phi"][0].values, float) for o in (oa, ob))
    d = np.abs(pa - pb)[bed] / pb[bed]
    out.update(phi_bed_max_diff=float(d.max()) if len(d) else math.nan,
               phi_bed_rms_diff=float(np.sqrt(np.mean(d**2))) if len(d) else math.nan,
               phi_bed_z=f"{z[bed].min():g}-{z[bed].max():g}" if bed.any() else "")
    return out


def seed_floor_rows(runs: dict, profiles: dict) -> list[dict]:
    """The run-to-run floor between starting states: each later seed's run (the reference and
    every setting run from that seed) against the first seed's run of the same name, a row
    ``<name>_vs_<first group>`` each. ``runs``: studies/plan.accuracy_paper_runs; ``profiles``:
    group -> {name ('lammps' for the reference): reduced profile}."""
    rows, first = [], {}
    for run in runs.values():
        group = run["group"]
        g0 = first.setdefault(run["case"], group)
        if group == g0 or run["kind"] == "shear_in":
            continue
        name = "lammps" if run["kind"] == "reference" else run["setting"]
        if name in profiles.get(g0, {}) and name in profiles.get(group, {}):
            rows.append({"group": group, "setting": f"{name}_vs_{g0}", **compare(
                profiles[group][name], profiles[g0][name], run["spec"]["V"], run["spec"]["mu_pw"])})
    return rows


def cost(raw_attrs: dict, V: float) -> dict:
    """CPU seconds per d of bottom-wall displacement, from a raw file's attributes. The
    reference's: cpu_seconds_per_d. The project's: over the whole run, cpu_seconds_total over
    its warm-up and production displacement, every part of a resumed run counted (a part's
    own cpu_seconds over steps_timed can differ from the run's: 23.9 and 30.2 CPU s per d for
    the two parts of one); files written before the totals existed give their last part's."""
    if "cpu_seconds_per_d" in raw_attrs:
        return {"cpu_s_per_d": float(raw_attrs["cpu_seconds_per_d"])}
    if "cpu_seconds_total" in raw_attrs and "warmup_done_displacement" in raw_attrs:
        disp = float(raw_attrs["warmup_done_displacement"]) + float(
            json.loads(raw_attrs["case_spec"])["production_displacement"])
        return {"cpu_s_per_d": float(raw_attrs["cpu_seconds_total"]) / disp if disp > 0 else math.nan}
    disp = int(raw_attrs["steps_timed"]) * float(raw_attrs["dt"]) * V
    return {"cpu_s_per_d": float(raw_attrs["cpu_seconds"]) / disp if disp > 0 else math.nan}


def table(rows: list[dict], path) -> None:
    keys = list(dict.fromkeys(k for r in rows for k in r))
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, restval="")
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.4g}" if isinstance(v, float) else v) for k, v in r.items()})


def plot(profiles: dict, reference: xr.Dataset, V: float, mu_pw: float, path, title: str = "") -> None:
    """The compared profiles of every setting over the reference's, one panel per quantity."""
    import matplotlib.pyplot as plt

    from wallfriction.figures import style

    names = list(TARGETS)
    style.setup()
    fig, axes = plt.subplots(2, 4, figsize=(style.DOUBLE, 4.6), constrained_layout=True)
    axes = np.atleast_1d(axes).ravel()
    ref = observables(reference, V, mu_pw)
    for ax, name in zip(axes, names, strict=True):
        v, s = ref[name]
        ax.fill_betweenx(reference["z"], v - 2 * s, v + 2 * s, color="0.8", lw=0)
        ax.plot(v, reference["z"], "k-", lw=1.2, label="LAMMPS")
        for label, prof in profiles.items():
            ax.plot(observables(prof, V, mu_pw)[name][0], prof["z"], lw=0.8, label=label)
        ax.set_xlabel(TARGETS[name][0])
        ax.set_ylabel("z / d")
        if name in ("sqrt_Tx", "x"):
            ax.set_xscale("log")
    axes[0].legend(fontsize=5, loc="upper right")
    if title:
        fig.suptitle(title, fontsize=8)
    style.save(fig, str(path))
