"""Each numerical setting is declared once (settings.py) and reaches the engine, the case spec and
the config schema from there; the schema's defaults are filled in once, at validation."""

import copy
import dataclasses

import pytest

from wallfriction import settings, workflow
from wallfriction.settings import CASE_SOLVER_KEYS, RUN_OPTIONS, SOLVER_OPTIONS, CaseSpec, SolverSettings
from wallfriction.studies import plan


def _config():
    """config.yaml with studies.yaml merged in (the config rules/studies.smk sees)."""
    return workflow.load_config(["config.yaml", "studies.yaml"])


def _validate(config):
    """Both checks a study run passes: the pipeline's, then the studies'."""
    workflow.validate_config(config)
    plan.validate_studies(config)


def test_every_configurable_solver_option_flows_from_config_to_engine():
    # a value other than the default for every row: each must arrive in SolverSettings
    changed = {}
    for k in CASE_SOLVER_KEYS:
        opt = SOLVER_OPTIONS[k]
        changed[k] = opt.default + 1 if opt.type is int else opt.default * 0.5 if opt.default else 0.5
    changed["momentum"], changed["theta"] = 0.0, 0.75  # in range
    spec = CaseSpec(case="c", V=1.0, M=0.2, mu_pw=0.3, **changed)
    solver = spec.solver_settings()
    assert {k: getattr(solver, k) for k in changed} == changed
    # and the config schema knows each of them, with the table's default
    props = workflow.config_schema()["properties"]["solver"]["properties"]
    assert set(props) == set(CASE_SOLVER_KEYS)
    assert all(props[k].get("default", SOLVER_OPTIONS[k].default) == SOLVER_OPTIONS[k].default for k in props)


@pytest.mark.parametrize("name, value", [("tol", 0.0), ("theta", 0.4), ("max_sweeps", 0),
                                         ("momentum", 1.0), ("slabs", 0), ("max_sweeps", 2.5),
                                         ("active_scale", 0.0)])
def test_out_of_range_settings_are_refused_by_the_engine_the_case_and_the_config(name, value):
    with pytest.raises(ValueError, match=name):
        SolverSettings(**{name: value})
    with pytest.raises(ValueError, match=name):
        CaseSpec(case="c", V=1.0, M=0.2, mu_pw=0.3, **{name: value})
    config = _config()
    config["solver"][name] = value
    with pytest.raises(ValueError, match=f"solver.{name}"):
        workflow.validate_config(config)


def test_case_option_ranges_hold_in_the_case_spec():
    with pytest.raises(ValueError, match="steady_velocity_tol"):
        CaseSpec(case="c", V=1.0, M=0.2, mu_pw=0.3, steady_velocity_tol=0.0)
    # the workflow's tighter bound on the step is the config's only (the stability map goes beyond)
    CaseSpec(case="c", V=1.0, M=0.2, mu_pw=0.3, displacement_per_step=0.3)
    config = _config()
    config["simulate"]["displacement_per_step"] = 0.3
    with pytest.raises(ValueError, match="displacement_per_step"):
        workflow.validate_config(config)


def test_defaults_are_filled_once_at_validation():
    config = _config()
    for k in ("steady_window", "steady_velocity_tol", "steady_top_tol", "max_warmup_displacement",
              "progress_seconds"):
        config["simulate"].pop(k, None)
    for k in ("theta", "momentum", "slabs"):
        config["solver"].pop(k, None)
    for k in ("reduce", "fit", "figures", "threads_per_simulation"):
        config.pop(k, None)
    accuracy = config.pop("accuracy")
    before = copy.deepcopy(config)
    workflow.validate_config(config)
    case_defaults = {f.name: f.default for f in dataclasses.fields(CaseSpec)
                     if f.default is not dataclasses.MISSING}
    for k in ("steady_window", "steady_velocity_tol", "steady_top_tol", "max_warmup_displacement"):
        assert config["simulate"][k] == case_defaults[k] == settings.CASE_OPTIONS[k].default
    assert config["simulate"]["progress_seconds"] == 60
    assert {k: config["solver"][k] for k in ("theta", "momentum", "slabs")} == {
        k: SOLVER_OPTIONS[k].default for k in ("theta", "momentum", "slabs")}
    assert config["reduce"]["n_blocks"] == 10 and config["fit"]["wall_margin"] == 3.0
    assert config["figures"]["velocity_group"] == {"V": 10, "M": 0.2}
    assert config["threads_per_simulation"] == 1
    # what was given stays as given; a study that is not configured is not switched on
    assert config["simulate"]["displacement_per_step"] == before["simulate"]["displacement_per_step"]
    assert "accuracy" not in config and accuracy
    # and a case's spec then carries every simulate key (CaseSpec raises TypeError on an unknown
    # one and checks the ranges of all)
    spec = workflow.case_spec(config, next(iter(workflow.cases(config))))
    CaseSpec(**{k: v for k, v in spec.items() if k not in RUN_OPTIONS})


