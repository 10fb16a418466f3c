import re
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "wallfriction"


def test_fastmath_flags_live_in_one_place():
    """numba options belong to engine/jit.py (flags that drop NaN handling break NaN checks)."""
    offenders = [p for p in SRC.rglob("*.py")
                 if p.name != "jit.py" and re.search(r"fastmath\s*=", p.read_text())]
    assert offenders == []
    assert "nnan" not in (SRC / "engine" / "jit.py").read_text().split("FASTMATH_FLAGS")[1].split("\n")[0]


def test_no_fma_contraction():
    """Contraction rounds the same source differently by context: a kernel compiled in this
    process and the same kernel loaded from the cache gave different bits (engine/jit.py), and a
    resumed run then left the uninterrupted one (the SIGTERM tests of test_workflow.py)."""
    from wallfriction.engine.jit import FASTMATH_FLAGS

    assert "contract" not in FASTMATH_FLAGS
