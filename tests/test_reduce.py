"""Reductions and analyses on synthetic data with known answers."""

import numpy as np
import pytest
import xarray as xr

from wallfriction import units
from wallfriction.analysis import regimes, scaling_fit
from wallfriction.reduce.profiles import reduce_case
from wallfriction.reduce.slabs import slice_edges, volume_fractions


def raw_dataset(pos, vel, radius, moment=None, side=None, box=(20.0, 10.0)):
    """A raw-record dataset as the simulate step writes it. ``side``: per sample, a tuple
    (grain, wall, point, force) of the sidewall contacts."""
    S, N, _ = pos.shape
    moment = np.zeros((S, N, 4)) if moment is None else moment
    side = side or [(np.zeros(0, int), np.zeros(0, int), np.zeros((0, 3)), np.zeros((0, 3)))] * S
    cat = [np.concatenate([s[k] for s in side]) for k in range(4)]
    return xr.Dataset({
        "position": (("sample", "grain", "xyz"), pos), "velocity": (("sample", "grain", "xyz"), vel),
        "contact_moment": (("sample", "grain", "moment"), moment), "radius": ("grain", radius),
        "side_count": ("sample", [len(s[0]) for s in side]),
        "side_grain": ("side_contact", cat[0]), "side_wall": ("side_contact", cat[1]),
        "side_point": (("side_contact", "xyz"), cat[2].reshape(-1, 3)),
        "side_force": (("side_contact", "xyz"), cat[3].reshape(-1, 3)),
        "V": 1.0, "M": 0.2, "mu_pw": 0.3,
    }, attrs={"box_lx": float(box[0]), "box_ly": float(box[1])})


def lattice(nz, r, z0=0.5):
    g = np.stack(np.meshgrid(np.arange(20) + 0.5, np.arange(10) + 0.5, np.arange(nz) + z0,
                             indexing="ij"), -1).reshape(-1, 3)
    return g, np.full(len(g), r)


def test_volume_fractions_sum_to_one():
    rng = np.random.default_rng(0)
    z, r = rng.uniform(0.55, 11.45, 500), rng.uniform(0.45, 0.55, 500)  # inside [0, 12]
    idx, _, frac = volume_fractions(z, r, slice_edges(12.0, 2.0))
    assert np.allclose(np.bincount(idx, frac, minlength=500), 1.0, rtol=1e-12)


@pytest.mark.parametrize("offset", [0.0, 0.37, 0.81])
def test_solid_fraction_of_a_lattice_is_exact(offset):
    """Simple cubic lattice of pitch 1: any slice of integer thickness holds exactly the
    volume of two spheres per column, whatever its offset, so phi = 4/3 pi r^3 to round-off."""
    pos, radius = lattice(12, 0.45, z0=0.5 + offset)
    ds = raw_dataset(pos[None], np.zeros((1, len(pos), 3)), radius)
    out = reduce_case(ds, n_blocks=1)
    inside = (out["z"] > 2 + offset) & (out["z"] < 10 + offset)
    assert np.allclose(out["phi"].where(inside, drop=True), 4 / 3 * np.pi * 0.45**3, rtol=1e-12)


def test_the_box_comes_from_the_file():
    """The same lattice in half the sidewall gap (a 20 x 5 d box, half the columns): phi is the
    same only if the reduction divides by the box the file states; a file without one is
    refused rather than read as the paper's 20 x 10 d."""
    pos, radius = lattice(12, 0.45)
    narrow = pos[:, 1] < 5.0
    ds = raw_dataset(pos[narrow][None], np.zeros((1, int(narrow.sum()), 3)), radius[narrow], box=(20.0, 5.0))
    out = reduce_case(ds, n_blocks=1)
    inside = (out["z"] > 2) & (out["z"] < 10)
    assert np.allclose(out["phi"].where(inside, drop=True), 4 / 3 * np.pi * 0.45**3, rtol=1e-12)
    ds.attrs.clear()
    with pytest.raises(ValueError, match="box_lx"):
        reduce_case(ds, n_blocks=1)


