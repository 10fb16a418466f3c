"""One shear-cell case: warm-up, production, raw records, checkpoints.

Lengths are measured in bottom-wall displacement (units of d). The time step follows from the
case: ``dt = min(displacement_per_step / V, dt_max)``. The run has a warm-up of
``warmup_displacement``, then a production window of ``production_displacement`` with one sample
every ``sample_displacement``.

Raw records (one NetCDF per case, float32 where the precision suffices), per sample:
grain positions and velocities; per-grain contact moments m_i = sum_c (x_c - x_i) (x) f_c
(components xx, yy, zz, xz; the contact stress of a region is -sum m_i / volume, compression
positive); the sidewall contacts as a ragged list (grain, wall, contact point, force on the
wall); ``bottom_slip``. Per step: top wall height and velocity, bottom-wall force, solver
statistics. Nothing else is recorded: angular velocities and grain-grain contacts are not
needed by the reductions.

Long runs: a progress line every ``progress_seconds``; a checkpoint (simulation state and the
records so far) every ``checkpoint_seconds``, written atomically; a run started with an existing
checkpoint of the same case resumes from it and ends with the same file as an uninterrupted run
(same thread count). The output appears only once complete; the checkpoint is then removed.
A run that goes unstable (NaN) stops with SimulationError and leaves ``{out}.failed.npz`` (the
state, the records so far and the error) instead of an output.
"""

from __future__ import annotations

import json
import math
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np
import xarray as xr

from wallfriction import observe
from wallfriction.engine import Simulation, SimulationError
from wallfriction.engine.step import STEP_FIELDS
from wallfriction.io.atomic import atomic_path, check_writable
from wallfriction.io.cf import conform
from wallfriction.io.checkpoint import read_checkpoint
from wallfriction.io.packing import write_packing
from wallfriction.io.provenance import provenance_attrs, source_commit
from wallfriction.io.stopping import StopRequested, stop_requests
from wallfriction.reduce.profiles import production_record
from wallfriction.scenes import shear_cell
from wallfriction.scenes import walls as wall_constructions
from wallfriction.settings import CaseSpec, is_recorded_case
from wallfriction.steadiness import WINDOW_LOG_COLUMNS, WINDOW_PROFILE_ROWS, SteadinessTest, trend_rule


def build_case(spec: CaseSpec, packing) -> Simulation:
    """The case's simulation from a prepared packing (a mapping of arrays)."""
    scene = shear_cell.scene_from_packing(packing, spec.mu, spec.mu_pw, V=spec.V, M=spec.M)
    return Simulation(scene, spec.solver_settings())


