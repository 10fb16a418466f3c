"""The numerical studies: run time against error, and the stability map."""

import math
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from wallfriction import workflow as wf
from wallfriction.studies import plan

ROOT = Path(__file__).resolve().parents[1]


def _config():
    """config.yaml with studies.yaml merged in (the config rules/studies.smk sees)."""
    return wf.load_config([ROOT / "config.yaml", ROOT / "studies.yaml"])


def test_accuracy_runs_change_one_factor_each():
    cfg = _config()
    runs = plan.accuracy_runs(cfg)
    acc = cfg["accuracy"]
    n_var = sum(len(v) for v in acc["vary"].values())
    assert len(runs) == len(acc["cases"]) * (3 + n_var)
    default = runs["V1_M0.2_mu0.3/default"]["spec"]
    assert default["tol"] == cfg["solver"]["tol"]
    assert default["displacement_per_step"] == cfg["simulate"]["displacement_per_step"]
    ignore = {"case", "dt_max"}
    for key, r in runs.items():
        differ = {k for k in default if default[k] != r["spec"][k]} - ignore
        if r["case"] != "V1_M0.2_mu0.3":
            continue
        if r["factor"] in ("reference", "noise"):
            assert differ <= set(acc["reference"]), key
            assert r["spec"]["tol"] == acc["reference"]["tol"]
        elif r["factor"] == "default":
            assert not differ
        else:
            assert differ == {r["factor"]}, key
            assert key.split("/")[1] == plan.ACCURACY_FACTORS[r["factor"]] + wf.fmt(r["value"])
        # dt = displacement per step / V, never capped below it
        assert r["spec"]["dt_max"] >= r["spec"]["displacement_per_step"] / r["spec"]["V"]
    assert runs["V1_M0.2_mu0.3/reference_seed2"]["packing"].endswith(f"N{acc['n_grains']}_seed2.nc")


def test_stability_points_and_time_steps():
    cfg = _config()
    pts = plan.stability_points(cfg)
    st = cfg["stability"]
    n_vary = sum(len(v) for v in st["vary"].values())
    assert len(pts) == 1 + n_vary + len(st["vary"]["displacement_per_step"]) * len(st["cross_M"])
    slow = [p for p, s in pts.items() if s["changed"] == "V" and s["V"] == 0.01][0]
    assert plan.stability_spec(cfg, slow)["spec"]["dt_max"] == cfg["simulate"]["dt_max"]
    big = [p for p, s in pts.items() if s["changed"] == "displacement_per_step"
           and s["displacement_per_step"] == 0.1][0]
    assert plan.stability_spec(cfg, big)["spec"]["dt_max"] == pytest.approx(0.1)


def _profile(z, vx, Tx, mu_w, mu_xz):
    return xr.Dataset({"vx": ("z", vx), "Tx": ("z", Tx), "mu_w": ("z", mu_w), "mu_xz": ("z", mu_xz)},
                      coords={"z": z})


def _raw(cpu, steps, dt, V, sweeps):
    n = len(sweeps)
    return xr.Dataset({"V": V, "sweeps": ("step", sweeps), "converged": ("step", np.ones(n)),
                       "residual": ("step", np.full(n, 1e-4)), "max_overlap": ("step", np.full(n, 1e-3)),
                       "top_z": ("step", np.linspace(0, -0.1, n))},
                      attrs={"cpu_seconds": cpu, "steps_timed": steps, "dt": dt})


def test_accuracy_errors_noise_floor_and_choice(tmp_path):
    """Profiles made with known offsets: the measured errors are those offsets."""
    from wallfriction.studies import accuracy

    z = np.arange(0.5, 6.0, 1.0)
    ref = dict(vx=np.linspace(1.0, 0.1, 6), Tx=np.full(6, 0.04), mu_w=np.full(6, 0.15), mu_xz=np.full(6, 0.3))
    V, mu_pw = 1.0, 0.3
    offsets = {"reference": 0.0, "reference_seed2": 0.02, "default": 0.01, "dps0.01": 0.05, "tol0.001": 0.015}
    costs = {"reference": 100.0, "reference_seed2": 100.0, "default": 10.0, "dps0.01": 2.0, "tol0.001": 4.0}
    factors = {"reference": "reference", "reference_seed2": "noise", "default": "default",
               "dps0.01": "displacement_per_step", "tol0.001": "tol"}
    runs, raw, prof = {}, {}, {}
    for variant, off in offsets.items():
        key = f"V1_M0.2_mu0.3/{variant}"
        spec = {"V": V, "mu_pw": mu_pw, "displacement_per_step": 2e-3, "tol": 1.666e-4, "max_sweeps": 1000,
                "production_displacement": 4.0}
        runs[key] = {"case": "V1_M0.2_mu0.3", "variant": variant, "factor": factors[variant], "value": None,
                     "seed": 1, "spec": spec}
        # v_x / V and mu_xz shifted by off; sqrt(T_x) / V by off; mu_w / mu_pw by off
        p = _profile(z, ref["vx"] + off * V, (np.sqrt(ref["Tx"]) + off * V) ** 2, ref["mu_w"] + off * mu_pw,
                     ref["mu_xz"] + off)
        prof[key] = tmp_path / f"{variant}_p.nc"
        raw[key] = tmp_path / f"{variant}_r.nc"
        p.to_netcdf(prof[key])
        _raw(costs[variant], 500, 2e-3, V, np.full(500, 100.0)).to_netcdf(raw[key])
    rows = {r["variant"]: r for r in accuracy.evaluate(runs, raw, prof)}
    for variant, off in offsets.items():
        for k in accuracy.OBSERVABLES:
            assert rows[variant][f"err_{k}"] == pytest.approx(off, abs=1e-12)
            assert rows[variant][f"noise_seed_{k}"] == pytest.approx(0.02, abs=1e-12)
            assert rows[variant][f"noise_blocks_{k}"] == 0.0  # the synthetic profiles carry no errors
        # 500 steps of 2e-3 at V = 1: 1 d of displacement
        assert rows[variant]["cpu_s_per_d"] == pytest.approx(costs[variant])
    assert rows["dps0.01"]["within_noise"] is False and rows["tol0.001"]["within_noise"] is True
    best = accuracy.recommend(list(rows.values()))["V1_M0.2_mu0.3"]
    assert best["variant"] == "tol0.001"  # cheapest of those within the noise floor
    accuracy.pareto_plot(list(rows.values()), tmp_path / "pareto.pdf")
    assert (tmp_path / "pareto.png").stat().st_size > 1000


