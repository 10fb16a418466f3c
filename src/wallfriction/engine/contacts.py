"""Per-step contact constraints, built from the persistent candidate pairs.

Persistent data (kept between steps, keyed by pair identity): the candidate pairs and their
impulses, stored in the global frame. Transient data (rebuilt every step): the active contacts
(gap below the alert distance), their normals, gap terms, local Delassus blocks and the
warm-start impulse re-projected onto the new frame.

Contact convention: body ``i`` is always a grain; the other body ``j`` is a grain, a wall or a
plane. The normal ``n`` points from the other body towards grain ``i``; ``u`` is the velocity
of ``i`` relative to the other body at the contact point (u_n > 0 separates; a wall's or a
plane's velocity is its translation velocity, neither rotates); the impulse ``P``
acts on ``i`` and ``-P`` on the other body. For grain i the lever arm is ``-r_i n``, so

    u = v_i - v_j + n x (r_i w_i + r_j w_j),   dv_i = P / m_i,   dw_i = -(r_i / I_i) n x P.

Transient contacts are ordered by kind: grain-grain in ``[0, n_gg)``, grain-static (planes
and walls whose motion is prescribed on every axis) in ``[n_gg, n_static)``, grain-free-wall in
``[n_static, n_contacts)``. Static bodies are indexed in a table of walls then planes.
"""

import math

import numpy as np

from wallfriction.engine.cells import min_image
from wallfriction.engine.jit import kernel
from wallfriction.engine.local_coulomb import tangent_frame
from wallfriction.engine.state import Contacts, Geometry

KIND_GRAIN_GRAIN = 0
KIND_STATIC = 1
KIND_FREE_WALL = 2


class ContactSet:
    """Transient contact arrays with capacity ``cap`` (views of length ``n`` are used)."""

    def __init__(self, cap: int):
        cap = max(int(cap), 1)
        self.cap = cap
        self.ci = np.zeros(cap, np.int64)
        self.cj = np.zeros(cap, np.int64)
        self.src = np.zeros(cap, np.int64)  # index of the pair in its group
        self.normal = np.zeros((cap, 3))
        self.gap = np.zeros(cap)
        self.bias = np.zeros(cap)
        self.wn = np.zeros(cap)
        self.wt = np.zeros(cap)
        self.inv_wn = np.zeros(cap)
        self.inv_wt = np.zeros(cap)
        self.mu = np.zeros(cap)
        self.impulse = np.zeros((cap, 3))
        # Local frame and Delassus block of free-wall contacts (index k - n_static).
        self.frame = np.zeros((cap, 3, 3))
        self.W = np.zeros((cap, 3, 3))
        self.Winv = np.zeros((cap, 3, 3))
        self.n_gg = 0
        self.n_static = 0
        self.n = 0

    def geometry(self) -> Geometry:
        """The arrays that gather writes and partition_domains reorders (engine/state.py)."""
        return Geometry(self.ci, self.cj, self.src, self.normal, self.gap, self.bias)

    def contacts(self, ci=None, cj=None) -> Contacts:
        """The solve's view of the set (engine/state.py); ``ci``, ``cj``: the bodies renumbered,
        for the slab-ordered solve."""
        return Contacts(self.n_gg, self.n_static, self.n, self.ci if ci is None else ci,
                        self.cj if cj is None else cj, self.normal, self.bias, self.wn, self.wt,
                        self.inv_wn, self.inv_wt, self.mu, self.impulse, self.frame, self.W, self.Winv)


