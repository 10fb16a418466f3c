"""Slow, obvious numpy references for the engine's kernels (no numba, no cleverness)."""

from __future__ import annotations

import itertools

import numpy as np


def min_image(d, box):
    d = np.array(d, dtype=float)
    for a in range(3):
        if box[a] > 0:
            d[..., a] -= box[a] * np.round(d[..., a] / box[a])
    return d


def pairs(pos, radius, n_grains, box, skin):
    """All candidate pairs by brute force over every pair of spheres."""
    out = set()
    for a, b in itertools.combinations(range(len(pos)), 2):
        if a >= n_grains and b >= n_grains:
            continue
        d = min_image(pos[b] - pos[a], box)
        if np.linalg.norm(d) < radius[a] + radius[b] + skin:
            out.add((a, b))
    return out


def project_disc(target, radius, n_grid=400):
    """Nearest point of a disc to ``target`` (2-vector) by scanning a dense polar grid."""
    if radius == 0.0:
        return np.zeros(2)
    rr = np.linspace(0.0, radius, n_grid)
    th = np.linspace(0.0, 2 * np.pi, 4 * n_grid, endpoint=False)
    R, T = np.meshgrid(rr, th)
    pts = np.stack([R * np.cos(T), R * np.sin(T)], -1).reshape(-1, 2)
    # the target itself, when inside, is the answer
    if np.linalg.norm(target) <= radius:
        return np.array(target, float)
    return pts[np.argmin(((pts - target) ** 2).sum(1))]


def coulomb_fixed_point(W, q, mu, iters=200000):
    """Local Coulomb solve by the projected fixed point on De Saxce's modified velocity."""
    rho = 1.0 / np.max(np.diag(W))
    P = np.zeros(3)
    for _ in range(iters):
        u = q + W @ P
        umod = u.copy()
        umod[0] += mu * np.hypot(u[1], u[2])
        new = project_cone(P - rho * umod, mu)
        if np.abs(new - P).sum() <= 1e-15 * (abs(new[0]) + 1e-300):
            return new
        P = new
    return P


def project_cone(p, mu):
    pn, pt = p[0], np.array(p[1:])
    t = np.linalg.norm(pt)
    if t <= mu * pn:
        return np.array(p, float)
    if mu * t <= -pn:
        return np.zeros(3)
    qn = (pn + mu * t) / (1 + mu * mu)
    return np.concatenate([[qn], pt * mu * qn / t])


def frame(n):
    """Rows n, t1, t2 of a local frame (any orthonormal completion)."""
    n = n / np.linalg.norm(n)
    a = np.array([1.0, 0, 0]) if abs(n[0]) < 0.57 else np.array([0, 1.0, 0])
    t1 = a - a.dot(n) * n
    t1 /= np.linalg.norm(t1)
    return np.stack([n, t1, np.cross(n, t1)])


def skew(n):
    return np.array([[0, -n[2], n[1]], [n[2], 0, -n[0]], [-n[1], n[0], 0]])


