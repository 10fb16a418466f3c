"""The matrix-free NLGS sweep against a dense Delassus Gauss-Seidel (tests/naive.py)."""

import numpy as np
import pytest

import naive
from wallfriction.engine import AxisMotion, Grains, Plane, RigidWall, Scene, Simulation, SolverSettings, nlgs
from wallfriction.engine.state import Bodies
from wallfriction.scenes.builders import lattice_grains


def _cluster_scene(friction=0.4):
    """Grains on a floor plane and a prescribed wall, under a wall free along z (and x) with a
    flat face: every contact kind."""
    pos, radii = lattice_grains([0.6, 0.6, 0.7], [3, 3, 2], 1.02, 0.9, 1.0, jitter=0.01, seed=3)
    rng = np.random.default_rng(4)
    vel = rng.normal(scale=0.3, size=pos.shape)
    grains = Grains(pos, radii, velocities=vel, angular_velocities=rng.normal(size=pos.shape))
    wall_pos = np.array([[0.6, 0.6, 2.75], [1.6, 1.6, 2.75], [2.6, 0.6, 2.75]])
    top = RigidWall("top", wall_pos, 0.5, friction,
                    motion=(AxisMotion("free", 0.1), AxisMotion("fixed"), AxisMotion("free", -0.2)),
                    mass=3.0)
    side = RigidWall("side", [[-0.36, 0.6, 0.7]], 0.5, friction,  # touches the grain at (0.6, 0.6, 0.7)
                     motion=(AxisMotion("prescribed", 0.3), AxisMotion(), AxisMotion()))
    # the top wall's flat face just above the upper grains (the wall-plane kind)
    face = Plane([0, 0, 2.2], [0, 0, -1], friction, "face", wall="top")
    # its contacts start a few hundredths of d deep (the jittered lattice, the side sphere): the
    # comparison is of one sweep's algebra, which overlaps do not change
    return Scene(grains, planes=[Plane([0, 0, 0.2], [0, 0, 1], friction, "floor"), face],
                 walls=[top, side], grain_friction=friction, overlap_tolerance=None)


@pytest.mark.parametrize("friction", [0.0, 0.4])
@pytest.mark.parametrize("sweeps", [1, 3])
@pytest.mark.parametrize("slabs", [1, 2, 3])
def test_sweeps_equal_dense_gauss_seidel(friction, sweeps, slabs):
    sim = Simulation(_cluster_scene(friction), SolverSettings(slabs=slabs, momentum=0.0))
    sim.settings.alert = 0.1
    sim.step(1e-3)  # a first step gives warm-start impulses
    sim.v += np.random.default_rng(5).normal(scale=0.2, size=sim.v.shape)
    sim.prepare(1e-3)
    cs = sim.cs
    per_kind = np.diff(cs.start)
    assert per_kind.min() > 0, f"scene must exercise every contact kind, got {per_kind}"
    order = sim.sweep_order()
    assert sorted(order) == list(range(cs.n)), "a sweep visits every contact once"
    if slabs > 1:
        interface = cs.n_gg - sim.slab_bounds[0, slabs]
        assert 0 < interface < cs.n_gg, "the cluster must have slab and interface contacts"
    ref = naive.dense_gauss_seidel(sim, sweeps=sweeps, order=order)
    sim.solve(tol=0.0, max_sweeps=sweeps)
    got = sim.cs.impulse[: cs.n]
    # same algorithm, same order: equal up to the fixed point's round-off
    assert np.allclose(got, ref, rtol=1e-8, atol=1e-10 * np.abs(ref).max())


