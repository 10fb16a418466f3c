"""Regime of a case from its sidewall velocity profile (the paper's A, B, C).

Let u(z) = v_x(z) / V on the slices, u_b its value in the lowest slice, u_t in the highest,
and D(z) = (u_b - u(z)) / (u_b - u_t) the share of the velocity variation reached at height z.
The shear zone holds 99 % of the variation: it spans from z_lo, where D first exceeds 0.005,
to z_hi, where D first exceeds 0.995. With H the height of the profile:

- A (shear localised at the bottom, creep above): z_hi <= 0.5 H;
- B (plug moving with the bottom wall, shear near the top): z_lo >= 0.5 H;
- C (central plug, two shear zones): a plug in the middle, i.e. slices covering at least
  ``plug_fraction`` H over which D changes by less than ``plug_tolerance``, at a level
  0.1 < D < 0.9, with shear on both sides;
- ambiguous: none of these (for instance a linear profile), or u_b - u_t < 0.05 (no flow).

Slices with no sidewall grains are ignored. The thresholds are parameters, kept with the result.
"""

from __future__ import annotations

import numpy as np

THRESHOLDS = {"zone": 0.005, "plug_fraction": 0.2, "plug_tolerance": 0.05, "min_variation": 0.05}


def classify(z, u, thresholds=None) -> tuple[str, dict]:
    """Regime label ('A', 'B', 'C' or 'ambiguous') and the numbers it was decided on."""
    th = dict(THRESHOLDS, **(thresholds or {}))
    z = np.asarray(z, float)
    u = np.asarray(u, float)
    ok = np.isfinite(u)
    z, u = z[ok], u[ok]
    info = {"u_bottom": float(u[0]) if len(u) else np.nan, "u_top": float(u[-1]) if len(u) else np.nan}
    if len(u) < 4 or u[0] - u[-1] < th["min_variation"]:
        return "ambiguous", info
    D = (u[0] - u) / (u[0] - u[-1])
    z0, H = z[0], z[-1] - z[0]
    z_lo = z[np.argmax(D > th["zone"])]
    z_hi = z[np.argmax(D > 1.0 - th["zone"])]
    info.update(z_lo=float(z_lo), z_hi=float(z_hi), height=float(H))
    if z_hi - z0 <= 0.5 * H:
        return "A", info
    if z_lo - z0 >= 0.5 * H:
        return "B", info
    # a plug: the longest run of slices whose D stays within plug_tolerance
    best = (0.0, 0, 0)
    for i in range(len(D)):
        for j in range(i + 1, len(D)):
            if D[i:j + 1].max() - D[i:j + 1].min() > th["plug_tolerance"]:
                break
            best = max(best, (z[j] - z[i], i, j))
    length, i, j = best
    level = float(D[i:j + 1].mean())
    info.update(plug_length=float(length), plug_level=float(level))
    if length >= th["plug_fraction"] * H and 0.1 < level < 0.9 and i > 0 and j < len(D) - 1:
        return "C", info
    return "ambiguous", info


TABLE_KEYS = ["case", "V", "M", "mu_pw", "regime", "paper", "paper_says", "u_bottom", "u_top", "z_lo",
              "z_hi", "height", "plug_length", "plug_level", "drive_ratio", "run_warnings"]

# What the paper says of each of its sixteen cases' regime (M~ 0.2 at V~ 0.1, 1, 10, and M~ 2 at
# V~ 1, times mu_pw 0.05-0.3): "(A) for high M~ and/or high wall friction ...; (B) for low M~
# and low wall friction ...; (C) for low M~ and intermediate wall friction", with its examples
PAPER_SAYS = {
    "M2": ("A", "A for high M~"),
    0.05: ("B", "B for low M~ and low wall friction (figure 1(b) at V~ = 10: a plug moving with "
                "the bottom wall)"),
    # figure 5's regime-C points are "orange squares, diamonds, and triangles": one colour (one
    # mu_pw, presumably this one) in the three M~ = 0.2 groups
    0.1: ("C", "C for low M~ and intermediate wall friction (figure 3(a) at V~ = 1; figure 5's "
               "regime-C points in all three M~ = 0.2 groups)"),
    0.2: ("A", "A for high wall friction (figure 1(b)'s three patterns at V~ = 10, by elimination)"),
    0.3: ("A", "A for high wall friction (figure 3(b) at V~ = 1)"),
}


def paper_regime(V: float, M: float, mu_pw: float) -> tuple[str, str]:
    """The regime the paper gives a case, and its words; ("", "") for a case it did not run."""
    key = lambda x: round(float(x), 6)  # noqa: E731
    if key(V) not in (0.1, 1.0, 10.0) or key(M) not in (0.2, 2.0) or key(mu_pw) not in (0.05, 0.1, 0.2, 0.3):
        return "", ""
    if key(M) == 2.0:
        return PAPER_SAYS["M2"] if key(V) == 1.0 else ("", "")
    return PAPER_SAYS[key(mu_pw)]


def table(ds) -> list[dict]:
    """One row per case of the combined (case, z) dataset ``ds``: its label, the paper's for
    that case (:func:`paper_regime`), the numbers the label came from (:func:`classify`), and
    the run's warnings. ``drive_ratio``: the sidewall friction that a plug above the bottom band
    would meet over the shear the band passes up (analysis/sidewall_drive.py; below 1 a plug
    can slide), empty for profiles without stresses."""
    from wallfriction.analysis.sidewall_drive import drive_ratio

    rows = []
    for cid in ds["case"].values:
        c = ds.sel(case=cid)
        label, info = classify(c["z"].values, c["vx"].values / float(c["V"]))
        paper, says = paper_regime(float(c["V"]), float(c["M"]), float(c["mu_pw"]))
        try:
            drive = round(drive_ratio(c)["drive_ratio"], 3)
        except ValueError:  # no stresses, or no band (sidewall_drive says which)
            drive = ""
        rows.append({"case": str(cid), "V": float(c["V"]), "M": float(c["M"]), "mu_pw": float(c["mu_pw"]),
                     "regime": label, "paper": paper, "paper_says": says,
                     **{k: round(v, 4) for k, v in info.items()}, "drive_ratio": drive,
                     "run_warnings": str(c["run_warnings"].values) if "run_warnings" in c else ""})
    return rows


def write_table(rows: list[dict], path) -> None:
    """The regimes CSV (results/regimes.csv): the thresholds on a comment line, then the rows;
    written whole or not at all."""
    import csv
    import json

    from wallfriction.io.atomic import atomic_path

    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="") as f:
            f.write(f"# thresholds: {json.dumps(THRESHOLDS)}\n")
            w = csv.DictWriter(f, fieldnames=TABLE_KEYS, restval="")
            w.writeheader()
            w.writerows(rows)
