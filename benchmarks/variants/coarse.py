"""Two-level NLGS: a coarse correction of the slow vertical "column" mode.

Gauss-Seidel moves information about one contact layer per sweep, so in a tall loaded bed the
error that survives hundreds of sweeps is smooth along z: the layers' mean vertical velocities
are off by a profile that varies slowly from the floor to the top wall (the column's weight is
not yet carried in the right proportion). Measured on the sheared N = 10000 cell after the 1400
sweeps that plain NLGS needed to reach Quad < 1.666e-4: mean v_z error from -2e-4 at the floor
to +3e-4 under the top wall, as large as the grain-scale error.

The coarse space: normal impulse increments that vary along z as piecewise linear "hat"
functions with nodes every ``spacing``,

    dP_k = (sum_L phi_L(z_k) lambda_L) n_k      for the contacts in the active set,

(z_k the contact point's height; active = carrying a normal impulse, or closing). The node
values lambda solve the Galerkin system

    (B^T W B) lambda = -B^T (u_n + b)

with W the Delassus operator (H^T M^-1 H, applied matrix-free) and u_n + b the contacts'
Signorini velocities: after the correction, the hat-weighted mean normal velocity of the
active contacts around each node is zero (the frozen-active-set, frictionless linearisation).
Normal impulses produce no torque on spheres, so angular velocities do not enter. Each
corrected impulse is projected back onto its Coulomb cone and the body velocities follow the
impulse actually applied; the sweeps then restore the exact Coulomb law locally. Stopping is
unchanged: the Quad measure of a plain sweep.
"""

import math

import numpy as np

from wallfriction.engine.jit import kernel
from wallfriction.engine.nlgs import _stop, clip_to_cone, quad_measure, sweep_serial

SLOTS = 4  # hats a grain can touch: its contacts span 2 r <= spacing in z, so at most 3


@kernel
def _hat(zc, z0, spacing, n_nodes):
    t = (zc - z0) / spacing
    if t < 0.0:
        t = 0.0
    lo = int(math.floor(t))
    if lo > n_nodes - 2:
        lo = n_nodes - 2
    frac = t - lo
    if frac > 1.0:
        frac = 1.0
    return lo, frac


