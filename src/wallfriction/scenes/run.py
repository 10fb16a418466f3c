"""Run a scene for a number of steps and write sampled states to NetCDF.

Samples are kept in memory until the end (float32 states), which suits scene runs of up to a
few hundred thousand grain-samples; the shear-cell simulate step streams its records instead.
"""

from __future__ import annotations

import time

import numpy as np
import xarray as xr

from wallfriction.engine import Simulation
from wallfriction.engine.step import STEP_FIELDS
from wallfriction.io.atomic import atomic_path
from wallfriction.io.cf import conform
from wallfriction.io.provenance import provenance_attrs


def run_scene(sim: Simulation, steps: int, dt: float, sample_every: int, out, log=print,
              attrs: dict | None = None) -> xr.Dataset:
    """Advance ``sim`` by ``steps`` steps of ``dt``, sampling every ``sample_every`` steps
    (and at step 0), and write the NetCDF file ``out``. Returns the dataset."""
    samples = []
    stats = {k: np.zeros(steps, dtype=np.float64) for k in STEP_FIELDS}

    def sample():
        samples.append({
            "time": sim.time,
            "position": sim.x.astype(np.float32),
            "velocity": sim.v.astype(np.float32),
            "angular_velocity": sim.w.astype(np.float32),
            "wall_displacement": sim.wall_disp.copy(),
            "wall_velocity": sim.wall_v.copy(),
            "wall_force": sim.wall_force.copy(),
            "plane_force": sim.plane_force.copy(),
        })

    sample()
    start = time.perf_counter()
    for s in range(steps):
        rep = sim.step(dt)
        for k in STEP_FIELDS:
            stats[k][s] = getattr(rep, k)
        if (s + 1) % sample_every == 0:
            sample()
        if log and (s + 1) % max(1, steps // 10) == 0:
            rate = (s + 1) / (time.perf_counter() - start)
            log(f"step {s + 1}/{steps}  t = {sim.time:.4g}  sweeps = {rep.sweeps}  "
                f"quad = {rep.quad:.2e}  residual = {rep.residual:.2e}  {rate:.1f} steps/s")
    ds = _dataset(sim, samples, stats, dt)
    ds.attrs.update(provenance_attrs(dt=dt, steps=steps, sample_every=sample_every,
                                     **(attrs or {})))
    conform(ds, title="Sampled states of a scene run")
    with atomic_path(out) as tmp:
        ds.to_netcdf(tmp, engine="netcdf4", encoding=_encoding(ds))
    return ds


def _dataset(sim, samples, stats, dt) -> xr.Dataset:
    stack = {k: np.stack([s[k] for s in samples]) for k in samples[0]}
    xyz = ["x", "y", "z"]
    ds = xr.Dataset(
        {
            "position": (("sample", "grain", "xyz"), stack["position"],
                         {"units": "d", "long_name": "grain centre (wrapped into the periodic box)"}),
            "velocity": (("sample", "grain", "xyz"), stack["velocity"],
                         {"units": "sqrt(g d)", "long_name": "grain velocity"}),
            "angular_velocity": (("sample", "grain", "xyz"), stack["angular_velocity"],
                                 {"units": "sqrt(g / d)", "long_name": "grain angular velocity"}),
            "radius": (("grain",), sim.radius, {"units": "d", "long_name": "grain radius"}),
            "wall_displacement": (("sample", "wall", "xyz"), stack["wall_displacement"],
                                  {"units": "d", "long_name": "rigid wall displacement since t = 0"}),
            "wall_velocity": (("sample", "wall", "xyz"), stack["wall_velocity"],
                              {"units": "sqrt(g d)", "long_name": "rigid wall velocity"}),
            "wall_force": (("sample", "wall", "xyz"), stack["wall_force"],
                           {"units": "m g",
                            "long_name": "force of the grains on the wall over the last step"}),
            "plane_force": (("sample", "plane", "xyz"), stack["plane_force"],
                            {"units": "m g",
                             "long_name": "force of the grains on the plane over the last step"}),
        },
        coords={
            "time": (("sample",), stack["time"], {"units": "sqrt(d / g)", "long_name": "time"}),
            "xyz": (("xyz",), xyz, {"long_name": "component"}),
            "wall": (("wall",), np.array(sim.wall_names, dtype=str), {"long_name": "rigid wall name"}),
            "plane": (("plane",), np.array(sim.plane_names, dtype=str), {"long_name": "plane name"}),
            "step_time": (("step",), dt * np.arange(1, len(stats["sweeps"]) + 1),
                          {"units": "sqrt(d / g)", "long_name": "time at the end of the step"}),
        },
    )
    for k, (u, name) in STEP_FIELDS.items():
        dtype = np.int32 if k in ("sweeps", "converged", "n_contacts") else np.float64
        ds[k] = (("step",), stats[k].astype(dtype), {"units": u, "long_name": name})
    return ds


def _encoding(ds) -> dict:
    enc = {name: {"_FillValue": None} for name in ds.coords if ds[name].dtype.kind == "f"}
    for name in ("position", "velocity", "angular_velocity"):
        enc[name] = {"zlib": True, "complevel": 1}
    return enc
