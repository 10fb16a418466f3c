"""Anderson acceleration of the NLGS fixed point (type II, restarted, safeguarded).

One NLGS sweep is a map P -> G(P) on the contact impulses; plain NLGS iterates it. Anderson
acceleration keeps the last ``m`` sweeps and takes as next iterate the combination of their
outputs whose residual f = G(P) - P is least squares smallest, then projects each impulse onto
its Coulomb cone (an extrapolated iterate may leave it) and restores the body velocities to
match (v = v_free + M^-1 H P, by adding the impulse change). Near convergence the set of
sliding and open contacts settles, G is affine there and Anderson acts like GMRES on it, which
carries the slow, smooth modes of a tall bed (the column's weight) far faster than
Gauss-Seidel's one layer per sweep.

The exact Coulomb law is kept: every iterate the solve returns is the output of a plain
sweep, and the stopping test is the same Quad measure of that sweep's impulse change, so a
converged answer means the same as for plain NLGS. Inner products are weighted by W_nn, the
same weighting as the Quad measure.

Safeguards: when a mixed iterate's sweep residual exceeds ``restart_factor`` times the best
residual of the current history, the history is cleared and the plain sweep output is taken
(active-set changes make the old differences useless); when the best Quad has not dropped by
10 % in ``STALL_SWEEPS`` sweeps, mixing stops and plain sweeps finish the solve. Measured
(benchmarks/convergence.py): 0.58x the time of plain NLGS at N = 2000 (10 d bed), no gain at
N = 10000 (48 d), where a third of the loaded contacts slide and mixing stalls; hence opt-in
(SolverSettings.anderson_depth).
"""

import math

import numpy as np

from wallfriction.engine.jit import kernel
from wallfriction.engine.kinds.common import clip_to_cone
from wallfriction.engine.nlgs import apply_impulses

STALL_SWEEPS = 30


@kernel
def _lstsq_small(A, b, m):
    """Solve the m x m normal equations A g = b (Tikhonov-regularised Cholesky)."""
    L = np.zeros((m, m))
    scale = 0.0
    for i in range(m):
        scale = max(scale, A[i, i])
    reg = 1e-10 * scale + 1e-300
    for i in range(m):
        for j in range(i + 1):
            s = A[i, j] + (reg if i == j else 0.0)
            for k in range(j):
                s -= L[i, k] * L[j, k]
            if i == j:
                L[i, i] = math.sqrt(max(s, reg))
            else:
                L[i, j] = s / L[j, j]
    y = np.zeros(m)
    for i in range(m):
        s = b[i]
        for k in range(i):
            s -= L[i, k] * y[k]
        y[i] = s / L[i, i]
    g = np.zeros(m)
    for i in range(m - 1, -1, -1):
        s = y[i]
        for k in range(i + 1, m):
            s -= L[k, i] * g[k]
        g[i] = s / L[i, i]
    return g


# the mixer's scalars, kept in one float array between sweeps (small integers are exact)
_CNT, _HEAD, _BEST, _BEST_QUAD, _IMPROVED_AT, _MIXING = range(6)


