"""Local solves of the inelastic Signorini-Coulomb problem at one contact.

In the local frame (n, t1, t2) of a contact, with the other contacts' impulses frozen, the
relative velocity at the end of the step is affine in the contact impulse P:

    u = q + W P,        q = u_free + b e_n

where W is the 3x3 local Delassus block and ``b = max(0, g_pred) / (theta h)`` the gap term
(an open gap may close within the step, an existing penetration is never pushed back).
The inelastic Coulomb law asks for P in the cone K = {|P_t| <= mu P_n} with

    u_n >= 0,  P_n u_n = 0,  and  u_t = 0 if |P_t| < mu P_n,  else u_t = -lambda P_t, lambda >= 0.

Two exact solvers live side by side: a closed form for a diagonal W = diag(wn, wt, wt)
(sphere-sphere, sphere-plane, sphere-prescribed wall), and a general one for a full symmetric
positive definite W (a sphere against a wall that is free along some axes).
"""

import math

import numpy as np

from wallfriction.engine.jit import kernel

# Angular scan used to bracket the sliding direction in the general solve.
_N_SCAN = 32
_N_BISECT = 48


@kernel
def coulomb_diag(qn, qt1, qt2, inv_wn, inv_wt, mu):
    """Exact solve for W = diag(wn, wt, wt), given 1/wn and 1/wt. Returns (Pn, Pt1, Pt2).

    With a diagonal W the normal and tangential parts decouple: P_n = max(0, -q_n / wn), and
    P_t is the projection of the stick impulse -q_t / wt onto the disc of radius mu P_n. The
    square root is taken only when the contact slides.
    """
    if qn >= 0.0:
        return 0.0, 0.0, 0.0
    pn = -qn * inv_wn
    p1 = -qt1 * inv_wt
    p2 = -qt2 * inv_wt
    norm2 = p1 * p1 + p2 * p2
    limit = mu * pn
    if norm2 > limit * limit:
        s = limit / math.sqrt(norm2)
        p1 *= s
        p2 *= s
    return pn, p1, p2


@kernel
def coulomb_diag_vec(qn, qx, qy, qz, inv_wn, inv_wt, mu):
    """:func:`coulomb_diag` with the tangential part given as a 3-vector in the tangent plane.

    The diagonal solve is isotropic in that plane, so no tangent basis is needed; this is the
    form the sweeps use. Returns (Pn, Ptx, Pty, Ptz).
    """
    if qn >= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    pn = -qn * inv_wn
    tx = -qx * inv_wt
    ty = -qy * inv_wt
    tz = -qz * inv_wt
    norm2 = tx * tx + ty * ty + tz * tz
    limit = mu * pn
    if norm2 > limit * limit:
        s = limit / math.sqrt(norm2)
        tx *= s
        ty *= s
        tz *= s
    return pn, tx, ty, tz


@kernel
def _slide_eval(W, qn, qt1, qt2, mu, c, s):
    """Sliding along direction (c, s): P = P_n (1, -mu c, -mu s) with u_n = 0.

    Returns (F, G, pn): F = 0 when u_t is parallel to (c, s), G = u_t . (c, s) must be >= 0,
    and pn > 0 for an admissible state (pn <= 0 flags an inadmissible direction).
    """
    d1 = -mu * c
    d2 = -mu * s
    a = W[0, 0] + W[0, 1] * d1 + W[0, 2] * d2
    if a <= 0.0:
        return 0.0, -1.0, -1.0
    pn = -qn / a
    u1 = qt1 + pn * (W[1, 0] + W[1, 1] * d1 + W[1, 2] * d2)
    u2 = qt2 + pn * (W[2, 0] + W[2, 1] * d1 + W[2, 2] * d2)
    return -s * u1 + c * u2, c * u1 + s * u2, pn


@kernel
def project_cone(pn, p1, p2, mu):
    """Euclidean projection of (pn, p1, p2) onto the Coulomb cone |p_t| <= mu p_n."""
    t = math.sqrt(p1 * p1 + p2 * p2)
    if t <= mu * pn:
        return pn, p1, p2
    if mu * t <= -pn:
        return 0.0, 0.0, 0.0
    qn = (pn + mu * t) / (1.0 + mu * mu)
    scale = mu * qn / t
    return qn, p1 * scale, p2 * scale


