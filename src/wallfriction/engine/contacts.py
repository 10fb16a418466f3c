"""Per-step contact constraints, built from the persistent candidate pairs.

Persistent data (kept between steps, keyed by pair identity): the candidate pairs and their
impulses, stored in the global frame, one group per kind of partner (kinds.GROUPS). Transient
data (rebuilt every step): the active contacts (gap below the alert distance), their normals,
gap terms, local Delassus blocks and the warm-start impulse re-projected onto the new frame.

Contact convention: body ``i`` is always a grain; the other body ``j`` is a grain, a wall or a
plane. The normal ``n`` points from the other body towards grain ``i``; ``u`` is the velocity
of ``i`` relative to the other body at the contact point (u_n > 0 separates; a wall's or a
plane's velocity is its translation velocity, neither rotates); the impulse ``P``
acts on ``i`` and ``-P`` on the other body. For grain i the lever arm is ``-r_i n``, so

    u = v_i - v_j + n x (r_i w_i + r_j w_j),   dv_i = P / m_i,   dw_i = -(r_i / I_i) n x P.

Transient contacts are ordered by kind, in the order of the table kinds.KINDS: kind q in
``[start[q], start[q + 1])`` (grain-grain, grain-plane, grain-wall of prescribed motion,
grain-free-wall). Walls and planes are indexed in one table of bodies, walls then planes.
The functions here loop over that table; what a kind does lives in its module under kinds/.
"""

import math

import numpy as np
from numba import literal_unroll

from wallfriction.engine.jit import kernel
from wallfriction.engine.kinds import DELASSUS, GATHER, GROUP, N_KINDS, NAMES, PAIR, SERIAL, SPLIT
from wallfriction.engine.state import Contacts, Geometry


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
        # Local frame and full Delassus block, for the kinds whose law needs them (free walls).
        self.frame = np.zeros((cap, 3, 3))
        self.W = np.zeros((cap, 3, 3))
        self.Winv = np.zeros((cap, 3, 3))
        self.start = np.zeros(N_KINDS + 1, np.int64)  # kind q in [start[q], start[q + 1])
        self.n = 0

    def kind_range(self, name: str) -> tuple[int, int]:
        """The contacts of the kind called ``name`` (kinds.NAMES): [lo, hi)."""
        q = NAMES.index(name)
        return int(self.start[q]), int(self.start[q + 1])

    @property
    def n_gg(self) -> int:
        """End of the grain-grain contacts (the first kind)."""
        return self.kind_range("grain-grain")[1]

    def geometry(self) -> Geometry:
        """The arrays that gather writes and partition_domains reorders (engine/state.py)."""
        return Geometry(self.ci, self.cj, self.src, self.normal, self.gap, self.bias)

    def contacts(self, ci=None, cj=None) -> Contacts:
        """The solve's view of the set (engine/state.py); ``ci``, ``cj``: the bodies renumbered,
        for the slab-ordered solve."""
        return Contacts(self.start, self.n, self.ci if ci is None else ci,
                        self.cj if cj is None else cj, self.normal, self.bias, self.wn, self.wt,
                        self.inv_wn, self.inv_wt, self.mu, self.impulse, self.frame, self.W, self.Winv)


@kernel
def gather(x, v, radius, pairs, obstacles, box, step, out, start):
    """Active contacts (gap < alert) of every kind in table order, written into the Geometry
    ``out``; ``start`` (N_KINDS + 1) receives the kind ranges. ``pairs``: the candidate Pairs;
    ``obstacles``: the walls' spheres and the planes (engine/state.py); ``step``: (alert, h,
    theta). Returns the number of contacts."""
    k = 0
    q = 0
    for kind_gather in literal_unroll(GATHER):
        start[q] = k
        k = kind_gather(x, v, radius, pairs, obstacles, box, step, out, k)
        q += 1
    start[q] = k
    return k


@kernel
def delassus(C, B, grain_mu, static_mu):
    """Local Delassus blocks and friction of the Contacts ``C`` (written into it), for the
    Bodies ``B``, kind by kind: ``grain_mu`` between grains, ``static_mu[j]`` against wall or
    plane j."""
    q = 0
    for kind_delassus in literal_unroll(DELASSUS):
        kind_delassus(C.start[q], C.start[q + 1], C, B, grain_mu, static_mu)
        q += 1


