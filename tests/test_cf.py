"""Every NetCDF file the project writes passes the CF checker (compliance-checker, cf:1.10)
with no error, and says how its reduced units read (io/cf.py)."""

import json
import subprocess
import sys

import pytest
import xarray as xr

pytest.importorskip("compliance_checker")


def _cf_problems(path, tmp_path):
    """compliance-checker's failed CF checks of high and medium priority (errors, warnings)."""
    report = tmp_path / (path.stem + ".json")
    subprocess.run(["cchecker.py", "--test", "cf:1.10", "--format", "json", "--output", str(report),
                    str(path)], capture_output=True, text=True)
    result = json.loads(report.read_text())["cf:1.10"]
    bad = []
    for priority in ("high_priorities", "medium_priorities"):
        for check in result.get(priority, []):
            if check["value"][0] < check["value"][1]:
                bad.append(f"{check['name']}: {check['msgs']}")
    return bad


@pytest.fixture(scope="module")
def files(short_run, tmp_path_factory):
    run_dir, raw = short_run
    tmp = tmp_path_factory.mktemp("cf")
    prof = tmp / "profiles" / "V1_M0.2_mu0.3.nc"
    prof.parent.mkdir()
    run = [sys.executable, "-m", "wallfriction"]
    reduce_spec = '{"width": 1.0, "n_blocks": 2, "pdf_heights": [1.0], "pdf_width": 1.0}'
    subprocess.run(run + ["reduce", "--raw", str(raw), "-o", str(prof), "--spec", reduce_spec], check=True)
    subprocess.run(run + ["combine", str(prof), "-o", str(tmp / "profiles.nc")], check=True)
    return {"packing": run_dir / "packing.nc", "raw": raw, "profile": prof, "combined": tmp / "profiles.nc"}


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["packing", "raw", "profile", "combined"])
def test_outputs_pass_the_cf_checker(files, kind, tmp_path):
    path = files[kind]
    assert _cf_problems(path, tmp_path) == []
    with xr.open_dataset(path, engine="netcdf4") as ds:
        assert ds.attrs["Conventions"] == "CF-1.10" and "Artoni" in ds.attrs["references"]
        bounds = {ds[v].attrs["bounds"] for v in ds.variables if "bounds" in ds[v].attrs}
        for name in set(ds.variables) - bounds:  # a boundary variable takes its coordinate's
            assert "long_name" in ds[name].attrs, name
            if ds[name].dtype.kind == "f":
                assert ds[name].attrs["units"] in ("1", "rad", "1/rad"), name
        if kind != "packing":
            # a velocity says its reduced unit
            v = ds["velocity"] if kind == "raw" else ds["vx"]
            assert v.attrs["units"] == "1" and v.attrs["reduced_units"] == "sqrt(g d)"


def test_a_profile_file_keeps_its_runs_provenance(files):
    """Once the raw records are gone (the archive keeps only profiles), the profile file still
    says how its run was made: the case spec with every numerical setting, N, the warm-up and
    steadiness outcome, drift and balances, the whole run's cost, the code's commit, and the
    solver's statistics over the production steps."""
    import numpy as np

    with xr.open_dataset(files["raw"], engine="netcdf4") as raw, \
            xr.open_dataset(files["profile"], engine="netcdf4") as prof:
        a = prof.attrs
        for key in ("case_spec", "n_grains", "dt", "warmup_steady", "warmup_done_displacement",
                    "drift_top_height", "balance_power", "cpu_seconds_total", "run_parts", "run_part_commits",
                    "version_wallfriction_commit"):
            assert a[f"run_{key}"] == raw.attrs[key], key
        assert json.loads(a["run_case_spec"])["tol"] == json.loads(raw.attrs["case_spec"])["tol"]
        production = raw["sweeps"].values[int(raw.attrs["warmup_steps"]):]
        assert a["solver_steps"] == len(production) > 0
        assert a["solver_sweeps_median"] == np.median(production)
        assert a["solver_sweeps_max"] == production.max()
        assert 0 <= a["solver_converged_fraction"] <= 1
        # the file's own identity is not copied as if it were the run's
        assert "run_title" not in a and "run_Conventions" not in a
