"""Figure panels: small functions that draw from profile datasets; no I/O, no computation
beyond selecting and scaling what they show."""

from __future__ import annotations

import numpy as np

from wallfriction.figures import style


def _band(ax, x, xerr, z, c, **kw):
    ax.plot(x, z, color=c, **kw)
    ax.fill_betweenx(z, x - xerr, x + xerr, color=c, alpha=0.25, lw=0)


def profiles(ax, cases, var, xlabel, scale=None, err=True):
    """Profiles of ``var`` along z, one per case (a list of per-case datasets)."""
    for ds in cases:
        x = ds[var].values / (scale(ds) if scale else 1.0)
        xe = ds[f"{var}_err"].values / (scale(ds) if scale else 1.0) if err else 0 * x
        _band(ax, x, np.nan_to_num(xe), ds["z"].values, style.colour(ds.attrs["mu_pw"]),
              label=style.mu_label(ds.attrs["mu_pw"]), marker=".", ms=3)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(r"$z/d$")


def other_realisations(ax, runs, var, scale=None):
    """Other realisations' profiles of ``var`` (per-case datasets), dashed in their case's
    colour, without a band: beside the case's own band, how far another packing moves it."""
    for ds in runs:
        x = ds[var].values / (scale(ds) if scale else 1.0)
        ax.plot(x, ds["z"].values, color=style.colour(ds.attrs["mu_pw"]), ls="--", lw=0.7)


def realisation_points(ax, runs, x, y, yerr=None, used=None):
    """Other realisations' points (per-case datasets; ``x``, ``y``, ``yerr`` and ``used``
    functions of one), crosses in their case's colour with their block errors: the slices the
    fit would use, as the case's own points show them."""
    for d in runs:
        xv, yv = x(d), y(d)
        keep = np.isfinite(xv) & np.isfinite(yv) & (used(d) if used is not None else True)
        if keep.any():
            ax.errorbar(xv[keep], yv[keep], yerr=None if yerr is None else yerr(d)[keep], fmt="x",
                        color=style.colour(d.attrs["mu_pw"]), ms=3, lw=0.6, elinewidth=0.5, alpha=0.85)


def orientation_pdf(ax, ds, title):
    """Polar PDF of the tangential wall-force orientation at each requested height, with a band
    of +- its block standard error (``force_angle_pdf_err``) where the profile has one."""
    theta = ds["angle"].values
    loop = np.append(theta, theta[0])
    errors = ds["force_angle_pdf_err"].values if "force_angle_pdf_err" in ds else None
    for k, h in enumerate(ds["pdf_height"].values):
        pdf = ds["force_angle_pdf"].values[k]
        if not np.isfinite(pdf).any():
            continue
        (line,) = ax.plot(loop, np.append(pdf, pdf[0]), label=rf"$z={h:g}d$")
        if errors is not None:
            err = np.nan_to_num(np.append(errors[k], errors[k][0]))
            closed = np.append(pdf, pdf[0])
            ax.fill_between(loop, np.maximum(closed - err, 0.0), closed + err, color=line.get_color(),
                            alpha=0.3, lw=0)
    from matplotlib.ticker import MaxNLocator

    ax.set_title(title)
    ax.set_theta_zero_location("E")
    # three radial ticks along the ray where the PDFs stay lowest (so no curve runs through
    # them), between the angle labels (mid-octant rays), and the radial quantity named in the
    # free lower left corner
    ax.yaxis.set_major_locator(MaxNLocator(3))
    ax.set_rlabel_position(_quietest_ray(theta, ds["force_angle_pdf"].values))
    ax.tick_params(axis="y", labelsize=5, pad=0)
    ax.tick_params(axis="x", labelsize=6, pad=0)
    ax.text(0.0, 0.0, "radius: PDF (1/rad)", fontsize=6, ha="left", va="bottom", transform=ax.transAxes)