@kernel
def _add(out, k, pair, normal, gap, un0, step):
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
def gather(x, v, radius, pairs, obstacles, box, step, out):
    """Active contacts (gap < alert) in kind order, written into the Geometry ``out``.

    ``pairs``: the candidate Pairs; ``obstacles``: the walls' spheres and the planes
    (engine/state.py); ``step``: (alert, h, theta). Returns (n_gg, n_planes_end, n_static,
    n): grain-grain, then planes up to ``n_planes_end``, then prescribed walls up to
    ``n_static``, then free walls.
    """
    gg_a, gg_b, gw_g, gw_s, gp_g, gp_p = pairs
    ws_pos, ws_r, ws_wall, wall_v, wall_is_free, n_walls, pl_pt, pl_n, pl_v = obstacles
    alert = step[0]
    k = 0
    for p in range(gg_a.shape[0]):
        i = gg_b[p]  # normal from a to b: b is the contact's grain i
        j = gg_a[p]
        dx = min_image(x[i, 0] - x[j, 0], box[0])
        dy = min_image(x[i, 1] - x[j, 1], box[1])
        dz = min_image(x[i, 2] - x[j, 2], box[2])
        dist = math.sqrt(dx * dx + dy * dy + dz * dz)
        gap = dist - radius[i] - radius[j]
        if gap < alert:
            inv = 1.0 / dist
            nx, ny, nz = dx * inv, dy * inv, dz * inv
            un0 = nx * (v[i, 0] - v[j, 0]) + ny * (v[i, 1] - v[j, 1]) + nz * (v[i, 2] - v[j, 2])
            _add(out, k, (i, j, p), (nx, ny, nz), gap, un0, step)
            k += 1
    n_gg = k
    for p in range(gp_g.shape[0]):
        i = gp_g[p]
        q = gp_p[p]
        nx, ny, nz = pl_n[q, 0], pl_n[q, 1], pl_n[q, 2]
        gap = (
            (x[i, 0] - pl_pt[q, 0]) * nx + (x[i, 1] - pl_pt[q, 1]) * ny + (x[i, 2] - pl_pt[q, 2]) * nz
        ) - radius[i]
        if gap < alert:
            un0 = nx * (v[i, 0] - pl_v[q, 0]) + ny * (v[i, 1] - pl_v[q, 1]) + nz * (v[i, 2] - pl_v[q, 2])
            _add(out, k, (i, n_walls + q, p), (nx, ny, nz), gap, un0, step)
            k += 1
    n_planes_end = k
    n_static = k
    for free_pass in (False, True):
        if free_pass:
            n_static = k
        for p in range(gw_g.shape[0]):
            s = gw_s[p]
            wl = ws_wall[s]
            if wall_is_free[wl] != free_pass:
                continue
            i = gw_g[p]
            dx = min_image(x[i, 0] - ws_pos[s, 0], box[0])
            dy = min_image(x[i, 1] - ws_pos[s, 1], box[1])
            dz = min_image(x[i, 2] - ws_pos[s, 2], box[2])
            dist = math.sqrt(dx * dx + dy * dy + dz * dz)
            gap = dist - radius[i] - ws_r[s]
            if gap < alert:
                inv = 1.0 / dist
                nx, ny, nz = dx * inv, dy * inv, dz * inv
                un0 = (
                    nx * (v[i, 0] - wall_v[wl, 0])
                    + ny * (v[i, 1] - wall_v[wl, 1])
                    + nz * (v[i, 2] - wall_v[wl, 2])
                )
                _add(out, k, (i, wl, p), (nx, ny, nz), gap, un0, step)
                k += 1
    return n_gg, n_planes_end, n_static, k


@kernel
def delassus(C, B, grain_mu, static_mu):
    """Local Delassus blocks and friction of the Contacts ``C`` (written into it), for the
    Bodies ``B``. For a solid sphere r^2 / I = 5 / (2 m), so w_t = 7 / (2 m)."""
    n_gg, n_static, ci, cj, normal = C.n_gg, C.n_static, C.ci, C.cj, C.normal
    wn, wt, inv_wn, inv_wt, mu, frame, W, Winv = C.wn, C.wt, C.inv_wn, C.inv_wt, C.mu, C.frame, C.W, C.Winv
    inv_m, rot, radius, wall_invm = B.inv_m, B.rot, B.radius, B.wall_invm
    for k in range(C.n):
        i = ci[k]
        j = cj[k]
        wn[k] = inv_m[i]
        wt[k] = inv_m[i] + rot[i] * radius[i]
        if k < n_gg:
            wn[k] += inv_m[j]
            wt[k] += inv_m[j] + rot[j] * radius[j]
            mu[k] = grain_mu
        else:
            mu[k] = static_mu[j]
        inv_wn[k] = 1.0 / wn[k]
        inv_wt[k] = 1.0 / wt[k]
        if k >= n_static:
            # Grain part diagonal in (n, t1, t2); the wall adds R diag(1/M_axis) R^T.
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
def warm_start(C, src, stored, n_gp_active_end, use):
    """Take the stored global impulse of each pair, made admissible in the new frame, into
    ``C.P`` (zero when not ``use``). ``stored``: the pair groups' impulses (P_gg, P_gw, P_gp);
    ``n_gp_active_end`` is the end of the plane block inside the static range, so that the
    stored impulse is read from the right pair group.
    """
    n_gg, normal, mu, P = C.n_gg, C.normal, C.mu, C.P
    P_gg, P_gw, P_gp = stored
    for k in range(C.n):
        if not use:
            P[k, 0] = 0.0
            P[k, 1] = 0.0
            P[k, 2] = 0.0
            continue
        s = src[k]
        if k < n_gg:
            px, py, pz = P_gg[s, 0], P_gg[s, 1], P_gg[s, 2]
        elif k < n_gp_active_end:
            px, py, pz = P_gp[s, 0], P_gp[s, 1], P_gp[s, 2]
        else:
            px, py, pz = P_gw[s, 0], P_gw[s, 1], P_gw[s, 2]
        nx, ny, nz = normal[k, 0], normal[k, 1], normal[k, 2]
        pn = px * nx + py * ny + pz * nz
        if pn <= 0.0:
            P[k, 0] = 0.0
            P[k, 1] = 0.0
            P[k, 2] = 0.0
            continue
        tx, ty, tz = px - pn * nx, py - pn * ny, pz - pn * nz
        tn = math.sqrt(tx * tx + ty * ty + tz * tz)
        lim = mu[k] * pn
        if tn > lim:
            scale = lim / tn
            tx *= scale
            ty *= scale
            tz *= scale
        P[k, 0] = pn * nx + tx
        P[k, 1] = pn * ny + ty
        P[k, 2] = pn * nz + tz


