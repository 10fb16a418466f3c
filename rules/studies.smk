# Numerical studies (not part of `all`): `snakemake accuracy` (run time against error) and
# `snakemake stability` (the stability map). Both read the `accuracy:` and `stability:` config
# sections; every run is its own job, so the studies spread over a cluster like the cases.


rule accuracy_simulate:
    input:
        packing=lambda w: ACCURACY_RUNS[w.run]["packing"],
        compiled=ancient(rules.compile_kernels.output),
    output:
        "results/accuracy/raw/{run}.nc",
    params:
        spec=lambda w: wf.as_json(ACCURACY_RUNS[w.run]["spec"]),
    log:
        "results/logs/accuracy/{run}.log",
    benchmark:
        "results/benchmarks/accuracy/{run}.tsv"
    conda:
        "../envs/wallfriction.yaml"
    threads: 1
    resources:
        # 1000 grains, 10 d of displacement at most (config.yaml's accuracy study): 15-60 min
        runtime=240,
        mem_mb=2000,
    shell:
        "python -m wallfriction --threads {threads} --numba-cache .numba_cache simulate"
        " --spec {params.spec:q} --packing {input.packing} -o {output} 2> {log}"


rule accuracy_reduce:
    input:
        raw="results/accuracy/raw/{run}.nc",
    output:
        "results/accuracy/profiles/{run}.nc",
    params:
        spec=wf.as_json(config.get("accuracy", {}).get("reduce", {})),
    log:
        "results/logs/accuracy/reduce_{run}.log",
    conda:
        "../envs/wallfriction.yaml"
    resources:
        runtime=30,
        mem_mb=1000,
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
    params:
        # the config slice that defines the runs (workflow.accuracy_runs)
        config=wf.as_json({k: config[k] for k in ("accuracy", "simulate", "solver", "grain_friction")}),
    log:
        "results/logs/accuracy/accuracy.log",
    conda:
        "../envs/wallfriction.yaml"
    shell:
        "python -m wallfriction accuracy --config {params.config:q} --raw-dir results/accuracy/raw"
        " --profile-dir results/accuracy/profiles -o {output.csv} --summary {output.summary}"
        " --plot {output.plot} 2> {log}"


rule stability_point:
    input:
        packing=wf.packing_path(config.get("stability", {}).get("n_grains", 300),
                                config.get("stability", {}).get("seed", 1)),
        compiled=ancient(rules.compile_kernels.output),
    output:
        "results/stability/points/{point}.json",
    params:
        spec=lambda w: wf.as_json(wf.stability_spec(config, w.point)),
    log:
        "results/logs/stability/{point}.log",
    conda:
        "../envs/wallfriction.yaml"
    threads: 1
    resources:
        runtime=60,  # 300 steps of a 300-grain packing: minutes, longer at large steps
        mem_mb=1000,
    shell:
        "python -m wallfriction --threads {threads} --numba-cache .numba_cache stability-point"
        " --spec {params.spec:q} --packing {input.packing} -o {output} 2> {log}"


rule stability:
    input:
        expand("results/stability/points/{point}.json", point=STABILITY_POINTS),
    output:
        csv=report("results/stability/stability.csv", caption="report/stability.rst", category="Studies"),
        plot=report("results/stability/stability.pdf", caption="report/stability.rst", category="Studies"),
    log:
        "results/logs/stability/stability.log",
    conda:
        "../envs/wallfriction.yaml"
    shell:
        "python -m wallfriction stability {input} -o {output.csv} --plot {output.plot} 2> {log}"
