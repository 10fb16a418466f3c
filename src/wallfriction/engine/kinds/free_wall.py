"""The law of a grain against a rigid wall free along some axes (the top wall under its load):
the wall takes the impulse too, through its per-axis inverse masses ``B.wall_invm[j]``, so the
local Delassus block is a full 3x3 one in the contact frame, solved exactly by
local_coulomb.coulomb_general. Such a wall touches the whole bed, so its contacts are swept
serially after the slabs (kinds/__init__.py, SERIAL).
"""

from wallfriction.engine.jit import kernel
from wallfriction.engine.kinds.common import mark, push_grain, static_force, visit
from wallfriction.engine.kinds.static_body import one_grain_velocity
from wallfriction.engine.local_coulomb import coulomb_general, tangent_frame


@kernel
def delassus(lo, hi, C, B, grain_mu, static_mu):
    """The grain's diagonal terms plus the wall's R diag(1/M_axis) R^T, its inverse and the
    contact frame (n, t1, t2)."""
    ci, cj, normal = C.ci, C.cj, C.normal
    wn, wt, inv_wn, inv_wt, mu, frame, W, Winv = C.wn, C.wt, C.inv_wn, C.inv_wt, C.mu, C.frame, C.W, C.Winv
    inv_m, rot, radius, wall_invm = B.inv_m, B.rot, B.radius, B.wall_invm
    for k in range(lo, hi):
        i = ci[k]
        j = cj[k]
        wn[k] = inv_m[i]
        wt[k] = inv_m[i] + rot[i] * radius[i]
        mu[k] = static_mu[j]
        inv_wn[k] = 1.0 / wn[k]
        inv_wt[k] = 1.0 / wt[k]
        nx, ny, nz = normal[k, 0], normal[k, 1], normal[k, 2]
        t1, t2 = tangent_frame(nx, ny, nz)
        f = frame[k]
        f[0, 0], f[0, 1], f[0, 2] = nx, ny, nz
        f[1, 0], f[1, 1], f[1, 2] = t1
        f[2, 0], f[2, 1], f[2, 2] = t2
        M = W[k]
        for a in range(3):
            for b in range(3):
                s = 0.0
                for c in range(3):
                    s += f[a, c] * wall_invm[j, c] * f[b, c]
                M[a, b] = s
        M[0, 0] += wn[k]
        M[1, 1] += wt[k]
        M[2, 2] += wt[k]
        _inverse3(M, Winv[k])


@kernel
def _inverse3(M, out):
    a, b, c = M[0, 0], M[0, 1], M[0, 2]
    d, e, f = M[1, 0], M[1, 1], M[1, 2]
    g, h, i = M[2, 0], M[2, 1], M[2, 2]
    A = e * i - f * h
    B = -(d * i - f * g)
    C = d * h - e * g
    det = a * A + b * B + c * C
    inv = 1.0 / det
    out[0, 0] = A * inv
    out[1, 0] = B * inv
    out[2, 0] = C * inv
    out[0, 1] = -(b * i - c * h) * inv
    out[1, 1] = (a * i - c * g) * inv
    out[2, 1] = -(a * h - b * g) * inv
    out[0, 2] = (b * f - c * e) * inv
    out[1, 2] = -(a * f - c * d) * inv
    out[2, 2] = (a * e - b * d) * inv


@kernel
def sweep(lo, hi, C, B, act):
    """Local solves of contacts [lo, hi) in order, full 3x3 W, exact general solve. Returns
    the sums of the Quad measure."""
    ci, cj, normal, bias, mu, P = C.ci, C.cj, C.normal, C.bias, C.mu, C.P
    frame, W, Winv = C.frame, C.W, C.Winv
    v, w, radius, inv_m, rot, rotation = B.v, B.w, B.radius, B.inv_m, B.rot, B.rotation
    wall_v, wall_invm = B.wall_v, B.wall_invm
    sum_dv = 0.0
    sum_wp = 0.0
    for t in range(lo, hi):
        k = visit(act, t)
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
        mark(act, k, dv2)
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
def apply(lo, hi, C, P, B):
    """Add the velocity changes of the impulses P[k] of contacts [lo, hi) to the grain and to
    the wall's free axes."""
    cj = C.cj
    wall_v, wall_invm = B.wall_v, B.wall_invm
    for k in range(lo, hi):
        px, py, pz = P[k, 0], P[k, 1], P[k, 2]
        if px == 0.0 and py == 0.0 and pz == 0.0:
            continue
        push_grain(k, C, px, py, pz, B)
        j = cj[k]
        wall_v[j, 0] -= px * wall_invm[j, 0]
        wall_v[j, 1] -= py * wall_invm[j, 1]
        wall_v[j, 2] -= pz * wall_invm[j, 2]


@kernel
def velocity(k, C, B):
    """Relative velocity at contact k in global components (as the sweep builds it)."""
    return one_grain_velocity(k, C, B, B.wall_v)


force = static_force


@kernel
def project(lo, hi, C, B, gap0, slop):
    """A Gauss-Seidel pass of the position projection over contacts [lo, hi), B holding
    displacements (engine/projection.py), with the normal Delassus term C.W[k, 0, 0] (the
    full block's, the wall's mass included): the grain moves, and the wall along its free
    axes. Returns the largest excess found. The loop is written out
    (projection.py says why)."""
    ci, cj, normal, W = C.ci, C.cj, C.normal, C.W
    u, inv_m, wall_u, wall_invm = B.v, B.inv_m, B.wall_v, B.wall_invm
    worst = 0.0
    for k in range(lo, hi):
        i = ci[k]
        j = cj[k]
        nx, ny, nz = normal[k, 0], normal[k, 1], normal[k, 2]
        ux = u[i, 0] - wall_u[j, 0]
        uy = u[i, 1] - wall_u[j, 1]
        uz = u[i, 2] - wall_u[j, 2]
        excess = -slop - (gap0[k] + ux * nx + uy * ny + uz * nz)
        if excess > 0.0:
            worst = max(worst, excess)
            dp = excess / W[k, 0, 0]
            px, py, pz = dp * nx, dp * ny, dp * nz
            mi = inv_m[i]
            u[i, 0] += px * mi
            u[i, 1] += py * mi
            u[i, 2] += pz * mi
            wall_u[j, 0] -= px * wall_invm[j, 0]
            wall_u[j, 1] -= py * wall_invm[j, 1]
            wall_u[j, 2] -= pz * wall_invm[j, 2]
    return worst