class Records:
    """Growing record buffers, convertible to and from flat arrays (for checkpoints)."""

    PER_STEP = tuple(STEP_FIELDS) + ("top_z", "top_vz", "bottom_fx", "bottom_fz", "top_fx", "top_fz",
                              "side_fx", "side_fz", "momentum_x", "kinetic_energy", "potential_energy")

    def __init__(self):
        self.step = {k: [] for k in self.PER_STEP}
        self.samples = {"time": [], "position": [], "velocity": [], "contact_moment": [],
                        "bottom_slip": [], "n_side": []}
        self.side = {"grain": [], "wall": [], "point": [], "force": []}
        self.warmup_steps = -1  # decided when the warm-up ends (-1: still warming up)
        self.steady_met = False
        self.steadiness = None  # SteadinessTest of a warm-up until steady
        # cost of the processes before this one (a run resumed from checkpoints, possibly
        # several times: SLURM limits, a session's end), so that the file states the whole cost
        self.cpu_seconds_before = 0.0
        self.wall_seconds_before = 0.0
        self.parts_before = 0
        # the source commit of each process before this one, oldest first ("unknown" for a part
        # run by a version before 2026-12-24): a run resumed across commits states every one
        self.part_commits_before: list[str] = []

    def add_step(self, sim: Simulation, rep) -> None:
        """The per-step record of the step just taken (``rep`` its StepReport)."""
        bottom, top = shear_cell.BOTTOM_WALL, shear_cell.TOP_WALL
        for k in STEP_FIELDS:
            self.step[k].append(float(getattr(rep, k)))
        self.step["top_z"].append(float(sim.wall_disp[top, 2]))
        self.step["top_vz"].append(float(sim.wall_v[top, 2]))
        self.step["bottom_fx"].append(float(sim.wall_force[bottom, 0]))
        self.step["bottom_fz"].append(float(sim.wall_force[bottom, 2]))
        self.step["top_fx"].append(float(sim.wall_force[top, 0]))
        self.step["top_fz"].append(float(sim.wall_force[top, 2]))
        self.step["side_fx"].append(float(sim.plane_force[:, 0].sum()))
        self.step["side_fz"].append(float(sim.plane_force[:, 2].sum()))
        self.step["momentum_x"].append(float(sim.mass @ sim.v[:, 0]))
        self.step["kinetic_energy"].append(sim.kinetic_energy())
        self.step["potential_energy"].append(potential_energy(sim))

    def add_sample(self, sim: Simulation) -> None:
        """One sample of the state after the last step (observe.py)."""
        side = observe.plane_contacts(sim)  # the shear cell's planes are its two sidewalls
        self.side["grain"].append(side["grain"].astype(np.int32))
        self.side["wall"].append(side["plane"].astype(np.int8))
        self.side["point"].append(side["point"].astype(np.float32))
        self.side["force"].append(side["force"].astype(np.float32))
        self.samples["n_side"].append(len(side["grain"]))
        slip = observe.wall_slip(sim, shear_cell.BOTTOM_WALL) if sim.n_walls else float("nan")
        self.samples["bottom_slip"].append(slip)
        self.samples["time"].append(sim.time)
        self.samples["position"].append(sim.x.astype(np.float32))
        self.samples["velocity"].append(sim.v.astype(np.float32))
        self.samples["contact_moment"].append(observe.contact_moments(sim).astype(np.float32))

    def to_arrays(self) -> dict:
        out = {f"step_{k}": np.asarray(v, float) for k, v in self.step.items()}
        for k, v in self.samples.items():
            out[f"sample_{k}"] = np.asarray(v)
        for k, v in self.side.items():
            empty = np.zeros((0,) if k in ("grain", "wall") else (0, 3))
            out[f"side_{k}"] = np.concatenate(v) if v else empty
        out["warmup_steps"] = np.array(self.warmup_steps)
        out["steady_met"] = np.array(self.steady_met)
        if self.steadiness is not None:
            out.update(self.steadiness.to_arrays())
        return out

    @classmethod
    def from_arrays(cls, d) -> Records:
        r = cls()
        for k in r.step:
            r.step[k] = list(d[f"step_{k}"])
        for k in r.samples:
            r.samples[k] = list(d[f"sample_{k}"])
        counts = np.asarray(d["sample_n_side"], int)
        bounds = np.concatenate([[0], np.cumsum(counts)])
        for k in r.side:
            arr = d[f"side_{k}"]
            r.side[k] = [arr[bounds[s]:bounds[s + 1]] for s in range(len(counts))]
        r.warmup_steps = int(d["warmup_steps"])
        r.steady_met = bool(d["steady_met"])
        # the cost so far, which _write_checkpoint adds (absent from checkpoints written before
        # 2026-12-16)
        if "cpu_seconds_before" in d:
            r.cpu_seconds_before = float(d["cpu_seconds_before"])
            r.wall_seconds_before = float(d["wall_seconds_before"])
            r.parts_before = int(d["parts_before"])
        held = [str(c) for c in np.atleast_1d(d["part_commits"])] if "part_commits" in d else []
        r.part_commits_before = ["unknown"] * (r.parts_before - len(held)) + held
        return r


# the share of production steps that may end at the sweep cap before the job fails: the
# archived N = 10000 cases reach at most 0.085 % (V1_M0.2_mu0.3), a case at mu_pw = 2 6.9 %
MAX_NONCONVERGED_SHARE = 0.01


def convergence(ds) -> tuple[float, float]:
    """(share of the production's steps not converged, their largest natural-map residual)."""
    first = production_record(ds.attrs)
    converged, residual = ds["converged"].values[first:], ds["residual"].values[first:]
    if converged.size == 0:
        return 0.0, 0.0
    return float(1.0 - converged.mean()), float(residual.max())


