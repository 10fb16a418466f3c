"""Verlet candidate lists built with cell lists; periodic axes by minimum image.

All spheres (grains first, then the spheres of every rigid wall) share one cell grid. A pair
(a, b), a < b, is a candidate when its centre distance is below r_a + r_b + skin; wall-wall pairs
are never candidates. The list is reused until some sphere has moved far enough that a new
contact could be missed (see :mod:`wallfriction.engine.step`), so full rebuilds are rare and
their cost is linear in the number of spheres.
"""

import math

import numpy as np

from wallfriction.engine.jit import kernel


@kernel
def min_image(d, length):
    """Minimum-image component of a separation along an axis of period ``length`` (0: none)."""
    if length > 0.0:
        d -= length * math.floor(d / length + 0.5)
    return d


@kernel
def _cell_grid(pos, box, cutoff):
    """Origin, cell size and cell count per axis for a grid with cells >= ``cutoff``."""
    lo = np.empty(3)
    size = np.empty(3)
    count = np.empty(3, dtype=np.int64)
    for a in range(3):
        if box[a] > 0.0:
            lo[a] = 0.0
            extent = box[a]
        else:
            mn = np.inf
            mx = -np.inf
            for i in range(pos.shape[0]):
                mn = min(mn, pos[i, a])
                mx = max(mx, pos[i, a])
            lo[a] = mn
            extent = max(mx - mn, 1e-9) * (1.0 + 1e-9)
        count[a] = max(1, int(extent / cutoff))
        size[a] = extent / count[a]
    return lo, size, count


@kernel
def _neighbour_offsets(count, periodic):
    """Distinct cell offsets along one axis (-1, 0, 1, deduplicated for short periodic axes)."""
    offsets = np.empty(3, dtype=np.int64)
    k = 0
    for o in (-1, 0, 1):
        if periodic:
            dup = False
            for m in range(k):
                if (offsets[m] - o) % count == 0:
                    dup = True
            if not dup:
                offsets[k] = o
                k += 1
        else:
            offsets[k] = o
            k += 1
    return offsets[:k]


@kernel
def _axis_cell(x, lo, size, count):
    c = int(math.floor((x - lo) / size))
    return min(max(c, 0), count - 1)


@kernel
def _cell_of(pos, i, lo, size, count):
    cx = _axis_cell(pos[i, 0], lo[0], size[0], count[0])
    cy = _axis_cell(pos[i, 1], lo[1], size[1], count[1])
    cz = _axis_cell(pos[i, 2], lo[2], size[2], count[2])
    return (cx * count[1] + cy) * count[2] + cz


@kernel
def _sort_into_cells(pos, lo, size, count):
    n = pos.shape[0]
    cell = np.empty(n, dtype=np.int64)
    for i in range(n):
        cell[i] = _cell_of(pos, i, lo, size, count)
    ncells = count[0] * count[1] * count[2]
    start = np.zeros(ncells + 1, dtype=np.int64)
    for i in range(n):
        start[cell[i] + 1] += 1
    for c in range(ncells):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    for i in range(n):
        order[fill[cell[i]]] = i
        fill[cell[i]] += 1
    return cell, start, order


