"""Kernels loaded from numba's on-disk cache run in a fresh process (engine/jit.py).

The sequence that crashed the accuracy study (numba issue 8578): one process caches the
default momentum solver, with nlgs.sweep_slabs; a second compiles the plain-NLGS solver around
the cached sweep_slabs; a third loads that solver from the cache and, without
jit.start_thread_pool, segfaults at its first step.

With numba 0.68 the sequence no longer crashes without jit.start_thread_pool, on one thread or
two (measured 2026-12-17 by replacing it with a function that starts nothing): the
numba.set_num_threads that the thread choice calls before every solve starts the pool too. The
test stays as the check that a solver compiled around a cached parallel kernel runs when loaded
by a later process, on two threads (the parallel path; one thread cost as much again, 2 min of
compiling, and never crashed)."""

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


@pytest.mark.slow
def test_cached_solvers_run_in_later_processes(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), NUMBA_NUM_THREADS="2",
               WALLFRICTION_NUMBA_CACHE="1")
    for momentum in ("0.9", "0.0", "0.0"):  # the third loads what the second compiled
        run = subprocess.run([sys.executable, "-c", SCRIPT, momentum], env=env, capture_output=True,
                             text=True, timeout=600)
        assert run.returncode == 0 and "stepped" in run.stdout, (
            f"momentum {momentum}: exit {run.returncode}\n{run.stderr[-2000:]}")


def test_without_a_cache_folder_the_kernels_go_to_the_guarded_user_cache(tmp_path):
    """No NUMBA_CACHE_DIR: the cache is the user's, in a source-hash subfolder, and nothing is
    written into the package (numba's default __pycache__ has no guard against stale callees)."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    pkg = Path(__file__).resolve().parents[1] / "src" / "wallfriction"
    before = {p for p in pkg.rglob("*.nbi")}
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["XDG_CACHE_HOME"] = str(tmp_path)
    code = ("import numba, numpy as np; from wallfriction.engine import nlgs; "
            "nlgs.quad_measure(1.0, 4.0, 1); print(numba.config.CACHE_DIR)")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    folder = Path(out.stdout.strip())
    assert folder.parent == tmp_path / "wallfriction" / "numba" and folder.name.startswith("src-")
    assert any(folder.rglob("*quad_measure*.nbi"))
    assert {p for p in pkg.rglob("*.nbi")} == before
