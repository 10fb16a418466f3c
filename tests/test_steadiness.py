"""The warm-up that runs until the steadiness test holds (steadiness.py, simulate.run_case)."""

import json

import numpy as np
import pytest
import xarray as xr

from wallfriction.steadiness import SteadinessTest


def _window(test, rng, level, top, samples=50, grains=40):
    z = rng.uniform(0.0, 20.0, (samples, grains))
    for k in range(samples):
        test.add_sample(z[k], level * z[k] / 20.0 + 0.01 * rng.standard_normal(grains))
        test.add_step(top)
    return test.end_window()


def test_a_stationary_flow_passes_and_a_drifting_one_does_not():
    rng = np.random.default_rng(0)
    steady = SteadinessTest(V=1.0, z_max=20.0, velocity_tol=0.02, top_tol=0.05)
    # noise of a slice mean over 200 samples: the profile's spread in a 2 d slice (0.1 /
    # sqrt(12) = 0.029) and the 0.01 scatter give 0.0021; a difference of two windows 0.003, and
    # the largest of 10 slices stays below 4 of those (0.012), within the 0.02 tolerance
    assert not _window(steady, rng, 1.0, 0.0)  # no previous window to compare with
    assert _window(steady, rng, 1.0, 0.0)
    assert steady.last_velocity_change < 0.012
    drifting = SteadinessTest(V=1.0, z_max=20.0, velocity_tol=0.02, top_tol=0.05)
    # the top slice's mean moves by 0.05 * 0.95 V per window: above the tolerance
    for level in (1.0, 1.05, 1.10):
        assert not _window(drifting, rng, level, 0.0)
    assert drifting.last_velocity_change == pytest.approx(0.05 * 0.95, abs=0.005)
    sinking = SteadinessTest(V=1.0, z_max=20.0, velocity_tol=0.02, top_tol=0.05)
    for top in (0.0, -0.1, -0.2):
        assert not _window(sinking, rng, 1.0, top)
    assert sinking.last_top_change == pytest.approx(0.1)


def _creep_window(test, rng, creep_start, creep_end, grains=40, looks=50):
    """One window as simulate feeds it (a step, then a look at the sidewall grains): a band at
    0.3 V below 4 d and a creeping region above at creep_start ... creep_end V (linear in time),
    with 0.001 V of scatter per grain."""
    for k in range(looks):
        test.add_step(0.0)
        z = rng.uniform(0.0, 20.0, grains)
        creep = creep_start + (creep_end - creep_start) * k / looks
        test.add_sample(z, np.where(z < 4.0, 0.3, creep) + 0.001 * rng.standard_normal(grains))
    return test.end_window()


def test_the_trend_test_sees_a_creep_that_the_window_test_cannot():
    """A creeping region speeding up by 20 % of its speed per window (0.002 V, far below the
    0.03 V tolerance) passes the window test and fails the trend test until it stops; then two
    flat windows pass. Noise: a block of a 2 d slice holds about 40 looks of 0.001 V scatter,
    1.6e-4 V, so the 0.004 V rise over two windows stands at about 20 sigma, and a flat creep
    raises a flag with probability at most 5 % (one fixed draw here)."""
    rng = np.random.default_rng(5)
    kw = dict(V=1.0, z_max=20.0, velocity_tol=0.03, top_tol=0.05)
    plain = SteadinessTest(**kw)
    trend = SteadinessTest(**kw, trend_windows=2, window_steps=50)
    levels = [0.010, 0.012, 0.014, 0.016, 0.018, 0.018, 0.018]
    plain_says, trend_says, texts = [], [], []
    for a, b in zip(levels[:-1], levels[1:], strict=True):
        state = rng.bit_generator.state
        plain_says.append(_creep_window(plain, rng, a, b))
        rng.bit_generator.state = state  # the same samples for both
        trend_says.append(_creep_window(trend, rng, a, b))
        texts.append(trend.trend_text())
    assert plain_says == [False, True, True, True, True, True]
    assert trend_says == [False, False, False, False, False, True]
    assert plain.trend_text() == "" and texts[-1].endswith("windows: none")
    assert texts[0].endswith("not enough windows yet") and "slices flagged, up to" in texts[2]
    assert trend.last_trend_flagged == 0 and trend.last_trend_relative == 0.0