@kernel
def store(C, src, stored, n_gp_active_end):
    """The step's impulses ``C.P`` back onto their pair groups ``stored`` (P_gg, P_gw, P_gp)."""
    n_gg, n, P = C.n_gg, C.n, C.P
    P_gg, P_gw, P_gp = stored
    P_gg[:] = 0.0
    P_gw[:] = 0.0
    P_gp[:] = 0.0
    for k in range(n):
        s = src[k]
        if k < n_gg:
            P_gg[s, :] = P[k, :]
        elif k < n_gp_active_end:
            P_gp[s, :] = P[k, :]
        else:
            P_gw[s, :] = P[k, :]


@kernel
def partition_domains(counts, geo, slab, x, radius, slabs, bounds):
    """Order the contacts (the Geometry ``geo``) for a sweep split into ``n_dom`` slabs along x
    (in place). ``counts``: (n_gg, n_planes_end, n_static); ``slabs``: (origin, length, n_dom,
    split_interfaces).

    A grain belongs to the slab holding its centre (``slab``, per grain). Grain-grain contacts are ordered
    [slab 0 | ... | slab n_dom - 1 | boundary 0 | ... | boundary n_dom - 1]: an interface
    contact (joining grains of two slabs) goes with the slab boundary nearest to its contact
    point, boundary b lying at origin + b length / n_dom (x periodic: boundary 0 is also the
    far end). Plane and prescribed-wall contacts (one grain each) are ordered by slab within
    their own ranges, so the kind ranges are unchanged. Contacts of different slabs share no
    moving body, nor do contacts of different boundaries when a slab is wider than two grain
    diameters (``split_interfaces``; otherwise every interface contact is put at boundary 0).
    The order within a class is kept (a stable counting sort): the result depends on the
    slab count, never on the threads.

    ``bounds`` (length 4 n_dom + 3) receives the class starts, each range followed by its end:
    grain-grain classes at [0, 2 n_dom], planes at [2 n_dom + 1, 3 n_dom + 1], prescribed walls
    at [3 n_dom + 2, 4 n_dom + 2].
    """
    n_gg, n_planes_end, n_static = counts
    origin, length, n_dom, split_interfaces = slabs
    ci, cj, src, normal, gap, bias = geo
    key = np.empty(n_static, np.int64)
    for k in range(n_gg):
        i = ci[k]
        a = slab[i]
        b = slab[cj[k]]
        if a == b:
            key[k] = a
        elif split_interfaces:
            xc = x[i, 0] - radius[i] * normal[k, 0]
            t = (xc - origin) / length * n_dom
            key[k] = n_dom + int(math.floor(t + 0.5)) % n_dom
        else:
            key[k] = n_dom
    for k in range(n_gg, n_static):
        key[k] = slab[ci[k]]
    ranges = ((0, n_gg, 0, 2 * n_dom), (n_gg, n_planes_end, 2 * n_dom + 1, n_dom),
              (n_planes_end, n_static, 3 * n_dom + 2, n_dom))
    for r in ranges:
        lo, hi, b0, nc = r
        count = np.zeros(nc + 1, np.int64)
        for k in range(lo, hi):
            count[key[k] + 1] += 1
        for c in range(nc):
            count[c + 1] += count[c]
        for c in range(nc + 1):
            bounds[b0 + c] = lo + count[c]
        m = hi - lo
        if m == 0:
            continue
        perm = np.empty(m, np.int64)
        for k in range(lo, hi):
            c = key[k]
            perm[count[c]] = k
            count[c] += 1
        t_ci = ci[lo:hi].copy()
        t_cj = cj[lo:hi].copy()
        t_src = src[lo:hi].copy()
        t_n = normal[lo:hi].copy()
        t_gap = gap[lo:hi].copy()
        t_b = bias[lo:hi].copy()
        for q in range(m):
            p = perm[q] - lo
            ci[lo + q] = t_ci[p]
            cj[lo + q] = t_cj[p]
            src[lo + q] = t_src[p]
            normal[lo + q, 0] = t_n[p, 0]
            normal[lo + q, 1] = t_n[p, 1]
            normal[lo + q, 2] = t_n[p, 2]
            gap[lo + q] = t_gap[p]
            bias[lo + q] = t_b[p]
