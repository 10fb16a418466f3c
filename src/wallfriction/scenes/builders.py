"""Geometric generators used by scene files and scene builders (no physics here).

- :func:`lattice_grains`: grains on a simple cubic lattice, polydisperse, with jitter; a loose
  start that gravity packs.
- :func:`sphere_layer`: one layer of glued spheres for a rigid wall, either on a square grid or
  disordered (random sequential addition, periodic where the box is), optionally with a hole.
"""

from __future__ import annotations

import math

import numpy as np


def uniform_diameters(n: int, dmin: float, dmax: float, rng: np.random.Generator) -> np.ndarray:
    """Diameters uniform in number on [dmin, dmax] (the paper's polydispersity)."""
    if not 0.0 < dmin <= dmax:
        raise ValueError(f"need 0 < dmin <= dmax, got {dmin}, {dmax}")
    return rng.uniform(dmin, dmax, n) if dmax > dmin else np.full(n, dmin)


def lattice_grains(origin, counts, spacing, dmin, dmax, jitter=0.0, seed=0):
    """Centres on a simple cubic lattice and radii; returns (positions, radii).

    ``spacing`` must exceed ``dmax + 2 jitter`` so that no two grains overlap.
    """
    counts = [int(c) for c in counts]
    if spacing < dmax + 2.0 * jitter - 1e-12:
        raise ValueError(
            f"lattice spacing {spacing} is below dmax + 2 jitter = {dmax + 2 * jitter}: grains "
            "would overlap"
        )
    rng = np.random.default_rng(seed)
    idx = np.indices(counts).reshape(3, -1).T.astype(float)
    pos = np.asarray(origin, float) + spacing * idx
    pos += rng.uniform(-jitter, jitter, pos.shape)
    radii = 0.5 * uniform_diameters(len(pos), dmin, dmax, rng)
    return pos, radii


MAX_LAYER_SPHERES = 1_000_000


def sphere_layer(origin, size, diameter, kind="random", spacing=None, z_jitter=0.0, seed=0,
                 periodic=(0.0, 0.0), hole=None, min_distance=None, fill_attempts=300):
    """Centres and radii of one layer of spheres of ``diameter`` in the plane z = origin[2].

    kind ``grid``: square grid of pitch ``spacing`` (default: the diameter).
    kind ``random``: random sequential addition of centres at least ``min_distance`` apart
    (default 0.6 diameter: glued spheres of one wall may overlap) until ``fill_attempts``
    consecutive trials fail. Near saturation every point of the plane lies within
    ``min_distance`` of a centre, so a grain of diameter above ``2 min_distance - diameter``
    cannot pass; the layer is disordered, so it neither crystallises the grains above it nor
    offers them a direction to slide along.
    ``periodic`` gives the periods along x and y (0: none), respected by the random layer.
    ``hole``: {"center": [x, y], "radius": r}, a disc left empty (an orifice).
    """
    ox, oy, oz = (float(c) for c in origin)
    lx, ly = (float(c) for c in size)
    rng = np.random.default_rng(seed)
    r = 0.5 * float(diameter)
    # one sphere per pitch^2 (grid) or per dmin^2 at most (random): refuse a layer too large to
    # build before building it (a diameter of 1e-308 asked for 1e617 spheres)
    cell = float(spacing or diameter) if kind == "grid" else (
        0.6 * float(diameter) if min_distance is None else float(min_distance))
    estimate = (lx / cell) * (ly / cell) if cell > 0.0 else math.inf
    if not estimate <= MAX_LAYER_SPHERES:
        raise ValueError(f"a {kind} layer of {lx:g} x {ly:g} at a spacing of {cell:g} would hold about "
                         f"{estimate:.3g} spheres, more than {MAX_LAYER_SPHERES}")
    if kind == "grid":
        pitch = float(spacing or diameter)
        nx, ny = max(1, int(round(lx / pitch))), max(1, int(round(ly / pitch)))
        gx, gy = np.meshgrid((np.arange(nx) + 0.5) * lx / nx, (np.arange(ny) + 0.5) * ly / ny,
                             indexing="ij")
        xy = np.stack([gx.ravel() + ox, gy.ravel() + oy], axis=1)
    elif kind == "random":
        dmin = 0.6 * float(diameter) if min_distance is None else float(min_distance)
        xy = _random_sequential_addition(ox, oy, lx, ly, dmin, periodic, rng, fill_attempts)
    else:
        raise ValueError(f"unknown layer kind {kind!r} (grid or random)")
    if hole is not None:
        c = np.asarray(hole["center"], float)
        keep = np.hypot(xy[:, 0] - c[0], xy[:, 1] - c[1]) >= float(hole["radius"]) + r
        xy = xy[keep]
    z = oz + rng.uniform(-z_jitter, z_jitter, len(xy))
    return np.column_stack([xy, z]), np.full(len(xy), r)


def _random_sequential_addition(ox, oy, lx, ly, dmin, periodic, rng, fill_attempts):
    cell = dmin
    nx, ny = max(1, int(lx / cell)), max(1, int(ly / cell))
    grid: dict[tuple[int, int], list[int]] = {}
    pts: list[tuple[float, float]] = []
    fails = 0
    px, py = periodic
    while fails < fill_attempts:
        x, y = rng.uniform(0.0, lx), rng.uniform(0.0, ly)
        cx, cy = min(int(x / lx * nx), nx - 1), min(int(y / ly * ny), ny - 1)
        ok = True
        for ix in range(cx - 1, cx + 2):
            for iy in range(cy - 1, cy + 2):
                kx = ix % nx if px else ix
                ky = iy % ny if py else iy
                for k in grid.get((kx, ky), ()):
                    dx = x - pts[k][0]
                    dy = y - pts[k][1]
                    if px:
                        dx -= px * round(dx / px)
                    if py:
                        dy -= py * round(dy / py)
                    if dx * dx + dy * dy < dmin * dmin:
                        ok = False
                        break
                if not ok:
                    break
            if not ok:
                break
        if ok:
            grid.setdefault((cx, cy), []).append(len(pts))
            pts.append((x, y))
            fails = 0
        else:
            fails += 1
    xy = np.array(pts).reshape(-1, 2)
    xy[:, 0] += ox
    xy[:, 1] += oy
    return xy
