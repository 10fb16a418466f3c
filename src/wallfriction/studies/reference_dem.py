"""An independent reference: the same shear cell in LAMMPS soft-sphere DEM (optional extra ``lammps``).

The prepared packing, the bumpy bottom wall's spheres (moving at V along x) and the top wall's
spheres (one rigid body, free along z only, mass M~ N m) go into LAMMPS with the GRANULAR and
RIGID packages: Hookean contacts with tangential history (kt = 2/7 kn), strong normal damping
(restitution about 0.1 where contact dynamics has 0), grain friction ``mu``, flat frictional
sidewalls at y = 0 and y = l_y (``fix wall/gran``, mu_pw), periodic in x. One MPI rank, in this
process.

The run writes the project's raw-record format (:func:`wallfriction.simulate.records_dataset`),
so that :func:`wallfriction.reduce.profiles.reduce_case` reduces both codes with the same code:
per sample the grain positions and velocities, the per-grain contact moments (LAMMPS's
``compute stress/atom NULL pair``: its per-atom value is -W_i = sum over the grain's pairs of
half the branch vector times the force, the project's m_i up to the split of a pair between
its two grains) and the sidewall contacts (``fix wall/gran ... contacts``: contact point and
force). The top wall height is recorded at every sample (as the ``step`` series).

Numbers that say whether the soft model stands in for rigid grains are stored as attributes:
``stiffness_number`` kn / (p d) at the bottom of the bed (p from the weight of the bed and the
top wall; it should exceed 1e3), ``dt_over_collision_time``, and the largest overlap seen in
the samples (``max_overlap``, in d).
"""

from __future__ import annotations

import hashlib
import json
import math
import time

import numpy as np
import xarray as xr

from wallfriction import units
from wallfriction.io.atomic import atomic_path
from wallfriction.io.packing import box_of
from wallfriction.io.provenance import provenance_attrs, source_commit

KN = 2.0e5        # m g / d: stiffness number 2e5 / 60 = 3.3e3 at the bottom of the N = 10000 bed
DT = 1.0e-4       # sqrt(d / g): about 1/50 of the collision time at KN
DAMPING = 0.6     # gamma_n as a fraction of the critical 2 sqrt(kn m_eff), m_eff = 1/2


def import_lammps():
    """The ``lammps`` module. The PyPI wheel's library needs the MPI library that ``lammps[mpi]``
    puts in the environment's lib/, which the loader does not search: load it first, so that no
    LD_LIBRARY_PATH is needed."""
    import ctypes
    import glob
    import os
    import sys

    for path in sorted(glob.glob(os.path.join(sys.prefix, "lib", "libmpi.so.*"))):
        try:
            ctypes.CDLL(path, mode=ctypes.RTLD_GLOBAL)
        except OSError:
            pass
    import lammps

    return lammps


def available() -> bool:
    try:
        import_lammps().lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"]).close()
    except (ImportError, OSError):
        return False
    return True


def collision_time(kn: float = KN, m_eff: float = 0.5, damping: float = DAMPING) -> float:
    """Duration of a damped linear-spring contact of reduced mass ``m_eff``."""
    w0 = math.sqrt(kn / m_eff)
    return math.pi / (w0 * math.sqrt(1.0 - damping**2))


