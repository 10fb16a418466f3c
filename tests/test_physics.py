"""Known answers. Single-contact scenes are solved exactly in one sweep (diagonal W, closed
form), and the Moreau-Jean update is exact for constant accelerations, so those tolerances
are round-off; many-contact scenes carry the solver tolerance, argued at each test."""

import math

import numpy as np
import pytest

from wallfriction.engine import Grains, Plane, Scene, Simulation, SolverSettings
from wallfriction.scenes.builders import lattice_grains

H = 1e-3


def _incline(theta_deg, mu):
    th = math.radians(theta_deg)
    scene = Scene(Grains([[0.0, 0.0, 0.5]], 0.5), gravity=[math.sin(th), 0.0, -math.cos(th)],
                  planes=[Plane([0, 0, 0], [0, 0, 1], mu, "floor")], grain_friction=mu)
    return Simulation(scene), th


@pytest.mark.parametrize("theta_deg,mu", [(10, 0.1), (30, 0.3), (60, 0.5)])
def test_sphere_rolls_below_threshold(theta_deg, mu):
    """tan(theta) <= 7/2 mu: rolling without slipping at (5/7) g sin(theta)."""
    sim, th = _incline(theta_deg, mu)
    assert math.tan(th) <= 3.5 * mu
    for _ in range(500):
        rep = sim.step(H)
    a = sim.v[0, 0] / sim.time
    assert a == pytest.approx(5.0 / 7.0 * math.sin(th), rel=1e-9)
    # no slip at the contact point: v_x + r w_y... contact point velocity is v - r w x e_z
    assert abs(sim.v[0, 0] - 0.5 * sim.w[0, 1]) < 1e-9
    assert rep.residual < 1e-9 and abs(sim.v[0, 2]) < 1e-12


@pytest.mark.parametrize("theta_deg,mu", [(30, 0.1), (70, 0.5)])
def test_sphere_slides_above_threshold(theta_deg, mu):
    """tan(theta) > 7/2 mu: sliding at g (sin - mu cos); spin-up at (5/2) mu g cos / r."""
    sim, th = _incline(theta_deg, mu)
    assert math.tan(th) > 3.5 * mu
    for _ in range(500):
        sim.step(H)
    assert sim.v[0, 0] / sim.time == pytest.approx(math.sin(th) - mu * math.cos(th), rel=1e-9)
    assert sim.w[0, 1] / sim.time == pytest.approx(2.5 * mu * math.cos(th) / 0.5, rel=1e-9)


def test_head_on_collision_is_perfectly_inelastic():
    """Restitution 0: both leave with the common velocity of momentum conservation."""
    grains = Grains([[0, 0, 0], [1.05, 0, 0]], [0.5, 0.4], velocities=[[1, 0, 0], [-0.5, 0, 0]])
    sim = Simulation(Scene(grains, gravity=[0, 0, 0]))
    m = sim.mass
    p0 = m @ sim.v
    for _ in range(200):
        sim.step(H)
    common = p0[0] / m.sum()
    assert np.allclose(sim.v[:, 0], common, rtol=1e-12)
    assert np.allclose(m @ sim.v, p0, rtol=1e-12, atol=1e-15)


def test_resting_sphere_carries_its_weight():
    sim = Simulation(Scene(Grains([[0, 0, 0.5]], 0.5), planes=[Plane([0, 0, 0], [0, 0, 1], 0.5)]))
    for _ in range(10):
        rep = sim.step(H)
        assert sim.plane_force[0] == pytest.approx([0.0, 0.0, -sim.mass[0]], abs=1e-12)
    assert rep.sweeps == 1 and abs(sim.x[0, 2] - 0.5) < 1e-15


def test_settled_column_floor_force_equals_weight():
    """A column of 12 touching grains of unequal sizes on a frictional floor. Internal impulses
    cancel exactly, so per step the floor impulse is W h minus the column's momentum change;
    once settled that change is at the level of the solver tolerance (tol = 1e-9 on relative
    velocity changes), and the floor force must equal the weight within it."""
    rng = np.random.default_rng(7)
    radii = rng.uniform(0.45, 0.55, 12)
    z = radii[0] + np.concatenate([[0.0], np.cumsum(radii[:-1] + radii[1:])])
    pos = np.column_stack([np.full(12, 1.0), np.full(12, 1.0), z])
    scene = Scene(Grains(pos, radii), planes=[Plane([0, 0, 0], [0, 0, 1], 0.5, "floor")])
    sim = Simulation(scene, SolverSettings(tol=1e-9, max_sweeps=100000))
    weight = sim.mass.sum()
    for _ in range(20):
        p_before = (sim.mass @ sim.v)[2]
        rep = sim.step(H)
        assert rep.converged
        dp = abs((sim.mass @ sim.v)[2] - p_before) / H
    assert dp < 1e-6 * weight, "column not at rest"
    assert -sim.plane_force[0, 2] == pytest.approx(weight, abs=dp + 1e-12 * weight)
    assert np.allclose(sim.x[:, 2], z, atol=1e-9)


