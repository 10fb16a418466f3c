"""Shipped states and profiles of the paper-scale study (io/study_archive.py): used in place of
their runs only where they are what the config asks for; otherwise run anew, and the workflow
says why."""

import json
import subprocess

import numpy as np
import pytest
import xarray as xr

from wallfriction import workflow as wf
from wallfriction.io import study_archive
from wallfriction.settings import CaseSpec

GROUP = "V1_M0.2_mu0.3_seed1"


def _config(archive=None):
    config = wf.load_config(["config.yaml"])
    config["accuracy_paper"]["archive"] = None if archive is None else str(archive)
    wf.validate_config(config)
    return config


def _state(path, spec: dict, group=GROUP):
    """A shear-in end state's attributes as simulate's --final-state writes them."""
    xr.Dataset({"radii": ("grain", [0.5, 0.5])},
               attrs={"state_of": f"{group}/shear_in", "case_spec": json.dumps(spec), "time": 300.0,
                      "version_wallfriction_commit": "abc"}).to_netcdf(path)
    return path


def _profile(path, start, spec: dict, reference=False):
    key = "run_reference_spec" if reference else "run_case_spec"
    xr.Dataset({"vx": ("z", [0.5, 0.1])}, coords={"z": [1.0, 3.0]},
               attrs={key: json.dumps(spec), "run_packing": str(start)}).to_netcdf(path)
    return path


def _extra(tmp_path, accuracy_paper: dict):
    """A config file that sets keys of accuracy_paper on top of config.yaml (--configfile)."""
    extra = tmp_path / "extra.yaml"
    extra.write_text(json.dumps({"accuracy_paper": accuracy_paper}))
    return extra


def _shipped(tmp_path):
    """An archive with GROUP's state, sheared in with config.yaml's settings, and the profiles
    of its reference and default setting, both started from that state."""
    runs = wf.accuracy_paper_runs(_config())
    state = _state(tmp_path / "state.nc", CaseSpec.from_job(runs[f"{GROUP}/shear_in"]["spec"])[0].__dict__)
    default = "tol1e-3_dps5e-3_dt1e-2"
    ref = _profile(tmp_path / "ref.nc", state, runs[f"{GROUP}/lammps"]["spec"], reference=True)
    spec = CaseSpec.from_job(runs[f"{GROUP}/{default}"]["spec"])[0].__dict__
    run = _profile(tmp_path / "run.nc", state, spec)
    folder = tmp_path / "archive"
    study_archive.ship(folder, GROUP, state=state, profiles={"lammps": ref, default: run},
                       log=lambda *_: None)
    return folder, default


def test_a_shipped_state_and_profiles_replace_their_runs(tmp_path):
    folder, default = _shipped(tmp_path)
    runs = wf.accuracy_paper_runs(_config(folder))
    assert runs[f"{GROUP}/shear_in"]["shipped"]
    for key, r in runs.items():
        shipped_group = r["group"] == GROUP
        if r["kind"] != "shear_in":
            assert r["start"] == (str(folder / "state" / f"{GROUP}.nc") if shipped_group
                                  else f"results/accuracy_paper/state/{r['group']}.nc"), key
        shipped_run = shipped_group and key.split("/")[1] in ("lammps", default)
        assert r["shipped"] == (shipped_group if r["kind"] == "shear_in" else shipped_run), key
        if shipped_run:
            assert r["profile"] == str(folder / "profiles" / GROUP / f"{key.split('/')[1]}.nc")


def test_a_shipped_state_of_other_settings_is_not_used_and_the_workflow_says_why(tmp_path):
    folder, _ = _shipped(tmp_path)
    config = _config(folder)
    config["solver"]["tol"] = 3.0e-4  # the shear-in would now run another solve
    runs = wf.accuracy_paper_runs(config)
    entry = runs[f"{GROUP}/shear_in"]
    assert not entry["shipped"] and entry["state"] == f"results/accuracy_paper/state/{GROUP}.nc"
    assert not any(r["shipped"] for r in runs.values())  # its profiles started from that state
    notes = "\n".join(entry["archive_notes"])
    assert "tol = 0.001 (config: 0.0003)" in notes and "sheared in anew" in notes
    assert "lammps did not start from a state used here" in notes
    snake = subprocess.run(["snakemake", "-n", "accuracy_paper", "--configfile", "config.yaml",
                            str(_extra(tmp_path, {"archive": str(folder), "shear_in": {"tol": 3.0e-4}}))],
                           capture_output=True, text=True)
    assert snake.returncode == 0 and "tol = 0.001 (config: 0.0003)" in snake.stderr


