# Reproduction of Artoni & Richard, PRL 115, 158001 (2015). Thin on purpose: the rules live in
# rules/*.smk and call `python -m wallfriction <step>`; nothing heavy is imported here.
import sys

from snakemake.utils import min_version

# `benchmark:` files, `workflow.source_path` and the `--sdm` option of the README need Snakemake 8
min_version("8.0")

sys.path.insert(0, str(Path(workflow.basedir) / "src"))
from wallfriction.workflow import check_yaml_file  # noqa: E402 (pure Python, no heavy import)

# config.yaml beside this file, so that `snakemake -d OTHER_FOLDER` runs the workflow with its
# results under OTHER_FOLDER (a second results tree without a copy of the workflow). A syntax
# error in it is reported with its line (Snakemake's own message has none).
try:
    check_yaml_file(Path(workflow.basedir) / "config.yaml")
except ValueError as err:
    sys.exit(f"error: {err}")


configfile: workflow.source_path("config.yaml")


report: "rules/report/workflow.rst"


include: "rules/common.smk"
include: "rules/simulate.smk"
include: "rules/reduce.smk"
include: "rules/analysis.smk"
include: "rules/figures.smk"


# the numerical studies (not part of `all`), only with `--config studies=true`
if STUDIES:

    include: "rules/studies.smk"

else:

    include: "rules/studies_off.smk"


# Light rules (seconds, little memory) run where Snakemake runs, not as cluster jobs. The
# kernels are compiled there too: the cache is keyed by CPU type, and a job on a node of
# another type compiles its own under the cache's lock (engine/jit.py).
localrules:
    all,
    compile_kernels,
    combine,
    regimes,
    fit,
    spread,
    fig1,
    fig2,
    fig3,
    fig4,
    fig5,
    accuracy,
    accuracy_paper,
    stability,


rule all:
    default_target: True
    input:
        expand("results/figures/fig{k}.pdf", k=range(1, 6)),
        "results/regimes.csv",
        "results/scaling_fit.json",
        # the realisations' spread, where the config asks for any
        ["results/spread.nc"] if REALISATIONS else [],


# what a user needs at the end: the cases whose run checks flagged something (an unsteady
# warm-up, steps at the sweep cap, a failed balance kept going) and where the figures are
onsuccess:
    _end = wf.end_of_run({case: profile_path(case) for case in wf.run_ids(config)})
    if _end:
        print(_end, file=sys.stderr)