def test_hydrostatic_column():
    """Columns of touching unit spheres (pitch 1): the contact below layer k carries the weight
    of the layers above, so grain k's moment is m_zz = -(F_below + F_above) / 2 = -(H - z_k) m g.
    For slices aligned with the layers, the reduced sigma_zz is the hydrostatic rho_b g (H - z)
    at the slice centre, with rho_b = m per unit volume."""
    nz = 12
    pos, radius = lattice(nz, 0.5)
    mass = units.RHO * 4 / 3 * np.pi * 0.125
    moment = np.zeros((1, len(pos), 4))
    moment[0, :, 2] = -(nz - pos[:, 2]) * mass
    ds = raw_dataset(pos[None], np.zeros((1, len(pos), 3)), radius, moment)
    out = reduce_case(ds, n_blocks=1, z_max=nz)
    assert np.allclose(out["sigma_zz"], mass * (nz - out["z"]), rtol=1e-12)
    assert np.allclose(out["sigma_xz"], 0.0) and np.allclose(out["p"], out["sigma_zz"] / 3)


def test_fluctuations_use_the_mean_at_each_grain_centre():
    """Linear shear v_x = g z plus noise of variance s^2: the grain-centre definition gives
    T_x = s^2; the slice-mean definition would add g^2 w^2 / 12. Tolerance: 5 standard errors
    of the block estimate."""
    rng = np.random.default_rng(1)
    S, N, gdot, s, w = 40, 4000, 0.5, 0.05, 2.0
    pos = np.zeros((S, N, 3))
    pos[..., 0] = rng.uniform(0, 20, (S, N))
    pos[..., 2] = rng.uniform(1, 19, (S, N))
    vel = np.zeros((S, N, 3))
    vel[..., 0] = gdot * pos[..., 2] + rng.normal(0, s, (S, N))
    side = [(np.arange(N), np.zeros(N, int), pos[k], np.tile([0.1, -1.0, 0.0], (N, 1)))
            for k in range(S)]
    out = reduce_case(raw_dataset(pos, vel, np.full(N, 0.5), side=side), width=w, n_blocks=8)
    mid = (out["z"] > 3) & (out["z"] < 17)
    tx, err = out["Tx"].where(mid, drop=True), out["Tx_err"].where(mid, drop=True)
    assert np.all(np.abs(tx - s**2) < 5 * err + 1e-12)
    # the slice-mean definition, computed naively here, is off by the predicted amount
    z, v = pos[..., 2].ravel(), vel[..., 0].ravel()
    k = np.floor(z / w).astype(int)
    naive = np.array([v[k == b].var() for b in range(2, 8)])
    assert np.allclose(naive - s**2, gdot**2 * w**2 / 12, rtol=0.1)
    assert np.allclose(out["vx"].where(mid, drop=True), gdot * out["z"].where(mid, drop=True), atol=0.01)
    assert np.allclose(out["mu_w"].where(mid, drop=True), 0.1)


def _profile(kind, z, H):
    if kind == "A":
        return np.exp(-z / 3.0)
    if kind == "B":
        return 1.0 - np.exp(-(H - z) / 3.0)
    if kind == "C":
        return 0.5 + 0.5 * np.exp(-z / 2.0) - 0.5 * np.exp(-(H - z) / 2.0)
    return 1.0 - z / H  # linear: no localisation


@pytest.mark.parametrize("kind,label", [("A", "A"), ("B", "B"), ("C", "C"), ("linear", "ambiguous")])
def test_regimes_on_synthetic_profiles(kind, label):
    z = np.arange(1.0, 45.0, 2.0)
    assert regimes.classify(z, _profile(kind, z, 45.0))[0] == label


def test_the_paper_gives_each_of_its_sixteen_cases_a_regime_and_none_to_others():
    """Its words (A for high M~ or high wall friction, B for low M~ and low wall friction, C
    for low M~ and intermediate wall friction) over its cases: 10 A, 3 B and 3 C; the figure-3
    cases as its caption labels them; a case it did not run gets nothing."""
    from collections import Counter

    runs = [(V, 0.2, mu) for V in (0.1, 1.0, 10.0) for mu in (0.05, 0.1, 0.2, 0.3)]
    runs += [(1.0, 2.0, mu) for mu in (0.05, 0.1, 0.2, 0.3)]
    labels = {r: regimes.paper_regime(*r)[0] for r in runs}
    assert Counter(labels.values()) == {"A": 10, "B": 3, "C": 3}
    assert labels[(1.0, 0.2, 0.1)] == "C" and labels[(1.0, 0.2, 0.3)] == "A"  # figure 3's caption
    assert labels[(10.0, 0.2, 0.05)] == "B"  # figure 1(b): the plug moving with the bottom wall
    assert regimes.paper_regime(3.0, 0.2, 0.1) == regimes.paper_regime(10.0, 2.0, 0.1) == ("", "")