def test_pieces_shipped_by_a_version_without_a_new_option_are_used_at_its_default(tmp_path):
    """A state, profile or carried shear-in recorded by a version that lacked an option (here
    the projection ones, added 2026-12-22; the archive's V~ = 0.1 pieces are such) ran it at
    its default: used while the config leaves it there, not once the config sets it, and the
    note says which option and value."""
    runs = wf.accuracy_paper_runs(_config())
    older = lambda spec: {k: v for k, v in spec.items() if not k.startswith("projection_")}  # noqa: E731
    shear = CaseSpec.from_job(runs[f"{GROUP}/shear_in"]["spec"])[0].__dict__
    assert "projection_slop" in shear  # the test drops something this version has
    state = _state(tmp_path / "state.nc", older(shear))
    default = "tol1e-3_dps5e-3_dt1e-2"
    run = _profile(tmp_path / "run.nc", state,
                   older(CaseSpec.from_job(runs[f"{GROUP}/{default}"]["spec"])[0].__dict__))
    folder = tmp_path / "archive"
    study_archive.ship(folder, GROUP, state=state, profiles={default: run}, log=lambda *_: None)
    runs = wf.accuracy_paper_runs(_config(folder))
    assert runs[f"{GROUP}/shear_in"]["shipped"] and runs[f"{GROUP}/{default}"]["shipped"]
    config = _config(folder)
    config["solver"]["projection_slop"] = 1.0e-4
    entry = wf.accuracy_paper_runs(config)[f"{GROUP}/shear_in"]
    assert not entry["shipped"]
    assert "projection_slop = 0.0 (config: 0.0001)" in entry["archive_notes"][0]
    # a carried shear-in of that version: its checkpoint's digest is of the spec it held
    from wallfriction.settings import spec_digest

    group = "V1_M0.2_mu0.3_seed2"
    shear = older(CaseSpec.from_job(runs[f"{group}/shear_in"]["spec"])[0].__dict__)
    ckpt = tmp_path / "ckpt.npz"
    np.savez(ckpt, digest=np.array(spec_digest(shear)), spec=np.array(json.dumps(shear)),
             state_scalars=np.array([0.2, 1.0, 1234.0, 1.0]), records_first_step=np.array(0))
    packing = tmp_path / "packing.nc"
    xr.Dataset({k: (("n", "xyz") if "positions" in k else ("n",), np.ones((2, 3) if "positions" in k else 2))
                for k in ("radii", "positions", "bottom_radii", "bottom_positions", "top_radii",
                          "top_positions")}).to_netcdf(packing)
    study_archive.ship(folder, group, shear_in_checkpoint=ckpt, packing=packing, log=lambda *_: None)
    runs = wf.accuracy_paper_runs(_config(folder))
    assert runs[f"{group}/shear_in"]["carry_from"] == str(folder / "carried" / f"{group}.npz")
    assert wf.accuracy_paper_runs(config)[f"{group}/shear_in"]["carry_from"] is None


def test_a_shipped_state_that_was_changed_is_not_used(tmp_path):
    folder, _ = _shipped(tmp_path)
    with open(folder / "state" / f"{GROUP}.nc", "ab") as f:
        f.write(b"\0")
    entry = wf.accuracy_paper_runs(_config(folder))[f"{GROUP}/shear_in"]
    assert not entry["shipped"] and "md5" in entry["archive_notes"][0]


def test_a_profile_is_shipped_only_with_the_state_it_started_from(tmp_path):
    folder, default = _shipped(tmp_path)
    runs = wf.accuracy_paper_runs(_config())
    other = _state(tmp_path / "other.nc", {"case": "another state"})
    spec = CaseSpec.from_job(runs[f"{GROUP}/{default}"]["spec"])[0].__dict__
    with pytest.raises(ValueError, match="did not start from"):
        study_archive.ship(folder, GROUP, profiles={default: _profile(tmp_path / "p.nc", other, spec)},
                           log=lambda *_: None)
    with pytest.raises(ValueError, match="ship V1_M0.2_mu0.3_seed2's state first"):
        study_archive.ship(folder, "V1_M0.2_mu0.3_seed2", profiles={default: tmp_path / "run.nc"},
                           log=lambda *_: None)


