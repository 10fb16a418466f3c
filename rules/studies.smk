# The studies' settings (studies.yaml, under any --config or --configfile given) and their
# plan (studies/plan.py): read and checked only here, so that the paper pipeline reads
# nothing of them.
from wallfriction.studies import plan  # noqa: E402

try:
    wf.check_yaml_file(Path(workflow.basedir) / "studies.yaml")
except ValueError as err:
    sys.exit(f"error: {err}")


configfile: workflow.source_path("../studies.yaml")


plan.validate_studies(config)
ACCURACY_RUNS = plan.accuracy_runs(config)
STABILITY_POINTS = plan.stability_points(config)
PAPER_RUNS = plan.accuracy_paper_runs(config, workflow.basedir)
PAPER_GROUPS = sorted({r["group"] for r in PAPER_RUNS.values()})
PAPER_SETTINGS = sorted({r["setting"] for r in PAPER_RUNS.values() if r["kind"] == "run"})


wildcard_constraints:
    run="|".join(re.escape(r) for r in ACCURACY_RUNS) or "no-accuracy-runs",
    point="|".join(re.escape(p) for p in STABILITY_POINTS) or "no-stability-points",
    group="|".join(re.escape(g) for g in PAPER_GROUPS) or "no-paper-groups",
    setting="|".join(re.escape(s) for s in PAPER_SETTINGS) or "no-paper-settings",
    name="|".join(["lammps"] + [re.escape(s) for s in PAPER_SETTINGS]),


def paper_run(key):
    """The accuracy_paper study's run ``key``, saying its archive notes (why it runs anew)."""
    for note in PAPER_RUNS[key].get("archive_notes", []):
        note_once(note)
    return PAPER_RUNS[key]


# Numerical studies (not part of `all`, included with `--config studies=true`): `snakemake
# accuracy` (run time against error) and `snakemake stability` (the stability map). Both read
# the `accuracy:` and `stability:` sections of studies.yaml; every run is its own job, so the studies
# spread over a cluster like the cases.


rule accuracy_simulate:
    input:
        packing=lambda w: ACCURACY_RUNS[w.run]["packing"],
        compiled=ancient(rules.compile_kernels.output),
    output:
        "results/accuracy/raw/{run}.nc",
    log:
        "results/logs/accuracy/{run}.log",
    benchmark:
        "results/benchmarks/accuracy/{run}.tsv"
    conda:
        "../envs/wallfriction.yaml"
    threads: 1
    resources:
        # 1000 grains, 10 d of displacement at most (studies.yaml's accuracy study): 15-60 min
        runtime=240,
        mem_mb=2000,
    params:
        spec=lambda w: wf.as_json(ACCURACY_RUNS[w.run]["spec"]),
    shell:
        "python -m wallfriction --threads {threads} simulate"
        " --spec {params.spec:q} --packing {input.packing} -o {output} 2> {log}"


rule accuracy_reduce:
    input:
        raw="results/accuracy/raw/{run}.nc",
    output:
        "results/accuracy/profiles/{run}.nc",
    log:
        "results/logs/accuracy/reduce_{run}.log",
    benchmark:
        "results/benchmarks/accuracy/reduce_{run}.tsv"
    conda:
        "../envs/wallfriction.yaml"
    resources:
        runtime=30,
        mem_mb=1000,
    params:
        spec=wf.as_json(config.get("accuracy", {}).get("reduce", {})),
    shell:
        "python -m wallfriction reduce --spec {params.spec:q} --raw {input.raw} -o {output} 2> {log}"


rule accuracy:
    input:
        raw=expand("results/accuracy/raw/{run}.nc", run=ACCURACY_RUNS),
        profiles=expand("results/accuracy/profiles/{run}.nc", run=ACCURACY_RUNS),
    output:
        csv=report("results/accuracy/accuracy.csv", caption="report/accuracy.rst", category="Studies"),
        summary="results/accuracy/recommended.json",
        plot=report("results/accuracy/pareto.pdf", caption="report/accuracy.rst", category="Studies"),
    log:
        "results/logs/accuracy/accuracy.log",
    benchmark:
        "results/benchmarks/accuracy/accuracy.tsv"
    conda:
        "../envs/wallfriction.yaml"
    params:
        # the config slice that defines the runs (studies/plan.accuracy_runs)
        config=wf.as_json({k: config[k] for k in ("accuracy", "simulate", "solver", "grain_friction")}),
    shell:
        "python -m wallfriction accuracy --config {params.config:q} --raw-dir results/accuracy/raw"
        " --profile-dir results/accuracy/profiles -o {output.csv} --summary {output.summary}"
        " --plot {output.plot} 2> {log}"


rule stability_point:
    input:
        packing=wf.packing_path(
            config.get("stability", {}).get("n_grains", 300), config.get("stability", {}).get("seed", 1)
        ),
        compiled=ancient(rules.compile_kernels.output),
    output:
        "results/stability/points/{point}.json",
    log:
        "results/logs/stability/{point}.log",
    benchmark:
        "results/benchmarks/stability/{point}.tsv"
    conda:
        "../envs/wallfriction.yaml"
    threads: 1
    resources:
        runtime=60,  # 300 steps of a 300-grain packing: minutes, longer at large steps
        mem_mb=1000,
    params:
        spec=lambda w: wf.as_json(plan.stability_spec(config, w.point)),
    shell:
        "python -m wallfriction --threads {threads} stability-point"
        " --spec {params.spec:q} --packing {input.packing} -o {output} 2> {log}"


