"""Nonlinear Gauss-Seidel on body velocities (matrix-free).

Each sweep visits the contacts in order; at each one it rebuilds the local relative velocity
from the current body velocities, removes the contact's own contribution (u_free = u - W P),
solves the local Coulomb problem exactly (:mod:`local_coulomb`), and applies the impulse change
to the bodies at once. There are three loops, one per contact kind, so that a scene pays only
for the kinds it has; ``rotation`` is False when no contact has friction, and then angular
velocities are neither read nor written.

Convergence measure, equivalent to LMGC90's "Quad" norm (QuadDV <= 1 with its ``tol``):

    quad = sqrt( sum_k |W dP_k|^2 / sum_k |W P_k|^2 )

evaluated inline over a sweep, where dP_k is the change of contact k's impulse in that sweep
and W dP_k the change of its local velocity; the solve stops when quad < tol. The denominator
has a floor of n QUAD_FLOOR^2: when every contact opens (grains in free flight, as in a
collisional bed at V~ = 10) sum |W P|^2 can be a denormal while the last changes are not, and
the plain ratio overflowed to inf (a spurious breakdown). With the floor, a step whose
impulses all vanish converges when their changes fall below tol QUAD_FLOOR.
"""

import math

import numpy as np
from numba import prange

from wallfriction.engine.jit import kernel, parallel_kernel
from wallfriction.engine.local_coulomb import coulomb_diag_vec, coulomb_general, project_cone

QUAD_FLOOR = 1e-10  # velocity units: far below any physical velocity, in reduced units or SI


@kernel
def quad_measure(sum_dv, sum_wp, n):
    """sqrt(sum |W dP|^2 / sum |W P|^2), with the denominator floored (see the module doc)."""
    den = sum_wp + n * QUAD_FLOOR * QUAD_FLOOR
    return math.sqrt(sum_dv / den) if den > 0.0 else 0.0  # no contacts: nothing to converge


@kernel
def _skipped(act, k):
    """Whether a sweep with the active-set schedule ``act`` (None: every contact) passes over
    contact k: a partial sweep skips a contact that was quiet when it was last visited."""
    if act is None:
        return False
    return not act.full and act.mask[k] == 0


@kernel
def _mark(act, k, dv2):
    """After visiting contact k: it stays active when its change |W dP|^2 was above the
    schedule's threshold (nothing without a schedule)."""
    if act is not None:
        act.mask[k] = dv2 > act.thr2


@kernel
def _sweep_gg(start, stop, C, B, omega, act):
    ci, cj, normal = C.ci, C.cj, C.normal
    v, w, radius, inv_m, rot, rotation = B.v, B.w, B.radius, B.inv_m, B.rot, B.rotation
    sum_dv = 0.0
    sum_wp = 0.0
    for k in range(start, stop):
        if _skipped(act, k):
            continue
        i = ci[k]
        j = cj[k]
        nx, ny, nz = normal[k, 0], normal[k, 1], normal[k, 2]
        ux = v[i, 0] - v[j, 0]
        uy = v[i, 1] - v[j, 1]
        uz = v[i, 2] - v[j, 2]
        if rotation:
            ri = radius[i]
            rj = radius[j]
            ox = ri * w[i, 0] + rj * w[j, 0]
            oy = ri * w[i, 1] + rj * w[j, 1]
            oz = ri * w[i, 2] + rj * w[j, 2]
            ux += ny * oz - nz * oy
            uy += nz * ox - nx * oz
            uz += nx * oy - ny * ox
        dx, dy, dz, dv2, wp2 = _update_diag(k, nx, ny, nz, ux, uy, uz, C, rotation, omega)
        sum_dv += dv2
        sum_wp += wp2
        _mark(act, k, dv2)
        mi = inv_m[i]
        mj = inv_m[j]
        v[i, 0] += dx * mi
        v[i, 1] += dy * mi
        v[i, 2] += dz * mi
        v[j, 0] -= dx * mj
        v[j, 1] -= dy * mj
        v[j, 2] -= dz * mj
        if rotation:
            # n x dP: both grains turn the same way, dw = -(r / I) n x dP
            cx = ny * dz - nz * dy
            cy = nz * dx - nx * dz
            cz = nx * dy - ny * dx
            si = rot[i]
            sj = rot[j]
            w[i, 0] -= si * cx
            w[i, 1] -= si * cy
            w[i, 2] -= si * cz
            w[j, 0] -= sj * cx
            w[j, 1] -= sj * cy
            w[j, 2] -= sj * cz
    return sum_dv, sum_wp


