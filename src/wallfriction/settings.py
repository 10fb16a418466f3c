"""The numerical settings, each declared once: name, default, allowed range and meaning.

One table per level:

- ``SOLVER_OPTIONS``: the time step and the NLGS solver (``SolverSettings``, the engine's);
- ``CASE_OPTIONS``: one shear-cell case's run lengths and warm-up test (``CaseSpec``, the
  simulate step's), whose solver part is ``SOLVER_OPTIONS``' configurable rows.

The dataclasses, their range checks, the config schema's ``solver`` properties and the
``simulate`` properties named here are all made from these tables
(``workflow.config_schema`` fills them in), so a new solver option is one row here plus its
use in the engine. Pure Python: the Snakefile imports it at parse time through workflow.py.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass


@dataclass(frozen=True)
class Option:
    """One setting: its default, its JSON-schema range (``minimum``, ``exclusiveMaximum``, ...)
    and what it means. ``config``: whether the workflow config may set it."""

    type: type
    default: object
    description: str
    bounds: dict = dataclasses.field(default_factory=dict)
    config: bool = True
    config_bounds: dict = dataclasses.field(default_factory=dict)  # tighter, in the config only

    def schema(self, with_default: bool = True) -> dict:
        kind = {int: "integer", float: "number", bool: "boolean"}[self.type]
        out = {"type": kind, **self.bounds, **self.config_bounds, "description": self.description}
        if with_default:
            out["default"] = self.default
        return out

    def check(self, name: str, value) -> None:
        """ValueError when ``value`` is outside the option's range."""
        b = self.bounds
        bad = (("minimum" in b and value < b["minimum"]) or ("maximum" in b and value > b["maximum"])
               or ("exclusiveMinimum" in b and value <= b["exclusiveMinimum"])
               or ("exclusiveMaximum" in b and value >= b["exclusiveMaximum"]))
        if bad:
            raise ValueError(f"setting {name} = {value!r} is out of range ({_describe(b)})")


def _describe(bounds: dict) -> str:
    signs = {"minimum": ">=", "maximum": "<=", "exclusiveMinimum": ">", "exclusiveMaximum": "<"}
    return ", ".join(f"{signs[k]} {v:g}" for k, v in bounds.items())


SOLVER_OPTIONS: dict[str, Option] = {
    "tol": Option(float, 1.666e-4, "Quad convergence threshold of the NLGS solve (LMGC90's default "
                  "1.666e-4; config.yaml's 1e-3: docs/studies/accuracy_paper.md)",
                  {"exclusiveMinimum": 0.0}),
    "max_sweeps": Option(int, 1000, "cap on NLGS sweeps per step; a step at the cap is counted as "
                         "not converged", {"minimum": 1}),
    "theta": Option(float, 0.5, "theta of the Moreau-Jean scheme", {"minimum": 0.5, "maximum": 1.0}),
    "momentum": Option(float, 0.9, "heavy-ball factor after each sweep whose Quad fell, restarted when "
                       "it rises (engine/momentum.py; 0: plain NLGS)",
                       {"minimum": 0.0, "exclusiveMaximum": 1.0}),
    "active_every": Option(int, 0, "active-set schedule: one sweep in this many visits every contact "
                           "and tests convergence, the others only the contacts that changed by "
                           "more than active_scale tol times the rms |W P| when last visited "
                           "(engine/solver.py; 0: off, every sweep visits every contact; "
                           "docs/studies.md, 'Skipping converged contacts')",
                           {"minimum": 0}),
    "active_scale": Option(float, 0.2, "threshold of the active-set schedule, in units of tol times "
                           "the rms |W P| of the last full sweep", {"exclusiveMinimum": 0.0}),
    "slabs": Option(int, 2, "x slabs of the parallel sweep, swept at the same time on numba's "
                    "threads; results depend on the slab count, never on the threads (1: the "
                    "plain serial order)", {"minimum": 1}),
    "projection_slop": Option(float, 0.0, "position projection after each step: overlaps deeper "
                              "than this (d) are pushed back to it, positions only "
                              "(engine/projection.py; 0: off, the plain Moreau-Jean scheme). "
                              "Opt-in: at V~ = 0.1 it empties the overlap store but needs the "
                              "sweep cap every step from a sheared state (docs/studies.md, "
                              "'Slow shear in its steady state, against LAMMPS')", {"minimum": 0.0}),
    "projection_sweeps": Option(int, 50, "cap on the Gauss-Seidel sweeps of the position projection",
                                {"minimum": 1}),
    "projection_tol": Option(float, 1.0, "the projection's sweeps stop once none finds a contact "
                             "deeper than the slop by more than this share of it (engine/"
                             "projection.py); overlaps then stay within about (1 + this) slop. "
                             "At V~ = 0.1, 0.1 took the sweep cap and 208 CPU s per d against "
                             "1's 66, for the same overlap store (docs/studies.md)",
                             {"exclusiveMinimum": 0.0}),
    "warm_start": Option(bool, True, "start each solve from the previous step's impulses, matched "
                         "by pair", config=False),
    "alert": Option(float, 0.02, "contacts with a gap below this (d) enter the solver; raised "
                    "automatically to 2 h v_max so that no closing contact is missed",
                    {"minimum": 0.0}, config=False),
    "skin": Option(float, 0.25, "extra distance of the Verlet candidate lists (d)",
                   {"exclusiveMinimum": 0.0}, config=False),
    "adaptive_threads": Option(bool, True, "run each solve on all of numba's threads or on one, "
                               "whichever is measured faster per sweep now (engine/threads.py); "
                               "the results are the same", config=False),
}