@kernel
def warm_start(C, src, stored, use):
    """Take the stored global impulse of each pair, made admissible in the new frame, into
    ``C.P`` (zero when not ``use``). ``stored``: the pair groups' impulses (kinds.GROUPS);
    each kind reads its own group's.
    """
    normal, mu, P = C.normal, C.mu, C.P
    for q in range(N_KINDS):
        stored_q = stored[GROUP[q]]
        for k in range(C.start[q], C.start[q + 1]):
            if not use:
                P[k, 0] = 0.0
                P[k, 1] = 0.0
                P[k, 2] = 0.0
                continue
            s = src[k]
            px, py, pz = stored_q[s, 0], stored_q[s, 1], stored_q[s, 2]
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
def store(C, src, stored):
    """The step's impulses ``C.P`` back onto their pair groups ``stored`` (kinds.GROUPS)."""
    P = C.P
    for g in range(len(stored)):
        stored[g][:] = 0.0
    for q in range(N_KINDS):
        stored_q = stored[GROUP[q]]
        for k in range(C.start[q], C.start[q + 1]):
            stored_q[src[k], :] = P[k, :]


def slab_bounds(n_dom: int) -> np.ndarray:
    """The class starts that :func:`partition_domains` fills: a row per kind."""
    return np.zeros((N_KINDS, 2 * n_dom + 1), np.int64)


@kernel
def partition_domains(start, geo, slab, x, radius, slabs, bounds):
    """Order the contacts (the Geometry ``geo``, kind ranges ``start``) for a sweep split into
    ``n_dom`` slabs along x (in place). ``slabs``: (origin, length, n_dom, split_interfaces).

    A grain belongs to the slab holding its centre (``slab``, per grain). Each kind is
    ordered within its own range, by its split (kinds/__init__.py):

    - PAIR (grain-grain): [slab 0 | ... | slab n_dom - 1 | boundary 0 | ... | boundary
      n_dom - 1]. An interface contact (joining grains of two slabs) goes with the slab
      boundary nearest to its contact point, boundary b lying at origin + b length / n_dom
      (x periodic: boundary 0 is also the far end);
    - ONE (a grain and a plane or a prescribed wall): by the slab of its grain;
    - SERIAL (a free wall): kept as gathered, swept after the slabs.

    Contacts of different slabs share no moving body, nor do contacts of different
    boundaries when a slab is wider than two grain diameters (``split_interfaces``; otherwise
    every interface contact is put at boundary 0). The order within a class is kept (a
    stable counting sort): the result depends on the slab count, never on the threads.

    ``bounds`` (N_KINDS, 2 n_dom + 1; :func:`slab_bounds`) receives per kind the class starts,
    each range followed by its end: 2 n_dom classes for PAIR, n_dom for ONE, one for SERIAL.
    """
    origin, length, n_dom, split_interfaces = slabs
    ci, cj, src, normal, gap, bias = geo
    key = np.empty(start[N_KINDS], np.int64)
    for q in range(N_KINDS):
        lo, hi = start[q], start[q + 1]
        if SPLIT[q] == SERIAL:
            bounds[q, 0] = lo
            bounds[q, 1] = hi
            continue
        nc = 2 * n_dom if SPLIT[q] == PAIR else n_dom
        for k in range(lo, hi):
            i = ci[k]
            a = slab[i]
            if SPLIT[q] != PAIR:
                key[k] = a
                continue
            b = slab[cj[k]]
            if a == b:
                key[k] = a
            elif split_interfaces:
                xc = x[i, 0] - radius[i] * normal[k, 0]
                t = (xc - origin) / length * n_dom
                key[k] = n_dom + int(math.floor(t + 0.5)) % n_dom
            else:
                key[k] = n_dom
        count = np.zeros(nc + 1, np.int64)
        for k in range(lo, hi):
            count[key[k] + 1] += 1
        for c in range(nc):
            count[c + 1] += count[c]
        for c in range(nc + 1):
            bounds[q, c] = lo + count[c]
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
        for r in range(m):
            p = perm[r] - lo
            ci[lo + r] = t_ci[p]
            cj[lo + r] = t_cj[p]
            src[lo + r] = t_src[p]
            normal[lo + r, 0] = t_n[p, 0]
            normal[lo + r, 1] = t_n[p, 1]
            normal[lo + r, 2] = t_n[p, 2]
            gap[lo + r] = t_gap[p]
            bias[lo + r] = t_b[p]
