"""The paper's five figures, assembled from panels (captions: see the paper and
rules/report/*.rst)."""

from __future__ import annotations

import json

import numpy as np

from wallfriction.analysis import scaling_fit
from wallfriction.analysis.regimes import classify
from wallfriction.analysis.run_health import profile_warnings
from wallfriction.figures import panels, style


def run_notes(cases, realisations=()) -> str:
    """What the shown runs' checks flagged (analysis/run_health.py), for the files' metadata:
    ``cases`` are per-case profiles or the combined dataset (its ``run_warnings``), and
    ``realisations`` the other realisations drawn beside them (per-case profiles)."""
    def of(runs):
        return {str(c.attrs.get("case", "")): "; ".join(profile_warnings(c.attrs)) for c in runs}

    if isinstance(cases, list):
        lines = of(cases)
    elif "run_warnings" in cases:
        lines = dict(zip(map(str, cases["case"].values), map(str, cases["run_warnings"].values), strict=True))
    else:
        lines = {}
    lines.update(of(realisations))
    flagged = [f"{k}: {v}" for k, v in sorted(lines.items()) if v]
    return "run warnings: " + (" | ".join(flagged) if flagged else "none")


def _by_mu(cases):
    return sorted(cases, key=lambda d: d.attrs["mu_pw"])


def _group(cases) -> str:
    """The (M~, V~) of the cases a panel shows, as the paper's captions state it."""
    groups = {(float(d.attrs["M"]), float(d.attrs["V"])) for d in cases}
    return ", ".join(style.group_label(M, V) for M, V in sorted(groups))


def fig1(cases, packing, out):
    """(a) the cell: a 3D view of the prepared packing, walls, arrows for V, g and M;
    (b) sidewall v_x(z) / V; (c) T_x(z); (d) T_z / T_x. Two columns wide. The paper has (d) as
    an inset of (c): at paper scale T_x's curves fill every corner of (c) (the plug's run up
    its right edge under the top wall), so an inset hid data wherever it sat."""
    import matplotlib.pyplot as plt

    style.setup()
    fig = plt.figure(figsize=(style.DOUBLE, 2.6), constrained_layout=True)
    grid = fig.add_gridspec(1, 4, width_ratios=[1.1, 1.1, 1.1, 0.7])
    ax = fig.add_subplot(grid[0], projection="3d")
    pos = packing["positions"]
    ax.scatter(pos[:, 0], pos[:, 1], pos[:, 2], s=2, c=pos[:, 2], cmap="copper", depthshade=False,
               linewidths=0)
    for key, c in (("bottom_positions", "0.3"), ("top_positions", "0.55")):
        p = packing[key]
        ax.scatter(p[:, 0], p[:, 1], p[:, 2], s=2, c=c, depthshade=False, linewidths=0)
    top = float(packing["top_positions"][:, 2].mean())
    # the arrows and their labels stand off the cell, so that no label covers a grain
    ax.quiver(2, -3, -4, 8, 0, 0, color="tab:blue", arrow_length_ratio=0.3)
    ax.text(5, -3, -11, r"$V$", color="tab:blue", ha="center", va="top")
    ax.quiver(-10, 5, top * 0.7, 0, 0, -10, color="k", arrow_length_ratio=0.3)
    ax.text(-13, 5, top * 0.7 - 5, r"$g$", ha="right", va="center")
    ax.quiver(10, 5, top + 12, 0, 0, -8, color="tab:red", arrow_length_ratio=0.3)
    ax.text(12, 5, top + 12, r"$M$", color="tab:red", ha="left", va="bottom")
    # a sketch: the box's size is in the caption, the axes' labels would crowd panel (b)
    ax.set_axis_off()
    ax.set_box_aspect((20, 10, max(top, 10)))
    ax.set_title("(a)")
    cases = _by_mu(cases)
    ax = fig.add_subplot(grid[1])
    panels.profiles(ax, cases, "vx", r"$v_x/V$", scale=lambda d: d.attrs["V"])
    ax.legend(frameon=False, loc="best", title=_group(cases))  # where it hides the fewest points
    ax.set_title("(b) sidewall")
    ax = fig.add_subplot(grid[2], sharey=ax)
    panels.profiles(ax, cases, "Tx", r"$T_x/(g d)$")
    ax.set_xscale("log")
    ax.set_ylabel("")
    ax.set_title("(c) sidewall")
    ax = fig.add_subplot(grid[3], sharey=ax)
    for d in cases:
        ax.plot(d["Tz"] / d["Tx"], d["z"], color=style.colour(d.attrs["mu_pw"]), lw=0.8)
    ax.set_xlabel(r"$T_z/T_x$")
    ax.set_title("(d) sidewall")
    return style.save(fig, out, run_notes(cases))