# The shear-cell case (simulate.py): lengths in d of bottom-wall displacement. The defaults of
# the first five are the engine's historical ones (benchmarks rely on them); the workflow
# config must give them (config.yaml: the paper-scale study's values).
CASE_OPTIONS: dict[str, Option] = {
    "mu": Option(float, 0.5, "grain-grain and grain-bumpy-wall friction", {"minimum": 0.0}),
    "displacement_per_step": Option(float, 2e-3, "bottom-wall displacement per step: dt = min(this / V, "
                                    "dt_max); at most 0.1 d in the workflow, since the largest "
                                    "overlap grows as 0.45 V dt (the stability study goes beyond)",
                                    {"exclusiveMinimum": 0.0}, config_bounds={"maximum": 0.1}),
    "dt_max": Option(float, 2e-3, "cap on the time step", {"exclusiveMinimum": 0.0}),
    "warmup_displacement": Option(float, 100.0, "warm-up before measuring (the least, with "
                                  "steady_window)", {"minimum": 0.0}),
    "production_displacement": Option(float, 200.0, "length of the measurement window",
                                      {"exclusiveMinimum": 0.0}),
    "sample_displacement": Option(float, 2.0, "displacement between samples", {"exclusiveMinimum": 0.0}),
    "steady_window": Option(float, 0.0, "warm up until steady (steadiness.py): windows of this "
                            "displacement, compared pairwise; 0 = a fixed warm-up of "
                            "warmup_displacement. The output's attributes warmup_done_displacement "
                            "and warmup_steady (1 met, 0 not met at the cap) say what happened",
                            {"minimum": 0.0}),
    "steady_velocity_tol": Option(float, 0.02, "steady: the sidewall v_x profile (2 d slices) "
                                  "changes by at most this times V between two windows",
                                  {"exclusiveMinimum": 0.0}),
    "steady_top_tol": Option(float, 0.05, "steady: the mean top wall height changes by at most this "
                             "(d) between two windows", {"exclusiveMinimum": 0.0}),
    "steady_trend_windows": Option(int, 0, "steady: also no trend in the sidewall v_x profile "
                                   "over the last this many windows (5 blocks each; a slice's "
                                   "trend counts beyond its noise, 5 % false alarms over the "
                                   "slices, and beyond steady_relevant_drift of its own speed "
                                   "and 1e-3 V: steadiness.py); "
                                   "0 = off, so a warm-up is at least this many windows",
                                   {"minimum": 0}),
    "steady_relevant_drift": Option(float, 0.1, "steady, trend test: a slice's trend over the "
                                    "last steady_trend_windows windows counts only beyond this "
                                    "share of its own mean speed (and 1e-3 V)",
                                    {"exclusiveMinimum": 0.0}),
    "max_warmup_displacement": Option(float, 2000.0, "cap on a warm-up until steady",
                                      {"exclusiveMinimum": 0.0}),
}
# CASE_OPTIONS rows that the config's simulate section holds (mu is grain_friction there)
SIMULATE_KEYS = tuple(k for k in CASE_OPTIONS if k != "mu")
CASE_SOLVER_KEYS = tuple(k for k, o in SOLVER_OPTIONS.items() if o.config)
# what a case spec checks: its own rows and the configurable solver rows
_CASE_CHECKS = {**CASE_OPTIONS, **{k: SOLVER_OPTIONS[k] for k in CASE_SOLVER_KEYS}}