@kernel
def _update_diag(k, nx, ny, nz, ux, uy, uz, C, rotation, omega):
    """Local solve of a diagonal-W contact in global components; writes P[k].

    ``omega`` is None (plain Gauss-Seidel) or a float: the new impulse is then
    P + omega (P_local - P), put back into the Coulomb cone (over-relaxation; a fixed point is
    unchanged, since P_local = P there). None is a type of its own for numba, so the plain
    kernel is compiled without the relaxation: a runtime test here made every sweep 40 %
    slower. Returns the impulse change and this contact's terms of the Quad measure.
    """
    bias, wn, wt, inv_wn, inv_wt, mu, P = C.bias, C.wn, C.wt, C.inv_wn, C.inv_wt, C.mu, C.P
    px, py, pz = P[k, 0], P[k, 1], P[k, 2]
    pn = px * nx + py * ny + pz * nz
    un = ux * nx + uy * ny + uz * nz
    wnk = wn[k]
    qn = un - wnk * pn + bias[k]
    if rotation:
        wtk = wt[k]
        # free tangential velocity u_t - wt P_t
        qx = (ux - un * nx) - wtk * (px - pn * nx)
        qy = (uy - un * ny) - wtk * (py - pn * ny)
        qz = (uz - un * nz) - wtk * (pz - pn * nz)
        an, bx, by, bz = coulomb_diag_vec(qn, qx, qy, qz, inv_wn[k], inv_wt[k], mu[k])
    else:
        wtk = 0.0
        # divide rather than load inv_wn[k]: with that load here the compiled sweep ran 2.8x
        # slower, frictional contacts included (measured with benchmarks/solver.py)
        an = 0.0
        if qn < 0.0:
            an = -qn / wnk
        bx = 0.0
        by = 0.0
        bz = 0.0
    nPx = an * nx + bx
    nPy = an * ny + by
    nPz = an * nz + bz
    if omega is not None:
        nPx, nPy, nPz, an, bx, by, bz = _relax(px, py, pz, nPx, nPy, nPz, nx, ny, nz,
                                               mu[k] if rotation else 0.0, omega)
    dx = nPx - px
    dy = nPy - py
    dz = nPz - pz
    P[k, 0] = nPx
    P[k, 1] = nPy
    P[k, 2] = nPz
    dn = dx * nx + dy * ny + dz * nz
    dt2 = dx * dx + dy * dy + dz * dz - dn * dn
    dv2 = wnk * wnk * dn * dn + wtk * wtk * dt2
    wp2 = wnk * wnk * an * an + wtk * wtk * (bx * bx + by * by + bz * bz)
    return dx, dy, dz, dv2, wp2


@kernel
def _relax(px, py, pz, qx, qy, qz, nx, ny, nz, mu, omega):
    """P + omega (Q - P), back into the cone (:func:`clip_to_cone`). Returns (P, P_n, P_t)."""
    return clip_to_cone(px + omega * (qx - px), py + omega * (qy - py), pz + omega * (qz - pz),
                        nx, ny, nz, mu)


@kernel
def clip_to_cone(rx, ry, rz, nx, ny, nz, mu):
    """An impulse put back into its Coulomb cone after an extrapolation: 0 if p_n <= 0, else
    p_t scaled down to |p_t| <= mu p_n (not the nearest point). Returns (P, P_n, P_t)."""
    rn = rx * nx + ry * ny + rz * nz
    if rn <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    tx, ty, tz = rx - rn * nx, ry - rn * ny, rz - rn * nz
    tt = math.sqrt(tx * tx + ty * ty + tz * tz)
    lim = mu * rn
    if tt > lim:
        sc = lim / tt if tt > 0.0 else 0.0
        tx, ty, tz = sc * tx, sc * ty, sc * tz
    return rn * nx + tx, rn * ny + ty, rn * nz + tz, rn, tx, ty, tz


