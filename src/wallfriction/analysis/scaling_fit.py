"""The scaling of wall friction: mu_w / mu_pw = x^B / (A + x^B), with x = v_x / sqrt(T_x).

Nonlinear least squares over every selected (case, slice) point, bootstrap confidence intervals
over cases (cases resampled with replacement and refitted, so that the correlation between the
slices of one case is respected), the residual scatter, and the linearised form of figure 5's
inset: y / (1 - y) = x^B / A, a straight line of slope B on log-log axes.

Selected slices: finite values; at least ``min_contacts`` sidewall contacts per sample; not
within ``wall_margin`` of the bumpy walls (their roughness perturbs the first layers); and
0 < y < 1 (the law only spans that range; points outside are reported as rejected).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import curve_fit

SELECTION = {"min_contacts": 5.0, "wall_margin": 3.0}


def law(x, A, B):
    xb = np.power(np.maximum(x, 1e-300), B)
    return xb / (A + xb)


def select(z, z_top, x, y, n_contacts, selection=None):
    sel = dict(SELECTION, **(selection or {}))
    ok = np.isfinite(x) & np.isfinite(y) & (x > 0)
    ok &= n_contacts >= sel["min_contacts"]
    ok &= (z >= sel["wall_margin"]) & (z <= z_top - sel["wall_margin"])
    in_range = (y > 0) & (y < 1)
    return ok & in_range, ok & ~in_range


def case_points(c, selection=None):
    """x = v_x / sqrt(T_x), y = mu_w / mu_pw of one case's slices (a combined dataset's
    ``sel(case=...)``), and which of them the fit uses (``select``)."""
    x = (c["vx"] / np.sqrt(c["Tx"])).values
    y = (c["mu_w"] / c["mu_pw"]).values
    z = c["z"].values
    finite = np.isfinite(c["vx"].values)
    z_top = float(z[finite].max()) if finite.any() else 0.0
    ok, out_of_range = select(z, z_top, x, y, c["n_side_contacts"].values, selection)
    return x, y, ok, out_of_range


# the optimizer's box for (A, B); a value or a confidence limit on it is not a measurement
BOUNDS = ((1e-6, 0.05), (1e3, 10.0))


def at_bound(value: float, k: int) -> bool:
    """Whether ``value`` of parameter k (0: A, 1: B) sits on the optimizer's box."""
    lo, hi = BOUNDS[0][k], BOUNDS[1][k]
    return value <= lo * 1.01 or value >= hi * 0.99


def fit(x, y, p0=(1.0, 1.5)):
    """Least-squares (A, B) and the rms residual."""
    (A, B), _ = curve_fit(law, x, y, p0=p0, bounds=(list(BOUNDS[0]), list(BOUNDS[1])), maxfev=20000)
    resid = y - law(x, A, B)
    return float(A), float(B), float(np.sqrt(np.mean(resid**2)))


def bootstrap(groups, n_boot=500, seed=0, p0=(1.0, 1.5)):
    """Percentile intervals of (A, B) from resampling the groups (cases) with replacement.

    ``groups`` is a list of (x, y) arrays, one per case.
    """
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n_boot):
        pick = rng.integers(0, len(groups), len(groups))
        x = np.concatenate([groups[k][0] for k in pick])
        y = np.concatenate([groups[k][1] for k in pick])
        if len(x) < 3:
            continue
        try:
            A, B, _ = fit(x, y, p0)
        except RuntimeError:
            continue
        out.append((A, B))
    out = np.array(out)
    return {
        "A_ci95": np.percentile(out[:, 0], [2.5, 97.5]).tolist(),
        "B_ci95": np.percentile(out[:, 1], [2.5, 97.5]).tolist(),
        "A_std": float(out[:, 0].std(ddof=1)), "B_std": float(out[:, 1].std(ddof=1)),
        "n_boot": int(len(out)),
    }


def case_residuals(groups, names, regimes, A, B) -> dict:
    """Per case: its regime, its fitted points, and the mean residual y - law(x) of those
    points against the fit (A, B) and against the paper's (1.2, 1.7), each with the standard
    error of the mean over the points (an underestimate: a case's slices are correlated). The
    paper says some regime-C runs lie above its curve; this is where to look."""
    out = {}
    for (x, y), name, regime in zip(groups, names, regimes, strict=True):
        line = {"regime": regime, "n_points": int(len(x))}
        for key, (a, b) in (("fit", (A, B)), ("paper", (1.2, 1.7))):
            r = y - law(x, a, b)
            line[f"mean_residual_{key}"] = float(r.mean())
            line[f"mean_residual_{key}_err"] = float(r.std(ddof=1) / np.sqrt(len(r))) if len(r) > 1 else None
        out[name] = line
    return out


def linearised(x, y):
    """(log x, log(y / (1 - y))): slope B and intercept -log A for the inset of figure 5."""
    return np.log(x), np.log(y / (1.0 - y))


def fit_profiles(ds, selection: dict | None = None) -> dict:
    """The scaling fit of every case of the combined (case, z) dataset ``ds`` (results/
    scaling_fit.json): the slices that ``selection`` keeps (:func:`case_points`), A, B and the
    rms residual, their bootstrap intervals over cases, the linearised fit, and the paper's
    values beside them; a note instead of a fit below 3 points."""
    from wallfriction.analysis.regimes import classify
    from wallfriction.io.provenance import versions

    selection = dict(SELECTION, **(selection or {}))
    groups, rejected, names, regimes = [], 0, [], []
    for cid in ds["case"].values:
        c = ds.sel(case=cid)
        x, y, ok, out_of_range = case_points(c, selection)
        rejected += int(out_of_range.sum())
        if ok.any():
            groups.append((x[ok], y[ok]))
            names.append(str(cid))
            regimes.append(classify(c["z"].values, c["vx"].values / float(c["V"]))[0])
    x = np.concatenate([g[0] for g in groups]) if groups else np.zeros(0)
    y = np.concatenate([g[1] for g in groups]) if groups else np.zeros(0)
    result = {"law": "mu_w / mu_pw = x^B / (A + x^B), x = v_x / sqrt(T_x)",
              "selection": selection, "n_points": int(len(x)), "n_cases": len(groups),
              "n_rejected_out_of_range": rejected, "paper": {"A": 1.2, "B": 1.7},
              "versions": versions()}
    if len(x) < 3:
        result["note"] = "fewer than 3 selected points: no fit"
        return result
    A, B, rms = fit(x, y)
    # the paper's curve on the same points: how much worse than the best fit it does here
    rms_paper = float(np.sqrt(np.mean((y - law(x, 1.2, 1.7)) ** 2)))
    result.update(A=A, B=B, rms_residual=rms, rms_residual_paper=rms_paper)
    result["cases"] = case_residuals(groups, names, regimes, A, B)
    for cid, line in result["cases"].items():  # the case's parameters, for tables beside the paper's
        line.update({k: float(ds[k].sel(case=cid)) for k in ("V", "M", "mu_pw")})
    if len(groups) >= 2:
        result.update(bootstrap(groups))
    lx, ly = linearised(x, y)
    slope, intercept = np.polyfit(lx, ly, 1)
    result["linearised"] = {"slope_B": float(slope), "A_from_intercept": float(np.exp(-intercept))}
    return result
