"""Reading a checkpoint that may be stale or damaged."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def read_checkpoint(path: Path, digest: str, what: str, log=None, load=None):
    """The checkpoint ``path`` (an .npz with a ``digest`` entry) as a dict of arrays, or as
    ``load(arrays)`` when given; None when it is for other settings (``digest`` differs) or
    cannot be read or loaded. An unreadable one (truncated, empty, not an .npz, missing
    fields) is set aside as ``<name>.corrupt`` with one log line, so that a rerun does not trip
    on it again; ``what`` names the run in that line."""
    try:
        with np.load(path) as d:
            if str(d["digest"]) != digest:
                if log:
                    log(f"{what}: ignoring checkpoint {path} (other settings)")
                return None
            arrays = {k: d[k] for k in d.files}
        return load(arrays) if load else arrays
    except Exception as err:  # zipfile.BadZipFile, EOFError, KeyError, ValueError, OSError...
        aside = path.with_name(path.name + ".corrupt")
        path.replace(aside)
        if log:
            log(f"{what}: checkpoint {path} cannot be read ({type(err).__name__}: {err}); "
                f"moved to {aside.name}, starting afresh")
        return None
