"""Per-case reduction of the raw records to profiles along z (the paper's observables).

Two streaming passes over the samples (memory bounded by one sample): the first sums what
mean profiles need, the second the fluctuations about the mean profile *evaluated at each
grain's centre* (linear interpolation between slice centres), so that a mean shear inside a
slice does not add the spurious gamma_dot^2 w^2 / 12 of the slice-mean definition
(Artoni & Richard, PRE 91, 032202, 2015).

Every observable is computed from sums over samples; its uncertainty is the standard error
over ``n_blocks`` contiguous blocks of samples (each block's sums give one estimate), which
accounts for time correlation as long as a block is longer than the correlation time.

Sidewall observables use the grains in contact with a sidewall in each sample (binned by their
centre) and the sidewall contact forces (binned by contact point): v_x, v_z, T_x, T_z,
mu_w = <F_x> / <F_n> (force of the grains on the walls, F_n = |F_y|: mu_w > 0 opposes the
flow), the number of contacts, and the PDF of the orientation of the tangential force of the
wall on the grains in the (x, z) plane. Bulk observables weight each grain by the fraction of
its volume inside the slice: phi, the stress (contact part -sum m_i / V, kinetic part
sum m (v - <v>)(v - <v>) / V, compression positive), p, mu_xz = sigma_xz / p,
gamma_dot = dv_x/dz and I = gamma_dot d / sqrt(p / rho).
"""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from wallfriction import units
from wallfriction.io.packing import box_of
from wallfriction.reduce.overlaps import grain_gaps, stored_strain
from wallfriction.reduce.slabs import bin_sum, centre_slice, slice_edges, volume_fractions
from wallfriction.steadiness import TREND_ALARM, line_trend, trend_flags


class Sums:
    """Per-block sums, (n_blocks, n_slices[, k]) arrays keyed by name."""

    def __init__(self, n_blocks, n_slices):
        self.n_blocks, self.n_slices = n_blocks, n_slices
        self.data = {}

    def add(self, block, name, values):
        values = np.asarray(values, float)
        if name not in self.data:
            self.data[name] = np.zeros((self.n_blocks,) + values.shape)
        self.data[name][block] += values

    def total(self):
        return {k: v.sum(0) for k, v in self.data.items()}

    def block(self, b):
        return {k: v[b] for k, v in self.data.items()}


def _interp_profile(z, centres, profile):
    """Mean profile evaluated at heights z (linear between slice centres, NaN slices skipped)."""
    ok = np.isfinite(profile)
    if ok.sum() == 0:
        return np.zeros_like(z)
    return np.interp(z, centres[ok], profile[ok])


def _ratio(a, b):
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(b > 0, a / np.where(b > 0, b, 1.0), np.nan)


def _samples(ds):
    """Per sample: positions, velocities, moments and that sample's sidewall contacts."""
    counts = ds["side_count"].values
    bounds = np.concatenate([[0], np.cumsum(counts)])
    side_grain = ds["side_grain"].values
    side_wall = ds["side_wall"].values
    side_point = ds["side_point"].values
    side_force = ds["side_force"].values
    for s in range(ds.sizes["sample"]):
        sl = slice(bounds[s], bounds[s + 1])
        yield (s, ds["position"][s].values.astype(float), ds["velocity"][s].values.astype(float),
               ds["contact_moment"][s].values.astype(float), side_grain[sl], side_wall[sl],
               side_point[sl].astype(float), side_force[sl].astype(float))


