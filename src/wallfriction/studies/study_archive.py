"""Shipped states and profiles of the paper-scale accuracy study (archive/accuracy_paper).

A state sheared into its steady state costs hours (200-400 d of shear at N = 10000), and a
LAMMPS reference at V~ = 0.1 as long again; a run that outlives its machine loses both. So the
study's finished pieces are kept in the repository, each checked before it is used:

- ``state/<group>.nc``: a shear-in's end state (simulate's ``--final-state``), used in place of
  the shear-in when its case spec is the one the config asks for;
- ``profiles/<group>/<name>.nc``: the reduced profiles of a finished run (the reference's or a
  setting's), used in place of the run when its spec is the configured one and it started from
  the shipped state (the state file's md5). The raw records are not kept: a profile carries its
  run's attributes (``run_*``), cost included.

No run state is kept here: a run not finished goes on from its own checkpoint on the machine
that holds it (simulate and reference-dem resume from ``--checkpoint``) and is shipped when done.

``manifest.json`` lists them with those specs, so that the workflow checks them when it parses
(JSON only: no netCDF import at parse time). Written by ``python -m wallfriction ship-study``.
"""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

from wallfriction.settings import effective, same_case

MANIFEST = "manifest.json"


def file_md5(path) -> str:
    h = hashlib.md5()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def read_manifest(folder) -> dict:
    """The folder's manifest; an empty one where the folder has none yet."""
    path = Path(folder) / MANIFEST
    if not path.is_file():
        return {"states": {}, "profiles": {}}
    with open(path) as f:
        return json.load(f)


def _write_manifest(folder: Path, manifest: dict) -> None:
    from wallfriction.io.atomic import atomic_path

    with atomic_path(folder / MANIFEST) as tmp:
        tmp.write_text(json.dumps(manifest, indent=1, sort_keys=True) + "\n")


def _copy(src: Path, dest: Path) -> None:
    from wallfriction.io.atomic import atomic_path

    dest.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(dest) as tmp:
        shutil.copyfile(src, tmp)


# what the manifest keeps of how a shear-in reached its state: the warm-up test's verdict, where
# it was met, every window's changes, and the run's cost over all its parts
SHEAR_IN_SUMMARY = ("warmup_steady", "warmup_done_displacement", "warmup_window_end_displacement",
                    "warmup_window_velocity_change", "warmup_window_top_change",
                    "warmup_window_trend_flagged", "cpu_seconds_total", "wall_seconds_total", "run_parts")


def shear_in_summary(attrs: dict) -> dict:
    """The SHEAR_IN_SUMMARY attributes of a shear-in's end state or raw file, as JSON values
    (arrays as lists, NaN as null)."""
    import math

    import numpy as np

    def plain(v):
        v = np.asarray(v).tolist()
        if isinstance(v, list):
            return [plain(x) for x in v]
        return None if isinstance(v, float) and math.isnan(v) else v

    return {k: plain(attrs[k]) for k in SHEAR_IN_SUMMARY if k in attrs}


