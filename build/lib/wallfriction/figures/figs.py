"""The paper's five figures, assembled from panels (captions: see the paper and
rules/report/*.rst)."""

from __future__ import annotations

import json

import numpy as np

from wallfriction.analysis import scaling_fit
from wallfriction.analysis.regimes import classify
from wallfriction.figures import panels, style


def _by_mu(cases):
    return sorted(cases, key=lambda d: d.attrs["mu_pw"])


def fig1(cases, packing, out):
    """(a) the cell: a 3D view of the prepared packing, walls, arrows for V, g and M;
    (b) sidewall v_x(z) / V; (c) T_x(z), inset T_z / T_x."""
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(10.2, 3.4), constrained_layout=True)
    ax = fig.add_subplot(1, 3, 1, projection="3d")
    pos = packing["positions"]
    ax.scatter(pos[:, 0], pos[:, 1], pos[:, 2], s=2, c=pos[:, 2], cmap="copper", depthshade=False,
               linewidths=0)
    for key, c in (("bottom_positions", "0.3"), ("top_positions", "0.55")):
        p = packing[key]
        ax.scatter(p[:, 0], p[:, 1], p[:, 2], s=2, c=c, depthshade=False, linewidths=0)
    top = float(packing["top_positions"][:, 2].mean())
    ax.quiver(2, -3, 0, 8, 0, 0, color="tab:blue", arrow_length_ratio=0.2)
    ax.text(6, -5, 0, r"$V$", color="tab:blue")
    ax.quiver(-4, 5, top * 0.7, 0, 0, -8, color="k", arrow_length_ratio=0.2)
    ax.text(-5, 5, top * 0.7, r"$g$")
    ax.quiver(10, 5, top + 8, 0, 0, -6, color="tab:red", arrow_length_ratio=0.2)
    ax.text(11, 5, top + 9, r"$M$", color="tab:red")
    ax.set_xlabel("x/d")
    ax.set_ylabel("y/d")
    ax.set_zlabel("z/d")
    ax.set_box_aspect((20, 10, max(top, 10)))
    ax.set_title("(a)", fontsize=8)
    cases = _by_mu(cases)
    ax = fig.add_subplot(1, 3, 2)
    panels.profiles(ax, cases, "vx", r"$v_x/V$", scale=lambda d: d.attrs["V"])
    ax.legend(frameon=False)
    ax.set_title("(b)", fontsize=8)
    ax = fig.add_subplot(1, 3, 3)
    panels.profiles(ax, cases, "Tx", r"$T_x/(g d)$")
    ax.set_xscale("log")
    ax.set_title("(c)", fontsize=8)
    inset = ax.inset_axes([0.55, 0.55, 0.42, 0.42])
    for d in cases:
        inset.plot(d["Tz"] / d["Tx"], d["z"], color=style.colour(d.attrs["mu_pw"]), lw=0.8)
    inset.set_xlabel(r"$T_z/T_x$", fontsize=6)
    inset.tick_params(labelsize=5)
    style.save(fig, out)


def fig2(cases, out):
    """(a) mu_w(z); (b) mu_w / mu_pw; (c) mu_xz(z), for V~ = 10, M~ = 0.2 and the four mu_pw."""
    fig, axes = style.figure(3)
    cases = _by_mu(cases)
    panels.profiles(axes[0], cases, "mu_w", r"$\mu_w$")
    panels.profiles(axes[1], cases, "mu_w", r"$\mu_w/\mu_{pw}$", scale=lambda d: d.attrs["mu_pw"])
    panels.profiles(axes[2], cases, "mu_xz", r"$\mu_{xz}=\sigma_{xz}/p$")
    axes[0].legend(frameon=False)
    for ax, t in zip(axes, "abc", strict=True):
        ax.set_title(f"({t})", fontsize=8)
    style.save(fig, out)


