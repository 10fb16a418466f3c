"""The contact-kind table (engine/kinds/) and its worked example, the wall plane: a plane that
is a face of a rigid wall, so that the grains push it (a lid free along its normal)."""

import numpy as np
import pytest

from wallfriction.engine import AxisMotion, Grains, Plane, RigidWall, Scene, Simulation, SolverSettings, kinds
from wallfriction.engine.scene import SceneError


def test_every_kind_has_the_law_functions_the_stages_call():
    for kind in kinds.KINDS:
        for name in ("delassus", "sweep", "apply", "velocity", "force"):
            assert callable(getattr(kind.law, name)), f"{kind.name}: law has no {name}"
        assert kind.group in kinds.GROUPS
        assert kind.split in (kinds.PAIR, kinds.ONE, kinds.SERIAL)
    assert len(set(kinds.NAMES)) == len(kinds.NAMES)


def _lid_scene(mass=2.0, gap=0.01, friction=0.3):
    """One grain (d = 1, m = 1) on a floor, under a lid: a wall free along z whose only contact
    is its face, a plane at the grain's top plus ``gap`` (the wall's sphere is far above)."""
    grains = Grains([[0.0, 0.0, 0.5]], 0.5)
    lid = RigidWall("lid", [[0.0, 0.0, 10.0]], 0.5, friction,
                    motion=(AxisMotion("fixed"), AxisMotion("fixed"), AxisMotion("free")), mass=mass)
    planes = [Plane([0, 0, 0], [0, 0, 1], friction, "floor"),
              Plane([0, 0, 1.0 + gap], [0, 0, -1], friction, "face", wall="lid")]
    return Scene(grains, planes=planes, walls=[lid], grain_friction=friction)


def test_a_lid_face_carries_the_weight_of_the_lid():
    """The lid falls onto the grain and rests there: its face pushes the grain down with the
    lid's weight M g, the floor carries (m + M) g, and the face sits on the grain's top.

    At rest every contact is closed and sticks, and each step's solve meets tol (Quad, a
    relative velocity change): the impulses are then the static ones to about tol relative,
    so the forces are compared at 10 tol, and the lid's velocity is that relative error of the
    velocity change of a step, tol g h = 1.7e-7, below the 1e-6 asked. A loaded contact's gap
    closes within a step (the gap term) and an overlap is never pushed back, so the face sits
    at the grain's top to the overlap of the impact: at most theta h v with v = sqrt(2 g 0.01)
    = 0.14, 7e-5, inside the 1e-3 asked."""
    mass = 2.0
    sim = Simulation(_lid_scene(mass), SolverSettings())
    h = 1e-3
    for _ in range(600):  # the lid falls the 0.01 gap in 0.14 time units, then rests
        sim.step(h)
    tol = sim.settings.tol
    assert sim.contact_arrays()["kind_names"][-1] == "grain-wall-plane"
    c = sim.contact_arrays()
    face = kinds.index("grain-wall-plane")
    assert np.count_nonzero(c["kind"] == face) == 1, "the face must touch the grain"
    assert sim.wall_force[0] == pytest.approx([0.0, 0.0, mass], abs=10 * tol * mass)
    assert sim.plane_force[0, 2] == pytest.approx(-(1.0 + mass), rel=10 * tol)
    assert sim.plane_force[1] == pytest.approx([0.0, 0.0, 0.0], abs=0.0), "a face's force is its wall's"
    face_z = 1.01 + sim.wall_disp[0, 2]
    assert face_z == pytest.approx(1.0, abs=1e-3)
    assert abs(sim.wall_v[0, 2]) < 1e-6


def test_a_face_moves_with_its_wall_and_survives_a_checkpoint():
    sim = Simulation(_lid_scene(), SolverSettings())
    for _ in range(50):
        sim.step(1e-3)
    assert sim.plane_disp[1] == pytest.approx(sim.wall_disp[0], abs=0.0)
    assert np.all(sim.plane_disp[0] == 0.0)
    twin = Simulation(_lid_scene(), SolverSettings())
    twin.load_state_dict(sim.state_dict())
    for _ in range(20):
        sim.step(1e-3)
        twin.step(1e-3)
    assert np.array_equal(sim.x, twin.x) and np.array_equal(sim.wall_v, twin.wall_v)


@pytest.mark.parametrize("change, message", [
    (dict(wall="none"), "no wall called"),
    (dict(friction=0.5), "differs from its wall"),
    (dict(velocity=[0.0, 0.0, 1.0]), "moves with it"),
])
def test_a_face_must_name_its_wall_and_share_its_friction(change, message):
    face = dict(point=[0, 0, 1.01], normal=[0, 0, -1], friction=0.3, name="face", wall="lid") | change
    lid = RigidWall("lid", [[0.0, 0.0, 10.0]], 0.5, 0.3,
                    motion=(AxisMotion("fixed"), AxisMotion("fixed"), AxisMotion("free")), mass=2.0)
    with pytest.raises(SceneError, match=message):
        Scene(Grains([[0.0, 0.0, 0.5]], 0.5), planes=[Plane(**face)], walls=[lid])

