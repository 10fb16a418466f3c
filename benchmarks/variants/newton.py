"""NLGS with nonsmooth Newton steps on the Alart-Curnier function, GMRES inner solve.

The one-step contact problem is F(P) = 0 with, per contact (global components, rho_n = 1/W_nn,
rho_t = 1/W_tt, U = W P + q the contact velocity with the gap-predicting bias in its normal part):

    xi = P - rho U (rho_n on the normal part, rho_t on the tangential part)
    F  = P                                 open      (xi_n <= 0)
    F  = P - xi = rho U                    sticking  (|xi_t| <= mu xi_n)
    F  = P - xi_n n - mu xi_n t            sliding   (t = xi_t / |xi_t|)

which is the exact Signorini-Coulomb law (Alart and Curnier's augmented Lagrangian form), not a
convex relaxation. Its generalized Jacobian J = dF/dP is applied matrix-free: W x is one
impulse application to zeroed body velocities and one read of the contact velocities. A Newton
step solves J d = -F by GMRES(m), right-preconditioned by a few linear Gauss-Seidel sweeps on
J (the 3x3 diagonal blocks of J inverted exactly; with rho = 1 / diag W they are the identity
for every contact whose Delassus block is diagonal), with a backtracking line search on |F|.

Unlike the active-set CG of active_cg.py, the active set is the one of the augmented point xi
(read off impulses and velocities together), sliding contacts get their full tangential
Jacobian, and the inner solve is preconditioned. The hybrid runs ``pre`` NLGS sweeps (heavy-ball
momentum 0.9, engine/momentum.py, when ``beta`` > 0), then alternates one Newton step with
``every`` plain sweeps; the stopping test stays the Quad measure of a sweep, as for every
other variant.
"""

import math

import numpy as np

from wallfriction.engine.contacts import _inverse3
from wallfriction.engine.jit import kernel
from wallfriction.engine.momentum import solve_momentum
from wallfriction.engine.nlgs import (
    _stop,
    apply_contact_impulse,
    apply_impulses,
    contact_velocity,
    quad_measure,
    sweep_serial,
)


@kernel
def _global_blocks(n_gg, n_static, n, normal, wn, wt, frame, W, out):
    """The contact's 3x3 Delassus block in global components."""
    for k in range(n):
        if k < n_static:
            for a in range(3):
                for b in range(3):
                    out[k, a, b] = (wn[k] - wt[k]) * normal[k, a] * normal[k, b] + (wt[k] if a == b else 0.0)
        else:
            f = frame[k]
            for a in range(3):
                for b in range(3):
                    s = 0.0
                    for c in range(3):
                        for e in range(3):
                            s += f[c, a] * W[k, c, e] * f[e, b]
                    out[k, a, b] = s


@kernel
def scaling(n, normal, Wg, rho):
    """rho_n = 1 / W_nn and rho_t = 1 / (mean tangential diagonal of W), per contact."""
    for k in range(n):
        wnn = 0.0
        tr = 0.0
        for a in range(3):
            tr += Wg[k, a, a]
            for b in range(3):
                wnn += normal[k, a] * Wg[k, a, b] * normal[k, b]
        rho[k, 0] = 1.0 / wnn
        rho[k, 1] = 2.0 / (tr - wnn)


@kernel
def _row(k, state, nrm, rho, geo, x0, x1, x2, y0, y1, y2):
    """(J x)_k from x_k and y_k = (W x)_k. state: 0 open, 1 sticking, 2 sliding."""
    s = state[k]
    if s == 0:
        return x0, x1, x2
    nx, ny, nz = nrm[k, 0], nrm[k, 1], nrm[k, 2]
    rn, rt = rho[k, 0], rho[k, 1]
    yn = y0 * nx + y1 * ny + y2 * nz
    yt0, yt1, yt2 = y0 - yn * nx, y1 - yn * ny, y2 - yn * nz
    if s == 1:
        return rn * yn * nx + rt * yt0, rn * yn * ny + rt * yt1, rn * yn * nz + rt * yt2
    xn = x0 * nx + x1 * ny + x2 * nz
    dn = xn - rn * yn
    d0 = x0 - xn * nx - rt * yt0
    d1 = x1 - xn * ny - rt * yt1
    d2 = x2 - xn * nz - rt * yt2
    mu, ratio = geo[k, 0], geo[k, 1]
    t0, t1, t2 = geo[k, 2], geo[k, 3], geo[k, 4]
    td = t0 * d0 + t1 * d1 + t2 * d2
    return (x0 - dn * nx - mu * dn * t0 - ratio * (d0 - td * t0),
            x1 - dn * ny - mu * dn * t1 - ratio * (d1 - td * t1),
            x2 - dn * nz - mu * dn * t2 - ratio * (d2 - td * t2))