def fig3(cases, out):
    """Polar PDFs of the tangential wall-force orientation at the requested heights, one panel
    per case, titled with the case's regime."""
    import matplotlib.pyplot as plt

    cases = _by_mu(cases)
    fig = plt.figure(figsize=(3.4 * len(cases), 3.4), constrained_layout=True)
    for k, d in enumerate(cases):
        ax = fig.add_subplot(1, len(cases), k + 1, projection="polar")
        regime = classify(d["z"].values, d["vx"].values / d.attrs["V"])[0]
        panels.orientation_pdf(ax, d, f"({'abcd'[k]}) {style.mu_label(d.attrs['mu_pw'])}, regime {regime}")
        ax.legend(loc="upper left", bbox_to_anchor=(0.9, 1.1), frameon=False)
    style.save(fig, out)


def fig4(ds, out):
    """sqrt(T_x) against d dv_x/dz (the sidewall profile); inset sqrt(T_x) / (gamma_dot d)
    against I."""
    fig, axes = style.figure(1, width=4.2, height=3.4)
    ax = axes
    panels.scatter_groups(ax, ds, lambda d: np.abs(d["gamma_dot_side"].values),
                          lambda d: np.sqrt(d["Tx"].values))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$d\,|\partial v_x/\partial z|\ /\sqrt{gd}$")
    ax.set_ylabel(r"$\sqrt{T_x}/\sqrt{gd}$")
    panels.legends(ax, ds)
    panels.loglog_inset(ax, ds, [0.62, 0.1, 0.35, 0.35], lambda d: d["inertial_number"].values,
                        lambda d: np.sqrt(d["Tx"].values) / np.abs(d["gamma_dot_side"].values),
                        r"$I$", r"$\sqrt{T_x}/(\dot\gamma d)$")
    style.save(fig, out)


def fig5(ds, fit, out):
    """mu_w / mu_pw against v_x / sqrt(T_x), all cases, with the fitted law; inset the
    linearised form (mu_w/mu_pw) / (1 - mu_w/mu_pw) on log-log axes."""
    fig, ax = style.figure(1, width=4.2, height=3.4)
    x = lambda d: (d["vx"] / np.sqrt(d["Tx"])).values  # noqa: E731
    y = lambda d: (d["mu_w"] / d["mu_pw"]).values  # noqa: E731
    yerr = lambda d: (d["mu_w_err"] / d["mu_pw"]).values  # noqa: E731
    panels.scatter_groups(ax, ds, x, y, yerr=yerr)
    if "A" in fit:
        xs = np.logspace(-2, 1.5, 200)
        label = (rf"fit $A={fit['A']:.2f}$, $B={fit['B']:.2f}$" if "A_ci95" not in fit else
                 rf"fit $A={fit['A']:.2f}\,[{fit['A_ci95'][0]:.2f},{fit['A_ci95'][1]:.2f}]$, "
                 rf"$B={fit['B']:.2f}\,[{fit['B_ci95'][0]:.2f},{fit['B_ci95'][1]:.2f}]$")
        ax.plot(xs, scaling_fit.law(xs, fit["A"], fit["B"]), "k-", lw=1, label=label)
    ax.plot(np.logspace(-2, 1.5, 200), scaling_fit.law(np.logspace(-2, 1.5, 200), 1.2, 1.7), "k:",
            lw=0.8, label=r"paper: $A=1.2$, $B=1.7$")
    ax.set_xscale("log")
    ax.set_xlabel(r"$v_x/\sqrt{T_x}$")
    ax.set_ylabel(r"$\mu_w/\mu_{pw}$")
    ax.set_ylim(0, 1.1)
    ax.legend(loc="upper left", frameon=False)
    panels.loglog_inset(ax, ds, [0.6, 0.12, 0.37, 0.37], x, lambda d: y(d) / (1 - y(d)),
                        r"$v_x/\sqrt{T_x}$", r"$\frac{\mu_w/\mu_{pw}}{1-\mu_w/\mu_{pw}}$")
    style.save(fig, out)


def load_fit(path) -> dict:
    with open(path) as f:
        return json.load(f)
