import os
import sys
from pathlib import Path

import pytest

# naive.py lives beside the tests
sys.path.insert(0, str(Path(__file__).parent))
os.environ.setdefault("NUMBA_CACHE_DIR", str(Path(__file__).resolve().parents[1] / ".numba_cache"))


@pytest.fixture(scope="session")
def packing():
    """A small prepared shear-cell packing (150 grains), shared by the tests that run cases
    (not brought to rest: those tests shear it)."""
    from wallfriction.scenes.shear_cell import prepare_packing

    return prepare_packing(150, 3, settle_time=0.5, fine_steps=5, rest_max_time=0.0, fine_max_sweeps=10000)


@pytest.fixture(scope="session")
def short_run(packing, tmp_path_factory):
    """A short real run of the small cell through simulate (0.1 d warm-up, two samples): its
    folder (with the packing it started from, packing.nc) and its raw records (V1_M0.2_mu0.3.nc).
    Shared by the tests that read a real raw file (export, CF)."""
    from wallfriction.io.packing import write_packing
    from wallfriction.simulate import CaseSpec, run_case

    tmp = tmp_path_factory.mktemp("short_run")
    write_packing(packing, tmp / "packing.nc")
    spec = CaseSpec(case="V1_M0.2_mu0.3", V=1.0, M=0.2, mu_pw=0.3, displacement_per_step=5e-3, dt_max=5e-3,
                    warmup_displacement=0.1, production_displacement=0.5, sample_displacement=0.25)
    raw = run_case(spec, packing, tmp / "V1_M0.2_mu0.3.nc", log=lambda *_: None,
                   provenance={"packing": str(tmp / "packing.nc")})
    return tmp, raw
