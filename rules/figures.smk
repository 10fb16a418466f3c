# One rule per figure of the paper; each needs only the cases it shows.


rule fig1:
    input:
        profiles=figure_inputs(1),
        packing=PACKING,
    output:
        pdf="results/figures/fig1.pdf",
        png=report("results/figures/fig1.png", caption="report/fig1.rst", category="Figures"),
    log:
        "results/logs/fig1.log",
    benchmark:
        "results/benchmarks/fig1.tsv"
    conda:
        "../envs/wallfriction.yaml"
    shell:
        "python -m wallfriction figure 1 --profiles {input.profiles} --packing {input.packing}"
        " -o {output.pdf} 2> {log}"


rule fig2:
    input:
        profiles=figure_inputs(2),
        realisations=realisation_inputs(2),
    output:
        pdf="results/figures/fig2.pdf",
        png=report("results/figures/fig2.png", caption="report/fig2.rst", category="Figures"),
    log:
        "results/logs/fig2.log",
    benchmark:
        "results/benchmarks/fig2.tsv"
    conda:
        "../envs/wallfriction.yaml"
    shell:
        "python -m wallfriction figure 2 --profiles {input.profiles}"
        " --realisations {input.realisations} -o {output.pdf} 2> {log}"


rule fig3:
    input:
        profiles=figure_inputs(3),
    output:
        pdf="results/figures/fig3.pdf",
        png=report("results/figures/fig3.png", caption="report/fig3.rst", category="Figures"),
    log:
        "results/logs/fig3.log",
    benchmark:
        "results/benchmarks/fig3.tsv"
    conda:
        "../envs/wallfriction.yaml"
    shell:
        "python -m wallfriction figure 3 --profiles {input.profiles} -o {output.pdf} 2> {log}"


rule fig4:
    input:
        profiles=figure_inputs(4, rules.combine.output),
    output:
        pdf="results/figures/fig4.pdf",
        png=report("results/figures/fig4.png", caption="report/fig4.rst", category="Figures"),
    log:
        "results/logs/fig4.log",
    benchmark:
        "results/benchmarks/fig4.tsv"
    conda:
        "../envs/wallfriction.yaml"
    shell:
        "python -m wallfriction figure 4 --profiles {input.profiles} -o {output.pdf} 2> {log}"


rule fig5:
    input:
        profiles=figure_inputs(5, rules.combine.output),
        realisations=realisation_inputs(5),
        fit=rules.fit.output,
    output:
        pdf="results/figures/fig5.pdf",
        png=report("results/figures/fig5.png", caption="report/fig5.rst", category="Figures"),
    log:
        "results/logs/fig5.log",
    benchmark:
        "results/benchmarks/fig5.tsv"
    conda:
        "../envs/wallfriction.yaml"
    shell:
        "python -m wallfriction figure 5 --profiles {input.profiles} --fit {input.fit}"
        " --realisations {input.realisations} -o {output.pdf} 2> {log}"
