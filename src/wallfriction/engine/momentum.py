"""Heavy-ball momentum on the NLGS fixed point, restarted whenever the Quad measure rises.

One NLGS sweep is a map P -> G(P) on the contact impulses. After a sweep whose Quad measure
fell, the iterate is pushed on along its last change, P <- G(P) + beta (G(P) - P_prev), and the
body velocities with it: v = v_free + M^-1 H P is affine in P, so the same extrapolation of v,
w and the free walls' velocities keeps them consistent with P without recomputing them. After
a sweep whose Quad measure rose, the momentum is dropped (restart) and the next sweep starts
from the plain sweep output. In a tall sheared bed what Gauss-Seidel does slowly is a drift
that repeats sweep after sweep (a few hundred mostly sticking contacts creeping the same way:
benchmarks/plateau.py, docs/studies.md, "Solver convergence"), which is what momentum accelerates; the
restart stops it from overshooting when the set of sliding or open contacts changes.

The exact Coulomb law is kept: the solve stops right after a plain sweep, so the returned
impulses are a sweep output (inside their cones; an extrapolated iterate may leave a cone, and
the next local solves only read it to remove each contact's own contribution), and the stopping
test is the same Quad measure as plain NLGS. Measured on the frozen sheared step of
benchmarks/convergence.py: beta 0.8-0.99 all cut the sweeps to tol 3-4x at N = 2000 and 2.7-3.4x
at N = 10000. Restarting on any rise of Quad works (restarting on a rise above the best of
the last five, or on two rises in a row, did as well or slightly worse); restarting only on a
rise of 20 % or more, or on a gradient test, stalled; combining with over-relaxation diverged.
"""

import numpy as np
from numba import prange

from wallfriction.engine.jit import kernel, parallel_kernel


@kernel
def _push_row(x, prev, r, b):
    """x[r] <- x[r] + b (x[r] - prev[r]) and prev[r] <- the old x[r]."""
    for c in range(3):
        cur = x[r, c]
        x[r, c] = cur + b * (cur - prev[r, c])
        prev[r, c] = cur


@kernel
def new_state(C, B, on):
    """The previous iterate (P, v, w, free walls' v), which the first push starts from; empty
    arrays when momentum is off."""
    if on:
        return C.P[: C.n].copy(), B.v.copy(), B.w.copy(), B.wall_v.copy()
    return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3))


@parallel_kernel
def extrapolate(push, beta, C, B, prev):
    """push: x <- x + beta (x - prev), prev <- old x, for P (first n rows), v, w and the walls;
    otherwise prev <- x (a restart). Element by element: the same result on any thread count.
    ``prev``: (P, v, w, wall_v) of the previous iterate (:func:`new_state`)."""
    P_prev, v_prev, w_prev, wall_prev = prev
    P, v, w, wall_v = C.P, B.v, B.w, B.wall_v
    b = beta if push else 0.0
    for k in prange(C.n):
        _push_row(P, P_prev, k, b)
    for i in prange(v.shape[0]):
        _push_row(v, v_prev, i, b)
        if B.rotation:
            _push_row(w, w_prev, i, b)
    for j in range(wall_v.shape[0]):
        _push_row(wall_v, wall_prev, j, b)