@kernel
def residual(n_gg, n_static, n, ci, cj, normal, bias, mu, P, v, w, radius, static_v, wall_v, rotation,
             rho, state, geo, F):
    """F(P) into F, the active set and slide geometry into state / geo. Returns |F|^2."""
    total = 0.0
    for k in range(n):
        nx, ny, nz = normal[k, 0], normal[k, 1], normal[k, 2]
        ux, uy, uz = contact_velocity(k, n_gg, n_static, ci, cj, normal, v, w, radius, static_v, wall_v,
                                      rotation)
        un = ux * nx + uy * ny + uz * nz
        tx, ty, tz = ux - un * nx, uy - un * ny, uz - un * nz
        un += bias[k]
        px, py, pz = P[k, 0], P[k, 1], P[k, 2]
        pn = px * nx + py * ny + pz * nz
        rn, rt = rho[k, 0], rho[k, 1]
        xn = pn - rn * un
        x0 = px - pn * nx - rt * tx
        x1 = py - pn * ny - rt * ty
        x2 = pz - pn * nz - rt * tz
        xt = math.sqrt(x0 * x0 + x1 * x1 + x2 * x2)
        m = mu[k] if rotation else 0.0
        if xn <= 0.0:
            state[k] = 0
            f0, f1, f2 = px, py, pz
        elif xt <= m * xn:
            state[k] = 1
            f0, f1, f2 = rn * un * nx + rt * tx, rn * un * ny + rt * ty, rn * un * nz + rt * tz
        else:
            state[k] = 2
            geo[k, 0] = m
            geo[k, 1] = m * xn / xt
            geo[k, 2], geo[k, 3], geo[k, 4] = x0 / xt, x1 / xt, x2 / xt
            s = m * xn / xt
            f0 = px - xn * nx - s * x0
            f1 = py - xn * ny - s * x1
            f2 = pz - xn * nz - s * x2
        F[k, 0], F[k, 1], F[k, 2] = f0, f1, f2
        total += f0 * f0 + f1 * f1 + f2 * f2
    return total


@kernel
def _jacobian(n_gg, n_static, n, ci, cj, normal, x, inv_m, rot, radius, wall_invm, rotation, rho, state,
              geo, dv, dw, dwall, zero_static, out):
    """out = J x (matrix-free)."""
    dv[:] = 0.0
    dw[:] = 0.0
    dwall[:] = 0.0
    apply_impulses(n_gg, n_static, n, ci, cj, normal, x, dv, dw, inv_m, rot, dwall, wall_invm, rotation)
    for k in range(n):
        y0, y1, y2 = contact_velocity(k, n_gg, n_static, ci, cj, normal, dv, dw, radius, zero_static, dwall,
                                      rotation)
        out[k, 0], out[k, 1], out[k, 2] = _row(k, state, normal, rho, geo, x[k, 0], x[k, 1], x[k, 2],
                                               y0, y1, y2)


@kernel
def _block_inverses(n, normal, rho, state, geo, Wg, Jinv):
    """Inverse of each contact's 3x3 block of J (rows of _row applied to the unit vectors)."""
    J = np.zeros((3, 3))
    for k in range(n):
        for b in range(3):
            e0, e1, e2 = (1.0 if b == 0 else 0.0), (1.0 if b == 1 else 0.0), (1.0 if b == 2 else 0.0)
            r0, r1, r2 = _row(k, state, normal, rho, geo, e0, e1, e2, Wg[k, 0, b], Wg[k, 1, b], Wg[k, 2, b])
            J[0, b], J[1, b], J[2, b] = r0, r1, r2
        _inverse3(J, Jinv[k])


@kernel
def _dot(a, b):
    s = 0.0
    for k in range(a.shape[0]):
        s += a[k, 0] * b[k, 0] + a[k, 1] * b[k, 1] + a[k, 2] * b[k, 2]
    return s


@kernel
def _axpy(alpha, x, y):
    """y += alpha x"""
    for k in range(x.shape[0]):
        y[k, 0] += alpha * x[k, 0]
        y[k, 1] += alpha * x[k, 1]
        y[k, 2] += alpha * x[k, 2]


