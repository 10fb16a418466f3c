"""The workflow: case ids, config validation, the DAG of the full config, resume after a kill,
and the reduced config end to end."""

import copy
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from wallfriction import archive as archive_io
from wallfriction import workflow as wf
from wallfriction.analysis import scaling_fit
from wallfriction.reduce.combine import combine
from wallfriction.settings import RUN_OPTIONS
from wallfriction.steadiness import RELEVANT_DRIFT
from wallfriction.studies import plan

ROOT = Path(__file__).resolve().parents[1]


def _config(path="config.yaml"):
    return yaml.safe_load((ROOT / path).read_text())


def test_case_ids_are_readable():
    assert wf.case_id(1.0, 0.2, 0.3) == "V1_M0.2_mu0.3"
    assert wf.case_id(0.1 + 0.2, 10, 0.05) == "V0.3_M10_mu0.05"  # never 0.30000000000000004
    assert len(wf.cases(_config())) == 16


@pytest.mark.parametrize("edit,message", [
    (lambda c: c["cases"][0].update(mu_pw=-0.1), r"cases\.0\.mu_pw"),
    (lambda c: c.update(colour="red"), "colour"),
    (lambda c: c["solver"].update(tol="1e-5"), r"solver\.tol: '1e-5' is not of type 'number'"),
    (lambda c: c["cases"].append(dict(c["cases"][0])), "configured twice"),
    # settings that cannot give a result (the examples)
    (lambda c: c["simulate"].update(displacement_per_step=10), r"displacement_per_step: 10 is greater"),
    (lambda c: c["simulate"].update(dt_max=10, displacement_per_step=0.1, sample_displacement=0.05),
     r"simulate\.sample_displacement: 0\.05 d is shorter than one step of case V0\.1_M0\.2_mu0\.05"),
    (lambda c: c["simulate"].update(production_displacement=10.0),
     r"simulate\.production_displacement: case V0\.1_M0\.2_mu0\.05 would have 5 samples, fewer than "
     r"reduce\.n_blocks = 10"),
    (lambda c: c["simulate"].update(on_failed_balance="ignore"), r"simulate\.on_failed_balance"),
    # errors that used to come only at run time, now at parse time with the key
    (lambda c: c["figures"].update(velocity_group={"V": 3, "M": 0.2}),
     r"figures\.velocity_group: V = 3, M = 0\.2 matches no configured case"),
    (lambda c: c["figures"]["pdf_cases"].append({"V": 1, "M": 5, "mu_pw": 0.1}),
     r"figures\.pdf_cases\.2: V1_M5_mu0\.1 is not a configured case"),
    # found by tests/test_fuzz.py: an empty list left figure 3 with nothing to show
    (lambda c: c["figures"].__setitem__("pdf_cases", []), r"figures\.pdf_cases: \[\] should be non-empty"),
    (lambda c: c.update(n_grains=1000), r"n_grains: 1000 grains make a bed of about 4\.4 d"),
    (lambda c: c["cases"].append({"V": 1.0000001, "M": 0.2, "mu_pw": 0.3}),
     r"cases\.16: case V1_M0\.2_mu0\.3 is configured twice: case ids keep 6 significant digits"),
    # a case's own settings are checked as the sections' are, and name the case
    (lambda c: c["cases"][5].update(settings={"warmup_length": 5.0}), r"cases\.5\.settings.*warmup_length"),
    (lambda c: c["cases"][5].update(settings={"tol": -1.0}), r"cases\.5\.settings\.tol"),
    (lambda c: c["cases"][11].update(settings={"production_displacement": 10.0}),
     r"cases\.11\.settings\.production_displacement: case V10_M0\.2_mu0\.3 would have 5 samples"),
    # found by the fuzz test: a step of 1e-308 d overflowed the step count (OverflowError)
    (lambda c: c["simulate"].update(dt_max=1e-308),
     r"simulate\.dt_max: case V0\.1_M0\.2_mu0\.05 would move the bottom wall by 1e-309 d per step"),
    (lambda c: c["simulate"].update(displacement_per_step=1e-308),
     r"simulate\.displacement_per_step: case V0\.1_M0\.2_mu0\.05 would move"),
    # a realisation repeats a configured case from another packing
    (lambda c: c["realisations"]["cases"].append({"V": 3, "M": 0.2, "mu_pw": 0.3}),
     r"realisations\.cases\.2: V3_M0\.2_mu0\.3 is not a configured case"),
    (lambda c: c["realisations"].update(seeds=[2, 1]), r"realisations\.seeds\.1: 1 is the config's own seed"),
    (lambda c: c["realisations"].update(seeds=[2, 2]), r"realisations\.seeds: \[2, 2\] has non-unique"),
])
def test_bad_configs_are_refused(edit, message):
    config = _config()
    edit(config)
    with pytest.raises(ValueError, match=message):
        wf.validate_config(config)


def _snakemake(*args, cwd=ROOT):
    return subprocess.run(["snakemake", *args], cwd=cwd, capture_output=True, text=True, timeout=600)


def _job_counts(stdout):
    counts = {}
    lines = stdout.splitlines()
    start = lines.index(next(line for line in lines if line.startswith("Job stats")))
    for line in lines[start + 3:]:
        parts = line.split()
        if len(parts) != 2 or not parts[1].isdigit():
            break
        counts[parts[0]] = int(parts[1])
    return counts


def test_full_config_dry_run_has_sixteen_simulations_and_reductions():
    res = _snakemake("-n", "--forceall")
    assert res.returncode == 0, res.stderr
    counts = _job_counts(res.stdout)
    # and the two second realisations: their packing (seed 2), runs, reductions and spread
    assert counts == {"compile_kernels": 1, "prepare": 2, "simulate": 18, "reduce": 18, "combine": 1,
                      "regimes": 1, "fit": 1, "spread": 1, "fig1": 1, "fig2": 1, "fig3": 1, "fig4": 1,
                      "fig5": 1, "all": 1, "total": 49}


# figure 2 draws the second realisation of its V~ = 10 band too, figure 5 both realisations
@pytest.mark.parametrize("target,simulations", [("fig1", 4), ("fig2", 5), ("fig3", 2), ("fig4", 16),
                                                ("fig5", 18)])
def test_single_figure_targets_build_only_their_cases(target, simulations):
    res = _snakemake(f"results/figures/{target}.pdf", "-n", "--forceall")
    assert res.returncode == 0, res.stderr
    assert _job_counts(res.stdout)["simulate"] == simulations


def test_figure_three_uses_the_two_pdf_cases():
    res = _snakemake("results/figures/fig3.pdf", "-n", "--forceall")
    assert "V1_M0.2_mu0.1" in res.stdout and "V1_M0.2_mu0.3" in res.stdout
    assert "V10_M0.2" not in res.stdout


def test_lint_is_clean():
    res = _snakemake("--lint")
    assert res.returncode == 0, res.stdout[-2000:]


