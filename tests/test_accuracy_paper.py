"""The paper-scale accuracy study's comparison (studies/accuracy_paper.py)."""

import numpy as np
import pytest
import xarray as xr

from wallfriction.studies import accuracy_paper as ap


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