def test_a_plug_still_speeding_up_by_a_few_per_cent_passes_a_loose_relevance_only():
    """A block at 0.7 V above a 0.3 V layer, speeding up by 0.0175 V (2.5 % of its speed) per
    window, as the V~ = 10, mu_pw = 0.05 plug did near 1000 d: the window test passes it
    (0.0175 < 0.03 V). Over the trend test's 2 windows it rises by 0.035 V, 4.9 % of its mean
    speed: below a relevance of 10 %, so that test passes it too, and above 3 %, so that one
    holds the warm-up. Noise: a block of a 2 d slice holds about 40 looks of 0.001 V scatter,
    1.6e-4 V, so the rise stands at over 100 sigma and is significant for both."""
    rng = np.random.default_rng(11)
    kw = dict(V=1.0, z_max=20.0, velocity_tol=0.03, top_tol=0.05, trend_windows=2, window_steps=50)
    loose, strict = SteadinessTest(**kw, relevant_drift=0.1), SteadinessTest(**kw, relevant_drift=0.03)
    levels = [0.700, 0.7175, 0.735, 0.7525]
    loose_says, strict_says = [], []
    for a, b in zip(levels[:-1], levels[1:], strict=True):
        state = rng.bit_generator.state
        loose_says.append(_creep_window(loose, rng, a, b))
        rng.bit_generator.state = state  # the same samples for both
        strict_says.append(_creep_window(strict, rng, a, b))
    assert loose_says == [False, True, True]  # K = 2: no verdict after one window
    assert strict_says == [False, False, False]
    assert 0.03 < strict.last_trend_relative < 0.1
    assert strict.last_trend_flagged == 8  # every slice of the block (4-20 d), none of the layer
    # once the block stops speeding up, two flat windows pass the strict test too
    for _ in range(2):
        said = _creep_window(strict, rng, 0.7525, 0.7525)
    assert said


def test_a_cases_relevance_reaches_its_warmup_test():
    """steady_relevant_drift goes from the case spec into the warm-up's test and its words."""
    from types import SimpleNamespace

    from wallfriction.simulate import _new_records, _warmup_attrs

    spec = _spec(steady_trend_windows=2, steady_relevant_drift=0.03)
    rec = _new_records(spec, SimpleNamespace(x=np.zeros((4, 3))))
    assert rec.steadiness.relevant_drift == 0.03
    rec.warmup_steps = 0
    assert "3 % of its speed" in _warmup_attrs(spec, rec)["warmup_test"]


def test_the_trend_test_resumes_from_its_arrays():
    rng = np.random.default_rng(6)
    kw = dict(V=1.0, z_max=20.0, velocity_tol=0.03, top_tol=0.05, trend_windows=3, window_steps=50)
    a = SteadinessTest(**kw)
    for level in (0.010, 0.012, 0.014):
        _creep_window(a, rng, level, level + 0.002)
    b = SteadinessTest(**kw)
    b.load_arrays(a.to_arrays())
    for level in (0.016, 0.018, 0.018, 0.018, 0.018):
        state = rng.bit_generator.state
        said_a = _creep_window(a, rng, level, min(level + 0.002, 0.018))
        rng.bit_generator.state = state
        assert _creep_window(b, rng, level, min(level + 0.002, 0.018)) == said_a
        assert (a.last_trend_flagged, a.last_trend_relative) == (b.last_trend_flagged, b.last_trend_relative)
    # without the trend test its arrays are not stored (old checkpoints load as before)
    plain = SteadinessTest(V=1.0, z_max=20.0, velocity_tol=0.03, top_tol=0.05)
    assert "steady_hist_v" not in plain.to_arrays()


def _spec(**kw):
    from wallfriction.simulate import CaseSpec

    base = dict(case="V1_M0.2_mu0.3", V=1.0, M=0.2, mu_pw=0.3, displacement_per_step=5e-3,
                dt_max=5e-3, warmup_displacement=0.5, production_displacement=0.5,
                sample_displacement=0.25, steady_window=0.25, max_warmup_displacement=1.0)
    base.update(kw)
    return CaseSpec(**base)


