"""Shipped states and profiles of the paper-scale study (studies/study_archive.py): used in place of
their runs only where they are what the config asks for; otherwise run anew, and the workflow
says why."""

import json
import subprocess

import numpy as np
import pytest
import xarray as xr

from wallfriction import workflow as wf
from wallfriction.settings import CaseSpec
from wallfriction.studies import plan, study_archive

GROUP = "V1_M0.2_mu0.3_seed1"


def _config(archive=None):
    config = wf.load_config(["config.yaml", "studies.yaml"])
    config["accuracy_paper"]["archive"] = None if archive is None else str(archive)
    wf.validate_config(config)
    plan.validate_studies(config)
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
    """A config file that sets keys of accuracy_paper on top of studies.yaml (--configfile)."""
    extra = tmp_path / "extra.yaml"
    extra.write_text(json.dumps({"accuracy_paper": accuracy_paper}))
    return extra


def _shipped(tmp_path):
    """An archive with GROUP's state, sheared in with config.yaml's settings, and the profiles
    of its reference and default setting, both started from that state."""
    runs = plan.accuracy_paper_runs(_config())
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
    runs = plan.accuracy_paper_runs(_config(folder))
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
    runs = plan.accuracy_paper_runs(config)
    entry = runs[f"{GROUP}/shear_in"]
    assert not entry["shipped"] and entry["state"] == f"results/accuracy_paper/state/{GROUP}.nc"
    assert not any(r["shipped"] for r in runs.values())  # its profiles started from that state
    notes = "\n".join(entry["archive_notes"])
    assert "tol = 0.001 (config: 0.0003)" in notes and "sheared in anew" in notes
    assert "lammps did not start from a state used here" in notes
    extra = _extra(tmp_path, {"archive": str(folder), "shear_in": {"tol": 3.0e-4}})
    snake = subprocess.run(["snakemake", "-n", "accuracy_paper", "--config", "studies=true", "--configfile",
                            "config.yaml", str(extra)],
                           capture_output=True, text=True)
    assert snake.returncode == 0 and "tol = 0.001 (config: 0.0003)" in snake.stderr


def test_pieces_shipped_by_a_version_without_a_new_option_are_used_at_its_default(tmp_path):
    """A state or profile recorded by a version that lacked an option (here
    the projection ones, added 2026-12-22; the archive's V~ = 0.1 pieces are such) ran it at
    its default: used while the config leaves it there, not once the config sets it, and the
    note says which option and value."""
    runs = plan.accuracy_paper_runs(_config())
    older = lambda spec: {k: v for k, v in spec.items() if not k.startswith("projection_")}  # noqa: E731
    shear = CaseSpec.from_job(runs[f"{GROUP}/shear_in"]["spec"])[0].__dict__
    assert "projection_slop" in shear  # the test drops something this version has
    state = _state(tmp_path / "state.nc", older(shear))
    default = "tol1e-3_dps5e-3_dt1e-2"
    run = _profile(tmp_path / "run.nc", state,
                   older(CaseSpec.from_job(runs[f"{GROUP}/{default}"]["spec"])[0].__dict__))
    folder = tmp_path / "archive"
    study_archive.ship(folder, GROUP, state=state, profiles={default: run}, log=lambda *_: None)
    runs = plan.accuracy_paper_runs(_config(folder))
    assert runs[f"{GROUP}/shear_in"]["shipped"] and runs[f"{GROUP}/{default}"]["shipped"]
    config = _config(folder)
    config["solver"]["projection_slop"] = 1.0e-4
    entry = plan.accuracy_paper_runs(config)[f"{GROUP}/shear_in"]
    assert not entry["shipped"]
    assert "projection_slop = 0.0 (config: 0.0001)" in entry["archive_notes"][0]


def test_a_shipped_state_that_was_changed_is_not_used(tmp_path):
    folder, _ = _shipped(tmp_path)
    with open(folder / "state" / f"{GROUP}.nc", "ab") as f:
        f.write(b"\0")
    entry = plan.accuracy_paper_runs(_config(folder))[f"{GROUP}/shear_in"]
    assert not entry["shipped"] and "md5" in entry["archive_notes"][0]


def test_a_profile_is_shipped_only_with_the_state_it_started_from(tmp_path):
    folder, default = _shipped(tmp_path)
    runs = plan.accuracy_paper_runs(_config())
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
        plan.accuracy_paper_runs(_config(tmp_path / "missing"))


def test_the_workflow_skips_what_is_shipped(tmp_path):
    """Dry run: the shipped group's shear-in, reference and default setting are not scheduled;
    every other run is."""
    folder, _ = _shipped(tmp_path)
    extra = _extra(tmp_path, {"archive": str(folder)})
    runs = plan.accuracy_paper_runs(_config(folder))
    counts = {}
    for r in runs.values():
        if r["kind"] == "shear_in":
            if not r["shipped"]:
                counts["accuracy_paper_shear_in"] = counts.get("accuracy_paper_shear_in", 0) + 1
        elif not r["shipped"]:
            rule = "accuracy_paper_reference" if r["kind"] == "reference" else "accuracy_paper_simulate"
            counts[rule] = counts.get(rule, 0) + 1
    snake = subprocess.run(["snakemake", "-n", "accuracy_paper", "--config", "studies=true", "--configfile",
                            "config.yaml", str(extra)],
                           capture_output=True, text=True)
    assert snake.returncode == 0, snake.stderr
    table = dict(line.split() for line in snake.stdout.splitlines()
                 if line.startswith("accuracy_paper_") and len(line.split()) == 2)
    assert {k: int(v) for k, v in table.items() if k in counts} == counts
    assert counts["accuracy_paper_shear_in"] == len({r["group"] for r in runs.values()}) - 1


def test_a_shipped_state_keeps_how_its_shear_in_reached_it(tmp_path):
    """The manifest keeps the shear-in's warm-up verdict, windows and cost: from the state's
    attributes (simulate --final-state writes them), or from the shear-in's raw file for a state
    written before it did; a raw file of another run is refused."""
    runs = plan.accuracy_paper_runs(_config())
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


