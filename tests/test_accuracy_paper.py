"""The paper-scale accuracy study's comparison (studies/accuracy_paper.py)."""

import numpy as np
import pytest
import xarray as xr

from wallfriction.studies import accuracy_paper as ap
from wallfriction.studies import plan


def _profile(shift_vx=0.0, err=0.002, scale_phi=1.0):
    """A shear-band-like profile over a 20 d bed, with its block errors."""
    z = np.arange(1.0, 22.0, 2.0)
    vx = np.exp(-z / 4.0) + shift_vx
    data = {"vx": vx, "vx_bulk": vx * 1.1, "mu_w": 0.3 * (0.5 + 0.5 * vx), "phi": 0.58 * scale_phi + 0 * z,
            "Tx": 0.01 * vx + 1e-4, "sigma_zz": 30.0 - z, "mu_xz": 0.3 + 0 * z}
    ds = xr.Dataset({k: ("z", v) for k, v in data.items()}, coords={"z": z})
    for k in data:
        ds[f"{k}_err"] = ("z", np.full(len(z), err * (np.abs(data[k]).mean() if k != "vx" else 1.0)))
    return ds


def _creep_tail_profile(u23, err):
    """A V~ = 0.1-like profile (V = 1 here) over a 44 d bed whose label hangs on one slice:
    D exceeds 0.995 where v_x < 0.005 x 0.5 = 0.0025, and z = 23 d is the last slice of the
    lower half (z_hi - z_0 <= 22 d). u23 below that gives A, above it z_hi = 25 d: ambiguous."""
    z = np.arange(1.0, 46.0, 2.0)
    vx = np.where(z <= 21, 0.5 * np.exp(-(z - 1) / 4) + 0.003, np.where(z == 23, u23, 0.001 * (45 - z) / 20))
    vx[0] = 0.5
    base = _profile()  # every other quantity: the shear-band profile's, spread over the taller bed
    ds = xr.Dataset({k: ("z", np.interp(z, base["z"].values, base[k].values)) for k in base.data_vars},
                    coords={"z": z})
    ds["vx"].values[:] = vx
    ds["vx_err"].values[:] = err
    return ds


def test_the_regime_label_is_reported_with_its_share_under_the_runs_noise():
    a, amb = _creep_tail_profile(0.0024, 1e-6), _creep_tail_profile(0.0026, 1e-6)
    assert ap.regime(a, 1.0) == "A" and ap.regime(amb, 1.0) == "ambiguous"
    # errors of 1e-6 cannot move the slice at 23 d across 0.0025: one label in every draw
    assert ap.regime_shares(a, 1.0) == {"A": 1.0} and ap.regime_shares(amb, 1.0) == {"ambiguous": 1.0}
    out = ap.compare(amb, a, V=1.0, mu_pw=0.3)
    assert not out["regime_same"] and not out["regime_within_noise"] and not out["meets_target"]
    # errors of 5e-4 put that slice on either side (0.0024 and 0.0026 are 0.2 sigma from the
    # threshold): both labels come up in both runs, so the change is within their noise; the
    # target itself still asks for the same label
    noisy_a, noisy_amb = _creep_tail_profile(0.0024, 5e-4), _creep_tail_profile(0.0026, 5e-4)
    for prof in (noisy_a, noisy_amb):
        shares = ap.regime_shares(prof, 1.0)
        assert shares["A"] >= ap.REGIME_NOISE_SHARE and shares["ambiguous"] >= ap.REGIME_NOISE_SHARE
    out = ap.compare(noisy_amb, noisy_a, V=1.0, mu_pw=0.3)
    assert not out["regime_same"] and out["regime_within_noise"] and not out["meets_target"]
    assert out["regime_ref_shares"].startswith("A:")


def test_a_run_equal_to_the_reference_meets_the_target():
    out = ap.compare(_profile(), _profile(), V=1.0, mu_pw=0.3)
    assert out["meets_target"] and out["regime_same"]
    assert out["vx_max_diff"] == 0.0 and out["phi_max_diff"] == 0.0


def test_a_velocity_off_by_more_than_the_target_and_its_noise_fails():
    # 0.05 V off, with 2 sigma = 2 sqrt(2) 0.002 = 0.0057: beyond the 0.03 target
    out = ap.compare(_profile(shift_vx=0.05), _profile(), V=1.0, mu_pw=0.3)
    assert not out["vx_ok"] and not out["meets_target"]
    assert out["vx_max_diff"] == pytest.approx(0.05)
    assert out["vx_max_sigma"] == pytest.approx(0.05 / (np.sqrt(2) * 0.002))
    # within the target: passes
    assert ap.compare(_profile(shift_vx=0.02), _profile(), V=1.0, mu_pw=0.3)["vx_ok"]


