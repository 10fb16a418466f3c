"""The cost model (wallfriction/workflow.py, the `estimate` command and SLURM runtimes) against
what the archived runs cost.

For each case of an archive (its manifest.json): the model's one-thread CPU hours for the run it
actually made (its warm-up as it ended, ``warmup_done_displacement``, then its production), beside
the CPU hours the run recorded (``cpu_hours``: the process's CPU time over all its parts), and the
model's sweeps per step beside the run's median. Nothing runs; it takes a second.

    python benchmarks/cost_model.py [archive/paper ...]

Read the ratios knowing what the runs were: each ran beside another run on a 2-core machine, some
in part on two threads (their CPU time then counts both threads, about 2 / 1.72 of one thread's),
and the oldest in part on older engine commits (``part_commits``). The last line printed is one
JSON object.

On archive/paper's twelve runs (2026-12-25, benchmarks/results/cost_model_2026-12-25.json):
model / measured median 0.94; over the nine sheared runs (mu_pw > 0.05) median 0.92, range 0.79 -
1.01; the V~ = 1 plugs 1.8 and 2.0, the V~ = 10 plug 0.76. The constants before (commit 058d835):
median 1.72, sheared 1.62 (0.92 - 2.00).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# at N = 10000 the mu_pw = 0.05 cases are plugs (regime B or next to it), which need fewer sweeps
# than the model's sheared cell; the ratios are also given without them
PLUG_MU_PW = 0.05
sys.path.insert(0, str(ROOT / "src"))


def model_of_run(entry: dict) -> dict:
    """The model's cost of what an archived run made: its warm-up fixed at the length it ended
    with (no steadiness test to count at its least) plus its production, on one thread."""
    from wallfriction import workflow as wf
    from wallfriction.settings import effective

    spec = effective(entry["case_spec"])  # an older spec: its retired options at their no-op values
    spec.update(warmup_displacement=float(entry["warmup_done_displacement"]), steady_window=0.0,
                production_displacement=float(entry["production_displacement"]))
    cost = wf.spec_cost(spec, int(entry["n_grains"]), threads=1)
    sweeps = wf.sweeps_per_step(int(entry["n_grains"]), spec["M"], spec["max_sweeps"], spec["tol"],
                                spec["V"])
    return {"hours": cost["hours"], "sweeps": sweeps, "steps": cost["steps"]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("archives", nargs="*", default=[str(ROOT / "archive/paper")])
    args = ap.parse_args(argv)
    rows = []
    for folder in args.archives:
        manifest = json.loads((Path(folder) / "manifest.json").read_text())
        for cid, entry in sorted(manifest["cases"].items()):
            model = model_of_run(entry)
            rows.append({
                "archive": folder, "case": cid,
                "displacement_d": entry["warmup_done_displacement"] + entry["production_displacement"],
                "measured_cpu_h": entry["cpu_hours"], "model_h": model["hours"],
                "model_over_measured": model["hours"] / entry["cpu_hours"],
                "sweeps_median": entry.get("solver_sweeps_median"), "model_sweeps": model["sweeps"],
                "run_parts": entry.get("run_parts"), "mu_pw": entry["case_spec"]["mu_pw"],
            })
    print(f"{'case':<24}{'d':>7}{'CPU h':>8}{'model h':>9}{'ratio':>7}{'sweeps':>8}{'model':>7}"
          f"{'parts':>6}")
    for r in rows:
        print(f"{r['case']:<24}{r['displacement_d']:>7.0f}{r['measured_cpu_h']:>8.2f}"
              f"{r['model_h']:>9.2f}{r['model_over_measured']:>7.2f}"
              f"{r['sweeps_median'] if r['sweeps_median'] is not None else float('nan'):>8.1f}"
              f"{r['model_sweeps']:>7.1f}{r['run_parts'] or 0:>6}")
    ratios = [r["model_over_measured"] for r in rows]
    sheared = [r["model_over_measured"] for r in rows if r["mu_pw"] > PLUG_MU_PW]
    summary = {"cases": len(rows), "median_ratio": statistics.median(ratios),
               "min_ratio": min(ratios), "max_ratio": max(ratios),
               "sheared_cases": len(sheared), "sheared_median_ratio": statistics.median(sheared),
               "sheared_min_ratio": min(sheared), "sheared_max_ratio": max(sheared),
               "total_measured_cpu_h": sum(r["measured_cpu_h"] for r in rows),
               "total_model_h": sum(r["model_h"] for r in rows)}
    print(f"model / measured: median {summary['median_ratio']:.2f}, range {summary['min_ratio']:.2f}"
          f" - {summary['max_ratio']:.2f} over {len(rows)} runs; in all {summary['total_model_h']:.1f}"
          f" model h against {summary['total_measured_cpu_h']:.1f} CPU h")
    print(f"the {len(sheared)} runs at mu_pw > {PLUG_MU_PW}: median {summary['sheared_median_ratio']:.2f},"
          f" range {summary['sheared_min_ratio']:.2f} - {summary['sheared_max_ratio']:.2f}")
    print(json.dumps({"made_by": "benchmarks/cost_model.py", "summary": summary, "rows": rows}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
