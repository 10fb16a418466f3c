"""Speed of two versions of the package, in one run: a benchmark script run alternately on each.

Each round runs every benchmark once on the old source tree and once on the new one (the order
alternating between rounds, so that a slow drift of the machine falls on both), with
PYTHONPATH pointing at that tree's src/, in that tree's folder, and the benchmark script itself
taken from this checkout (benchmarks use the public API only). The last line of each run is its
JSON; the medians of the named figures over the rounds and their ratio new / old are printed.

    python benchmarks/compare_versions.py --old OLD_CHECKOUT --new NEW_CHECKOUT --rounds 3 \\
        --bench "solver.py --n 2000 --steps 20" sweep_updates_per_s step_ms_median \\
        --bench "paper_cost.py --state S.nc --timed 0.2" cpu_seconds_per_d_default

A key may name a nested figure by its path, joined by "/": ``cases/V0.1/project_cpu_s_per_d``.
The last line printed is one JSON object.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import statistics
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def run(tree: Path, command: str) -> dict:
    script, *args = shlex.split(command)
    env = dict(os.environ, PYTHONPATH=str(tree / "src"))
    # in the tree's folder: a benchmark that reads config.yaml reads that version's
    out = subprocess.run([sys.executable, str(HERE / script), *args], env=env, capture_output=True,
                         text=True, check=True, cwd=tree)
    return json.loads(out.stdout.strip().splitlines()[-1])


def figure(result: dict, key: str) -> float:
    """The figure at ``key`` ("a/b/c" for result["a"]["b"]["c"])."""
    for part in key.split("/"):
        result = result[part]
    return float(result)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--old", required=True, type=Path)
    ap.add_argument("--new", required=True, type=Path)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--bench", nargs="+", action="append", required=True, metavar=("COMMAND", "KEY"),
                    help="a benchmark command (script and arguments, from benchmarks/; absolute paths) "
                    "and the JSON keys to compare")
    args = ap.parse_args(argv)
    values = {}
    for r in range(args.rounds):
        for command, *keys in args.bench:
            order = ("old", "new") if r % 2 == 0 else ("new", "old")
            for which in order:
                result = run(getattr(args, which), command)
                for key in keys:
                    per_version = values.setdefault(f"{command} :: {key}", {})
                    per_version.setdefault(which, []).append(figure(result, key))
                shown = ", ".join(f"{k} {figure(result, k):.4g}" for k in keys)
                print(f"round {r + 1} {which} {command}: {shown}", file=sys.stderr, flush=True)
    out = {"old": str(args.old), "new": str(args.new), "rounds": args.rounds, "figures": {}}
    for name, v in values.items():
        old, new = statistics.median(v["old"]), statistics.median(v["new"])
        out["figures"][name] = {"old_median": old, "new_median": new, "new_over_old": new / old,
                                "old": v["old"], "new": v["new"]}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