def test_noise_larger_than_the_target_widens_the_band():
    # 0.05 off, but each run's error is 0.03: 2 sigma = 0.085 covers it
    out = ap.compare(_profile(shift_vx=0.05, err=0.03), _profile(err=0.03), V=1.0, mu_pw=0.3)
    assert out["vx_ok"]


def test_phi_is_held_to_half_a_per_cent():
    assert ap.compare(_profile(scale_phi=1.004), _profile(), V=1.0, mu_pw=0.3)["phi_ok"]
    assert not ap.compare(_profile(scale_phi=1.01), _profile(), V=1.0, mu_pw=0.3)["phi_ok"]


def test_phi_in_the_bed_leaves_out_the_wall_slices():
    # a 3 % error in the top slice alone (the top wall's layer at another height in the grid)
    run = _profile()
    run["phi"].values[-1] *= 1.03
    out = ap.compare(run, _profile(), V=1.0, mu_pw=0.3)
    assert out["phi_max_diff"] == pytest.approx(0.03) and not out["phi_ok"]
    # the bed: slices from 3 to 19 d of the 1-21 d profile (BED_MARGIN 2 d from each end)
    assert out["phi_bed_z"] == "3-19" and out["phi_bed_max_diff"] == 0.0


def test_the_table_compares_every_run_and_the_extra_ones_with_the_reference(tmp_path):
    """accuracy-paper's table: a row for the reference, one per setting, and one per --also
    profile (a paper run's production from the same state), each with its cost."""
    import csv
    import json
    from pathlib import Path

    import yaml

    from wallfriction.cli import main

    root = Path(__file__).parents[1]
    config = {**yaml.safe_load((root / "config.yaml").read_text()),
              **yaml.safe_load((root / "studies.yaml").read_text())}
    acc = config["accuracy_paper"]
    acc.update(cases=[{"V": 1, "M": 0.2, "mu_pw": 0.3}], seeds=[1], settings={"default": {"tol": 1.0e-3}})
    acc.pop("every_seed", None)
    group = "V1_M0.2_mu0.3_seed1"
    (tmp_path / "prof" / group).mkdir(parents=True)
    # a reduced profile carries its raw file's attributes as run_*, cost included, as the two
    # codes write it: 2 CPU s per d for the reference, and 400 CPU s over 20000 steps of 5e-3 d
    # (4 CPU s per d) for the setting
    ref = _profile()
    ref.attrs.update(run_cpu_seconds_per_d=2.0)
    ref.to_netcdf(tmp_path / "prof" / group / "lammps.nc")
    run = _profile(shift_vx=0.02)
    run.attrs.update(run_cpu_seconds=400.0, run_steps_timed=20000, run_dt=5e-3)
    run.to_netcdf(tmp_path / "prof" / group / "default.nc")
    # 8 CPU s per d
    paper = _profile(shift_vx=0.05)
    paper.attrs.update(run_cpu_seconds=800.0, run_steps_timed=20000, run_dt=5e-3)
    paper.to_netcdf(tmp_path / "paper.nc")
    out = tmp_path / "table.csv"
    assert main(["accuracy-paper", "--config", json.dumps(config),
                 "--profile-dir", str(tmp_path / "prof"), "-o", str(out), "--plot", str(tmp_path / "p.pdf"),
                 "--also", f"{group}/paper_production={tmp_path / 'paper.nc'}"]) == 0
    rows = {r["setting"]: r for r in csv.DictReader(out.open())}
    assert list(rows) == ["lammps", "default", "paper_production"]
    # the workflow's rule passes the runs it scheduled instead of the config: the same table
    from wallfriction import workflow as wf

    wf.validate_config(config)
    plan.validate_studies(config)
    again = tmp_path / "again.csv"
    assert main(["accuracy-paper", "--runs", wf.as_json(plan.accuracy_paper_runs(config)),
                 "--profile-dir", str(tmp_path / "prof"), "-o", str(again), "--plot", str(tmp_path / "q.pdf"),
                 "--also", f"{group}/paper_production={tmp_path / 'paper.nc'}"]) == 0
    assert again.read_text() == out.read_text()
    assert float(rows["lammps"]["cpu_s_per_d"]) == pytest.approx(2.0)
    assert float(rows["default"]["cpu_s_per_d"]) == pytest.approx(4.0)
    assert float(rows["paper_production"]["cpu_s_per_d"]) == pytest.approx(8.0)
    assert float(rows["default"]["vx_max_diff"]) == pytest.approx(0.02, rel=1e-3)
    assert float(rows["paper_production"]["vx_max_diff"]) == pytest.approx(0.05, rel=1e-3)
    assert rows["default"]["vx_ok"] == "True" and rows["paper_production"]["vx_ok"] == "False"