@kernel
def new_state(C, depth):
    """The mixer of a solve: history (3 n, depth) in float32 (it only steers the
    extrapolation; every returned iterate is a plain sweep's output), stored so that the inner
    loops run along the history; the last iterate x; scratch; the scalars. Empty when
    ``depth`` is 0 (off)."""
    m = max(depth, 1)
    r3 = 3 * C.n if depth > 0 else 0
    x = np.empty(r3)
    Pf = C.P.reshape(-1)  # P is C-contiguous (cap, 3): its first 3 n entries are the contacts'
    for r in range(r3):
        x[r] = Pf[r]
    scalars = np.array([0.0, 0.0, np.inf, np.inf, 0.0, 1.0])
    return (np.zeros((r3, m), np.float32), np.zeros((r3, m), np.float32), np.zeros((m, m)), x,
            np.zeros((r3 // 3, 3)), np.zeros(r3), np.zeros(r3), scalars)


@kernel
def mix(state, sweeps, quad, C, B, restart_factor, every):
    """After plain sweep ``sweeps`` (Quad ``quad``, not converged): Anderson mixing of depth
    ``depth`` applied to the map of ``every`` sweeps, safeguarded (module doc).

    Two fused passes besides the sweep itself: (A) the weighted residual, the new difference
    columns and their inner products; (B) the mixed iterate, its projection and the velocity
    change."""
    dF, dG, gram, x, dP, f_prev, g_prev, sc = state
    n, normal, wn, mu, P = C.n, C.normal, C.wn, C.mu, C.P
    rotation = B.rotation
    m = dF.shape[1]
    r3 = 3 * n
    Pf = P.reshape(-1)
    if quad < 0.9 * sc[_BEST_QUAD]:
        sc[_BEST_QUAD] = quad
        sc[_IMPROVED_AT] = sweeps
    if sc[_MIXING] == 0.0 or sweeps - int(sc[_IMPROVED_AT]) > STALL_SWEEPS:
        sc[_MIXING] = 0.0  # stalled: plain sweeps from here on
        return
    if sweeps % every != 0:
        return
    cnt = int(sc[_CNT])
    head = int(sc[_HEAD])
    best = sc[_BEST]
    # (A) residual norm first (restart test), then columns and products
    fnorm2 = 0.0
    for r in range(r3):
        fr = wn[r // 3] * (Pf[r] - x[r])
        fnorm2 += fr * fr
    fnorm = math.sqrt(fnorm2)
    if fnorm > restart_factor * best:
        cnt = 0
        head = 0
        best = fnorm
    best = min(best, fnorm)
    first = sweeps == every
    c = head
    if not first:
        head = (head + 1) % m
        cnt = min(cnt + 1, m)
    sc[_CNT] = cnt
    sc[_HEAD] = head
    sc[_BEST] = best
    row = np.zeros(m)
    b = np.zeros(m)
    for r in range(r3):
        g = Pf[r]
        fr = wn[r // 3] * (g - x[r])
        if not first:
            dfc = fr - f_prev[r]
            dF[r, c] = dfc
            dG[r, c] = g - g_prev[r]
            for j in range(cnt):
                dfj = dF[r, j]
                row[j] += dfc * dfj
                b[j] += dfj * fr
        f_prev[r] = fr
        g_prev[r] = g
    if cnt == 0:
        for r in range(r3):
            x[r] = Pf[r]
        return
    for j in range(cnt):
        gram[c, j] = row[j]
        gram[j, c] = row[j]
    A = np.empty((cnt, cnt))
    for i in range(cnt):
        for j in range(cnt):
            A[i, j] = gram[i, j]
    gam = _lstsq_small(A, b[:cnt].copy(), cnt)
    # (B) mixed iterate x = G(x) - dG gamma, projected per contact; bodies follow
    for k in range(n):
        r = 3 * k
        s0 = 0.0
        s1 = 0.0
        s2 = 0.0
        for j in range(cnt):
            gj = gam[j]
            s0 += gj * dG[r, j]
            s1 += gj * dG[r + 1, j]
            s2 += gj * dG[r + 2, j]
        q0, q1, q2 = Pf[r] - s0, Pf[r + 1] - s1, Pf[r + 2] - s2
        q0, q1, q2, _, _, _, _ = clip_to_cone(q0, q1, q2, normal[k, 0], normal[k, 1], normal[k, 2],
                                              mu[k] if rotation else 0.0)
        dP[k, 0], dP[k, 1], dP[k, 2] = q0 - P[k, 0], q1 - P[k, 1], q2 - P[k, 2]
        P[k, 0], P[k, 1], P[k, 2] = q0, q1, q2
        x[r], x[r + 1], x[r + 2] = q0, q1, q2
    # the bodies follow the impulse change: v += M^-1 H dP
    apply_impulses(C, dP, B)