@kernel
def coulomb_general(W, Winv, qn, qt1, qt2, mu):
    """Exact solve for a full symmetric positive definite local W (``Winv`` its inverse).

    Order of the tests: separation (q_n >= 0 gives P = 0), sticking (P = -W^-1 q inside the
    cone), then sliding, where the sliding direction is the root of a scalar equation in the
    angle, bracketed by a scan and refined by bisection to round-off. A projected fixed point
    on De Saxce's modified velocity is the last resort if no admissible root is bracketed.
    """
    if qn >= 0.0:
        return 0.0, 0.0, 0.0
    pn = -(Winv[0, 0] * qn + Winv[0, 1] * qt1 + Winv[0, 2] * qt2)
    p1 = -(Winv[1, 0] * qn + Winv[1, 1] * qt1 + Winv[1, 2] * qt2)
    p2 = -(Winv[2, 0] * qn + Winv[2, 1] * qt1 + Winv[2, 2] * qt2)
    if pn > 0.0 and math.sqrt(p1 * p1 + p2 * p2) <= mu * pn:
        return pn, p1, p2
    if mu == 0.0:
        return -qn / W[0, 0], 0.0, 0.0
    # Start the scan at the direction that is exact for a diagonal W.
    phi0 = math.atan2(qt2, qt1)
    dphi = 2.0 * math.pi / _N_SCAN
    phi_a = phi0
    fa, ga, pa = _slide_eval(W, qn, qt1, qt2, mu, math.cos(phi_a), math.sin(phi_a))
    for k in range(1, _N_SCAN + 1):
        phi_b = phi0 + k * dphi
        fb, gb, pb = _slide_eval(W, qn, qt1, qt2, mu, math.cos(phi_b), math.sin(phi_b))
        if fa == 0.0 and ga >= 0.0 and pa > 0.0:
            c = math.cos(phi_a)
            s = math.sin(phi_a)
            return pa, -mu * pa * c, -mu * pa * s
        if (fa < 0.0) != (fb < 0.0) and (ga >= 0.0 or gb >= 0.0) and pa > 0.0 and pb > 0.0:
            lo = phi_a
            hi = phi_b
            flo = fa
            for _ in range(_N_BISECT):
                mid = 0.5 * (lo + hi)
                fm, gm, pm = _slide_eval(W, qn, qt1, qt2, mu, math.cos(mid), math.sin(mid))
                if (fm < 0.0) == (flo < 0.0):
                    lo = mid
                    flo = fm
                else:
                    hi = mid
            mid = 0.5 * (lo + hi)
            c = math.cos(mid)
            s = math.sin(mid)
            fm, gm, pm = _slide_eval(W, qn, qt1, qt2, mu, c, s)
            if gm >= 0.0 and pm > 0.0:
                return pm, -mu * pm * c, -mu * pm * s
        phi_a = phi_b
        fa = fb
        ga = gb
        pa = pb
    return _coulomb_fixed_point(W, qn, qt1, qt2, mu)


@kernel
def _coulomb_fixed_point(W, qn, qt1, qt2, mu):
    """P <- proj_K(P - rho (u + mu |u_t| e_n)), rho = 1 / max diag(W): slow but sure."""
    rho = 1.0 / max(W[0, 0], max(W[1, 1], W[2, 2]))
    pn = 0.0
    p1 = 0.0
    p2 = 0.0
    for _ in range(20000):
        un = qn + W[0, 0] * pn + W[0, 1] * p1 + W[0, 2] * p2
        u1 = qt1 + W[1, 0] * pn + W[1, 1] * p1 + W[1, 2] * p2
        u2 = qt2 + W[2, 0] * pn + W[2, 1] * p1 + W[2, 2] * p2
        un_mod = un + mu * math.sqrt(u1 * u1 + u2 * u2)
        a, b, c = project_cone(pn - rho * un_mod, p1 - rho * u1, p2 - rho * u2, mu)
        change = abs(a - pn) + abs(b - p1) + abs(c - p2)
        pn = a
        p1 = b
        p2 = c
        if change <= 1e-15 * (abs(pn) + 1e-300):
            break
    return pn, p1, p2


@kernel
def natural_map(pn, p1, p2, un, u1, u2, mu, rho):
    """Residual vector of the Signorini-Coulomb conditions at one contact (zero iff solved).

    r = P - proj_K(P - rho (u + mu |u_t| e_n)), with u already including the gap term.
    """
    un_mod = un + mu * math.sqrt(u1 * u1 + u2 * u2)
    a, b, c = project_cone(pn - rho * un_mod, p1 - rho * u1, p2 - rho * u2, mu)
    return pn - a, p1 - b, p2 - c


def tangent_basis(n):
    """An orthonormal (t1, t2) completing the unit vector n (numpy, for tests and setup)."""
    n = np.asarray(n, dtype=float)
    t1, t2 = tangent_frame(n[0], n[1], n[2])
    return np.array(t1), np.array(t2)


@kernel
def tangent_frame(nx, ny, nz):
    # Branch on the smallest component so that the cross product is well conditioned.
    if abs(nx) < 0.57:
        ax, ay, az = 1.0, 0.0, 0.0
    else:
        ax, ay, az = 0.0, 1.0, 0.0
    # t1 = normalise(a - (a.n) n)
    d = ax * nx + ay * ny + az * nz
    t1x = ax - d * nx
    t1y = ay - d * ny
    t1z = az - d * nz
    inv = 1.0 / math.sqrt(t1x * t1x + t1y * t1y + t1z * t1z)
    t1x *= inv
    t1y *= inv
    t1z *= inv
    t2x = ny * t1z - nz * t1y
    t2y = nz * t1x - nx * t1z
    t2z = nx * t1y - ny * t1x
    return (t1x, t1y, t1z), (t2x, t2y, t2z)
