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

- ``carried/<group>.npz``: a shear-in still warming up, as a carried checkpoint
  (simulate.carried_checkpoint: its state and warm-up test, without the per-step records), from
  which the next machine's shear-in goes on where it stopped, when its settings digest is the
  configured shear-in's. Shipping the group's state removes it.
- ``carried/<group>_lammps.npz``: a LAMMPS reference not finished (reference_dem.carried_reference:
  its samples so far with LAMMPS's restart file inside), begun from the group's shipped state,
  from which the next machine's reference goes on when its spec is the configured reference's
  and the installed LAMMPS is the one that wrote it. Shipping the reference's profiles removes it.
- ``carried/<group>_<setting>.npz``: a setting's run not finished, begun from the group's
  shipped state, as a carried checkpoint (as a shear-in's: its samples so far, without the
  per-step records), from which the next machine's run goes on when its settings digest is the
  configured setting's. Shipping the setting's profiles removes it.

``manifest.json`` lists them with those specs, so that the workflow checks them when it parses
(JSON only: no netCDF import at parse time). Written by ``python -m wallfriction ship-study``.
"""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

from wallfriction.io.provenance import package_version
from wallfriction.settings import case_defaults, is_recorded_case, same_case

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
        return {"states": {}, "profiles": {}, "carried": {}, "carried_references": {}, "carried_runs": {}}
    with open(path) as f:
        return {"carried": {}, "carried_references": {}, "carried_runs": {}, **json.load(f)}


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


def ship(folder, group: str, state=None, profiles: dict | None = None, shear_in_checkpoint=None,
         packing=None, commit: str | None = None, shear_in_raw=None, reference_checkpoint=None,
         run_checkpoints: dict | None = None, log=print) -> dict:
    """Add a group's shear-in ``state`` and/or ``profiles`` ({run name: profile path}) to the
    folder. A profile must have started from the group's shipped state (the file its
    ``run_packing`` names has the same md5), so its state is shipped first or with it. Or, for
    a shear-in not finished yet, its ``shear_in_checkpoint``, carried with the ``packing`` it
    started from (a preparation run again elsewhere need not give the same). ``commit``: the code's
    commit, for files whose provenance does not know it (a run from an exported tree, without
    .git, records 'unknown'); the manifest marks it as stated. A state's entry keeps its
    shear-in's warm-up and cost (shear_in_summary), from the state's attributes, or from the
    shear-in's raw file ``shear_in_raw`` for a state written before they were in it. Or the
    ``reference_checkpoint`` of the group's LAMMPS reference, not finished, which must have
    started from the group's shipped state (shipped first or with it). Or ``run_checkpoints``
    ({setting name: checkpoint}) of settings' runs not finished, begun from that state too."""
    import xarray as xr

    folder = Path(folder)
    manifest = read_manifest(folder)

    def provenance(recorded):
        if recorded and recorded != "unknown" or commit is None:
            return {"commit": recorded or ""}
        return {"commit": commit, "commit_stated_by_shipper": True}

    if shear_in_checkpoint is not None:
        if state is not None or group in manifest["states"]:
            raise ValueError(f"ship-study: {group}'s state is shipped: its shear-in is done")
        from wallfriction.io.packing import read_packing
        from wallfriction.simulate import carried_checkpoint

        if packing is None:
            raise ValueError(f"ship-study: {group}'s carried shear-in needs the packing it started from")
        dest = folder / "carried" / f"{group}.npz"
        start = folder / "carried" / f"{group}.packing.nc"
        _copy(Path(packing), start)
        info = carried_checkpoint(shear_in_checkpoint, dest, read_packing(start))
        manifest["carried"][group] = {
            "file": str(dest.relative_to(folder)), "digest": info["digest"], "spec": info["spec"],
            "steps_done": info["steps_done"],
            "packing": str(start.relative_to(folder)), "packing_md5": file_md5(start), **provenance(None)}
        log(f"ship-study: {group}'s shear-in at step {info['steps_done']} -> {dest} "
            f"({info['bytes'] / 1e6:.1f} MB)")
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
        carried = manifest["carried"].pop(group, None)
        if carried is not None:  # the shear-in is done: nothing to go on from
            for key in ("file", "packing"):
                (folder / carried[key]).unlink(missing_ok=True)
    if reference_checkpoint is not None:
        _ship_reference_checkpoint(folder, manifest, group, reference_checkpoint, provenance, log)
    for name, checkpoint in (run_checkpoints or {}).items():
        _ship_run_checkpoint(folder, manifest, group, name, checkpoint, provenance, log)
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
        for kind in ("carried_references", "carried_runs"):
            carried = manifest[kind].pop(f"{group}/{name}", None)
            if carried is not None:  # the run is done: nothing to go on from
                (folder / carried["file"]).unlink(missing_ok=True)
    folder.mkdir(parents=True, exist_ok=True)
    _write_manifest(folder, manifest)
    return manifest