@pytest.mark.parametrize("k", [0, 3, 5])
def test_the_least_warm_up_is_the_first_window_a_steady_flow_can_pass(k):
    """CaseSpec.warmup_bounds' least, which run_case gates on and the cost model counts, is
    where the test first holds for a flow that never changes: the second window without the
    trend test (it compares two), the K-th with it. The flow: a flat creep at 0.018 V with
    0.001 V of scatter, so no slice's trend stands out (one fixed draw)."""
    spec = _spec(warmup_displacement=0.25, steady_trend_windows=k)
    least, most, window = spec.warmup_bounds()
    test = SteadinessTest(V=1.0, z_max=20.0, velocity_tol=0.03, top_tol=0.05, trend_windows=k,
                          window_steps=window)
    rng = np.random.default_rng(7)
    says = [_creep_window(test, rng, 0.018, 0.018, looks=window) for _ in range(6)]
    assert says.index(True) + 1 == least // window == max(2, k)
    assert all(says[says.index(True):])


def test_warmup_ends_when_steady_and_says_so(packing, tmp_path):
    from wallfriction.simulate import run_case

    # tolerances no flow can miss: the second window (0.5 d, also the least warm-up) ends it
    out = run_case(_spec(steady_velocity_tol=1e9, steady_top_tol=1e9), packing, tmp_path / "a.nc",
                   log=lambda *_: None)
    with xr.open_dataset(out, engine="netcdf4") as ds:
        assert ds.attrs["warmup_steady"] == 1
        assert ds.attrs["warmup_done_displacement"] == pytest.approx(0.5)
        assert ds.attrs["warmup_steps"] == 100 and ds.sizes["step"] == 200
        assert ds.attrs["warmup_windows"] == 2


def test_warmup_stops_at_its_cap_unsteady_and_says_so(packing, tmp_path):
    from wallfriction.simulate import run_case

    lines = []
    # tolerances far below any window-to-window noise: never steady
    out = run_case(_spec(steady_velocity_tol=1e-12, steady_top_tol=1e-12), packing, tmp_path / "b.nc",
                   log=lines.append)
    with xr.open_dataset(out, engine="netcdf4") as ds:
        assert ds.attrs["warmup_steady"] == 0
        assert ds.attrs["warmup_done_displacement"] == pytest.approx(1.0)
        assert ds.attrs["warmup_steps"] == 200 and ds.sizes["step"] == 300
        assert ds.sizes["sample"] == 2
        # the first sample is one sample interval after the warm-up's end
        assert float(ds["time"][0]) == pytest.approx((200 + 50) * 5e-3)
    assert any("WARNING" in line and "steadiness" in line for line in lines)


def test_a_run_killed_in_its_warmup_resumes_to_the_same_file(packing, tmp_path):
    from wallfriction.simulate import run_case

    spec = _spec(steady_velocity_tol=1e-12, steady_top_tol=1e-12)
    quiet = lambda *_: None  # noqa: E731
    ref = run_case(spec, packing, tmp_path / "ref.nc", log=quiet)
    ckpt = tmp_path / "case.npz"
    # killed in the third warm-up window: the test's sums and previous window must survive
    assert run_case(spec, packing, tmp_path / "out.nc", checkpoint=ckpt, log=quiet,
                    stop_after_steps=130) is None
    out = run_case(spec, packing, tmp_path / "out.nc", checkpoint=ckpt, log=quiet)
    with xr.open_dataset(ref, engine="netcdf4") as a, xr.open_dataset(out, engine="netcdf4") as b:
        for name in a.variables:
            x, y = a[name].values, b[name].values
            assert np.array_equal(x, y, equal_nan=x.dtype.kind == "f"), name
        for key in ("warmup_steps", "warmup_steady", "warmup_last_velocity_change"):
            assert a.attrs[key] == b.attrs[key] or (np.isnan(a.attrs[key]) and np.isnan(b.attrs[key]))
        # the window log survives the kill: the resumed file has every window's test
        for key in ("warmup_window_velocity_change", "warmup_window_top_change"):
            assert np.array_equal(a.attrs[key], b.attrs[key], equal_nan=True), key