def test_an_archive_folder_that_is_not_there_is_an_error(tmp_path):
    with pytest.raises(ValueError, match="no folder"):
        wf.accuracy_paper_runs(_config(tmp_path / "missing"))


def test_the_workflow_skips_what_is_shipped(tmp_path):
    """Dry run: the shipped group's shear-in, reference and default setting are not scheduled;
    every other run is."""
    folder, _ = _shipped(tmp_path)
    extra = _extra(tmp_path, {"archive": str(folder)})
    runs = wf.accuracy_paper_runs(_config(folder))
    counts = {}
    for r in runs.values():
        if r["kind"] == "shear_in":
            if not r["shipped"]:
                counts["accuracy_paper_shear_in"] = counts.get("accuracy_paper_shear_in", 0) + 1
        elif not r["shipped"]:
            rule = "accuracy_paper_reference" if r["kind"] == "reference" else "accuracy_paper_simulate"
            counts[rule] = counts.get(rule, 0) + 1
    snake = subprocess.run(["snakemake", "-n", "accuracy_paper", "--configfile", "config.yaml", str(extra)],
                           capture_output=True, text=True)
    assert snake.returncode == 0, snake.stderr
    table = dict(line.split() for line in snake.stdout.splitlines()
                 if line.startswith("accuracy_paper_") and len(line.split()) == 2)
    assert {k: int(v) for k, v in table.items() if k in counts} == counts
    assert counts["accuracy_paper_shear_in"] == len({r["group"] for r in runs.values()}) - 1


def test_a_carried_shear_in_goes_on_in_the_next_workflow_until_its_state_is_shipped(tmp_path):
    """A shear-in still warming up ships as a carried checkpoint: the workflow's shear-in then
    starts from it (--carry-from), only if it ran the configured settings; once the state is
    shipped, the carried file goes."""
    import numpy as np

    runs = wf.accuracy_paper_runs(_config())
    shear = CaseSpec.from_job(runs[f"{GROUP}/shear_in"]["spec"])[0]
    ckpt = tmp_path / "ckpt.npz"
    np.savez(ckpt, digest=np.array(shear.digest()), state_scalars=np.array([0.2, 1.0, 1234.0, 1.0]),
             step_sweeps=np.ones(5000), records_first_step=np.array(0))
    packing = tmp_path / "packing.nc"
    xr.Dataset({k: (("n", "xyz") if "positions" in k else ("n",), np.ones((2, 3) if "positions" in k else 2))
                for k in ("radii", "positions", "bottom_radii", "bottom_positions", "top_radii",
                          "top_positions")}).to_netcdf(packing)
    folder = tmp_path / "archive"
    with pytest.raises(ValueError, match="needs the packing"):
        study_archive.ship(folder, GROUP, shear_in_checkpoint=ckpt, log=lambda *_: None)
    manifest = study_archive.ship(folder, GROUP, shear_in_checkpoint=ckpt, packing=packing,
                                  log=lambda *_: None)
    assert manifest["carried"][GROUP]["steps_done"] == 1234
    with np.load(folder / manifest["carried"][GROUP]["file"]) as d:
        assert len(d["step_sweeps"]) == 0 and int(d["records_first_step"]) == 1234
    entry = wf.accuracy_paper_runs(_config(folder))[f"{GROUP}/shear_in"]
    assert entry["carry_from"] == str(folder / "carried" / f"{GROUP}.npz") and not entry["shipped"]
    # it goes on from the packing it started from, which travelled with it
    assert entry["start"] == str(folder / "carried" / f"{GROUP}.packing.nc")
    assert wf.carry_option(entry["carry_from"]) == f"--carry-from {entry['carry_from']}"
    config = _config(folder)
    config["solver"]["tol"] = 3.0e-4
    entry = wf.accuracy_paper_runs(config)[f"{GROUP}/shear_in"]
    assert entry["carry_from"] is None
    assert "carried shear-in of V1_M0.2_mu0.3_seed1 ran other settings" in entry["archive_notes"][0]
    # the shear-in finished: its state ships, and the carried checkpoint is gone
    state = _state(tmp_path / "state.nc", shear.__dict__)
    manifest = study_archive.ship(folder, GROUP, state=state, log=lambda *_: None)
    assert GROUP not in manifest["carried"] and not list((folder / "carried").iterdir())
    with pytest.raises(ValueError, match="shear-in is done"):
        study_archive.ship(folder, GROUP, shear_in_checkpoint=ckpt, packing=packing, log=lambda *_: None)


