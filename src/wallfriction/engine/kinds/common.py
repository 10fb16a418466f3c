"""What the contact kinds share: the diagonal local solve, the active-set list and mark, and
the writing of one gathered contact.

A kind whose local Delassus block is diagonal in (n, t1, t2) (a grain against a grain or
against a body of prescribed motion) solves with :func:`update_diag`; a kind with a full 3x3
block (a body free along some axes) with local_coulomb.coulomb_general (kinds/free_wall.py).
"""

import math

from wallfriction.engine.cells import min_image
from wallfriction.engine.jit import kernel
from wallfriction.engine.local_coulomb import coulomb_diag_vec


@kernel
def visit(act, t):
    """The contact at position t of a sweep's range: t itself in a full sweep (``act`` None, or
    a full sweep of the active-set schedule), else entry t of the schedule's compact list of
    active contacts (engine/solver.py), so that a partial sweep never touches a quiet contact."""
    if act is None:
        return t
    if act.full:
        return t
    return act.idx[t]


@kernel
def mark(act, k, dv2):
    """After visiting contact k: it stays active when its change |W dP|^2 was above the
    schedule's threshold (nothing without a schedule)."""
    if act is not None:
        act.mask[k] = dv2 > act.thr2


@kernel
def update_diag(k, nx, ny, nz, ux, uy, uz, C, rotation):
    """Local solve of a diagonal-W contact in global components; writes P[k]. Returns the
    impulse change and this contact's terms of the Quad measure."""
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
def sphere_gap(x, i, centres, j, box, ri, rj):
    """Gap between grain i (radius ``ri``) and the sphere ``centres[j]`` (radius ``rj``, minimum
    image), with the distance and the separation vector from the sphere to the grain:
    (gap, dist, dx, dy, dz)."""
    dx = min_image(x[i, 0] - centres[j, 0], box[0])
    dy = min_image(x[i, 1] - centres[j, 1], box[1])
    dz = min_image(x[i, 2] - centres[j, 2], box[2])
    dist = math.sqrt(dx * dx + dy * dy + dz * dz)
    return dist - ri - rj, dist, dx, dy, dz


@kernel
def plane_gap(x, radius, i, pl_pt, pl_n, q):
    """Gap between grain i and plane q, with the plane's normal: (gap, nx, ny, nz)."""
    nx, ny, nz = pl_n[q, 0], pl_n[q, 1], pl_n[q, 2]
    gap = (
        (x[i, 0] - pl_pt[q, 0]) * nx + (x[i, 1] - pl_pt[q, 1]) * ny + (x[i, 2] - pl_pt[q, 2]) * nz
    ) - radius[i]
    return gap, nx, ny, nz


@kernel
def normal_speed(v, i, body_v, j, nx, ny, nz):
    """u_n at the start of the step: grain i's velocity less body j's (``body_v[j]``), along n."""
    return nx * (v[i, 0] - body_v[j, 0]) + ny * (v[i, 1] - body_v[j, 1]) + nz * (v[i, 2] - body_v[j, 2])


@kernel
def add_contact(out, k, pair, normal, gap, un0, step):
    """Contact k of the Geometry ``out``: ``pair`` (i, j, src), ``normal`` (nx, ny, nz);
    ``step``: (alert, h, theta)."""
    i, j, src = pair
    nx, ny, nz = normal
    _, h, theta = step
    out.ci[k] = i
    out.cj[k] = j
    out.src[k] = src
    cs_n = out.normal
    cs_n[k, 0] = nx
    cs_n[k, 1] = ny
    cs_n[k, 2] = nz
    out.gap[k] = gap
    # Gap prediction of the theta-method: g + (1 - theta) h u_n^begin must stay >= 0 at the
    # end of the step; an already negative prediction only asks u_n >= 0 (no push-back).
    g_pred = gap + (1.0 - theta) * h * un0
    out.bias[k] = max(0.0, g_pred) / (theta * h)


@kernel
def static_force(lo, hi, C, inv_h, F):
    """The force of the grains on the bodies of contacts [lo, hi), added to ``F`` (one row per
    body of the static table, walls then planes): -P / h per contact."""
    cj, P = C.cj, C.P
    for k in range(lo, hi):
        j = cj[k]
        for a in range(3):
            F[j, a] -= P[k, a] * inv_h


@kernel
def push_grain(k, C, px, py, pz, B):
    """Add the velocity change of impulse (px, py, pz) at contact k to its grain ``i``
    (dv = P / m, dw = -(r / I) n x P). Returns n x P, which a second grain takes too."""
    ci, normal = C.ci, C.normal
    v, w, inv_m, rot, rotation = B.v, B.w, B.inv_m, B.rot, B.rotation
    i = ci[k]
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
    return cx, cy, cz
