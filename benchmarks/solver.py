"""NLGS throughput, step cost and warm-start gain on a dense bed in the shear-cell box.

The box is the paper's: 20 d x 10 d, periodic in x, flat frictional sidewalls (planes at
y = 0 and y = 10, mu_pw = 0.3), a bumpy floor (a disordered layer of glued spheres of diameter
d), grains of diameters uniform on [0.9, 1.1] d, mu = 0.5. The packing is made by deposition
under gravity with the engine itself, then settled at the measurement's own step and
tolerance, and cached in benchmarks/.cache (delete it to redo; about 15 minutes for 10,000).

Measured at h = 1e-3 sqrt(d/g), tol = 1.666e-4:
- ``sweep_updates_per_s``: contact updates per second inside NLGS sweeps (fixed sweep count);
- ``step_ms_median`` and ``sweeps_per_step_median`` over warm-started steps;
- ``sweeps_per_step_cold``: the same steps solved from zero impulses;
- ``sweep_updates_per_s_frictionless``: the same contacts with every friction set to zero, where
  the solver skips tangential work and angular velocities (a feature the scene does not use).

Usage: python benchmarks/solver.py [--n 10000] [--steps 20] [--seed 1]
The last line printed is one JSON object.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numba
import numpy as np

from wallfriction.engine import Grains, Plane, RigidWall, Scene, Simulation, SolverSettings
from wallfriction.scenes.builders import sphere_layer
from wallfriction.scenes.shear_cell import initial_grains

LX, LY = 20.0, 10.0
CACHE = Path(__file__).parent / ".cache"


def box_scene(pos, radii, mu=0.5, mu_pw=0.3, seed=1):
    floor_pos, floor_r = sphere_layer([0, 0, 0.5], [LX, LY], 1.0, kind="random", seed=seed,
                                      periodic=(LX, 0.0))
    floor_pos[:, 1] = np.clip(floor_pos[:, 1], 0.0, LY)
    floor = RigidWall("bottom", floor_pos, floor_r, mu)
    planes = [Plane([0, 0, 0], [0, 1, 0], mu_pw, "sidewall_y0"),
              Plane([0, LY, 0], [0, -1, 0], mu_pw, "sidewall_y1")]
    return Scene(Grains(pos, radii), periodic={"x": LX}, planes=planes, walls=[floor],
                 grain_friction=mu)


def deposit(n, seed, log, settle_steps=600, settle_dt=4e-3):
    """Loose lattice above the floor, let it fall, then settle; returns the grains' state.

    Two cached stages: a coarse, fast deposition (bed_coarse_*.npz), then ``settle_steps``
    steps of ``settle_dt`` at the benchmark's tolerance and 20 at its time step (bed_*.npz).
    Beds of frictional spheres without rolling resistance come to rest slowly: a 600-grain bed
    still had 4e-4 m g d of kinetic energy per grain after 10 time units, whatever the tolerance
    (1.666e-4 or 1e-6) or theta (0.5 or 1), so the measured bed is not static (its kinetic
    energy is in the JSON), and warm starts pay less than they would on a bed at rest.
    """
    path = CACHE / f"bed2_N{n}_seed{seed}.npz"
    if path.exists():
        data = np.load(path)
        return data["positions"], data["radii"], data["velocities"], data["angular_velocities"]
    coarse = CACHE / f"bed2_coarse_N{n}_seed{seed}.npz"
    CACHE.mkdir(exist_ok=True)
    if coarse.exists():
        data = np.load(coarse)
        pos, radii = data["positions"], data["radii"]
    else:
        pos, radii = _coarse_deposit(n, seed, log)
        np.savez(coarse, positions=pos, radii=radii)
    sim = Simulation(box_scene(pos, radii, seed=seed), SolverSettings(tol=1.666e-4, max_sweeps=3000))
    t0 = time.perf_counter()
    for step in range(settle_steps + 20):
        rep = sim.step(settle_dt if step < settle_steps else 1e-3)
        if step % 25 == 0:
            log(f"settle step {step} sweeps = {rep.sweeps} ke/grain = {sim.kinetic_energy() / n:.2e} "
                f"({time.perf_counter() - t0:.0f} s)")
    np.savez(path, positions=sim.x, radii=sim.radius, velocities=sim.v, angular_velocities=sim.w)
    return sim.x.copy(), sim.radius.copy(), sim.v.copy(), sim.w.copy()


def _coarse_deposit(n, seed, log):
    grains = initial_grains(n, seed)  # the shear cell's loose start, layers shifted in x
    pos, radii = grains.positions, grains.radii
    # theta = 1 so that landing grains stop at contact instead of overlapping by
    # (1 - theta) h v; a loose tolerance and cap, since only the final packing matters.
    sim = Simulation(box_scene(pos, radii, seed=seed),
                     SolverSettings(tol=1e-3, max_sweeps=60, theta=1.0))
    h = 1e-2
    t0 = time.perf_counter()
    step = 0
    while True:
        rep = sim.step(h)
        step += 1
        ke = sim.kinetic_energy() / n
        if step % 100 == 0:
            log(f"deposit step {step} t = {sim.time:.1f} ke/grain = {ke:.2e} sweeps = {rep.sweeps} "
                f"contacts = {rep.n_contacts} top = {sim.x[:, 2].max():.1f} "
                f"({time.perf_counter() - t0:.0f} s)")
        if (sim.time > 10.0 and ke < 1e-3) or sim.time > 25.0:
            return sim.x.copy(), sim.radius.copy()


def sweep_rate(sim, h, n_sweeps=40, repeats=3):
    """Contact updates per second in plain sweeps on the prepared contact set."""
    rates = []
    for _ in range(repeats):
        v, w, wall_v = sim.v.copy(), sim.w.copy(), sim.wall_v.copy()
        P = sim.cs.impulse.copy()
        t = time.perf_counter()
        sim.solve(tol=0.0, max_sweeps=n_sweeps)
        dt = time.perf_counter() - t
        rates.append(sim.cs.n * n_sweeps / dt)
        sim.v[:], sim.w[:], sim.wall_v[:] = v, w, wall_v
        sim.cs.impulse[:] = P
    return statistics.median(rates)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=10000)
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--cold-cap", type=int, default=10000)
    ap.add_argument("--settle-steps", type=int, default=600,
                    help="settling steps of 4e-3 after the coarse deposition (cached)")
    args = ap.parse_args(argv)

    def log(msg):
        print(msg, file=sys.stderr, flush=True)

    pos, radii, vel, omega = deposit(args.n, args.seed, log, settle_steps=args.settle_steps)
    h = 1e-3
    settings = SolverSettings(tol=1.666e-4, max_sweeps=args.cold_cap)
    sim = Simulation(box_scene(pos, radii, seed=args.seed), settings)
    sim.v[:], sim.w[:] = vel, omega
    for _ in range(5):  # warm up: compile, fill the warm-start impulses
        sim.step(h)

    warm_sweeps, step_ms, stage = [], [], {}
    for _ in range(args.steps):
        t = time.perf_counter()
        rep = sim.step(h)
        step_ms.append(1e3 * (time.perf_counter() - t))
        warm_sweeps.append(rep.sweeps)
        for k, s in rep.seconds.items():
            stage.setdefault(k, []).append(1e3 * s)
    ctx = sim.prepare(h)
    rate = sweep_rate(sim, h)
    sweeps, quad = sim.solve(settings.tol, settings.max_sweeps)
    sim.finish(ctx, sweeps, quad)

    cold_sweeps, cold_capped = [], 0
    for _ in range(max(3, args.steps // 4)):
        rep = sim.step(h, cold=True)
        cold_sweeps.append(rep.sweeps)
        cold_capped += not rep.converged
        sim.step(h)  # back to a warm state between cold samples

    frictionless = Simulation(box_scene(sim.x.copy(), radii, mu=0.0, mu_pw=0.0, seed=args.seed),
                              settings)
    frictionless.step(h)
    frictionless.prepare(h)
    rate_frictionless = sweep_rate(frictionless, h)

    result = {
        "benchmark": "solver",
        "settle_steps": args.settle_steps,
        "kinetic_energy_per_grain": sim.kinetic_energy() / args.n,
        "n_grains": int(args.n),
        "n_contacts": int(rep.n_contacts),
        "n_loaded_contacts": int(rep.n_loaded),
        "bed_height": float(sim.x[:, 2].max()),
        # the default solver: slabs swept on numba's threads, one or all of them per solve as
        # the adaptive choice finds faster (its pick varies between runs: for comparisons of
        # sweep speed at a fixed mode, benchmarks/sweep_rate.py)
        "slabs": int(settings.slabs),
        "adaptive_threads": bool(settings.adaptive_threads),
        "numba_threads_available": int(numba.get_num_threads()),
        "dt": h,
        "tol": settings.tol,
        "sweep_updates_per_s": rate,
        "sweep_updates_per_s_frictionless": rate_frictionless,
        "step_ms_median": statistics.median(step_ms),
        "stage_ms_median": {k: statistics.median(v) for k, v in stage.items()},
        "sweeps_per_step_median": statistics.median(warm_sweeps),
        "sweeps_per_step_cold": statistics.median(cold_sweeps),
        "cold_steps_hitting_cap": int(cold_capped),
        "cold_cap": args.cold_cap,
        "warm_start_gain": statistics.median(cold_sweeps) / max(statistics.median(warm_sweeps), 1),
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
