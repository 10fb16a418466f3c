"""The engine as a library: moving planes, restarting from a state, the cell at rest."""

import numpy as np
import pytest

from wallfriction.engine import Grains, Plane, Scene, Simulation, SolverSettings
from wallfriction.scenes import shear_cell

H = 1e-3


def test_a_sphere_on_a_conveyor_belt_reaches_two_sevenths_of_its_speed():
    """A sphere at rest on a floor plane sliding at U along x: friction accelerates and spins
    it until it rolls on the belt. Its angular momentum about the contact point, I w_y + m r v,
    is conserved (friction and the normal force act there, gravity through the centre) and
    starts at 0, with I = (2/5) m r^2; rolling means the contact point moves with the belt,
    v - w_y r = U. So v = 2 U / 7 exactly, reached at t = 2 U / (7 mu g) and kept (rolling on a
    belt at constant speed needs no force). Each step conserves that angular momentum exactly
    (dv = P / m, dw_y = -(r / I) P), so only the solver tolerance (1e-12) limits the answer."""
    U, mu = 1.0, 0.5
    scene = Scene(Grains([[1.0, 1.0, 0.5]], 0.5),
                  planes=[Plane([0, 0, 0], [0, 0, 1], mu, "belt", velocity=[U, 0, 0])])
    sim = Simulation(scene, SolverSettings(tol=1e-12, max_sweeps=100))
    t_roll = 2 * U / (7 * mu)
    while sim.time < t_roll + 0.1:
        sim.step(H)
    assert sim.v[0, 0] == pytest.approx(2 * U / 7, rel=1e-9)
    assert sim.v[0, 0] - sim.w[0, 1] * 0.5 == pytest.approx(U, rel=1e-9)  # rolling on the belt
    assert sim.plane_force[0, 0] == pytest.approx(0.0, abs=1e-9)  # no force once rolling
    # the belt stays where it is: only its tangential velocity matters
    assert sim.x[0, 2] == pytest.approx(0.5, abs=1e-12)


def test_a_rising_piston_carries_a_grain():
    """A plane moving up at w (a piston) under a resting grain: the grain rides on it at w,
    the plane's displacement is w t, and the force on the piston is the grain's weight (it
    does not accelerate)."""
    w = 0.2
    scene = Scene(Grains([[1.0, 1.0, 0.5]], 0.5),
                  planes=[Plane([0, 0, 0], [0, 0, 1], 0.3, "piston", velocity=[0, 0, w])])
    sim = Simulation(scene, SolverSettings(tol=1e-12, max_sweeps=100))
    for _ in range(2000):
        sim.step(H)
    assert sim.plane_disp[0, 2] == pytest.approx(w * sim.time, rel=1e-12)
    assert sim.v[0, 2] == pytest.approx(w, rel=1e-9)
    # in the first step the grain goes from rest to w, so the theta-method (theta = 1/2) moves
    # it by w h / 2 while the piston moves by w h: an overlap of w h / 2 that the inelastic law
    # never pushes back (no position correction), and that never grows
    assert sim.x[0, 2] - sim.plane_disp[0, 2] == pytest.approx(0.5 - 0.5 * w * H, abs=1e-9)
    assert sim.plane_force[0, 2] == pytest.approx(-sim.mass[0], rel=1e-9)


def test_a_piston_from_afar_catches_a_grain():
    """A plane rising at 1 towards a grain floating 2.5 d above it (no gravity): the grain does
    not move, so only the plane's own motion can refresh the candidate lists. It must not pass
    through: from t = 2.5 the grain rides on it at 1 (restitution 0)."""
    scene = Scene(Grains([[1.0, 1.0, 3.0]], 0.5), gravity=[0, 0, 0],
                  planes=[Plane([0, 0, 0], [0, 0, 1], 0.3, "piston", velocity=[0, 0, 1.0])])
    sim = Simulation(scene)
    for _ in range(3500):
        sim.step(H)
    assert sim.v[0, 2] == pytest.approx(1.0, rel=1e-9)
    assert sim.x[0, 2] - sim.plane_disp[0, 2] == pytest.approx(0.5, abs=1e-3)  # gap closed, held


def test_moving_plane_state_survives_a_checkpoint():
    """plane_disp is part of the state: a restored simulation goes on bit for bit."""
    def make():
        return Simulation(Scene(Grains([[1.0, 1.0, 0.5], [2.2, 1.0, 0.5]], 0.5),
                                planes=[Plane([0, 0, 0], [0, 0, 1], 0.5, "belt", velocity=[0.7, 0, 0.01])]))
    a = make()
    for _ in range(50):
        a.step(H)
    b = make()
    b.load_state_dict(a.state_dict())
    for _ in range(50):
        a.step(H)
        b.step(H)
    assert np.array_equal(a.x, b.x) and np.array_equal(a.plane_disp, b.plane_disp)


def test_current_scene_restarts_from_the_state(packing):
    """current_scene holds the state: grains where and as fast as they are, the walls moved by
    their displacement, the free top wall at its velocity and mass."""
    sim = Simulation(shear_cell.scene_from_packing(packing, 0.5, 0.3, V=1.0, M=0.2))
    for _ in range(50):
        sim.step(2e-3)
    again = Simulation(sim.current_scene(), sim.settings)
    assert np.array_equal(again.x, sim.x) and np.array_equal(again.v, sim.v)
    assert np.array_equal(again.w, sim.w)
    assert np.array_equal(again.wall_v, sim.wall_v)
    sim._place_spheres()
    again._place_spheres()
    assert np.allclose(again.sph_pos, sim.sph_pos, rtol=0, atol=1e-12)
    assert again.wall_mass[shear_cell.TOP_WALL] == sim.wall_mass[shear_cell.TOP_WALL]
    again.step(2e-3)  # and it runs on


def test_cell_at_rest_from_a_packing(packing):
    """scene_from_packing with V = 0 and no M: the bottom wall at rest, the top wall with the
    packing's reference load, the sidewalls with mu_pw."""
    scene = shear_cell.scene_from_packing(packing, 0.5, 0.2)
    bottom, top = scene.walls[shear_cell.BOTTOM_WALL], scene.walls[shear_cell.TOP_WALL]
    assert [m.velocity for m in bottom.motion] == [0.0, 0.0, 0.0]
    assert top.mass == pytest.approx(float(packing["reference_load"]) * scene.grains.masses.sum())
    assert [p.friction for p in scene.planes] == [0.2, 0.2]
    assert np.array_equal(scene.grains.positions, packing["positions"])