class Cell:
    """The shear cell in a LAMMPS instance: grains are atoms 1..n (type 1), the bottom wall's
    spheres type 2, the top wall's type 3."""

    def __init__(self, packing, *, V: float, M: float, mu_pw: float, mu: float = 0.5,
                 kn: float = KN, dt: float = DT, damping: float = DAMPING, restart: str | None = None,
                 top_z0: float | None = None, time: float = 0.0, threads: int = 1):
        """From ``packing``; or, with ``restart``, from a LAMMPS restart file that this cell
        wrote (write_restart), ``packing`` then giving the radii and box, ``top_z0`` and
        ``time`` the run's own origin of the top wall height and of time. ``threads`` > 1 runs
        the pair and integration styles of LAMMPS's OPENMP package (the same model; forces
        summed in another order, so equal to round-off)."""
        lammps = import_lammps().lammps

        self.grains = np.asarray(packing["positions"], float)
        self.radii = np.asarray(packing["radii"], float)
        bottom = np.asarray(packing["bottom_positions"], float)
        bottom_r = np.asarray(packing["bottom_radii"], float)
        top = np.asarray(packing["top_positions"], float)
        top_r = np.asarray(packing["top_radii"], float)
        self.lx, self.ly = box_of(packing)
        self.n = n = len(self.radii)
        self.V, self.M, self.mu_pw, self.mu, self.kn, self.dt = V, M, mu_pw, mu, kn, dt
        args = ["-log", "none", "-screen", "none", "-nocite"]
        if threads > 1:
            args += ["-sf", "omp", "-pk", "omp", str(int(threads))]
        self.threads = int(threads)
        self.lmp = lmp = lammps(cmdargs=args)
        if threads > 1 and not lmp.has_package("OPENMP"):
            lmp.close()
            raise RuntimeError(f"reference: {threads} threads need LAMMPS's OPENMP package, which "
                               "this LAMMPS lacks; run with one thread")
        gamma_n = 2.0 * math.sqrt(kn * 0.5) * damping
        # what a restart file does not hold (newton's pair setting, communication, neighbour
        # lists) is set again; the atoms, groups, pair style and contact histories come from
        # the file. The histories are stored per pair as the neighbour list held them, so
        # the list must be built the same way (newton off) for them to match their pairs
        settings = ("comm_modify vel yes", "neighbor 0.2 bin", "neigh_modify delay 0 every 1 check yes",
                    f"timestep {dt}")
        lmp.command("newton off")  # before the box: the bond setting is fixed with it
        if restart is not None:
            lmp.command(f"read_restart {restart}")
            for c in settings:
                lmp.command(c)
        else:
            zlo = float(bottom[:, 2].min() - 2.0)
            zhi = float(top[:, 2].max() + 10.0)
            for c in ("units lj", "atom_style sphere", "dimension 3", "boundary p f f",
                      f"region box block 0 {self.lx} 0 {self.ly} {zlo} {zhi} units box",
                      "create_box 3 box", *settings,
                      f"pair_style gran/hooke/history {kn} NULL {gamma_n} NULL {mu} 1", "pair_coeff * *"):
                lmp.command(c)
            for t, pos in ((1, self.grains), (2, bottom), (3, top)):
                for p in pos:
                    y = min(max(p[1], 1e-6), self.ly - 1e-6)
                    lmp.command(f"create_atoms {t} single {p[0] % self.lx} {y} {p[2]} units box")
            for i, dd in enumerate(np.concatenate([2 * self.radii, 2 * bottom_r, 2 * top_r]), start=1):
                lmp.command(f"set atom {i} diameter {dd}")
            lmp.command(f"set type 1*3 density {units.RHO}")
            top_mass = float((units.RHO * math.pi / 6.0 * (2 * top_r) ** 3).sum())
            lmp.command(f"set type 3 density {units.RHO * M * n / top_mass}")
            if "velocities" in packing:  # the packing's grain velocities, written into LAMMPS's array
                ids = lmp.numpy.extract_atom("id")[: lmp.extract_global("nlocal")]
                grain = ids <= n
                v = np.asarray(packing["velocities"], float)
                lmp.numpy.extract_atom("v")[: len(ids)][grain] = v[ids[grain] - 1]
            for c in ("group grains type 1", "group bottom type 2", "group top type 3",
                      "group mobile type 1 3"):
                lmp.command(c)
        # the fixes, by the same ids after a restart: fix move and wall/gran take their state
        # (the wall's origin, the sidewall contacts' tangential springs) back from the file
        for c in ("fix grav mobile gravity 1.0 vector 0 0 -1",
                  "fix integ grains nve/sphere", f"fix drive bottom move linear {V} 0.0 0.0",
                  "fix lid top rigid single force * off off on torque * off off off",
                  f"fix side grains wall/gran hooke/history {kn} NULL {gamma_n} NULL {mu_pw} 1 "
                  f"yplane 0.0 {self.ly} contacts",
                  "compute moment grains stress/atom NULL pair", "thermo 0"):
            lmp.command(c)
        self.every = None  # steps between samples, set by the first run
        self.time = time
        self.top_z0 = float(top[:, 2].mean()) if top_z0 is None else top_z0
        lmp.command("run 0")

    def run(self, duration: float) -> None:
        """Advance by ``duration``; the per-atom virial is tallied on the run's last step (a
        ``fix ave/atom`` that samples every run length), where :meth:`sample` reads it."""
        steps = max(1, int(round(duration / self.dt)))
        if self.every != steps:
            if self.every is not None:
                self.lmp.command("unfix moments")
            if self.lmp.extract_global("ntimestep") % steps:  # ave/atom writes on multiples of steps
                self.lmp.command("reset_timestep 0")
            self.lmp.command(f"fix moments grains ave/atom 1 1 {steps} "
                             "c_moment[1] c_moment[2] c_moment[3] c_moment[5]")
            self.every = steps
        self.lmp.command(f"run {steps}")
        self.time += steps * self.dt

    def _by_id(self, name, style=None):
        """A per-atom array in atom-id order (LAMMPS reorders its local arrays)."""
        lammps = import_lammps()

        nlocal = self.lmp.extract_global("nlocal")
        ids = self.lmp.numpy.extract_atom("id")[:nlocal]
        if style is None:
            a = self.lmp.numpy.extract_atom(name)
        else:
            a = self.lmp.numpy.extract_fix(name, lammps.LMP_STYLE_ATOM, lammps.LMP_TYPE_ARRAY)
        a = np.asarray(a)[: len(ids)]
        out = np.zeros((int(ids.max()),) + a.shape[1:])
        out[ids - 1] = a
        return out

    def sample(self) -> dict:
        """The state in the project's sample layout (grains in the packing's order)."""
        n = self.n
        x = self._by_id("x")
        v = self._by_id("v")[:n]
        moment = self._by_id("moments", "fix")[:n]
        side = self._by_id("side", "fix")[:n]
        touching = np.flatnonzero(side[:, 0] > 0)
        point = side[touching, 4:7]
        typ = self._by_id("type")
        return {"time": self.time, "position": x[:n], "velocity": v, "contact_moment": moment,
                "side_grain": touching, "side_wall": (point[:, 1] > 0.5 * self.ly).astype(np.int8),
                "side_point": point, "side_force": -side[touching, 1:4],
                "top_z": float(x[typ == 3, 2].mean()) - self.top_z0,
                "max_overlap": self.max_overlap(x[:n])}

    def packing(self, start) -> dict:
        """The cell's present state as a packing (shear_cell.packing_from_state's layout), so
        that the project can go on from a state LAMMPS sheared; ``start``, the packing the cell
        began from, gives the radii, box and load. The top wall starts at rest there."""
        n = self.n
        x, typ = self._by_id("x"), self._by_id("type")
        bottom, top = x[typ == 2].copy(), x[typ == 3].copy()
        out = dict(start)
        out.update(positions=x[:n].copy(), velocities=self._by_id("v")[:n].copy(),
                   angular_velocities=self._by_id("omega")[:n].copy(), bottom_positions=bottom,
                   top_positions=top)
        for a in (out["positions"], out["bottom_positions"]):
            a[:, 0] %= self.lx
        return out

    def max_overlap(self, x) -> float:
        from wallfriction.reduce.overlaps import grain_gaps

        gap = grain_gaps(x, self.radii, self.lx)["gap"]
        return float(max(0.0, -gap.min())) if len(gap) else 0.0

    def close(self):
        self.lmp.close()


