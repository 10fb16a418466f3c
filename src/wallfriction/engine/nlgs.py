"""Nonlinear Gauss-Seidel on body velocities (matrix-free).

Each sweep visits the contacts in order; at each one it rebuilds the local relative velocity
from the current body velocities, removes the contact's own contribution (u_free = u - W P),
solves the local Coulomb problem exactly (:mod:`local_coulomb`), and applies the impulse change
to the bodies at once. Each contact kind has its own loop (its law's ``sweep``, engine/kinds/),
visited in the order of the table kinds.KINDS, so that a scene pays only for the kinds it has
and no loop carries a kind test; ``rotation`` is False when no contact has friction, and then
angular velocities are neither read nor written.

Convergence measure, equivalent to LMGC90's "Quad" norm (QuadDV <= 1 with its ``tol``):

    quad = sqrt( sum_k |W dP_k|^2 / sum_k |W P_k|^2 )

evaluated inline over a sweep, where dP_k is the change of contact k's impulse in that sweep
and W dP_k the change of its local velocity; the solve stops when quad < tol. The denominator
has a floor of n QUAD_FLOOR^2: when every contact opens (grains in free flight, as in a
collisional bed at V~ = 10) sum |W P|^2 can be a denormal while the last changes are not, and
the plain ratio overflowed to inf (a spurious breakdown). With the floor, a step whose
impulses all vanish converges when their changes fall below tol QUAD_FLOOR.
"""

import math

import numpy as np
from numba import literal_unroll, prange

from wallfriction.engine.jit import kernel, parallel_kernel
from wallfriction.engine.kinds import APPLY, ONE, PAIR, SERIAL, SPLIT, SWEEP, VELOCITY
from wallfriction.engine.local_coulomb import project_cone

QUAD_FLOOR = 1e-10  # velocity units: far below any physical velocity, in reduced units or SI


@kernel
def quad_measure(sum_dv, sum_wp, n):
    """sqrt(sum |W dP|^2 / sum |W P|^2), with the denominator floored (see the module doc)."""
    den = sum_wp + n * QUAD_FLOOR * QUAD_FLOOR
    return math.sqrt(sum_dv / den) if den > 0.0 else 0.0  # no contacts: nothing to converge


@kernel
def _kind_range(act, start, q):
    """Kind q's range in a serial sweep: its contacts [start[q], start[q + 1]), or in a partial
    sweep its part of the compact list (:func:`compact`)."""
    if act is None:
        return start[q], start[q + 1]
    if act.full:
        return start[q], start[q + 1]
    return act.bounds[q, 0], act.bounds[q, 1]


@kernel
def _class_bounds(act, bounds):
    """The slab classes' ranges of a sweep: the contacts' (``bounds``), or in a partial sweep
    the compact list's (:func:`compact`)."""
    if act is None:
        return bounds
    if act.full:
        return bounds
    return act.bounds


@kernel
def sweep_serial(C, B, act):
    """One sweep in the contact order, kind by kind. Returns the sums of the Quad measure.
    ``act``: None (every contact), or an Activity (engine/state.py): a full sweep visits
    every contact, a partial one the compact list of those whose mask was set when it was
    built (:func:`compact`); both set each visited contact's mask to whether its change was
    above the threshold."""
    sum_dv = 0.0
    sum_wp = 0.0
    q = 0
    for kind_sweep in literal_unroll(SWEEP):
        lo, hi = _kind_range(act, C.start, q)
        a, b = kind_sweep(lo, hi, C, B, act)
        sum_dv += a
        sum_wp += b
        q += 1
    return sum_dv, sum_wp