def test_momentum_conserved_across_periodic_boundary():
    """Frictional grains colliding through the x boundary in a fully periodic box without
    gravity: internal impulses are equal and opposite, so momentum is conserved to round-off."""
    rng = np.random.default_rng(3)
    pos, radii = lattice_grains([0.55, 0.55, 0.55], [4, 3, 3], 1.16, 0.9, 1.1, jitter=0.03, seed=3)
    vel = rng.normal(size=pos.shape)
    box = {"x": 4.64, "y": 3.48, "z": 3.48}
    scene = Scene(Grains(pos, radii, velocities=vel), gravity=[0, 0, 0], periodic=box)
    sim = Simulation(scene)
    p0 = sim.mass @ sim.v
    crossed = False
    for _ in range(400):
        x_before = sim.x[:, 0].copy()
        sim.step(H)
        crossed |= bool(np.any(np.abs(sim.x[:, 0] - x_before) > 2.0))
    assert crossed, "no grain crossed the periodic boundary"
    assert np.allclose(sim.mass @ sim.v, p0, atol=1e-12 * np.abs(sim.mass @ np.abs(vel)).max())


def test_contact_impulses_never_add_energy():
    """Over every converged step the impulses only dissipate: K(v_end) <= K(v_free). With the
    step solved to tol = 1e-8 the remaining round-off is far below 1e-9 of the energy."""
    rng = np.random.default_rng(11)
    pos, radii = lattice_grains([0.55, 0.55, 0.55], [4, 4, 4], 1.06, 0.9, 1.0, jitter=0.03, seed=5)
    vel = rng.normal(scale=0.5, size=pos.shape)
    scene = Scene(Grains(pos, radii, velocities=vel), gravity=[0, 0, -1],
                  periodic={"x": 4.3, "y": 4.3}, planes=[Plane([0, 0, 0], [0, 0, 1], 0.6)])
    sim = Simulation(scene, SolverSettings(tol=1e-8, max_sweeps=20000))
    for _ in range(150):
        ke = sim.kinetic_energy()
        rep = sim.step(H)
        assert rep.converged
        assert rep.impulse_work <= 1e-9 * max(ke, 1e-12)


def test_quad_measure_when_every_contact_opens():
    """All impulses vanishing while the last changes do not (grains leaving contact) must not
    read as a breakdown: before the floor, sum |W P|^2 ~ 1e-320 against changes ~1e-10 gave inf
    (found in a collisional V~ = 10 reference run at step 7530)."""
    from wallfriction.engine.nlgs import QUAD_FLOOR, quad_measure

    assert math.isfinite(quad_measure(1e-10, 1e-320, 5))
    assert quad_measure(0.0, 0.0, 3) == 0.0
    # the floor is invisible for impulses of any physical size: relative change 2e-3
    assert quad_measure(4e-6 * 10, 1.0 * 10, 10) == pytest.approx(2e-3, rel=1e-12)
    # vanishing impulses: converged when the changes are below tol times the floor
    assert quad_measure(7 * (1e-4 * QUAD_FLOOR) ** 2, 0.0, 7) == pytest.approx(1e-4)


def test_natural_map_residual_when_every_impulse_vanishes():
    """The relative residual has the Quad floor too (in impulse units, rho QUAD_FLOOR): one
    plane contact closing at 1e-8 with a denormal impulse gave 1e-8 / 1e-160 before; now the
    closed form |r| / (rho QUAD_FLOOR) = (rho 1e-8) / (rho 1e-10) = 100, and for an impulse of
    physical size the floor changes nothing."""
    from wallfriction.engine import kinds
    from wallfriction.engine.nlgs import diagnose
    from wallfriction.engine.state import Bodies, Contacts

    def residual(pz):
        one = np.zeros((1, 3))
        idx = np.zeros(1, np.int64)
        normal, impulse = np.array([[0.0, 0.0, 1.0]]), np.array([[0.0, 0.0, pz]])
        v = np.array([[0.0, 0.0, -1e-8]])  # closing on the plane (static velocity 0)
        block = np.zeros((1, 3, 3))
        start = np.zeros(kinds.N_KINDS + 1, np.int64)  # one grain-plane contact
        start[kinds.index("grain-plane") + 1:] = 1
        contact = Contacts(start, 1, idx, idx, normal, np.zeros(1), np.array([2.0]), np.array([2.0]),
                           np.array([0.5]), np.array([0.5]), np.array([0.3]), impulse, block, block, block)
        bodies = Bodies(v, one.copy(), np.array([0.5]), np.ones(1), np.ones(1), one.copy(), one.copy(),
                        one.copy(), True)
        return diagnose(contact, bodies, np.zeros(1))[0]

    assert residual(1e-160) == pytest.approx(100.0, rel=1e-9)
    # rho = 1 / W_nn = 0.5: r_n = -0.5e-8 against |P| = 1
    assert residual(1.0) == pytest.approx(0.5e-8, rel=1e-9)
