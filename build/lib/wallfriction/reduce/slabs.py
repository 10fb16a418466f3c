"""Slices along z and the exact share of a sphere inside a slice.

A grain contributes to a slice with the fraction of its volume inside it (not by its centre),
both for the solid fraction and for the stresses, so that a profile is smooth and its integral
over z is exact.
"""

from __future__ import annotations

import numpy as np


def slice_edges(z_max: float, width: float = 2.0, z_min: float = 0.0) -> np.ndarray:
    """Edges of slices of ``width`` from ``z_min`` up to at least ``z_max``."""
    n = max(1, int(np.ceil((z_max - z_min) / width - 1e-9)))
    return z_min + width * np.arange(n + 1)


def _cap_volume(h, r):
    """Volume of a spherical cap of height h (clipped to [0, 2r]) of a sphere of radius r."""
    h = np.clip(h, 0.0, 2.0 * r)
    return np.pi * h * h * (3.0 * r - h) / 3.0


def sphere_volume_below(z_plane, z, r):
    """Volume of the sphere (centre height z, radius r) below the plane z = z_plane."""
    return _cap_volume(z_plane - (z - r), r)


def volume_fractions(z, r, edges):
    """Fraction of each sphere's volume inside each slice.

    Returns (index, slice, fraction) triplets as three flat arrays, one entry per sphere and
    slice it overlaps (a sphere of radius r overlaps at most ceil(2 r / width) + 1 slices).
    """
    z = np.asarray(z, float)
    r = np.asarray(r, float)
    width = np.diff(edges)
    first = np.clip(np.searchsorted(edges, z - r, side="right") - 1, 0, len(width) - 1)
    last = np.clip(np.searchsorted(edges, z + r, side="right") - 1, 0, len(width) - 1)
    span = int((last - first).max()) + 1 if len(z) else 1
    idx, sl, frac = [], [], []
    vol = 4.0 / 3.0 * np.pi * r**3
    for k in range(span):
        s = first + k
        ok = s <= last
        lo = edges[s[ok]]
        hi = edges[s[ok] + 1]
        v = sphere_volume_below(hi, z[ok], r[ok]) - sphere_volume_below(lo, z[ok], r[ok])
        idx.append(np.flatnonzero(ok))
        sl.append(s[ok])
        frac.append(v / vol[ok])
    return np.concatenate(idx), np.concatenate(sl), np.concatenate(frac)


def bin_sum(slice_index, values, n_slices):
    """Sum of ``values`` (N,) or (N, k) per slice index (values outside [0, n) dropped)."""
    slice_index = np.asarray(slice_index)
    ok = (slice_index >= 0) & (slice_index < n_slices)
    values = np.asarray(values, float)
    if values.ndim == 1:
        return np.bincount(slice_index[ok], values[ok], minlength=n_slices)
    return np.stack([np.bincount(slice_index[ok], values[ok, c], minlength=n_slices)
                     for c in range(values.shape[1])], axis=1)


def centre_slice(z, edges):
    """Slice index of each centre (-1 or len(edges) - 1 when outside)."""
    return np.searchsorted(edges, z, side="right") - 1
