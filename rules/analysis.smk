# Regimes A/B/C of every case, and the scaling fit across all cases.


rule regimes:
    input:
        rules.combine.output,
    output:
        report("results/regimes.csv", caption="report/regimes.rst", category="Analyses"),
    log:
        "results/logs/regimes.log",
    benchmark:
        "results/benchmarks/regimes.tsv"
    conda:
        "../envs/wallfriction.yaml"
    shell:
        "python -m wallfriction regimes {input} -o {output} 2> {log}"


rule fit:
    input:
        rules.combine.output,
    output:
        report("results/scaling_fit.json", caption="report/fit.rst", category="Analyses"),
    log:
        "results/logs/fit.log",
    benchmark:
        "results/benchmarks/fit.tsv"
    conda:
        "../envs/wallfriction.yaml"
    params:
        spec=wf.as_json(config["fit"]),
    shell:
        "python -m wallfriction fit {input} --spec {params.spec:q} -o {output} 2> {log}"


# the spread between independent realisations of a case against its block errors (none
# configured: no job)
rule spread:
    input:
        lambda w: [case_profile(r) for r in wf.spread_runs(config)],
    output:
        "results/spread.nc",
    log:
        "results/logs/spread.log",
    benchmark:
        "results/benchmarks/spread.tsv"
    conda:
        "../envs/wallfriction.yaml"
    params:
        spec=wf.as_json(config["fit"]),
    shell:
        "python -m wallfriction spread {input} --spec {params.spec:q} -o {output} 2> {log}"
