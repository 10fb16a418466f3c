"""analysis/spread.py: the spread between realisations against the block errors. The pipeline's
own runs are checked end to end in tests/test_workflow.py (the reduced run's two packings);
here the estimator's calibration, on runs whose noise is known."""

import numpy as np
import pytest
import xarray as xr

from wallfriction.analysis.spread import QUANTITIES, case_spread, spread, table


def _run(rng, case, sigma, offset=0.0, n_z=400, V=1.0, mu_pw=0.3):
    """A per-case profile dataset whose slices scatter about one truth with standard deviation
    ``sigma`` (relative), each with ``sigma`` as its block error: an honest error bar."""
    z = np.arange(n_z) * 2.0 + 1.0
    # flat truths: every slice has the same error, so none weighs more in the ratio's sums
    truth = {"vx": np.full(n_z, 0.5 * V), "Tx": np.full(n_z, 0.01),
             "mu_w": mu_pw * np.full(n_z, 0.8), "mu_xz": np.full(n_z, 0.3)}
    data = {}
    for name, value in truth.items():
        err = sigma * np.abs(value)
        data[name] = ("z", value * (1 + offset) + err * rng.standard_normal(n_z))
        data[f"{name}_err"] = ("z", err)
    data["n_side_contacts"] = ("z", np.full(n_z, 10.0))
    return xr.Dataset(data, coords={"z": z}, attrs={"V": V, "M": 0.2, "mu_pw": mu_pw, "case": case})


def test_honest_block_errors_give_a_ratio_of_one_and_a_shifted_run_a_larger_one():
    """Two runs, 400 independent slices less the wall margins (3 d, so 397): with the block
    error equal to each slice's standard deviation (the same in every slice), sum spread^2 /
    sum block^2 is chi^2 with 397 degrees of freedom over 397 (sd 0.071), so the ratio is 1
    within 0.036 (1 sd); 0.15 is four of them. (For x and sqrt(T_x) the propagated error is
    first order: at 2 % noise the second-order terms are 1e-4 of it.) A run moved by 10 block
    errors reads about 7."""
    rng = np.random.default_rng(7)
    sigma = 0.02
    runs = [_run(rng, "V1_M0.2_mu0.3", sigma), _run(rng, "V1_M0.2_mu0.3_seed2", sigma)]
    out = case_spread(runs)
    for name in QUANTITIES:
        assert float(out[f"{name}_spread_over_block_error"]) == pytest.approx(1.0, abs=0.15), name
    assert out["vx_over_V_spread_over_block_error"].attrs["n_slices"] == 397
    shifted = case_spread([runs[0], _run(rng, "V1_M0.2_mu0.3_seed2", sigma, offset=10 * sigma)])
    # |a - b| / sqrt 2 of a 10-sigma shift over an rms block error of sigma: sqrt(50 + 1) = 7.1
    assert float(shifted["mu_xz_spread_over_block_error"]) == pytest.approx(np.sqrt(51.0), rel=0.1)


def test_the_spread_is_the_standard_deviation_between_runs_slice_by_slice():
    """Three runs, against numpy's std (ddof 1) and the rms of the block errors, written out."""
    rng = np.random.default_rng(3)
    runs = [_run(rng, f"V10_M0.2_mu0.05{s}", 0.05, n_z=12, V=10.0, mu_pw=0.05)
            for s in ("", "_seed2", "_seed3")]
    out = case_spread(runs)
    vx = np.array([r["vx"].values / 10.0 for r in runs])
    err = np.array([r["vx_err"].values / 10.0 for r in runs])
    mean = vx.sum(0) / 3
    np.testing.assert_allclose(out["vx_over_V_spread"].values, np.sqrt(((vx - mean) ** 2).sum(0) / 2))
    np.testing.assert_allclose(out["vx_over_V_block_error"].values, np.sqrt((err**2).sum(0) / 3))
    np.testing.assert_allclose(out["mu_w_over_mu_pw_mean"].values,
                               np.mean([r["mu_w"].values for r in runs], axis=0) / 0.05)
    assert int(out["n_runs"]) == 3


def test_runs_are_grouped_by_their_case_and_a_lone_run_is_left_out():
    rng = np.random.default_rng(1)
    runs = [_run(rng, "V1_M0.2_mu0.3", 0.02, n_z=20), _run(rng, "V1_M0.2_mu0.1", 0.02, n_z=20, mu_pw=0.1),
            _run(rng, "V1_M0.2_mu0.3_seed2", 0.02, n_z=20)]
    out = spread(runs)
    assert list(out["case"].values) == ["V1_M0.2_mu0.3"]
    assert str(out.sel(case="V1_M0.2_mu0.3")["runs"].values) == "V1_M0.2_mu0.3, V1_M0.2_mu0.3_seed2"
    assert "| V1_M0.2_mu0.3 | V1_M0.2_mu0.3, V1_M0.2_mu0.3_seed2 |" in table(out)
    with pytest.raises(ValueError, match="no case has two runs"):
        spread(runs[:2])