def test_stability_point_reports_a_breakdown(packing, monkeypatch):
    from wallfriction.engine import Simulation, SimulationError
    from wallfriction.studies.stability import run_point

    spec = {"case": "p", "V": 1.0, "M": 0.2, "mu_pw": 0.3, "displacement_per_step": 5e-3, "dt_max": 5e-3,
            "warmup_displacement": 0.0, "production_displacement": 0.25, "sample_displacement": 0.25}
    quiet = lambda *_: None  # noqa: E731
    ok = run_point(spec, packing, 0.0, log=quiet)
    assert not ok["broke"] and not ok["unstable"] and ok["steps_done"] == 50
    assert ok["power_dissipated_share"] > -0.01 and ok["top_wall_balance"] < 1e-9
    step = Simulation.step

    def failing(self, h, **kw):
        if self.steps_done == 20:
            raise SimulationError("non-finite velocities (injected)")
        return step(self, h, **kw)

    monkeypatch.setattr(Simulation, "step", failing)
    bad = run_point(spec, packing, 0.0, log=quiet)
    assert bad["broke"] and bad["unstable"] and bad["why"].startswith("NaN")
    assert bad["steps_done"] == 20 and math.isnan(bad["power_dissipated_share"])


def test_initial_overlap_is_measured(packing):
    from wallfriction.studies.stability import run_point

    spec = {"case": "p", "V": 1.0, "M": 0.2, "mu_pw": 0.3, "displacement_per_step": 5e-3, "dt_max": 5e-3,
            "warmup_displacement": 0.0, "production_displacement": 0.05, "sample_displacement": 0.05}
    out = run_point(spec, packing, 0.1, log=lambda *_: None)
    # grains grown by 0.1 d in diameter overlap their settled neighbours by up to about 0.1 d,
    # and the scheme never pushes an overlap back (no position correction)
    assert out["max_overlap"] > 0.05 and out["unstable"] and "overlap" in out["why"]


def test_expected_scatter_adds_block_errors_in_quadrature():
    from wallfriction.studies.accuracy import expected_scatter

    z = np.arange(4.0)
    a = xr.DataArray(np.full(4, 0.03), coords={"z": z}, dims="z")
    b = xr.DataArray([0.04, 0.04, 0.04, np.nan], coords={"z": z}, dims="z")
    assert expected_scatter(a, b) == pytest.approx(0.05)  # sqrt(0.03^2 + 0.04^2), nan slice left out


def test_overall_choice_is_the_closest_when_none_is_within():
    from wallfriction.studies.accuracy import recommend_overall

    def row(case, variant, worst, cost):
        return {"case": case, "variant": variant, "factor": "tol", "worst_error_over_noise": worst,
                "cpu_s_per_d": cost}

    rows = [row("a", "default", 1.1, 8.0), row("b", "default", 0.6, 1.0),
            row("a", "tol0.001", 0.9, 4.0), row("b", "tol0.001", 1.4, 0.5)]
    best = recommend_overall(rows)
    assert best["variant"] == "default" and best["within_noise"] is False
    rows[0]["worst_error_over_noise"] = 0.9
    best = recommend_overall(rows)
    assert best["variant"] == "default" and best["within_noise"] is True


def test_the_schema_lets_the_accuracy_study_vary_exactly_its_factors():
    """The config schema names the factors the accuracy study can vary (the paper pipeline does
    not import the study's plan to learn them): the same as plan.ACCURACY_FACTORS."""
    vary = plan.studies_schema()["properties"]["accuracy"]["properties"]["vary"]["properties"]
    assert set(vary) == set(plan.ACCURACY_FACTORS)
    assert all(v["type"] == "array" and v["items"] for v in vary.values())