@pytest.mark.parametrize("slabs", [1, 2])
def test_momentum_sweeps_equal_dense_heavy_ball(slabs):
    """Momentum extrapolates P, v, w and the free wall's velocity together (engine/momentum.py):
    the result must equal a dense heavy ball on P alone, whose velocities are implied by P, with
    the same restart decisions (both pushes and restarts must occur in these sweeps; the
    frictional cluster has them, the frictionless one converges in two sweeps)."""
    sim = Simulation(_cluster_scene(0.4), SolverSettings(slabs=slabs, momentum=0.7))
    sim.settings.alert = 0.1
    sim.step(1e-3)
    sim.v += np.random.default_rng(5).normal(scale=0.2, size=sim.v.shape)
    sim.prepare(1e-3)
    cs = sim.cs
    start = (cs.impulse[: cs.n].copy(), sim.v.copy(), sim.w.copy(), sim.wall_v.copy())
    sweeps = 12
    quads = []
    ref = naive.dense_gauss_seidel(sim, sweeps=sweeps, order=sim.sweep_order(), momentum=0.7, quads=quads)
    history = np.zeros(sweeps)
    sim.solve(tol=0.0, max_sweeps=sweeps, history=history)
    rises = np.diff(history[:-1]) > 0
    assert rises.any() and not rises.all(), f"need pushes and restarts, Quad went {history}"
    # same algorithm, same order and restart decisions: equal up to round-off of 12 sweeps (the
    # local solves of the reference are fixed-point iterations, converged far below 1e-8)
    assert np.allclose(history, quads, rtol=1e-8)
    got = cs.impulse[: cs.n]
    assert np.allclose(got, ref, rtol=1e-8, atol=1e-10 * np.abs(ref).max())
    # the extrapolated velocities are those the impulses imply: start + M^-1 H (P - P_start);
    # both sides sum the same O(100) double-precision terms per body, so 1e-12 relative
    v, w, wall_v = start[1].copy(), start[2].copy(), start[3].copy()
    bodies = Bodies(v, w, sim.radius, sim.inv_m, sim.rot, sim.static_v, wall_v, sim.wall_invm, sim.rotation)
    nlgs.apply_impulses(cs.contacts(), got - start[0], bodies)
    for mine, implied in ((sim.v, v), (sim.w, w), (sim.wall_v, wall_v)):
        assert np.allclose(mine, implied, rtol=0, atol=1e-12 * np.abs(implied).max())


@pytest.mark.parametrize("slabs", [1, 2])
@pytest.mark.parametrize("accelerated", [{"momentum": 0.9},
                                         {"active_every": 3, "momentum": 0.9},
                                         {"active_every": 2, "momentum": 0.0}],
                         ids=["momentum", "active_set_momentum", "active_set_plain"])
def test_accelerated_solvers_reach_the_same_solution(slabs, accelerated):
    """Momentum and the active-set schedule only change the path: on the frictionless cluster (a unique
    solution: W is positive definite on the loaded contacts) the velocities converged to Quad
    1e-12 agree with plain NLGS's. Tolerance: both are within about tol x velocity scale of the
    solution; 1e-9 leaves a factor 1000 for the conditioning of this small cluster."""
    def converged(extra):
        sim = Simulation(_cluster_scene(0.0), SolverSettings(slabs=slabs, tol=1e-12, max_sweeps=20000,
                                                             **extra))
        sim.settings.alert = 0.1
        assert sim.step(1e-3).converged
        return sim.v

    plain = converged({"momentum": 0.0})
    assert np.allclose(converged(accelerated), plain, rtol=0, atol=1e-9 * np.abs(plain).max())


