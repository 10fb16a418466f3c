# Cases, config validation and helpers. Imports only the package's pure-Python workflow module.
import sys

SRC = str(Path(workflow.basedir) / "src")
sys.path.insert(0, SRC)
from wallfriction import workflow as wf  # noqa: E402

# Every job runs this checkout's package (also in a conda env, which does not install it) and
# reads its compiled kernels from the job's NUMBA_CACHE_DIR when it is set, else from the
# project-local .numba_cache, which `compile_kernels` fills once (so -j2 on a cold cache does
# not race). Snakemake formats the prefix like a rule's shell: its braces are doubled.
shell.prefix(
    f"export PYTHONPATH={SRC}${{{{PYTHONPATH:+:$PYTHONPATH}}}}"
    ' NUMBA_CACHE_DIR="${{NUMBA_CACHE_DIR:-.numba_cache}}"; '
)

wf.validate_config(config)
CASES = wf.cases(config)
# `--config archive=archive/paper`: the cases shipped there are read from it, not simulated
ARCHIVE = wf.archive_index(config, workflow.basedir)
for _case, _changed in ARCHIVE["differences"].items():
    print(
        f"archive: {_case} was run with "
        + ", ".join(f"{k} = {a} (config: {b})" for k, (a, b) in _changed.items()),
        file=sys.stderr,
    )
for _fig, _missing in ARCHIVE["gaps"].items():
    print(
        f"archive: fig{_fig} also needs {len(_missing)} case(s) that {config['archive']} does "
        "not hold, and simulates them" + (": " + ", ".join(_missing) if len(_missing) <= 4 else ""),
        file=sys.stderr,
    )
PACKING = ARCHIVE["packing"] or wf.packing_path(config["n_grains"], config["seed"])
ACCURACY_RUNS = wf.accuracy_runs(config)
STABILITY_POINTS = wf.stability_points(config)
PAPER_RUNS = wf.accuracy_paper_runs(config, workflow.basedir)
for _note in (n for r in PAPER_RUNS.values() for n in r.get("archive_notes", [])):
    print(_note, file=sys.stderr)
PAPER_GROUPS = sorted({r["group"] for r in PAPER_RUNS.values()})
PAPER_SETTINGS = sorted({r["setting"] for r in PAPER_RUNS.values() if r["kind"] == "run"})
# Every rule that runs kernels passes `--threads {threads}` (Snakemake does not set
# NUMBA_NUM_THREADS).

# Run locally with both --cores and --jobs (`snakemake -j2` beside profiles/default's
# `cores: 2`), Snakemake 9 takes --jobs for cluster nodes and stops counting cores
# (scheduling/job_scheduler.py: "Do not restrict cores locally if nodes are used"): a
# 2-thread job then starts beside another one, and LAMMPS's OpenMP threads, which spin at
# their barriers, crawl. A rule of several threads takes them from held_threads, which then
# gives each job at most cores / jobs threads, so the jobs never ask for more than the cores.
_THREADS_CLAMPED = []


def held_threads(n):
    def threads(wildcards):
        if n <= 1 or not workflow.local_exec or workflow.nodes is None:
            return n
        held = max(1, min(n, workflow.cores // workflow.nodes))
        if held < n and not _THREADS_CLAMPED:
            _THREADS_CLAMPED.append(True)
            print(
                f"note: --jobs {workflow.nodes} with --cores {workflow.cores}: Snakemake then "
                f"limits only the number of jobs, so a {n}-thread rule runs on {held} here; "
                f"give -c {workflow.cores} alone (or --jobs 1) for {n} threads a job",
                file=sys.stderr,
            )
        return held

    return threads


wildcard_constraints:
    case="|".join(re.escape(c) for c in CASES),
    n=r"\d+",
    seed=r"\d+",
    run="|".join(re.escape(r) for r in ACCURACY_RUNS) or "no-accuracy-runs",
    point="|".join(re.escape(p) for p in STABILITY_POINTS) or "no-stability-points",
    group="|".join(re.escape(g) for g in PAPER_GROUPS) or "no-paper-groups",
    setting="|".join(re.escape(s) for s in PAPER_SETTINGS) or "no-paper-settings",
    name="|".join(["lammps"] + [re.escape(s) for s in PAPER_SETTINGS]),


def profile_path(case):
    """A case's profiles: shipped in the archive, or reduced from its run."""
    return ARCHIVE["cases"].get(case, f"results/profiles/{case}.nc")


def figure_profiles(number):
    """Per-case profiles of the cases figure ``number`` shows."""
    return [profile_path(case) for case in wf.figure_cases(config, number)]