def test_a_run_restarted_from_its_final_state_goes_on_from_where_it_ended(packing, tmp_path):
    """The final state is a packing: grains, velocities and walls where the run left them."""
    from wallfriction.io.packing import read_packing
    from wallfriction.simulate import build_case, run_case

    spec = _spec(steady_window=0.0, warmup_displacement=0.25, production_displacement=0.25)
    run_case(spec, packing, tmp_path / "a.nc", log=lambda *_: None, final_state=tmp_path / "end.nc")
    state = read_packing(tmp_path / "end.nc")
    direct = build_case(spec, packing)
    for _ in range(sum(spec.steps()[:2])):
        direct.step(spec.dt)
    again = build_case(spec, state)
    np.testing.assert_array_equal(again.x, direct.x % np.array([20.0, np.inf, np.inf]))
    np.testing.assert_array_equal(again.v, direct.v)
    # the walls' spheres moved with the walls: the same heights, the top wall's sunk or risen
    top = np.asarray(packing["top_positions"])[:, 2] + direct.wall_disp[1, 2]
    np.testing.assert_allclose(np.asarray(state["top_positions"])[:, 2], top, rtol=0, atol=1e-12)
    bottom_x = (np.asarray(packing["bottom_positions"])[:, 0] + direct.wall_disp[0, 0]) % 20.0
    np.testing.assert_allclose(np.asarray(state["bottom_positions"])[:, 0], bottom_x, atol=1e-9)


def test_a_checkpoints_state_is_the_state_of_the_run_at_that_step(packing, tmp_path):
    """state_from_checkpoint: a study starts from a running case's state without rerunning it.
    The state is that of the run at its checkpoint's step (bit for bit), the file says whether
    the warm-up had met its test, and a checkpoint of other settings is refused."""
    from wallfriction.io.packing import read_packing
    from wallfriction.settings import spec_digest
    from wallfriction.simulate import build_case, run_case, state_from_checkpoint

    spec = _spec(steady_velocity_tol=1e9, steady_top_tol=1e9)  # steady after 100 steps (0.5 d)
    quiet = lambda *_: None  # noqa: E731
    ckpt = tmp_path / "case.npz"
    assert run_case(spec, packing, tmp_path / "out.nc", checkpoint=ckpt, log=quiet,
                    stop_after_steps=130) is None
    out = state_from_checkpoint(ckpt, packing, tmp_path / "state.nc", log=quiet)
    direct = build_case(spec, packing)
    for _ in range(130):
        direct.step(spec.dt)
    state = read_packing(out)
    np.testing.assert_array_equal(build_case(spec, state).x, direct.x % np.array([20.0, np.inf, np.inf]))
    np.testing.assert_array_equal(state["velocities"], direct.v)
    with xr.open_dataset(out, engine="netcdf4") as ds:
        assert ds.attrs["warmup_steady"] == 1 and ds.attrs["steps_done"] == 130
        assert ds.attrs["displacement"] == pytest.approx(130 * 5e-3)
    assert ckpt.exists()  # the run's own checkpoint is left as it was
    with pytest.raises(ValueError, match="other settings"):
        state_from_checkpoint(ckpt, packing, tmp_path / "x.nc", log=quiet,
                              spec={**spec.__dict__, "tol": 1e-4})
    # a checkpoint written before checkpoints held their spec, by a version without one of
    # today's options: its digest is that of the spec as the run was given it
    with np.load(ckpt) as d:  # (nor the warm-up's window log)
        arrays = {k: d[k] for k in d.files if k not in ("spec", "steady_window_log")}
    given = {k: v for k, v in spec.__dict__.items() if k != "active_scale"}
    arrays["digest"] = np.array(spec_digest(given))
    old = tmp_path / "old.npz"
    np.savez(old, **arrays)
    with pytest.raises(ValueError, match="does not hold"):
        state_from_checkpoint(old, packing, tmp_path / "y.nc", log=quiet)
    state_from_checkpoint(old, packing, tmp_path / "y.nc", spec=given, log=quiet)
    np.testing.assert_array_equal(read_packing(tmp_path / "y.nc")["positions"], state["positions"])