def fig2(cases, out, realisations=()):
    """(a) mu_w(z); (b) mu_w / mu_pw; (c) mu_xz(z), for V~ = 10, M~ = 0.2 and the four mu_pw.
    ``realisations``: other runs of shown cases (other packings), dashed beside each case's
    band of block errors: the spread between runs."""
    fig, axes = style.figure(3, height=2.4)
    cases = _by_mu(cases)
    mu_pw = lambda d: d.attrs["mu_pw"]  # noqa: E731
    for ax, var, label, scale in ((axes[0], "mu_w", r"$\mu_w$", None),
                                  (axes[1], "mu_w", r"$\mu_w/\mu_{pw}$", mu_pw),
                                  (axes[2], "mu_xz", r"$\mu_{xz}=\sigma_{xz}/p$", None)):
        panels.profiles(ax, cases, var, label, scale=scale)
        panels.other_realisations(ax, realisations, var, scale=scale)
    if realisations:
        axes[0].plot([], [], "k--", lw=0.7, label="another packing")
    axes[0].legend(frameon=False, loc="best", title=_group(cases))
    for ax, t in zip(axes, ("(a) sidewall", "(b) sidewall", "(c) bulk"), strict=True):
        ax.set_title(t)
    return style.save(fig, out, run_notes(cases, realisations))


def fig3(cases, out):
    """Polar PDFs of the tangential wall-force orientation at the requested heights, one panel
    per case, titled with the case's regime."""
    import matplotlib.pyplot as plt

    cases = _by_mu(cases)
    style.setup()
    fig = plt.figure(figsize=(style.DOUBLE, style.DOUBLE / len(cases) * 0.78), constrained_layout=True)
    for k, d in enumerate(cases):
        ax = fig.add_subplot(1, len(cases), k + 1, projection="polar")
        regime = classify(d["z"].values, d["vx"].values / d.attrs["V"])[0]
        title = f"({'abcd'[k]}) {style.mu_label(d.attrs['mu_pw'])}, regime {regime}\n{_group([d])}, sidewall"
        panels.orientation_pdf(ax, d, title)
        ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False)
    return style.save(fig, out, run_notes(cases))


def fig4(ds, out):
    """sqrt(T_x) against d dv_x/dz (the sidewall profile); inset sqrt(T_x) / (gamma_dot d)
    against I."""
    fig, ax = style.figure(1, width=style.SINGLE, height=2.9)
    panels.scatter_groups(ax, ds, lambda d: np.abs(d["gamma_dot_side"].values),
                          lambda d: np.sqrt(d["Tx"].values))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$d\,|\partial v_x/\partial z|\ /\sqrt{gd}$")
    ax.set_ylabel(r"$\sqrt{T_x}/\sqrt{gd}$")
    panels.loglog_inset(ax, ds, [0.66, 0.13, 0.31, 0.31], lambda d: d["inertial_number"].values,
                        lambda d: np.sqrt(d["Tx"].values) / np.abs(d["gamma_dot_side"].values),
                        r"$I$", r"$\sqrt{T_x}/(\dot\gamma d)$")
    panels.legends(ax, ds)  # after the inset, which they keep clear of
    return style.save(fig, out, run_notes(ds))