def dense_gauss_seidel(sim, sweeps=1, order=None, momentum=0.0, quads=None):
    """Assemble H, M^-1 and W = H M^-1 H^T densely for the simulation's current contacts and
    run ``sweeps`` Gauss-Seidel sweeps from the same warm start, each local problem solved by
    the fixed point. Must be called after ``_prepare_for_reference(sim)``.

    Degrees of freedom: per grain (v, w); per wall (v). Returns the impulses (nc, 3), global.
    ``order``: the contacts' visiting order in a sweep (default 0, 1, ..., nc - 1).
    ``momentum``: heavy-ball factor beta: after a sweep (not the last) whose Quad measure
    sqrt(sum_k |W_kk dP_k|^2 / sum_k |W_kk P_k|^2) did not rise, P <- P + beta (P - P_prev),
    with P_prev the previous sweep's output (the warm start before the first); after a rise,
    no push. ``quads``: a list that receives the Quad measure of every sweep.
    """
    cs = sim.cs
    n = cs.n
    ng, nw = sim.n_grains, sim.n_walls
    ndof = 6 * ng + 3 * nw
    minv = np.zeros(ndof)
    for i in range(ng):
        minv[6 * i : 6 * i + 3] = sim.inv_m[i]
        minv[6 * i + 3 : 6 * i + 6] = sim.rot[i] / sim.radius[i] if sim.rotation else 0.0
    for k in range(nw):
        minv[6 * ng + 3 * k : 6 * ng + 3 * k + 3] = sim.wall_invm[k]
    H = np.zeros((3 * n, ndof))
    const = np.zeros(3 * n)
    static_end = cs.kind_range("grain-wall")[1]  # planes and prescribed walls end here
    for k in range(n):
        i, j = cs.ci[k], cs.cj[k]
        nk = cs.normal[k]
        R = frame(nk)
        rows = slice(3 * k, 3 * k + 3)
        # u = v_i + r_i [n]x w_i - (other's velocity at the contact)
        H[rows, 6 * i : 6 * i + 3] = R
        H[rows, 6 * i + 3 : 6 * i + 6] = R @ (sim.radius[i] * skew(nk))
        if k < cs.n_gg:
            H[rows, 6 * j : 6 * j + 3] = -R
            H[rows, 6 * j + 3 : 6 * j + 6] = R @ (sim.radius[j] * skew(nk))
        elif k < static_end:
            const[rows] = -R @ sim.static_v[j]
        else:
            H[rows, 6 * ng + 3 * j : 6 * ng + 3 * j + 3] = -R
            # prescribed axes of a free wall keep their velocity: a constant term
            fixed = sim.wall_invm[j] == 0.0
            const[rows] = -R @ np.where(fixed, sim.wall_v[j], 0.0)
    W = H @ (minv[:, None] * H.T)
    # free velocities: current velocities minus the warm-start impulses' effect
    V = np.zeros(ndof)
    for i in range(ng):
        V[6 * i : 6 * i + 3] = sim.v[i]
        V[6 * i + 3 : 6 * i + 6] = sim.w[i]
    for k in range(nw):
        V[6 * ng + 3 * k : 6 * ng + 3 * k + 3] = np.where(sim.wall_invm[k] > 0, sim.wall_v[k], 0.0)
    P = np.zeros(3 * n)
    for k in range(n):
        P[3 * k : 3 * k + 3] = frame(cs.normal[k]) @ cs.impulse[k]
    u_free = H @ V + const - W @ P
    P_prev = P.copy()
    last = np.inf
    for sweep in range(sweeps):
        P_start = P.copy()
        for k in range(n) if order is None else order:
            rows = slice(3 * k, 3 * k + 3)
            Wkk = W[rows, rows]
            u = u_free[rows] + W[rows] @ P
            q = u - Wkk @ P[rows]
            q[0] += cs.bias[k]
            mu = cs.mu[k] if sim.rotation else 0.0
            p_loc = coulomb_fixed_point(Wkk, q, mu)
            P[rows] = p_loc
        dv2 = wp2 = 0.0
        for k in range(n):
            Wkk = W[3 * k : 3 * k + 3, 3 * k : 3 * k + 3]
            dv2 += np.sum((Wkk @ (P - P_start)[3 * k : 3 * k + 3]) ** 2)
            wp2 += np.sum((Wkk @ P[3 * k : 3 * k + 3]) ** 2)
        quad = np.sqrt(dv2 / (wp2 + n * 1e-20))
        if quads is not None:
            quads.append(quad)
        if momentum > 0.0 and sweep < sweeps - 1:
            if quad > last:
                P_prev = P.copy()
            else:
                P, P_prev = P + momentum * (P - P_prev), P.copy()
        last = quad
    out = np.zeros((n, 3))
    for k in range(n):
        out[k] = frame(cs.normal[k]).T @ P[3 * k : 3 * k + 3]
    return out



def contact_moments(sim):
    """Per-grain contact moments sum_c (x_c - x_g) (x) f_c,g by a Python loop over the last
    step's contacts: components xx, yy, zz, xz. Every contact acts on grain i with f = P / h at
    the point x_i - r_i n; a grain-grain contact acts on grain j too, with -f at the same point
    (x_c - x_j = r_j n, from the geometry of two touching spheres along n)."""
    c = sim.contact_arrays()
    comps = ((0, 0), (1, 1), (2, 2), (0, 2))
    out = np.zeros((sim.n_grains, 4))
    for k in range(len(c["i"])):
        i, j = int(c["i"][k]), int(c["j"][k])
        n = np.array(c["normal"][k])
        f = np.array(c["impulse"][k]) / sim.last_dt
        bodies = [(i, -sim.radius[i] * n, f)]
        if k < c["n_gg"]:
            bodies.append((j, sim.radius[j] * n, -f))
        for g, lever, force in bodies:
            for col, (a, b) in enumerate(comps):
                out[g, col] += lever[a] * force[b]
    return out


def stored_strain(pos, radius, lx, volume):
    """sum over every overlapping grain pair of overlap times centre distance, over ``volume``,
    by brute force over all pairs (minimum image along x only)."""
    d = pos[:, None, :] - pos[None, :, :]
    d[..., 0] -= lx * np.round(d[..., 0] / lx)
    dist = np.linalg.norm(d, axis=2)
    gap = dist - radius[:, None] - radius[None, :]
    upper = np.triu(np.ones_like(gap, dtype=bool), k=1)
    over = upper & (gap < 0)
    return float(np.sum(-gap[over] * dist[over]) / volume)