def test_a_checkpoint_of_a_version_without_a_new_option_resumes_at_its_default(packing, tmp_path):
    """A checkpoint written by a version that lacked an option (here both projection ones,
    added 2026-12-22) is this case's when the option is at its default, which keeps the old
    behaviour: run_case resumes it to the state of an unbroken run. Set to anything else, the
    same checkpoint is of other settings, and the run starts afresh."""
    from wallfriction.settings import spec_digest
    from wallfriction.simulate import build_case, run_case

    spec = _spec(steady_velocity_tol=1e9, steady_top_tol=1e9)
    quiet = lambda *_: None  # noqa: E731
    ckpt = tmp_path / "case.npz"
    assert run_case(spec, packing, tmp_path / "out.nc", checkpoint=ckpt, log=quiet,
                    stop_after_steps=60) is None
    older = {k: v for k, v in spec.__dict__.items() if not k.startswith("projection_")}
    with np.load(ckpt) as d:
        arrays = {**{k: d[k] for k in d.files}, "spec": np.array(json.dumps(older)),
                  "digest": np.array(spec_digest(older))}
    for name, case in (("same", spec), ("set", _spec(steady_velocity_tol=1e9, steady_top_tol=1e9,
                                                      projection_slop=1e-4))):
        np.savez(tmp_path / f"{name}.npz", **arrays)
        lines = []
        run_case(case, packing, tmp_path / f"{name}.nc", checkpoint=tmp_path / f"{name}.npz",
                 log=lines.append, stop_after_steps=10)
        resumed = any("resumed from" in line for line in lines)
        assert resumed == (name == "same"), lines
        assert any("other settings" in line for line in lines) == (name == "set"), lines
    with np.load(tmp_path / "same.npz") as d:
        x = d["state_x"]
    direct = build_case(spec, packing)
    for _ in range(70):
        direct.step(spec.dt)
    np.testing.assert_array_equal(x, direct.x)


@pytest.fixture(scope="module")
def trend_run(packing, tmp_path_factory):
    """A run with the warm-up's trend test (window tolerances no flow can miss, so what ends the
    warm-up is the trend test or the 1 d cap), then 1 d of production in 8 samples."""
    from wallfriction.simulate import run_case

    spec = _spec(steady_velocity_tol=1e9, steady_top_tol=1e9, steady_trend_windows=2,
                 production_displacement=1.0, sample_displacement=0.125)
    out = run_case(spec, packing, tmp_path_factory.mktemp("trend") / "t.nc", log=lambda *_: None)
    with xr.open_dataset(out, engine="netcdf4") as ds:
        return ds.load()


def test_a_run_with_the_trend_test_records_it(trend_run):
    a = trend_run.attrs
    assert "trend over the last 2 windows" in a["warmup_test"]
    assert a["warmup_test"].endswith("at least 0.5 d, at most 1 d")  # 2 windows of 0.25 d
    assert a["warmup_last_trend_flagged"] >= 0
    # steady when the last test flagged nothing; else the cap (1 d) ended the warm-up
    assert a["warmup_steady"] == int(a["warmup_last_trend_flagged"] == 0)
    if a["warmup_steady"] == 0:
        assert a["warmup_done_displacement"] == pytest.approx(1.0)
    # every window's test is kept, the last row being the last test (netCDF gives a
    # one-element array back as a scalar)
    log = {k: np.atleast_1d(a[f"warmup_window_{k}"]) for k in
           ("end_displacement", "velocity_change", "top_change", "trend_flagged", "trend_relative")}
    assert all(len(v) == a["warmup_windows"] for v in log.values())
    np.testing.assert_allclose(log["end_displacement"], 0.25 * np.arange(1, a["warmup_windows"] + 1))
    assert log["end_displacement"][-1] == pytest.approx(a["warmup_done_displacement"])
    assert np.isnan(log["velocity_change"][0])  # the first window has none to compare with
    assert log["velocity_change"][-1] == a["warmup_last_velocity_change"]
    assert log["top_change"][-1] == a["warmup_last_top_change"]
    assert log["trend_flagged"][-1] == a["warmup_last_trend_flagged"]
    assert log["trend_flagged"][0] == -1  # K = 2: no trend test after one window


