# Regimes A/B/C of every case, and the scaling fit across all cases.


rule regimes:
    input:
        rules.combine.output,
    output:
        "results/regimes.csv",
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
        "results/scaling_fit.json",
    log:
        "results/logs/fit.log",
    benchmark:
        "results/benchmarks/fit.tsv"
    conda:
        "../envs/wallfriction.yaml"
    shell:
        "python -m wallfriction fit {input} -o {output} 2> {log}"
