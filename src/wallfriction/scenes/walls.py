"""How the bumpy walls are built, and how well they grip.

The paper does not say how its bumpy walls were made, and the choice decides the regime at low
wall friction (docs/studies/walls.md). Two constructions, both single layers of
glued spheres whose centres lie in one plane:

- ``random``: random sequential addition of centres at least ``min_distance`` apart (default
  0.6 d; spheres of one wall may overlap) until 300 consecutive trials fail. Shallow bumps, no
  ordered direction.
- ``square``: a square lattice of pitch ``pitch`` along x and y (default 1 d), spheres of
  ``diameter`` (default 1 d): with pitch = diameter the spheres touch and leave deep pockets.

A construction is a small mapping ({"kind": "square", "pitch": 1.0, "diameter": 1.0}); every
packing, raw record and archive entry carries it (``wall_construction``, JSON) with its grip
numbers (:func:`grip`), so that a result never reads as "lattice against random" alone.
"""

from __future__ import annotations

import json
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np

# numpy and the builders are imported where the geometry needs them: the workflow compares
# constructions at Snakefile parse time (construction, as_attr), which must stay light
DEFAULTS = {"random": {"min_distance": 0.6, "diameter": 1.0},
            "square": {"pitch": 1.0, "diameter": 1.0}}
# what a packing written before the option was built with (the only construction then)
LEGACY = {"kind": "random", **DEFAULTS["random"]}


def construction(spec: dict | None) -> dict:
    """The full construction: ``spec``'s keys over its kind's defaults; None is :data:`LEGACY`.
    Unknown kinds or keys and non-positive sizes are refused (ValueError)."""
    if spec is None:
        return dict(LEGACY)
    kind = spec.get("kind")
    if kind not in DEFAULTS:
        raise ValueError(f"walls: kind {kind!r} is not one of {sorted(DEFAULTS)}")
    extra = set(spec) - {"kind"} - set(DEFAULTS[kind])
    if extra:
        raise ValueError(f"walls: {kind} walls take {sorted(DEFAULTS[kind])}, not {sorted(extra)}")
    full = {"kind": kind, **{k: float(spec.get(k, v)) for k, v in DEFAULTS[kind].items()}}
    for k, v in full.items():
        if k != "kind" and not v > 0.0:
            raise ValueError(f"walls: {k} must be > 0, got {v}")
    return full


def wall_layer(spec: dict | None, z: float, seed: int, lx: float, ly: float):
    """(positions, radii) of one wall layer of construction ``spec`` with centres at height
    ``z``, periodic in x over ``lx``, between the sidewalls y = 0 and ``ly``. The square lattice
    needs a whole number of pitches along x (the period), else ValueError."""
    from wallfriction.scenes.builders import sphere_layer

    c = construction(spec)
    if c["kind"] == "random":
        return sphere_layer([0.0, 0.0, z], [lx, ly], c["diameter"], kind="random", seed=seed,
                            periodic=(lx, 0.0), min_distance=c["min_distance"])
    nx = lx / c["pitch"]
    if abs(nx - round(nx)) > 1e-9:
        raise ValueError(f"walls: a square lattice of pitch {c['pitch']:g} does not tile the period "
                         f"l_x = {lx:g}")
    return sphere_layer([0.0, 0.0, z], [lx, ly], c["diameter"], kind="grid", spacing=c["pitch"])


def as_attr(spec: dict | None) -> str:
    """The construction as one JSON attribute (sorted keys: equal constructions, equal text)."""
    return json.dumps(construction(spec), sort_keys=True)


def from_attr(text: str | None) -> dict:
    """Inverse of :func:`as_attr`; a record without the attribute predates the option (LEGACY)."""
    return construction(None if text in (None, "") else json.loads(text))


# -- grip --------------------------------------------------------------------------------------
def rest_height(pos, radii, grain_radius: float, lx: float, ly: float, resolution: float = 0.02):
    """The height above the layer's plane at which a sphere of ``grain_radius`` rests on the
    layer, on a grid of (x, y) points (spacing ``resolution``, periodic in x; y kept at least
    ``grain_radius`` from the sidewalls, on multiples of ``resolution``): h(x, y) = max over
    wall spheres within reach of z_i + sqrt((r_i + R)^2 - rho^2) - z_plane. Points that no
    sphere reaches (a hole the grain falls through) are -inf. Returns (x, y, h), h of shape
    (len(x), len(y))."""
    import numpy as np

    pos, radii = np.asarray(pos, float), np.asarray(radii, float)
    z0 = float(np.median(pos[:, 2]))
    x = np.arange(0.0, lx, resolution)
    # on the multiples of the resolution, as x: a lattice's pockets and saddles lie on the grid
    y = np.arange(np.ceil(grain_radius / resolution - 1e-9), np.floor((ly - grain_radius) / resolution + 1e-9)
                  + 1) * resolution
    h = np.full((len(x), len(y)), -np.inf)
    for (cx, cy, cz), r in zip(pos, radii, strict=True):
        reach = r + grain_radius
        jy = slice(np.searchsorted(y, cy - reach), np.searchsorted(y, cy + reach))
        for shift in (-lx, 0.0, lx):  # periodic images along x
            ix = slice(np.searchsorted(x, cx + shift - reach), np.searchsorted(x, cx + shift + reach))
            dx = x[ix, None] - (cx + shift)
            dy = y[None, jy] - cy
            rho2 = dx * dx + dy * dy
            top = np.where(rho2 < reach * reach, cz - z0 + np.sqrt(np.maximum(reach * reach - rho2, 0.0)),
                           -np.inf)
            h[ix, jy] = np.maximum(h[ix, jy], top)
    return x, y, h