def _check_all(obj, table: dict) -> None:
    for name, opt in table.items():
        value = getattr(obj, name)
        if opt.type is int:
            if int(value) != value:
                raise ValueError(f"setting {name} = {value!r} is not a whole number")
            value = int(value)
            object.__setattr__(obj, name, value)
        opt.check(name, value)


def _fields(table: dict, keys) -> list:
    return [(k, table[k].type, dataclasses.field(default=table[k].default)) for k in keys]


class _SolverChecks:
    def __post_init__(self):
        _check_all(self, SOLVER_OPTIONS)


SolverSettings = dataclasses.make_dataclass(
    "SolverSettings", _fields(SOLVER_OPTIONS, SOLVER_OPTIONS), bases=(_SolverChecks,),
    namespace={"__doc__": "Numerical settings of the time step and of the NLGS solver: one field per "
                          "row of settings.SOLVER_OPTIONS (its description and range)."})
SolverSettings.__module__ = __name__


def step_dt(V: float, displacement_per_step: float, dt_max: float) -> float:
    """A case's time step: the bottom wall moves ``displacement_per_step`` a step, at most
    ``dt_max``."""
    return min(displacement_per_step / V, dt_max)


def run_steps(V: float, displacement_per_step: float, dt_max: float, warmup_displacement: float,
              production_displacement: float, sample_displacement: float) -> tuple[float, int, int, int]:
    """(dt, warm-up steps, production steps, steps between samples) of a case: dt =
    ``step_dt``, and every length rounded to whole steps."""
    dt = step_dt(V, displacement_per_step, dt_max)
    disp = V * dt
    every = max(1, round(sample_displacement / disp))
    n_samples = max(1, round(production_displacement / (every * disp)))
    return dt, round(warmup_displacement / disp), n_samples * every, every


def spec_digest(fields: dict) -> str:
    """What a checkpoint is keyed by: a case's fields, every one (a new option changes it:
    ``same_case`` tells whether a run of an older version, without it, is the same case)."""
    return hashlib.sha256(json.dumps(fields, sort_keys=True).encode()).hexdigest()[:16]


def case_defaults() -> dict:
    """{field: default} for every CaseSpec field that has one."""
    return {f.name: f.default for f in dataclasses.fields(CaseSpec)
            if f.default is not dataclasses.MISSING}


# Options taken out of the engine, each with the value at which it did nothing: a recorded spec
# holding one at that value ran what the engine runs now. Over-relaxation and Anderson mixing,
# 2026-12-24 (the last commit with them, bf9879b, is tagged solver-variants-2026-12-24);
# anderson_every did nothing without anderson_depth.
RETIRED_OPTIONS = {"omega": 1.0, "anderson_depth": 0}
RETIRED_NOTE = ("retired: over-relaxation and Anderson mixing lost to momentum (docs/engine.md, "
                "'Accelerators that lost'); the last code with them is commit bf9879b (git "
                "tag solver-variants-2026-12-24)")
# options that act only when another is on: (the option, the switch, the switch's off value)
INERT_UNLESS = (("anderson_every", "anderson_depth", 0), ("projection_sweeps", "projection_slop", 0.0),
                ("projection_tol", "projection_slop", 0.0), ("active_scale", "active_every", 0))


