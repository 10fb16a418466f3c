"""Random mutations of the example scene files and of the reduced config, run through
validation: each either is refused with a one-line message (SceneError, ValueError) or is
valid, and then what it starts must not fail. A fixed seed: the same few hundred files every
run."""

import copy
import math

import numpy as np
import pytest
import yaml

from wallfriction import workflow as wf
from wallfriction.engine import SceneError, Simulation, SimulationError
from wallfriction.scenes.scenefile import example_scenes, scene_from_dict

ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]
VALUES = [None, "x", "1e-5", -1, 0, -0.0, 1, 2.5, 1e308, -1e308, 1e-308, math.nan, math.inf, -math.inf,
          [], {}, [1, 2], True]


def _paths(data, prefix=()):
    """Every key path (dict keys and list indices) of a nested document."""
    out = []
    if isinstance(data, dict):
        items = data.items()
    elif isinstance(data, list):
        items = enumerate(data)
    else:
        return out
    for k, v in items:
        out.append(prefix + (k,))
        out += _paths(v, prefix + (k,))
    return out


def _mutate(data, rng):
    """One to three edits: a value replaced (by a wrong type, a sign flip, NaN, a huge or tiny
    number) or a key deleted."""
    data = copy.deepcopy(data)
    for _ in range(int(rng.integers(1, 4))):
        paths = _paths(data)
        if not paths:
            break
        path = paths[int(rng.integers(len(paths)))]
        parent = data
        for k in path[:-1]:
            parent = parent[k]
        key = path[-1]
        if rng.random() < 0.2 and isinstance(parent, dict):
            del parent[key]
        elif rng.random() < 0.3 and type(parent[key]) in (int, float):
            parent[key] = -parent[key] * float(rng.choice([1, 10, 1e6]))
        else:
            parent[key] = copy.deepcopy(VALUES[int(rng.integers(len(VALUES)))])
    return data


def _scene_docs():
    return [(p.stem, yaml.safe_load(p.read_text())) for p in example_scenes()]


def test_mutated_scene_files_are_refused_cleanly_or_run():
    """300 mutated scenes: refused with SceneError, or built; a built one takes two steps
    (small steps, so that a valid scene cannot fail for a dt reason) without an exception
    other than SimulationError (a numerical breakdown it reports itself)."""
    rng = np.random.default_rng(2026)
    docs = _scene_docs()
    refused = ran = 0
    for k in range(300):
        name, doc = docs[k % len(docs)]
        data = _mutate(doc, rng)
        try:
            scene, settings, _run = scene_from_dict(data, source=f"{name}#{k}")
        except SceneError as err:
            assert "\n" not in str(err), str(err)
            refused += 1
            continue
        if len(scene.grains) > 2000:  # a mutated lattice count: valid, but too big for a test
            continue
        settings.max_sweeps = min(settings.max_sweeps, 200)
        sim = Simulation(scene, settings)
        try:
            for _ in range(2):
                sim.step(1e-4)
        except SimulationError:
            pass
        ran += 1
    assert refused > 100 and ran > 20  # both branches exercised


def _reduced_config():
    """The reduced config as Snakemake merges it with the studies on (ci.yaml sets
    studies: true): config.yaml, studies.yaml, then ci.yaml over both."""
    return wf.load_config([ROOT / "config.yaml", ROOT / "studies.yaml", ROOT / "tests/config/ci.yaml"])


def _validate(config):
    """The pipeline's check, then the studies' (rules/studies.smk)."""
    from wallfriction.studies import plan

    wf.validate_config(config)
    plan.validate_studies(config)


@pytest.mark.slow
def test_mutated_configs_are_refused_cleanly_or_valid_for_every_job():
    """300 mutated reduced configs: validate_config raises ValueError (one line, naming a key)
    or accepts; an accepted one must give every job valid inputs: each case's spec builds a
    CaseSpec whose steps and samples are positive, and every figure has its cases."""
    from wallfriction.settings import RUN_OPTIONS
    from wallfriction.simulate import CaseSpec

    rng = np.random.default_rng(15)
    base = _reduced_config()
    _validate(base)
    refused = accepted = 0
    for _ in range(300):
        config = _mutate(base, rng)
        try:
            _validate(config)
        except ValueError as err:
            assert "\n" not in str(err) and str(err).startswith("config"), str(err)
            refused += 1
            continue
        accepted += 1
        for cid in wf.run_ids(config):  # the realisations too
            spec = wf.case_spec(config, cid)
            for k in RUN_OPTIONS:
                spec.pop(k, None)
            warm, prod, every = CaseSpec(**spec).steps()
            assert warm >= 0 and prod >= every >= 1 and prod // every >= 2
        for number in range(1, 6):
            assert wf.figure_cases(config, number), f"figure {number} has no case"
        wf.packing_spec(config)
        assert all(wf.run_seed(config, r) != config["seed"] for r in wf.realisations(config))
    # both branches exercised: the realisations' checks (a configured case, another seed) refuse
    # more of the mutations since 2026-12-24: 16 of these 300 are accepted, 21 without the
    # section
    assert refused > 100 and accepted >= 10


@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_nan_and_inf_in_a_config_are_refused(bad):
    config = _reduced_config()
    config["simulate"]["dt_max"] = bad
    with pytest.raises(ValueError, match="simulate"):
        wf.validate_config(config)
