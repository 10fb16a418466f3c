"""The engine's bitwise fingerprints (benchmarks/fingerprint.py): the full float64 state after a
fixed run of every solve path of the shear cell and of every scene example, hashed, against the
digests recorded in tests/data/fingerprints.json. A refactor that keeps the arithmetic keeps
every digest; a change that alters the bits on purpose records them anew
(`python benchmarks/fingerprint.py --record tests/data/fingerprints.json`) and says why in its
commit. The engine compiles without FMA contraction (engine/jit.py), so the bits depend only on
the code, the compiler stack and the CPU it targets: on another platform the comparison cannot
hold and the test says so instead of passing."""

import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
import fingerprint  # noqa: E402

RECORD = Path(__file__).parent / "data" / "fingerprints.json"


def test_every_solve_path_and_scene_gives_its_recorded_digest():
    record = json.loads(RECORD.read_text())
    here = fingerprint.platform()
    if here != record["platform"]:
        pytest.skip(f"digests recorded on {record['platform']}, this is {here}: bits may differ")
    got = fingerprint.fingerprints(**record["args"])
    assert set(got) == set(record["digests"]), "the runs themselves changed"
    changed = sorted(k for k in got if got[k] != record["digests"][k])
    assert not changed, f"the engine's bits changed in: {changed}"