def effective(spec: dict) -> dict:
    """A case spec as the engine runs it: every option, those it lacks at their defaults (an
    option is added with the default that keeps the old behaviour, so a run of a version
    without it ran that), and none that cannot act in it (a retired option at its no-op value;
    an option whose switch is off, e.g. projection_tol without the projection)."""
    out = {**case_defaults(), **spec}
    for name, switch, off in INERT_UNLESS:
        if out.get(switch, off) == off:
            out.pop(name, None)
    for name, noop in RETIRED_OPTIONS.items():
        if out.get(name, noop) == noop:
            out.pop(name, None)
    return out


def same_case(ran: dict, wanted: dict) -> bool:
    """Whether a recorded spec (a checkpoint's, a shipped state's or profile's) is the spec
    ``wanted``: the same once both are read as the engine runs them (:func:`effective`)."""
    return effective(ran) == effective(wanted)


def is_recorded_case(held: str, stored: dict | None, wanted: dict) -> bool:
    """Whether a checkpoint of digest ``held``, which holds the spec ``stored`` (None for one
    written before 2026-12-17, which holds none), is one of the case spec ``wanted``. The
    stored spec counts only where it is the one digested."""
    if held == spec_digest(wanted):
        return True
    return stored is not None and spec_digest(stored) == held and same_case(stored, wanted)


# keys of a simulate job's spec that are run_case's options, not part of the case (its digest)
RUN_OPTIONS = ("progress_seconds", "checkpoint_seconds", "on_failed_balance", "max_nonconverged_share")


class _CaseMethods:
    def __post_init__(self):
        _check_all(self, _CASE_CHECKS)

    @property
    def dt(self) -> float:
        return self._run_steps()[0]

    def steps(self) -> tuple[int, int, int]:
        """(warm-up steps, production steps, steps between samples)."""
        return self._run_steps()[1:]

    def _run_steps(self):
        return run_steps(self.V, self.displacement_per_step, self.dt_max, self.warmup_displacement,
                         self.production_displacement, self.sample_displacement)

    def warmup_bounds(self) -> tuple[int, int, int]:
        """(least, most, window) warm-up steps; all three equal the fixed warm-up without a
        steadiness test. ``least`` is the shortest warm-up the run can end with: the test
        compares a window with the one before and its trend test looks at the last
        ``steady_trend_windows``, so it cannot hold before max(2, K) windows."""
        dt, n_warm, _, _ = self._run_steps()
        if self.steady_window <= 0:
            return n_warm, n_warm, n_warm
        disp = self.V * dt
        window = max(1, round(self.steady_window / disp))
        least = max(n_warm, max(2, self.steady_trend_windows) * window)
        most = max(n_warm, round(self.max_warmup_displacement / disp))
        return least, most, window

    @classmethod
    def from_job(cls, spec: dict) -> tuple:
        """A simulate job's spec (the workflow's ``case_spec``, or a study's run) as (the case,
        its run options: ``RUN_OPTIONS``, which are not part of the case or its digest)."""
        spec = dict(spec)
        options = {k: spec.pop(k) for k in RUN_OPTIONS if k in spec}
        return cls(**spec), options

    def solver_settings(self):
        """The engine's SolverSettings of this case (the engine-only rows at their defaults)."""
        return SolverSettings(**{k: getattr(self, k) for k in CASE_SOLVER_KEYS})

    def digest(self) -> str:
        return spec_digest(self.__dict__)


CaseSpec = dataclasses.make_dataclass(
    "CaseSpec",
    [("case", str), ("V", float), ("M", float), ("mu_pw", float)]
    + _fields(CASE_OPTIONS, CASE_OPTIONS) + _fields(SOLVER_OPTIONS, CASE_SOLVER_KEYS),
    bases=(_CaseMethods,),
    namespace={"__doc__": "What defines one case: its (V~, M~, mu_pw), then one field per row of "
                          "settings.CASE_OPTIONS and of the configurable SOLVER_OPTIONS."})
CaseSpec.__module__ = __name__