@kernel
def coarse_correct(n_gg, n_static, n, ci, cj, normal, bias, mu, P, v, w, x, radius, inv_m, rot,
                   static_v, wall_v, wall_invm, rotation, z0, spacing, n_nodes, fb, fw, active,
                   lo_k, frac_k, base):
    """One coarse correction of the impulses and velocities (in place).

    Scratch: fb (n_grains, SLOTS, 3), fw (n_walls, n_nodes, 3), active (cap) bool,
    lo_k (cap) int, frac_k (cap), base (n_grains) int. Returns the number of active contacts.
    """
    n_grains = x.shape[0]
    for i in range(n_grains):
        b = int(math.floor((x[i, 2] - radius[i] - z0) / spacing))
        base[i] = min(max(b, 0), n_nodes - 1)
        for s in range(SLOTS):
            fb[i, s, 0] = 0.0
            fb[i, s, 1] = 0.0
            fb[i, s, 2] = 0.0
    fw[:] = 0.0
    rhs = np.zeros(n_nodes)
    n_active = 0
    for k in range(n):
        i = ci[k]
        j = cj[k]
        nx, ny, nz = normal[k, 0], normal[k, 1], normal[k, 2]
        if k < n_gg:
            ux, uy, uz = v[i, 0] - v[j, 0], v[i, 1] - v[j, 1], v[i, 2] - v[j, 2]
        elif k < n_static:
            ux, uy, uz = v[i, 0] - static_v[j, 0], v[i, 1] - static_v[j, 1], v[i, 2] - static_v[j, 2]
        else:
            ux, uy, uz = v[i, 0] - wall_v[j, 0], v[i, 1] - wall_v[j, 1], v[i, 2] - wall_v[j, 2]
        # n . (n x omega) = 0: rotation does not enter the normal velocity
        sig = ux * nx + uy * ny + uz * nz + bias[k]
        pn = P[k, 0] * nx + P[k, 1] * ny + P[k, 2] * nz
        act = pn > 0.0 or sig < 0.0
        active[k] = act
        if not act:
            continue
        n_active += 1
        lo, frac = _hat(x[i, 2] - radius[i] * nz, z0, spacing, n_nodes)
        lo_k[k] = lo
        frac_k[k] = frac
        rhs[lo] -= (1.0 - frac) * sig
        rhs[lo + 1] -= frac * sig
        s = lo - base[i]
        if 0 <= s and s + 1 < SLOTS:
            for a in range(3):
                fb[i, s, a] += (1.0 - frac) * normal[k, a]
                fb[i, s + 1, a] += frac * normal[k, a]
        else:
            active[k] = False  # outside the grain's band (cannot happen for spacing >= 2 r)
            n_active -= 1
            rhs[lo] += (1.0 - frac) * sig
            rhs[lo + 1] += frac * sig
            continue
        if k < n_gg:
            sj = lo - base[j]
            if 0 <= sj and sj + 1 < SLOTS:
                for a in range(3):
                    fb[j, sj, a] -= (1.0 - frac) * normal[k, a]
                    fb[j, sj + 1, a] -= frac * normal[k, a]
            else:
                # undo: the pair straddles more than the band (should not happen)
                for a in range(3):
                    fb[i, s, a] -= (1.0 - frac) * normal[k, a]
                    fb[i, s + 1, a] -= frac * normal[k, a]
                active[k] = False
                n_active -= 1
                rhs[lo] += (1.0 - frac) * sig
                rhs[lo + 1] += frac * sig
        elif k >= n_static:
            for a in range(3):
                fw[j, lo, a] -= (1.0 - frac) * normal[k, a]
                fw[j, lo + 1, a] -= frac * normal[k, a]
    if n_active == 0:
        return 0
    # Galerkin operator B^T H^T M^-1 H B, body by body
    A = np.zeros((n_nodes, n_nodes))
    for i in range(n_grains):
        b = base[i]
        im = inv_m[i]
        for s in range(SLOTS):
            if b + s >= n_nodes:
                break
            for t in range(SLOTS):
                if b + t >= n_nodes:
                    break
                A[b + s, b + t] += im * (fb[i, s, 0] * fb[i, t, 0] + fb[i, s, 1] * fb[i, t, 1]
                                         + fb[i, s, 2] * fb[i, t, 2])
    for j in range(fw.shape[0]):
        for L in range(n_nodes):
            for M in range(n_nodes):
                for a in range(3):
                    A[L, M] += wall_invm[j, a] * fw[j, L, a] * fw[j, M, a]
    # nodes without contacts: identity rows (lambda = 0 there)
    for L in range(n_nodes):
        if A[L, L] <= 0.0:
            A[L, L] = 1.0
            rhs[L] = 0.0
    lam = np.linalg.solve(A, rhs)
    # apply, projected onto the cones; bodies follow the impulse actually applied
    for k in range(n):
        if not active[k]:
            continue
        i = ci[k]
        j = cj[k]
        lo = lo_k[k]
        frac = frac_k[k]
        dl = (1.0 - frac) * lam[lo] + frac * lam[lo + 1]
        nx, ny, nz = normal[k, 0], normal[k, 1], normal[k, 2]
        px, py, pz = P[k, 0], P[k, 1], P[k, 2]
        qx, qy, qz, _, _, _, _ = clip_to_cone(px + dl * nx, py + dl * ny, pz + dl * nz, nx, ny, nz,
                                              mu[k] if rotation else 0.0)
        dx, dy, dz = qx - px, qy - py, qz - pz
        P[k, 0], P[k, 1], P[k, 2] = qx, qy, qz
        mi = inv_m[i]
        v[i, 0] += dx * mi
        v[i, 1] += dy * mi
        v[i, 2] += dz * mi
        if rotation:
            # the cone projection can change the tangential part, which turns the grain
            cx = ny * dz - nz * dy
            cy = nz * dx - nx * dz
            cz = nx * dy - ny * dx
            ri = rot[i]
            w[i, 0] -= ri * cx
            w[i, 1] -= ri * cy
            w[i, 2] -= ri * cz
            if k < n_gg:
                rj = rot[j]
                w[j, 0] -= rj * cx
                w[j, 1] -= rj * cy
                w[j, 2] -= rj * cz
        if k < n_gg:
            mj = inv_m[j]
            v[j, 0] -= dx * mj
            v[j, 1] -= dy * mj
            v[j, 2] -= dz * mj
        elif k >= n_static:
            wall_v[j, 0] -= dx * wall_invm[j, 0]
            wall_v[j, 1] -= dy * wall_invm[j, 1]
            wall_v[j, 2] -= dz * wall_invm[j, 2]
    return n_active


@kernel
def solve_two_level(n_gg, n_static, n, ci, cj, normal, bias, wn, wt, inv_wn, inv_wt, mu, P, v, w,
                    radius, inv_m, rot, static_v, wall_v, wall_invm, frame, W, Winv, rotation, tol,
                    max_sweeps, history, x, spacing, every):
    """NLGS sweeps with a coarse vertical correction before the first sweep and every
    ``every`` sweeps. Returns (sweeps, quad)."""
    n_grains = x.shape[0]
    zmin = np.inf
    zmax = -np.inf
    for i in range(n_grains):
        zmin = min(zmin, x[i, 2] - radius[i])
        zmax = max(zmax, x[i, 2] + radius[i])
    n_nodes = max(2, int(math.ceil((zmax - zmin) / spacing)) + 1)
    fb = np.zeros((n_grains, SLOTS, 3))
    fw = np.zeros((wall_v.shape[0], n_nodes, 3))
    active = np.zeros(n, np.bool_)
    lo_k = np.zeros(n, np.int64)
    frac_k = np.zeros(n)
    base = np.zeros(n_grains, np.int64)
    quad = 0.0
    sweeps = 0
    while sweeps < max_sweeps:
        if sweeps % every == 0:
            coarse_correct(n_gg, n_static, n, ci, cj, normal, bias, mu, P, v, w, x, radius, inv_m, rot,
                           static_v, wall_v, wall_invm, rotation, zmin, spacing, n_nodes, fb, fw,
                           active, lo_k, frac_k, base)
        sum_dv, sum_wp = sweep_serial(n_gg, n_static, n, ci, cj, normal, bias, wn, wt, inv_wn, inv_wt,
                                      mu, P, v, w, radius, inv_m, rot, static_v, wall_v, wall_invm,
                                      frame, W, Winv, rotation, None)
        sweeps += 1
        quad = quad_measure(sum_dv, sum_wp, n)
        if _stop(history, sweeps, quad, tol):
            break
    return sweeps, quad
