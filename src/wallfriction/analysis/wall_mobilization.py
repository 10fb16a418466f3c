"""How a sidewall's friction is used: mu_w / mu_pw split into two factors per slice.

The profiles' effective wall friction (reduce/profiles.py) is mu_w = sum F_x / sum F_n over the
sidewall contacts whose contact point lies in the slice. Exactly,

    mu_w / mu_pw = mobilization * alignment,
    mobilization = sum |F_t| / (mu_pw sum F_n)   how much of the Coulomb bound the contacts use,
    alignment    = sum F_x / sum |F_t|           how much of the tangential force lies along x,

both weighted by force. Two models that differ in mu_w differ in one factor or in both: a
rigid contact model that slides where a soft one sticks on its tangential spring raises the
first; a bed whose wall friction carries less of its weight (Janssen's vertical friction)
raises the second. ``sliding`` is the share of the normal force carried by contacts at the
bound, |F_t| >= (1 - eps) mu_pw F_n.

Reads the raw records of either code (simulate's or the LAMMPS reference's: the same
``side_point`` and ``side_force``, the force of the grain on the wall).
"""

from __future__ import annotations

import numpy as np

from wallfriction.reduce.slabs import bin_sum, centre_slice, slice_edges


def mobilization_profile(ds, width: float = 2.0, eps: float = 1e-2, z_max: float | None = None) -> dict:
    """{'z', 'n_contacts', 'mu_w', 'mobilization', 'alignment', 'sliding'} per slice of
    ``width`` (d) from the raw records ``ds`` (an open dataset); ``mu_w`` as in the profiles,
    the others as in the module's docstring. Slices without a contact are NaN."""
    point = ds["side_point"].values.astype(float)
    force = ds["side_force"].values.astype(float)
    mu_pw = float(ds["mu_pw"]) if "mu_pw" in ds else float(ds.attrs["mu_pw"])
    if z_max is None:
        z_max = float(ds["position"][:, :, 2].max()) + 1.0
    edges = slice_edges(z_max, width)
    ns = len(edges) - 1
    k = centre_slice(point[:, 2], edges)
    fn = np.abs(force[:, 1])
    ft = np.hypot(force[:, 0], force[:, 2])
    at_bound = ft >= (1.0 - eps) * mu_pw * fn
    s_fn, s_ft, s_fx = (bin_sum(k, f, ns) for f in (fn, ft, force[:, 0]))
    with np.errstate(invalid="ignore", divide="ignore"):
        return {
            "z": 0.5 * (edges[:-1] + edges[1:]),
            "n_contacts": bin_sum(k, np.ones(len(k)), ns),
            "mu_w": np.where(s_fn > 0, s_fx / s_fn, np.nan),
            "mobilization": np.where(s_fn > 0, s_ft / (mu_pw * s_fn), np.nan),
            "alignment": np.where(s_ft > 0, s_fx / s_ft, np.nan),
            "sliding": np.where(s_fn > 0, bin_sum(k, fn * at_bound, ns) / s_fn, np.nan),
        }
