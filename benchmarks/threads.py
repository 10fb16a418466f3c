"""Two threads against one, on an idle machine and beside a busy process (issue: 2 threads were
8-200x slower than 1 when another process took a core).

Every configuration runs in its own process (numba fixes its thread count and threading layer
at start): the sheared cell (V~ = 1, M~ = 0.2, mu_pw = 0.3) from one packing, ``--warm`` steps
to settle the solver, then ``--steps`` timed steps; the figure is the median wall time of a
step. "busy" starts one ``while True: pass`` process beside it (ended by its pid).

Usage: python benchmarks/threads.py [--n 1000] [--steps 60] [--layers default,omp-passive,workqueue]
The packing is prepared once (not brought to rest: the benchmark shears it) and cached in
benchmarks/.cache. The last line printed is one JSON object.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

CACHE = Path(__file__).parent / ".cache"


def packing_path(n: int, seed: int) -> Path:
    path = CACHE / f"threads_packing_N{n}_seed{seed}.npz"
    if not path.exists():
        import numpy as np

        from wallfriction.scenes.shear_cell import prepare_packing

        CACHE.mkdir(exist_ok=True)
        # settle_time 5 as in config.yaml: deposition may last 10 x that, enough for 10000 grains
        p = prepare_packing(n, seed, settle_time=5.0, fine_steps=10, rest_max_time=0.0,
                            log=lambda m: print(m, file=sys.stderr, flush=True))
        np.savez(path, **p)
    return path


def child(args) -> None:
    """One configuration: print the median step time (s) and the threading layer used."""
    import numba
    import numpy as np

    from wallfriction.simulate import CaseSpec, build_case

    with np.load(args.packing) as d:
        packing = {k: d[k] for k in d.files}
    spec = CaseSpec(case="threads", V=1.0, M=0.2, mu_pw=0.3)
    sim = build_case(spec, packing)
    sim.settings.adaptive_threads = args.adaptive
    for _ in range(args.warm):
        sim.step(spec.dt)
    times, sweeps = [], []
    for _ in range(args.steps):
        t0 = time.perf_counter()
        rep = sim.step(spec.dt)
        times.append(time.perf_counter() - t0)
        sweeps.append(rep.sweeps)
    print(json.dumps({"median_step_s": float(np.median(times)), "mean_step_s": float(np.mean(times)),
                      "sweeps": float(np.median(sweeps)), "layer": numba.threading_layer(),
                      "threads": numba.get_num_threads(), "swaps": sim.thread_choice.swaps}))


def run_one(packing, threads, layer, busy, steps, warm, timeout, adaptive=False):
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads))
    if layer == "omp-passive":  # GNU OpenMP, threads sleep at once at a barrier instead of spinning
        env.update(NUMBA_THREADING_LAYER="omp", OMP_WAIT_POLICY="PASSIVE")
    elif layer != "default":
        env["NUMBA_THREADING_LAYER"] = layer
    hog = subprocess.Popen([sys.executable, "-c", "while True: pass"]) if busy else None
    try:
        out = subprocess.run([sys.executable, __file__, "--child", "--packing", str(packing),
                              "--steps", str(steps), "--warm", str(warm)]
                             + (["--adaptive"] if adaptive else []), env=env,
                             capture_output=True, text=True, timeout=timeout)
        if out.returncode != 0:
            return {"error": out.stderr.strip().splitlines()[-1]}
        return json.loads(out.stdout.strip().splitlines()[-1])
    except subprocess.TimeoutExpired:
        return {"error": f"timed out after {timeout} s"}
    finally:
        if hog:
            hog.kill()
            hog.wait()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--steps", type=int, default=60)
    ap.add_argument("--warm", type=int, default=20)
    ap.add_argument("--layers", default="default")
    ap.add_argument("--timeout", type=float, default=300.0)
    ap.add_argument("--child", action="store_true")
    ap.add_argument("--packing")
    ap.add_argument("--adaptive", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(args)
        return
    packing = packing_path(args.n, args.seed)
    rows = {}
    # 1 thread; 2 threads fixed (adaptive_threads off); 2 threads with the run-time choice
    runs = (("1t", 1, False), ("2t", 2, False), ("2t-adaptive", 2, True))
    for layer in args.layers.split(","):
        for busy in (False, True):
            for name, threads, adaptive in runs:
                r = run_one(packing, threads, layer, busy, args.steps, args.warm, args.timeout, adaptive)
                key = f"{layer}_{'busy' if busy else 'idle'}_{name}"
                rows[key] = r
                print(key, r, file=sys.stderr, flush=True)
    summary = {"n": args.n, "steps": args.steps}
    for layer in args.layers.split(","):
        for state in ("idle", "busy"):
            one = rows[f"{layer}_{state}_1t"]
            for name in ("2t", "2t-adaptive"):
                two = rows[f"{layer}_{state}_{name}"]
                if "mean_step_s" in one and "mean_step_s" in two:
                    # mean, not median: the probes of the slow mode are part of the cost
                    summary[f"{layer}_{state}_{name}_over_1t_time"] = two["mean_step_s"] / one["mean_step_s"]
    summary["runs"] = rows
    print(json.dumps(summary))


if __name__ == "__main__":
    main()
