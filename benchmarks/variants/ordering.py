"""Contact visiting orders for plain NLGS: by height (up, down), symmetric sweeps, random.

The engine sweeps contacts in the order the contact search produces them (kind by kind, cell by
cell). Gauss-Seidel carries information along its visiting order, so ordering by height, or a
forward sweep followed by a backward one, could carry a column's load in fewer sweeps. Measured
on the frozen sheared step (benchmarks/convergence.py): it does not; every order needs the same
sweeps within 2 %, and symmetric sweeps need 40 % more, because the slow mode is the
layers' frictional sliding (docs/studies.md, "Solver convergence"), not the transport of the weight.

``solve_ordered`` sorts the contacts of each kind by the key, sweeps with the engine's
kernels (a backward sweep walks reversed views of the same arrays), and writes the impulses
back in the caller's order.
"""

import numpy as np

from wallfriction.engine.nlgs import _sweep_free, _sweep_gg, _sweep_static, quad_measure

FIELDS = ("ci", "cj", "normal", "bias", "wn", "wt", "inv_wn", "inv_wt", "mu", "P", "frame", "W", "Winv")


def solve_ordered(args, tol, cap, history, x, order, seed=0):
    """``args``: the 25 solver arguments of benchmarks/convergence._solver_args; ``x`` grain
    positions; ``order``: 'z_up', 'z_down', 'symmetric' (z up, then down) or 'random'."""
    (n_gg, n_static, n, ci, cj, normal, bias, wn, wt, inv_wn, inv_wt, mu, P, v, w, radius, inv_m, rot,
     static_v, wall_v, wall_invm, frame, W, Winv, rotation) = args
    z = x[ci[:n], 2].copy()
    z[:n_gg] = 0.5 * (z[:n_gg] + x[cj[:n_gg], 2])
    blocks = ((0, n_gg), (n_gg, n_static), (n_static, n))
    rng = np.random.default_rng(seed)
    perm = np.arange(n)
    for a, b in blocks:
        key = rng.random(b - a) if order == "random" else (-z[a:b] if order == "z_down" else z[a:b])
        perm[a:b] = a + np.argsort(key, kind="stable")
    arrays = (ci, cj, normal, bias, wn, wt, inv_wn, inv_wt, mu, P, frame, W, Winv)
    src = dict(zip(FIELDS, arrays, strict=True))
    A = {k: np.ascontiguousarray(a[:n][perm]) for k, a in src.items()}

    def block(a, b, backward):
        return {k: (arr[a:b][::-1] if backward else arr[a:b]) for k, arr in A.items()}

    def sweep(backward):
        seq = ((0, blocks[0]), (1, blocks[1]), (2, blocks[2]))
        dv = wp = 0.0
        for kind, (a, b) in (seq[::-1] if backward else seq):
            B = block(a, b, backward)
            common = (0, b - a, B["ci"], B["cj"], B["normal"], B["bias"])
            if kind == 0:
                r = _sweep_gg(*common, B["wn"], B["wt"], B["inv_wn"], B["inv_wt"], B["mu"], B["P"], v, w,
                              radius, inv_m, rot, rotation, None)
            elif kind == 1:
                r = _sweep_static(*common, B["wn"], B["wt"], B["inv_wn"], B["inv_wt"], B["mu"], B["P"], v,
                                  w, radius, inv_m, rot, static_v, rotation, None)
            else:
                r = _sweep_free(*common, B["mu"], B["P"], v, w, radius, inv_m, rot, wall_v, wall_invm,
                                B["frame"], B["W"], B["Winv"], rotation)
            dv += r[0]
            wp += r[1]
        return quad_measure(dv, wp, n)

    quad = 0.0
    sweeps = 0
    while sweeps < cap:
        quad = sweep(order == "symmetric" and sweeps % 2 == 1)
        sweeps += 1
        if history.shape[0] >= sweeps:
            history[sweeps - 1] = quad
        if not np.isfinite(quad) or quad < tol:
            break
    P[:n][perm] = A["P"]
    return sweeps, quad
