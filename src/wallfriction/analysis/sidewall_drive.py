"""Can the bed above the bottom shear band slide on the sidewalls? A force balance on a profile.

In steady flow, periodic along x, the shear force across the plane at height z,
l_x l_y sigma_xz(z), is carried by the friction of the two sidewalls above z and by the top
wall's traction:

    l_y sigma_xz(z) = 2 int_z^top mu_w sigma_n dz' + l_y tau_top,

with sigma_n the sidewalls' normal stress. A plug (regimes B and C) slides on the sidewalls, so
there mu_w = mu_pw (the paper: "no stick events"), and the band below it must pass up at least
the sidewalls' full friction. The ratio

    Pi(z_b) = 2 mu_pw int_{z_b}^{top} sigma_n dz / (l_y sigma_xz(z_b))

is the sidewall friction that a sliding bed above z_b would meet over the shear that the band
passes up in the measured state. Below 1 the band can drive a plug (the top wall takes the
rest); above 1 it cannot, and the bed creeps against the sidewalls with mu_w < mu_pw.
mu_pw / Pi is the wall friction at which the same stresses would balance.

sigma_n is taken as the slice's sigma_yy (the profiles do not keep the sidewalls' own normal
stress). ``balance`` checks that stand-in with the balance above, between two heights a < b
(no top wall between them): l_y (sigma_xz(a) - sigma_xz(b)) against 2 int_a^b mu_w sigma_yy dz.
Their ratio, 1 for a steady profile whose sigma_yy is the sidewalls' normal stress, says how far
Pi can be trusted.
"""

from __future__ import annotations

import numpy as np


def _columns(prof):
    """z, the stresses, l_y and mu_pw of one case: a profile of reduce, or one case of the
    combined dataset (mu_pw a coordinate there, the box an attribute that all cases share)."""
    if "run_box_ly" not in prof.attrs:
        raise ValueError("the profile does not say its box (run_box_ly): reduce's output is needed")
    missing = [k for k in ("sigma_xz", "sigma_yy", "mu_w") if k not in prof]
    if missing:
        raise ValueError(f"the profile has no {', '.join(missing)}: reduce's output is needed")
    z = prof["z"].values.astype(float)
    out = {k: prof[k].values.astype(float) for k in ("sigma_xz", "sigma_yy", "mu_w")}
    mu_pw = float(prof["mu_pw"]) if "mu_pw" in prof.variables else float(prof.attrs["mu_pw"])
    return z, out, float(prof.attrs["run_box_ly"]), mu_pw


def _slice_at(z, height: float) -> int:
    return int(np.argmin(np.abs(z - height)))


def drive_ratio(prof, z_band: float = 3.0) -> dict:
    """Pi at the slice nearest ``z_band`` (d; the default is the first slice above the one that
    holds the bottom wall's spheres), and mu_pw / Pi. ``prof``: a profile of reduce (needs
    sigma_xz, sigma_yy, its box and mu_pw); slices with no stress are left out of the integral."""
    z, c, ly, mu_pw = _columns(prof)
    i = _slice_at(z, z_band)
    above = (z >= z[i]) & np.isfinite(c["sigma_yy"])
    if above.sum() < 2 or not c["sigma_xz"][i] > 0.0:
        raise ValueError(f"no band to drive a bed at z = {z[i]:g} d: {int(above.sum())} slices with "
                         f"stress from there up, sigma_xz = {c['sigma_xz'][i]:.3g}")
    side = 2.0 * mu_pw * np.trapezoid(c["sigma_yy"][above], z[above])
    drive = ly * c["sigma_xz"][i]
    if not side > 0.0:
        raise ValueError(f"no sidewall normal stress above z = {z[i]:g} d (sigma_yy)")
    pi = float(side / drive)
    return {"z_band": float(z[i]), "sidewall_friction": float(side), "band_shear": float(drive),
            "drive_ratio": pi, "mu_pw_balanced": mu_pw / pi}


def balance(prof, z_from: float = 3.0, wall_margin: float = 3.0) -> dict:
    """The x balance that ``drive_ratio`` rests on, from the slice nearest ``z_from`` to the
    highest one at least ``wall_margin`` below the top of the sidewall profile (the fit's
    margin): the drop of l_y sigma_xz against 2 int mu_w sigma_yy dz (trapezoid over the
    slices). ``ratio`` is friction over drop."""
    z, c, ly, _ = _columns(prof)
    ok = np.isfinite(c["sigma_xz"]) & np.isfinite(c["sigma_yy"]) & np.isfinite(c["mu_w"])
    zs = z[ok]
    a = _slice_at(zs, z_from)
    z_top = float(z[np.isfinite(prof["vx"].values)].max())
    b = int(np.flatnonzero(zs <= z_top - wall_margin)[-1])
    sxz, g = c["sigma_xz"][ok], (c["mu_w"] * c["sigma_yy"])[ok]
    drop = ly * (sxz[a] - sxz[b])
    friction = 2.0 * np.trapezoid(g[a:b + 1], zs[a:b + 1])
    return {"z_from": float(zs[a]), "z_to": float(zs[b]), "shear_drop": float(drop),
            "sidewall_friction": float(friction), "ratio": float(friction / drop)}
