"""Provenance attributes stored in every output file."""

from __future__ import annotations

import datetime
import platform
import sys
from importlib import metadata

_PACKAGES = ("wallfriction", "numpy", "numba", "xarray", "netCDF4", "scipy")


def versions() -> dict:
    out = {"python": sys.version.split()[0], "platform": platform.platform()}
    for name in _PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def provenance_attrs(**extra) -> dict:
    """Flat string attributes: versions, creation time, and whatever the caller adds."""
    attrs = {f"version_{k}": v for k, v in versions().items()}
    attrs["created_utc"] = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    for key, value in extra.items():
        attrs[key] = value if isinstance(value, str | int | float) else str(value)
    return attrs
