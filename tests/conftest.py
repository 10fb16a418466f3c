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
