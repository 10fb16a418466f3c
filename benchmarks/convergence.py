"""Solver convergence in the loaded shear cell: variants, threads, bed height, LAMMPS.

For each N (a packing made by the workflow: `snakemake results/prepared/N2000_seed1.nc`), the
cell is sheared at V~ = 1, M~ = 0.2, mu_pw = 0.3 with the default settings for
``--shear-steps`` steps (cached in benchmarks/.cache), then:

1. one step is frozen (contacts gathered, warm start applied) and solved by each variant down
   to Quad = 1e-5 (or the cap), warm and cold: the Quad measure after every sweep, the sweeps
   and milliseconds to reach the default tol 1.666e-4, the natural-map residual at the end,
   and the velocity error at tol against the variant's own converged end state;
2. ``--steps`` production steps with the default solver (SolverSettings: slabs = 2) on one and
   on two threads: sweeps per step, ms per step, seconds per time unit sqrt(d/g) at the case's
   default time step, the parallel speed-up and the extra sweeps of the slab order;
3. the static beds of benchmarks/solver.py (N = 500 ... 4000, cached there): warm sweeps
   against bed height, and the fitted exponent;
4. when LAMMPS is installed (pip install "lammps[mpi]"), the same cell in soft-sphere DEM
   (benchmarks/lammps_cell.py) in the same run.

Variants, options of the one solve loop (engine/solver.py): plain NLGS in the serial order and
heavy-ball momentum (engine/momentum.py, beta 0.9, the default). The variants that lost are
kept in the history with this benchmark as it ran them: over-relaxation (omega = 1.4) and
Anderson acceleration (depth 5, mixing every 3 sweeps) at the git tag solver-variants-2026-12-24
(commit bf9879b); a two-level correction of the column mode, an active-set CG correction,
nonsmooth Newton steps and other visiting orders (docs/studies.md, "Solver convergence") at
solver-variants-2026-12-16 (commit 5f65850, the parent of 78344a8).

Usage: python benchmarks/convergence.py [--n 2000 10000] [--plot benchmarks/convergence.png]
The last line printed is one JSON object.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

from wallfriction.engine import Simulation, SolverSettings, nlgs, solver  # noqa: E402
from wallfriction.simulate import CaseSpec, build_case  # noqa: E402

CACHE = Path(__file__).parent / ".cache"
TOL = 1.666e-4
TOL_MIN = 1e-5
NO_SLABS = solver.NO_SLABS


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def load_packing(n: int, seed: int = 1) -> dict:
    import xarray as xr

    path = Path("results/prepared") / f"N{n}_seed{seed}.nc"
    if not path.exists():
        sys.exit(f"{path} is missing: make it with `snakemake -j1 {path}`")
    with xr.open_dataset(path) as ds:
        return {k: ds[k].values for k in ds.data_vars}


def sheared(n: int, shear_steps: int) -> tuple[Simulation, CaseSpec, dict]:
    spec = CaseSpec(case="bench", V=1.0, M=0.2, mu_pw=0.3)
    packing = load_packing(n)
    sim = build_case(spec, packing)
    path = CACHE / f"sheared_N{n}_steps{shear_steps}.npz"
    if path.exists():
        with np.load(path) as d:
            sim.load_state_dict({k: d[k] for k in d.files})
    else:
        t = time.perf_counter()
        for s in range(shear_steps):
            rep = sim.step(spec.dt)
            if s % 50 == 0:
                log(f"N = {n}: shear step {s}/{shear_steps}, sweeps {rep.sweeps} "
                    f"({time.perf_counter() - t:.0f} s)")
        CACHE.mkdir(exist_ok=True)
        np.savez(path, **sim.state_dict())
    return sim, spec, packing


def _solver_args(sim):
    """The solve's view of the frozen step, serial (the grains in their own numbering)."""
    return sim.cs.contacts(), sim.bodies()


def variant_table(sim):
    """name -> solve(args, tol, cap, history): the one solve loop with each option."""
    def run(**options):
        return lambda a, tol, cap, h: solver.solve(*a, solver.schedule(tol, cap, **options), NO_SLABS, h)

    return {"nlgs_serial": run(), "momentum_0.9": run(momentum=0.9)}


