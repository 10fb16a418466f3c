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
    from wallfriction.engine import Simulation, SolverSettings
    from wallfriction.engine.warmup import tiny_scene
    sim = Simulation(tiny_scene(0.5), SolverSettings(momentum=float(sys.argv[1])))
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