def test_no_flow_is_ambiguous():
    z = np.arange(1.0, 45.0, 2.0)
    assert regimes.classify(z, np.full_like(z, 0.99))[0] == "ambiguous"


def test_fit_recovers_known_parameters_within_its_interval():
    """Noisy synthetic cases drawn from the law with A = 1.2, B = 1.7: the fitted values must
    lie within the bootstrap 95 % interval, which must contain the truth."""
    rng = np.random.default_rng(2)
    groups = []
    for _ in range(16):
        x = rng.uniform(0.2, 4.0, 15)
        y = scaling_fit.law(x, 1.2, 1.7) + rng.normal(0, 0.02, x.shape)
        groups.append((x, y))
    x = np.concatenate([g[0] for g in groups])
    y = np.concatenate([g[1] for g in groups])
    A, B, rms = scaling_fit.fit(x, y)
    ci = scaling_fit.bootstrap(groups, n_boot=200)
    assert ci["A_ci95"][0] <= 1.2 <= ci["A_ci95"][1] and ci["B_ci95"][0] <= 1.7 <= ci["B_ci95"][1]
    assert ci["A_ci95"][0] <= A <= ci["A_ci95"][1] and ci["B_ci95"][0] <= B <= ci["B_ci95"][1]
    # 240 residuals of sd 0.02: their rms has a relative sd of about 1/sqrt(480) = 4.6 %
    assert rms == pytest.approx(0.02, rel=0.2)


def test_the_fit_gives_each_cases_regime_and_its_points_mean_residual():
    """On archive/paper_random's seven runs: each case's label is the archive's (the same classifier on
    the same profile), its points and mean residual add up to the fit's (the points of every
    case weighted by their number give the mean of all residuals), and a case moved up by 0.05
    in mu_w / mu_pw reads about 0.05 higher than before against the paper's fixed curve."""
    import json
    from pathlib import Path

    import xarray as xr

    from wallfriction.reduce.combine import combine

    folder = Path(__file__).resolve().parents[1] / "archive/paper_random"
    manifest = json.loads((folder / "manifest.json").read_text())
    prof = {c: xr.load_dataset(folder / line["file"]) for c, line in manifest["cases"].items()}
    ds = combine(prof)
    result = scaling_fit.fit_profiles(ds)
    cases = result["cases"]
    archived = {c: v["regime"] for c, v in manifest["cases"].items()}
    assert {c: v["regime"] for c, v in cases.items()} == archived
    assert sum(v["n_points"] for v in cases.values()) == result["n_points"]
    x, y = [], []
    for c in ds["case"].values:
        cx, cy, ok, _ = scaling_fit.case_points(ds.sel(case=c))
        x.append(cx[ok])
        y.append(cy[ok])
    x, y = np.concatenate(x), np.concatenate(y)
    weighted = sum(v["n_points"] * v["mean_residual_fit"] for v in cases.values()) / result["n_points"]
    assert weighted == pytest.approx(np.mean(y - scaling_fit.law(x, result["A"], result["B"])))
    # the paper's curve on the same points, which the least-squares fit cannot do worse than
    paper_rms = np.sqrt(np.mean((y - scaling_fit.law(x, 1.2, 1.7)) ** 2))
    assert result["rms_residual_paper"] == pytest.approx(paper_rms)
    assert result["rms_residual"] <= result["rms_residual_paper"]
    moved = ds.copy(deep=True)
    c = "V10_M0.2_mu0.1"
    moved["mu_w"].loc[{"case": c}] = moved["mu_w"].sel(case=c) + 0.05 * 0.1
    again = scaling_fit.fit_profiles(moved)["cases"][c]
    # the same points (all stay inside (0, 1): the case's largest y is below 0.95)
    assert again["n_points"] == cases[c]["n_points"]
    assert again["mean_residual_paper"] - cases[c]["mean_residual_paper"] == pytest.approx(0.05)