def _quietest_ray(theta, pdfs) -> float:
    """Of the mid-octant rays (22.5, 67.5, ... degrees: between the angle labels), the one
    where the largest of the PDFs, within 10 degrees of it, is smallest (degrees). The first
    listed wins a tie: 157.5, then the others round the circle."""
    rays = [157.5, 112.5, 202.5, 247.5, 292.5, 337.5, 22.5, 67.5]
    deg = np.degrees(np.mod(theta, 2 * np.pi))

    def height(ray):
        near = np.abs((deg - ray + 180.0) % 360.0 - 180.0) <= 10.0
        vals = pdfs[:, near]
        return float(np.nanmax(vals)) if near.any() and np.isfinite(vals).any() else 0.0

    return min(rays, key=height)


def scatter_groups(ax, ds, x, y, xerr=None, yerr=None, used=None):
    """Points per case and slice: colour per mu_pw, marker per (M~, V~) group; where ``used``
    (a function of the case's dataset) is False, hollow and pale."""
    for c in ds["case"].values:
        d = ds.sel(case=c)
        M, V, mu = float(d["M"]), float(d["V"]), float(d["mu_pw"])
        xv, yv = x(d), y(d)
        finite = np.isfinite(xv) & np.isfinite(yv)
        keep = used(d) if used is not None else np.ones(len(xv), bool)
        for sel, hollow in ((finite & keep, False), (finite & ~keep, True)):
            if not sel.any():
                continue
            ax.errorbar(xv[sel], yv[sel], xerr=None if xerr is None else xerr(d)[sel],
                        yerr=None if yerr is None else yerr(d)[sel], fmt=style.marker(M, V),
                        color=style.colour(mu), ms=3, lw=0.6, elinewidth=0.5,
                        alpha=0.45 if hollow else 0.85, mfc="none" if hollow else style.colour(mu))


def legends(ax, ds):
    """Two legends: colours (mu_pw) and markers ((M~, V~) groups). Draw the insets first."""
    from matplotlib.lines import Line2D

    mus = sorted({float(m) for m in ds["mu_pw"].values})
    groups = sorted({(float(m), float(v)) for m, v in zip(ds["M"].values, ds["V"].values, strict=True)})
    h1 = [Line2D([], [], color=style.colour(m), marker="o", ls="", label=style.mu_label(m)) for m in mus]
    h2 = [Line2D([], [], color="k", marker=style.marker(M, V), ls="", label=style.group_label(M, V))
          for M, V in groups]
    # each where it hides the fewest points, the second clear of the first (and of an inset)
    first = style.place_legend(ax, handles=h1, frameon=False)
    ax.add_artist(first)
    style.place_legend(ax, handles=h2, frameon=False,
                       places=("center left", *(p for p in style.LEGEND_PLACES if p != "center left")))


def small_axes(inset, xlabel, ylabel):
    """An inset's labels and ticks, legible at print size: 6 pt labels, 5 pt tick labels, at
    most three major ticks per axis, no minor tick labels."""
    from matplotlib.ticker import LogLocator, MaxNLocator, NullFormatter

    for axis, label in ((inset.xaxis, xlabel), (inset.yaxis, ylabel)):
        if axis.get_scale() == "log":
            axis.set_major_locator(LogLocator(base=10, numticks=3))
            axis.set_minor_formatter(NullFormatter())
        else:
            axis.set_major_locator(MaxNLocator(3))
        if label:
            axis.set_label_text(label, fontsize=6)
        axis.labelpad = 1
    inset.tick_params(labelsize=5, pad=1)


def loglog_inset(ax, ds, bounds, x, y, xlabel, ylabel, used=None):
    """A small log-log inset of ``scatter_groups`` points at ``bounds`` (axes fraction)."""
    inset = ax.inset_axes(bounds)
    scatter_groups(inset, ds, x, y, used=used)
    inset.set_xscale("log")
    inset.set_yscale("log")
    small_axes(inset, xlabel, ylabel)
    return inset