def test_active_set_schedule_skips_quiet_contacts_and_tests_on_full_sweeps():
    """The active-set schedule (engine/solver.py): on the frozen frictional cluster, a partial
    sweep visits only the contacts whose last change was above the threshold, leaving the others'
    impulses as they were; convergence is only tested on full sweeps (1, 4, 7, ... for
    active_every 3), and the solve ends on a full sweep below tol."""
    from wallfriction.engine import solver
    from wallfriction.engine.kinds import N_KINDS
    from wallfriction.engine.nlgs import compact, sweep_serial
    from wallfriction.engine.state import Activity

    sim = Simulation(_cluster_scene(0.4), SolverSettings(slabs=1, momentum=0.0))
    sim.settings.alert = 0.1
    sim.step(1e-3)
    sim.v += np.random.default_rng(5).normal(scale=0.2, size=sim.v.shape)
    sim.prepare(1e-3)
    cs = sim.cs
    C, B = cs.contacts(), sim.bodies()
    mask = np.zeros(cs.n, np.uint8)
    mask[::2] = 1  # every other contact active
    act = Activity(mask, 0.0, False, np.empty(cs.n, np.int64), np.zeros((N_KINDS, 3), np.int64))
    compact(act, C.start, solver.NO_SLABS, 1)
    before = cs.impulse[: cs.n].copy()
    sweep_serial(C, B, act)
    changed = np.abs(cs.impulse[: cs.n] - before).max(1) > 0
    assert not changed[1::2].any(), "a partial sweep changed a skipped contact"
    assert changed[::2].any()
    # visited contacts get their mask from their change: threshold 0 keeps every changed one
    assert np.array_equal(mask[::2].astype(bool), changed[::2])
    # a whole solve: the history has the partial sweeps' measures too, the last sweep is full
    sim.prepare(1e-3)
    history = np.zeros(400)
    S = solver.schedule(1e-6, 400, active_every=3)
    sweeps, quad = solver.solve(cs.contacts(), sim.bodies(), S, solver.NO_SLABS, history)
    assert quad < 1e-6 and (sweeps - 1) % 3 == 0 and sweeps < 400
    full = history[: sweeps][::3]
    assert np.all(full[:-1] >= 1e-6), "converged at a full sweep before the one that stopped"


@pytest.mark.parametrize("n_dom", [1, 2, 3])
def test_the_compact_list_holds_the_masked_contacts_in_sweep_order(n_dom):
    """nlgs.compact against numpy: for every range a sweep visits (a kind's contacts serially,
    a slab class with slabs), the list's part is that range's contacts whose mask is set, in
    order, so that a partial sweep over it visits what the mask test visited."""
    from wallfriction.engine.contacts import slab_bounds
    from wallfriction.engine.kinds import N_KINDS, ONE, PAIR, SPLIT
    from wallfriction.engine.nlgs import compact
    from wallfriction.engine.state import Activity

    rng = np.random.default_rng(n_dom)
    sizes = rng.integers(0, 40, N_KINDS)
    start = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    bounds = slab_bounds(n_dom)
    ranges = []  # the (kind, class) ranges in the order the sweep reads them
    for q in range(N_KINDS):
        nc = 1 if n_dom == 1 else (2 * n_dom if SPLIT[q] == PAIR else n_dom if SPLIT[q] == ONE else 1)
        cuts = np.sort(rng.integers(start[q], start[q + 1] + 1, nc - 1))
        edges = np.concatenate([[start[q]], cuts, [start[q + 1]]])
        bounds[q, : nc + 1] = edges
        ranges += [(q, c, edges[c], edges[c + 1]) for c in range(nc)]
    n = int(start[-1])
    mask = (rng.random(n) < 0.4).astype(np.uint8)
    act = Activity(mask, 0.0, False, np.full(n, -1, np.int64), np.zeros((N_KINDS, 2 * n_dom + 1), np.int64))
    compact(act, start, bounds, n_dom)
    for q, c, lo, hi in ranges:
        a, b = act.bounds[q, c], act.bounds[q, c + 1]
        assert np.array_equal(act.idx[a:b], lo + np.flatnonzero(mask[lo:hi]))
    assert act.bounds[ranges[-1][0], ranges[-1][1] + 1] == mask.sum()


@pytest.mark.parametrize("changes, error", [({"momentum": 1.0}, ValueError), ({"omega": 1.4}, TypeError),
                                            ({"anderson_depth": 5}, TypeError)])
def test_solver_settings_reject_bad_or_retired_options(changes, error):
    """momentum must be in [0, 1); over-relaxation and Anderson mixing are no longer options
    (settings.RETIRED_OPTIONS): a clear error, at once."""
    with pytest.raises(error, match=next(iter(changes))):
        SolverSettings(**changes)
