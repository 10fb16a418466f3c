"""Kernels loaded from numba's on-disk cache run in a fresh process (engine/jit.py).

The sequence that crashed the accuracy study (numba issue 8578): one process caches the
default momentum solver, with nlgs.sweep_slabs; a second compiles the plain-NLGS solver around
the cached sweep_slabs; a third loads that solver from the cache and, without
jit.start_thread_pool, segfaults at its first step."""

import os
import subprocess
import sys
import textwrap

import pytest

SCRIPT = textwrap.dedent("""
    import sys
    from wallfriction.engine import AxisMotion, Grains, Plane, RigidWall, Scene, Simulation, SolverSettings
    grains = Grains([[1.0, 1.0, 1.0], [2.05, 1.0, 1.0], [3.1, 1.0, 1.0], [4.2, 1.0, 1.0]], 0.5,
                    velocities=[[0.1, 0, 0]] + [[0, 0, 0]] * 3)
    walls = [RigidWall("driven", [[1.0, 1.0, -0.05]], 0.5, 0.5,
                       motion=(AxisMotion("prescribed", 1.0), AxisMotion(), AxisMotion())),
             RigidWall("free", [[1.5, 1.0, 2.0]], 0.5, 0.5,
                       motion=(AxisMotion(), AxisMotion(), AxisMotion("free")), mass=10.0)]
    scene = Scene(grains, periodic={"x": 6.0}, planes=[Plane([0, 0, 0], [0, 1, 0], 0.5, "side")],
                  walls=walls, grain_friction=0.5)
    sim = Simulation(scene, SolverSettings(momentum=float(sys.argv[1])))
    for _ in range(3):
        sim.step(1e-3)
    print("stepped")
""")


@pytest.mark.parametrize("threads", ["1", "2"])
def test_cached_solvers_run_in_later_processes(tmp_path, threads):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), NUMBA_NUM_THREADS=threads,
               WALLFRICTION_NUMBA_CACHE="1")
    for momentum in ("0.9", "0.0", "0.0"):  # the third loads what the second compiled
        run = subprocess.run([sys.executable, "-c", SCRIPT, momentum], env=env, capture_output=True,
                             text=True, timeout=600)
        assert run.returncode == 0 and "stepped" in run.stdout, (
            f"momentum {momentum}: exit {run.returncode}\n{run.stderr[-2000:]}")