def reduce_case(ds: xr.Dataset, width: float = 2.0, n_blocks: int = 10,
                pdf_heights=(3.0, 9.0, 18.0, 36.0), pdf_width: float = 5.0,
                n_angles: int = 36, z_max: float | None = None) -> xr.Dataset:
    """Profiles of one case from its raw records (an open dataset)."""
    radius = ds["radius"].values
    mass = units.RHO * 4.0 / 3.0 * np.pi * radius**3
    vol = 4.0 / 3.0 * np.pi * radius**3
    n_samples = ds.sizes["sample"]
    n_blocks = max(1, min(n_blocks, n_samples))
    block_of = (np.arange(n_samples) * n_blocks) // n_samples
    if z_max is None:
        z_max = float(ds["position"][:, :, 2].max()) + 1.0
    edges = slice_edges(z_max, width)
    centres = 0.5 * (edges[:-1] + edges[1:])
    ns = len(centres)
    lx, ly = box_of(ds.attrs)
    slice_volume = lx * ly * width
    sums = Sums(n_blocks, ns)
    angle_edges = np.linspace(-np.pi, np.pi, n_angles + 1)
    pdf_counts = np.zeros((n_blocks, len(pdf_heights), n_angles))

    # pass 1: means
    for s, x, v, m, g, _wall, point, force in _samples(ds):
        b = block_of[s]
        gs = np.unique(g)
        k = centre_slice(x[gs, 2], edges)
        sums.add(b, "n_side_grains", bin_sum(k, np.ones(len(gs)), ns))
        sums.add(b, "side_v", bin_sum(k, v[gs][:, [0, 2]], ns))
        kc = centre_slice(point[:, 2], edges)
        fn = np.abs(force[:, 1])
        sums.add(b, "side_fx", bin_sum(kc, force[:, 0], ns))
        sums.add(b, "side_fn", bin_sum(kc, fn, ns))
        sums.add(b, "n_side_contacts", bin_sum(kc, np.ones(len(kc)), ns))
        idx, sl, frac = volume_fractions(x[:, 2], radius, edges)
        w = frac * mass[idx]
        sums.add(b, "solid_volume", bin_sum(sl, frac * vol[idx], ns))
        sums.add(b, "mass", bin_sum(sl, w, ns))
        sums.add(b, "momentum", bin_sum(sl, w[:, None] * v[idx], ns))
        sums.add(b, "moment", bin_sum(sl, frac[:, None] * m[idx], ns))
        sums.add(b, "samples", np.ones(ns))
        # tangential force of the wall on the grains, in the (x, z) plane; contacts without a
        # tangential force have no orientation and are left out
        angle = np.arctan2(-force[:, 2], -force[:, 0])
        has_tangent = np.hypot(force[:, 0], force[:, 2]) > 1e-9 * (fn + 1e-300)
        for h, zc in enumerate(pdf_heights):
            inside = (np.abs(point[:, 2] - zc) <= 0.5 * pdf_width) & has_tangent
            pdf_counts[b, h] += np.histogram(angle[inside], angle_edges)[0]

    tot = sums.total()
    side_mean = _ratio(tot["side_v"], tot["n_side_grains"][:, None])
    bulk_mean = _ratio(tot["momentum"], tot["mass"][:, None])

    # pass 2: fluctuations about the mean profile at each grain's centre
    for s, x, v, _m, g, _wall, _p, _f in _samples(ds):
        b = block_of[s]
        gs = np.unique(g)
        z = x[gs, 2]
        k = centre_slice(z, edges)
        dvx = v[gs, 0] - _interp_profile(z, centres, side_mean[:, 0])
        dvz = v[gs, 2] - _interp_profile(z, centres, side_mean[:, 1])
        sums.add(b, "side_dv2", bin_sum(k, np.column_stack([dvx**2, dvz**2]), ns))
        idx, sl, frac = volume_fractions(x[:, 2], radius, edges)
        zi = x[idx, 2]
        du = v[idx] - np.column_stack([_interp_profile(zi, centres, bulk_mean[:, a]) for a in range(3)])
        w = frac * mass[idx]
        kin = np.column_stack([du[:, 0] ** 2, du[:, 1] ** 2, du[:, 2] ** 2, du[:, 0] * du[:, 2]])
        sums.add(b, "kinetic", bin_sum(sl, w[:, None] * kin, ns))

    def observables(d):
        n = d["samples"]
        side_v = _ratio(d["side_v"], d["n_side_grains"][:, None])
        t = _ratio(d["side_dv2"], d["n_side_grains"][:, None])
        bulk_v = _ratio(d["momentum"], d["mass"][:, None])
        contact = -_ratio(d["moment"], n[:, None]) / slice_volume
        kinetic = _ratio(d["kinetic"], n[:, None]) / slice_volume
        sigma = contact + kinetic
        p = sigma[:, :3].sum(1) / 3.0
        gamma = np.gradient(bulk_v[:, 0], centres)
        out = {
            "vx": side_v[:, 0], "vz": side_v[:, 1], "Tx": t[:, 0], "Tz": t[:, 1],
            "mu_w": _ratio(d["side_fx"], d["side_fn"]),
            "n_side_contacts": _ratio(d["n_side_contacts"], n),
            "phi": _ratio(d["solid_volume"], n) / slice_volume,
            "vx_bulk": bulk_v[:, 0], "p": p, "mu_xz": _ratio(sigma[:, 3], p),
            "gamma_dot": gamma, "gamma_dot_side": np.gradient(side_v[:, 0], centres),
            "inertial_number": np.abs(gamma) * units.D / np.sqrt(np.where(p > 0, p, np.nan) / units.RHO),
        }
        for c, name in enumerate(("xx", "yy", "zz", "xz")):
            out[f"sigma_{name}"] = sigma[:, c]
            out[f"sigma_{name}_contact"] = contact[:, c]
            out[f"sigma_{name}_kinetic"] = kinetic[:, c]
        return out

    def block_error(values):
        """Standard error over blocks; NaN where fewer than two blocks have a value."""
        if n_blocks < 2:
            return np.full(values.shape[1:], np.nan)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            return np.nanstd(values, axis=0, ddof=1) / np.sqrt(n_blocks)

    mean = observables(sums.total())
    blocks = [observables(sums.block(b)) for b in range(n_blocks)]
    pdf_tot = pdf_counts.sum(0)
    dtheta = np.diff(angle_edges)
    with np.errstate(invalid="ignore", divide="ignore"):
        pdf = pdf_tot / (pdf_tot.sum(1, keepdims=True) * dtheta)
        pdf_blocks = pdf_counts / (pdf_counts.sum(2, keepdims=True) * dtheta)
    out = xr.Dataset(coords={
        "z": ("z", centres, {"units": "d", "long_name": "height of the slice centre", "axis": "Z",
                             "bounds": "z_bounds"}),
        "pdf_height": ("pdf_height", np.asarray(pdf_heights, float),
                       {"units": "d", "long_name": "centre of the slice of the force-orientation PDF"}),
        "angle": ("angle", 0.5 * (angle_edges[:-1] + angle_edges[1:]),
                  {"units": "rad", "long_name": "orientation of the tangential wall force on the "
                   "grains in the (x, z) plane, atan2(f_z, f_x)"}),
    })
    out["z_bounds"] = (("z", "nv"), np.column_stack([edges[:-1], edges[1:]]), {"units": "d"})
    for name, value in mean.items():
        unit, long_name = META[name]
        err = block_error(np.stack([bl[name] for bl in blocks]))
        out[name] = ("z", value, {"units": unit, "long_name": long_name})
        out[f"{name}_err"] = ("z", err, {"units": unit, "long_name": f"standard error of {name} "
                                         f"({n_blocks} blocks)"})
    trend, trend_err = block_trend(np.stack([bl["vx"] for bl in blocks]), block_of)
    out["vx_trend"] = ("z", trend, {"units": "sqrt(g d)", "long_name": "change of vx over the "
                                    f"window: a straight line through its {n_blocks} block means"})
    out["vx_trend_err"] = ("z", trend_err, {"units": "sqrt(g d)", "long_name": "standard error of "
                                            "vx_trend, from the line's residuals"})
    out.attrs.update(trend_attrs(out, n_blocks))
    pdf_err = block_error(pdf_blocks)
    out["force_angle_pdf"] = (("pdf_height", "angle"), pdf,
                              {"units": "1/rad", "long_name": "PDF of the tangential wall-force "
                               f"orientation, slices {pdf_width:g} d wide"})
    out["force_angle_pdf_err"] = (("pdf_height", "angle"), pdf_err,
                                  {"units": "1/rad", "long_name": "standard error of force_angle_pdf"})
    out.attrs.update(slice_width=width, n_blocks=n_blocks, n_samples=n_samples,
                     pdf_width=pdf_width)
    for name in ("V", "M", "mu_pw"):
        if name in ds:
            out.attrs[name] = float(ds[name])
    if "case" in ds.attrs:
        out.attrs["case"] = ds.attrs["case"]
    return out


