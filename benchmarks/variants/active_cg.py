"""NLGS with an active-set conjugate-gradient correction (a simplified semismooth Newton step).

Every ``every`` sweeps, the contacts are split by their current impulses into open (P = 0),
sliding (on the cone boundary) and sticking (inside), and the impulse increments y that zero
the velocity residual on that active set are sought:

    Pi W Pi y = -Pi r,    r_k = u_k + b_k n_k  (the contact's Signorini-Coulomb velocity)

with W = H M^-1 H^T applied matrix-free, and Pi the projection onto the active rows: all three
components for a sticking contact, the normal one for a sliding contact (its tangential impulse
is held), none for an open one. Pi W Pi is symmetric positive semi-definite (singular on the
self-stresses of the hyperstatic sticking network), and the system is consistent, so conjugate
gradients converge; ``cg_iters`` caps them. The increment is added, each impulse is put back
into its cone, and the bodies follow the change actually applied; sweeps then restore the exact
Coulomb law and decide convergence with the usual Quad measure.

Motivation (benchmarks/plateau.py): at N = 10000 Gauss-Seidel creeps along near-self-stress
directions of the sticking network, a few hundred contacts drifting the same way sweep after
sweep; these are the small-eigenvalue directions of W on the sticking rows, which conjugate
gradients treat far better than relaxation.
"""

import numpy as np

from wallfriction.engine.jit import kernel
from wallfriction.engine.nlgs import (
    _stop,
    apply_impulses,
    clip_to_cone,
    contact_velocity,
    quad_measure,
    sweep_serial,
)


@kernel
def contact_velocities(n_gg, n_static, n, ci, cj, normal, v, w, radius, static_v, wall_v, rotation, out):
    """Relative velocity at every contact (global components): nlgs.contact_velocity for each."""
    for k in range(n):
        ux, uy, uz = contact_velocity(k, n_gg, n_static, ci, cj, normal, v, w, radius, static_v, wall_v,
                                      rotation)
        out[k, 0] = ux
        out[k, 1] = uy
        out[k, 2] = uz


@kernel
def _project(n, normal, status, x):
    """Pi: keep all of a sticking row (2), the normal part of a sliding one (1), none of an open one."""
    for k in range(n):
        s = status[k]
        if s == 0:
            x[k, 0] = 0.0
            x[k, 1] = 0.0
            x[k, 2] = 0.0
        elif s == 1:
            d = x[k, 0] * normal[k, 0] + x[k, 1] * normal[k, 1] + x[k, 2] * normal[k, 2]
            x[k, 0] = d * normal[k, 0]
            x[k, 1] = d * normal[k, 1]
            x[k, 2] = d * normal[k, 2]


@kernel
def _apply_W(n_gg, n_static, n, ci, cj, normal, p, inv_m, rot, radius, wall_invm, rotation, status,
             dv, dw, dwall, zero_static, out):
    dv[:] = 0.0
    dw[:] = 0.0
    dwall[:] = 0.0
    apply_impulses(n_gg, n_static, n, ci, cj, normal, p, dv, dw, inv_m, rot, dwall, wall_invm, rotation)
    contact_velocities(n_gg, n_static, n, ci, cj, normal, dv, dw, radius, zero_static, dwall, rotation, out)
    _project(n, normal, status, out)


@kernel
def active_set_cg(n_gg, n_static, n, ci, cj, normal, bias, mu, P, v, w, radius, inv_m, rot, static_v,
                  wall_v, wall_invm, rotation, cg_iters, cg_tol):
    """One active-set CG correction, in place. Returns the CG iterations done."""
    status = np.zeros(n, np.int64)
    for k in range(n):
        nx, ny, nz = normal[k, 0], normal[k, 1], normal[k, 2]
        pn = P[k, 0] * nx + P[k, 1] * ny + P[k, 2] * nz
        if pn <= 0.0:
            continue
        tx, ty, tz = P[k, 0] - pn * nx, P[k, 1] - pn * ny, P[k, 2] - pn * nz
        pt = np.sqrt(tx * tx + ty * ty + tz * tz)
        m = mu[k] if rotation else 0.0
        status[k] = 1 if pt >= m * pn * (1.0 - 1e-6) else 2
    r = np.zeros((n, 3))
    contact_velocities(n_gg, n_static, n, ci, cj, normal, v, w, radius, static_v, wall_v, rotation, r)
    for k in range(n):
        for a in range(3):
            r[k, a] = -(r[k, a] + bias[k] * normal[k, a])
    _project(n, normal, status, r)
    dv = np.zeros_like(v)
    dw = np.zeros_like(w)
    dwall = np.zeros_like(wall_v)
    zero_static = np.zeros_like(static_v)
    y = np.zeros((n, 3))
    p = r.copy()
    q = np.zeros((n, 3))
    rr = np.sum(r * r)
    rr0 = rr
    it = 0
    while it < cg_iters and rr > cg_tol * cg_tol * rr0 and rr > 0.0:
        _apply_W(n_gg, n_static, n, ci, cj, normal, p, inv_m, rot, radius, wall_invm, rotation, status,
                 dv, dw, dwall, zero_static, q)
        pq = np.sum(p * q)
        if pq <= 0.0:
            break
        alpha = rr / pq
        y += alpha * p
        r -= alpha * q
        rr_new = np.sum(r * r)
        p = r + (rr_new / rr) * p
        rr = rr_new
        it += 1
    # add, back into the cones, bodies follow the change actually applied
    d = np.zeros((n, 3))
    for k in range(n):
        if status[k] == 0:
            continue
        px, py, pz = P[k, 0], P[k, 1], P[k, 2]
        qx, qy, qz, _, _, _, _ = clip_to_cone(px + y[k, 0], py + y[k, 1], pz + y[k, 2], normal[k, 0],
                                              normal[k, 1], normal[k, 2], mu[k] if rotation else 0.0)
        d[k, 0], d[k, 1], d[k, 2] = qx - px, qy - py, qz - pz
        P[k, 0], P[k, 1], P[k, 2] = qx, qy, qz
    apply_impulses(n_gg, n_static, n, ci, cj, normal, d, v, w, inv_m, rot, wall_v, wall_invm, rotation)
    return it


@kernel
def solve_active_cg(n_gg, n_static, n, ci, cj, normal, bias, wn, wt, inv_wn, inv_wt, mu, P, v, w,
                    radius, inv_m, rot, static_v, wall_v, wall_invm, frame, W, Winv, rotation, tol,
                    max_sweeps, history, every, cg_iters, cg_tol):
    """NLGS sweeps with an active-set CG correction after every ``every`` sweeps. Returns
    (sweeps, quad, cg iterations in total)."""
    quad = 0.0
    sweeps = 0
    total_cg = 0
    while sweeps < max_sweeps:
        sum_dv, sum_wp = sweep_serial(n_gg, n_static, n, ci, cj, normal, bias, wn, wt, inv_wn, inv_wt,
                                      mu, P, v, w, radius, inv_m, rot, static_v, wall_v, wall_invm,
                                      frame, W, Winv, rotation, None)
        sweeps += 1
        quad = quad_measure(sum_dv, sum_wp, n)
        if _stop(history, sweeps, quad, tol):
            break
        if sweeps % every == 0:
            total_cg += active_set_cg(n_gg, n_static, n, ci, cj, normal, bias, mu, P, v, w, radius, inv_m,
                                      rot, static_v, wall_v, wall_invm, rotation, cg_iters, cg_tol)
    return sweeps, quad, total_cg