@kernel
def _gs_precondition(n_gg, n_static, n, ci, cj, normal, r, inv_m, rot, radius, wall_invm, rotation, rho,
                     state, geo, Jinv, sweeps, dv, dw, dwall, zero_static, z):
    """z ~ J^-1 r by ``sweeps`` linear Gauss-Seidel sweeps from z = 0 (a fixed linear map)."""
    z[:] = 0.0
    dv[:] = 0.0
    dw[:] = 0.0
    dwall[:] = 0.0
    for _ in range(sweeps):
        for k in range(n):
            y0, y1, y2 = contact_velocity(k, n_gg, n_static, ci, cj, normal, dv, dw, radius, zero_static,
                                          dwall, rotation)
            j0, j1, j2 = _row(k, state, normal, rho, geo, z[k, 0], z[k, 1], z[k, 2], y0, y1, y2)
            e0, e1, e2 = r[k, 0] - j0, r[k, 1] - j1, r[k, 2] - j2
            B = Jinv[k]
            d0 = B[0, 0] * e0 + B[0, 1] * e1 + B[0, 2] * e2
            d1 = B[1, 0] * e0 + B[1, 1] * e1 + B[1, 2] * e2
            d2 = B[2, 0] * e0 + B[2, 1] * e1 + B[2, 2] * e2
            z[k, 0] += d0
            z[k, 1] += d1
            z[k, 2] += d2
            apply_contact_impulse(k, n_gg, n_static, ci, cj, normal, d0, d1, d2, dv, dw, inv_m, rot, dwall,
                                  wall_invm, rotation)


@kernel
def newton_step(n_gg, n_static, n, ci, cj, normal, bias, wn, wt, mu, P, v, w, radius, inv_m, rot, static_v,
                wall_v, wall_invm, frame, W, rotation, m, prec_sweeps, krylov_tol):
    """One Newton step with GMRES(m) (one cycle) and line search, in place.
    Returns (|F| before, |F| after, GMRES iterations, GMRES relative residual)."""
    Wg = np.zeros((n, 3, 3))
    _global_blocks(n_gg, n_static, n, normal, wn, wt, frame, W, Wg)
    rho = np.zeros((n, 2))
    scaling(n, normal, Wg, rho)
    state = np.zeros(n, np.int64)
    geo = np.zeros((n, 5))
    F = np.zeros((n, 3))
    f2 = residual(n_gg, n_static, n, ci, cj, normal, bias, mu, P, v, w, radius, static_v, wall_v, rotation,
                  rho, state, geo, F)
    f0 = math.sqrt(f2)
    Jinv = np.zeros((n, 3, 3))
    _block_inverses(n, normal, rho, state, geo, Wg, Jinv)
    dv = np.zeros_like(v)
    dw = np.zeros_like(w)
    dwall = np.zeros_like(wall_v)
    zs = np.zeros_like(static_v)
    # GMRES on J M^-1 t = -F, d = M^-1 t (right preconditioning), from t = 0.
    V = np.zeros((m + 1, n, 3))
    H = np.zeros((m + 1, m))
    cs = np.zeros(m)
    sn = np.zeros(m)
    g = np.zeros(m + 1)
    for k in range(n):
        for a in range(3):
            V[0, k, a] = -F[k, a] / f0
    g[0] = f0
    z = np.zeros((n, 3))
    q = np.zeros((n, 3))
    it = 0
    for j in range(m):
        _gs_precondition(n_gg, n_static, n, ci, cj, normal, V[j], inv_m, rot, radius, wall_invm, rotation,
                         rho, state, geo, Jinv, prec_sweeps, dv, dw, dwall, zs, z)
        _jacobian(n_gg, n_static, n, ci, cj, normal, z, inv_m, rot, radius, wall_invm, rotation, rho, state,
                  geo, dv, dw, dwall, zs, q)
        for i in range(j + 1):  # modified Gram-Schmidt
            H[i, j] = _dot(q, V[i])
            _axpy(-H[i, j], V[i], q)
        H[j + 1, j] = math.sqrt(_dot(q, q))
        if H[j + 1, j] > 0.0:
            V[j + 1] = q / H[j + 1, j]
        for i in range(j):
            a, b = H[i, j], H[i + 1, j]
            H[i, j] = cs[i] * a + sn[i] * b
            H[i + 1, j] = -sn[i] * a + cs[i] * b
        a, b = H[j, j], H[j + 1, j]
        r = math.sqrt(a * a + b * b)
        cs[j], sn[j] = a / r, b / r
        H[j, j] = r
        H[j + 1, j] = 0.0
        g[j + 1] = -sn[j] * g[j]
        g[j] = cs[j] * g[j]
        it = j + 1
        if abs(g[j + 1]) <= krylov_tol * f0:
            break
    y = np.zeros(it)
    for i in range(it - 1, -1, -1):
        s = g[i]
        for c in range(i + 1, it):
            s -= H[i, c] * y[c]
        y[i] = s / H[i, i]
    t = np.zeros((n, 3))
    for i in range(it):
        _axpy(y[i], V[i], t)
    d = np.zeros((n, 3))
    _gs_precondition(n_gg, n_static, n, ci, cj, normal, t, inv_m, rot, radius, wall_invm, rotation, rho,
                     state, geo, Jinv, prec_sweeps, dv, dw, dwall, zs, d)
    # body velocity change of the full step: dv, dw, dwall from M^-1 H d
    dv[:] = 0.0
    dw[:] = 0.0
    dwall[:] = 0.0
    apply_impulses(n_gg, n_static, n, ci, cj, normal, d, dv, dw, inv_m, rot, dwall, wall_invm, rotation)
    P0 = P[:n].copy()
    v0, w0, wall0 = v.copy(), w.copy(), wall_v.copy()
    alpha = 1.0
    f_new = f0
    for _ in range(6):
        P[:n] = P0 + alpha * d
        v[:] = v0 + alpha * dv
        w[:] = w0 + alpha * dw
        wall_v[:] = wall0 + alpha * dwall
        f_new = math.sqrt(residual(n_gg, n_static, n, ci, cj, normal, bias, mu, P, v, w, radius, static_v,
                                   wall_v, rotation, rho, state, geo, F))
        if f_new < (1.0 - 1e-4 * alpha) * f0:
            break
        alpha *= 0.5
    else:  # no decrease: keep the old point
        P[:n] = P0
        v[:], w[:], wall_v[:] = v0, w0, wall0
        f_new = f0
    return f0, f_new, it, abs(g[it]) / f0


