import numpy as np

from wallfriction.engine import Grains, Plane, Scene, Simulation
from wallfriction.engine.step import _carry


def test_carry_matches_pairs_by_identity():
    old_a, old_b = np.array([0, 1, 2, 5]), np.array([3, 4, 9, 7])
    old_P = np.arange(12.0).reshape(4, 3)
    new_a, new_b = np.array([5, 0, 8]), np.array([7, 3, 1])
    P = _carry(old_a, old_b, old_P, new_a, new_b, 10)
    assert np.array_equal(P, [old_P[3], old_P[0], [0, 0, 0]])


def test_warm_start_survives_a_rebuild_and_saves_sweeps():
    """A resting column: after a forced rebuild the stored impulses are found again, so the
    next step converges in one sweep, while a cold step needs many."""
    radii = np.full(8, 0.5)
    pos = np.column_stack([np.ones(8), np.ones(8), 0.5 + np.arange(8.0)])
    sim = Simulation(Scene(Grains(pos, radii), planes=[Plane([0, 0, 0], [0, 0, 1], 0.5)]))
    for _ in range(5):
        sim.step(1e-3)
    sim._pairs_ref = None  # force a rebuild
    warm = sim.step(1e-3)
    assert warm.rebuilt and warm.sweeps == 1
    cold = sim.step(1e-3, cold=True)
    assert cold.sweeps > 5
