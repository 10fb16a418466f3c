"""What one case's profiles show of the paper's statements on figures 1-3, with error bars.

The statements (Artoni & Richard 2015): the regime of each case; mu_w / mu_pw decreasing with
mu_pw; mu_w = mu_pw where grains slide on the wall as a plug; and the orientation of the
tangential wall force, along -x (against the flow) in shear zones, with vertical orientations
as likely or likelier in the creep zone of regime A. Per case:

- ``regime``: the label of analysis/regimes.py;
- ``mu_ratio``: mu_w / mu_pw averaged over the slices the scaling fit would select (away from
  the bumpy walls, enough sidewall contacts), with its error bar, and its range over them;
- ``slip_bottom``, ``slip_top``: v_x / V in the lowest and highest slices;
- per PDF height, ``vertical_over_counterflow``: the force-orientation PDF near +-90 degrees
  over the PDF near 180 degrees (> 1: vertical likelier than against the flow), and
  ``spread_deg``: the circular standard deviation sqrt(-2 ln R) of the orientation, R the
  length of the PDF's mean resultant.

Error bars: the profiles' block standard errors. The slices' errors are correlated (one set of
samples), so the error of an average over slices is taken as the mean of their errors, the
fully correlated bound, not the smaller independent one.
"""

from __future__ import annotations

import math

import numpy as np

from wallfriction.analysis.regimes import classify, paper_regime
from wallfriction.analysis.scaling_fit import SELECTION


def _near(angle, target, width):
    """Bins whose centre is within ``width`` of ``target`` on the circle."""
    return np.abs(np.angle(np.exp(1j * (angle - target)))) <= width + 1e-12


def orientation(angle, pdf, err) -> dict:
    """Vertical-over-counterflow ratio (with its error) and circular spread of one PDF."""
    half_bin = 0.5 * float(np.diff(angle).mean())
    # the two bins each side of +-90 degrees and of 180 degrees (bin centres are offset by half
    # a bin from those directions)
    vert = _near(angle, math.pi / 2, half_bin) | _near(angle, -math.pi / 2, half_bin)
    back = _near(angle, math.pi, half_bin)
    pv, pb = float(pdf[vert].mean()), float(pdf[back].mean())
    ev, eb = float(err[vert].mean()), float(err[back].mean())
    ratio = pv / pb if pb > 0 else math.nan
    ratio_err = abs(ratio) * math.hypot(ev / pv if pv > 0 else 0.0, eb / pb) if pb > 0 else math.nan
    weights = pdf * (2.0 * half_bin)
    R = abs(np.sum(weights * np.exp(1j * angle))) / max(np.sum(weights), 1e-300)
    spread = math.degrees(math.sqrt(-2.0 * math.log(R))) if R > 0 else math.inf
    return {"vertical_over_counterflow": ratio, "vertical_over_counterflow_err": ratio_err,
            "spread_deg": spread}


def case_statements(ds, selection=None) -> dict:
    """The quantities above for one case's profile dataset (reduce's output)."""
    V, mu_pw = float(ds.attrs["V"]), float(ds.attrs["mu_pw"])
    z = ds["z"].values
    u = ds["vx"].values / V
    label = str(ds.attrs["regime"]) if "regime" in ds.attrs else classify(z, u)[0]
    ratio = ds["mu_w"].values / mu_pw
    ratio_err = ds["mu_w_err"].values / mu_pw
    finite = np.isfinite(u)
    z_top = float(z[finite].max()) if finite.any() else 0.0
    # the scaling fit's slices (analysis/scaling_fit.select), whatever their x and y
    sel = dict(SELECTION, **(selection or {}))
    used = np.isfinite(ratio) & (ds["n_side_contacts"].values >= sel["min_contacts"])
    used &= (z >= sel["wall_margin"]) & (z <= z_top - sel["wall_margin"])
    out = {"case": str(ds.attrs.get("case", "")), "V": V, "M": float(ds.attrs["M"]), "mu_pw": mu_pw,
           "regime": label, "slices": int(used.sum())}
    if used.any():
        out.update(mu_ratio=float(ratio[used].mean()), mu_ratio_err=float(ratio_err[used].mean()),
                   mu_ratio_min=float(ratio[used].min()), mu_ratio_max=float(ratio[used].max()))
    idx = np.flatnonzero(finite)
    if len(idx):
        out.update(slip_bottom=float(u[idx[0]]), slip_top=float(u[idx[-1]]))
    angle = ds["angle"].values
    out["orientation"] = {
        float(h): orientation(angle, ds["force_angle_pdf"].values[k], ds["force_angle_pdf_err"].values[k])
        for k, h in enumerate(ds["pdf_height"].values)
    }
    return out