@kernel
def compact(act, start, bounds, n_dom):
    """Rebuild the active-set schedule's list (engine/solver.py): ``act.idx`` receives the
    contacts whose mask is set, in the order a sweep visits them, and ``act.bounds`` the
    list's ranges in the layout the sweep reads (:func:`_kind_range` for a serial sweep,
    n_dom <= 1: one range per kind; the classes of contacts.partition_domains otherwise).
    A partial sweep over the list visits the same contacts in the same order as one that
    tested every contact's mask, and pays nothing for the quiet ones: with the mask test in
    the loop, a partial sweep over half the contacts cost 80 % of a full one (mispredicted
    branches; benchmarks/active_set.py)."""
    mask, idx, ab = act.mask, act.idx, act.bounds
    w = 0
    for q in range(len(SPLIT)):
        if n_dom <= 1:
            nc = 1
        elif SPLIT[q] == PAIR:
            nc = 2 * n_dom
        elif SPLIT[q] == ONE:
            nc = n_dom
        else:
            nc = 1
        for c in range(nc):
            if n_dom <= 1:
                lo, hi = start[q], start[q + 1]
            else:
                lo, hi = bounds[q, c], bounds[q, c + 1]
            ab[q, c] = w
            for t in range(lo, hi):
                idx[w] = t  # w <= t: a quiet contact's slot is taken by the next active one
                w += mask[t]
            ab[q, c + 1] = w


@kernel
def record(history, sweeps, quad):
    """Keep quad after sweep ``sweeps`` in ``history`` when it is long enough (empty: no record)."""
    if history.shape[0] >= sweeps:
        history[sweeps - 1] = quad


@kernel
def stop_test(history, sweeps, quad, tol):
    """Record quad after sweep ``sweeps``; True when the solve must stop (converged or NaN)."""
    record(history, sweeps, quad)
    return (not math.isfinite(quad)) or quad < tol


@kernel
def _sweep_class(c, C, B, bounds, act, splits):
    """Class c of every kind whose split is in ``splits`` (kinds/__init__.py), kind by kind."""
    bounds = _class_bounds(act, bounds)
    sum_dv = 0.0
    sum_wp = 0.0
    q = 0
    for kind_sweep in literal_unroll(SWEEP):
        if SPLIT[q] in splits:
            a, b = kind_sweep(bounds[q, c], bounds[q, c + 1], C, B, act)
            sum_dv += a
            sum_wp += b
        q += 1
    return sum_dv, sum_wp


@parallel_kernel
def sweep_slabs(C, B, bounds, n_dom, sums, act):
    """One sweep split into slabs along x (see contacts.partition_domains).

    It visits (1) every slab's contacts of the PAIR and ONE kinds (grain-grain, plane,
    prescribed wall), the slabs at once on the thread pool; (2) the interface contacts of the
    PAIR kinds, the slab boundaries at once; (3) serially, the SERIAL kinds (the top wall
    touches every slab). Classes swept at once share no moving body, so the result is the
    same for any thread count; it differs from :func:`sweep_serial` only by the visiting
    order. ``sums`` is (2 n_dom, 2) scratch. Returns the sums of the Quad measure.
    """
    for d in prange(n_dom):
        sums[d, 0], sums[d, 1] = _sweep_class(d, C, B, bounds, act, (PAIR, ONE))
    for d in prange(n_dom):
        c = n_dom + d
        sums[c, 0], sums[c, 1] = _sweep_class(c, C, B, bounds, act, (PAIR, PAIR))
    sum_dv, sum_wp = _sweep_class(0, C, B, bounds, act, (SERIAL, SERIAL))
    for c in range(2 * n_dom):  # fixed order: the sum does not depend on the threads
        sum_dv += sums[c, 0]
        sum_wp += sums[c, 1]
    return sum_dv, sum_wp


def sweep_order(start, bounds, n_dom):
    """The contact visiting order of one :func:`sweep_slabs` sweep (for tests)."""
    if n_dom <= 1:
        return np.arange(start[-1])
    parts = []
    for d in range(n_dom):
        for q in range(len(SPLIT)):
            if SPLIT[q] != SERIAL:
                parts.append(np.arange(bounds[q, d], bounds[q, d + 1]))
    for d in range(n_dom):
        for q in range(len(SPLIT)):
            if SPLIT[q] == PAIR:
                parts.append(np.arange(bounds[q, n_dom + d], bounds[q, n_dom + d + 1]))
    for q in range(len(SPLIT)):
        if SPLIT[q] == SERIAL:
            parts.append(np.arange(bounds[q, 0], bounds[q, 1]))
    return np.concatenate(parts)


