"""Every simulation checks itself: momentum, top-wall force and power balances.

From the per-step records of a raw file (forces are those of the grains on the bodies):

- ``momentum_x``: the x impulse balance of the grains, sum over steps of
  h (F_bottom_x + F_top_x + F_side_x) + (P_x(end) - P_x(start)), relative to
  sum h |F_bottom_x|. Internal impulses cancel exactly, so this is round-off (tolerance 1e-9).
- ``top_wall_z``: the top wall's vertical balance, M (V_z(end) - V_z(start)) against
  sum h (F_top_z - M g), relative to sum h M g. Exact for the scheme (tolerance 1e-9).
- ``power``: energy fed by the bottom wall, E_in = -sum h F_bottom_x V, against the change of
  kinetic plus potential energy; the rest is dissipated at contacts and must be >= 0. Reported
  as (E_in - dE) / E_in, the dissipated share; flagged when below -0.01 (energy created: the
  theta-method's gravity work differs from the potential change by O(h^2) per step).
"""

from __future__ import annotations

import numpy as np

TOLERANCES = {"momentum_x": 1e-9, "top_wall_z": 1e-9, "power": -0.01}
LOWER_BOUNDS = ("power",)  # the share of the power put in that is dissipated: at least -0.01


def limit_text(name: str, tol: float) -> str:
    """How a balance's tolerance bounds it, for logs and errors."""
    return f"{'at least' if name in LOWER_BOUNDS else 'at most'} {tol:g}"


def check_balances(ds, V: float, top_mass: float, g: float = 1.0, start: int = 0):
    """(name, value, tolerance, ok) for each balance over the steps from ``start``."""
    h = float(ds.attrs["dt"])
    step = {k: ds[k].values[start:] for k in ("bottom_force_x", "top_force_x", "side_force_x",
                                               "momentum_x", "top_vz", "top_force_z",
                                               "kinetic_energy", "potential_energy")}
    # records are taken at the end of each step: the change from the first record to the last
    # is made by the impulses of steps 2 .. n
    fx = step["bottom_force_x"] + step["top_force_x"] + step["side_force_x"]
    px = step["momentum_x"]
    scale = max(h * np.abs(step["bottom_force_x"]).sum(), 1e-300)
    mom = (h * fx[1:].sum() + px[-1] - px[0]) / scale
    vz = step["top_vz"]
    weight = top_mass * g
    top = (top_mass * (vz[-1] - vz[0]) - h * (step["top_force_z"][1:] - weight).sum()) \
        / max(h * weight * (len(vz) - 1), 1e-300)
    e_in = -h * V * step["bottom_force_x"][1:].sum()
    e = step["kinetic_energy"] + step["potential_energy"]
    power = (e_in - (e[-1] - e[0])) / e_in if e_in > 0 else np.nan
    out = []
    for name, value in (("momentum_x", abs(mom)), ("top_wall_z", abs(top)), ("power", power)):
        tol = TOLERANCES[name]
        ok = value >= tol if name in LOWER_BOUNDS else value <= tol
        out.append((name, float(value), tol, bool(ok)))
    return out
