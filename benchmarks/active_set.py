"""How much of a sweep an active-set schedule could skip: the share of contacts whose impulse
no longer changes, measured sweep by sweep in production steps of the sheared cell.

The solve of each step is run one sweep at a time (the same kernels as momentum.solve_momentum,
serial, heavy ball and restart included), and after every plain sweep each contact's change
|dP_k| is compared with tol times a scale: its own |P_k| ("own"), or the rms |P| of all
contacts ("rms"). Reported per step:

- ``quiet_share``: the share of contact-sweeps below that threshold;
- ``skippable_share``: the share of contact-sweeps after a contact's last change above it,
  the work an ideal active set (which knew when each contact had settled) would skip, an upper
  bound on the saving of a residual-driven schedule with the same global stopping test.

    python benchmarks/active_set.py --state STATE.nc [--steps 10] [--tol 1e-3] [--dps 5e-3]

The state is a packing file of a sheared cell (simulate --final-state). Last line: one JSON object.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np


def instrumented_solve(records, tol_scale):
    """A drop-in for momentum.solve_momentum (serial) that records every sweep's changes."""
    from wallfriction.engine.momentum import _extrapolate
    from wallfriction.engine.nlgs import _stop, quad_measure, sweep_serial

    def solve(n_gg, n_static, n, ci, cj, normal, bias, wn, wt, inv_wn, inv_wt, mu, P, v, w, radius,
              inv_m, rot, static_v, wall_v, wall_invm, frame, W, Winv, rotation, tol, max_sweeps,
              history, bounds, n_dom, omega, beta):
        P_prev, v_prev, w_prev, wall_prev = P[:n].copy(), v.copy(), w.copy(), wall_v.copy()
        last, sweeps, quad = np.inf, 0, 0.0
        quiet_own, quiet_rms = [], []
        while sweeps < max_sweeps:
            before = P[:n].copy()
            sum_dv, sum_wp = sweep_serial(n_gg, n_static, n, ci, cj, normal, bias, wn, wt, inv_wn, inv_wt,
                                          mu, P, v, w, radius, inv_m, rot, static_v, wall_v, wall_invm,
                                          frame, W, Winv, rotation, omega)
            dP = np.linalg.norm(P[:n] - before, axis=1)
            size = np.linalg.norm(P[:n], axis=1)
            rms = np.sqrt(np.mean(size**2)) if n else 0.0
            quiet_own.append(dP <= tol_scale * size)
            quiet_rms.append(dP <= tol_scale * rms)
            sweeps += 1
            quad = quad_measure(sum_dv, sum_wp, n)
            if _stop(history, sweeps, quad, tol) or sweeps == max_sweeps:
                break
            _extrapolate(quad <= last, beta, P, P_prev, n, v, v_prev, w, w_prev, rotation, wall_v, wall_prev)
            last = quad
        records.append({"own": np.array(quiet_own), "rms": np.array(quiet_rms)})
        return sweeps, quad

    return solve


def shares(quiet: np.ndarray) -> dict:
    """quiet: (sweeps, contacts) booleans."""
    s, n = quiet.shape
    active = ~quiet
    # index of the last sweep in which each contact changed (-1: never)
    last = np.where(active.any(0), s - 1 - np.argmax(active[::-1], axis=0), -1)
    skippable = (s - 1 - last).sum() / (s * n) if n else 0.0
    return {"quiet_share": float(quiet.mean()), "skippable_share": float(skippable)}


def main(argv=None):
    import numba

    from wallfriction.engine import momentum
    from wallfriction.io.packing import read_packing
    from wallfriction.simulate import CaseSpec, build_case

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--state", required=True)
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--warm", type=int, default=20, help="untimed steps first (warm start)")
    ap.add_argument("--tol", type=float, default=1e-3)
    ap.add_argument("--dps", type=float, default=5e-3, help="displacement per step")
    ap.add_argument("--V", type=float, default=1.0)
    ap.add_argument("--mu-pw", type=float, default=0.3)
    args = ap.parse_args(argv)
    numba.set_num_threads(1)
    spec = CaseSpec(case="active_set", V=args.V, M=0.2, mu_pw=args.mu_pw, tol=args.tol,
                    displacement_per_step=args.dps, dt_max=args.dps / args.V, slabs=1)
    sim = build_case(spec, read_packing(args.state))
    sim.settings.adaptive_threads = False
    for _ in range(args.warm):
        sim.step(spec.dt)
    records = []
    momentum.solve_momentum = instrumented_solve(records, args.tol)
    rows = []
    for k in range(args.steps):
        rep = sim.step(spec.dt)
        r = records[-1]
        row = {"step": k, "sweeps": rep.sweeps, "contacts": int(r["own"].shape[1]),
               **{f"{name}_{key}": v for name in ("own", "rms") for key, v in shares(r[name]).items()}}
        rows.append(row)
        print(json.dumps(row), file=sys.stderr, flush=True)
    out = {"state": args.state, "tol": args.tol, "displacement_per_step": args.dps, "steps": args.steps,
           **{k: float(np.median([r[k] for r in rows])) for k in rows[0] if k != "step"}}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