def test_a_shipped_state_keeps_how_its_shear_in_reached_it(tmp_path):
    """The manifest keeps the shear-in's warm-up verdict, windows and cost: from the state's
    attributes (simulate --final-state writes them), or from the shear-in's raw file for a state
    written before it did; a raw file of another run is refused."""
    runs = wf.accuracy_paper_runs(_config())
    spec = CaseSpec.from_job(runs[f"{GROUP}/shear_in"]["spec"])[0].__dict__
    warm = {"warmup_steady": 1, "warmup_done_displacement": 300.0,
            "warmup_window_velocity_change": np.array([np.nan, 0.06, 0.03]), "run_parts": 2}
    old_state = _state(tmp_path / "old.nc", spec)
    raw = tmp_path / "raw.nc"
    xr.Dataset(attrs={"case": f"{GROUP}/shear_in", "case_spec": json.dumps(spec), **warm}).to_netcdf(raw)
    quiet = lambda *_: None  # noqa: E731
    entry = study_archive.ship(tmp_path / "a", GROUP, state=old_state, log=quiet)["states"][GROUP]
    assert entry["shear_in"] == {}  # nothing to keep: the state predates the attributes
    entry = study_archive.ship(tmp_path / "b", GROUP, state=old_state, shear_in_raw=raw,
                               log=quiet)["states"][GROUP]
    assert entry["shear_in"] == {"warmup_steady": 1, "warmup_done_displacement": 300.0,
                                 "warmup_window_velocity_change": [None, 0.06, 0.03], "run_parts": 2}
    json.dumps(entry, allow_nan=False)  # plain JSON: no NaN
    new_state = tmp_path / "new.nc"
    with xr.open_dataset(old_state) as ds:
        xr.Dataset({"radii": ("grain", [0.5, 0.5])}, attrs={**ds.attrs, **warm}).to_netcdf(new_state)
    entry = study_archive.ship(tmp_path / "c", GROUP, state=new_state, log=quiet)["states"][GROUP]
    assert entry["shear_in"]["warmup_done_displacement"] == 300.0 and entry["shear_in"]["run_parts"] == 2
    other = tmp_path / "other_raw.nc"
    xr.Dataset(attrs={"case": f"{GROUP}/lammps", "case_spec": json.dumps(spec)}).to_netcdf(other)
    with pytest.raises(ValueError, match="not the raw file of the run"):
        study_archive.ship(tmp_path / "d", GROUP, state=old_state, shear_in_raw=other, log=quiet)


