"""The spread between independent realisations of one case, against the block errors.

A block error is the standard error of a run's time average, estimated from its own samples: it
sees the noise within one run, not what another packing would have given (a band that sits
elsewhere, a plug that formed sooner). Runs of one case from packings of other seeds are
independent, so the standard deviation between their profiles, slice by slice, is the error a
single run's profile really has. Where the block errors are honest the two agree: for R runs
the between-run variance has R - 1 degrees of freedom per slice, and its expectation is the
block variance.

Per case: each quantity's mean over the runs, its standard deviation between runs (ddof 1),
the root mean square of the runs' block errors, and their ratio over the interior slices (the
fit's slices: beyond ``wall_margin`` of both bumpy walls, and for the sidewall friction at
least ``min_contacts`` sidewall contacts per sample in every run), as sqrt(sum spread^2 / sum
block^2). The slices of one run are correlated (a band that sits higher moves many of them),
so the ratio carries fewer degrees of freedom than R - 1 per slice; it is a measured factor,
not a test.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from wallfriction.analysis.scaling_fit import SELECTION


def _vx(d):
    V = float(d.attrs["V"])
    return d["vx"].values / V, d["vx_err"].values / V


def _sqrt_tx(d):
    root = np.sqrt(d["Tx"].values)
    return root, d["Tx_err"].values / (2.0 * root)


def _mu_ratio(d):
    mu = float(d.attrs["mu_pw"])
    return d["mu_w"].values / mu, d["mu_w_err"].values / mu


def _x(d):  # figure 5's abscissa, v_x / sqrt(T_x), its error by first-order propagation
    vx, tx = d["vx"].values, d["Tx"].values
    x = vx / np.sqrt(tx)
    rel = np.hypot(d["vx_err"].values / vx, d["Tx_err"].values / (2.0 * tx))
    return x, np.abs(x) * rel


def _mu_xz(d):
    return d["mu_xz"].values, d["mu_xz_err"].values


# name -> (value and block error of one run, long name, uses the sidewall contacts)
QUANTITIES = {
    "vx_over_V": (_vx, "sidewall v_x / V", False),
    "sqrt_Tx": (_sqrt_tx, "sidewall sqrt(T_x) / sqrt(g d)", False),
    "mu_w_over_mu_pw": (_mu_ratio, "sidewall mu_w / mu_pw", True),
    "x": (_x, "v_x / sqrt(T_x) (figure 5's abscissa)", True),
    "mu_xz": (_mu_xz, "bulk sigma_xz / p", False),
}


def group_runs(runs: list[xr.Dataset]) -> dict:
    """Per-run profiles grouped by their physical case: {(V, M, mu_pw): [datasets]}, in the
    order given."""
    groups: dict = {}
    for d in runs:
        key = (float(d.attrs["V"]), float(d.attrs["M"]), float(d.attrs["mu_pw"]))
        groups.setdefault(key, []).append(d)
    return groups


def case_spread(runs: list[xr.Dataset], selection: dict | None = None) -> xr.Dataset:
    """The spread of one case's runs (two or more per-case profile datasets on the same slice
    centres) along z."""
    if len(runs) < 2:
        raise ValueError(f"{runs[0].attrs.get('case', '?')}: one run has no spread between runs")
    sel = dict(SELECTION, **(selection or {}))
    z = runs[0]["z"].values
    for d in runs[1:]:
        z = np.intersect1d(z, d["z"].values)
    runs = [d.sel(z=z) for d in runs]
    finite = np.all([np.isfinite(d["vx"].values) for d in runs], axis=0)
    z_top = float(z[finite].max()) if finite.any() else 0.0
    interior = finite & (z >= sel["wall_margin"]) & (z <= z_top - sel["wall_margin"])
    contacts = np.min([d["n_side_contacts"].values for d in runs], axis=0) >= sel["min_contacts"]
    z_attrs = {k: v for k, v in runs[0]["z"].attrs.items() if k != "bounds"}  # no z_bounds kept
    out = xr.Dataset(coords={"z": ("z", z, z_attrs)})
    for name, (values_of, long_name, side) in QUANTITIES.items():
        values, errors = map(np.array, zip(*(values_of(d) for d in runs), strict=True))
        spread = np.std(values, axis=0, ddof=1)
        block = np.sqrt(np.mean(errors**2, axis=0))
        used = interior & (contacts if side else True) & np.isfinite(spread) & np.isfinite(block)
        ratio = (float(np.sqrt(np.sum(spread[used] ** 2) / np.sum(block[used] ** 2)))
                 if used.any() and np.sum(block[used] ** 2) > 0 else float("nan"))
        def attrs(what, long_name=long_name):
            return {"units": "1", "long_name": f"{long_name}, {what}"}

        out[f"{name}_mean"] = ("z", np.mean(values, axis=0), attrs("mean over the runs"))
        out[f"{name}_spread"] = ("z", spread, attrs("standard deviation between runs"))
        out[f"{name}_block_error"] = ("z", block, attrs("rms of the runs' block standard errors"))
        out[f"{name}_spread_over_block_error"] = ((), ratio, {
            **attrs("sqrt(sum spread^2 / sum block error^2) over the interior slices"),
            "n_slices": int(used.sum())})
    out["n_runs"] = ((), len(runs))
    out["runs"] = ((), ", ".join(str(d.attrs.get("case", "?")) for d in runs))
    out.attrs.update(V=float(runs[0].attrs["V"]), M=float(runs[0].attrs["M"]),
                     mu_pw=float(runs[0].attrs["mu_pw"]))
    return out


def spread(runs: list[xr.Dataset], selection: dict | None = None) -> xr.Dataset:
    """``case_spread`` of every physical case among ``runs`` that has two runs or more, on
    (case, z), the case named by its shortest run id (the configured case's: its
    realisations' ids add '_seed<k>')."""
    parts = []
    for (V, M, mu), group in group_runs(runs).items():
        if len(group) < 2:
            continue
        name = min((str(d.attrs.get("case", "?")) for d in group), key=len)
        one = case_spread(group, selection).expand_dims(case=[name])
        parts.append(one.assign_coords(V=("case", [V]), M=("case", [M]), mu_pw=("case", [mu])))
    if not parts:
        raise ValueError("no case has two runs or more: nothing to compare")
    out = xr.concat(parts, dim="case", join="outer", combine_attrs="drop")
    for name in out.data_vars:
        out[name].attrs = dict(parts[0][name].attrs)
        out[name].attrs.pop("n_slices", None)
    for name in QUANTITIES:  # each case's count of slices, as a variable (attrs cannot vary)
        counts = [p[f"{name}_spread_over_block_error"].attrs["n_slices"] for p in parts]
        out[f"{name}_n_slices"] = ("case", counts, {"long_name": f"interior slices behind {name}'s ratio"})
    out["z"].attrs = dict(parts[0]["z"].attrs)
    out["case"].attrs.update(long_name="case id (V~, M~, mu_pw): the configured case's")
    out.attrs["selection"] = str(dict(SELECTION, **(selection or {})))
    return out


def table(ds: xr.Dataset) -> str:
    """A Markdown table: per case, the runs and each quantity's spread over block error."""
    names = list(QUANTITIES)
    lines = ["| case | runs | " + " | ".join(f"{n}: spread / block error" for n in names) + " |",
             "|---|---|" + "---|" * len(names)]
    for c in ds["case"].values:
        d = ds.sel(case=c)
        cells = [f"{float(d[f'{n}_spread_over_block_error']):.2f} ({int(d[f'{n}_n_slices'])} slices)"
                 for n in names]
        lines.append(f"| {c} | {str(d['runs'].values)} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