def frozen_step_study(sim, spec, cap: int) -> dict:
    """Every variant on the same frozen step, warm and cold."""
    state = sim.state_dict()
    out = {}
    for start in ("warm", "cold"):
        sim.load_state_dict(state)
        sim.settings.slabs = 1
        sim.prepare(spec.dt, cold=start == "cold")
        cs = sim.cs
        snap = (sim.v.copy(), sim.w.copy(), sim.wall_v.copy(), cs.impulse.copy())

        def restore(snap=snap, cs=cs):
            sim.v[:], sim.w[:], sim.wall_v[:] = snap[0], snap[1], snap[2]
            cs.impulse[:] = snap[3]

        for name, fn in variant_table(sim).items():
            restore()
            fn(_solver_args(sim), TOL, 2, np.zeros(0))  # compile
            restore()
            hist = np.zeros(cap)
            t = time.perf_counter()
            sweeps, quad = fn(_solver_args(sim), TOL_MIN, cap, hist)
            ms_per_sweep = 1e3 * (time.perf_counter() - t) / sweeps
            hist = hist[:sweeps]
            v_end = sim.v.copy()
            residual = nlgs.diagnose(*_solver_args(sim), cs.gap)[0]
            hit = np.nonzero(hist < TOL)[0]
            at_tol = int(hit[0]) + 1 if hit.size else None
            err = None
            if at_tol is not None:  # velocity error at tol against the tight end state
                restore()
                fn(_solver_args(sim), TOL, cap, np.zeros(0))
                err = float(np.sqrt(((sim.v - v_end) ** 2).sum(1).mean()))
            out[f"{name}/{start}"] = {
                "sweeps_to_tol": at_tol, "ms_to_tol": at_tol * ms_per_sweep if at_tol else None,
                "ms_per_sweep": ms_per_sweep, "sweeps_run": int(sweeps), "quad_end": float(quad),
                "natural_map_end": float(residual), "velocity_error_at_tol": err,
                "history": hist[np.unique(np.geomspace(1, sweeps, 40).astype(int)) - 1].tolist(),
                "history_sweeps": np.unique(np.geomspace(1, sweeps, 40).astype(int)).tolist(),
            }
            log(f"  {name}/{start}: to tol {at_tol} sweeps, {ms_per_sweep:.3f} ms/sweep, "
                f"end quad {quad:.1e} natural map {residual:.1e}")
        restore()
    sim.load_state_dict(state)
    return out


def production(sim, spec, steps: int, threads: int, slabs: int, momentum: float | None = None) -> dict:
    """``steps`` steps with the case's solver settings (``momentum`` overrides the default)."""
    state = sim.state_dict()
    default_momentum = sim.settings.momentum
    if momentum is not None:
        sim.settings.momentum = momentum
    sim.settings.slabs = slabs
    numba.set_num_threads(threads)
    sim.step(spec.dt)  # compile, settle the order
    sweeps, ms = [], []
    for _ in range(steps):
        t = time.perf_counter()
        rep = sim.step(spec.dt)
        ms.append(1e3 * (time.perf_counter() - t))
        sweeps.append(rep.sweeps)
    sim.load_state_dict(state)
    sim.settings.momentum = default_momentum
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    return {"sweeps": sweeps, "step_ms": ms, "sweeps_median": statistics.median(sweeps),
            "step_ms_median": statistics.median(ms)}


