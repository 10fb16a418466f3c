"""The position projection (SolverSettings.projection_slop, engine/projection.py) against the
plain scheme, from one sheared state of the paper's cell.

From the same state, ``--steps`` production steps with each slop (0: the plain scheme), in
``--rounds`` alternating rounds: CPU seconds per d of bottom-wall displacement, median NLGS
sweeps, the projection's sweeps (first step, median, median over the last quarter of the
steps) and its share of the steps' time; the stored
overlap strain (reduce/overlaps.py: sum of overlap times branch over the bed's volume) at
the start and at the end; and the top wall's rise. A state that holds overlaps (a long slow
shear-in) is pushed apart in the first steps, as LAMMPS's soft contacts pushed it apart at
once (docs/studies/accuracy_paper.md, "Slow shear in its steady state, against LAMMPS").

    python benchmarks/projection.py --state STATE.nc --V 0.1 --dt 1e-2 [--slops 0 1e-4] [--steps 100]
        [--projection-sweeps 50] [--projection-tol 0.1]

One thread, slabs 1 unless ``--slabs``. The last line printed is one JSON object.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

import numba


def bed_strain(sim, ly):
    from wallfriction.reduce.overlaps import grain_gaps, stored_strain

    height = float(sim.x[:, 2].max() - sim.x[:, 2].min()) + 2.0 * float(sim.radius.mean())
    return stored_strain(grain_gaps(sim.x, sim.radius, float(sim.box[0])), float(sim.box[0]) * ly * height)


def run(args, slop, packing):
    from wallfriction.simulate import CaseSpec, build_case

    spec = CaseSpec(case="projection", V=args.V, M=args.M, mu_pw=args.mu_pw, tol=args.tol,
                    displacement_per_step=args.dt * args.V, dt_max=args.dt, slabs=args.slabs)
    sim = build_case(spec, packing)
    sim.settings.adaptive_threads = False
    sim.settings.projection_slop = slop
    sim.settings.projection_sweeps = args.projection_sweeps
    sim.settings.projection_tol = args.projection_tol
    ly = float(packing["box_ly"])
    top = sim.wall_names.index("top")
    strain0, z0 = bed_strain(sim, ly), float(sim.wall_disp[top, 2])
    sweeps, proj, cpu, proj_s, wall = [], [], [], [], []
    for _ in range(args.steps):
        t, w = time.process_time(), time.perf_counter()
        rep = sim.step(spec.dt)
        cpu.append(time.process_time() - t)
        wall.append(time.perf_counter() - w)
        sweeps.append(rep.sweeps)
        proj.append(rep.projection_sweeps)
        proj_s.append(rep.seconds["project"])
    q = max(1, args.steps // 4)
    return {"cpu_s_per_d": sum(cpu) / (args.steps * spec.dt * spec.V),
            "sweeps_median": statistics.median(sweeps),
            "projection_sweeps_first": proj[0], "projection_sweeps_median": statistics.median(proj),
            "projection_share_of_step_time": sum(proj_s) / max(sum(wall), 1e-12),
            # the last quarter of the steps: after a state's store is pushed out
            "cpu_s_per_d_last_quarter": sum(cpu[-q:]) / (q * spec.dt * spec.V),
            "projection_sweeps_median_last_quarter": statistics.median(proj[-q:]),
            "strain_start": strain0, "strain_end": bed_strain(sim, ly),
            "top_wall_rise": float(sim.wall_disp[top, 2]) - z0}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--state", required=True)
    ap.add_argument("--V", type=float, default=0.1)
    ap.add_argument("--M", type=float, default=0.2)
    ap.add_argument("--mu-pw", type=float, default=0.3)
    ap.add_argument("--tol", type=float, default=1e-3)
    ap.add_argument("--dt", type=float, default=1e-2)
    ap.add_argument("--slabs", type=int, default=1)
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--slops", type=float, nargs="+", default=[0.0, 1e-4])
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--projection-sweeps", type=int, default=50, help="SolverSettings.projection_sweeps")
    ap.add_argument("--projection-tol", type=float, default=0.1, help="SolverSettings.projection_tol")
    args = ap.parse_args(argv)
    from wallfriction.io.packing import read_packing

    numba.set_num_threads(1)
    packing = read_packing(args.state)
    runs = {}
    for r in range(args.rounds):
        for slop in args.slops:
            name = f"slop_{slop:g}"
            p = run(args, slop, packing)
            runs.setdefault(name, []).append(p)
            print(f"round {r + 1} {name}: {json.dumps(p)}", file=sys.stderr, flush=True)
    print(json.dumps({"V": args.V, "dt": args.dt, "tol": args.tol, "steps": args.steps,
                      "projection_sweeps": args.projection_sweeps,
                      "projection_tol": args.projection_tol, "runs": runs,
                      "cpu_s_per_d_median": {k: statistics.median(p["cpu_s_per_d"] for p in v)
                                             for k, v in runs.items()}}))


if __name__ == "__main__":
    main()
