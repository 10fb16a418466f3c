"""The one solve loop: sweep, measure, stop, then accelerate.

Every solve of the engine is this loop over the kernels of :mod:`nlgs` (a sweep: serial, or
slabs in parallel when ``n_dom`` > 1) with its two accelerators as options of it:

- ``schedule.momentum`` > 0: heavy-ball momentum with restart (:mod:`momentum`), after every
  sweep whose Quad measure did not rise;
- ``schedule.active_every`` > 0: an active-set schedule. In a sheared bed most contacts
  creep or sit still, and most of a sweep's local solves change nothing (63-79 % of them in
  production steps at N = 10000, docs/studies.md). One sweep in ``active_every`` is full: it
  visits every contact, gives the Quad measure and tests convergence; the sweeps between visit
  only the contacts whose velocity change |W dP| was above ``active_scale`` tol times the rms
  |W P| of the last full sweep when they were last visited, from a compact list rebuilt after
  every sweep (nlgs.compact), so that a partial sweep costs in proportion to the contacts it
  visits. So the stopping test stays global and exact (a full sweep's), and a contact skipped
  since changes less, when next visited by the full sweep, than its neighbours' changes make it.

Over-relaxation (``omega``) and Anderson mixing were options of this loop until 2026-12-24; both
lost to momentum (docs/engine.md, "Solver accelerators") and are kept only in the repository's
history, at commit bf9879b (git tag ``solver-variants-2026-12-24``).

The stopping test is the same for all (nlgs' Quad measure of the last sweep below ``tol``, or
NaN), and the loop stops right after a plain sweep, at the cap too: what a solve returns is
always a sweep's output (impulses inside their cones), never an extrapolated or mixed iterate.
"""

import numpy as np

from wallfriction.engine import momentum
from wallfriction.engine.contacts import slab_bounds
from wallfriction.engine.jit import kernel
from wallfriction.engine.nlgs import compact, quad_measure, record, stop_test, sweep_serial, sweep_slabs
from wallfriction.engine.state import Activity, Schedule

NO_SLABS = slab_bounds(1)  # the bounds argument of a serial solve


def schedule(tol, max_sweeps, n_dom=1, momentum=0.0, active_every=0, active_scale=0.2) -> Schedule:
    """A Schedule with plain NLGS's defaults (types fixed, so that one compilation serves)."""
    return Schedule(float(tol), int(max_sweeps), int(n_dom), float(momentum), int(active_every),
                    float(active_scale))


@kernel
def _sweep(C, B, bounds, n_dom, sums, act):
    if n_dom > 1:
        return sweep_slabs(C, B, bounds, n_dom, sums, act)
    return sweep_serial(C, B, act)


@kernel
def solve(C, B, S, bounds, history):
    """Sweeps over the contacts ``C`` acting on the bodies ``B`` (engine/state.py) until the
    Quad measure is below ``S.tol`` or ``S.max_sweeps``. ``bounds``: the slabs' contact ranges
    (contacts.partition_domains) when ``S.n_dom`` > 1; ``history`` (length >= max_sweeps, or
    empty) receives the Quad measure after every sweep. Returns (sweeps, quad)."""
    n_dom = S.n_dom
    sums = np.zeros((2 * max(n_dom, 1), 2))
    use_momentum = S.momentum > 0.0
    prev = momentum.new_state(C, B, use_momentum)
    use_active = S.active_every > 0
    mask = np.ones(C.n if use_active else 0, np.uint8)
    idx = np.empty(C.n if use_active else 0, np.int64)
    list_bounds = np.zeros((bounds.shape[0], max(bounds.shape[1], 2)), np.int64)
    thr2 = 0.0
    wp_full = 0.0
    last = np.inf
    quad = 0.0
    sweeps = 0
    while sweeps < S.max_sweeps:
        full = True
        if use_active:
            # the last sweep before the cap is full too: a skipped contact may hold a pushed
            # impulse, and what the solve returns must be a sweep's output
            full = sweeps % S.active_every == 0 or sweeps == S.max_sweeps - 1
            act = Activity(mask, thr2, full, idx, list_bounds)
            sum_dv, sum_wp = _sweep(C, B, bounds, n_dom, sums, act)
            after = sweeps + 1  # the next sweep's index: partial ones visit the list built here
            if after % S.active_every != 0 and after < S.max_sweeps - 1:
                compact(act, C.start, bounds, n_dom)
        else:
            sum_dv, sum_wp = _sweep(C, B, bounds, n_dom, sums, None)
        sweeps += 1
        if full:
            quad = quad_measure(sum_dv, sum_wp, C.n)
            wp_full = sum_wp
            # quiet: |W dP| <= active_scale tol rms |W P|, so that the quiet contacts' share of
            # the Quad measure is at most active_scale^2 of tol^2 while they do not move
            thr2 = (S.active_scale * S.tol) ** 2 * sum_wp / max(C.n, 1)
            if stop_test(history, sweeps, quad, S.tol) or sweeps == S.max_sweeps:
                break  # a sweep's output, never a push or a mix
        else:
            # a partial sweep: its changes over the last full sweep's |W P| (the restart test);
            # no convergence test
            quad = quad_measure(sum_dv, wp_full, C.n)
            record(history, sweeps, quad)
            if sweeps == S.max_sweeps:
                break
        if use_momentum:
            # a rise restarts: no push, the next sweep starts from this sweep's output
            momentum.extrapolate(quad <= last, S.momentum, C, B, prev)
            last = quad
    return sweeps, quad
