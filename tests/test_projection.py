"""The position projection (engine/projection.py): against a plain loop, on a lid, and what it
leaves alone (velocities, the default path)."""

import numpy as np
import pytest

from wallfriction.engine import AxisMotion, Grains, Plane, RigidWall, Scene, Simulation, SolverSettings, kinds

SLOP = 1e-4
PROJECTION_TOL = 0.1  # a tight stopping share of the slop (the default, 1, is config.yaml's)
H = 1e-3


def _cluster(seed=1, overlap=2e-3):
    """A 4 x 3 x 3 lattice of unit spheres, closer than touching by about ``overlap`` (jittered
    by a fifth of it), on a floor they sink into by as much; at rest, no gravity, so that one
    step moves nothing but the projection."""
    rng = np.random.default_rng(seed)
    s = 1.0 - overlap
    idx = np.array([(i, j, k) for i in range(4) for j in range(3) for k in range(3)], float)
    pos = idx * s + [0.0, 0.0, 0.5 - overlap] + rng.uniform(-0.2, 0.2, idx.shape) * overlap
    scene = Scene(Grains(pos, 0.5), gravity=[0, 0, 0], planes=[Plane([0, 0, 0], [0, 0, 1], 0.3, "floor")],
                  grain_friction=0.3)
    return scene


def _gaps(sim):
    """Every grain pair's and grain-floor gap, from the positions (no periodic box here)."""
    x, r = sim.x, sim.radius
    d = np.linalg.norm(x[:, None] - x[None], axis=2) - r[:, None] - r[None]
    return np.r_[d[np.triu_indices(len(r), 1)], x[:, 2] - r]


def naive_projection(sim, slop, max_sweeps, tol=PROJECTION_TOL):
    """The same Gauss-Seidel pass, written out for grain-grain and grain-plane contacts: the
    displacements that push every gathered contact's linearised gap back to -slop."""
    cs = sim.cs
    gg_lo, gg_hi = cs.kind_range("grain-grain")
    dx = np.zeros_like(sim.x)
    for _ in range(max_sweeps):
        worst = 0.0
        for k in range(cs.n):
            i, j, n = cs.ci[k], cs.cj[k], cs.normal[k]
            pair = gg_lo <= k < gg_hi
            rel = dx[i] - dx[j] if pair else dx[i]
            excess = -slop - (cs.gap[k] + rel @ n)
            if excess > 0:
                worst = max(worst, excess)
                w = sim.inv_m[i] + (sim.inv_m[j] if pair else 0.0)
                dx[i] += excess / w * n * sim.inv_m[i]
                if pair:
                    dx[j] -= excess / w * n * sim.inv_m[j]
        if worst <= tol * slop:
            break
    return dx


def test_the_projection_is_the_plain_loop():
    sim = Simulation(_cluster(), SolverSettings(projection_slop=SLOP, projection_tol=PROJECTION_TOL, slabs=1))
    x0 = sim.x.copy()
    rep = sim.step(H)
    assert rep.projection_sweeps > 1  # it had overlaps to push out, more than one sweep's worth
    # both apply the same operations in the same order: round-off only
    assert np.allclose(sim.x - x0, naive_projection(sim, SLOP, 50), rtol=0, atol=1e-15)


def test_a_looser_stopping_share_stops_sooner_at_the_same_loop():
    """projection_tol is the loop's stopping test: at 1.0 the projection stops once no contact
    is deeper than twice the slop, after fewer sweeps, and is still the plain loop's output."""
    sweeps = {}
    for tol in (PROJECTION_TOL, 1.0):
        sim = Simulation(_cluster(), SolverSettings(projection_slop=SLOP, projection_tol=tol, slabs=1))
        x0 = sim.x.copy()
        sweeps[tol] = sim.step(H).projection_sweeps
        assert np.allclose(sim.x - x0, naive_projection(sim, SLOP, 50, tol), rtol=0, atol=1e-15)
    assert 1 <= sweeps[1.0] < sweeps[PROJECTION_TOL]


def test_it_pushes_the_overlaps_back_to_the_slop_and_leaves_the_velocities():
    """From overlaps of 2e-3 d the linearised gap is exact to (2e-3)^2 / 2 = 2e-6 d (the
    displacement across a normal changes a gap at second order), and each contact ends within
    PROJECTION_TOL slop times its few neighbours' last corrections: so every gap is at least
    -2 slop. Without the projection the overlaps stay, and the velocities of the step are the
    same bits either way."""
    both = [SolverSettings(projection_slop=s, projection_tol=PROJECTION_TOL, slabs=1) for s in (0, SLOP)]
    plain, projected = (Simulation(_cluster(), st) for st in both)
    assert _gaps(plain).min() < -20 * SLOP
    rp, rq = plain.step(H), projected.step(H)
    assert _gaps(plain).min() < -20 * SLOP and rp.projection_sweeps == 0
    assert _gaps(projected).min() >= -2 * SLOP
    assert np.array_equal(plain.v, projected.v) and np.array_equal(plain.w, projected.w)
    assert rq.impulse_work == rp.impulse_work


def test_a_lid_pressed_into_a_grain_on_the_floor_is_lifted():
    """A grain on a fixed floor under a lid (free along z) whose face overlaps it by 0.01 d:
    the grain cannot go down, so the projection lifts the lid by the overlap less the slops of
    both contacts (the grain may sink the slop into the floor, the face the slop into it)."""
    lid = RigidWall("lid", [[0.0, 0.0, 10.0]], 0.5, 0.3,
                    motion=(AxisMotion("fixed"), AxisMotion("fixed"), AxisMotion("free")), mass=2.0)
    planes = [Plane([0, 0, 0], [0, 0, 1], 0.3, "floor"),
              Plane([0, 0, 0.99], [0, 0, -1], 0.3, "face", wall="lid")]
    scene = Scene(Grains([[0.0, 0.0, 0.5]], 0.5), gravity=[0, 0, 0], planes=planes, walls=[lid],
                  grain_friction=0.3, overlap_tolerance=None)  # the overlap is the point
    sim = Simulation(scene, SolverSettings(projection_slop=SLOP, projection_tol=PROJECTION_TOL))
    rep = sim.step(H)
    lo, hi = sim.cs.kind_range("grain-wall-plane")
    assert hi - lo == 1 and kinds.KINDS[kinds.index("grain-wall-plane")].law is kinds.free_wall
    # each sweep moves the grain down by its share (M / (m + M)) and the floor pushes it back
    # up: the lid's rise converges geometrically, to PROJECTION_TOL slop at the end
    assert sim.wall_disp[0, 2] == pytest.approx(0.01 - 2 * SLOP, abs=2 * PROJECTION_TOL * SLOP)
    assert sim.x[0, 2] - 0.5 >= -(1 + PROJECTION_TOL) * SLOP
    assert rep.projection_sweeps > 2 and np.all(sim.wall_v == 0.0)
