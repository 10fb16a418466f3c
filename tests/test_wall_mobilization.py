"""analysis/wall_mobilization.py on a real run's raw records (through simulate's sampling)."""

import numpy as np
import xarray as xr

from wallfriction.analysis.wall_mobilization import mobilization_profile
from wallfriction.reduce.profiles import reduce_case


def test_the_two_factors_make_the_profiles_mu_w_and_respect_coulomb(short_run):
    """mobilization * alignment is the profile's mu_w / mu_pw (the same sums, so to round-off),
    and no contact uses more than its Coulomb bound: the solver projects each impulse on the
    cone, so |F_t| <= mu_pw F_n to round-off, here that of the float32 records (6e-8 relative
    on each of F_t and F_n; 1e-6 allows for it with room)."""
    _, raw = short_run
    with xr.open_dataset(raw, engine="netcdf4") as ds:
        ds = ds.load()
    prof = reduce_case(ds, width=1.0)
    got = mobilization_profile(ds, width=1.0)
    mu_pw = float(ds["mu_pw"])
    has = np.isfinite(prof["mu_w"].values)
    assert has.sum() >= 2  # the small cell (about 4 d tall) has sidewall contacts in two slices
    np.testing.assert_allclose(got["z"], prof["z"].values)
    np.testing.assert_allclose(got["mu_w"][has], prof["mu_w"].values[has], rtol=1e-12)
    np.testing.assert_allclose((got["mobilization"] * got["alignment"])[has], got["mu_w"][has] / mu_pw,
                               rtol=1e-12)
    # float32 records: |F_t| and F_n each carry a relative error of 6e-8
    assert np.nanmax(got["mobilization"]) <= 1.0 + 1e-6
    assert np.all((got["sliding"][has] >= 0.0) & (got["sliding"][has] <= 1.0))
    assert np.all(np.abs(got["alignment"][has]) <= 1.0 + 1e-12)