def _percolates_along_x(mask: np.ndarray) -> bool:
    """Whether the cells of ``mask`` (periodic along axis 0) hold a path once around x: three
    periods side by side, joined by a component that touches the first and last columns."""
    import numpy as np
    from scipy import ndimage

    tiled = np.concatenate([mask, mask, mask], axis=0)
    labels, _ = ndimage.label(tiled)
    first, last = set(np.unique(labels[0])) - {0}, set(np.unique(labels[-1])) - {0}
    return bool(first & last)


def escape_barrier(h: np.ndarray) -> dict:
    """From a rest-height map: ``rest_depth``, the mean over the map's pockets (local minima) of
    their height below the lowest level at which a grain can slide once around the period in x
    without rising above it (the escape level: the lowest saddle of every path along x), in d;
    ``relief``, the highest rest height minus the lowest; ``hole_fraction``, the share of the
    plane where no sphere holds a grain."""
    import numpy as np
    from scipy import ndimage

    finite = np.isfinite(h)
    if not finite.any():
        raise ValueError("grip: no wall sphere reaches the grain anywhere")
    lo, hi = float(h[finite].min()), float(h[finite].max())
    hh = np.where(finite, h, lo)  # a hole holds nothing: a grain passing it is not lifted
    a, b = lo, hi
    for _ in range(40):  # bisection on the level: 40 halvings of the relief (< 1e-12 d)
        mid = 0.5 * (a + b)
        a, b = (a, mid) if _percolates_along_x(hh <= mid) else (mid, b)
    level = b
    padded = np.concatenate([hh[-1:], hh, hh[:1]], axis=0)  # periodic in x for the minima
    minima = (ndimage.minimum_filter(padded, size=3, mode="nearest")[1:-1] == hh) & finite
    return {"rest_depth": float(level - hh[minima].mean()), "relief": hi - lo,
            "hole_fraction": float(1.0 - finite.mean())}


def layer_grip(pos, radii, lx: float, ly: float, grain_diameter: float = 1.0,
               resolution: float = 0.02) -> dict:
    """:func:`escape_barrier` of one built layer (positions, radii) for grains of
    ``grain_diameter``."""
    _, _, h = rest_height(pos, radii, 0.5 * grain_diameter, lx, ly, resolution)
    return escape_barrier(h)


def grip(spec: dict | None, lx: float = 20.0, ly: float = 10.0, seed: int = 1,
         grain_diameters=(0.9, 1.0, 1.1), resolution: float = 0.02) -> dict:
    """How well a construction holds the grains resting on it, for each grain diameter: the
    escape depth (:func:`escape_barrier`'s ``rest_depth``: how far a grain in a pocket must
    rise to slide along x), the relief and the share of holes. A square lattice of touching
    d spheres holds a d grain 0.159 d deep (pocket at sqrt(1/2) d, saddle at sqrt(3/4) d)."""
    pos, radii = wall_layer(spec, 0.0, seed, lx, ly)
    return {f"{dg:g}": layer_grip(pos, radii, lx, ly, dg, resolution) for dg in grain_diameters}


def packing_wall_attrs(packing) -> dict:
    """Attributes for every output that starts from ``packing``: its walls' construction (JSON;
    a packing written before the option holds the random layer, LEGACY) and the escape depth
    and relief of its bottom layer for a grain of diameter d, from the spheres themselves."""
    import numpy as np

    from wallfriction.io.packing import box_of

    text = packing.get("wall_construction")
    spec = from_attr(None if text is None else str(np.asarray(text)))
    lx, ly = box_of(packing)
    try:
        g = layer_grip(packing["bottom_positions"], packing["bottom_radii"], lx, ly)
    except ValueError:  # a layer that holds no grain anywhere (a test's toy walls): no grip to give
        g = {"rest_depth": float("nan"), "relief": float("nan")}
    return {"wall_construction": as_attr(spec), "wall_escape_depth": g["rest_depth"],
            "wall_relief": g["relief"]}