def run_case(spec: CaseSpec, packing, out, checkpoint=None, progress_seconds: float = 60.0,
             checkpoint_seconds: float = 600.0, log=print, provenance: dict | None = None,
             stop_after_steps: int | None = None, on_failed_balance: str = "stop",
             max_nonconverged_share: float = MAX_NONCONVERGED_SHARE,
             final_state=None) -> Path | None:
    """Run one case to completion (or ``stop_after_steps``, for tests); returns ``out``.
    ``final_state``: also write the end state as a packing file (another run, or the LAMMPS
    reference, then starts from this sheared state). The balances and the production's share of
    steps that hit the sweep cap (``max_nonconverged_share``) are checked at the end; a failed
    check stops the job unless ``on_failed_balance`` is "keep_going"."""
    out = Path(out)
    check_writable(out)  # before the run, not after its last step
    sim = build_case(spec, packing)
    _, n_prod, every = spec.steps()
    warm_least, warm_most, window = spec.warmup_bounds()
    rec = _new_records(spec, sim)
    ckpt = Path(checkpoint) if checkpoint else None
    if ckpt and ckpt.exists():
        resumed = _resume(ckpt, spec, sim, log)
        if resumed is None:
            sim = build_case(spec, packing)  # a failed load may have changed part of the state
        else:
            rec = resumed
            log(f"{spec.case}: resumed from {ckpt} at step {sim.steps_done}")
    h = spec.dt
    t_start = time.perf_counter()
    cpu_start = time.process_time()
    last_log = last_ckpt = t_start
    steps_at_start = sim.steps_done
    before = (rec.cpu_seconds_before, rec.wall_seconds_before, rec.parts_before)
    # this process's commit, taken now: the output states the code that ran, not what the
    # checkout holds when the run ends hours later (provenance_attrs reads the cached value)
    rec.part_commits_before = rec.part_commits_before + [source_commit()]

    def cost_so_far():  # (CPU s, wall s, processes) of the whole run, this process included
        return (before[0] + time.process_time() - cpu_start,
                before[1] + time.perf_counter() - t_start, before[2] + 1)

    # a signal (SIGINT, SIGTERM: SLURM's time limit) stops the run after the step, with its
    # checkpoint written (io/stopping.py)
    with stop_requests() as stop:
        while rec.warmup_steps < 0 or sim.steps_done < rec.warmup_steps + n_prod:
            total = (rec.warmup_steps if rec.warmup_steps >= 0 else warm_most) + n_prod
            try:
                rep = sim.step(h)
            except SimulationError as err:
                diag = out.with_name(out.stem + ".failed.npz")
                _write_checkpoint(diag, spec, sim, rec, cost_so_far(), error=str(err))
                raise SimulationError(f"{spec.case}: {err}; state and records so far in {diag}") from err
            rec.add_step(sim, rep)
            s = sim.steps_done
            if rec.warmup_steps < 0:
                _warmup_step(rec, sim, s, warm_least, warm_most, window, spec, log)
            elif s > rec.warmup_steps and (s - rec.warmup_steps) % every == 0:
                rec.add_sample(sim)
            now = time.perf_counter()
            if now - last_log >= progress_seconds or s == rec.warmup_steps + n_prod:
                rate = (s - steps_at_start) * h * spec.V / (now - t_start)
                eta = (total - s) * h * spec.V / rate if rate > 0 else math.inf
                log(f"{spec.case}: displacement {s * h * spec.V:.1f}/{total * h * spec.V:.1f} d, "
                    f"{rate:.3g} d/s, ETA {eta / 60:.1f} min, sweeps {rep.sweeps}, "
                    f"residual {rep.residual:.1e}, top z {sim.wall_disp[1, 2]:+.3f}")
                last_log = now
            if ckpt and (now - last_ckpt >= checkpoint_seconds):
                _write_checkpoint(ckpt, spec, sim, rec, cost_so_far())
                last_ckpt = now
            if stop_after_steps is not None and s - steps_at_start >= stop_after_steps:
                if ckpt:
                    _write_checkpoint(ckpt, spec, sim, rec, cost_so_far())
                return None
            if stop.requested:
                if ckpt:
                    _write_checkpoint(ckpt, spec, sim, rec, cost_so_far())
                where = f"checkpoint {ckpt} written" if ckpt else "no checkpoint file given"
                log(f"{spec.case}: stopped at step {s}/{total} on signal {stop.signum} ({where})")
                raise StopRequested(stop.signum, f"{spec.case}: stopped at step {s}/{total} ({where})")
    ds = records_dataset(sim, rec, V=spec.V, M=spec.M, mu_pw=spec.mu_pw, dt=spec.dt,
                         warmup_steps=rec.warmup_steps, sample_every=every)
    ds.attrs.update(_warmup_attrs(spec, rec))
    ds = ds.assign(_warmup_profiles(spec, rec))
    if ds.attrs["warmup_steady"] == 0:
        log(f"{spec.case}: WARNING the warm-up ended at its cap of {spec.max_warmup_displacement:g} d "
            "without meeting the steadiness test (attribute warmup_steady = 0)")
    # cost of this process's part of the run (the steps after resuming: the rate the cost model
    # uses), and of the whole run, over every process that took part
    cpu_total, wall_total, parts = cost_so_far()
    ds.attrs.update(cpu_seconds=cpu_total - before[0], wall_seconds=wall_total - before[1],
                    steps_timed=sim.steps_done - steps_at_start, cpu_seconds_total=cpu_total,
                    wall_seconds_total=wall_total, run_parts=parts,
                    run_part_commits=", ".join(rec.part_commits_before))
    ds.attrs.update(provenance_attrs(case=spec.case, case_spec=json.dumps(spec.__dict__),
                                     **(provenance or {})))
    ds.attrs.update(wall_constructions.packing_wall_attrs(packing))
    conform(ds, title=f"Raw records of the shear-cell case {spec.case}")
    for k, v in drift(ds).items():
        ds.attrs[f"drift_{k}"] = v
    log(f"{spec.case}: drift " + ", ".join(f"{k} = {v:.3g}" for k, v in drift(ds).items()))
    from wallfriction.analysis.balance import check_balances, limit_text

    failed = []
    share, worst = convergence(ds)
    ds.attrs["solver_nonconverged_share"] = share
    if share > 0.0:
        line = (f"{100 * share:.3g} % of the production's steps hit the sweep cap of "
                f"{spec.max_sweeps} (worst residual {worst:.2g}, tol {spec.tol:g}; "
                f"simulate.max_nonconverged_share {max_nonconverged_share:g})")
        log(f"{spec.case}: WARNING {line}" + ("  <-- OFF" if share > max_nonconverged_share else ""))
        if share > max_nonconverged_share:
            failed.append(line)
    for name, value, tol, ok in check_balances(ds, spec.V, sim.wall_mass[1], -sim.gravity[2]):
        ds.attrs[f"balance_{name}"] = value
        log(f"{spec.case}: balance {name} = {value:.3g} ({limit_text(name, tol)})"
            + ("" if ok else "  <-- OFF"))
        if not ok:
            failed.append(f"{name} = {value:.3g} ({limit_text(name, tol)})")
    if failed and on_failed_balance != "keep_going":
        kept = out.with_name(out.stem + ".failed_balance.nc")
        with atomic_path(kept) as tmp:
            ds.to_netcdf(tmp, engine="netcdf4", encoding=_encoding(ds))
        raise SimulationError(f"{spec.case}: a check failed: {'; '.join(failed)}; records in "
                              f"{kept} (simulate.on_failed_balance: keep_going writes the output anyway)")
    if final_state is not None:
        # the state says how it was reached: the warm-up's test and windows, and the run's cost
        attrs = provenance_attrs(state_of=spec.case, case_spec=json.dumps(spec.__dict__), time=sim.time,
                                 displacement=sim.steps_done * spec.dt * spec.V,
                                 steps_done=sim.steps_done, **(provenance or {}))
        attrs.update({k: v for k, v in ds.attrs.items() if k.startswith("warmup_")
                      or k in ("cpu_seconds_total", "wall_seconds_total", "run_parts", "run_part_commits")})
        write_packing(shear_cell.packing_from_state(sim, packing), final_state, attrs)
    with atomic_path(out) as tmp:
        ds.to_netcdf(tmp, engine="netcdf4", encoding=_encoding(ds))
    if ckpt and ckpt.exists():
        ckpt.unlink()
    return out