def test_snakemake_refuses_a_bad_config(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("cases:\n  - {V: 1, M: 0.2, mu_pw: -0.3}\n")
    res = _snakemake("-n", "--configfile", str(bad))
    assert res.returncode != 0
    assert "cases.0.mu_pw" in res.stderr + res.stdout


def _spec(**kw):
    from wallfriction.simulate import CaseSpec

    base = dict(case="V1_M0.2_mu0.3", V=1.0, M=0.2, mu_pw=0.3, displacement_per_step=5e-3,
                dt_max=5e-3, warmup_displacement=0.5, production_displacement=1.0,
                sample_displacement=0.25)
    base.update(kw)
    return CaseSpec(**base)


def _compare(a, b):
    for name in a.variables:
        x, y = a[name].values, b[name].values
        assert np.array_equal(x, y, equal_nan=x.dtype.kind == "f"), name


def test_killed_and_resumed_run_equals_uninterrupted(packing, tmp_path):
    from wallfriction.simulate import run_case

    spec = _spec()
    quiet = lambda *_: None  # noqa: E731
    ref = run_case(spec, packing, tmp_path / "ref.nc", log=quiet)
    ckpt = tmp_path / "case.npz"
    # a run stopped after 130 steps (past warm-up, mid-production), as a kill would leave it
    assert run_case(spec, packing, tmp_path / "out.nc", checkpoint=ckpt, log=quiet,
                    stop_after_steps=130) is None
    assert ckpt.exists() and not (tmp_path / "out.nc").exists()
    out = run_case(spec, packing, tmp_path / "out.nc", checkpoint=ckpt, log=quiet)
    assert not ckpt.exists()
    with xr.open_dataset(ref, engine="netcdf4") as a, xr.open_dataset(out, engine="netcdf4") as b:
        assert a.sizes["sample"] == 4 and a.sizes["step"] == 300
        _compare(a, b)
        # the cost of the whole run is stated, both parts counted: this process timed only
        # the 170 steps after resuming, the total adds the 130 before the stop
        assert a.attrs["run_parts"] == 1 and b.attrs["run_parts"] == 2
        # and the code of each part, taken when that process began
        from wallfriction.io.provenance import source_commit
        assert b.attrs["run_part_commits"].split(", ") == [source_commit()] * 2
        assert a.attrs["run_part_commits"] == b.attrs["version_wallfriction_commit"] == source_commit()
        assert a.attrs["cpu_seconds_total"] == a.attrs["cpu_seconds"]
        assert b.attrs["steps_timed"] == 170
        assert b.attrs["cpu_seconds_total"] > b.attrs["cpu_seconds"] > 0
        assert b.attrs["wall_seconds_total"] > b.attrs["wall_seconds"] > 0


def test_unreadable_checkpoint_is_set_aside_and_the_case_restarts(packing, tmp_path):
    """A truncated or an empty checkpoint (a kill during a copy, a full disk): the run logs one
    line naming it, moves it aside as .corrupt, starts from the packing and ends with the same
    file as an uninterrupted run."""
    from wallfriction.simulate import run_case

    spec = _spec()
    ref = run_case(spec, packing, tmp_path / "ref.nc", log=lambda *_: None)
    ckpt = tmp_path / "case.npz"
    assert run_case(spec, packing, tmp_path / "x.nc", checkpoint=ckpt, log=lambda *_: None,
                    stop_after_steps=130) is None
    whole = ckpt.read_bytes()
    for damaged in (whole[: len(whole) // 2], b""):
        ckpt.write_bytes(damaged)
        lines = []
        out = run_case(spec, packing, tmp_path / "out.nc", checkpoint=ckpt, log=lines.append)
        bad = [line for line in lines if "cannot be read" in line]
        assert len(bad) == 1 and str(ckpt) in bad[0]
        assert (tmp_path / "case.npz.corrupt").read_bytes() == damaged and not ckpt.exists()
        with xr.open_dataset(ref, engine="netcdf4") as a, xr.open_dataset(out, engine="netcdf4") as b:
            _compare(a, b)
        out.unlink()


@pytest.mark.parametrize("policy", ["stop", "keep_going"])
def test_a_failed_balance_check_fails_the_job(packing, tmp_path, monkeypatch, policy):
    """A balance beyond its tolerance (here NaN, as a one-step run gave): by default the job
    fails naming the check, and no output appears (the records go to .failed_balance.nc);
    with on_failed_balance: keep_going the output is written with the failed value."""
    from wallfriction.analysis import balance
    from wallfriction.engine import SimulationError
    from wallfriction.simulate import run_case

    real = balance.check_balances

    def nan_power(*args, **kw):
        return [(n, float("nan"), t, False) if n == "power" else (n, v, t, ok)
                for n, v, t, ok in real(*args, **kw)]

    monkeypatch.setattr(balance, "check_balances", nan_power)
    out = tmp_path / "out.nc"
    if policy == "stop":
        with pytest.raises(SimulationError, match=r"a check failed: power = nan \(at least -0.01\)"):
            run_case(_spec(), packing, out, log=lambda *_: None)
        assert not out.exists() and (tmp_path / "out.failed_balance.nc").exists()
    else:
        run_case(_spec(), packing, out, log=lambda *_: None, on_failed_balance="keep_going")
        with xr.open_dataset(out, engine="netcdf4") as ds:
            assert np.isnan(ds.attrs["balance_power"])


@pytest.mark.parametrize("policy", ["stop", "keep_going"])
def test_steps_at_the_sweep_cap_are_reported_and_beyond_the_share_fail_the_job(packing, tmp_path, policy):
    """A solver held at 2 sweeps with a tolerance it cannot reach: every step ends at the cap.
    The log warns with the share and the worst residual; beyond max_nonconverged_share the job
    fails like a failed balance (it ran to rc 0 with 6.9 % of steps at the cap before)."""
    from wallfriction.engine import SimulationError
    from wallfriction.simulate import run_case

    spec, out, lines = _spec(max_sweeps=2, tol=1e-12), tmp_path / "out.nc", []
    if policy == "stop":
        with pytest.raises(SimulationError, match=r"100 % of the production's steps hit the sweep cap of 2"):
            run_case(spec, packing, out, log=lines.append)
        assert not out.exists() and (tmp_path / "out.failed_balance.nc").exists()
    else:
        run_case(spec, packing, out, log=lines.append, on_failed_balance="keep_going")
        with xr.open_dataset(out, engine="netcdf4") as ds:
            assert ds.attrs["solver_nonconverged_share"] == 1.0
    assert any("WARNING 100 % of the production's steps hit the sweep cap" in x for x in lines)


def test_the_share_at_the_cap_is_the_productions(short_run):
    from wallfriction.reduce.profiles import production_record

    with xr.open_dataset(short_run[1], engine="netcdf4") as ds:
        production = ds["converged"].values[production_record(ds.attrs):]
        assert ds.attrs["solver_nonconverged_share"] == pytest.approx(1.0 - production.mean(), abs=1e-15)


def _write_packing(packing, path):
    from wallfriction.io.packing import write_packing

    write_packing(packing, path)


def test_sigterm_stops_the_case_with_its_checkpoint_and_a_rerun_resumes(packing, tmp_path):
    """SIGTERM (SLURM's time limit) to `simulate` mid-run: it stops after the step it is in,
    writes its checkpoint, exits 143 (128 + 15) and leaves no output; the same command run
    again resumes and ends with the same file as an uninterrupted run."""
    import json
    import signal
    import sys

    from wallfriction.simulate import run_case

    spec = _spec(production_displacement=20.0, sample_displacement=1.0)
    _write_packing(packing, tmp_path / "packing.nc")
    cmd = [sys.executable, "-m", "wallfriction", "simulate", "--spec",
           json.dumps({**spec.__dict__, "progress_seconds": 0.2}), "--packing", str(tmp_path / "packing.nc"),
           "--checkpoint", str(tmp_path / "case.npz"), "-o", str(tmp_path / "out.nc")]
    proc = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True)
    for line in proc.stderr:  # wait until it is stepping
        if "displacement" in line:
            break
    proc.send_signal(signal.SIGTERM)
    rest = proc.stderr.read()
    assert proc.wait(timeout=120) == 128 + signal.SIGTERM, rest
    assert "stopped" in rest and (tmp_path / "case.npz").exists() and not (tmp_path / "out.nc").exists()
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert "resumed from" in done.stderr and not (tmp_path / "case.npz").exists()
    ref = run_case(spec, packing, tmp_path / "ref.nc", log=lambda *_: None)
    out = tmp_path / "out.nc"
    with xr.open_dataset(ref, engine="netcdf4") as a, xr.open_dataset(out, engine="netcdf4") as b:
        _compare(a, b)


@pytest.mark.slow
def test_prepare_stopped_by_sigterm_resumes_to_the_same_packing(tmp_path):
    """`prepare` stopped by SIGTERM in its rest stage exits 143 with its checkpoint; run again,
    it resumes from the last window and writes the packing an uninterrupted run gives."""
    import json
    import signal
    import sys

    from wallfriction.scenes.shear_cell import prepare_packing

    spec = dict(n=200, seed=2, settle_time=1.0, fine_steps=10, fine_dt=2e-3, rest_max_time=4.0,
                rest_sink_rate=1e-9, lx=6.0, ly=6.0)  # a criterion it cannot meet: all 4 windows
    cmd = [sys.executable, "-m", "wallfriction", "prepare", "--spec", json.dumps(spec),
           "--checkpoint", str(tmp_path / "prep.npz"), "-o", str(tmp_path / "packing.nc")]
    proc = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True)
    for line in proc.stderr:
        if "at rest? t = 1" in line:  # one window done and checkpointed
            break
    proc.send_signal(signal.SIGTERM)
    rest = proc.stderr.read()
    assert proc.wait(timeout=120) == 128 + signal.SIGTERM, rest
    assert (tmp_path / "prep.npz").exists() and not (tmp_path / "packing.nc").exists()
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert "resumed from" in done.stderr and not (tmp_path / "prep.npz").exists()
    n, seed = spec.pop("n"), spec.pop("seed")
    ref = prepare_packing(n, seed, **spec)
    with xr.open_dataset(tmp_path / "packing.nc", engine="netcdf4") as got:
        for k in ("positions", "velocities", "angular_velocities", "top_positions", "rest_time"):
            assert np.array_equal(got[k].values, ref[k]), k


def test_unstable_run_leaves_a_diagnostic_and_no_output(packing, tmp_path, monkeypatch):
    from wallfriction.engine import Simulation, SimulationError
    from wallfriction.simulate import run_case

    step = Simulation.step

    def failing(self, h, **kw):
        if self.steps_done == 40:
            raise SimulationError("non-finite velocities (injected)")
        return step(self, h, **kw)

    monkeypatch.setattr(Simulation, "step", failing)
    with pytest.raises(SimulationError, match="injected.*failed.npz"):
        run_case(_spec(), packing, tmp_path / "out.nc", log=lambda *_: None)
    assert not (tmp_path / "out.nc").exists()
    with np.load(tmp_path / "out.failed.npz") as d:
        assert "injected" in str(d["error"]) and len(d["step_sweeps"]) == 40


def test_records_are_complete_and_consistent(packing, tmp_path):
    from wallfriction.simulate import run_case

    path = run_case(_spec(), packing, tmp_path / "r.nc", log=lambda *_: None)
    with xr.open_dataset(path, engine="netcdf4") as ds:
        assert int(ds["side_count"].sum()) == ds.sizes["side_contact"]
        # forces on the sidewalls push outwards, exactly: normal impulses are >= 0 and the
        # planes' normals are +-y, so F_y <= 0 on the wall at y = 0 and >= 0 at y = l_y
        fy, wall = ds["side_force"].values[:, 1], ds["side_wall"].values
        assert np.all(fy[wall == 0] <= 0.0) and np.all(fy[wall == 1] >= 0.0)
        assert ds["position"].dtype == np.float32 and "case_spec" in ds.attrs
        assert "drift_top_height" in ds.attrs
        # internal impulses cancel and the top wall follows its own impulses: both balances
        # close to round-off; the contacts may only dissipate the bottom wall's power
        assert ds.attrs["balance_momentum_x"] < 1e-9
        assert ds.attrs["balance_top_wall_z"] < 1e-9
        assert ds.attrs["balance_power"] > -0.01
        assert "_FillValue" not in ds["time"].encoding  # CF: no fill value on coordinates


CI_CONFIG = str(ROOT / "tests/config/ci.yaml")


@pytest.fixture(scope="module")
def reduced_run(tmp_path_factory):
    """The reduced config's whole workflow, in its own results tree (snakemake -d, no copy of
    the workflow); WALLFRICTION_E2E_DIR names a lasting one (.ci/run builds the studies and the
    report on it instead of running the workflow twice)."""
    if os.environ.get("WALLFRICTION_E2E_DIR"):
        tree = Path(os.environ["WALLFRICTION_E2E_DIR"]).resolve()
        tree.mkdir(parents=True, exist_ok=True)
    else:
        tree = tmp_path_factory.mktemp("e2e")
    res = _snakemake("-d", str(tree), "-j2", "--configfile", CI_CONFIG)
    assert res.returncode == 0, res.stderr[-3000:]
    _E2E_CONSOLE["stderr"] = res.stderr
    return tree


_E2E_CONSOLE = {}  # what the reduced run printed


@pytest.mark.slow
def test_the_stored_overlap_strain_of_each_profile_is_its_runs_last_sample_by_brute_force(reduced_run):
    """End to end: each profile's ``stored_overlap_strain`` (reduce's run_attrs) is the strain
    the overlaps of its raw file's last sample store over the grains' span, recomputed over
    every pair (tests/naive.py); and the reduced runs, short as they are, store some."""
    import naive
    from wallfriction.io.packing import box_of

    for raw in sorted((reduced_run / "results/raw").glob("*.nc")):
        with xr.open_dataset(raw, engine="netcdf4") as ds:
            pos = ds["position"][-1].values.astype(float)
            rad = ds["radius"].values.astype(float)
            lx, ly = box_of(ds.attrs)
        with xr.open_dataset(reduced_run / "results/profiles" / raw.name) as prof:
            got = float(prof.attrs["stored_overlap_strain"])
        want = naive.stored_strain(pos, rad, lx, lx * ly * (pos[:, 2].max() - pos[:, 2].min()))
        assert want > 0, raw.stem
        assert got == pytest.approx(want, rel=1e-9), raw.stem  # the same sums in another order


@pytest.mark.slow
def test_what_the_runs_checks_flag_reaches_the_console_the_table_and_the_figures(reduced_run):
    """A warning in a job's log is seen by nobody: each case's flagged checks (an unsteady
    warm-up here: the reduced cases' 4 d cap) appear at the end of the Snakemake run, in the
    regimes table and in the figures' metadata, read from the real run's records."""
    import csv

    from wallfriction.analysis.run_health import profile_warnings_of

    flagged = {}
    for raw in sorted((reduced_run / "results/raw").glob("*.nc")):
        with xr.open_dataset(raw, engine="netcdf4") as ds:
            unsteady = ds.attrs["warmup_steady"] == 0
        lines = profile_warnings_of(reduced_run / "results/profiles" / raw.name)
        assert any("warm-up ended at its cap" in x for x in lines) == unsteady, raw.stem
        if lines:
            flagged[raw.stem] = "; ".join(lines)
    assert flagged, "the reduced config's warm-ups end at their cap: something must be flagged"
    console = _E2E_CONSOLE.get("stderr", "")
    if "Nothing to be done" in console:  # a lasting tree already complete: no run ended here
        console = ""
    if console:
        assert f"WARNING: {len(flagged)} of 3 case(s) need a look" in console  # a realisation too
        assert "figures in " + str((reduced_run / "results/figures").resolve()) in console
    for case, text in flagged.items():
        assert not console or f"{case}: {text}" in console
    with open(reduced_run / "results/regimes.csv") as f:
        rows = {r["case"]: r["run_warnings"] for r in csv.DictReader(x for x in f if not x.startswith("#"))}
    assert rows == {c: flagged.get(c, "") for c in rows}
    # the PDF's Info strings escape their parentheses
    subject = (reduced_run / "results/figures/fig2.pdf").read_bytes()
    subject = subject.replace(b"\\(", b"(").replace(b"\\)", b")")
    for case, text in flagged.items():
        assert f"{case}: {text}".encode() in subject


@pytest.mark.slow
def test_reduced_config_runs_end_to_end(reduced_run):
    tmp_path = reduced_run
    raw = sorted((tmp_path / "results/raw").glob("*.nc"))
    assert [p.stem for p in raw] == ["V1_M0.2_mu0.1", "V1_M0.2_mu0.3", "V1_M0.2_mu0.3_seed2"]
    # the realisation started from the packing of its own seed, and says so
    packings = []
    for path in raw:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            packings.append((json.loads(ds.attrs["packing_spec"])["seed"], Path(ds.attrs["packing"]).name))
    assert packings == [(1, "N1000_seed1.nc"), (1, "N1000_seed1.nc"), (2, "N1000_seed2.nc")]
    with xr.open_dataset(raw[0], engine="netcdf4") as ds:
        assert ds.sizes["grain"] == 1000 and ds.sizes["sample"] >= 8
    with xr.open_dataset(tmp_path / "results/profiles.nc", engine="netcdf4") as ds:
        assert ds.sizes["case"] == 2 and list(ds["mu_pw"].values) == [0.1, 0.3]
        for name in list(ds.data_vars) + list(ds.coords):
            assert "long_name" in ds[name].attrs, name
            # text (the case ids, the run warnings) has no units
            assert ds[name].dtype.kind in "OSU" or "units" in ds[name].attrs, name
        assert "_FillValue" not in ds["z"].encoding
    assert (tmp_path / "results/regimes.csv").read_text().count("\n") == 4  # comment, header, 2
    assert '"law"' in (tmp_path / "results/scaling_fit.json").read_text()
    for k in range(1, 6):
        for ext in ("pdf", "png"):
            assert (tmp_path / f"results/figures/fig{k}.{ext}").stat().st_size > 1000
    # figures are deterministic: the same inputs give the same bytes
    again = tmp_path / "again" / "fig2.pdf"
    profiles = [str(tmp_path / f"results/profiles/{c}.nc") for c in ("V1_M0.2_mu0.1", "V1_M0.2_mu0.3")]
    subprocess.run(["python", "-m", "wallfriction", "figure", "2", "--profiles", *profiles, "--realisations",
                    str(tmp_path / "results/profiles/V1_M0.2_mu0.3_seed2.nc"), "-o", str(again)],
                   check=True, cwd=tmp_path)
    for ext in ("pdf", "png"):
        first = (tmp_path / f"results/figures/fig2.{ext}").read_bytes()
        assert first == again.with_suffix(f".{ext}").read_bytes()


def test_a_realisation_is_its_case_from_the_packing_of_its_seed():
    """A realisation id names its case and seed; its spec is the case's (its own settings
    included) under its own id; it starts from its seed's packing; figures 2 and 5 draw the
    realisations of the cases they show, and the spread compares each case with its own."""
    config = _config()
    wf.validate_config(config)
    runs = wf.realisations(config)
    assert runs == {"V10_M0.2_mu0.3_seed2": {"case": "V10_M0.2_mu0.3", "seed": 2},
                    "V1_M0.2_mu0.05_seed2": {"case": "V1_M0.2_mu0.05", "seed": 2}}
    spec = wf.case_spec(config, "V1_M0.2_mu0.05_seed2")
    assert spec == {**wf.case_spec(config, "V1_M0.2_mu0.05"), "case": "V1_M0.2_mu0.05_seed2"}
    assert (wf.run_seed(config, "V1_M0.2_mu0.05_seed2"), wf.run_seed(config, "V1_M0.2_mu0.05")) == (2, 1)
    # a case's own settings travel with its realisation
    with_own = {**config, "realisations": {"seeds": [2], "cases": [{"V": 10, "M": 0.2, "mu_pw": 0.05}]}}
    wf.validate_config(with_own)
    own = wf.case_spec(with_own, "V10_M0.2_mu0.05_seed2")
    assert own == {**wf.case_spec(config, "V10_M0.2_mu0.05"), "case": "V10_M0.2_mu0.05_seed2"}
    assert own["warmup_displacement"] == 1600.0 != spec["warmup_displacement"]
    assert wf.run_ids(config) == list(wf.cases(config)) + list(runs)
    # figure 2 draws the V~ = 10 group's, figure 5 every case's
    assert wf.figure_realisations(config, 2) == ["V10_M0.2_mu0.3_seed2"]
    assert wf.figure_realisations(config, 5) == list(runs)
    assert all(wf.figure_realisations(config, n) == [] for n in (1, 3, 4))
    assert wf.spread_runs(config) == ["V10_M0.2_mu0.3", "V10_M0.2_mu0.3_seed2",
                                      "V1_M0.2_mu0.05", "V1_M0.2_mu0.05_seed2"]
    res = _snakemake("-n", "--forceall", "results/raw/V10_M0.2_mu0.3_seed2.nc")
    assert res.returncode == 0, res.stderr[-2000:]
    assert "results/prepared/N10000_seed2.nc" in res.stdout and "N10000_seed1.nc" not in res.stdout
    # without the section, no realisation and no spread job
    plain = {k: v for k, v in _config().items() if k != "realisations"}
    wf.validate_config(plain)
    assert wf.realisations(plain) == {} and wf.run_ids(plain) == list(wf.cases(plain))


@pytest.mark.slow
def test_the_spread_between_realisations_is_that_of_their_profiles(reduced_run):
    """results/spread.nc, from the reduced run's two realisations of one case (two packings,
    through the real sampling and reduction): the standard deviation between the runs' profiles
    and the rms of their block errors, slice by slice, recomputed here from the profile files."""
    fit = yaml.safe_load(Path(CI_CONFIG).read_text())["fit"]
    runs = []
    for name in ("V1_M0.2_mu0.3", "V1_M0.2_mu0.3_seed2"):
        with xr.open_dataset(reduced_run / f"results/profiles/{name}.nc", engine="netcdf4") as ds:
            runs.append(ds.load())
    with xr.open_dataset(reduced_run / "results/spread.nc", engine="netcdf4") as out:
        out = out.load()
    assert list(out["case"].values) == ["V1_M0.2_mu0.3"] and out["n_runs"].values.tolist() == [2]
    z = np.intersect1d(runs[0]["z"].values, runs[1]["z"].values)
    a, b = (r.sel(z=z) for r in runs)
    d = out.sel(case="V1_M0.2_mu0.3")
    np.testing.assert_allclose(d["vx_over_V_spread"].values, np.abs(a["vx"] - b["vx"]).values / np.sqrt(2))
    np.testing.assert_allclose(d["mu_w_over_mu_pw_block_error"].values,
                               np.sqrt((a["mu_w_err"] ** 2 + b["mu_w_err"] ** 2) / 2).values / 0.3)
    top = z[np.isfinite(a["vx"].values) & np.isfinite(b["vx"].values)].max()
    inner = (z >= fit["wall_margin"]) & (z <= top - fit["wall_margin"])
    spread = np.abs(a["vx"] - b["vx"]).values / np.sqrt(2)
    block = np.sqrt((a["vx_err"] ** 2 + b["vx_err"] ** 2) / 2).values
    assert float(d["vx_over_V_spread_over_block_error"]) == pytest.approx(
        np.sqrt(np.sum(spread[inner] ** 2) / np.sum(block[inner] ** 2)))
    assert int(d["vx_over_V_n_slices"]) == inner.sum() > 0


@pytest.mark.slow
def test_an_archives_settings_that_differ_from_the_config_are_listed_even_where_it_predates_them(tmp_path):
    """archive_index lists every numerical setting an archived case ran with that the config
    changes, and counts an option that the run's version did not have at its default (which is
    what that version did). The case: a manifest whose V~ = 1 run predates the trend test."""
    manifest = json.loads((ROOT / "archive/paper_random/manifest.json").read_text())
    config = {**_config(), "archive": str(tmp_path)}
    # the archive's walls, as its README command gives them (archive/paper_random/walls.yaml)
    walls = _config("archive/paper_random/walls.yaml")["preparation"]
    config["preparation"] = {**config["preparation"], **walls}
    wf.validate_config(config)  # fills in the defaults, as the Snakefile does
    cid = "V1_M0.2_mu0.3"
    spec = {**wf.case_spec(config, cid), "tol": 3e-4}
    for k in (*RUN_OPTIONS, "steady_trend_windows", "steady_relevant_drift"):
        spec.pop(k, None)
    manifest["cases"] = {cid: {**manifest["cases"][cid], "case_spec": spec}}
    (tmp_path / "manifest.json").write_text(json.dumps(manifest))
    index = wf.archive_index(config, ROOT)
    trend = config["simulate"]["steady_trend_windows"]
    assert trend > 0  # config.yaml's: the test is on
    relevant = config["simulate"]["steady_relevant_drift"]
    assert relevant != RELEVANT_DRIFT  # config.yaml's is not the code's default (the old rule)
    assert index["differences"] == {cid: {"tol": (3e-4, config["solver"]["tol"]),
                                          "steady_trend_windows": (0, trend),
                                          "steady_relevant_drift": (RELEVANT_DRIFT, relevant)}}
    # and what a figure built from it would still simulate: figure 3 the other PDF case, the
    # figures of every case (4, 5) all the others, and figure 5 the second realisations
    assert index["gaps"][3] == ["V1_M0.2_mu0.1"]
    assert index["gaps"][4] == [c for c in wf.cases(config) if c != cid]
    assert index["gaps"][5] == index["gaps"][4] + list(wf.realisations(config))


def test_figures_build_from_an_archive_without_simulating(reduced_run, tmp_path):
    """The reduced run's cases shipped into an archive (the `archive` command), then figures 1-3
    in an empty results tree with `--config archive=...`: the dry run plans the figure alone,
    the real run makes the same figures byte for byte without any simulate, prepare or reduce
    job, and an archive made with another N or other (V~, M~, mu_pw) is refused."""
    archive = tmp_path / "archive"
    profiles = sorted(str(p) for p in (reduced_run / "results/profiles").glob("*.nc"))
    second = [p for p in profiles if p.endswith("_seed2.nc")]  # the realisation, from seed 2
    packing = reduced_run / "results/prepared/N1000_seed1.nc"
    fit = yaml.safe_load(Path(CI_CONFIG).read_text())["fit"]
    for runs, pack in (([p for p in profiles if p not in second], packing),
                       (second, reduced_run / "results/prepared/N1000_seed2.nc")):
        subprocess.run(["python", "-m", "wallfriction", "archive", *runs, "--packing", str(pack),
                        "-o", str(archive), "--fit-spec", json.dumps(fit)], check=True, cwd=tmp_path)
    manifest = json.loads((archive / "manifest.json").read_text())
    assert sorted(manifest["cases"]) == ["V1_M0.2_mu0.1", "V1_M0.2_mu0.3", "V1_M0.2_mu0.3_seed2"]
    # the second packing is kept beside the first, and each case line says its seed
    assert manifest["packing"]["spec"]["seed"] == 1
    assert list(manifest["realisation_packings"]) == ["2"]
    assert [line["seed"] for line in manifest["cases"].values()] == [1, 1, 2]
    # a packing that differs in more than its seed is refused
    bad = subprocess.run(["python", "-m", "wallfriction", "archive", *second, "--packing", str(packing),
                          "-o", str(archive)], capture_output=True, text=True, cwd=tmp_path)
    assert bad.returncode != 0 and "not from" in bad.stderr
    # summary.md: a row per case with its regime and mu_w / mu_pw over the fit's slices
    summary = (archive / "summary.md").read_text().splitlines()
    first_table = summary[:summary.index("## The scaling fit over these cases")]
    for cid, line in manifest["cases"].items():
        row = [r for r in first_table if r.startswith(f"| {cid} | {line['regime']} | ")]
        with xr.open_dataset(archive / line["file"], engine="netcdf4") as ds:
            z, mu = ds["z"].values, (ds["mu_w"] / ds.attrs["mu_pw"]).values
            top = z[np.isfinite(ds["vx"].values)].max()
            use = np.isfinite(mu) & (ds["n_side_contacts"].values >= fit["min_contacts"])
            use &= (z >= fit["wall_margin"]) & (z <= top - fit["wall_margin"])
            flagged = archive_io.flagged_z(ds.attrs)
        assert use.any() and len(row) == 1
        # beside it the paper's label for that case (V1 at mu_pw 0.1: C, 0.3: A; figure 3)
        assert row[0].split(" | ")[2] == {0.1: "C", 0.3: "A"}[ds.attrs["mu_pw"]]
        assert row[0].split(" | ")[3].startswith(f"{mu[use].mean():.3f} +- ")
        # the production's trend test travels to the manifest and the summary
        assert line["vx_trend_flagged_z"] == flagged
        assert (" none found " if not flagged else " up to ") in row[0]
    # and the scaling fit over the seed-1 runs alone (the realisation left out), with each
    # case's residual beside the paper's label, and the realisations' spread
    own = {c: xr.load_dataset(archive / manifest["cases"][c]["file"])
           for c in ("V1_M0.2_mu0.1", "V1_M0.2_mu0.3")}
    expected = scaling_fit.fit_profiles(combine(own), fit)
    text = "\n".join(summary)
    assert "of 2 cases (one run each" in text
    assert f"**A = {expected['A']:.2f} [" in text and f"B = {expected['B']:.2f} [" in text
    paper_rms = expected["rms_residual_paper"]
    assert f"the paper's A = 1.2, B = 1.7 on the same points: rms {paper_rms:.3f}" in text
    line = expected["cases"]["V1_M0.2_mu0.3"]
    assert any(r.startswith(f"| V1_M0.2_mu0.3 | {line['regime']} | A | {line['n_points']} | "
                            f"{line['mean_residual_fit']:.3f} +- ") for r in summary)
    assert any(r.startswith("| V1_M0.2_mu0.3 | V1_M0.2_mu0.3, V1_M0.2_mu0.3_seed2 | ") for r in summary)
    with xr.open_dataset(archive / "profiles/V1_M0.2_mu0.3.nc", engine="netcdf4") as ds:
        assert ds.attrs["regime"] in ("A", "B", "C", "ambiguous")
        assert json.loads(ds.attrs["run_case_spec"])["tol"] > 0 and ds.attrs["run_n_grains"] == 1000
    tree = tmp_path / "tree"
    use = ["-d", str(tree), "--configfile", CI_CONFIG, "--config", f"archive={archive}"]
    for k in (1, 2, 3):
        res = _snakemake(f"results/figures/fig{k}.pdf", "-n", *use)
        assert res.returncode == 0, res.stderr[-2000:]
        assert _job_counts(res.stdout) == {f"fig{k}": 1, "total": 1}
    res = _snakemake("-j1", *use, "--", *(f"results/figures/fig{k}.pdf" for k in (1, 2, 3)))
    assert res.returncode == 0, res.stderr[-2000:]
    # nothing simulated or reduced: only the figure jobs' outputs, logs and benchmark files
    assert sorted(p.name for p in (tree / "results").iterdir()) == ["benchmarks", "figures", "logs"]
    assert sorted(p.name for p in (tree / "results/logs").iterdir()) == ["fig1.log", "fig2.log", "fig3.log"]
    assert sorted(p.name for p in (tree / "results/benchmarks").iterdir()) == ["fig1.tsv", "fig2.tsv",
                                                                              "fig3.tsv"]
    for k in (1, 2, 3):
        for ext in ("pdf", "png"):
            made = (tree / f"results/figures/fig{k}.{ext}").read_bytes()
            assert made == (reduced_run / f"results/figures/fig{k}.{ext}").read_bytes(), (k, ext)
    # the archive must hold this config's packing and cases
    for override, message in ((["n_grains=2000"], "packing was prepared with n = 1000"),
                              (["grain_friction=0.4"], "mu = 0.5")):
        res = _snakemake("-n", *use, *override, "--", "results/figures/fig3.pdf")
        assert res.returncode != 0 and message in res.stderr + res.stdout, res.stderr[-1500:]


def test_conda_env_matches_the_runtime_dependencies():
    """envs/wallfriction.yaml lists pyproject's runtime dependencies (conda names), and neither
    installs the package from a relative path (Snakemake copies the file elsewhere) nor
    Snakemake itself (the jobs get this checkout's src/ on PYTHONPATH from rules/common.smk)."""
    import re
    import tomllib

    deps = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    names = {re.split(r"[<>=\[ ]", d)[0].lower() for d in deps} - {"snakemake"}
    env = yaml.safe_load((ROOT / "envs/wallfriction.yaml").read_text())["dependencies"]
    conda = {re.split(r"[<>= ]", d)[0].lower() for d in env if isinstance(d, str)}
    assert names <= conda | {"netcdf4"} and "netcdf4" in conda
    assert not any(isinstance(d, dict) for d in env), "no pip section: nothing installed from a path"
    assert "snakemake" not in conda
    assert "PYTHONPATH" in (ROOT / "rules/common.smk").read_text()


def test_the_wheel_carries_the_schemas(tmp_path):
    """The built wheel holds both schemas (the config's YAML one was missing)."""
    import sys
    import zipfile

    res = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(tmp_path),
                          str(ROOT)], capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    (wheel,) = tmp_path.glob("wallfriction-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    for schema in ("config.schema.yaml", "scene.schema.json"):
        assert f"wallfriction/schemas/{schema}" in names


def test_estimate_prints_every_case_and_the_total(capsys):
    """`estimate` runs nothing and prints the cost model's hours per case and their sum."""
    from wallfriction.cli import main

    assert main(["estimate", "--configfile", str(ROOT / "config.yaml")]) == 0
    out = capsys.readouterr().out
    config = _config()
    total = sum(wf.case_cost(config, cid)["hours"] for cid in wf.run_ids(config))
    assert all(cid in out for cid in wf.run_ids(config)) and "V10_M0.2_mu0.3_seed2" in out
    assert f"total: {total:.3g} hours" in out
    # the model: per-case hours are steps x seconds per step; V~ = 0.1 takes 5x the steps of
    # V~ = 1 (dt is capped at dt_max = 2 x V~ = 1's), each with the measured share of sweeps
    slow, fast = wf.case_cost(config, "V0.1_M0.2_mu0.3"), wf.case_cost(config, "V1_M0.2_mu0.3")
    assert slow["steps"] == 5 * fast["steps"]
    for c in (slow, fast):
        assert c["hours"] == pytest.approx(c["steps"] * c["seconds_per_step"] / 3600)
    n, spec = config["n_grains"], wf.case_spec(config, "V0.1_M0.2_mu0.3")
    sweeps = wf.sweeps_per_step(n, 0.2, spec["max_sweeps"], spec["tol"], 0.1)
    assert sweeps == pytest.approx(wf.sweeps_per_step(n, 0.2, spec["max_sweeps"], spec["tol"]) * 22 / 74)
    # fast shear: the measured V~ = 10 factor, held beyond the table's ends, and between V~ = 1
    # and 10 a value between the two
    assert wf.sweep_factor(10.0) == pytest.approx(40.5 / 74) == wf.sweep_factor(100.0)
    assert wf.sweep_factor(0.01) == pytest.approx(22 / 74)
    assert 40.5 / 74 < wf.sweep_factor(3.0) < 1.0
    # the slow-shear group runs with the position projection: its step costs the measured factor
    # more (34.1 CPU s per d against 31.6 at projection_tol 1, one thread)
    assert spec["projection_slop"] > 0 and spec["projection_tol"] == 1.0
    assert slow["seconds_per_step"] == pytest.approx(n * (sweeps * wf.SWEEP_SECONDS_PER_GRAIN
                                                          + wf.STEP_SECONDS_PER_GRAIN) * 34.1 / 31.6)
    assert wf.projection_factor(0.0, 1.0) == 1.0
    assert wf.projection_factor(1e-4, 0.1) == pytest.approx(38.0 / 30.6)  # a measured point
    assert 34.1 / 31.6 < wf.projection_factor(1e-4, 0.7) < 38.7 / 35.3  # between two
    assert wf.case_cost(config, "V1_M0.2_mu0.3", threads=2)["hours"] < fast["hours"]


def test_the_cost_model_counts_a_warm_up_of_at_least_the_trend_tests_windows():
    """With the trend test on, a warm-up lasts at least steady_trend_windows windows (steadiness
    tests it), so the estimate counts that many, not warmup_displacement."""
    spec = wf.case_spec(_config(), "V1_M0.2_mu0.3")
    spec.update(warmup_displacement=100.0, steady_window=50.0, displacement_per_step=5e-3,
                dt_max=1e-2)
    off = wf.spec_cost({**spec, "steady_trend_windows": 0}, 10000)
    on = wf.spec_cost({**spec, "steady_trend_windows": 4}, 10000)
    # 200 d instead of 100 d at 5e-3 d per step: 20000 more steps
    assert on["steps"] - off["steps"] == 20000
    assert wf.spec_cost({**spec, "steady_trend_windows": 1}, 10000)["steps"] == off["steps"]
    fixed = {**spec, "steady_trend_windows": 4, "steady_window": 0.0}  # a fixed warm-up: no test
    assert wf.spec_cost(fixed, 10000)["steps"] == off["steps"]


def test_a_cases_own_settings_reach_its_spec_its_cost_and_its_job_only():
    """config.yaml gives the V~ = 10 plug case a least warm-up of 1600 d (cases.N.settings):
    its spec has it, the other cases keep the simulate section's, the cost model counts 1400 d
    more of its steps (at 5e-3 d per step), and the job Snakemake plans passes it."""
    config = _config()
    wf.validate_config(config)
    plug, other = wf.case_spec(config, "V10_M0.2_mu0.05"), wf.case_spec(config, "V10_M0.2_mu0.1")
    assert plug["warmup_displacement"] == 1600.0
    assert other["warmup_displacement"] == config["simulate"]["warmup_displacement"] == 100.0
    assert {k: v for k, v in plug.items() if plug[k] != other[k]} == {
        "case": "V10_M0.2_mu0.05", "mu_pw": 0.05, "warmup_displacement": 1600.0}
    steps = {c: wf.case_cost(config, c)["steps"] for c in ("V10_M0.2_mu0.05", "V10_M0.2_mu0.1")}
    assert steps["V10_M0.2_mu0.05"] - steps["V10_M0.2_mu0.1"] == round(1400 / 5e-3)
    res = _snakemake("-n", "-p", "--forceall", "results/raw/V10_M0.2_mu0.05.nc")
    assert res.returncode == 0, res.stderr[-2000:]
    assert '"warmup_displacement": 1600.0' in res.stdout


def test_every_job_rule_declares_its_resources():
    """In the dry run of the full config, simulate jobs carry the cost model's runtime (x 2)."""
    res = _snakemake("-n", "-p", "--forceall", "results/raw/V1_M0.2_mu0.3.nc")
    assert res.returncode == 0, res.stderr[-2000:]
    runtime = wf.simulate_runtime_minutes(_config(), "V1_M0.2_mu0.3", 1)
    assert f"runtime={runtime}" in res.stdout and "mem_mb=4000" in res.stdout


def test_every_job_rule_has_a_log_and_a_benchmark_file():
    """A rule that runs something (shell, script or run) writes its stderr to a log and its
    time and memory to results/benchmarks/, named like its log (the cost model's constants and
    a cluster's resource requests are checked against these)."""
    import re

    rules = []  # (name, block); studies_off.smk's stand-ins share the studies' names
    for smk in [ROOT / "Snakefile", *sorted((ROOT / "rules").glob("*.smk"))]:
        for block in re.split(r"^(?=rule )", smk.read_text(), flags=re.M)[1:]:
            rules.append((block.split(":", 1)[0].removeprefix("rule ").strip(), block))
    jobs = {n: b for n, b in rules if re.search(r"^    (shell|script|run):", b, re.M)}
    assert len(jobs) >= 20 and "all" not in jobs
    for name, block in jobs.items():
        log = re.search(r'^    log:\n\s+"results/logs/(.+)\.log"', block, re.M)
        bench = re.search(r'^    benchmark:\n\s+"results/benchmarks/(.+)\.tsv"', block, re.M)
        assert log and bench, f"rule {name} lacks a log or a benchmark file"
        assert log.group(1) == bench.group(1), f"rule {name}: benchmark not named like its log"


def test_a_yaml_syntax_error_in_config_yaml_names_its_line(tmp_path):
    """Snakemake alone says only 'Config file is not valid JSON or YAML'."""
    import shutil

    shutil.copy(ROOT / "Snakefile", tmp_path / "Snakefile")
    shutil.copytree(ROOT / "rules", tmp_path / "rules")
    text = (ROOT / "config.yaml").read_text().replace("\nseed: 1\n", "\nseed: [1\n")
    (tmp_path / "config.yaml").write_text(text)
    line = text.splitlines().index("seed: [1") + 1
    res = _snakemake("-n", cwd=tmp_path)
    assert res.returncode != 0
    err = res.stderr + res.stdout
    assert "config.yaml: not valid YAML at line" in err and "Traceback" not in err, err[-2000:]
    assert f"line {line}" in err or f"line {line + 1}" in err  # where the parser notices it


def test_a_case_of_the_paper_scale_study_can_have_its_own_window():
    """A case's own production window applies to its reference and to every setting alike; the
    other cases keep the study's; and the SLURM runtime follows the window."""
    from wallfriction import workflow as wf

    config = wf.load_config(["config.yaml", "studies.yaml"])
    acc = config["accuracy_paper"]
    # config.yaml's V~ = 1 and V~ = 0.1 cases, each with its own settings list
    v1, v01 = (next(c for c in acc["cases"] if c["V"] == V and c["mu_pw"] == 0.3) for V in (1, 0.1))
    assert not {"production_displacement", "warmup_displacement"} & set(v1)
    acc["cases"] = [dict(v1), {**v01, "production_displacement": 50.0}]
    wf.validate_config(config)
    plan.validate_studies(config)
    runs = plan.accuracy_paper_runs(config)
    for key, r in runs.items():
        if r["kind"] == "shear_in":
            continue
        want = 50.0 if r["case"] == "V0.1_M0.2_mu0.3" else acc["production_displacement"]
        assert r["spec"]["production_displacement"] == want, key
        assert r["spec"]["warmup_displacement"] == acc["warmup_displacement"], key
    slow = plan.paper_run_minutes(config, "V0.1_M0.2_mu0.3_seed1/lammps")
    acc["cases"][1].pop("production_displacement")
    assert plan.paper_run_minutes(config, "V0.1_M0.2_mu0.3_seed1/lammps") > slow
    acc["cases"][1]["sample_displacement"] = -1.0
    with pytest.raises(ValueError, match="sample_displacement"):
        plan.validate_studies(config)


def test_a_variant_of_a_paper_scale_case_is_sheared_in_apart_with_its_own_shear_in():
    """A second entry of one (V, M, mu_pw) with a variant: its own groups, shear-in settings and
    seeds, while the plain entry's groups and shear-in are as before; the same variant twice is
    refused before anything runs."""
    from wallfriction import workflow as wf

    config = wf.load_config(["config.yaml", "studies.yaml"])
    acc = config["accuracy_paper"]
    plain = next(c for c in acc["cases"] if c["V"] == 0.1 and "variant" not in c)
    wf.validate_config(config)  # fills in the defaults, as the Snakefile does
    plan.validate_studies(config)  # and rules/studies.smk
    before = plan.accuracy_paper_runs(config)
    acc["cases"] = [plain, {**plain, "variant": "lid2", "seeds": [2], "shear_in": {"steady_top_tol": 0.2},
                            "settings": plain["settings"][:1]}]
    wf.validate_config(config)
    runs = plan.accuracy_paper_runs(config)
    assert set(runs) == {k for k in before if k.startswith("V0.1_M0.2_mu0.3_seed")} | {
        "V0.1_M0.2_mu0.3_lid2_seed2/shear_in", "V0.1_M0.2_mu0.3_lid2_seed2/lammps",
        f"V0.1_M0.2_mu0.3_lid2_seed2/{plain['settings'][0]}"}
    variant = runs["V0.1_M0.2_mu0.3_lid2_seed2/shear_in"]
    assert variant["spec"]["steady_top_tol"] == 0.2 and variant["start"] == wf.packing_path(10000, 2)
    assert runs["V0.1_M0.2_mu0.3_seed1/shear_in"] == before["V0.1_M0.2_mu0.3_seed1/shear_in"]
    assert runs["V0.1_M0.2_mu0.3_lid2_seed2/lammps"]["start"] == variant["state"]
    acc["cases"][1].pop("variant")
    wf.validate_config(config)  # the paper pipeline does not read the study's cases
    with pytest.raises(ValueError, match="V0.1_M0.2_mu0.3 is listed twice"):
        plan.validate_studies(config)


def test_the_paper_scale_study_starts_every_run_from_its_cases_sheared_state():
    from wallfriction import workflow as wf

    config = wf.load_config(["config.yaml", "studies.yaml"])
    runs = plan.accuracy_paper_runs(config)
    acc = config["accuracy_paper"]
    groups = {r["group"] for r in runs.values()}
    # each case from its own seeds where it lists them, else the study's
    seeds = {plan.paper_case_label(c): c.get("seeds", acc.get("seeds", [1])) for c in acc["cases"]}
    assert len(groups) == sum(map(len, seeds.values()))
    # every setting from the first seed's state, only every_seed's from the others'
    every = acc.get("every_seed", list(acc["settings"]))
    # each case its own settings (all where it lists none), from the later seeds only every_seed's
    listed = {plan.paper_case_label(c): c.get("settings", list(acc["settings"])) for c in acc["cases"]}
    n_settings = sum(len(names) + (len(seeds[label]) - 1) * len(set(names) & set(every))
                     for label, names in listed.items())
    assert len(runs) == 2 * len(groups) + n_settings
    for key, r in runs.items():
        if r["kind"] == "run":
            assert r["setting"] in listed[r["case"]], key
            if r["seed"] != seeds[r["case"]][0]:
                assert r["setting"] in every, key
    for key, r in runs.items():
        # the group's shear-in end state: shipped in the archive, or the shear-in's output here
        state = runs[f"{r['group']}/shear_in"]["state"]
        shipped = runs[f"{r['group']}/shear_in"]["shipped"]
        assert state == (f"{acc['archive']}/state/{r['group']}.nc" if shipped
                         else f"results/accuracy_paper/state/{r['group']}.nc"), key
        if r["kind"] == "shear_in":
            assert r["spec"]["steady_window"] > 0, key
            assert r["start"].startswith("results/prepared/"), key
        else:
            assert r["start"] == state, key
        if r["kind"] == "run":
            s, named = r["spec"], acc["settings"][r["setting"]]
            assert all(s[k] == v for k, v in named.items()), key
            assert s["warmup_displacement"] == acc["warmup_displacement"] and s["steady_window"] == 0
    snake = subprocess.run(["snakemake", "-n", "accuracy_paper", "--config", "studies=true"],
                           capture_output=True, text=True)
    assert snake.returncode == 0, snake.stderr
    # a run whose profile is shipped in the archive is not scheduled
    to_run = sum(r["kind"] == "run" and not r["shipped"] for r in runs.values())
    assert f"accuracy_paper_simulate        {to_run}" in snake.stdout


@pytest.mark.parametrize("options,threads", [(["-c", "2"], 2), (["--cores", "2", "--jobs", "2"], 1),
                                             (["--cores", "4", "--jobs", "2"], 2)])
def test_multi_thread_jobs_never_ask_for_more_than_the_cores(options, threads):
    # With --cores and --jobs both given, Snakemake 9 runs locally without counting cores
    # (rules/common.smk, held_threads): the study's 2-thread shear-ins and LAMMPS references
    # then get cores // jobs threads each, so two of them cannot share two cores.
    res = _snakemake("-n", "--forceall", *options, "accuracy_paper", "--config", "studies=true")
    assert res.returncode == 0, res.stderr
    shown = [line.split()[1] for line in res.stdout.splitlines() if line.strip().startswith("threads:")]
    # the dry run prints a job's threads only when there are more than one
    assert (shown and set(shown) == {str(threads)}) if threads > 1 else not shown
    assert ("limits only the number of jobs" in res.stderr) == (threads == 1)


def test_every_results_tree_shares_the_checkouts_compiled_kernels(tmp_path):
    """A second results tree (-d) compiled every kernel again (2.5 min) into its own
    .numba_cache: the jobs now use the checkout's, keyed by sources and CPU (engine/jit.py)."""
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    tree = tmp_path / "tree"
    res = subprocess.run(["snakemake", "-d", str(tree), "-c1", "results/.numba_compiled"], cwd=ROOT,
                         capture_output=True, text=True, timeout=900, env=env)
    assert res.returncode == 0, res.stderr[-2000:]
    assert not (tree / ".numba_cache").exists()
    flag = (tree / "results/.numba_compiled").read_text()
    assert f"compiled in {ROOT / '.numba_cache'}/src-" in flag


def test_a_first_compile_says_so(tmp_path):
    code = ("import sys; from wallfriction.engine.jit import compile_once; "
            "sys.exit(0 if compile_once(lambda: None) else 3)")
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert res.returncode == 0 and "compiling the kernels into " in res.stderr
    again = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert again.returncode == 3 and "compiling" not in again.stderr  # the flag is there: silent


def test_a_one_figure_run_hears_only_of_the_cases_it_needs():
    """From the archive, figure 1 (the V~ = 10 cases) simulates nothing: it used to say that
    fig4 and fig5 'also need 9 cases ... and simulate them', and list the V~ = 1 cases' settings."""
    walls = str(ROOT / "archive/paper_random/walls.yaml")
    one = _snakemake("-n", "results/figures/fig1.pdf", "--config", "archive=archive/paper_random",
                     "--configfile", walls)
    assert one.returncode == 0, one.stderr[-2000:]
    assert "also needs" not in one.stderr and "V1_M0.2" not in one.stderr
    assert "archive: V10_M0.2_mu0.1 was run with" in one.stderr  # a shown case's settings: said
    five = _snakemake("-n", "results/figures/fig5.pdf", "--config", "archive=archive/paper_random",
                      "--configfile", walls)
    held = json.loads((ROOT / "archive/paper_random/manifest.json").read_text())["cases"]
    # archive/paper_random/walls.yaml turns the second realisations off (they have the lattice walls)
    config = wf.load_config([ROOT / "config.yaml", walls])
    assert wf.realisations(config) == {}
    missing = len([c for c in wf.run_ids(config) if c not in held])
    assert five.stderr.count(f"archive: fig5 also needs {missing} case(s)") == 1


def test_the_lattice_archive_serves_config_yaml_as_it_stands():
    """archive/paper ran with config.yaml's walls and settings: read with config.yaml alone (no
    walls file), figure 1 plans its figure job and nothing else, silently (no case ran with other
    settings), and figure 2 names exactly the second realisations of its group that the archive
    does not hold yet."""
    one = _snakemake("-n", "results/figures/fig1.pdf", "--config", "archive=archive/paper")
    assert one.returncode == 0, one.stderr[-2000:]
    assert "rule fig1:" in one.stdout and "rule simulate" not in one.stdout
    assert "also needs" not in one.stderr and "was run with" not in one.stderr
    two = _snakemake("-n", "results/figures/fig2.pdf", "--config", "archive=archive/paper")
    assert two.returncode == 0, two.stderr[-2000:]
    held = json.loads((ROOT / "archive/paper/manifest.json").read_text())["cases"]
    config = wf.load_config([ROOT / "config.yaml"])
    wanted = [c for c in wf.figure_realisations(config, 2) if c not in held]
    if wanted:
        assert f"archive: fig2 also needs {len(wanted)} case(s)" in two.stderr
        assert all(c in two.stderr for c in wanted)
    else:
        assert "also needs" not in two.stderr and "rule simulate" not in two.stdout


def test_the_paper_pipeline_plans_and_reads_nothing_of_the_studies_unless_asked():
    """Without `--config studies=true` a dry run of the full config neither plans the studies'
    jobs nor opens their archive (its md5 checks and notes used to open every run); a study's
    target then says how to turn them on. With it, the accuracy_paper study plans as before."""
    plain = _snakemake("-n", "--forceall")
    assert plain.returncode == 0, plain.stderr[-2000:]
    assert "accuracy_paper" not in plain.stdout + plain.stderr and "accuracy_simulate" not in plain.stdout
    off = _snakemake("-c1", "accuracy_paper")
    assert off.returncode != 0 and "the studies are off: snakemake --config studies=true" in off.stderr
    on = _snakemake("-n", "--forceall", "--config", "studies=true", "--", "accuracy_paper")
    assert on.returncode == 0, on.stderr[-2000:]
    assert "accuracy_paper_simulate" in on.stdout


def test_the_paper_pipeline_does_not_read_studies_yaml(tmp_path):
    """The workflow beside a studies.yaml that is not even YAML: the paper's dry run does not
    notice it; with the studies on, the run stops before any job, naming the file and line."""
    for name in ("Snakefile", "rules", "src", "profiles", "envs", "config.yaml"):
        (tmp_path / name).symlink_to(ROOT / name)
    (tmp_path / "studies.yaml").write_text("accuracy: [1\n")
    plain = _snakemake("-n", "--nolock", "results/figures/fig3.pdf", cwd=tmp_path)
    assert plain.returncode == 0, plain.stderr[-2000:]
    on = _snakemake("-n", "--nolock", "--config", "studies=true", "--", "accuracy", cwd=tmp_path)
    assert on.returncode != 0 and "studies.yaml: not valid YAML at line" in on.stderr, on.stderr[-2000:]


def test_inputs_beyond_the_tested_ranges_are_refused_unless_allowed():
    """mu_pw = 2 ran to rc 0 with 6.9 % of its steps at the sweep cap: a physical input outside
    the stability map's ranges is refused, naming the key and the range, unless allowed."""
    config = _config()
    config["cases"] = [*config["cases"], {"V": 1, "M": 0.2, "mu_pw": 2.0}]
    bad = len(config["cases"]) - 1
    with pytest.raises(ValueError, match=rf"cases\.{bad}\.mu_pw = 2 is outside the range .* \(0 to 1"):
        wf.validate_config(copy.deepcopy(config))
    wf.validate_config({**copy.deepcopy(config), "allow_untested_inputs": True})
    config["cases"] = config["cases"][:-1]
    config["grain_friction"] = 1.5
    with pytest.raises(ValueError, match="grain_friction = 1.5"):
        wf.validate_config(config)
