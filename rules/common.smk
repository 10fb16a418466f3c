# Cases, config validation and helpers. Imports only the package's pure-Python workflow module.
import sys

sys.path.insert(0, str(Path(workflow.basedir) / "src"))
from wallfriction import workflow as wf  # noqa: E402

wf.validate_config(config)
CASES = wf.cases(config)
PACKING = f"results/prepared/N{config['n_grains']}_seed{config['seed']}.nc"
# Every rule runs with the same project-local numba cache, filled once by `compile_kernels`.
NUMBA_ENV = "export NUMBA_CACHE_DIR=.numba_cache NUMBA_NUM_THREADS={threads};"


wildcard_constraints:
    case="|".join(re.escape(c) for c in CASES),