def _pm(value, err, digits=3):
    if value is None or not np.isfinite(value):
        return "-"
    if err is None or not np.isfinite(err):
        return f"{value:.{digits}f}"
    return f"{value:.{digits}f} +- {err:.{digits}f}"


def summary_table(rows: list[dict], extra: dict | None = None) -> str:
    """Markdown tables of case_statements rows (sorted by group and mu_pw); ``extra``: case ->
    {column: text} added to the first table (the archive's warm-up and cost)."""
    rows = sorted(rows, key=lambda r: (r["M"], r["V"], r["mu_pw"]))
    extra = extra or {}
    cols = list(dict.fromkeys(k for e in extra.values() for k in e))  # in the order given
    lines = ["| case | regime | the paper | mu_w/mu_pw (mean +- err) | min - max | v_x/V bottom, top | "
             + " | ".join(cols) + (" |" if cols else "|"),
             "|---|---|---|---|---|---|" + "---|" * len(cols)]
    for r in rows:
        rng = f"{r['mu_ratio_min']:.3f} - {r['mu_ratio_max']:.3f}" if "mu_ratio" in r else "-"
        slip = f"{r['slip_bottom']:.3f}, {r['slip_top']:.3f}" if "slip_bottom" in r else "-"
        paper = paper_regime(r["V"], r["M"], r["mu_pw"])[0] or "-"  # "-": not a paper case
        cells = [r["case"], r["regime"], paper, _pm(r.get("mu_ratio"), r.get("mu_ratio_err")), rng, slip]
        cells += [str(extra.get(r["case"], {}).get(c, "")) for c in cols]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "Tangential wall force orientation: PDF near +-90 degrees over PDF near 180 degrees "
              "(> 1: vertical likelier than against the flow), and the circular spread.", ""]
    heights = sorted({h for r in rows for h in r["orientation"]})
    lines.append("| case | " + " | ".join(f"z = {h:g} d" for h in heights) + " |")
    lines.append("|---|" + "---|" * len(heights))
    for r in rows:
        cells = []
        for h in heights:
            o = r["orientation"].get(h)
            if o is None:
                cells.append("-")
                continue
            ratio = _pm(o["vertical_over_counterflow"], o["vertical_over_counterflow_err"], 2)
            cells.append(f"{ratio} ({o['spread_deg']:.0f} deg)")
        lines.append(f"| {r['case']} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _ci(result: dict, key: str) -> str:
    lo_hi = result.get(f"{key}_ci95")
    return f"{result[key]:.2f} [{lo_hi[0]:.2f}, {lo_hi[1]:.2f}]" if lo_hi else f"{result[key]:.2f}"


def fit_section(result: dict) -> str:
    """Markdown of a scaling fit (analysis/scaling_fit.fit_profiles): A and B with their
    bootstrap intervals over cases, the rms residual of the fit and of the paper's curve on the
    same points, and per case its label, the paper's and its points' mean residual against
    both curves (the paper says some regime-C runs lie above its curve)."""
    head = "## The scaling fit over these cases\n\n"
    if "A" not in result:
        return head + result.get("note", "no fit") + "\n"
    sel = result["selection"]
    lines = [head + f"mu_w / mu_pw = x^B / (A + x^B), x = v_x / sqrt(T_x), least squares over "
             f"{result['n_points']} slices of {result['n_cases']} cases (one run each; at least "
             f"{sel['min_contacts']:g} sidewall contacts, {sel['wall_margin']:g} d from the bumpy "
             "walls, 0 < mu_w / mu_pw < 1; analysis/scaling_fit.py): "
             f"**A = {_ci(result, 'A')}, B = {_ci(result, 'B')}** (95 % intervals from "
             f"{result.get('n_boot', 0)} bootstrap resamplings of the cases), rms residual "
             f"{result['rms_residual']:.3f}; the paper's A = 1.2, B = 1.7 on the same points: rms "
             f"{result['rms_residual_paper']:.3f}. Mean residual: mu_w / mu_pw minus the curve over "
             "a case's slices (+- the standard error over its slices, which are correlated: a "
             "lower bound).", "",
             "| case | regime | the paper | slices | mean residual, fit | mean residual, the paper's curve |",
             "|---|---|---|---|---|---|"]
    for cid, c in sorted(result["cases"].items(), key=lambda kv: (kv[1]["M"], kv[1]["V"], kv[1]["mu_pw"])):
        paper = paper_regime(c["V"], c["M"], c["mu_pw"])[0] or "-"
        lines.append(f"| {cid} | {c['regime']} | {paper} | {c['n_points']} | "
                     f"{_pm(c['mean_residual_fit'], c['mean_residual_fit_err'])} | "
                     f"{_pm(c['mean_residual_paper'], c['mean_residual_paper_err'])} |")
    return "\n".join(lines) + "\n"
