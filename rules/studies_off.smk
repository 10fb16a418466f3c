# With the numerical studies off (config.yaml's `studies: false`, the default) their targets
# say how to turn them on when the DAG is built, instead of Snakemake's "no rule to produce".


rule accuracy:
    input:
        studies_off("accuracy"),


rule stability:
    input:
        studies_off("stability"),


rule accuracy_paper:
    input:
        studies_off("accuracy_paper"),
