"""Where the Quad measure stops falling: the plateau of a long solve of one sheared step.

On the frozen step of benchmarks/convergence.py (its cache of the sheared cell), each solver
(plain NLGS, and momentum 0.9) runs --sweeps sweeps towards Quad 1e-12, then:
- the median and smallest Quad over the second half (the plateau);
- which contacts carry the Quad numerator: share held by the top 1 %, their status (open /
  sticking / sliding), their height, and how many grains they touch;
- whether their impulse changes repeat: the correlation of dP between consecutive sweeps;
- how much of a plateau sweep's impulse change moves the contacts' velocities: |du| over
  |W_kk dP| (1: every change moves its contact as a lone contact would; 0: self-equilibrated);
- the velocity error at tol 1.666e-4 against the end state, and its concentration in grains
  and in 1 d layer means.

Usage: python benchmarks/plateau.py [--n 10000] [--sweeps 3000]
The last line printed is one JSON object.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

from convergence import NO_SLABS, TOL, _solver_args, log, sheared  # noqa: E402
from wallfriction.engine import kinds, nlgs, solver  # noqa: E402


def contact_velocities(sim):
    """Relative velocities at the contacts (global components), as the sweeps compute them."""
    C, B = _solver_args(sim)
    out = np.zeros((sim.cs.n, 3))
    for q, velocity in enumerate(kinds.VELOCITY):
        for k in range(C.start[q], C.start[q + 1]):
            out[k] = velocity(k, C, B)
    return out


def solve(sim, beta, tol, cap, history):
    return solver.solve(*_solver_args(sim), solver.schedule(tol, cap, momentum=beta), NO_SLABS, history)


def study(sim, spec, beta, sweeps):
    state = sim.state_dict()
    sim.settings.slabs = 1
    sim.prepare(spec.dt)
    cs = sim.cs
    n = cs.n
    start = (sim.v.copy(), sim.w.copy(), sim.wall_v.copy(), cs.impulse.copy())
    solve(sim, beta, TOL, sweeps, np.zeros(0))
    v_tol = sim.v.copy()
    sim.v[:], sim.w[:], sim.wall_v[:], cs.impulse[:] = start
    history = np.zeros(sweeps)
    solve(sim, beta, 1e-12, sweeps, history)
    tail = history[sweeps // 2:]
    # one more plain sweep: who changes, and by how much do the contact velocities move
    a = _solver_args(sim)
    P0, u0 = cs.impulse[:n].copy(), contact_velocities(sim)
    nlgs.sweep_serial(*a, None)
    dP, du = cs.impulse[:n] - P0, contact_velocities(sim) - u0
    nrm = cs.normal[:n]
    dn = (dP * nrm).sum(1)
    contrib = cs.wn[:n] ** 2 * dn ** 2 + cs.wt[:n] ** 2 * ((dP ** 2).sum(1) - dn ** 2)
    top = np.argsort(-contrib)[: max(1, n // 100)]
    P = cs.impulse[:n]
    pn = (P * nrm).sum(1)
    pt = np.sqrt(np.maximum((P ** 2).sum(1) - pn ** 2, 0.0))
    status = np.where(pn <= 0.0, "open", np.where(pt >= cs.mu[:n] * pn * (1 - 1e-9), "sliding", "sticking"))
    changes = [dP[top]]
    for _ in range(4):
        before = cs.impulse[:n].copy()
        nlgs.sweep_serial(*a, None)
        changes.append((cs.impulse[:n] - before)[top])
    corr = [float((x * y).sum() / np.sqrt((x * x).sum() * (y * y).sum()))
            for x, y in zip(changes[:-1], changes[1:], strict=True)]
    err = ((v_tol - sim.v) ** 2).sum(1)
    by_grain = np.sort(err)[::-1].cumsum() / err.sum()
    layer = np.floor(sim.x[:, 2]).astype(int)
    ev = v_tol - sim.v
    layer_share = 0.0
    for c in range(3):
        means = np.bincount(layer, ev[:, c]) / np.maximum(np.bincount(layer), 1)
        layer_share += (means[layer] ** 2).sum()
    grains = np.unique(np.concatenate([cs.ci[top], cs.cj[top][top < cs.n_gg]]))
    out = {
        "quad_plateau_median": float(np.median(tail)), "quad_plateau_min": float(tail.min()),
        "top1pct_share_of_quad": float(contrib[top].sum() / contrib.sum()),
        "top1pct_status": {s: int((status[top] == s).sum()) for s in ("open", "sticking", "sliding")},
        "top1pct_z_10_50_90": np.percentile(sim.x[cs.ci[top], 2], [10, 50, 90]).round(1).tolist(),
        "top1pct_grains": int(len(grains)), "top1pct_contacts": int(len(top)),
        "dP_correlation_consecutive_sweeps": [round(c, 3) for c in corr],
        "contact_velocity_change_over_local": float(np.sqrt((du ** 2).sum() / contrib.sum())),
        "velocity_error_at_tol_rms": float(np.sqrt(err.mean())),
        "velocity_error_share_top5pct_grains": float(by_grain[len(err) // 20]),
        "velocity_error_share_in_1d_layer_means": float(layer_share / (ev ** 2).sum()),
    }
    sim.load_state_dict(state)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=10000)
    ap.add_argument("--sweeps", type=int, default=3000)
    args = ap.parse_args(argv)
    sim, spec, _ = sheared(args.n, 200)
    out = {"benchmark": "plateau", "n_grains": args.n, "sweeps": args.sweeps, "solvers": {}}
    for name, beta in (("nlgs", 0.0), ("momentum_0.9", 0.9)):
        out["solvers"][name] = study(sim, spec, beta, args.sweeps)
        log(f"{name}: {json.dumps(out['solvers'][name])}")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