def _carry_target(folder: Path, manifest: dict, group: str, name: str, what: str):
    """The group's shipped state and where a carried checkpoint of its run ``name`` goes:
    (state entry, destination, trial file). The checkpoint is written to the trial file and
    checked before it replaces a carried file shipped earlier."""
    held = manifest["states"].get(group)
    if held is None:
        raise ValueError(f"ship-study: {group}/{name}'s {what}: ship {group}'s state first (a {what} "
                         "is carried only with the state it started from)")
    if f"{group}/{name}" in manifest["profiles"]:
        raise ValueError(f"ship-study: {group}/{name}'s profiles are shipped: its {what} is done")
    dest = folder / "carried" / f"{group}_{name}.npz"
    return held, dest, dest.with_name(f".{dest.name}.new")


def _ship_reference_checkpoint(folder: Path, manifest: dict, group: str, checkpoint, provenance, log):
    from wallfriction.io.packing import read_packing
    from wallfriction.studies.reference_dem import carried_reference, start_hash

    held, dest, trial = _carry_target(folder, manifest, group, "lammps", "reference")
    info = carried_reference(checkpoint, trial)
    started = info["start"] == start_hash(read_packing(folder / held["file"]))
    if not started or info["spec"].get("case") != f"{group}/lammps":
        trial.unlink()
        raise ValueError(f"ship-study: {checkpoint} is not a checkpoint of {group}/lammps started from "
                         f"{held['file']} (its case: {info['spec'].get('case')!r})")
    manifest["carried_references"][f"{group}/lammps"] = {
        "file": str(dest.relative_to(folder)), "spec": info["spec"], "start_md5": held["md5"],
        "samples_done": info["done"], "samples_total": info["total"],
        "lammps_version": info["lammps_version"], **provenance(None)}
    trial.replace(dest)
    log(f"ship-study: {group}/lammps after {info['done']} of {info['total']} samples -> {dest} "
        f"({info['bytes'] / 1e6:.1f} MB)")


def _ship_run_checkpoint(folder: Path, manifest: dict, group: str, name: str, checkpoint,
                         provenance, log):
    from wallfriction.io.packing import read_packing
    from wallfriction.simulate import carried_checkpoint

    held, dest, trial = _carry_target(folder, manifest, group, name, "run")
    # the run refuses a carried checkpoint whose packing_hash is not its start's (run_case)
    info = carried_checkpoint(checkpoint, trial, read_packing(folder / held["file"]))
    if (info["spec"] or {}).get("case") != f"{group}/{name}":
        trial.unlink()
        raise ValueError(f"ship-study: {checkpoint} is not a checkpoint of {group}/{name} (its case: "
                         f"{(info['spec'] or {}).get('case')!r})")
    manifest["carried_runs"][f"{group}/{name}"] = {
        "file": str(dest.relative_to(folder)), "digest": info["digest"], "spec": info["spec"],
        "start_md5": held["md5"], "steps_done": info["steps_done"], **provenance(None)}
    trial.replace(dest)
    log(f"ship-study: {group}/{name} at step {info['steps_done']} -> {dest} "
        f"({info['bytes'] / 1e6:.1f} MB)")


def nothing_used() -> dict:
    """usable's answer where no archive is configured."""
    return {"state": None, "carry_from": None, "carry_packing": None, "reference_carry_from": None,
            "run_carry_from": {}, "profiles": {}, "notes": []}