def test_the_cost_of_a_resumed_run_counts_every_part():
    """A run resumed once: its last part spent 300 CPU s on 10000 steps of 5e-3 d (6 CPU s per
    d), the whole run 1200 CPU s on its 20 d warm-up and 100 d production: 10 CPU s per d."""
    import json

    from wallfriction.studies.accuracy_paper import cost

    last_part = {"cpu_seconds": 300.0, "steps_timed": 10000, "dt": 5e-3}
    assert cost(last_part, 1.0)["cpu_s_per_d"] == pytest.approx(6.0)  # files without totals
    whole = dict(last_part, cpu_seconds_total=1200.0, warmup_done_displacement=20.0,
                 case_spec=json.dumps({"production_displacement": 100.0}))
    assert cost(whole, 1.0)["cpu_s_per_d"] == pytest.approx(10.0)


def test_the_table_gives_the_run_to_run_floor_between_seeds(tmp_path):
    """With two seeds, each of the second seed's runs (the reference and every_seed's settings)
    is compared with the first seed's run of the same name; --pair compares any two profiles."""
    import csv
    import json
    from pathlib import Path

    import yaml

    from wallfriction.cli import main

    root = Path(__file__).parents[1]
    config = {**yaml.safe_load((root / "config.yaml").read_text()),
              **yaml.safe_load((root / "studies.yaml").read_text())}
    acc = config["accuracy_paper"]
    # archive None: every run's profile is this test's own, none the shipped ones (seed 2's
    # state and reference are shipped since 2026-12-22)
    acc.update(cases=[{"V": 1, "M": 0.2, "mu_pw": 0.3}], seeds=[1, 2], every_seed=["default"],
               settings={"default": {"tol": 1.0e-3}, "loose": {"tol": 3.0e-3}}, archive=None)
    shifts = {("seed1", "lammps"): 0.0, ("seed1", "default"): 0.01, ("seed1", "loose"): 0.04,
              ("seed2", "lammps"): 0.02, ("seed2", "default"): 0.025}
    for (seed, name), shift in shifts.items():
        group = f"V1_M0.2_mu0.3_{seed}"
        (tmp_path / "prof" / group).mkdir(parents=True, exist_ok=True)
        prof = _profile(shift_vx=shift)
        prof.attrs.update(run_cpu_seconds_per_d=2.0)
        prof.to_netcdf(tmp_path / "prof" / group / f"{name}.nc")
    out = tmp_path / "table.csv"
    prof = tmp_path / "prof"
    pair = (f"V1_M0.2_mu0.3_seed2/default_vs_lammps_seed1={prof / 'V1_M0.2_mu0.3_seed2' / 'default.nc'},"
            f"{prof / 'V1_M0.2_mu0.3_seed1' / 'lammps.nc'}")
    assert main(["accuracy-paper", "--config", json.dumps(config),
                 "--profile-dir", str(prof), "-o", str(out), "--plot", str(tmp_path / "p.pdf"),
                 "--pair", pair]) == 0
    rows = {(r["group"], r["setting"]): r for r in csv.DictReader(out.open())}
    floor = {k: float(r["vx_max_diff"]) for k, r in rows.items() if "_vs_" in k[1]}
    # seed 2 against seed 1: 0.02 between the references, 0.015 between the defaults; "loose"
    # ran from seed 1 only, so it has no floor row
    assert floor == pytest.approx({("V1_M0.2_mu0.3_seed2", "lammps_vs_V1_M0.2_mu0.3_seed1"): 0.02,
                                   ("V1_M0.2_mu0.3_seed2", "default_vs_V1_M0.2_mu0.3_seed1"): 0.015,
                                   ("V1_M0.2_mu0.3_seed2", "default_vs_lammps_seed1"): 0.025}, rel=1e-3)
    # each seed's runs are still compared with their own seed's reference
    assert float(rows[("V1_M0.2_mu0.3_seed2", "default")]["vx_max_diff"]) == pytest.approx(0.005, rel=1e-3)
    assert ("V1_M0.2_mu0.3_seed2", "loose") not in rows
