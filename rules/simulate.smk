# Compile once, prepare one packing per (N, seed), simulate every case.


rule compile_kernels:
    output:
        "results/.numba_compiled",
    log:
        "results/logs/compile_kernels.log",
    benchmark:
        "results/benchmarks/compile_kernels.tsv"
    conda:
        "../envs/wallfriction.yaml"
    threads: 1
    resources:
        runtime=15,
        mem_mb=1500,
    shell:
        "python -m wallfriction --threads {threads} compile -o {output} 2> {log}"


rule prepare:
    input:
        ancient(rules.compile_kernels.output),
    output:
        "results/prepared/N{n}_seed{seed}.nc",
    log:
        "results/logs/prepare_N{n}_seed{seed}.log",
    benchmark:
        "results/benchmarks/prepare_N{n}_seed{seed}.tsv"
    conda:
        "../envs/wallfriction.yaml"
    threads: 1
    resources:
        # the rest stage, at most preparation.rest_max_time, is checkpointed: a job killed at
        # its limit resumes (profiles/slurm retries it)
        runtime=lambda w: wf.prepare_runtime_minutes(config, int(w.n)),
        mem_mb=2000,
    params:
        spec=lambda w: wf.as_json(wf.packing_spec_for(config, w.n, w.seed)),
        checkpoint="results/checkpoints/prepare_N{n}_seed{seed}.npz",
    shell:
        "python -m wallfriction --threads {threads} prepare"
        " --spec {params.spec:q} --checkpoint {params.checkpoint} -o {output} 2> {log}"


rule simulate:
    input:
        packing=packing_of,
        compiled=ancient(rules.compile_kernels.output),
    output:
        # a day of CPU at paper scale: protected from accidental deletion or overwriting
        protected("results/raw/{case}.nc"),
    log:
        "results/logs/simulate_{case}.log",
    benchmark:
        "results/benchmarks/simulate_{case}.tsv"
    conda:
        "../envs/wallfriction.yaml"
    # the slab-parallel sweep: 1.8x on two threads at N = 10000 (docs/studies.md, "Solver convergence")
    threads: held_threads(config["threads_per_simulation"])
    resources:
        # the cost model's estimate x 2 (`python -m wallfriction estimate`); a job killed at its
        # limit resumes from its checkpoint when retried
        runtime=lambda w, threads: wf.simulate_runtime_minutes(config, w.case, threads),
        # the records of a 100-sample N = 10000 case (about 75 MB) are held in memory
        mem_mb=4000,
    params:
        spec=lambda w: wf.as_json(wf.case_spec(config, w.case)),
        checkpoint="results/checkpoints/{case}.npz",
    shell:
        "python -m wallfriction --threads {threads} simulate"
        " --spec {params.spec:q} --packing {input.packing} --checkpoint {params.checkpoint}"
        " -o {output} 2> {log}"
