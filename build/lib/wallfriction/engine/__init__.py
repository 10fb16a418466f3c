"""The contact-dynamics engine: scenes, the Moreau-Jean step, the NLGS solver.

Public API::

    from wallfriction.engine import Scene, Grains, Plane, RigidWall, AxisMotion
    from wallfriction.engine import Simulation, SolverSettings, StepReport

    sim = Simulation(scene, SolverSettings(tol=1.666e-4))
    report = sim.step(1e-3)
"""

from wallfriction.engine.scene import AxisMotion, Grains, Plane, RigidWall, Scene, SceneError
from wallfriction.engine.step import Simulation, SimulationError, SolverSettings, StepReport

__all__ = [
    "AxisMotion", "Grains", "Plane", "RigidWall", "Scene", "SceneError",
    "Simulation", "SimulationError", "SolverSettings", "StepReport",
]
