# Cases, config validation and helpers. Imports only the package's pure-Python workflow module.
import sys

SRC = str(Path(workflow.basedir) / "src")
sys.path.insert(0, SRC)
from wallfriction import workflow as wf  # noqa: E402

# Every job runs this checkout's package (also in a conda env, which does not install it) and
# reads its compiled kernels from the job's NUMBA_CACHE_DIR when it is set, else from the
# checkout's .numba_cache, which `compile_kernels` fills once (so -j2 on a cold cache does not
# race). One cache for every results tree (-d): it is keyed by the sources and the CPU
# (engine/jit.py), so a new tree does not compile again. Snakemake formats the prefix like a
# rule's shell: its braces are doubled.
NUMBA_CACHE = str(Path(workflow.basedir) / ".numba_cache")
shell.prefix(
    f"export PYTHONPATH={SRC}${{{{PYTHONPATH:+:$PYTHONPATH}}}}"
    f' NUMBA_CACHE_DIR="${{{{NUMBA_CACHE_DIR:-{NUMBA_CACHE}}}}}"; '
)

wf.validate_config(config)
CASES = wf.cases(config)
# other realisations of some cases, from the packings of other seeds ('<case>_seed<k>')
REALISATIONS = wf.realisations(config)
# `--config archive=archive/paper`: the cases shipped there are read from it, not simulated
ARCHIVE = wf.archive_index(config, workflow.basedir)
PACKING = ARCHIVE["packing"] or wf.packing_path(config["n_grains"], config["seed"])
# the numerical studies are planned only when asked for (`--config studies=true`), by
# rules/studies.smk
STUDIES = config["studies"]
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
    case="|".join(re.escape(c) for c in list(CASES) + list(REALISATIONS)),
    n=r"\d+",
    seed=r"\d+",


def profile_path(case):
    """A case's (or a realisation's) profiles: shipped in the archive, or reduced from its run."""
    return ARCHIVE["cases"].get(case, f"results/profiles/{case}.nc")


def packing_of(wildcards):
    """The packing a run starts from: its seed's, shipped in the archive or prepared here."""
    seed = wf.run_seed(config, wildcards.case)
    return ARCHIVE["packings"].get(seed) or wf.packing_path(config["n_grains"], seed)


# Notes are said by the input functions of the jobs they concern, so that a run hears only of
# what its targets need (a one-figure run nothing of the other figures' cases or the studies);
# Snakemake calls an input function more than once, and each note is said once.
_NOTED = set()


def note_once(text):
    if text not in _NOTED:
        _NOTED.add(text)
        print(text, file=sys.stderr)


def case_profile(case):
    """profile_path, saying what an archived case ran with that the config changes."""
    changed = ARCHIVE["differences"].get(case)
    if changed:
        note_once(
            f"archive: {case} was run with "
            + ", ".join(f"{k} = {a} (config: {b})" for k, (a, b) in changed.items())
        )
    return profile_path(case)


def figure_inputs(number, inputs=None):
    """Figure ``number``'s input function: the per-case profiles of the cases it shows (or
    ``inputs``), first saying which of its cases the archive lacks and the run simulates."""

    def function(wildcards):
        missing = ARCHIVE["gaps"].get(number)
        if missing:
            note_once(
                f"archive: fig{number} also needs {len(missing)} case(s) that {config['archive']} "
                "does not hold, and simulates them" + (": " + ", ".join(missing) if len(missing) <= 4 else "")
            )
        if inputs is not None:
            return list(inputs)
        return [case_profile(case) for case in wf.figure_cases(config, number)]

    return function


def realisation_inputs(number):
    """Figure ``number``'s other realisations (wf.figure_realisations): their profiles."""
    return lambda wildcards: [case_profile(r) for r in wf.figure_realisations(config, number)]


# a study's target while the studies are off (rules/studies_off.smk): says how to turn them on
def studies_off(target):
    def refuse(wildcards):
        raise ValueError(f"the studies are off: snakemake --config studies=true -- {target}")

    return refuse