def test_the_studies_take_any_setting_of_the_tables():
    config = _config()
    config["accuracy_paper"]["settings"]["active3"] = {"momentum": 0.0, "active_every": 3,
                                                       "displacement_per_step": 5.0e-3, "dt_max": 5.0e-3}
    _validate(config)
    config["accuracy_paper"]["settings"]["typo"] = {"tolerance": 1.0e-3}
    workflow.validate_config(config)  # the pipeline does not read the studies' settings
    with pytest.raises(ValueError, match="tolerance"):
        plan.validate_studies(config)


def test_the_settings_run_from_every_seed_must_be_named_settings():
    config = _config()
    config["accuracy_paper"]["every_seed"] = ["tol1e-3_dps5e-3_dt1e-2", "tol1e-3_dsp5e-3"]
    workflow.validate_config(config)  # the paper pipeline does not read the study's plan
    with pytest.raises(ValueError, match="every_seed: tol1e-3_dsp5e-3 is not one of"):
        plan.validate_studies(config)


def test_a_study_case_runs_only_its_listed_settings_and_no_run_twice():
    """At V~ = 1 dt = min(displacement_per_step / V, dt_max) is 5e-3 for both tol1e-3_dps5e-3
    (dt_max 5e-3) and the defaults (dt_max 1e-2): the same run, which a case may not list twice;
    at V~ = 0.1 the two differ (dt 5e-3 against 1e-2)."""
    config = _config()
    acc = config["accuracy_paper"]
    acc["cases"] = [{"V": 1, "M": 0.2, "mu_pw": 0.3,
                     "settings": ["tol1e-3_dps5e-3", "tol1e-3_dps5e-3_dt1e-2"]}]
    with pytest.raises(ValueError, match="cases.0: settings tol1e-3_dps5e-3 and tol1e-3_dps5e-3_dt1e-2 give "
                                         "the same run at V~ = 1"):
        plan.check_paper_settings(copy.deepcopy(config))
    acc["cases"][0]["V"] = 0.1
    valid = copy.deepcopy(config)
    _validate(valid)
    valid["accuracy_paper"]["archive"] = None
    runs = plan.accuracy_paper_runs(valid)
    assert sorted(r["setting"] for r in runs.values() if r["kind"] == "run" and r["seed"] == 1) == [
        "tol1e-3_dps5e-3", "tol1e-3_dps5e-3_dt1e-2"]
    acc["cases"][0]["settings"] = ["tol1e-3_dps5e-3", "tol1e-3_dsp5e-3"]
    with pytest.raises(ValueError, match="cases.0.settings: tol1e-3_dsp5e-3 is not one of"):
        plan.check_paper_settings(config)


def test_a_retired_solver_option_is_refused_with_where_it_went():
    """omega and anderson_depth left the engine (settings.RETIRED_OPTIONS): a config that sets
    one is refused before any work, naming the key and the git tag that keeps the code."""
    config = _config()
    config["solver"]["omega"] = 1.2
    with pytest.raises(ValueError, match=r"solver: .*'omega' was unexpected.*tag solver-variants-2026-12-24"):
        workflow.validate_config(config)


def test_a_record_of_a_retired_option_at_its_no_op_value_is_the_same_case():
    """Archived and checkpointed specs hold omega 1, anderson_depth 0, anderson_every 3 (every
    spec before 2026-12-24), and projection_tol 0.1 where the projection was off: the engine
    ran what it runs now, so they are the same case; a value that acted is not."""
    spec = CaseSpec(case="c", V=1.0, M=0.2, mu_pw=0.3).__dict__
    old = {**{k: v for k, v in spec.items() if k != "projection_tol"}, "omega": 1.0, "anderson_depth": 0,
           "anderson_every": 3, "projection_tol": 0.1}
    assert spec["projection_slop"] == 0.0 and settings.same_case(old, spec)
    assert not settings.same_case({**old, "omega": 1.2}, spec)
    assert not settings.same_case({**old, "anderson_depth": 4}, spec)
    assert not settings.same_case({**old, "projection_slop": 1e-4}, {**spec, "projection_slop": 1e-4})
    assert settings.same_case({**old, "projection_slop": 1e-4, "projection_tol": 1.0},
                              {**spec, "projection_slop": 1e-4})
    assert not settings.same_case({**old, "active_every": 2}, spec)
    assert settings.same_case({**old, "active_scale": 0.5}, spec)  # no active set: inert
