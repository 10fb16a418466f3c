"""What the repository holds: results, never run state."""

import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_no_checkpoint_is_tracked_outside_tests():
    """A checkpoint (.npz) is a run's state on the machine that runs it: shipped results are
    profiles, packings and end states (archive/). Fails on any tracked .npz outside tests/."""
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    tracked = subprocess.run(["git", "ls-files", "*.npz"], cwd=ROOT, capture_output=True, text=True,
                             check=True).stdout.split()
    assert [p for p in tracked if not p.startswith("tests/")] == []
