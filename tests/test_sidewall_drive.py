"""analysis/sidewall_drive.py: exact on a profile whose stresses are known, and the same numbers
as an obvious loop on a real run's profile (simulate's sampling, then the workflow's reduce)."""

import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from wallfriction.analysis.sidewall_drive import balance, drive_ratio

LY, MU_PW = 10.0, 0.1
ARCHIVED = Path(__file__).resolve().parents[1] / "archive/paper_random/profiles/V10_M0.2_mu0.1.nc"


def _profile(z, sxz, syy, mu_w):
    ds = xr.Dataset({"sigma_xz": ("z", sxz), "sigma_yy": ("z", syy), "mu_w": ("z", mu_w),
                     "vx": ("z", np.ones_like(z))}, coords={"z": z})
    ds.attrs.update(run_box_ly=LY, mu_pw=MU_PW)
    return ds


def test_a_bed_whose_sidewalls_slide_everywhere_balances_exactly():
    """sigma_yy = s everywhere and mu_w = mu_pw: the balance says sigma_xz falls linearly,
    l_y d(sigma_xz)/dz = -2 mu_pw s, and a top wall takes tau_top. Then Pi(z_b) is
    2 mu_pw s (z_top - z_b) / (l_y sigma_xz(z_b)) and the balance closes exactly (the trapezoid
    rule is exact for constants)."""
    z = np.arange(1.0, 46.0, 2.0)
    s, tau_top = 30.0, 2.0
    sxz = tau_top + 2.0 * MU_PW * s * (z[-1] - z) / LY
    prof = _profile(z, sxz, np.full_like(z, s), np.full_like(z, MU_PW))
    d = drive_ratio(prof, z_band=3.0)
    # rel 1e-12: the same arithmetic to round-off, the trapezoid rule being exact here
    expected = 2.0 * MU_PW * s * (z[-1] - 3.0) / (LY * sxz[1])
    assert d["z_band"] == 3.0
    assert d["drive_ratio"] == pytest.approx(expected, rel=1e-12)
    assert d["drive_ratio"] < 1.0  # the top wall's traction is the band's surplus
    assert d["mu_pw_balanced"] == pytest.approx(MU_PW / expected, rel=1e-12)
    b = balance(prof)
    assert (b["z_from"], b["z_to"]) == (3.0, 41.0)
    assert b["ratio"] == pytest.approx(1.0, rel=1e-12)


def test_slices_without_stress_are_left_out_of_the_integral():
    """sigma_yy = 5 on the slices at 3, 5, 7 d and none above: 2 mu_pw 5 (7 - 3) exactly."""
    z = np.arange(1.0, 12.0, 2.0)
    syy = np.array([5.0, 5.0, 5.0, 5.0, np.nan, np.nan])
    prof = _profile(z, np.full_like(z, 1.0), syy, np.full_like(z, MU_PW))
    assert drive_ratio(prof, 3.0)["sidewall_friction"] == pytest.approx(2 * MU_PW * 5.0 * 4.0)


def test_an_archived_profile_gives_the_loop_over_its_slices():
    """A real profile (N = 10000, simulate's sampling and the workflow's reduce): the numbers
    of an obvious loop over its slices."""
    with xr.open_dataset(ARCHIVED) as ds:
        prof = ds.load()
    z, syy, sxz = prof["z"].values, prof["sigma_yy"].values, prof["sigma_xz"].values
    ly, mu_pw = float(prof.attrs["run_box_ly"]), float(prof.attrs["mu_pw"])
    i = int(np.argmin(np.abs(z - 3.0)))
    side = 0.0
    for k in range(i, len(z) - 1):  # the trapezoid rule, slice by slice
        if np.isfinite(syy[k]) and np.isfinite(syy[k + 1]):
            side += 0.5 * (syy[k] + syy[k + 1]) * (z[k + 1] - z[k])
    d = drive_ratio(prof)
    # rel 1e-9: the same sums in another order (about 25 terms of float64 round-off)
    assert d["drive_ratio"] == pytest.approx(2.0 * mu_pw * side / (ly * sxz[i]), rel=1e-9)


def test_a_cell_too_low_for_a_band_is_refused(short_run, tmp_path):
    """The tests' small cell (two slices) has no band below a bed: a clear error, not a ratio."""
    from wallfriction import cli

    _, raw = short_run
    out = tmp_path / "profile.nc"
    assert cli.main(["reduce", "--raw", str(raw), "--spec", json.dumps({"width": 2.0, "n_blocks": 1}),
                     "-o", str(out)]) == 0
    with xr.open_dataset(out) as ds, pytest.raises(ValueError, match="no band"):
        drive_ratio(ds.load())


def test_the_study_command_prints_the_ratio_and_the_balance(capsys):
    from wallfriction.studies.walls import main

    assert main(["drive", str(ARCHIVED)]) == 0
    row = json.loads(capsys.readouterr().out)
    with xr.open_dataset(ARCHIVED) as ds:
        prof = ds.load()
    assert row["drive_ratio"] == pytest.approx(drive_ratio(prof)["drive_ratio"], rel=1e-12)
    assert row["balance"]["ratio"] == pytest.approx(balance(prof)["ratio"], rel=1e-12)
    assert row["regime"] == prof.attrs["regime"]


def test_a_profile_without_stresses_is_a_clear_error():
    z = np.arange(1.0, 12.0, 2.0)
    prof = _profile(z, np.ones_like(z), np.ones_like(z), np.ones_like(z)).drop_vars("sigma_yy")
    with pytest.raises(ValueError, match="no sigma_yy"):
        drive_ratio(prof)