def state_from_checkpoint(checkpoint, packing, out, spec: dict | None = None,
                          provenance: dict | None = None, log=print) -> Path:
    """Write the state held in a case's checkpoint as a packing file, so that other runs (a
    study's settings, the LAMMPS reference) start from a state that case has already sheared
    into, without running it again. ``spec``: the case's spec as the run was given it (needed
    only for checkpoints written before 2026-12-17, which do not hold it). A checkpoint of
    other settings is refused; one whose warm-up has not met the steadiness test is written
    with ``warmup_steady`` 0 and a warning."""
    ckpt, out = Path(checkpoint), Path(out)
    if not ckpt.exists():
        raise FileNotFoundError(f"{ckpt}: no such checkpoint")
    with np.load(ckpt) as d:
        held, stored = str(d["digest"]), (str(d["spec"]) if "spec" in d.files else None)
    if spec is None:
        if stored is None:
            raise ValueError(f"{ckpt} does not hold its case's spec: give it (--spec)")
        spec = json.loads(stored)
    case, options = CaseSpec.from_job(spec)
    given = {k: v for k, v in spec.items() if k not in options}
    # a run of an older version, with fewer options, has the digest of the spec it was given
    # (the workflow gives every option of its version); the options added since are at their
    # defaults, which keep the old behaviour
    if not (is_recorded_case(held, given, case.__dict__)
            or is_recorded_case(held, json.loads(stored or "null"), case.__dict__)):
        raise ValueError(f"{ckpt} is a checkpoint of other settings than the spec given for "
                         f"{case.case}")
    sim = build_case(case, packing)
    # read a private copy: a checkpoint that fails to load is set aside as .corrupt, and this
    # one may belong to a run still going
    with tempfile.TemporaryDirectory(dir=out.parent) as tmp:
        copy = Path(tmp, ckpt.name)
        shutil.copyfile(ckpt, copy)
        rec = _resume(copy, case, sim, log, digest=held)
    if rec is None:
        raise ValueError(f"{ckpt} cannot be loaded into {case.case}")
    disp = sim.steps_done * case.dt * case.V
    steady = int(rec.warmup_steps >= 0 and rec.steady_met)
    if not steady:
        log(f"{case.case}: WARNING the checkpoint at {disp:.1f} d has not met the steadiness test")
    attrs = dict(state_of=case.case, case_spec=json.dumps(case.__dict__), time=sim.time,
                 displacement=disp, steps_done=sim.steps_done, checkpoint=str(ckpt),
                 warmup_steady=steady,
                 warmup_done_displacement=(rec.warmup_steps * case.dt * case.V
                                           if rec.warmup_steps >= 0 else -1.0))
    write_packing(shear_cell.packing_from_state(sim, packing), out,
                  provenance_attrs(**attrs, **(provenance or {})))
    log(f"{case.case}: state at {disp:.1f} d (step {sim.steps_done}) written to {out}")
    return out