@kernel
def _sweep_static(start, stop, C, B, omega, act):
    ci, cj, normal = C.ci, C.cj, C.normal
    v, w, radius, inv_m, rot, rotation = B.v, B.w, B.radius, B.inv_m, B.rot, B.rotation
    static_v = B.static_v
    sum_dv = 0.0
    sum_wp = 0.0
    for k in range(start, stop):
        if _skipped(act, k):
            continue
        i = ci[k]
        j = cj[k]
        nx, ny, nz = normal[k, 0], normal[k, 1], normal[k, 2]
        ux = v[i, 0] - static_v[j, 0]
        uy = v[i, 1] - static_v[j, 1]
        uz = v[i, 2] - static_v[j, 2]
        if rotation:
            ri = radius[i]
            ox = ri * w[i, 0]
            oy = ri * w[i, 1]
            oz = ri * w[i, 2]
            ux += ny * oz - nz * oy
            uy += nz * ox - nx * oz
            uz += nx * oy - ny * ox
        dx, dy, dz, dv2, wp2 = _update_diag(k, nx, ny, nz, ux, uy, uz, C, rotation, omega)
        sum_dv += dv2
        sum_wp += wp2
        _mark(act, k, dv2)
        mi = inv_m[i]
        v[i, 0] += dx * mi
        v[i, 1] += dy * mi
        v[i, 2] += dz * mi
        if rotation:
            si = rot[i]
            w[i, 0] -= si * (ny * dz - nz * dy)
            w[i, 1] -= si * (nz * dx - nx * dz)
            w[i, 2] -= si * (nx * dy - ny * dx)
    return sum_dv, sum_wp