@kernel
def solve_newton(n_gg, n_static, n, ci, cj, normal, bias, wn, wt, inv_wn, inv_wt, mu, P, v, w, radius,
                 inv_m, rot, static_v, wall_v, wall_invm, frame, W, Winv, rotation, tol, max_sweeps, history,
                 pre, every, m, prec_sweeps, beta):
    """``pre`` NLGS sweeps (momentum ``beta``), then one Newton step per ``every`` plain sweeps.
    Returns (sweeps, quad, Newton steps, GMRES iterations)."""
    sweeps = 0
    quad = 0.0
    if pre > 0:
        if beta > 0.0:
            sweeps, quad = solve_momentum(n_gg, n_static, n, ci, cj, normal, bias, wn, wt, inv_wn, inv_wt, mu,
                                          P, v, w, radius, inv_m, rot, static_v, wall_v, wall_invm, frame, W,
                                          Winv, rotation, tol, pre, history, np.zeros(7, np.int64), 1, None,
                                          beta)
        else:
            for _ in range(pre):
                a, b = sweep_serial(n_gg, n_static, n, ci, cj, normal, bias, wn, wt, inv_wn, inv_wt, mu, P,
                                    v, w, radius, inv_m, rot, static_v, wall_v, wall_invm, frame, W, Winv,
                                    rotation, None)
                sweeps += 1
                quad = quad_measure(a, b, n)
                if _stop(history, sweeps, quad, tol):
                    break
        if quad < tol:
            return sweeps, quad, 0, 0
    steps = 0
    krylov = 0
    while sweeps < max_sweeps:
        if (sweeps - pre) % every == 0:
            _, _, it, _ = newton_step(n_gg, n_static, n, ci, cj, normal, bias, wn, wt, mu, P, v, w, radius,
                                      inv_m, rot, static_v, wall_v, wall_invm, frame, W, rotation, m,
                                      prec_sweeps, 1e-3)
            steps += 1
            krylov += it
        a, b = sweep_serial(n_gg, n_static, n, ci, cj, normal, bias, wn, wt, inv_wn, inv_wt, mu, P, v, w,
                            radius, inv_m, rot, static_v, wall_v, wall_invm, frame, W, Winv, rotation, None)
        sweeps += 1
        quad = quad_measure(a, b, n)
        if _stop(history, sweeps, quad, tol):
            break
    return sweeps, quad, steps, krylov
