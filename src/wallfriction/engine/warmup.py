"""Compile every kernel the engine can run, in one process (``python -m wallfriction compile``).

A tiny scene with every contact kind (grain-grain, a plane, a prescribed wall, a free wall) is
stepped with every solver path of Simulation.solve: heavy-ball momentum (the default), plain
NLGS in slabs and in the serial order, and the active-set schedule; each with friction and
without (no angular velocities). Parallel jobs then only read numba's cache, and never
compile the same kernel at the same time (jit.compile_once).
"""

from wallfriction.engine.scene import AxisMotion, Grains, Plane, RigidWall, Scene
from wallfriction.engine.step import Simulation, SolverSettings

SOLVER_PATHS = (
    {},  # the default: momentum 0.9, two slabs
    {"momentum": 0.0},
    {"momentum": 0.0, "slabs": 1},
    {"active_every": 2},  # the active-set schedule (opt-in), with momentum, in slabs
    {"active_every": 2, "momentum": 0.0, "slabs": 1},
)


def tiny_scene(mu: float) -> Scene:
    """Two grains in a periodic box with a sidewall plane, a driven wall and a wall free in z:
    every contact kind, friction ``mu`` everywhere."""
    grains = Grains([[1.0, 1.0, 1.0], [2.05, 1.0, 1.0]], 0.5, velocities=[[0.1, 0, 0], [0, 0, 0]])
    walls = [RigidWall("driven", [[1.0, 1.0, -0.05]], 0.5, mu,
                       motion=(AxisMotion("prescribed", 1.0), AxisMotion(), AxisMotion())),
             RigidWall("free", [[1.5, 1.0, 2.0]], 0.5, mu,
                       motion=(AxisMotion(), AxisMotion(), AxisMotion("free")), mass=10.0)]
    return Scene(grains, periodic={"x": 6.0}, planes=[Plane([0, 0, 0], [0, 1, 0], mu, "side")],
                 walls=walls, grain_friction=mu)


def compile_all() -> None:
    """Step the tiny scene a few times with every solver path and friction on and off."""
    for mu in (0.5, 0.0):
        scene = tiny_scene(mu)
        for path in SOLVER_PATHS:
            sim = Simulation(scene, SolverSettings(**path))
            for _ in range(3):
                sim.step(1e-3)
