"""Bitwise fingerprints of the engine: a SHA-256 of the full float64 state after a fixed run,
for every solver path and every scene example. Two commits print the same digests when the
engine's behaviour is bitwise unchanged (issue 19's check for a refactor).

Runs (each from scratch, seeded):
- the shear cell (N grains prepared quickly, V~ = 1, M~ = 0.2, mu_pw = 0.3, 5e-3 d per step)
  through every solve path: momentum (the default), plain NLGS and
  the active-set schedule, each serial (slabs 1) and slab-parallel (slabs 2 on two threads), and frictionless;
- every scene example (scenes/examples/*.yaml) at its own settings, ``--scene-steps`` steps.

Hashed after the run: positions, velocities, angular velocities, wall displacements and
velocities, the stored impulses (grain-grain, grain-wall, grain-plane), the wall and plane
forces, and every step's sweep count and Quad measure. A second digest per run, ``<run>/state``,
leaves the Quad measures out: a change in how the measure's sums are grouped (the serial sweep
sums each kind, then adds the kinds) rounds the measure differently and nothing else.

    python benchmarks/fingerprint.py [--n 400] [--steps 60] [--scene-steps 150] > digests.json
    python benchmarks/fingerprint.py --record tests/data/fingerprints.json

tests/test_fingerprint.py runs the smaller ``TEST_ARGS`` and compares with the digests that
``--record`` wrote, on the platform (compiler stack, CPU) they were recorded on.

The last line printed is one JSON object {run: digest}; compare two with `diff`. The engine
compiles without FMA contraction (engine/jit.py), so a refactor that keeps the arithmetic
gives the same digests; to compare with a commit before 2026-12-17, remove ``"contract"``
from that commit's FASTMATH_FLAGS first.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

import numba
import numpy as np

STATE = ("x", "v", "w", "wall_disp", "wall_v", "P_gg", "P_gw", "P_gp", "wall_force", "plane_force")
PATHS = {
    "momentum": {},
    "plain": {"momentum": 0.0},
    "active_set": {"active_every": 2},  # opt-in; its own digests, compared like the others
    # the position projection (the V~ = 0.1 group's), at a slop small enough that these short
    # runs push overlaps out in most steps
    "projection": {"projection_slop": 1e-5, "projection_tol": 1.0},
}


def digest(sim, reports, quad=True) -> str:
    h = hashlib.sha256()
    for name in STATE:
        h.update(name.encode())
        h.update(np.ascontiguousarray(getattr(sim, name), dtype=np.float64).tobytes())
    h.update(np.array([[r.sweeps, r.quad if quad else 0.0] for r in reports], dtype=np.float64).tobytes())
    return h.hexdigest()[:16]


def run(sim, dt, steps):
    """The run's two digests: everything, and everything but the Quad measures."""
    reports = [sim.step(dt) for _ in range(steps)]
    return digest(sim, reports), digest(sim, reports, quad=False)


def shear_cell_runs(n: int, steps: int, log) -> dict:
    from wallfriction.scenes.shear_cell import prepare_packing
    from wallfriction.simulate import CaseSpec, build_case

    packing = prepare_packing(n, 3, settle_time=0.5, fine_steps=5, rest_max_time=0.0,
                              fine_max_sweeps=10000)
    out = {}
    for slabs in (1, 2):
        for name, extra in PATHS.items():
            numba.set_num_threads(slabs)
            spec = CaseSpec(case="fingerprint", V=1.0, M=0.2, mu_pw=0.3, displacement_per_step=5e-3,
                            dt_max=5e-3, slabs=slabs, **extra)
            sim = build_case(spec, packing)
            sim.settings.adaptive_threads = False
            key = f"shear_{name}_slabs{slabs}"
            out[key], out[key + "/state"] = run(sim, spec.dt, steps)
            log(f"{key}: {out[key]} {out[key + '/state']}")
    numba.set_num_threads(1)
    spec = CaseSpec(case="fingerprint", V=1.0, M=0.2, mu_pw=0.0, mu=0.0, displacement_per_step=5e-3,
                    dt_max=5e-3, slabs=1)
    sim = build_case(spec, packing)
    out["shear_frictionless"], out["shear_frictionless/state"] = run(sim, spec.dt, steps)
    return out


def scene_runs(steps: int, log) -> dict:
    from wallfriction.engine import Simulation
    from wallfriction.scenes.scenefile import example_scenes, load_scene

    out = {}
    numba.set_num_threads(1)
    for path in example_scenes():
        scene, settings, spec, _ = load_scene(path)
        sim = Simulation(scene, settings)
        sim.settings.adaptive_threads = False
        key = f"scene_{path.stem}"
        out[key], out[key + "/state"] = run(sim, spec["dt"], min(steps, spec["steps"]))
        log(f"{key}: {out[key]} {out[key + '/state']}")
    return out


def platform() -> dict:
    """What the bits depend on besides the code: the compiler stack and the CPU it targets."""
    import llvmlite
    import llvmlite.binding

    return {"numba": numba.__version__, "llvmlite": llvmlite.__version__, "numpy": np.__version__,
            "cpu": llvmlite.binding.get_host_cpu_name()}


def fingerprints(n: int, steps: int, scene_steps: int, log=lambda s: None) -> dict:
    return shear_cell_runs(n, steps, log) | scene_runs(scene_steps, log)


# tests/test_fingerprint.py's runs: smaller than the default, the same paths and scenes
TEST_ARGS = {"n": 200, "steps": 20, "scene_steps": 40}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=400)
    ap.add_argument("--steps", type=int, default=60)
    ap.add_argument("--scene-steps", type=int, default=150)
    ap.add_argument("--record", metavar="JSON",
                    help="write the test's digests (its sizes, not --n ...) and this platform to JSON "
                         "(tests/data/fingerprints.json), after a change that alters the bits on purpose")
    args = ap.parse_args(argv)
    log = lambda s: print(s, file=sys.stderr, flush=True)  # noqa: E731
    if args.record:
        out = {"platform": platform(), "args": TEST_ARGS, "digests": fingerprints(**TEST_ARGS, log=log)}
        Path(args.record).write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")
    else:
        out = fingerprints(args.n, args.steps, args.scene_steps, log)
    print(json.dumps(out, indent=1, sort_keys=True))


if __name__ == "__main__":
    main()