@kernel
def _scan_pairs(pos, radius, n_grains, box, skin, grid, cells, out_a, out_b):
    """Visit candidate pairs in cell order; write them if ``out_a`` is large enough.
    ``grid``: (lo, size, count) of the cells; ``cells``: (start, order) of the sorted spheres.

    Returns the number of pairs found (a first call with empty outputs counts them).
    """
    lo, size, count = grid
    start, order = cells
    offx = _neighbour_offsets(count[0], box[0] > 0.0)
    offy = _neighbour_offsets(count[1], box[1] > 0.0)
    offz = _neighbour_offsets(count[2], box[2] > 0.0)
    cap = out_a.shape[0]
    npairs = 0
    for s in range(order.shape[0]):
        a = order[s]
        ca0 = _axis_cell(pos[a, 0], lo[0], size[0], count[0])
        ca1 = _axis_cell(pos[a, 1], lo[1], size[1], count[1])
        ca2 = _axis_cell(pos[a, 2], lo[2], size[2], count[2])
        for ox in offx:
            cx = ca0 + ox
            if box[0] > 0.0:
                cx %= count[0]
            elif cx < 0 or cx >= count[0]:
                continue
            for oy in offy:
                cy = ca1 + oy
                if box[1] > 0.0:
                    cy %= count[1]
                elif cy < 0 or cy >= count[1]:
                    continue
                for oz in offz:
                    cz = ca2 + oz
                    if box[2] > 0.0:
                        cz %= count[2]
                    elif cz < 0 or cz >= count[2]:
                        continue
                    c = (cx * count[1] + cy) * count[2] + cz
                    for t in range(start[c], start[c + 1]):
                        b = order[t]
                        if b <= a or (a >= n_grains and b >= n_grains):
                            continue
                        dx = min_image(pos[b, 0] - pos[a, 0], box[0])
                        dy = min_image(pos[b, 1] - pos[a, 1], box[1])
                        dz = min_image(pos[b, 2] - pos[a, 2], box[2])
                        reach = radius[a] + radius[b] + skin
                        if dx * dx + dy * dy + dz * dz < reach * reach:
                            if npairs < cap:
                                out_a[npairs] = a
                                out_b[npairs] = b
                            npairs += 1
    return npairs


def build_pairs(pos, radius, n_grains, box, skin):
    """Candidate pairs (a, b), a < b, among all spheres; wall-wall pairs excluded.

    Parameters
    ----------
    pos, radius : (S, 3), (S,) arrays of all sphere centres and radii, grains first.
    n_grains : number of grains (spheres with index >= n_grains belong to walls).
    box : (3,) period of each axis, 0 where the axis is not periodic.
    skin : extra distance beyond contact within which a pair is listed.

    Returns
    -------
    (a, b) : int64 arrays of equal length.
    """
    if len(pos) == 0:
        return np.empty(0, np.int64), np.empty(0, np.int64)
    cutoff = 2.0 * float(radius.max()) + skin
    lo, size, count = _cell_grid(pos, box, cutoff)
    _, start, order = _sort_into_cells(pos, lo, size, count)
    empty = np.empty(0, np.int64)
    n = _scan_pairs(pos, radius, n_grains, box, skin, (lo, size, count), (start, order), empty, empty)
    a = np.empty(n, np.int64)
    b = np.empty(n, np.int64)
    _scan_pairs(pos, radius, n_grains, box, skin, (lo, size, count), (start, order), a, b)
    return a, b


@kernel
def _scan_planes(pos, radius, points, normals, skin, out_g, out_p):
    cap = out_g.shape[0]
    n = 0
    for i in range(pos.shape[0]):
        for k in range(points.shape[0]):
            d = (
                (pos[i, 0] - points[k, 0]) * normals[k, 0]
                + (pos[i, 1] - points[k, 1]) * normals[k, 1]
                + (pos[i, 2] - points[k, 2]) * normals[k, 2]
            )
            if d - radius[i] < skin:
                if n < cap:
                    out_g[n] = i
                    out_p[n] = k
                n += 1
    return n


def build_plane_pairs(pos, radius, points, normals, skin):
    """Candidate (grain, plane) pairs: grains within ``skin`` of a plane."""
    empty = np.empty(0, np.int64)
    if len(points) == 0 or len(pos) == 0:
        return empty, empty
    n = _scan_planes(pos, radius, points, normals, skin, empty, empty)
    g = np.empty(n, np.int64)
    p = np.empty(n, np.int64)
    _scan_planes(pos, radius, points, normals, skin, g, p)
    return g, p


@kernel
def max_displacement(pos, ref, box):
    """Largest minimum-image displacement of any sphere since the reference positions."""
    worst = 0.0
    for i in range(pos.shape[0]):
        dx = min_image(pos[i, 0] - ref[i, 0], box[0])
        dy = min_image(pos[i, 1] - ref[i, 1], box[1])
        dz = min_image(pos[i, 2] - ref[i, 2], box[2])
        worst = max(worst, dx * dx + dy * dy + dz * dz)
    return math.sqrt(worst)