@kernel
def apply_impulses(C, P, B):
    """Add M^-1 H P to the body velocities (``P``: one impulse per contact of ``C``, its own
    impulses for the warm start or a change of them), kind by kind."""
    q = 0
    for kind_apply in literal_unroll(APPLY):
        kind_apply(C.start[q], C.start[q + 1], C, P, B)
        q += 1


@kernel
def _residual_terms(lo, hi, kind_velocity, C, B, gap, sums):
    """diagnose's sums carried over contacts [lo, hi) of one kind (its ``kind_velocity``)."""
    normal, bias, wn, mu, P, rotation = C.normal, C.bias, C.wn, C.mu, C.P, B.rotation
    sum_r, sum_p, max_ov, sum_ov, loaded = sums
    for k in range(lo, hi):
        nx, ny, nz = normal[k, 0], normal[k, 1], normal[k, 2]
        ux, uy, uz = kind_velocity(k, C, B)
        un_raw = ux * nx + uy * ny + uz * nz
        un = un_raw + bias[k]
        px, py, pz = P[k, 0], P[k, 1], P[k, 2]
        pn = px * nx + py * ny + pz * nz
        # Tangential parts as 3-vectors: the natural map only needs their norms and directions.
        tux, tuy, tuz = ux - un_raw * nx, uy - un_raw * ny, uz - un_raw * nz
        tpx, tpy, tpz = px - pn * nx, py - pn * ny, pz - pn * nz
        mk = mu[k] if rotation else 0.0
        rho = 1.0 / wn[k]
        # r = P - proj_K(P - rho (u + mu |u_t| e_n))
        an = pn - rho * (un + mk * math.sqrt(tux * tux + tuy * tuy + tuz * tuz))
        ax, ay, az = tpx - rho * tux, tpy - rho * tuy, tpz - rho * tuz
        at = math.sqrt(ax * ax + ay * ay + az * az)
        cn, ct, _ = project_cone(an, at, 0.0, mk)
        scale = ct / at if at > 0.0 else 0.0
        sx, sy, sz = ax * scale, ay * scale, az * scale
        r2 = (pn - cn) ** 2 + (tpx - sx) ** 2 + (tpy - sy) ** 2 + (tpz - sz) ** 2
        sum_r += r2
        sum_p += px * px + py * py + pz * pz + (rho * QUAD_FLOOR) ** 2
        ov = max(0.0, -gap[k])
        max_ov = max(max_ov, ov)  # every interpenetration: an overlap a scene began with is unloaded
        if pn > 0.0:
            sum_ov += ov
            loaded += 1
    return sum_r, sum_p, max_ov, sum_ov, loaded


@kernel
def diagnose(C, B, gap):
    """Signorini-Coulomb residual and overlaps after the solve.

    Returns (residual, max_overlap, mean_overlap, n_loaded): residual is
    sqrt(sum |r_k|^2 / sum (|P_k|^2 + (rho_k QUAD_FLOOR)^2)) with r_k the natural map
    (rho_k = 1 / W_nn); max_overlap is over every contact, mean_overlap over those that carry a
    normal impulse. The floor
    is the Quad measure's (module doc) in impulse units: without it, a collisional step whose
    impulses were all denormal reported residuals of 1e47 (stability map, V~ = 10 and 30).
    """
    sums = (0.0, 0.0, 0.0, 0.0, 0)
    q = 0
    for kind_velocity in literal_unroll(VELOCITY):
        sums = _residual_terms(C.start[q], C.start[q + 1], kind_velocity, C, B, gap, sums)
        q += 1
    sum_r, sum_p, max_ov, sum_ov, loaded = sums
    residual = math.sqrt(sum_r / sum_p) if sum_p > 0.0 else 0.0  # no contacts: nothing to violate
    mean_ov = sum_ov / loaded if loaded > 0 else 0.0
    return residual, max_ov, mean_ov, loaded
