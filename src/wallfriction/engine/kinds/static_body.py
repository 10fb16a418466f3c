"""The law of a grain against a body whose motion is prescribed on every axis (a plane, a
driven wall): the body's velocity ``B.static_v[j]`` is given (the static table: walls, then
planes), so only the grain takes the impulse and the Delassus block is the grain's diagonal
one. Shared by the grain-plane and grain-wall kinds, which differ only in their geometry.
"""

from wallfriction.engine.jit import kernel
from wallfriction.engine.kinds.common import (
    mark,
    push_grain,
    static_force,
    update_diag,
    visit,
)


@kernel
def delassus(lo, hi, C, B, grain_mu, static_mu):
    """Diagonal Delassus terms of one solid sphere; friction of the body (``static_mu[j]``)."""
    ci, cj = C.ci, C.cj
    wn, wt, inv_wn, inv_wt, mu = C.wn, C.wt, C.inv_wn, C.inv_wt, C.mu
    inv_m, rot, radius = B.inv_m, B.rot, B.radius
    for k in range(lo, hi):
        i = ci[k]
        j = cj[k]
        wn[k] = inv_m[i]
        wt[k] = inv_m[i] + rot[i] * radius[i]
        mu[k] = static_mu[j]
        inv_wn[k] = 1.0 / wn[k]
        inv_wt[k] = 1.0 / wt[k]


@kernel
def sweep(lo, hi, C, B, act):
    """Local solves of contacts [lo, hi) in order. Returns the sums of the Quad measure."""
    ci, cj, normal = C.ci, C.cj, C.normal
    v, w, radius, inv_m, rot, rotation = B.v, B.w, B.radius, B.inv_m, B.rot, B.rotation
    static_v = B.static_v
    sum_dv = 0.0
    sum_wp = 0.0
    for t in range(lo, hi):
        k = visit(act, t)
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
        dx, dy, dz, dv2, wp2 = update_diag(k, nx, ny, nz, ux, uy, uz, C, rotation)
        sum_dv += dv2
        sum_wp += wp2
        mark(act, k, dv2)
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
def apply(lo, hi, C, P, B):
    """Add the velocity changes of the impulses P[k] of contacts [lo, hi) to the grains (the
    body's motion is prescribed)."""
    for k in range(lo, hi):
        px, py, pz = P[k, 0], P[k, 1], P[k, 2]
        if px != 0.0 or py != 0.0 or pz != 0.0:
            push_grain(k, C, px, py, pz, B)


@kernel
def velocity(k, C, B):
    """Relative velocity at contact k in global components (as the sweep builds it)."""
    return one_grain_velocity(k, C, B, B.static_v)


@kernel
def one_grain_velocity(k, C, B, body_v):
    """The grain's velocity at the contact point less the body's translation ``body_v[j]``."""
    ci, cj, normal = C.ci, C.cj, C.normal
    v, w, radius, rotation = B.v, B.w, B.radius, B.rotation
    i = ci[k]
    j = cj[k]
    nx, ny, nz = normal[k, 0], normal[k, 1], normal[k, 2]
    ux, uy, uz = v[i, 0], v[i, 1], v[i, 2]
    ri = radius[i]
    ox, oy, oz = ri * w[i, 0], ri * w[i, 1], ri * w[i, 2]
    ux -= body_v[j, 0]
    uy -= body_v[j, 1]
    uz -= body_v[j, 2]
    if rotation:
        ux += ny * oz - nz * oy
        uy += nz * ox - nx * oz
        uz += nx * oy - ny * ox
    return ux, uy, uz


force = static_force


@kernel
def project(lo, hi, C, B, gap0, slop):
    """A Gauss-Seidel pass of the position projection over contacts [lo, hi), B holding
    displacements (engine/projection.py), with the normal Delassus term C.wn[k]: the grain
    moves, the body (prescribed) does not. Returns the largest excess found. The loop is written
    out (projection.py says why)."""
    ci, cj, normal, wn = C.ci, C.cj, C.normal, C.wn
    u, inv_m, body_u = B.v, B.inv_m, B.static_v
    worst = 0.0
    for k in range(lo, hi):
        i = ci[k]
        j = cj[k]
        nx, ny, nz = normal[k, 0], normal[k, 1], normal[k, 2]
        ux = u[i, 0] - body_u[j, 0]
        uy = u[i, 1] - body_u[j, 1]
        uz = u[i, 2] - body_u[j, 2]
        excess = -slop - (gap0[k] + ux * nx + uy * ny + uz * nz)
        if excess > 0.0:
            worst = max(worst, excess)
            dp = excess / wn[k]
            mi = inv_m[i]
            u[i, 0] += dp * nx * mi
            u[i, 1] += dp * ny * mi
            u[i, 2] += dp * nz * mi
    return worst