def height_scaling(ns, steps: int = 6) -> dict:
    """Warm sweeps on the static beds of benchmarks/solver.py (its cache), with the default
    solver and with plain NLGS (momentum 0)."""
    from solver import box_scene

    heights, sweeps, plain = [], [], []
    for n in ns:
        path = CACHE / f"bed2_N{n}_seed1.npz"
        if not path.exists():
            log(f"  no {path.name}: run `python benchmarks/solver.py --n {n}` first; skipped")
            continue
        for beta, out in ((None, sweeps), (0.0, plain)):
            with np.load(path) as d:
                settings = SolverSettings(max_sweeps=10000)
                if beta is not None:
                    settings.momentum = beta
                sim = Simulation(box_scene(d["positions"], d["radii"]), settings)
                sim.v[:], sim.w[:] = d["velocities"], d["angular_velocities"]
            for _ in range(3):
                sim.step(1e-3)
            out.append(statistics.median(sim.step(1e-3).sweeps for _ in range(steps)))
        heights.append(float(sim.x[:, 2].max()))
        log(f"  static bed N = {n}: height {heights[-1]:.1f} d, warm sweeps {sweeps[-1]} "
            f"(plain NLGS {plain[-1]})")

    def exponent(s):
        return float(np.polyfit(np.log(heights), np.log(s), 1)[0]) if len(heights) > 1 else math.nan

    return {"bed_heights": heights, "warm_sweeps": sweeps, "exponent": exponent(sweeps),
            "warm_sweeps_plain_nlgs": plain, "exponent_plain_nlgs": exponent(plain)}


