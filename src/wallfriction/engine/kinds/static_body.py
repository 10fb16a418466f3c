"""The law of a grain against a body whose motion is prescribed on every axis (a plane, a
driven wall): the body's velocity ``B.static_v[j]`` is given (the static table: walls, then
planes), so only the grain takes the impulse and the Delassus block is the grain's diagonal
one. Shared by the grain-plane and grain-wall kinds, which differ only in their geometry.
"""

from wallfriction.engine.jit import kernel
from wallfriction.engine.kinds.common import (
    mark,
    one_grain_velocity,
    projection_excess,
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
    normal, rotation = C.normal, B.rotation
    sum_dv = 0.0
    sum_wp = 0.0
    for t in range(lo, hi):
        k = visit(act, t)
        ux, uy, uz = velocity(k, C, B)
        dx, dy, dz, dv2, wp2 = update_diag(k, normal[k, 0], normal[k, 1], normal[k, 2], ux, uy, uz, C,
                                           rotation)
        sum_dv += dv2
        sum_wp += wp2
        mark(act, k, dv2)
        push_grain(k, C, dx, dy, dz, B)  # the body's motion is prescribed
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


force = static_force


@kernel
def project(lo, hi, C, B, gap0, slop, P):
    """A Gauss-Seidel pass of the position projection over contacts [lo, hi), B holding
    displacements (engine/projection.py), with the normal Delassus term C.wn[k].
    Returns the largest excess found."""
    worst = 0.0
    for k in range(lo, hi):
        ux, uy, uz = velocity(k, C, B)
        excess = projection_excess(k, ux, uy, uz, C, gap0, C.wn[k], slop, P)
        if excess > 0.0:
            worst = max(worst, excess)
            apply(k, k + 1, C, P, B)
            P[k, 0], P[k, 1], P[k, 2] = 0.0, 0.0, 0.0
    return worst