def block_trend(values: np.ndarray, block_of: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per slice, the change over the window (n_samples sample intervals) of a straight line
    through the block values ((n_blocks, n_slices), at the blocks' mean sample index), and its
    standard error (steadiness.line_trend)."""
    t = np.array([np.flatnonzero(block_of == b).mean() for b in range(values.shape[0])])
    return line_trend(values, t, len(block_of))


def trend_attrs(profile: xr.Dataset, n_blocks: int, alarm: float = TREND_ALARM,
                min_contacts: float = 5.0) -> dict:
    """Whether the sidewall v_x still drifted over the window, relative to its own size.

    The warm-up's steadiness test (steadiness.py) is in units of V, so a creeping region at
    1 % of V can change by tens of per cent and pass. Here each slice with at least
    ``min_contacts`` sidewall contacts per sample is tested for a trend (trend_flags). The
    attributes: the alarm level, the slices tested, the threshold, the flagged slices' heights
    (d), and the largest relative change among them (|vx_trend| / |vx|; 0 when none)."""
    z = profile["z"].values
    vx, trend, err = (profile[k].values for k in ("vx", "vx_trend", "vx_trend_err"))
    tested = np.isfinite(trend) & (err > 0) & (profile["n_side_contacts"].values >= min_contacts)
    threshold, flagged = trend_flags(trend, err, tested, n_blocks, alarm)
    with np.errstate(divide="ignore", invalid="ignore"):
        relative = np.abs(trend) / np.abs(vx)
    return {"vx_trend_alarm": alarm, "vx_trend_slices_tested": int(tested.sum()),
            "vx_trend_threshold": threshold, "vx_trend_flagged_z": z[flagged].astype(float),
            "vx_trend_relative_max": float(np.nanmax(relative[flagged])) if flagged.any() else 0.0}


# the raw file's global attributes that describe the file itself, not the run
_FILE_ATTRS = {"Conventions", "title", "references", "comment", "source", "history", "created_utc"}


def production_record(attrs) -> int:
    """Index of the production's first per-step record in a raw file: the warm-up's steps."""
    return max(0, int(attrs.get("warmup_steps", 0)))


def run_attrs(ds: xr.Dataset) -> dict:
    """What a profile file keeps of its run, so that it stands alone once the raw records are
    gone (issue 15's archive): the raw file's attributes as ``run_<name>`` (case spec, code
    and package versions, warm-up and steadiness, drift, balances, cost), and the solver's
    statistics over the production steps (sweeps per step, share of steps converged, largest
    residual and overlap), and the strain the last sample's overlaps store
    (:func:`last_sample_strain`)."""
    out = {f"run_{k}": v for k, v in ds.attrs.items() if k not in _FILE_ATTRS}
    first = production_record(ds.attrs)
    if "sweeps" in ds:
        sweeps = ds["sweeps"].values[first:]
        if len(sweeps):
            out.update(solver_steps=len(sweeps), solver_sweeps_median=float(np.median(sweeps)),
                       solver_sweeps_p90=float(np.percentile(sweeps, 90)),
                       solver_sweeps_max=float(sweeps.max()),
                       solver_converged_fraction=float(ds["converged"].values[first:].mean()),
                       solver_residual_max=float(ds["residual"].values[first:].max()),
                       max_overlap=float(ds["max_overlap"].values[first:].max()))
    if "position" in ds and ds.sizes.get("sample", 0):
        out["stored_overlap_strain"] = last_sample_strain(ds)
    return out


def last_sample_strain(ds: xr.Dataset) -> float:
    """The volumetric strain the grain-grain overlaps of the last sample store over the bed
    (reduce/overlaps.py: sum of overlap times branch length over lx ly times the grains' span
    in z; a raw file keeps no wall spheres). Rigid contacts never push an overlap back, so the
    store grows where a run's solves leave overlaps; removing them would dilate the bed by at
    most this, which bounds what they can shift phi."""
    pos = ds["position"][-1].values.astype(float)
    lx, ly = box_of(ds.attrs)
    gaps = grain_gaps(pos, ds["radius"].values.astype(float), lx)
    return stored_strain(gaps, lx * ly * float(pos[:, 2].max() - pos[:, 2].min()))


META = {
    "vx": ("sqrt(g d)", "mean v_x of grains touching a sidewall (slip velocity)"),
    "vz": ("sqrt(g d)", "mean v_z of grains touching a sidewall"),
    "Tx": ("g d", "<(v_x - <v_x>(z_i))^2> of grains touching a sidewall"),
    "Tz": ("g d", "<(v_z - <v_z>(z_i))^2> of grains touching a sidewall"),
    "mu_w": ("1", "effective wall friction <F_x> / <F_n> at the sidewalls"),
    "n_side_contacts": ("1", "sidewall contacts per sample in the slice"),
    "phi": ("1", "solid fraction"),
    "vx_bulk": ("sqrt(g d)", "mass-weighted mean v_x over the slice"),
    "p": ("m g / d^2", "pressure (sigma_xx + sigma_yy + sigma_zz) / 3"),
    "mu_xz": ("1", "bulk friction sigma_xz / p"),
    "gamma_dot": ("sqrt(g / d)", "shear rate d vx_bulk / dz"),
    "gamma_dot_side": ("sqrt(g / d)", "d vx / dz of the sidewall profile"),
    "inertial_number": ("1", "I = |gamma_dot| d / sqrt(p / rho)"),
    **{f"sigma_{c}{part}": ("m g / d^2", f"stress {c}{label}, compression positive")
       for c in ("xx", "yy", "zz", "xz")
       for part, label in (("", " (contact + kinetic)"), ("_contact", ", contact part"),
                           ("_kinetic", ", kinetic part"))},
}