def _side_ramp(n_samples=40, levels=(0.5, 0.1, 0.01), ramp=0.004, noise=0.002, seed=3):
    """Grains on a sidewall in three slices (z = 1, 3, 5 d), ten per slice, with v_x at its
    level plus seeded noise; the top slice's level ramps by ``ramp`` per sample."""
    rng = np.random.default_rng(seed)
    z = np.repeat([1.0, 3.0, 5.0], 10)
    pos = np.zeros((n_samples, len(z), 3))
    pos[:, :, 0] = np.arange(len(z)) * 1.5
    pos[:, :, 1] = 0.5
    pos[:, :, 2] = z
    vel = np.zeros_like(pos)
    for k, level in enumerate(levels):
        vel[:, 10 * k:10 * k + 10, 0] = level + noise * rng.standard_normal((n_samples, 10))
    vel[:, 20:, 0] += ramp * np.arange(n_samples)[:, None]
    point = pos[0].copy()
    point[:, 1] = 0.0
    force = np.tile([0.1, 1.0, 0.0], (len(z), 1))
    side = [(np.arange(len(z)), np.zeros(len(z), int), point, force)] * n_samples
    return raw_dataset(pos, vel, np.full(len(z), 0.5), side=side)


def test_production_trend_finds_a_ramp():
    out = reduce_case(_side_ramp(), n_blocks=10, z_max=6.0)
    k = {h: int(np.argmin(np.abs(out["z"].values - h))) for h in (1.0, 3.0, 5.0)}
    # a straight line through the block means of an exact ramp has the ramp's slope: the change
    # over the 40 sample intervals is 40 * 0.004, whatever the noise adds (its share: 0.002 /
    # sqrt(4 samples x 10 grains) per block, 3e-4 in the change over the window)
    assert out["vx_trend"].values[k[5.0]] == pytest.approx(40 * 0.004, abs=2e-3)
    # the other slices are a constant plus independent noise: a trend within its own error
    for h in (1.0, 3.0):
        assert abs(out["vx_trend"].values[k[h]]) < 5.0 * out["vx_trend_err"].values[k[h]]
    # Bonferroni over the 3 slices tested at 5 %, 8 degrees of freedom: Student's t at 0.99167
    assert out.attrs["vx_trend_slices_tested"] == 3
    assert out.attrs["vx_trend_threshold"] == pytest.approx(3.016, abs=1e-3)
    assert 5.0 in out.attrs["vx_trend_flagged_z"]  # (in memory; see test_trend_attrs_survive_netcdf)
    assert out.attrs["vx_trend_relative_max"] == pytest.approx(0.16 / out["vx"].values[k[5.0]], rel=0.02)


def test_trend_false_alarms_stay_at_the_stated_rate():
    """2000 windows of 10 block means, 20 slices each, independent noise about a constant: the
    share of windows with a flag is at most the alarm level (Bonferroni: 1 - (1 - 0.05 / 20)^20 =
    4.9 %). Binomial spread over 2000 windows: 0.49 %, so 3.5-6.5 % holds it to three of those
    both ways (below: a wrong degree of freedom or threshold would be too cautious)."""
    from wallfriction.reduce.profiles import block_trend
    from wallfriction.steadiness import trend_flags

    rng = np.random.default_rng(11)
    block_of = np.repeat(np.arange(10), 5)  # 50 samples, 10 blocks
    alarms = 0
    for _ in range(2000):
        trend, err = block_trend(rng.standard_normal((10, 20)), block_of)
        alarms += trend_flags(trend, err, np.ones(20, bool), 10)[1].any()
    assert 0.035 < alarms / 2000 < 0.065


def test_trend_attrs_survive_netcdf(tmp_path):
    """One flagged slice comes back from netCDF as a scalar: the archive's reader takes both."""
    from wallfriction.archive import _trend_text, flagged_z

    out = reduce_case(_side_ramp(), n_blocks=10, z_max=6.0)
    out.attrs["vx_trend_flagged_z"] = np.array([5.0])
    out.attrs["run_case_spec"] = "{}"
    out.to_netcdf(tmp_path / "p.nc", engine="netcdf4")
    with xr.open_dataset(tmp_path / "p.nc", engine="netcdf4") as ds:
        attrs = dict(ds.attrs)
    flagged = flagged_z(attrs)
    assert flagged == [5.0] and flagged_z({}) is None
    line = {"vx_trend_flagged_z": flagged, "vx_trend_relative_max": attrs["vx_trend_relative_max"]}
    assert _trend_text(line).endswith("at z = 5 d")
