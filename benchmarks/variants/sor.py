"""Over-relaxed NLGS: each local solution P* is taken as P + omega (P* - P), projected back onto
the Coulomb cone, before the bodies are updated. A fixed point of the relaxed sweep is a fixed
point of the plain one (P* = P), so the exact Coulomb law is kept at convergence."""

import math

from wallfriction.engine.jit import kernel
from wallfriction.engine.nlgs import _sweep_free, _update_diag


@kernel
def _relax(k, nx, ny, nz, px, py, pz, dx, dy, dz, P, mu, omega):
    """Relaxed impulse change from the plain one (dx, dy, dz); writes P[k]."""
    rx, ry, rz = px + omega * dx, py + omega * dy, pz + omega * dz
    rn = rx * nx + ry * ny + rz * nz
    if rn <= 0.0:
        rx, ry, rz = 0.0, 0.0, 0.0
    else:
        tx, ty, tz = rx - rn * nx, ry - rn * ny, rz - rn * nz
        tt = math.sqrt(tx * tx + ty * ty + tz * tz)
        lim = mu[k] * rn
        if tt > lim:
            s = lim / tt if tt > 0.0 else 0.0
            rx, ry, rz = rn * nx + s * tx, rn * ny + s * ty, rn * nz + s * tz
    P[k, 0], P[k, 1], P[k, 2] = rx, ry, rz
    return rx - px, ry - py, rz - pz


@kernel
def _sweep_relaxed(start, stop, static, ci, cj, normal, bias, wn, wt, inv_wn, inv_wt, mu, P, v, w,
                   radius, inv_m, rot, static_v, omega):
    sum_dv = 0.0
    sum_wp = 0.0
    for k in range(start, stop):
        i = ci[k]
        j = cj[k]
        nx, ny, nz = normal[k, 0], normal[k, 1], normal[k, 2]
        ri = radius[i]
        if static:
            ux, uy, uz = v[i, 0] - static_v[j, 0], v[i, 1] - static_v[j, 1], v[i, 2] - static_v[j, 2]
            ox, oy, oz = ri * w[i, 0], ri * w[i, 1], ri * w[i, 2]
        else:
            rj = radius[j]
            ux, uy, uz = v[i, 0] - v[j, 0], v[i, 1] - v[j, 1], v[i, 2] - v[j, 2]
            ox = ri * w[i, 0] + rj * w[j, 0]
            oy = ri * w[i, 1] + rj * w[j, 1]
            oz = ri * w[i, 2] + rj * w[j, 2]
        ux += ny * oz - nz * oy
        uy += nz * ox - nx * oz
        uz += nx * oy - ny * ox
        px, py, pz = P[k, 0], P[k, 1], P[k, 2]
        dx, dy, dz, dv2, wp2 = _update_diag(k, nx, ny, nz, ux, uy, uz, bias, wn, wt, inv_wn, inv_wt, mu,
                                            P, True)
        dx, dy, dz = _relax(k, nx, ny, nz, px, py, pz, dx, dy, dz, P, mu, omega)
        sum_dv += dv2 * omega * omega
        sum_wp += wp2
        mi = inv_m[i]
        v[i, 0] += dx * mi
        v[i, 1] += dy * mi
        v[i, 2] += dz * mi
        cx = ny * dz - nz * dy
        cy = nz * dx - nx * dz
        cz = nx * dy - ny * dx
        w[i, 0] -= rot[i] * cx
        w[i, 1] -= rot[i] * cy
        w[i, 2] -= rot[i] * cz
        if not static:
            mj = inv_m[j]
            v[j, 0] -= dx * mj
            v[j, 1] -= dy * mj
            v[j, 2] -= dz * mj
            w[j, 0] -= rot[j] * cx
            w[j, 1] -= rot[j] * cy
            w[j, 2] -= rot[j] * cz
    return sum_dv, sum_wp


@kernel
def solve_sor(n_gg, n_static, n, ci, cj, normal, bias, wn, wt, inv_wn, inv_wt, mu, P, v, w, radius,
              inv_m, rot, static_v, wall_v, wall_invm, frame, W, Winv, rotation, tol, max_sweeps,
              history, omega):
    """Frictional scenes only (rotation True). Returns (sweeps, quad)."""
    quad = 0.0
    sweeps = 0
    while sweeps < max_sweeps:
        a1, b1 = _sweep_relaxed(0, n_gg, False, ci, cj, normal, bias, wn, wt, inv_wn, inv_wt, mu, P, v,
                                w, radius, inv_m, rot, static_v, omega)
        a2, b2 = _sweep_relaxed(n_gg, n_static, True, ci, cj, normal, bias, wn, wt, inv_wn, inv_wt, mu,
                                P, v, w, radius, inv_m, rot, static_v, omega)
        a3, b3 = _sweep_free(n_static, n, ci, cj, normal, bias, mu, P, v, w, radius, inv_m, rot,
                             wall_v, wall_invm, frame, W, Winv, rotation)
        sweeps += 1
        s = b1 + b2 + b3
        quad = math.sqrt((a1 + a2 + a3) / s) if s > 0.0 else 0.0
        if history.shape[0] >= sweeps:
            history[sweeps - 1] = quad
        if not math.isfinite(quad) or quad < tol:
            break
    return sweeps, quad
