"""Grain-grain contacts: two moving spheres, from the ``gg`` pairs of the cell list.

Body ``i`` is the pair's second grain, ``j`` its first (the normal points from a to b); both
move and turn, so the Delassus block is diagonal in (n, t1, t2) with both grains' terms, and
the contact is split between slabs when its grains lie in two (kinds/__init__.py, PAIR).
"""

from wallfriction.engine.jit import kernel
from wallfriction.engine.kinds.common import (
    add_contact,
    mark,
    normal_speed,
    push_grain,
    sphere_gap,
    update_diag,
    visit,
)


@kernel
def gather(x, v, radius, pairs, obstacles, box, step, out, k):
    """Active grain-grain contacts (gap < alert) into the Geometry ``out`` from index k; returns
    the next free index."""
    gg_a, gg_b = pairs.gg_a, pairs.gg_b
    alert = step[0]
    for p in range(gg_a.shape[0]):
        i = gg_b[p]  # normal from a to b: b is the contact's grain i
        j = gg_a[p]
        gap, dist, dx, dy, dz = sphere_gap(x, i, x, j, box, radius[i], radius[j])
        if gap < alert:
            inv = 1.0 / dist
            nx, ny, nz = dx * inv, dy * inv, dz * inv
            un0 = normal_speed(v, i, v, j, nx, ny, nz)
            add_contact(out, k, (i, j, p), (nx, ny, nz), gap, un0, step)
            k += 1
    return k


@kernel
def delassus(lo, hi, C, B, grain_mu, static_mu):
    """Diagonal Delassus terms of two solid spheres (r^2 / I = 5 / (2 m): w_t = 7 / (2 m) each)."""
    ci, cj = C.ci, C.cj
    wn, wt, inv_wn, inv_wt, mu = C.wn, C.wt, C.inv_wn, C.inv_wt, C.mu
    inv_m, rot, radius = B.inv_m, B.rot, B.radius
    for k in range(lo, hi):
        i = ci[k]
        j = cj[k]
        wn[k] = inv_m[i]
        wt[k] = inv_m[i] + rot[i] * radius[i]
        wn[k] += inv_m[j]
        wt[k] += inv_m[j] + rot[j] * radius[j]
        mu[k] = grain_mu
        inv_wn[k] = 1.0 / wn[k]
        inv_wt[k] = 1.0 / wt[k]


@kernel
def sweep(lo, hi, C, B, act):
    """Local solves of contacts [lo, hi) in order. Returns the sums of the Quad measure."""
    ci, cj, normal = C.ci, C.cj, C.normal
    v, w, radius, inv_m, rot, rotation = B.v, B.w, B.radius, B.inv_m, B.rot, B.rotation
    sum_dv = 0.0
    sum_wp = 0.0
    for t in range(lo, hi):
        k = visit(act, t)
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
        dx, dy, dz, dv2, wp2 = update_diag(k, nx, ny, nz, ux, uy, uz, C, rotation)
        sum_dv += dv2
        sum_wp += wp2
        mark(act, k, dv2)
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
def apply(lo, hi, C, P, B):
    """Add the velocity changes of the impulses P[k] of contacts [lo, hi) to both grains."""
    cj = C.cj
    v, w, inv_m, rot, rotation = B.v, B.w, B.inv_m, B.rot, B.rotation
    for k in range(lo, hi):
        px, py, pz = P[k, 0], P[k, 1], P[k, 2]
        if px == 0.0 and py == 0.0 and pz == 0.0:
            continue
        cx, cy, cz = push_grain(k, C, px, py, pz, B)
        j = cj[k]
        v[j, 0] -= px * inv_m[j]
        v[j, 1] -= py * inv_m[j]
        v[j, 2] -= pz * inv_m[j]
        if rotation:
            w[j, 0] -= rot[j] * cx
            w[j, 1] -= rot[j] * cy
            w[j, 2] -= rot[j] * cz


@kernel
def velocity(k, C, B):
    """Relative velocity at contact k in global components (as the sweep builds it)."""
    ci, cj, normal = C.ci, C.cj, C.normal
    v, w, radius, rotation = B.v, B.w, B.radius, B.rotation
    i = ci[k]
    j = cj[k]
    nx, ny, nz = normal[k, 0], normal[k, 1], normal[k, 2]
    ux, uy, uz = v[i, 0], v[i, 1], v[i, 2]
    ri = radius[i]
    ox, oy, oz = ri * w[i, 0], ri * w[i, 1], ri * w[i, 2]
    ux -= v[j, 0]
    uy -= v[j, 1]
    uz -= v[j, 2]
    rj = radius[j]
    ox += rj * w[j, 0]
    oy += rj * w[j, 1]
    oz += rj * w[j, 2]
    if rotation:
        ux += ny * oz - nz * oy
        uy += nz * ox - nx * oz
        uz += nx * oy - ny * ox
    return ux, uy, uz


@kernel
def force(lo, hi, C, inv_h, F):
    """No wall or plane force: both bodies are grains."""
    return


@kernel
def project(lo, hi, C, B, gap0, slop):
    """A Gauss-Seidel pass of the position projection over contacts [lo, hi), B holding
    displacements (engine/projection.py), with the normal Delassus term C.wn[k].
    Returns the largest excess found. The loop is written out (projection.py says why)."""
    ci, cj, normal, wn = C.ci, C.cj, C.normal, C.wn
    u, inv_m = B.v, B.inv_m
    worst = 0.0
    for k in range(lo, hi):
        i = ci[k]
        j = cj[k]
        nx, ny, nz = normal[k, 0], normal[k, 1], normal[k, 2]
        ux = u[i, 0] - u[j, 0]
        uy = u[i, 1] - u[j, 1]
        uz = u[i, 2] - u[j, 2]
        excess = -slop - (gap0[k] + ux * nx + uy * ny + uz * nz)
        if excess > 0.0:
            worst = max(worst, excess)
            dp = excess / wn[k]
            px, py, pz = dp * nx, dp * ny, dp * nz
            mi = inv_m[i]
            mj = inv_m[j]
            u[i, 0] += px * mi
            u[i, 1] += py * mi
            u[i, 2] += pz * mi
            u[j, 0] -= px * mj
            u[j, 1] -= py * mj
            u[j, 2] -= pz * mj
    return worst