def ship(folder, group: str, state=None, profiles: dict | None = None, commit: str | None = None,
         shear_in_raw=None, log=print) -> dict:
    """Add a group's shear-in ``state`` and/or ``profiles`` ({run name: profile path}) to the
    folder. A profile must have started from the group's shipped state (the file its
    ``run_packing`` names has the same md5), so its state is shipped first or with it. ``commit``: the code's
    commit, for files whose provenance does not know it (a run from an exported tree, without
    .git, records 'unknown'); the manifest marks it as stated. A state's entry keeps its
    shear-in's warm-up and cost (shear_in_summary), from the state's attributes, or from the
    shear-in's raw file ``shear_in_raw`` for a state written before they were in it."""
    import xarray as xr

    folder = Path(folder)
    manifest = read_manifest(folder)

    def provenance(recorded):
        if recorded and recorded != "unknown" or commit is None:
            return {"commit": recorded or ""}
        return {"commit": commit, "commit_stated_by_shipper": True}

    if state is not None:
        with xr.open_dataset(state) as ds:
            attrs = dict(ds.attrs)
        if "case_spec" not in attrs or not str(attrs.get("state_of", "")).startswith(f"{group}/"):
            raise ValueError(f"ship-study: {state} is not a shear-in end state of {group} "
                             f"(its state_of: {attrs.get('state_of')!r})")
        summary = shear_in_summary(attrs)
        if shear_in_raw is not None:
            with xr.open_dataset(shear_in_raw) as ds:
                raw = dict(ds.attrs)
            if raw.get("case") != attrs["state_of"] or raw.get("case_spec") != attrs["case_spec"]:
                raise ValueError(f"ship-study: {shear_in_raw} is not the raw file of the run that "
                                 f"wrote {state} (its case: {raw.get('case')!r})")
            summary = {**shear_in_summary(raw), **summary}
        dest = folder / "state" / f"{group}.nc"
        _copy(Path(state), dest)
        manifest["states"][group] = {
            "file": str(dest.relative_to(folder)), "md5": file_md5(dest),
            "spec": json.loads(attrs["case_spec"]), "time": float(attrs.get("time", "nan")),
            "shear_in": summary, **provenance(attrs.get("version_wallfriction_commit"))}
        steady = {1: "met", 0: "NOT met (the cap ended it)", -1: "none"}.get(summary.get("warmup_steady"))
        log(f"ship-study: {group}'s state -> {dest}"
            + (f" (steadiness test {steady} at {summary['warmup_done_displacement']:g} d)"
               if steady and "warmup_done_displacement" in summary else
               " (its warm-up is not recorded: give the shear-in's raw file)"))
    for name, path in (profiles or {}).items():
        held = manifest["states"].get(group)
        if held is None:
            raise ValueError(f"ship-study: {group}/{name}: ship {group}'s state first (a profile is "
                             "used only with the state it started from)")
        with xr.open_dataset(path) as ds:
            attrs = dict(ds.attrs)
        start = attrs.get("run_packing")
        if start is None or not Path(start).is_file() or file_md5(start) != held["md5"]:
            raise ValueError(f"ship-study: {path} did not start from {group}'s shipped state "
                             f"({start!r} is missing or differs from {held['file']})")
        spec = attrs.get("run_case_spec", attrs.get("run_reference_spec"))
        if spec is None:
            raise ValueError(f"ship-study: {path} holds no run spec (run_case_spec or run_reference_spec)")
        dest = folder / "profiles" / group / f"{name}.nc"
        _copy(Path(path), dest)
        manifest["profiles"][f"{group}/{name}"] = {
            "file": str(dest.relative_to(folder)), "spec": json.loads(spec), "start_md5": held["md5"],
            **provenance(attrs.get("run_version_wallfriction_commit"))}
        log(f"ship-study: {group}/{name}'s profiles -> {dest}")
    folder.mkdir(parents=True, exist_ok=True)
    _write_manifest(folder, manifest)
    return manifest


def nothing_used() -> dict:
    """usable's answer where no archive is configured."""
    return {"state": None, "profiles": {}, "notes": []}


def usable(folder, manifest: dict, group: str, shear_in: dict, runs: dict) -> dict:
    """What of ``group``'s shipped pieces a config can use: {'state': path or None,
    'profiles': {run name: path}, 'notes': [why a shipped piece is not used]}. ``shear_in``: the
    configured shear-in's case spec (a dict); ``runs``: {name: the configured spec of the run,
    as its profile records it}. A state is used when its spec is the configured shear-in's and
    its file the one listed (md5); a profile when its spec is the configured run's and it started
    from the state used. A spec recorded by a version without an option added since counts with
    that option at its default (settings.same_case)."""
    folder = Path(folder)
    out = nothing_used()
    note = out["notes"].append
    held = manifest["states"].get(group)
    if held is not None:
        path = folder / held["file"]
        if not same_case(held["spec"], shear_in):
            note(f"the shipped state of {group} was sheared in with other settings "
                 f"({spec_differences(held['spec'], shear_in)}): it is sheared in anew")
        elif not path.is_file() or file_md5(path) != held["md5"]:  # about 1 MB: milliseconds
            note(f"{path} is missing or not the file the manifest lists (md5): it is sheared in anew")
        else:
            out["state"] = str(path)
    for name, spec in runs.items():
        prof = manifest["profiles"].get(f"{group}/{name}")
        if prof is None:
            continue
        if out["state"] is None or prof["start_md5"] != held["md5"]:
            note(f"the shipped profiles of {group}/{name} did not start from a state used here: it runs anew")
        elif not same_case(prof["spec"], spec):
            note(f"the shipped profiles of {group}/{name} are of other settings "
                 f"({spec_differences(prof['spec'], spec)}): it runs anew")
        else:
            out["profiles"][name] = str(folder / prof["file"])
    return out


def spec_differences(shipped: dict, wanted: dict) -> str:
    """'k = shipped value (config: configured value), ...' for the keys where two specs differ."""
    shipped, wanted = effective(shipped), effective(wanted)  # as the engine runs them (same_case)
    keys = sorted(k for k in set(shipped) | set(wanted) if shipped.get(k) != wanted.get(k))
    return ", ".join(f"{k} = {shipped.get(k)} (config: {wanted.get(k)})" for k in keys)