def checkpoint_steadiness(checkpoint, spec: dict | None = None) -> tuple[CaseSpec, SteadinessTest, dict]:
    """(case, its warm-up's steadiness test as the checkpoint holds it, the checkpoint's arrays
    but the records). It only reads the file (a running job's is whole: it is written
    atomically). ``spec`` as for state_from_checkpoint."""
    with np.load(checkpoint) as f:
        d = {k: f[k] for k in f.files if not k.startswith(("sample_", "step_", "side_"))}
    if spec is None:
        if "spec" not in d:
            raise ValueError(f"{checkpoint} does not hold its case's spec: give it (--spec)")
        spec = json.loads(str(d["spec"]))
    case, _ = CaseSpec.from_job(spec)
    if case.steady_window <= 0 or "steady_acc_v" not in d:
        raise ValueError(f"{checkpoint}: {case.case} has a fixed warm-up (no steadiness test)")
    test = _steadiness_test(case, z_max=len(d["steady_acc_v"]) * SteadinessTest.slice_width)
    test.load_arrays(d)
    return case, test, d


def _steadiness_test(spec: CaseSpec, z_max: float) -> SteadinessTest:
    return SteadinessTest(V=spec.V, z_max=z_max, velocity_tol=spec.steady_velocity_tol,
                          top_tol=spec.steady_top_tol, trend_windows=spec.steady_trend_windows,
                          relevant_drift=spec.steady_relevant_drift,
                          window_steps=spec.warmup_bounds()[2])


def warmup_progress(checkpoint, spec: dict | None = None, heights=None) -> str:
    """How a running case's warm-up approaches steadiness, read from its checkpoint (which is
    written atomically, so a running job's is whole; it is only read): where the run is, every
    window's test, and the sidewall v_x / V of the trend test's blocks over its last windows at
    ``heights`` (d; default every third slice), to see whether a slow creep or a forming plug
    is still speeding up. ``spec`` as for state_from_checkpoint."""
    case, test, d = checkpoint_steadiness(checkpoint, spec)
    steps = int(d["state_scalars"][2])
    per_step = case.dt * case.V
    warm = int(d["warmup_steps"])
    lines = [f"{case.case}: {steps * per_step:.5g} d of bottom-wall travel (step {steps}), "
             + (f"in production since {warm * per_step:.5g} d (warm-up "
                f"{'met the test' if bool(d['steady_met']) else 'ended at its cap, unsteady'})"
                if warm >= 0 else f"warming up: {test.windows} windows of "
                f"{case.steady_window:g} d closed, at most {case.max_warmup_displacement:g} d")]
    lines.append(f"window  end d  profile change (V, tol {case.steady_velocity_tol:g})  top wall "
                 f"(d, tol {case.steady_top_tol:g})  trend: slices flagged (beyond "
                 f"{100 * case.steady_relevant_drift:g} % of speed), largest (%)")
    rows = list(enumerate(test.window_log, 1))
    if "steady_window_log" not in d and test.windows:  # by a version before the window log
        lines.append("(earlier windows: in the run's log)")
        rows = [(test.windows, (test.last_velocity_change, test.last_top_change,
                                test.last_trend_flagged, test.last_trend_relative))]
    # a run resumed from such a version's checkpoint logs its later windows only (NaN rows)
    unrecorded = {k for k, row in rows if np.isnan(row).all()}
    if unrecorded:
        lines.append(f"(windows {min(unrecorded)}-{max(unrecorded)}: not recorded, by a version "
                     "before the window log; in the run's log)")
        rows = [(k, row) for k, row in rows if k not in unrecorded]
    for k, (dv, dz, flagged, rel) in rows:
        trend = ("off" if case.steady_trend_windows <= 0 else "not enough windows" if flagged < 0
                 else f"{int(flagged)}, {100 * rel:.0f}")
        lines.append(f"{k:6d} {k * case.steady_window:6.5g}  {dv:30.3g}  {dz:16.3g}  {trend}")
    hist = test.block_history()
    if len(hist["block_end"]):
        seen = np.isfinite(hist["vx"]).any(0)
        cols = (np.flatnonzero(seen)[::3] if heights is None else
                np.unique([int(np.argmin(np.abs(hist["z"] - h))) for h in heights]))
        lines.append(f"sidewall v_x / V per block of {case.steady_window / test.blocks_per_window:g} d "
                     f"(the trend test's), last {case.steady_trend_windows} windows")
        lines.append(" end d " + "".join(f"  z={hist['z'][c]:<5g}" for c in cols))
        for end, row in zip(hist["block_end"], hist["vx"], strict=True):
            lines.append(f"{end * case.steady_window:6.5g} " + "".join(f"  {row[c]:7.4f}" for c in cols))
    return "\n".join(lines)


def _new_records(spec: CaseSpec, sim: Simulation) -> Records:
    rec = Records()
    if spec.steady_window <= 0:
        rec.warmup_steps = spec.steps()[0]  # a fixed warm-up
    else:
        rec.steadiness = _steadiness_test(spec, z_max=float(sim.x[:, 2].max()) + 10.0)
    return rec