rule stability:
    input:
        expand("results/stability/points/{point}.json", point=STABILITY_POINTS),
    output:
        csv=report("results/stability/stability.csv", caption="report/stability.rst", category="Studies"),
        plot=report("results/stability/stability.pdf", caption="report/stability.rst", category="Studies"),
    log:
        "results/logs/stability/stability.log",
    benchmark:
        "results/benchmarks/stability/stability.tsv"
    conda:
        "../envs/wallfriction.yaml"
    shell:
        "python -m wallfriction stability {input} -o {output.csv} --plot {output.plot} 2> {log}"


# -- accuracy at paper scale (`snakemake accuracy_paper`): N = 10000 against LAMMPS ------------
# Hours of CPU per run; needs the `lammps` extra. Each case is sheared into its steady state
# once (shear_in, with the steadiness test); the reference and every setting start from there.


rule accuracy_paper_shear_in:
    input:
        packing=lambda w: paper_run(f"{w.group}/shear_in")["start"],
        compiled=ancient(rules.compile_kernels.output),
    output:
        state="results/accuracy_paper/state/{group}.nc",
        raw=temp("results/accuracy_paper/state/{group}.raw.nc"),
    log:
        "results/logs/accuracy_paper/{group}_shear_in.log",
    benchmark:
        "results/benchmarks/accuracy_paper/{group}_shear_in.tsv"
    conda:
        "../envs/wallfriction.yaml"
    threads: held_threads(2)
    resources:
        runtime=lambda w: plan.paper_run_minutes(config, f"{w.group}/shear_in"),
        mem_mb=4000,
    params:
        spec=lambda w: wf.as_json(PAPER_RUNS[f"{w.group}/shear_in"]["spec"]),
    shell:
        "python -m wallfriction --threads {threads} simulate"
        " --spec {params.spec:q} --packing {input.packing} -o {output.raw}"
        " --final-state {output.state} --checkpoint results/checkpoints/paper_{wildcards.group}.npz"
        " 2> {log}"


rule accuracy_paper_reference:
    input:
        state=lambda w: paper_run(f"{w.group}/lammps")["start"],  # shipped, or sheared in here
    output:
        protected("results/accuracy_paper/raw/{group}/lammps.nc"),
    log:
        "results/logs/accuracy_paper/{group}_lammps.log",
    benchmark:
        "results/benchmarks/accuracy_paper/{group}_lammps.tsv"
    conda:
        "../envs/reference.yaml"
    # OpenMP threads (LAMMPS's OPENMP package): they busy-wait, so they get cores of their own
    threads: held_threads(config.get("accuracy_paper", {}).get("reference_threads", 1))
    resources:
        runtime=lambda w: plan.paper_run_minutes(config, f"{w.group}/lammps"),
        mem_mb=4000,
    params:
        spec=lambda w: wf.as_json(PAPER_RUNS[f"{w.group}/lammps"]["spec"]),
    shell:
        "python -m wallfriction --threads {threads} reference-dem --spec {params.spec:q} --packing {input.state}"
        " -o {output} --checkpoint results/checkpoints/paper_{wildcards.group}_lammps.npz"
        " 2> {log}"


rule accuracy_paper_simulate:
    input:
        state=lambda w: paper_run(f"{w.group}/{w.setting}")["start"],
        compiled=ancient(rules.compile_kernels.output),
    output:
        protected("results/accuracy_paper/raw/{group}/{setting}.nc"),
    log:
        "results/logs/accuracy_paper/{group}_{setting}.log",
    benchmark:
        "results/benchmarks/accuracy_paper/{group}_{setting}.tsv"
    conda:
        "../envs/wallfriction.yaml"
    threads: 1
    resources:
        runtime=lambda w: plan.paper_run_minutes(config, f"{w.group}/{w.setting}"),
        mem_mb=4000,
    params:
        spec=lambda w: wf.as_json(PAPER_RUNS[f"{w.group}/{w.setting}"]["spec"]),
    shell:
        "python -m wallfriction --threads {threads} simulate"
        " --spec {params.spec:q} --packing {input.state} -o {output}"
        " --checkpoint results/checkpoints/paper_{wildcards.group}_{wildcards.setting}.npz"
        " 2> {log}"


rule accuracy_paper_reduce:
    input:
        raw="results/accuracy_paper/raw/{group}/{name}.nc",
    output:
        "results/accuracy_paper/profiles/{group}/{name}.nc",
    log:
        "results/logs/accuracy_paper/reduce_{group}_{name}.log",
    benchmark:
        "results/benchmarks/accuracy_paper/reduce_{group}_{name}.tsv"
    conda:
        "../envs/wallfriction.yaml"
    resources:
        runtime=30,
        mem_mb=8000,
    params:
        spec=wf.as_json(config["reduce"]),
    shell:
        "python -m wallfriction reduce --spec {params.spec:q} --raw {input.raw} -o {output} 2> {log}"


rule accuracy_paper:
    input:
        # each run's profiles: shipped in accuracy_paper.archive, or reduced from its run here
        profiles=[r["profile"] for r in PAPER_RUNS.values() if r["kind"] != "shear_in"],
    output:
        csv="results/accuracy_paper/accuracy_paper.csv",
        plot="results/accuracy_paper/profiles.pdf",
    log:
        "results/logs/accuracy_paper/accuracy_paper.log",
    benchmark:
        "results/benchmarks/accuracy_paper/accuracy_paper.tsv"
    conda:
        "../envs/wallfriction.yaml"
    params:
        # the runs as scheduled here: their shipped profiles are this rule's inputs
        runs=wf.as_json(PAPER_RUNS),
    shell:
        "python -m wallfriction accuracy-paper --runs {params.runs:q}"
        " -o {output.csv} --plot {output.plot} 2> {log}"
