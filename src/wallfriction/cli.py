"""Command line: ``python -m wallfriction <command> ...`` (one subcommand per workflow step)."""

from __future__ import annotations

import argparse
import json
import sys


def _run_scene(args) -> int:
    from wallfriction.engine import Simulation
    from wallfriction.io.scene_run import run_scene
    from wallfriction.scenes.scenefile import load_scene

    scene, settings, run, text = load_scene(args.scene)
    dt = args.dt if args.dt is not None else run.get("dt")
    steps = args.steps if args.steps is not None else run.get("steps")
    every = args.sample_every
    if every is None:
        every = run.get("sample_every", max(1, (steps or 1) // 10))
    if dt is None or steps is None:
        print("error: give --dt and --steps (or run.dt and run.steps in the scene file)", file=sys.stderr)
        return 2
    if dt <= 0 or steps < 1 or every < 1:
        print("error: --dt must be > 0, --steps and --sample-every >= 1", file=sys.stderr)
        return 2
    sim = Simulation(scene, settings)
    log = (lambda s: print(s, file=sys.stderr)) if not args.quiet else None
    ds = run_scene(sim, steps, dt, every, args.output, log=log,
                   attrs={"scene_file": str(args.scene), "scene_yaml": text,
                          "solver_settings": json.dumps(settings.__dict__)})
    not_conv = int((ds["converged"] == 0).sum())
    print(f"wrote {args.output}: {ds.sizes['sample']} samples, {steps} steps, "
          f"{not_conv} non-converged steps, median sweeps {float(ds['sweeps'].median()):.0f}",
          file=sys.stderr)
    return 0


def _scene_schema(args) -> int:
    from wallfriction.scenes.scenefile import scene_schema

    print(json.dumps(scene_schema(), indent=2))
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="wallfriction", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run-scene", help="run a scene file and write sampled states to NetCDF")
    p.add_argument("scene", help="scene YAML file (see `wallfriction scene-schema`)")
    p.add_argument("--steps", type=int, help="number of time steps")
    p.add_argument("--dt", type=float, help="time step, in sqrt(d/g)")
    p.add_argument("--sample-every", type=int, help="steps between samples")
    p.add_argument("-o", "--output", required=True, help="NetCDF file to write")
    p.add_argument("-q", "--quiet", action="store_true")
    p.set_defaults(func=_run_scene)
    p = sub.add_parser("scene-schema", help="print the JSON schema of scene files")
    p.set_defaults(func=_scene_schema)
    args = parser.parse_args(argv)
    from wallfriction.engine import SceneError, SimulationError

    try:
        return args.func(args)
    except (SceneError, SimulationError, FileNotFoundError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    raise SystemExit(main())
