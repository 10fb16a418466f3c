"""Provenance attributes stored in every output file."""

from __future__ import annotations

import datetime
import functools
import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path

_PACKAGES = ("wallfriction", "numpy", "numba", "xarray", "netCDF4", "scipy")


@functools.cache
def source_commit() -> str:
    """The git commit of the source tree this package was imported from, with "-dirty" when
    tracked files differ from it; "unknown" outside a git checkout (an installed wheel). The
    package version alone does not tell two commits apart."""
    here = Path(__file__).resolve().parent
    try:
        def git(*args):
            return subprocess.run(["git", "-C", str(here), *args], capture_output=True, text=True,
                                  timeout=10, check=True).stdout.strip()
        commit = git("rev-parse", "HEAD")
        dirty = git("status", "--porcelain", "--untracked-files=no", "--", str(here.parent))
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return commit + ("-dirty" if dirty else "")


def package_version(name: str) -> str:
    """An installed distribution's version, or "not installed" (no import of the package)."""
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return "not installed"


def versions() -> dict:
    out = {"python": sys.version.split()[0], "platform": platform.platform()}
    out.update((name, package_version(name)) for name in _PACKAGES)
    out["wallfriction_commit"] = source_commit()
    return out


def provenance_attrs(**extra) -> dict:
    """Flat string attributes: versions, creation time, and whatever the caller adds."""
    attrs = {f"version_{k}": v for k, v in versions().items()}
    attrs["created_utc"] = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    for key, value in extra.items():
        attrs[key] = value if isinstance(value, str | int | float) else str(value)
    return attrs
