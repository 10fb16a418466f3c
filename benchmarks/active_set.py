"""The active-set schedule (SolverSettings.active_every, engine/solver.py) against the default
solve, from one sheared state of the paper's cell.

1. **One frozen step**, prepared once and solved from the same start by each schedule to tol:
   sweeps, CPU time, and the velocity error at tol, rms over the grains, against the same step
   solved to Quad 1e-7 by the default schedule.
2. **Production**: ``--steps`` steps from the same state with each schedule: median sweeps and
   CPU seconds per step, and the CPU seconds per d of bottom-wall displacement. With
   ``--rounds R``, only this, R rounds of every setting in turn (the machine's drift falls on
   all of them).
3. **Anatomy** (``--anatomy``, only this): on one prepared step, the share of contacts the
   schedule keeps active after each momentum sweep at several ``active_scale`` values, and
   the median time of a full sweep, of a partial sweep over the compact list the real mask
   gives after 20 sweeps, of the momentum push and of the list's rebuild: what bounds the
   schedule's gain.

The state: a simulate checkpoint (``--checkpoint``, with the case's packing ``--packing``) or a
packing file of a sheared state (``--state``). One thread, slabs 1 unless ``--slabs``.

    python benchmarks/active_set.py --checkpoint CKPT.npz --packing PACK.nc [--every 2 4 8]

The last line printed is one JSON object.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

import numba
import numpy as np


def build(args, every):
    from wallfriction.io.packing import read_packing
    from wallfriction.simulate import CaseSpec, build_case

    spec = CaseSpec(case="active_set", V=args.V, M=args.M, mu_pw=args.mu_pw, tol=args.tol,
                    displacement_per_step=args.dps, dt_max=args.dps / args.V, slabs=args.slabs)
    packing = read_packing(args.state or args.packing)
    sim = build_case(spec, packing)
    sim.settings.adaptive_threads = False
    sim.settings.active_every = every
    sim.settings.active_scale = args.scale
    if args.checkpoint:
        with np.load(args.checkpoint) as d:
            sim.load_state_dict({k[6:]: d[k] for k in d.files if k.startswith("state_")})
    return sim, spec


def frozen_step(args, every, tight_v=None):
    sim, spec = build(args, every)
    sim.prepare(spec.dt)
    history = np.zeros(args.cap)
    t = time.process_time()
    sweeps, quad = sim.solve(args.tol if tight_v is not None else 1e-7, args.cap, history)
    cpu = time.process_time() - t
    out = {"sweeps": int(sweeps), "quad": float(quad), "cpu_ms": 1e3 * cpu, "contacts": int(sim.cs.n)}
    if tight_v is not None:
        out["velocity_error_rms"] = float(np.sqrt(((sim.v - tight_v) ** 2).sum(1).mean()))
    return out, sim.v.copy()


def anatomy(args) -> dict:
    from wallfriction.engine import momentum, nlgs, solver
    from wallfriction.engine.kinds import N_KINDS
    from wallfriction.engine.state import Activity

    sim, spec = build(args, 0)
    for _ in range(3):
        sim.step(spec.dt)
    sim.prepare(spec.dt)
    C, B = sim.cs.contacts(), sim.bodies()
    n = C.n
    start = C.P[:n].copy(), B.v.copy(), B.w.copy()

    def reset():
        C.P[:n], B.v[:], B.w[:] = start

    idx, bounds = np.empty(n, np.int64), np.zeros((N_KINDS, 3), np.int64)

    def momentum_sweeps(scale, count):
        """``count`` momentum sweeps from the start, each marking its contacts at ``scale``;
        the active share after each, and the last mask."""
        reset()
        mask, prev, last, thr2, shares = np.ones(n, np.uint8), momentum.new_state(C, B, True), np.inf, 0.0, []
        for _ in range(count):
            dv, wp = nlgs.sweep_serial(C, B, Activity(mask, thr2, True, idx, bounds))
            thr2 = (scale * args.tol) ** 2 * wp / n
            shares.append(float(mask.mean()))
            quad = nlgs.quad_measure(dv, wp, n)
            if quad < args.tol:
                break
            momentum.extrapolate(quad <= last, args.momentum, C, B, prev)
            last = quad
        return shares, mask

    def median_ms(f, repeat=30):
        times = []
        for _ in range(repeat):
            t = time.perf_counter()
            f()
            times.append(time.perf_counter() - t)
        return 1e3 * statistics.median(times)

    out = {"contacts": int(n), "active_share": {}}
    for scale in (0.2, 0.5, 1.0):
        shares, _ = momentum_sweeps(scale, args.cap)
        out["active_share"][str(scale)] = {"sweeps": len(shares), **{
            f"after_{s}": round(shares[min(s, len(shares)) - 1], 3) for s in (1, 10, 20, 40)},
            "last": round(shares[-1], 3)}
    _, mask = momentum_sweeps(args.scale, 20)
    act = Activity(mask.copy(), -1.0, False, idx, bounds)  # threshold < 0: the list stays as built
    nlgs.compact(act, C.start, solver.NO_SLABS, 1)
    prev = momentum.new_state(C, B, True)
    out["ms"] = {"full_sweep": median_ms(lambda: nlgs.sweep_serial(C, B, None)),
                 "partial_sweep": median_ms(lambda: nlgs.sweep_serial(C, B, act)),
                 "partial_share": float(mask.mean()),
                 "momentum_push": median_ms(lambda: momentum.extrapolate(True, 0.0, C, B, prev)),
                 "rebuild_list": median_ms(lambda: nlgs.compact(act, C.start, solver.NO_SLABS, 1))}
    return out


def production(args, every):
    sim, spec = build(args, every)
    sim.step(spec.dt)  # compile
    sweeps, cpu = [], []
    for _ in range(args.steps):
        t = time.process_time()
        rep = sim.step(spec.dt)
        cpu.append(time.process_time() - t)
        sweeps.append(rep.sweeps)
    return {"sweeps_median": statistics.median(sweeps), "cpu_s_per_step_median": statistics.median(cpu),
            "cpu_s_per_d": sum(cpu) / (args.steps * spec.dt * spec.V)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--checkpoint")
    ap.add_argument("--packing")
    ap.add_argument("--state")
    ap.add_argument("--V", type=float, default=1.0)
    ap.add_argument("--M", type=float, default=0.2)
    ap.add_argument("--mu-pw", type=float, default=0.3)
    ap.add_argument("--tol", type=float, default=1e-3)
    ap.add_argument("--dps", type=float, default=5e-3)
    ap.add_argument("--slabs", type=int, default=1)
    ap.add_argument("--cap", type=int, default=3000)
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--every", type=int, nargs="+", default=[2, 3, 4, 6])
    ap.add_argument("--scale", type=float, default=0.2, help="SolverSettings.active_scale")
    ap.add_argument("--momentum", type=float, default=0.9, help="the anatomy's momentum (config.yaml's)")
    ap.add_argument("--anatomy", action="store_true", help="only the anatomy of one step (see above)")
    ap.add_argument("--rounds", type=int, default=0,
                    help="production only: this many rounds of every setting, alternating (no frozen step)")
    args = ap.parse_args(argv)
    if not (args.state or (args.checkpoint and args.packing)):
        ap.error("give --state, or --checkpoint and --packing")
    numba.set_num_threads(1)
    log = lambda s: print(s, file=sys.stderr, flush=True)  # noqa: E731
    if args.anatomy:
        print(json.dumps({"tol": args.tol, "dps": args.dps, "V": args.V, "active_scale": args.scale,
                          "anatomy": anatomy(args)}))
        return
    if args.rounds:
        runs = {}
        for r in range(args.rounds):
            for every in [0, *args.every]:
                name = "default" if every == 0 else f"active_every_{every}"
                p = production(args, every)
                runs.setdefault(name, []).append(p)
                log(f"round {r + 1} {name}: {json.dumps(p)}")
        print(json.dumps({"tol": args.tol, "dps": args.dps, "V": args.V, "steps": args.steps,
                          "active_scale": args.scale, "production_rounds": runs,
                          "cpu_s_per_d_median": {k: statistics.median(p["cpu_s_per_d"] for p in v)
                                                 for k, v in runs.items()}}))
        return
    _, tight_v = frozen_step(args, 0)
    out = {"tol": args.tol, "dps": args.dps, "V": args.V, "steps": args.steps, "active_scale": args.scale,
           "frozen": {}, "production": {}}
    # the default first and again last: a drift of the machine shows as a difference of the two
    for k, every in enumerate([0, *args.every, 0]):
        name = ("default" if k == 0 else "default_again") if every == 0 else f"active_every_{every}"
        out["frozen"][name], _ = frozen_step(args, every, tight_v)
        log(f"frozen {name}: {json.dumps(out['frozen'][name])}")
        out["production"][name] = production(args, every)
        log(f"production {name}: {json.dumps(out['production'][name])}")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
