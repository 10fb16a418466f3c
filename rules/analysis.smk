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