@kernel
def _sweep_free(start, stop, C, B, act):
    """Contacts with a wall free along some axes: full 3x3 local W, exact general solve."""
    ci, cj, normal, bias, mu, P = C.ci, C.cj, C.normal, C.bias, C.mu, C.P
    frame, W, Winv = C.frame, C.W, C.Winv
    v, w, radius, inv_m, rot, rotation = B.v, B.w, B.radius, B.inv_m, B.rot, B.rotation
    wall_v, wall_invm = B.wall_v, B.wall_invm
    sum_dv = 0.0
    sum_wp = 0.0
    for k in range(start, stop):
        if _skipped(act, k):
            continue
        i = ci[k]
        j = cj[k]
        f = frame[k]
        nx, ny, nz = normal[k, 0], normal[k, 1], normal[k, 2]
        ux = v[i, 0] - wall_v[j, 0]
        uy = v[i, 1] - wall_v[j, 1]
        uz = v[i, 2] - wall_v[j, 2]
        if rotation:
            ri = radius[i]
            ox = ri * w[i, 0]
            oy = ri * w[i, 1]
            oz = ri * w[i, 2]
            ux += ny * oz - nz * oy
            uy += nz * ox - nx * oz
            uz += nx * oy - ny * ox
        Wk = W[k]
        # local components of u and P
        u0 = f[0, 0] * ux + f[0, 1] * uy + f[0, 2] * uz
        u1 = f[1, 0] * ux + f[1, 1] * uy + f[1, 2] * uz
        u2 = f[2, 0] * ux + f[2, 1] * uy + f[2, 2] * uz
        px, py, pz = P[k, 0], P[k, 1], P[k, 2]
        p0 = f[0, 0] * px + f[0, 1] * py + f[0, 2] * pz
        p1 = f[1, 0] * px + f[1, 1] * py + f[1, 2] * pz
        p2 = f[2, 0] * px + f[2, 1] * py + f[2, 2] * pz
        q0 = u0 - (Wk[0, 0] * p0 + Wk[0, 1] * p1 + Wk[0, 2] * p2) + bias[k]
        q1 = u1 - (Wk[1, 0] * p0 + Wk[1, 1] * p1 + Wk[1, 2] * p2)
        q2 = u2 - (Wk[2, 0] * p0 + Wk[2, 1] * p1 + Wk[2, 2] * p2)
        mk = mu[k] if rotation else 0.0
        a0, a1, a2 = coulomb_general(Wk, Winv[k], q0, q1, q2, mk)
        d0, d1, d2 = a0 - p0, a1 - p1, a2 - p2
        wd0 = Wk[0, 0] * d0 + Wk[0, 1] * d1 + Wk[0, 2] * d2
        wd1 = Wk[1, 0] * d0 + Wk[1, 1] * d1 + Wk[1, 2] * d2
        wd2 = Wk[2, 0] * d0 + Wk[2, 1] * d1 + Wk[2, 2] * d2
        wa0 = Wk[0, 0] * a0 + Wk[0, 1] * a1 + Wk[0, 2] * a2
        wa1 = Wk[1, 0] * a0 + Wk[1, 1] * a1 + Wk[1, 2] * a2
        wa2 = Wk[2, 0] * a0 + Wk[2, 1] * a1 + Wk[2, 2] * a2
        dv2 = wd0 * wd0 + wd1 * wd1 + wd2 * wd2
        sum_dv += dv2
        _mark(act, k, dv2)
        sum_wp += wa0 * wa0 + wa1 * wa1 + wa2 * wa2
        dx = f[0, 0] * d0 + f[1, 0] * d1 + f[2, 0] * d2
        dy = f[0, 1] * d0 + f[1, 1] * d1 + f[2, 1] * d2
        dz = f[0, 2] * d0 + f[1, 2] * d1 + f[2, 2] * d2
        P[k, 0] = px + dx
        P[k, 1] = py + dy
        P[k, 2] = pz + dz
        mi = inv_m[i]
        v[i, 0] += dx * mi
        v[i, 1] += dy * mi
        v[i, 2] += dz * mi
        wall_v[j, 0] -= dx * wall_invm[j, 0]
        wall_v[j, 1] -= dy * wall_invm[j, 1]
        wall_v[j, 2] -= dz * wall_invm[j, 2]
        if rotation:
            si = rot[i]
            w[i, 0] -= si * (ny * dz - nz * dy)
            w[i, 1] -= si * (nz * dx - nx * dz)
            w[i, 2] -= si * (nx * dy - ny * dx)
    return sum_dv, sum_wp


@kernel
def sweep_serial(C, B, omega, act):
    """One sweep in the contact order. Returns the sums of the Quad measure. ``act``: None (every
    contact), or an Activity (engine/state.py): a full sweep visits every contact, a partial one
    only those whose mask is set; both set each visited contact's mask to whether its change
    was above the threshold."""
    a1, b1 = _sweep_gg(0, C.n_gg, C, B, omega, act)
    a2, b2 = _sweep_static(C.n_gg, C.n_static, C, B, omega, act)
    a3, b3 = _sweep_free(C.n_static, C.n, C, B, act)
    return a1 + a2 + a3, b1 + b2 + b3


@kernel
def record(history, sweeps, quad):
    """Keep quad after sweep ``sweeps`` in ``history`` when it is long enough (empty: no record)."""
    if history.shape[0] >= sweeps:
        history[sweeps - 1] = quad


@kernel
def stop_test(history, sweeps, quad, tol):
    """Record quad after sweep ``sweeps``; True when the solve must stop (converged or NaN)."""
    record(history, sweeps, quad)
    return (not math.isfinite(quad)) or quad < tol


