"""Grain-grain overlaps of a packing, and the volumetric strain they store.

Rigid contacts in Moreau-Jean never push an existing overlap back (engine/step.py), so the
overlaps left by each step's unconverged solve accumulate wherever contacts last, which is in
the part of the bed at rest. A soft-contact code started from such a state pushes them out at
once. The strain they store in a region of volume V is

    eps_v = sum over the contacts c in it of delta_c l_c / V

(delta_c the overlap, l_c the branch length between the centres): the change of volume,
relative, that removing every overlap along its branch would make (Love-Weber averaging of
the branch stretch). It marks where the scheme went wrong; a bed relieved of its overlaps
need not dilate by as much (benchmarks/projection.py: the grains may move into the pores).

The cell is periodic along x only: y is bounded by the sidewalls, z by the floor and top wall.
"""

from __future__ import annotations

import numpy as np


def grain_gaps(positions: np.ndarray, radii: np.ndarray, lx: float) -> dict:
    """Every pair of grains closer than twice the largest radius: ``i``, ``j``, ``gap``
    (negative when they overlap), ``branch`` (centre distance) and ``z`` (the midpoint's
    height), with the minimum image along x."""
    from scipy.spatial import cKDTree

    p = np.asarray(positions, float).copy()
    p[:, 0] %= lx
    q = p - [0.0, p[:, 1].min(), p[:, 2].min()]  # cKDTree's box starts at 0 on every axis
    tree = cKDTree(q, boxsize=[lx, 1e9, 1e9])
    pairs = tree.query_pairs(2.0 * float(np.max(radii)), output_type="ndarray")
    i, j = (pairs[:, 0], pairs[:, 1]) if len(pairs) else (np.zeros(0, int), np.zeros(0, int))
    d = p[i] - p[j]
    d[:, 0] -= lx * np.round(d[:, 0] / lx)
    branch = np.linalg.norm(d, axis=1)
    return {"i": i, "j": j, "gap": branch - radii[i] - radii[j], "branch": branch,
            "z": 0.5 * (p[i, 2] + p[j, 2])}


def stored_strain(gaps: dict, volume: float) -> float:
    """sum(delta l) / volume over the overlapping pairs of ``gaps`` (from :func:`grain_gaps`)."""
    over = gaps["gap"] < 0
    return float(np.sum(-gaps["gap"][over] * gaps["branch"][over]) / volume)


def overlap_strain(gaps: dict, lx: float, ly: float, edges: np.ndarray) -> dict:
    """Per slice of ``edges`` (along z, by the contact's midpoint) of the pairs ``gaps`` (from
    :func:`grain_gaps`): the number of overlapping pairs, their mean overlap and the stored
    volumetric strain sum(delta l) / (lx ly dz)."""
    over = gaps["gap"] < 0
    delta, branch, z = -gaps["gap"][over], gaps["branch"][over], gaps["z"][over]
    which = np.digitize(z, edges) - 1
    ns = len(edges) - 1
    inside = (which >= 0) & (which < ns)
    count = np.bincount(which[inside], minlength=ns)
    total = np.bincount(which[inside], weights=delta[inside], minlength=ns)
    strain = np.bincount(which[inside], weights=(delta * branch)[inside], minlength=ns)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(count > 0, total / count, 0.0)
    return {"z": 0.5 * (edges[:-1] + edges[1:]), "count": count, "mean_overlap": mean,
            "strain": strain / (lx * ly * np.diff(edges)),
            "max_overlap": float(delta.max()) if len(delta) else 0.0}
