# Cases, config validation and helpers. Imports only the package's pure-Python workflow module.
import sys

sys.path.insert(0, str(Path(workflow.basedir) / "src"))
from wallfriction import workflow as wf  # noqa: E402

wf.validate_config(config)
CASES = wf.cases(config)
PACKING = f"results/prepared/N{config['n_grains']}_seed{config['seed']}.nc"
# Every rule that runs kernels passes `--numba-cache .numba_cache` (project-local, filled once
# by `compile_kernels`) and `--threads {threads}` (Snakemake does not set NUMBA_NUM_THREADS).


wildcard_constraints:
    case="|".join(re.escape(c) for c in CASES),


def figure_profiles(number):
    """Per-case profiles of the cases figure ``number`` shows."""
    return expand("results/profiles/{case}.nc", case=wf.figure_cases(config, number))