def plot(results: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    ns = [k for k in results["cells"]]
    fig, axes = plt.subplots(1, 2 * len(ns) + 1, figsize=(3.3 * (2 * len(ns) + 1), 3.0),
                             constrained_layout=True)
    for c, n in enumerate(ns):
        var = results["cells"][n]["variants"]
        for key, r in var.items():
            ls = "-" if key.endswith("warm") else ":"
            x = np.array(r["history_sweeps"])
            axes[2 * c].loglog(x, r["history"], ls, label=key)
            axes[2 * c + 1].loglog(x * r["ms_per_sweep"], r["history"], ls, label=key)
        for ax, xl in ((axes[2 * c], "sweeps"), (axes[2 * c + 1], "wall ms (1 core)")):
            ax.axhline(TOL, color="0.5", lw=0.7)
            ax.set_xlabel(xl)
            ax.set_ylabel("Quad measure")
            ax.set_title(f"sheared cell, N = {n}", fontsize=8)
        axes[2 * c].legend(fontsize=5)
    hs = results["height_scaling"]
    ax = axes[-1]
    ax.loglog(hs["bed_heights"], hs["warm_sweeps"], "o-",
              label=f"static beds, exponent {hs['exponent']:.2f}")
    ax.loglog(hs["bed_heights"], hs["warm_sweeps_plain_nlgs"], "o:",
              label=f"static beds, plain NLGS, exponent {hs['exponent_plain_nlgs']:.2f}")
    cells = results["cells"]
    for key, ls, lab in (("sweeps_per_step_median", "s--", "sheared cells"),
                         ("sweeps_per_step_median_plain_nlgs", "s:", "sheared cells, plain NLGS (cap 1000)")):
        ax.loglog([cells[n]["bed_height"] for n in ns], [cells[n][key] for n in ns], ls, label=lab)
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set_xlabel("bed height (d)")
    ax.set_ylabel("warm sweeps per step")
    ax.legend(fontsize=6)
    fig.savefig(path, dpi=130)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, nargs="+", default=[2000, 10000])
    ap.add_argument("--shear-steps", type=int, default=200)
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--cap", type=int, default=3000, help="sweep cap of the frozen-step study")
    ap.add_argument("--beds", type=int, nargs="*", default=[500, 1000, 2000, 4000])
    ap.add_argument("--lammps-steps", type=int, default=1000)
    ap.add_argument("--plot", default=str(Path(__file__).parent / "convergence.png"))
    args = ap.parse_args(argv)

    results = {"benchmark": "convergence", "tol": TOL, "threads_available": numba.config.NUMBA_NUM_THREADS,
               "cells": {}}
    lammps_ok = False
    try:
        import lammps_cell

        lammps_ok = lammps_cell.available()
    except ImportError:
        pass
    for n in args.n:
        log(f"N = {n}")
        sim, spec, packing = sheared(n, args.shear_steps)
        cell = {"n_grains": n, "bed_height": float(sim.x[:, 2].max()), "dt": spec.dt}
        cell["variants"] = frozen_step_study(sim, spec, args.cap)
        serial = production(sim, spec, args.steps, 1, 1)
        one = production(sim, spec, args.steps, 1, 2)
        two = production(sim, spec, args.steps, min(2, numba.config.NUMBA_NUM_THREADS), 2)
        plain = production(sim, spec, args.steps, min(2, numba.config.NUMBA_NUM_THREADS), 2, momentum=0.0)
        cell.update({
            "threads": min(2, numba.config.NUMBA_NUM_THREADS),
            "n_contacts": int(sim.cs.n),
            "sweeps_per_step_median": two["sweeps_median"],
            "step_ms_median": two["step_ms_median"],
            "seconds_per_time_unit": two["step_ms_median"] * 1e-3 / spec.dt,
            "step_ms_median_1thread": one["step_ms_median"],
            "step_ms_median_serial_order": serial["step_ms_median"],
            "sweeps_per_step_median_serial_order": serial["sweeps_median"],
            "parallel_speedup": one["step_ms_median"] / two["step_ms_median"],
            "ms_per_sweep_1thread": statistics.median(
                m / s for m, s in zip(one["step_ms"], one["sweeps"], strict=True)),
            "ms_per_sweep_2threads": statistics.median(
                m / s for m, s in zip(two["step_ms"], two["sweeps"], strict=True)),
            "slab_extra_sweeps": sum(one["sweeps"]) / max(sum(serial["sweeps"]), 1) - 1.0,
            "momentum": sim.settings.momentum,
            "sweeps_per_step_median_plain_nlgs": plain["sweeps_median"],
            "step_ms_median_plain_nlgs": plain["step_ms_median"],
            "capped_steps_plain_nlgs": sum(s >= sim.settings.max_sweeps for s in plain["sweeps"]),
            "capped_steps": sum(s >= sim.settings.max_sweeps for s in two["sweeps"]),
        })
        cell["sweep_speedup"] = cell["ms_per_sweep_1thread"] / cell["ms_per_sweep_2threads"]
        if lammps_ok:
            cell.update(lammps_cell.seconds_per_time_unit(packing, steps=args.lammps_steps))
            cell["speedup_vs_lammps"] = cell["lammps_seconds_per_time_unit"] / cell["seconds_per_time_unit"]
        else:
            cell["lammps_seconds_per_time_unit"] = None
        log(f"  production: {json.dumps({k: v for k, v in cell.items() if k != 'variants'})}")
        results["cells"][str(n)] = cell
    results["height_scaling"] = height_scaling(args.beds)
    plot(results, Path(args.plot))
    big = results["cells"][str(max(args.n))]
    summary = {k: big[k] for k in ("n_grains", "threads", "sweeps_per_step_median", "step_ms_median",
                                   "seconds_per_time_unit", "lammps_seconds_per_time_unit",
                                   "parallel_speedup", "sweep_speedup", "slab_extra_sweeps", "momentum",
                                   "sweeps_per_step_median_plain_nlgs", "step_ms_median_plain_nlgs",
                                   "capped_steps", "capped_steps_plain_nlgs")}
    summary["speedup_vs_lammps"] = big.get("speedup_vs_lammps")
    summary["height_exponent_static_beds"] = results["height_scaling"]["exponent"]
    summary["height_exponent_static_beds_plain_nlgs"] = results["height_scaling"]["exponent_plain_nlgs"]
    summary["winner_ms_to_tol_warm"] = min(
        ((k, v["ms_to_tol"]) for k, v in big["variants"].items() if k.endswith("warm") and v["ms_to_tol"]),
        key=lambda kv: kv[1], default=(None, None))[0]
    (Path(__file__).parent / ".cache").mkdir(exist_ok=True)
    (Path(__file__).parent / ".cache" / "convergence_full.json").write_text(json.dumps(results))
    print(json.dumps({**summary, "cells": {n: {k: v for k, v in c.items() if k != "variants"}
                                           for n, c in results["cells"].items()},
                      "variants": {n: {k: {kk: vv for kk, vv in v.items() if not kk.startswith("history")}
                                       for k, v in c["variants"].items()}
                                   for n, c in results["cells"].items()}}))


if __name__ == "__main__":
    main()
