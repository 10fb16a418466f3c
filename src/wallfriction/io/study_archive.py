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

``manifest.json`` lists them with those specs, so that the workflow checks them when it parses
(JSON only: no netCDF import at parse time). Written by ``python -m wallfriction ship-study``.
"""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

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
        return {"states": {}, "profiles": {}, "carried": {}}
    with open(path) as f:
        return {"carried": {}, **json.load(f)}


def _write_manifest(folder: Path, manifest: dict) -> None:
    from wallfriction.io.atomic import atomic_path

    with atomic_path(folder / MANIFEST) as tmp:
        tmp.write_text(json.dumps(manifest, indent=1, sort_keys=True) + "\n")


def _copy(src: Path, dest: Path) -> None:
    from wallfriction.io.atomic import atomic_path

    dest.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(dest) as tmp:
        shutil.copyfile(src, tmp)


def ship(folder, group: str, state=None, profiles: dict | None = None, shear_in_checkpoint=None,
         log=print) -> dict:
    """Add a group's shear-in ``state`` and/or ``profiles`` ({run name: profile path}) to the
    folder. A profile must have started from the group's shipped state (the file its
    ``run_packing`` names has the same md5), so its state is shipped first or with it. Or, for
    a shear-in not finished yet, its ``shear_in_checkpoint``, carried."""
    import xarray as xr

    folder = Path(folder)
    manifest = read_manifest(folder)
    if shear_in_checkpoint is not None:
        if state is not None or group in manifest["states"]:
            raise ValueError(f"ship-study: {group}'s state is shipped: its shear-in is done")
        from wallfriction.simulate import carried_checkpoint

        dest = folder / "carried" / f"{group}.npz"
        dest.parent.mkdir(parents=True, exist_ok=True)
        info = carried_checkpoint(shear_in_checkpoint, dest)
        manifest["carried"][group] = {"file": str(dest.relative_to(folder)), "digest": info["digest"],
                                      "steps_done": info["steps_done"]}
        log(f"ship-study: {group}'s shear-in at step {info['steps_done']} -> {dest} "
            f"({info['bytes'] / 1e6:.1f} MB)")
    if state is not None:
        with xr.open_dataset(state) as ds:
            attrs = dict(ds.attrs)
        if "case_spec" not in attrs or not str(attrs.get("state_of", "")).startswith(f"{group}/"):
            raise ValueError(f"ship-study: {state} is not a shear-in end state of {group} "
                             f"(its state_of: {attrs.get('state_of')!r})")
        dest = folder / "state" / f"{group}.nc"
        _copy(Path(state), dest)
        manifest["states"][group] = {
            "file": str(dest.relative_to(folder)), "md5": file_md5(dest),
            "spec": json.loads(attrs["case_spec"]), "time": float(attrs.get("time", "nan")),
            "commit": attrs.get("version_wallfriction_commit", "")}
        log(f"ship-study: {group}'s state -> {dest}")
        carried = manifest["carried"].pop(group, None)
        if carried is not None:  # the shear-in is done: nothing to go on from
            (folder / carried["file"]).unlink(missing_ok=True)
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
            "commit": attrs.get("run_version_wallfriction_commit", "")}
        log(f"ship-study: {group}/{name}'s profiles -> {dest}")
    folder.mkdir(parents=True, exist_ok=True)
    _write_manifest(folder, manifest)
    return manifest


def spec_differences(shipped: dict, wanted: dict) -> str:
    """'k = shipped value (config: wanted value), ...' for the keys where two specs differ."""
    keys = sorted(k for k in set(shipped) | set(wanted) if shipped.get(k) != wanted.get(k))
    return ", ".join(f"{k} = {shipped.get(k)} (config: {wanted.get(k)})" for k in keys)
