"""The same shear cell in LAMMPS soft-sphere DEM, for a cost comparison (optional dependency).

Builds the prepared packing's grains, bumpy bottom wall (spheres moving at V along x) and top
wall (spheres forming one rigid body, free along z only, weight M~ N m g) in LAMMPS with the
GRANULAR and RIGID packages: Hookean contacts with history (kn = 2e5 m g / d, kt = 2/7 kn,
strong normal damping: restitution about 0.1 instead of the contact-dynamics 0), grain friction
0.5, flat frictional sidewalls (wall/gran, mu_pw), dt = 1e-4 sqrt(d/g) (about 1/36 of the
collision time). Periodic in x as ours. One MPI rank: the Python module runs in this process.

    pip install "lammps[mpi]"        # then, for its shared libraries:
    export LD_LIBRARY_PATH=$VIRTUAL_ENV/lib:$LD_LIBRARY_PATH
    python benchmarks/lammps_cell.py --packing results/prepared/N2000_seed1.nc --steps 2000

Prints one JSON object as its last line: ms per step and seconds per time unit sqrt(d/g).
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np

LX, LY = 20.0, 10.0
KN = 2.0e5
DT = 1.0e-4


def available() -> bool:
    try:
        import lammps  # noqa: F401
    except ImportError:
        return False
    return True


def seconds_per_time_unit(packing: dict, V: float = 1.0, M: float = 0.2, mu: float = 0.5,
                          mu_pw: float = 0.3, steps: int = 2000, warm_steps: int = 200) -> dict:
    """Run the cell for ``warm_steps`` then time ``steps``; returns the timing figures."""
    from lammps import lammps

    grains = np.asarray(packing["positions"], float)
    radii = np.asarray(packing["radii"], float)
    bottom = np.asarray(packing["bottom_positions"], float)
    bottom_r = np.asarray(packing["bottom_radii"], float)
    top = np.asarray(packing["top_positions"], float)
    top_r = np.asarray(packing["top_radii"], float)
    n = len(radii)
    zlo = float(bottom[:, 2].min() - 2.0)
    zhi = float(top[:, 2].max() + 5.0)
    lmp = lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    gamma_n = 2.0 * math.sqrt(KN * 0.5) * 0.6  # strong damping of the normal spring (m_eff ~ 0.5)
    cmds = [
        "units lj", "atom_style sphere", "dimension 3", "boundary p f f", "newton off",
        "comm_modify vel yes", f"region box block 0 {LX} 0 {LY} {zlo} {zhi} units box",
        "create_box 3 box", "neighbor 0.2 bin", "neigh_modify delay 0 every 1 check yes",
        f"pair_style gran/hooke/history {KN} NULL {gamma_n} NULL {mu} 1",
        "pair_coeff * *",
        f"timestep {DT}",
    ]
    for c in cmds:
        lmp.command(c)
    # atoms: type 1 grains, 2 bottom wall, 3 top wall; density 6/pi: a d = 1 sphere has mass 1
    rho = 6.0 / math.pi
    for t, pos in ((1, grains), (2, bottom), (3, top)):
        for p in pos:
            x = p[0] % LX
            y = min(max(p[1], 1e-6), LY - 1e-6)
            lmp.command(f"create_atoms {t} single {x} {y} {p[2]} units box")
    # diameters, in creation order; then densities (LAMMPS sets the masses from both)
    diam = np.concatenate([2 * radii, 2 * bottom_r, 2 * top_r])
    for i, dd in enumerate(diam, start=1):
        lmp.command(f"set atom {i} diameter {dd}")
    lmp.command(f"set type 1*3 density {rho}")
    # top wall: total mass M N m (density scaled), weight from gravity
    top_mass_now = float((rho * math.pi / 6.0 * (2 * top_r) ** 3).sum())
    lmp.command(f"set type 3 density {rho * M * n / top_mass_now}")
    lmp.command("group grains type 1")
    lmp.command("group bottom type 2")
    lmp.command("group top type 3")
    lmp.command("group mobile type 1 3")
    lmp.command("fix grav mobile gravity 1.0 vector 0 0 -1")
    lmp.command("fix integ grains nve/sphere")
    lmp.command(f"fix drive bottom move linear {V} 0.0 0.0")
    lmp.command("fix lid top rigid single force * off off on torque * off off off")
    lmp.command(f"fix side grains wall/gran hooke/history {KN} NULL {gamma_n} NULL {mu_pw} 1 "
                f"yplane 0.0 {LY}")
    lmp.command("thermo 0")
    lmp.command(f"run {warm_steps}")

    def top_z():
        typ = lmp.numpy.extract_atom("type")
        return float(lmp.numpy.extract_atom("x")[typ == 3, 2].mean())

    z0 = top_z()
    t = time.perf_counter()
    lmp.command(f"run {steps}")
    wall = time.perf_counter() - t
    typ = lmp.numpy.extract_atom("type")
    vmax = float(np.abs(lmp.numpy.extract_atom("v")[typ == 1]).max())
    dz = top_z() - z0
    lmp.close()
    ms = 1e3 * wall / steps
    return {"lammps_ms_per_step": ms, "lammps_dt": DT,
            "lammps_seconds_per_time_unit": ms * 1e-3 / DT, "lammps_steps": steps,
            "lammps_ranks": 1, "lammps_kn": KN,
            # sanity: the lid holds (moves by a small fraction of d) and nothing blows up
            "lammps_top_dz": dz, "lammps_grain_vmax": vmax}


def main(argv=None):
    import xarray as xr

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--packing", required=True)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--V", type=float, default=1.0)
    ap.add_argument("--M", type=float, default=0.2)
    args = ap.parse_args(argv)
    with xr.open_dataset(args.packing) as ds:
        packing = {k: ds[k].values for k in ds.data_vars}
    out = seconds_per_time_unit(packing, V=args.V, M=args.M, steps=args.steps)
    out["n_grains"] = int(len(packing["radii"]))
    print(json.dumps(out))


if __name__ == "__main__":
    main()