def test_a_carried_reference_goes_on_in_the_next_workflow_until_its_profiles_are_shipped(tmp_path):
    """A LAMMPS reference not finished ships as a carried checkpoint, with its restart file
    inside: the workflow's reference then goes on from it (--carry-from), only from the state
    it started from, with the configured spec and the LAMMPS that wrote it; once its profiles
    are shipped, the carried file goes. (That run_reference resumes from it: test_reference_dem.)"""
    from wallfriction.io.packing import read_packing
    from wallfriction.io.provenance import package_version
    from wallfriction.studies.reference_dem import start_hash

    runs = wf.accuracy_paper_runs(_config())
    state = _state(tmp_path / "state.nc", CaseSpec.from_job(runs[f"{GROUP}/shear_in"]["spec"])[0].__dict__)
    with xr.open_dataset(state) as ds:  # a state with grains, as the reference starts from
        ds = ds.load()
    ds["positions"] = (("grain", "xyz"), [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    ds.to_netcdf(state)
    folder = tmp_path / "archive"
    spec = runs[f"{GROUP}/lammps"]["spec"]

    def checkpoint(name, spec, start):
        (tmp_path / f"{name}.npz.7.lammps").write_bytes(b"LAMMPS restart bytes")
        np.savez(tmp_path / f"{name}.npz", digest=np.array("d"), restart=np.array(f"{name}.npz.7.lammps"),
                 done=7, total=70, spec=np.array(json.dumps(spec)), start=np.array(start),
                 lammps_version=np.array(package_version("lammps")))
        return tmp_path / f"{name}.npz"

    good = checkpoint("ref", spec, start_hash(read_packing(state)))
    with pytest.raises(ValueError, match="ship V1_M0.2_mu0.3_seed1's state first"):
        study_archive.ship(folder, GROUP, reference_checkpoint=good, log=lambda *_: None)
    manifest = study_archive.ship(folder, GROUP, state=state, reference_checkpoint=good, log=lambda *_: None)
    entry = manifest["carried_references"][f"{GROUP}/lammps"]
    assert (entry["samples_done"], entry["samples_total"]) == (7, 70)
    with np.load(folder / entry["file"]) as d:  # the restart file travels inside it
        assert d["restart_bytes"].tobytes() == b"LAMMPS restart bytes"
    ref = wf.accuracy_paper_runs(_config(folder))[f"{GROUP}/lammps"]
    assert ref["carry_from"] == str(folder / "carried" / f"{GROUP}_lammps.npz") and not ref["shipped"]
    assert wf.accuracy_paper_runs(_config())[f"{GROUP}/lammps"]["carry_from"] is None
    # a checkpoint from another state is refused, and leaves nothing behind
    with pytest.raises(ValueError, match="not a checkpoint of V1_M0.2_mu0.3_seed1/lammps started from"):
        study_archive.ship(folder, GROUP, reference_checkpoint=checkpoint("other", spec, "0" * 16),
                           log=lambda *_: None)
    assert study_archive.read_manifest(folder)["carried_references"][f"{GROUP}/lammps"] == entry
    assert sorted(p.name for p in (folder / "carried").iterdir()) == [f"{GROUP}_lammps.npz"]
    assert wf.accuracy_paper_runs(_config(folder))[f"{GROUP}/lammps"]["carry_from"] == ref["carry_from"]
    # another reference spec, or another LAMMPS: it runs anew, and the workflow says why
    config = _config(folder)
    config["accuracy_paper"]["reference"]["kn"] = 4.0e5
    ref = wf.accuracy_paper_runs(config)
    assert ref[f"{GROUP}/lammps"]["carry_from"] is None
    assert "kn = 200000.0 (config: 400000.0)" in "\n".join(ref[f"{GROUP}/shear_in"]["archive_notes"])
    manifest = study_archive.read_manifest(folder)
    manifest["carried_references"][f"{GROUP}/lammps"]["lammps_version"] = "1999.1.1"
    (folder / study_archive.MANIFEST).write_text(json.dumps(manifest))
    runs = wf.accuracy_paper_runs(_config(folder))
    assert runs[f"{GROUP}/lammps"]["carry_from"] is None
    assert "written by LAMMPS 1999.1.1" in "\n".join(runs[f"{GROUP}/shear_in"]["archive_notes"])
    # the reference finished: its profiles ship, and the carried checkpoint is gone
    done = _profile(tmp_path / "done.nc", folder / "state" / f"{GROUP}.nc", spec, reference=True)
    manifest = study_archive.ship(folder, GROUP, profiles={"lammps": done}, log=lambda *_: None)
    assert not manifest["carried_references"] and not list((folder / "carried").iterdir())


def test_a_carried_setting_run_goes_on_in_the_next_workflow_until_its_profiles_are_shipped(tmp_path):
    """A setting's run not finished ships as a carried checkpoint (simulate.carried_checkpoint,
    with the group's shipped state as its packing): the workflow's run then goes on from it
    (--carry-from), only from the state it started from and with the configured settings; once
    its profiles are shipped, the carried file goes. (That run_case goes on from it to the same
    samples: test_steadiness, test_a_carried_checkpoint_goes_on_to_the_same_samples_and_end_state.)"""
    from wallfriction.simulate import packing_hash

    runs = wf.accuracy_paper_runs(_config())
    setting = "tol1e-3_dps5e-3_dt1e-2"
    state = _state(tmp_path / "state.nc", CaseSpec.from_job(runs[f"{GROUP}/shear_in"]["spec"])[0].__dict__)
    with xr.open_dataset(state) as ds:  # a state with grains and walls, as a run starts from
        ds = ds.load()
    for k in ("positions", "bottom_positions", "top_positions"):
        ds[k] = (("n", "xyz"), np.arange(6.0).reshape(2, 3))
    for k in ("bottom_radii", "top_radii"):
        ds[k] = ("n", [0.5, 0.5])
    ds.to_netcdf(state)
    folder = tmp_path / "archive"
    case = CaseSpec.from_job(runs[f"{GROUP}/{setting}"]["spec"])[0]

    def checkpoint(name, case):
        np.savez(tmp_path / f"{name}.npz", digest=np.array(case.digest()),
                 spec=np.array(json.dumps(case.__dict__)), state_scalars=np.array([0.2, 1.0, 4321.0, 1.0]),
                 step_sweeps=np.ones(5000), records_first_step=np.array(0), sample_vx=np.ones((3, 4)))
        return tmp_path / f"{name}.npz"

    good = checkpoint("run", case)
    with pytest.raises(ValueError, match="ship V1_M0.2_mu0.3_seed1's state first"):
        study_archive.ship(folder, GROUP, run_checkpoints={setting: good}, log=lambda *_: None)
    manifest = study_archive.ship(folder, GROUP, state=state, run_checkpoints={setting: good},
                                  log=lambda *_: None)
    entry = manifest["carried_runs"][f"{GROUP}/{setting}"]
    assert entry["steps_done"] == 4321 and entry["digest"] == case.digest()
    with np.load(folder / entry["file"]) as d:  # its samples travel, its per-step records do not
        assert d["sample_vx"].shape == (3, 4) and len(d["step_sweeps"]) == 0
        assert str(d["packing_hash"]) == packing_hash(xr.load_dataset(folder / "state" / f"{GROUP}.nc"))
    run = wf.accuracy_paper_runs(_config(folder))[f"{GROUP}/{setting}"]
    assert run["carry_from"] == str(folder / "carried" / f"{GROUP}_{setting}.npz") and not run["shipped"]
    assert wf.accuracy_paper_runs(_config())[f"{GROUP}/{setting}"]["carry_from"] is None
    # the rule passes it on
    dry = subprocess.run(["snakemake", "-n", "-p", f"results/accuracy_paper/raw/{GROUP}/{setting}.nc",
                          "--configfile", "config.yaml", str(_extra(tmp_path, {"archive": str(folder)}))],
                         capture_output=True, text=True)
    assert dry.returncode == 0, dry.stdout + dry.stderr
    assert f"--carry-from {run['carry_from']}" in dry.stdout
    # a checkpoint of another run is refused, and leaves the carried one as it was
    other = checkpoint("other", CaseSpec.from_job(runs[f"{GROUP}/tol1e-3_dps1e-2"]["spec"])[0])
    with pytest.raises(ValueError, match=f"not a checkpoint of {GROUP}/{setting}"):
        study_archive.ship(folder, GROUP, run_checkpoints={setting: other}, log=lambda *_: None)
    assert study_archive.read_manifest(folder)["carried_runs"][f"{GROUP}/{setting}"] == entry
    assert sorted(p.name for p in (folder / "carried").iterdir()) == [f"{GROUP}_{setting}.npz"]
    # other settings in the config: it runs anew, and the workflow says why
    config = _config(folder)
    config["accuracy_paper"]["settings"][setting]["tol"] = 3.0e-4
    runs = wf.accuracy_paper_runs(config)
    assert runs[f"{GROUP}/{setting}"]["carry_from"] is None
    assert "tol = 0.001 (config: 0.0003)" in "\n".join(runs[f"{GROUP}/shear_in"]["archive_notes"])
    # the run finished: its profiles ship, and the carried checkpoint is gone
    done = _profile(tmp_path / "done.nc", folder / "state" / f"{GROUP}.nc", case.__dict__)
    manifest = study_archive.ship(folder, GROUP, profiles={setting: done}, log=lambda *_: None)
    assert not manifest["carried_runs"] and not list((folder / "carried").iterdir())
    with pytest.raises(ValueError, match="profiles are shipped: its run is done"):
        study_archive.ship(folder, GROUP, run_checkpoints={setting: good}, log=lambda *_: None)