@parallel_kernel
def sweep_slabs(C, B, omega, bounds, n_dom, sums, act):
    """One sweep split into slabs along x (see contacts.partition_domains).

    It visits (1) every slab's grain-grain, plane and prescribed-wall contacts, the slabs at
    once on the thread pool; (2) the interface contacts, the slab boundaries at once; (3)
    serially, the free-wall contacts (the top wall touches every slab). Classes swept at once
    share no moving body, so the result is the same for any thread count; it differs from
    :func:`sweep_serial` only by the visiting order. ``sums`` is (2 n_dom, 2) scratch.
    Returns the sums of the Quad measure.
    """
    p0 = 2 * n_dom + 1
    q0 = 3 * n_dom + 2
    for d in prange(n_dom):
        a1, b1 = _sweep_gg(bounds[d], bounds[d + 1], C, B, omega, act)
        a2, b2 = _sweep_static(bounds[p0 + d], bounds[p0 + d + 1], C, B, omega, act)
        a3, b3 = _sweep_static(bounds[q0 + d], bounds[q0 + d + 1], C, B, omega, act)
        sums[d, 0] = a1 + a2 + a3
        sums[d, 1] = b1 + b2 + b3
    for d in prange(n_dom):
        c = n_dom + d
        a4, b4 = _sweep_gg(bounds[c], bounds[c + 1], C, B, omega, act)
        sums[c, 0] = a4
        sums[c, 1] = b4
    sum_dv, sum_wp = _sweep_free(C.n_static, C.n, C, B, act)
    for c in range(2 * n_dom):  # fixed order: the sum does not depend on the threads
        sum_dv += sums[c, 0]
        sum_wp += sums[c, 1]
    return sum_dv, sum_wp


def sweep_order(n_gg, n_static, n, bounds, n_dom):
    """The contact visiting order of one :func:`sweep_slabs` sweep (for tests)."""
    if n_dom <= 1:
        return np.arange(n)
    p0, q0 = 2 * n_dom + 1, 3 * n_dom + 2
    parts = []
    for d in range(n_dom):
        parts.append(np.arange(bounds[d], bounds[d + 1]))
        parts.append(np.arange(bounds[p0 + d], bounds[p0 + d + 1]))
        parts.append(np.arange(bounds[q0 + d], bounds[q0 + d + 1]))
    parts.append(np.arange(bounds[n_dom], n_gg))
    parts.append(np.arange(n_static, n))
    return np.concatenate(parts)


@kernel
def apply_impulses(C, P, B):
    """Add M^-1 H P to the body velocities (``P``: one impulse per contact of ``C``, its own
    impulses for the warm start or a change of them)."""
    for k in range(C.n):
        px, py, pz = P[k, 0], P[k, 1], P[k, 2]
        if px != 0.0 or py != 0.0 or pz != 0.0:
            apply_contact_impulse(k, C, px, py, pz, B)


@kernel
def apply_contact_impulse(k, C, px, py, pz, B):
    """Add the velocity changes of impulse (px, py, pz) at contact k to its two bodies."""
    n_gg, n_static, ci, cj, normal = C.n_gg, C.n_static, C.ci, C.cj, C.normal
    v, w, inv_m, rot, rotation = B.v, B.w, B.inv_m, B.rot, B.rotation
    wall_v, wall_invm = B.wall_v, B.wall_invm
    i = ci[k]
    j = cj[k]
    nx, ny, nz = normal[k, 0], normal[k, 1], normal[k, 2]
    v[i, 0] += px * inv_m[i]
    v[i, 1] += py * inv_m[i]
    v[i, 2] += pz * inv_m[i]
    cx = ny * pz - nz * py
    cy = nz * px - nx * pz
    cz = nx * py - ny * px
    if rotation:
        w[i, 0] -= rot[i] * cx
        w[i, 1] -= rot[i] * cy
        w[i, 2] -= rot[i] * cz
    if k < n_gg:
        v[j, 0] -= px * inv_m[j]
        v[j, 1] -= py * inv_m[j]
        v[j, 2] -= pz * inv_m[j]
        if rotation:
            w[j, 0] -= rot[j] * cx
            w[j, 1] -= rot[j] * cy
            w[j, 2] -= rot[j] * cz
    elif k >= n_static:
        wall_v[j, 0] -= px * wall_invm[j, 0]
        wall_v[j, 1] -= py * wall_invm[j, 1]
        wall_v[j, 2] -= pz * wall_invm[j, 2]