def fig5(ds, fit, out, realisations=()):
    """mu_w / mu_pw against v_x / sqrt(T_x), all cases, with the fitted law; inset the
    linearised form (mu_w/mu_pw) / (1 - mu_w/mu_pw) on log-log axes. Slices the fit left out
    (fit["selection"]: near a bumpy wall, too few contacts, mu_w / mu_pw outside (0, 1)) are
    drawn hollow. ``realisations``: other runs of shown cases (per-case datasets, other
    packings), their fitted slices as crosses: the spread between runs beside the block
    errors. They are not fitted (the fit has one run per case, as the paper)."""
    fig, ax = style.figure(1, width=style.SINGLE, height=2.9)
    selection = fit.get("selection")
    x = lambda d: (d["vx"] / np.sqrt(d["Tx"])).values  # noqa: E731
    y = lambda d: (d["mu_w"] / d["mu_pw"]).values  # noqa: E731
    yerr = lambda d: (d["mu_w_err"] / d["mu_pw"]).values  # noqa: E731
    used = lambda d: scaling_fit.case_points(d, selection)[2]  # noqa: E731
    panels.scatter_groups(ax, ds, x, y, yerr=yerr, used=used)
    # per-case datasets with V, M, mu_pw as coordinates, as a slice of the combined one
    runs = [d.assign_coords({k: float(d.attrs[k]) for k in ("V", "M", "mu_pw")}) for d in realisations]
    panels.realisation_points(ax, runs, x, y, yerr=yerr, used=used)
    xs = np.logspace(-2, 1.5, 200)
    if "A" in fit:
        ax.plot(xs, scaling_fit.law(xs, fit["A"], fit["B"]), "k-", lw=1, label=fit_label(fit))
    ax.plot(xs, scaling_fit.law(xs, 1.2, 1.7), "k:", lw=0.8, label=r"paper: $A=1.2$, $B=1.7$")
    ax.plot([], [], "o", mfc="none", color="0.4", ms=3, label="not fitted")
    if realisations:
        ax.plot([], [], "x", color="0.4", ms=3, label="another packing")
    ax.set_xscale("log")
    ax.set_xlabel(r"$v_x/\sqrt{T_x}$")
    ax.set_ylabel(r"$\mu_w/\mu_{pw}$")
    ax.set_ylim(0, 1.25)
    panels.loglog_inset(ax, ds, [0.64, 0.13, 0.33, 0.33], x, lambda d: y(d) / (1 - y(d)),
                        r"$v_x/\sqrt{T_x}$", r"$\frac{\mu_w/\mu_{pw}}{1-\mu_w/\mu_{pw}}$", used=used)
    style.place_legend(ax, frameon=False)  # after the inset, which it keeps clear of
    return style.save(fig, out, run_notes(ds, realisations))


def fit_label(fit: dict) -> str:
    """The legend of the fitted law: values with their 95 % intervals, and a value or limit
    that sits on the optimizer's box named as such, not printed as a number."""
    def value(name, k):
        v = fit[name]
        text = "at its bound" if scaling_fit.at_bound(v, k) else f"{v:.2f}"
        ci = fit.get(f"{name}_ci95")
        if ci is None:
            return rf"${name}$ {text}" if "bound" in text else rf"${name}={text}$"
        lims = ["bound" if scaling_fit.at_bound(c, k) else f"{c:.2f}" for c in ci]
        interval = rf"[{lims[0]}, {lims[1]}]"
        return (rf"${name}$ {text} {interval}" if "bound" in text else rf"${name}={text}$ {interval}")

    return f"fit: {value('A', 0)}, {value('B', 1)}"


def load_fit(path) -> dict:
    with open(path) as f:
        return json.load(f)