def usable(folder, manifest: dict, group: str, shear_in: dict, runs: dict) -> dict:
    """What of ``group``'s shipped pieces a config can use: {'state': path or None, 'carry_from':
    path or None, 'reference_carry_from': path or None, 'run_carry_from': {run name: path},
    'profiles': {run name: path}, 'notes': [why a shipped piece is not used]}. ``shear_in``: the
    configured shear-in's case spec (a dict); ``runs``: {name: the configured spec of the run,
    as its profile records it}. A state is used when its spec is the configured shear-in's and
    its file the one listed (md5); a carried shear-in, where no state is, when it is a
    checkpoint of the shear-in (settings.is_recorded_case); a profile when its spec is the
    configured run's and it started from the state used. A spec recorded by a version without an
    option added since counts with that option at its default (settings.same_case). A carried
    shear-in goes on from its own packing ('carry_packing'). A carried reference
    ('reference_carry_from'), where its profiles are not shipped, when it started from the state
    used, its spec is the configured reference's and the installed LAMMPS wrote it. A setting's
    carried run ('run_carry_from'), where its profiles are not shipped, when it started from the
    state used and it is a checkpoint of the configured run."""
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
    carried = manifest["carried"].get(group)
    if out["state"] is None and carried is not None:
        start = folder / carried["packing"]
        if not is_recorded_case(carried["digest"], carried.get("spec"), shear_in):
            note(f"the carried shear-in of {group} ran other settings than this config's shear-in: "
                 "it starts from its packing")
        elif not start.is_file() or file_md5(start) != carried["packing_md5"]:
            note(f"{start} is missing or not the file the manifest lists (md5): the shear-in of "
                 f"{group} starts from its packing")
        else:
            out["carry_from"], out["carry_packing"] = str(folder / carried["file"]), str(start)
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
    carried = manifest["carried_references"].get(f"{group}/lammps")
    if carried is not None and "lammps" in runs and "lammps" not in out["profiles"]:
        path, here = folder / carried["file"], package_version("lammps")
        if out["state"] is None or carried["start_md5"] != held["md5"]:
            note(f"the carried reference of {group} did not start from a state used here: it runs anew")
        elif not same_case(carried["spec"], runs["lammps"]):
            note(f"the carried reference of {group} ran other settings "
                 f"({spec_differences(carried['spec'], runs['lammps'])}): it runs anew")
        elif carried["lammps_version"] != here:
            note(f"the carried reference of {group} was written by LAMMPS {carried['lammps_version']}, "
                 f"and this is {here}: it runs anew (LAMMPS reads a restart with the version that wrote it)")
        elif not path.is_file():
            note(f"{path} is missing: the reference of {group} runs anew")
        else:
            out["reference_carry_from"] = str(path)
    for name, spec in runs.items():
        carried = manifest["carried_runs"].get(f"{group}/{name}")
        if carried is None or name in out["profiles"]:
            continue
        path = folder / carried["file"]
        if out["state"] is None or carried["start_md5"] != held["md5"]:
            note(f"the carried run of {group}/{name} did not start from a state used here: it runs anew")
        elif not is_recorded_case(carried["digest"], carried.get("spec"), spec):
            note(f"the carried run of {group}/{name} ran other settings "
                 f"({spec_differences(carried.get('spec') or {}, spec)}): it runs anew")
        elif not path.is_file():
            note(f"{path} is missing: {group}/{name} runs anew")
        else:
            out["run_carry_from"][name] = str(path)
    return out


def spec_differences(shipped: dict, wanted: dict) -> str:
    """'k = shipped value (config: configured value), ...' for the keys where two specs differ."""
    defaults = case_defaults()  # an option one of them lacks ran at its default (same_case)
    shipped, wanted = {**defaults, **shipped}, {**defaults, **wanted}
    keys = sorted(k for k in set(shipped) | set(wanted) if shipped.get(k) != wanted.get(k))
    return ", ".join(f"{k} = {shipped.get(k)} (config: {wanted.get(k)})" for k in keys)