@kernel
def contact_velocity(k, C, B):
    """Relative velocity at contact k in global components (any kind), as the sweeps build it.
    The sweeps keep their own copies, one per kind, so that each loop carries no kind test."""
    n_gg, n_static, ci, cj, normal = C.n_gg, C.n_static, C.ci, C.cj, C.normal
    v, w, radius, static_v, wall_v, rotation = B.v, B.w, B.radius, B.static_v, B.wall_v, B.rotation
    i = ci[k]
    j = cj[k]
    nx, ny, nz = normal[k, 0], normal[k, 1], normal[k, 2]
    ux, uy, uz = v[i, 0], v[i, 1], v[i, 2]
    ri = radius[i]
    ox, oy, oz = ri * w[i, 0], ri * w[i, 1], ri * w[i, 2]
    if k < n_gg:
        ux -= v[j, 0]
        uy -= v[j, 1]
        uz -= v[j, 2]
        rj = radius[j]
        ox += rj * w[j, 0]
        oy += rj * w[j, 1]
        oz += rj * w[j, 2]
    elif k < n_static:
        ux -= static_v[j, 0]
        uy -= static_v[j, 1]
        uz -= static_v[j, 2]
    else:
        ux -= wall_v[j, 0]
        uy -= wall_v[j, 1]
        uz -= wall_v[j, 2]
    if rotation:
        ux += ny * oz - nz * oy
        uy += nz * ox - nx * oz
        uz += nx * oy - ny * ox
    return ux, uy, uz


@kernel
def diagnose(C, B, gap):
    """Signorini-Coulomb residual and overlaps after the solve.

    Returns (residual, max_overlap, mean_overlap, n_loaded): residual is
    sqrt(sum |r_k|^2 / sum (|P_k|^2 + (rho_k QUAD_FLOOR)^2)) with r_k the natural map
    (rho_k = 1 / W_nn); overlaps are over the contacts that carry a normal impulse. The floor
    is the Quad measure's (module doc) in impulse units: without it, a collisional step whose
    impulses were all denormal reported residuals of 1e47 (stability map, V~ = 10 and 30).
    """
    n, normal, bias, wn, mu, P, rotation = C.n, C.normal, C.bias, C.wn, C.mu, C.P, B.rotation
    sum_r = 0.0
    sum_p = 0.0
    max_ov = 0.0
    sum_ov = 0.0
    loaded = 0
    for k in range(n):
        nx, ny, nz = normal[k, 0], normal[k, 1], normal[k, 2]
        ux, uy, uz = contact_velocity(k, C, B)
        un_raw = ux * nx + uy * ny + uz * nz
        un = un_raw + bias[k]
        px, py, pz = P[k, 0], P[k, 1], P[k, 2]
        pn = px * nx + py * ny + pz * nz
        # Tangential parts as 3-vectors: the natural map only needs their norms and directions.
        tux, tuy, tuz = ux - un_raw * nx, uy - un_raw * ny, uz - un_raw * nz
        tpx, tpy, tpz = px - pn * nx, py - pn * ny, pz - pn * nz
        mk = mu[k] if rotation else 0.0
        rho = 1.0 / wn[k]
        # r = P - proj_K(P - rho (u + mu |u_t| e_n))
        an = pn - rho * (un + mk * math.sqrt(tux * tux + tuy * tuy + tuz * tuz))
        ax, ay, az = tpx - rho * tux, tpy - rho * tuy, tpz - rho * tuz
        at = math.sqrt(ax * ax + ay * ay + az * az)
        cn, ct, _ = project_cone(an, at, 0.0, mk)
        scale = ct / at if at > 0.0 else 0.0
        sx, sy, sz = ax * scale, ay * scale, az * scale
        r2 = (pn - cn) ** 2 + (tpx - sx) ** 2 + (tpy - sy) ** 2 + (tpz - sz) ** 2
        sum_r += r2
        sum_p += px * px + py * py + pz * pz + (rho * QUAD_FLOOR) ** 2
        if pn > 0.0:
            ov = max(0.0, -gap[k])
            max_ov = max(max_ov, ov)
            sum_ov += ov
            loaded += 1
    residual = math.sqrt(sum_r / sum_p) if sum_p > 0.0 else 0.0  # no contacts: nothing to violate
    mean_ov = sum_ov / loaded if loaded > 0 else 0.0
    return residual, max_ov, mean_ov, loaded