def test_production_trend_of_a_real_run_matches_a_naive_fit(trend_run):
    """vx_trend through the real sampling code: a run of the small cell (8 samples), reduced in
    4 blocks, against an obvious recomputation from the
    raw records (each block's mean v_x of the grains touching a sidewall, by slice, and
    scipy's linregress)."""
    from scipy.stats import linregress

    from wallfriction.reduce.profiles import reduce_case
    from wallfriction.reduce.slabs import slice_edges

    ds = trend_run
    out = reduce_case(ds, n_blocks=4)
    edges = slice_edges(float(ds["position"][:, :, 2].max()) + 1.0, 2.0)
    S = ds.sizes["sample"]
    assert S == 8
    which = np.repeat(np.arange(S), ds["side_count"].values)
    sums = np.zeros((4, len(edges) - 1))
    counts = np.zeros_like(sums)
    for s in range(S):
        for g in np.unique(ds["side_grain"].values[which == s]):
            k = np.searchsorted(edges, float(ds["position"][s, g, 2]), side="right") - 1
            sums[s // 2, k] += float(ds["velocity"][s, g, 0])
            counts[s // 2, k] += 1
    t = np.array([0.5, 2.5, 4.5, 6.5])  # the blocks' mean sample index
    checked = 0
    for k in range(len(edges) - 1):
        if (counts[:, k] > 0).all():
            fit = linregress(t, sums[:, k] / counts[:, k])
            assert out["vx_trend"].values[k] == pytest.approx(fit.slope * S, rel=1e-9, abs=1e-12)
            assert out["vx_trend_err"].values[k] == pytest.approx(fit.stderr * S, rel=1e-9, abs=1e-12)
            checked += 1
    assert checked >= 2


def test_the_block_history_holds_each_blocks_mean_of_the_flow_fed_to_it():
    """block_history (what warmup-progress prints): a creep speeding up from 0.01 to 0.05 V over
    two windows, then held, over a 0.3 V band below 4 d. Each 10-look block of a window holds
    the mean of its looks' levels: level(k) = start + (end - start) k / 50 for looks k = 10 b
    ... 10 b + 9, so start + (end - start) (10 b + 4.5) / 50. Noise: a 2 d slice gets about 40
    looks of 0.001 V scatter per block, 1.6e-4 V; 1e-3 V is six of those."""
    rng = np.random.default_rng(8)
    test = SteadinessTest(V=2.0, z_max=20.0, velocity_tol=0.03, top_tol=0.05, trend_windows=3,
                          window_steps=50)
    assert len(SteadinessTest(V=1.0, z_max=20.0, velocity_tol=0.03, top_tol=0.05)
               .block_history()["block_end"]) == 0  # no trend test, no blocks
    levels = [(0.01, 0.03), (0.03, 0.05), (0.05, 0.05)]
    for i, (a, b) in enumerate(levels):
        _creep_window(test, rng, a, b)
        hist = test.block_history()
        # the blocks of the windows closed so far (none from before the first), oldest first
        np.testing.assert_allclose(hist["block_end"], np.arange(1, 5 * (i + 1) + 1) / 5)
    expected = np.array([a + (b - a) * (10 * k + 4.5) / 50 for a, b in levels for k in range(5)])
    vx = hist["vx"] * 2.0  # in units of V = 2
    np.testing.assert_allclose(hist["z"], np.arange(1.0, 20.0, 2.0))
    for k in range(2, 10):  # the creep's slices
        np.testing.assert_allclose(vx[:, k], expected, atol=1e-3)
    np.testing.assert_allclose(vx[:, :2], 0.3, atol=1e-3)  # the band
    assert np.all(np.diff(vx[:10, 5]) > 0)  # it sped up block by block, then held


def test_warmup_progress_reads_a_running_cases_checkpoint(packing, tmp_path, capsys):
    """`warmup-progress` on the checkpoint of a real run stopped in its third warm-up window
    (K = 2 windows of 0.25 d, 50 steps, 5 blocks each): where the run is, one row per closed
    window, and the block table the trend test fitted, at the heights asked for. A checkpoint of
    a version before the window log shows its last window only."""
    from wallfriction.cli import main
    from wallfriction.simulate import run_case, warmup_progress

    spec = _spec(steady_velocity_tol=1e-12, steady_top_tol=1e-12, steady_trend_windows=2)
    ckpt = tmp_path / "case.npz"
    assert run_case(spec, packing, tmp_path / "out.nc", checkpoint=ckpt, log=lambda *_: None,
                    stop_after_steps=130) is None
    assert main(["warmup-progress", str(ckpt), "--heights", "3,7"]) == 0
    text = capsys.readouterr().out.splitlines()
    assert text[0].startswith(f"{spec.case}: 0.65 d of bottom-wall travel (step 130), warming up: "
                              "2 windows of 0.25 d closed")
    windows = [r.split() for r in text[2:4]]
    assert [w[:2] for w in windows] == [["1", "0.25"], ["2", "0.5"]]
    assert windows[0][2:] == ["nan", "nan", "not", "enough", "windows"]  # nothing to compare yet
    with np.load(ckpt) as d:
        log = d["steady_window_log"]
    assert windows[1][2:4] == [f"{log[1, 0]:.3g}", f"{log[1, 1]:.3g}"]  # printed with 3 digits
    assert windows[1][4] == f"{int(log[1, 2])},"
    table = text[text.index(next(r for r in text if r.startswith(" end d"))) + 1:]
    assert len(table) == 10  # two windows of five blocks
    with np.load(ckpt) as d:
        hv, hn = d["steady_hist_v"], d["steady_hist_n"]
    cols = [1, 3]  # the slices of 3 and 7 d
    with np.errstate(invalid="ignore", divide="ignore"):
        want = np.where(hn >= 4, hv / hn, np.nan)[:, cols] / spec.V
    got = np.array([[float(x) for x in row.split()[1:]] for row in table])
    np.testing.assert_allclose([float(r.split()[0]) for r in table], 0.05 * np.arange(1, 11))
    np.testing.assert_allclose(got, want, atol=5e-5)  # printed with 4 decimals
    with np.load(ckpt) as d:
        old = {k: d[k] for k in d.files if k != "steady_window_log"}
    np.savez(tmp_path / "old.npz", **old)
    text = warmup_progress(tmp_path / "old.npz").splitlines()
    assert text[2] == "(earlier windows: in the run's log)" and text[3].split()[:2] == ["2", "0.5"]
    # that checkpoint resumed by this version: its later windows are logged, the earlier ones not
    assert run_case(spec, packing, tmp_path / "out.nc", checkpoint=tmp_path / "old.npz",
                    log=lambda *_: None, stop_after_steps=50) is None
    text = warmup_progress(tmp_path / "old.npz").splitlines()
    assert "3 windows of 0.25 d closed" in text[0]
    assert text[2] == "(windows 1-2: not recorded, by a version before the window log; in the run's log)"
    with np.load(tmp_path / "old.npz") as d:
        log = d["steady_window_log"]
    assert np.isnan(log[:2]).all() and np.isfinite(log[2, :3]).all()
    assert text[3].split()[:4] == ["3", "0.75", f"{log[2, 0]:.3g}", f"{log[2, 1]:.3g}"]


def test_each_windows_profile_is_the_mean_and_mean_square_of_what_it_was_fed():
    """window_profiles against a naive per-slice mean of the looks fed to each window, and a
    resume from the arrays (a checkpoint) goes on with the same profiles; a checkpoint of a
    version before the profiles gives NaN for its closed windows and for the open window's
    v_x^2, whose sums began at the resume."""
    rng = np.random.default_rng(11)
    kw = dict(V=2.0, z_max=20.0, velocity_tol=0.03, top_tol=0.05, min_samples=20)
    a = SteadinessTest(**kw)
    fed = []
    for w in range(3):
        z = rng.uniform(0.0, 20.0, (50, 40))
        v = 0.1 * w + z / 10.0 + rng.standard_normal((50, 40))
        z[:, :3] = 19.9  # the top slice: 150 looks, and the slice below it fewer than 20
        z[:, 3] = rng.choice([17.0, 19.9], 50, p=[0.2, 0.8])
        for k in range(50):
            a.add_sample(z[k], v[k])
            a.add_step(0.0)
        a.end_window()
        fed.append((z.ravel(), v.ravel()))
    assert a.window_profiles.shape == (3, 3, 10)
    for w, (z, v) in enumerate(fed):
        k = np.minimum((z / 2.0).astype(int), 9)
        for s in range(10):
            got = a.window_profiles[w, :, s]
            n = (k == s).sum()
            assert got[2] == n
            if n >= 20:
                np.testing.assert_allclose(got[:2], [v[k == s].mean(), (v[k == s] ** 2).mean()], rtol=1e-12)
            else:
                assert np.isnan(got[:2]).all()
    b = SteadinessTest(**kw)
    b.load_arrays(a.to_arrays())
    old = SteadinessTest(**kw)
    old.load_arrays({k: v for k, v in a.to_arrays().items() if k not in ("steady_window_profiles",
                                                                          "steady_acc_v2")})
    z, v = rng.uniform(0.0, 20.0, (50, 40)), rng.standard_normal((50, 40))
    for t in (a, b, old):
        for k in range(50):
            t.add_sample(z[k], v[k])
            t.add_step(0.0)
        t.end_window()
    np.testing.assert_array_equal(a.window_profiles, b.window_profiles)
    assert np.isnan(old.window_profiles[:3]).all()
    np.testing.assert_array_equal(old.window_profiles[3, 0], a.window_profiles[3, 0])
    assert np.isnan(old.window_profiles[3, 1]).all()


def test_a_warm_up_records_the_profiles_its_window_test_compared(trend_run):
    """End to end through simulate's sampling: the raw records hold one profile per warm-up
    window, and the largest change between consecutive recorded profiles over the slices both
    saw is the window test's own logged change (the same sums, so to rounding)."""
    from wallfriction.studies.walls import approach

    ds = trend_run
    vx = ds["warmup_profile_vx"].values
    windows = int(ds.attrs["warmup_windows"])
    assert vx.shape[0] == windows >= 2
    assert ds["warmup_profile_looks"].values.sum(1).min() > 0
    np.testing.assert_allclose(ds["warmup_window_end"].values, 0.25 * np.arange(1, windows + 1))
    logged = np.atleast_1d(ds.attrs["warmup_window_velocity_change"])
    for k in range(1, windows):
        both = np.isfinite(vx[k]) & np.isfinite(vx[k - 1])
        assert both.any()
        change = np.abs(vx[k][both] - vx[k - 1][both]).max() / float(ds["V"])
        assert change == pytest.approx(logged[k], rel=1e-9, abs=1e-15)
    tx = ds["warmup_profile_vx2"].values - vx ** 2
    assert np.nanmin(tx) >= -1e-12
    rows = approach(ds, 0.25)
    assert [r["source"] for r in rows[:windows]] == ["warm-up"] * windows
    assert [r["d_end"] for r in rows[:windows]] == pytest.approx(0.25 * np.arange(1, windows + 1))
    first = np.flatnonzero(np.isfinite(vx[0]))[0]
    assert rows[0]["floor"] == pytest.approx(vx[0, first] / float(ds["V"]))
    assert rows[0]["floor_sqrt_tx"] == pytest.approx(np.sqrt(max(tx[0, first], 0.0)) / float(ds["V"]))


def test_the_approach_reads_a_running_cases_checkpoint(packing, tmp_path):
    """A real run stopped in its warm-up: its checkpoint gives one approach row per closed
    window, the same as the finished run's records give for those windows."""
    from wallfriction.io.packing import write_packing
    from wallfriction.simulate import run_case
    from wallfriction.studies.walls import approach, open_run

    spec = _spec(steady_velocity_tol=1e-12, steady_top_tol=1e-12)
    write_packing(packing, tmp_path / "packing.nc")
    ckpt = tmp_path / "case.npz"
    assert run_case(spec, packing, tmp_path / "out.nc", checkpoint=ckpt, log=lambda *_: None,
                    stop_after_steps=130) is None
    running = approach(open_run(ckpt, tmp_path / "packing.nc"), 0.25)
    assert [r["d_end"] for r in running] == pytest.approx([0.25, 0.5])
    out = run_case(spec, packing, tmp_path / "out.nc", checkpoint=ckpt, log=lambda *_: None)
    done = approach(out, 0.25)
    for a, b in zip(running, done[:2], strict=True):
        assert (a["source"], a["regime"]) == (b["source"], b["regime"]) == ("warm-up", b["regime"])
        for key in ("d_end", "plug", "floor", "floor_sqrt_tx"):
            assert a[key] == pytest.approx(b[key], rel=1e-12, nan_ok=True)


def test_a_checkpoint_without_part_commits_names_its_earlier_parts_unknown():
    """Records of a checkpoint written before the part commits (2026-12-24): its parts so far
    are "unknown", and a checkpoint that holds them gives them back in order."""
    from wallfriction.simulate import Records

    arrays = Records().to_arrays()
    arrays.update(cpu_seconds_before=np.array(5.0), wall_seconds_before=np.array(6.0),
                  parts_before=np.array(2))
    assert Records.from_arrays(arrays).part_commits_before == ["unknown", "unknown"]
    arrays.update(parts_before=np.array(3), part_commits=np.array(["abc", "def"]))
    assert Records.from_arrays(arrays).part_commits_before == ["unknown", "abc", "def"]
