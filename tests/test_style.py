import re
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "wallfriction"


def test_fastmath_flags_live_in_one_place():
    """numba options belong to engine/jit.py (flags that drop NaN handling break NaN checks)."""
    offenders = [p for p in SRC.rglob("*.py")
                 if p.name != "jit.py" and re.search(r"fastmath\s*=", p.read_text())]
    assert offenders == []
    assert "nnan" not in (SRC / "engine" / "jit.py").read_text().split("FASTMATH_FLAGS")[1].split("\n")[0]