def start_hash(packing) -> str:
    """The starting state's part of a reference's checkpoint key: its grain positions."""
    return hashlib.sha256(np.ascontiguousarray(packing["positions"], float).tobytes()).hexdigest()[:16]


def run_reference(packing, out, *, V: float, M: float, mu_pw: float, mu: float = 0.5,
                  warmup_displacement: float, production_displacement: float,
                  sample_displacement: float, kn: float = KN, dt: float = DT, case: str = "",
                  log=print, provenance: dict | None = None, checkpoint=None,
                  checkpoint_seconds: float = 600.0, threads: int = 1) -> xr.Dataset:
    """Warm up, then sample the production window; writes the raw records to ``out``.

    Every ``sample_displacement`` of the warm-up a light sample (top wall height, sidewall
    v_x profile) is also kept, as ``warmup_*`` variables, so that steadiness can be judged.

    With ``checkpoint`` (an .npz path) the run saves itself every ``checkpoint_seconds``, after
    a sample, and when SIGINT or SIGTERM asks it to stop (it then raises StopRequested); a run
    started with a checkpoint of the same settings resumes from it. LAMMPS's own restart file
    (``<checkpoint>.<sample>.lammps``) holds the atoms; the .npz, replaced atomically and
    naming that file, holds the samples so far.

    A resume is not seamless. LAMMPS (the 22 Jul 2025 wheel) restores the grains' positions,
    velocities and spins, the bottom wall's motion and the sidewall contacts' tangential springs
    exactly, but not all the springs of the pair contacts (gran/hooke/history): from the same
    state, the forces on about half the grains of a small sheared cell differed by up to a
    third of the largest force, as if those springs had been reset. So each resume is a small
    perturbation of the bed's static friction, and the run carries on as another realisation of
    the same flow. The raw file's ``run_parts`` counts the processes that took part (1: never
    resumed), and ``run_part_starts`` says where each began: the number of samples, warm-up's
    included, taken before it (the first part's is 0), so that a reduction can be checked on
    the samples of one part alone.

    ``threads``: OpenMP threads of LAMMPS's OPENMP styles (:class:`Cell`); not part of the
    checkpoint's key, since a resume is another realisation anyway. They spin at their barriers,
    so give them cores of their own.
    """
    from pathlib import Path

    from wallfriction.io.checkpoint import read_checkpoint
    from wallfriction.io.provenance import package_version
    from wallfriction.io.stopping import StopRequested, stop_requests
    from wallfriction.settings import spec_digest

    t0 = time.process_time()
    interval = sample_displacement / V
    n_warm = int(round(warmup_displacement / sample_displacement))
    n_prod = int(round(production_displacement / sample_displacement))
    # keyed by the settings and by the starting state itself (a new shear-in voids the checkpoint)
    start = start_hash(packing)
    # the reference's spec as the workflow gives it (kept in the checkpoint, to say what it holds)
    spec = dict(V=V, M=M, mu_pw=mu_pw, mu=mu, kn=kn, dt=dt, case=case,
                warmup_displacement=warmup_displacement, production_displacement=production_displacement,
                sample_displacement=sample_displacement)
    digest = spec_digest(dict(**spec, start=start, n_grains=len(packing["radii"])))
    ckpt = Path(checkpoint) if checkpoint else None
    held = read_checkpoint(ckpt, digest, case or "reference", log) if ckpt and ckpt.exists() else None
    if held is not None and not (ckpt.parent / str(held["restart"])).exists():
        log(f"reference: ignoring checkpoint {ckpt}: its LAMMPS restart file {held['restart']} is missing")
        held = None
    if held is not None:
        cell = Cell(packing, V=V, M=M, mu_pw=mu_pw, mu=mu, kn=kn, dt=dt,
                    restart=str(ckpt.parent / str(held["restart"])), top_z0=float(held["top_z0"]),
                    time=float(held["time"]), threads=threads)
        done, cpu_before, parts_before = int(held["done"]), float(held["cpu_seconds"]), int(held["parts"])
        # a checkpoint written before 2026-12-20 has no part_starts: its first part began at 0,
        # any later one at a sample not recorded (-1)
        part_starts = [int(k) for k in held.get("part_starts", [0] + [-1] * (parts_before - 1))]
        part_starts.append(done)
        # and before 2026-12-24 no part commits: those parts are "unknown"
        held_commits = [str(c) for c in np.atleast_1d(held["part_commits"])] if "part_commits" in held else []
        part_commits = ["unknown"] * (parts_before - len(held_commits)) + held_commits + [source_commit()]
        warm_t, warm_top = list(held["warm_t"]), list(held["warm_top"])
        samples = _samples_from_arrays(held)
        log(f"reference: resumed from {ckpt} after {done} of {n_warm + n_prod} samples")
    else:
        cell = Cell(packing, V=V, M=M, mu_pw=mu_pw, mu=mu, kn=kn, dt=dt, threads=threads)
        done, cpu_before, parts_before, warm_t, warm_top, samples = 0, 0.0, 0, [], [], []
        part_starts = [0]
        part_commits = [source_commit()]  # taken now, not when the run ends hours later

    def cpu_so_far():  # this run's CPU seconds, every earlier part included
        return cpu_before + time.process_time() - t0

    def save():
        restart = ckpt.with_name(f"{ckpt.name}.{done}.lammps")
        restart.parent.mkdir(parents=True, exist_ok=True)  # write_restart does not create it
        cell.lmp.command(f"write_restart {restart}")
        with atomic_path(ckpt) as tmp:
            with open(tmp, "wb") as f:
                np.savez(f, digest=np.array(digest), restart=np.array(restart.name), done=done,
                         total=n_warm + n_prod, spec=np.array(json.dumps(spec)), start=np.array(start),
                         lammps_version=np.array(package_version("lammps")),
                         parts=parts_before + 1, part_starts=np.asarray(part_starts, np.int64),
                         part_commits=np.array(part_commits),
                         time=cell.time, top_z0=cell.top_z0,
                         cpu_seconds=cpu_so_far(),
                         warm_t=np.asarray(warm_t, float), warm_top=np.asarray(warm_top, float),
                         **_samples_as_arrays(samples))
        for old in ckpt.parent.glob(f"{ckpt.name}.*.lammps"):  # the .npz names only the newest
            if old != restart:
                old.unlink()

    last = time.perf_counter()
    with stop_requests() as stop:
        while done < n_warm + n_prod:
            cell.run(interval)
            s = cell.sample()
            done += 1
            if done <= n_warm:
                warm_t.append(s["time"])
                warm_top.append(s["top_z"])
                if done % max(1, n_warm // 10) == 0:
                    log(f"reference warm-up {done}/{n_warm}: t = {s['time']:.1f}, top dz = {s['top_z']:.3f}")
            else:
                samples.append(s)
                if (done - n_warm) % max(1, n_prod // 10) == 0:
                    log(f"reference production {done - n_warm}/{n_prod}: t = {cell.time:.1f}")
            if ckpt and (stop.requested or time.perf_counter() - last >= checkpoint_seconds):
                save()
                last = time.perf_counter()
            if stop.requested:
                where = f"checkpoint {ckpt} written" if ckpt else "no checkpoint file given"
                log(f"reference: stopped after sample {done}/{n_warm + n_prod} on signal {stop.signum} "
                    f"({where})")
                raise StopRequested(stop.signum, f"reference stopped after {done} samples ({where})")
    cpu = cpu_so_far()
    radii = cell.radii
    cell.close()
    ds = _dataset(samples, radii, V=V, M=M, mu_pw=mu_pw, lx=cell.lx, ly=cell.ly)
    ds["warmup_time"] = (("warmup_sample",), np.asarray(warm_t), {"units": "sqrt(d / g)",
                                                                  "long_name": "warm-up sample time"})
    ds["warmup_top_z"] = (("warmup_sample",), np.asarray(warm_top),
                          {"units": "d", "long_name": "top wall displacement during the warm-up"})
    load = (1.0 + M) * float((units.RHO * math.pi / 6.0 * (2 * radii) ** 3).sum()) / (cell.lx * cell.ly)
    ds.attrs.update(provenance_attrs(**(provenance or {})))
    from wallfriction.scenes.walls import packing_wall_attrs

    ds.attrs.update(packing_wall_attrs(packing))
    ds.attrs.update(
        case=case, model="LAMMPS gran/hooke/history + wall/gran (soft-sphere DEM)",
        kn=kn, kt=2.0 / 7.0 * kn, normal_damping=DAMPING, lammps_dt=dt,
        dt_over_collision_time=dt / collision_time(kn), stiffness_number=kn / load,
        max_overlap=float(max(s["max_overlap"] for s in samples)) if samples else 0.0,
        warmup_displacement=warmup_displacement, production_displacement=production_displacement,
        sample_displacement=sample_displacement, cpu_seconds=cpu,
        cpu_seconds_per_d=cpu / (warmup_displacement + production_displacement),
        warmup_steps=0, run_parts=parts_before + 1, run_part_starts=" ".join(str(k) for k in part_starts),
        run_part_commits=", ".join(part_commits),
        n_grains=len(radii), box_lx=cell.lx, box_ly=cell.ly,
        box=f"{cell.lx:g} x {cell.ly:g}, periodic x", threads=cell.threads)
    from wallfriction.io.cf import conform

    conform(ds, title=f"Raw records of the shear-cell case {case} in LAMMPS (reference)",
            source=f"LAMMPS {import_lammps().__version__} soft-sphere DEM, driven by wallfriction")
    with atomic_path(out) as tmp:
        ds.to_netcdf(tmp, engine="netcdf4")
    if ckpt:
        for f in [ckpt, *ckpt.parent.glob(f"{ckpt.name}.*.lammps")]:
            f.unlink(missing_ok=True)
    log(f"wrote {out}: {cpu:.0f} CPU s, {ds.attrs['cpu_seconds_per_d']:.1f} CPU s per d")
    return ds


# the samples of a checkpoint: the per-grain arrays stacked, the sidewall contacts concatenated
_GRAIN_KEYS = ("position", "velocity", "contact_moment")
_SIDE_KEYS = ("side_grain", "side_wall", "side_point", "side_force")
_SCALAR_KEYS = ("time", "top_z", "max_overlap")
_FLOAT32 = ("position", "velocity", "contact_moment", "side_point", "side_force")


def _samples_as_arrays(samples) -> dict:
    out = {f"s_{k}": np.asarray([s[k] for s in samples], float) for k in _SCALAR_KEYS}
    out["s_count"] = np.asarray([len(s["side_grain"]) for s in samples], np.int64)
    for k in _GRAIN_KEYS + _SIDE_KEYS:
        # float32, as the raw file stores them (_dataset): half the size, the same output
        parts = [np.asarray(s[k], np.float32 if k in _FLOAT32 else None) for s in samples]
        out[f"s_{k}"] = (np.stack if k in _GRAIN_KEYS else np.concatenate)(parts) if parts else np.zeros(0)
    return out


def _samples_from_arrays(d) -> list[dict]:
    ends = np.cumsum(d["s_count"])
    samples = []
    for i, end in enumerate(ends):
        side = slice(end - d["s_count"][i], end)
        samples.append({**{k: float(d[f"s_{k}"][i]) for k in _SCALAR_KEYS},
                        **{k: d[f"s_{k}"][i] for k in _GRAIN_KEYS},
                        **{k: d[f"s_{k}"][side] for k in _SIDE_KEYS}})
    return samples


def _dataset(samples, radii, *, V, M, mu_pw, lx, ly) -> xr.Dataset:
    f4 = np.float32
    cat = np.concatenate
    counts = np.array([len(s["side_grain"]) for s in samples], np.int32)
    ds = xr.Dataset({
        "position": (("sample", "grain", "xyz"), np.stack([s["position"] for s in samples]).astype(f4),
                     {"units": "d", "long_name": "grain centre (x wrapped into [0, l_x))"}),
        "velocity": (("sample", "grain", "xyz"), np.stack([s["velocity"] for s in samples]).astype(f4),
                     {"units": "sqrt(g d)", "long_name": "grain velocity"}),
        "contact_moment": (("sample", "grain", "moment"),
                           np.stack([s["contact_moment"] for s in samples]).astype(f4),
                           {"units": "m g d", "long_name": "LAMMPS stress/atom (pair part): half of "
                            "branch vector times force, summed over the grain's pairs"}),
        "radius": (("grain",), radii, {"units": "d", "long_name": "grain radius"}),
        "side_count": (("sample",), counts, {"long_name": "number of sidewall contacts in each sample",
                                            "sample_dimension": "side_contact"}),
        "side_grain": (("side_contact",), cat([s["side_grain"] for s in samples]).astype(np.int32),
                       {"long_name": "grain of the sidewall contact"}),
        "side_wall": (("side_contact",), cat([s["side_wall"] for s in samples]).astype(np.int8),
                      {"long_name": "sidewall: 0 at y = 0, 1 at y = l_y"}),
        "side_point": (("side_contact", "xyz"), cat([s["side_point"] for s in samples]).astype(f4),
                       {"units": "d", "long_name": "contact point on the sidewall"}),
        "side_force": (("side_contact", "xyz"), cat([s["side_force"] for s in samples]).astype(f4),
                       {"units": "m g", "long_name": "force of the grain on the sidewall"}),
        "top_z": (("step",), np.array([s["top_z"] for s in samples]),
                  {"units": "d", "long_name": "top wall displacement, at each sample"}),
        "V": ((), V, {"units": "sqrt(g d)", "long_name": "bottom wall velocity"}),
        "M": ((), M, {"units": "1", "long_name": "top wall mass / (N m)"}),
        "mu_pw": ((), mu_pw, {"units": "1", "long_name": "grain-sidewall friction"}),
    }, coords={"time": (("sample",), np.array([s["time"] for s in samples]),
                        {"units": "sqrt(d / g)", "long_name": "time"}),
               "xyz": (("xyz",), ["x", "y", "z"]), "moment": (("moment",), ["xx", "yy", "zz", "xz"])})
    return ds