def _warmup_step(rec: Records, sim: Simulation, s: int, least: int, most: int, window: int,
                 spec: CaseSpec, log) -> None:
    """Feed the steadiness test and end the warm-up when it is due."""
    test = rec.steadiness
    test.add_step(float(sim.wall_disp[shear_cell.TOP_WALL, 2]))
    if s % max(1, window // 50) == 0:  # 50 looks at the sidewall grains per window
        g = np.unique(observe.plane_contacts(sim)["grain"])
        test.add_sample(sim.x[g, 2], sim.v[g, 0])
    if s % window == 0:
        steady = test.end_window()
        log(f"{spec.case}: warm-up window {test.windows} at {s * spec.dt * spec.V:.0f} d: sidewall "
            f"profile change {test.last_velocity_change:.3g} V (tol {test.velocity_tol:g}), top wall "
            f"{test.last_top_change:.3g} d (tol {test.top_tol:g})" + test.trend_text()
            + (", steady" if steady else ""))
        if (steady and s >= least) or s >= most:
            rec.warmup_steps, rec.steady_met = s, steady
    elif s >= most:
        rec.warmup_steps, rec.steady_met = s, False


def _warmup_attrs(spec: CaseSpec, rec: Records) -> dict:
    disp = rec.warmup_steps * spec.dt * spec.V
    # least: warmup_displacement, or the windows the test needs
    least, _, window_steps = spec.warmup_bounds()
    # warmup_steady: 1 the test was met, 0 it was not (the cap ended the warm-up), -1 no test
    steady = -1 if rec.steadiness is None else int(rec.steady_met)
    out = {"warmup_done_displacement": disp, "warmup_steady": steady,
           "warmup_test": ("fixed warm-up (no steadiness test)" if rec.steadiness is None else
                           f"windows of {spec.steady_window:g} d: sidewall v_x profile change <= "
                           f"{spec.steady_velocity_tol:g} V in every 2 d slice and top wall height "
                           f"change <= {spec.steady_top_tol:g} d between consecutive windows"
                           + (", and " + trend_rule(spec.steady_trend_windows, spec.steady_relevant_drift)
                              if spec.steady_trend_windows > 0 else "") + "; at "
                           f"least {least * spec.dt * spec.V:g} d, at most "
                           f"{spec.max_warmup_displacement:g} d")}
    if rec.steadiness is not None:
        out["warmup_windows"] = rec.steadiness.windows
        out["warmup_last_velocity_change"] = rec.steadiness.last_velocity_change
        out["warmup_last_top_change"] = rec.steadiness.last_top_change
        if rec.steadiness.trend_windows > 0:
            out["warmup_last_trend_flagged"] = rec.steadiness.last_trend_flagged
            out["warmup_last_trend_relative"] = rec.steadiness.last_trend_relative
        # every window's test (NaN: not recorded, by a version before the window log)
        log = rec.steadiness.window_log
        out["warmup_window_end_displacement"] = window_steps * spec.dt * spec.V * np.arange(1, len(log) + 1)
        columns = WINDOW_LOG_COLUMNS if rec.steadiness.trend_windows > 0 else WINDOW_LOG_COLUMNS[:2]
        for k, name in enumerate(columns):
            out[f"warmup_window_{name}"] = log[:, k]
    return out


def _warmup_profiles(spec: CaseSpec, rec: Records) -> dict:
    """The warm-up's sidewall profile of every window (SteadinessTest.window_profiles) as
    variables over (warmup_window, warmup_slice); none for a fixed warm-up."""
    test = rec.steadiness
    if test is None:
        return {}
    p = test.window_profiles
    z = (np.arange(p.shape[2]) + 0.5) * test.slice_width
    end = spec.warmup_bounds()[2] * spec.dt * spec.V * np.arange(1, len(p) + 1)
    coords = {"warmup_window_end": ("warmup_window", end, {"units": "d", "long_name":
                                    "bottom-wall travel at the window's end"}),
              "warmup_slice_z": ("warmup_slice", z, {"units": "d", "long_name":
                                 "height of the slice's centre above z = 0 (grain centres)"})}
    what = {"vx": ("mean v_x of the grains with a sidewall contact, NaN where looked at fewer "
                   f"than {test.min_samples} times (NaN rows: not recorded, by a version before "
                   "2026-12-24)", "sqrt(g d)"),
            "vx2": ("mean v_x^2 of the same grains (T_x = vx2 - vx^2)", "g d"),
            "looks": ("grains counted in the slice over the window's looks", "1")}
    out = {}
    for k, name in enumerate(WINDOW_PROFILE_ROWS):
        long_name, units = what[name]
        out[f"warmup_profile_{name}"] = xr.DataArray(
            p[:, k], dims=("warmup_window", "warmup_slice"), coords=coords,
            attrs={"long_name": long_name, "units": units})
    return out


def _resume(ckpt: Path, spec: CaseSpec, sim: Simulation, log, digest: str | None = None
            ) -> Records | None:
    """Load a checkpoint into ``sim``; returns its records, or None (start from the packing)
    when it is for other settings or cannot be read (io/checkpoint.py: set aside as .corrupt)."""
    def load(d):
        rec = Records.from_arrays(d)
        fresh = _new_records(spec, sim)
        rec.steadiness = fresh.steadiness
        if rec.steadiness is not None:
            rec.steadiness.load_arrays(d)
        sim.load_state_dict({k[6:]: v for k, v in d.items() if k.startswith("state_")})
        return rec

    return read_checkpoint(ckpt, digest or checkpoint_digest(ckpt, spec), spec.case, log, load)


def checkpoint_digest(ckpt: Path, spec: CaseSpec) -> str:
    """The digest under which ``ckpt`` is this case's: its own where it was written for
    ``spec``, by this version or by an older one whose spec lacked options added since (at
    their defaults: settings.same_case); else ``spec``'s, which read_checkpoint then finds to
    be of other settings. An unreadable file is left for read_checkpoint to set aside."""
    try:
        with np.load(ckpt) as d:
            held = str(d["digest"])
            stored = json.loads(str(d["spec"])) if "spec" in d.files else None
    except Exception:  # read_checkpoint reports it
        return spec.digest()
    return held if is_recorded_case(held, stored, spec.__dict__) else spec.digest()


def potential_energy(sim: Simulation) -> float:
    """Gravitational energy of the grains and of the top wall (wall 1), from z = 0."""
    g = -sim.gravity[2]
    return float(g * (sim.mass @ sim.x[:, 2]) + g * sim.wall_mass[1] * sim.wall_disp[1, 2])


def _write_checkpoint(path: Path, spec: CaseSpec, sim: Simulation, rec: Records, cost: tuple,
                      error: str = ""):
    """``cost``: (CPU s, wall s, processes) of the run so far, for the process that resumes."""
    arrays = {f"state_{k}": v for k, v in sim.state_dict().items()}
    if error:
        arrays["error"] = np.array(error)
    arrays.update(rec.to_arrays())
    arrays.update(cpu_seconds_before=np.array(cost[0]), wall_seconds_before=np.array(cost[1]),
                  parts_before=np.array(cost[2]), part_commits=np.array(rec.part_commits_before))
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as f:
            np.savez(f, digest=np.array(spec.digest()), spec=np.array(json.dumps(spec.__dict__)),
                     **arrays)


def drift(ds: xr.Dataset) -> dict:
    """Steady-state checks over the production window: change between its two halves of the
    mean top wall height (in d) and of the sidewall velocity profile (max over 2 d slices of
    |v_x| change, divided by V)."""
    n = ds.sizes["sample"]
    V = float(ds["V"])
    steps = ds["top_z"].values[production_record(ds.attrs):]
    half = len(steps) // 2
    top = float(steps[half:].mean() - steps[:half].mean()) if half else 0.0
    z = ds["side_point"].values[:, 2]
    vx = _side_velocity(ds)
    which = np.repeat(np.arange(n), ds["side_count"].values)
    bins = np.arange(0.0, z.max() + 2.0, 2.0) if len(z) else np.array([0.0, 2.0])
    slice_of = np.digitize(z, bins)
    profiles = []
    for first_half in (True, False):
        sel = (which < n // 2) if first_half else (which >= n // 2)
        profiles.append(np.array([vx[sel & (slice_of == b)].mean() if np.any(sel & (slice_of == b))
                                  else np.nan for b in range(1, len(bins))]))
    diff = np.abs(profiles[1] - profiles[0]) / V
    profile = float(np.nanmax(diff)) if np.isfinite(diff).any() else float("nan")
    return {"top_height": top, "sidewall_velocity_profile": profile}


def _side_velocity(ds):
    """v_x of the grain of each sidewall contact, at its sample."""
    which = np.repeat(np.arange(ds.sizes["sample"]), ds["side_count"].values)
    return ds["velocity"].values[which, ds["side_grain"].values, 0]


def records_dataset(sim: Simulation, rec: Records, *, V: float, M: float, mu_pw: float, dt: float,
                    warmup_steps: int, sample_every: int) -> xr.Dataset:
    """The raw-record dataset (as a case file holds it) of ``rec`` taken from ``sim``."""
    a = rec.to_arrays()
    box = (float(sim.box[0]), float(sim.pl_pt0[1, 1] - sim.pl_pt0[0, 1]))  # l_x, sidewall gap
    f4 = np.float32
    ds = xr.Dataset(
        {
            "position": (("sample", "grain", "xyz"), a["sample_position"].astype(f4),
                         {"units": "d", "long_name": "grain centre (x wrapped into [0, l_x))"}),
            "velocity": (("sample", "grain", "xyz"), a["sample_velocity"].astype(f4),
                         {"units": "sqrt(g d)", "long_name": "grain velocity"}),
            "contact_moment": (("sample", "grain", "moment"), a["sample_contact_moment"].astype(f4),
                               {"units": "m g d", "long_name": "sum over the grain's contacts of "
                                "(x_c - x_i) (x) f; stress = -sum / volume (compression > 0)"}),
            "radius": (("grain",), sim.radius, {"units": "d", "long_name": "grain radius"}),
            "bottom_slip": (("sample",), a["sample_bottom_slip"],
                            {"units": "1", "long_name": "1 - mean v_x of grains touching the "
                             "bottom wall / V"}),
            "side_count": (("sample",), a["sample_n_side"].astype(np.int32),
                           {"long_name": "number of sidewall contacts in each sample",
                            "sample_dimension": "side_contact"}),
            "side_grain": (("side_contact",), a["side_grain"].astype(np.int32),
                           {"long_name": "grain of the sidewall contact"}),
            "side_wall": (("side_contact",), a["side_wall"].astype(np.int8),
                          {"long_name": "sidewall: 0 at y = 0, 1 at y = l_y"}),
            "side_point": (("side_contact", "xyz"), a["side_point"].astype(f4),
                           {"units": "d", "long_name": "contact point on the sidewall"}),
            "side_force": (("side_contact", "xyz"), a["side_force"].astype(f4),
                           {"units": "m g", "long_name": "force of the grain on the sidewall"}),
            "top_z": (("step",), a["step_top_z"], {"units": "d", "long_name": "top wall displacement "
                                                   "along z since the prepared state"}),
            "top_vz": (("step",), a["step_top_vz"], {"units": "sqrt(g d)",
                                                     "long_name": "top wall velocity"}),
            "bottom_force_x": (("step",), a["step_bottom_fx"],
                               {"units": "m g", "long_name": "force of the grains on the bottom wall, x"}),
            "bottom_force_z": (("step",), a["step_bottom_fz"],
                               {"units": "m g", "long_name": "force of the grains on the bottom wall, z"}),
            "top_force_x": (("step",), a["step_top_fx"],
                            {"units": "m g", "long_name": "force of the grains on the top wall, x"}),
            "top_force_z": (("step",), a["step_top_fz"],
                            {"units": "m g", "long_name": "force of the grains on the top wall, z"}),
            "side_force_x": (("step",), a["step_side_fx"],
                             {"units": "m g", "long_name": "force of the grains on both sidewalls, x"}),
            "side_force_z": (("step",), a["step_side_fz"],
                             {"units": "m g", "long_name": "force of the grains on both sidewalls, z"}),
            "momentum_x": (("step",), a["step_momentum_x"],
                           {"units": "m sqrt(g d)", "long_name": "total x momentum of the grains"}),
            "kinetic_energy": (("step",), a["step_kinetic_energy"],
                               {"units": "m g d", "long_name": "kinetic energy of grains and top wall"}),
            "potential_energy": (("step",), a["step_potential_energy"],
                                 {"units": "m g d", "long_name": "gravitational energy of grains "
                                  "and top wall (top wall from its prepared height)"}),
        },
        coords={
            "time": (("sample",), a["sample_time"], {"units": "sqrt(d / g)", "long_name": "time"}),
            "xyz": (("xyz",), ["x", "y", "z"], {"long_name": "component"}),
            "moment": (("moment",), ["xx", "yy", "zz", "xz"], {"long_name": "tensor component"}),
        },
    )
    for k, (unit, long_name) in STEP_FIELDS.items():
        ds[k] = (("step",), a[f"step_{k}"], {"units": unit, "long_name": f"solver: {long_name}"})
    ds["V"] = ((), V, {"units": "sqrt(g d)", "long_name": "bottom wall velocity"})
    ds["M"] = ((), M, {"units": "1", "long_name": "top wall mass / (N m)"})
    ds["mu_pw"] = ((), mu_pw, {"units": "1", "long_name": "grain-sidewall friction"})
    ds.attrs.update(dt=dt, warmup_steps=warmup_steps, sample_every_steps=sample_every,
                    box=f"{box[0]:g} x {box[1]:g}, periodic x", box_lx=box[0], box_ly=box[1],
                    n_grains=sim.n_grains)
    return ds


def _encoding(ds) -> dict:
    enc = {name: {"_FillValue": None} for name in ds.coords if ds[name].dtype.kind == "f"}
    # One sample per chunk: the reduction reads sample by sample, and a chunk spanning many
    # samples (netCDF's default here) would be decompressed and cached whole.
    for name in ("position", "velocity", "contact_moment"):
        enc[name] = {"zlib": True, "complevel": 1, "chunksizes": (1,) + ds[name].shape[1:]}
    # The per-step records (float64, about 230 MB uncompressed for a V~ = 0.1 case): compressed,
    # with the shuffle filter, which groups the bytes of neighbouring values that differ little
    for name, var in ds.data_vars.items():
        if var.dims == ("step",) and var.size:
            enc[name] = {"zlib": True, "complevel": 4, "shuffle": True,
                         "chunksizes": (min(var.size, 65536),)}
    return enc
