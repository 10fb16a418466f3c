"""What a simulation is made of: grains, planes, rigid walls, gravity, periodic axes.

A :class:`Scene` is checked when it is built; every error names the offending item (grain
index, plane or wall name, axis) so that a bad scene fails before any work starts.

Conventions (reduced units of :mod:`wallfriction.units`):

- Grains are rigid spheres with restitution 0 and Coulomb friction; their orientation is never
  integrated (it does not matter for a sphere), their angular velocity is.
- A plane is infinite, with a prescribed velocity (at rest by default); grains live on the
  side its ``normal`` points to.
- A rigid wall is a set of glued spheres that translates as one body (it never rotates). Each
  axis has its own kinematics: ``prescribed`` velocity (``fixed`` is a prescribed zero) or
  ``free`` with the wall's ``mass``, under gravity and an applied ``force``. Walls do not
  interact with each other or with planes, only with grains.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from wallfriction import units
from wallfriction.errors import SceneError  # re-exported by wallfriction.engine

AXES = ("x", "y", "z")
# 1 % of d: ten times the deepest overlap of a packing that the engine prepared at rest
# (9.5e-4 d, archive/paper_random/prepared/N10000_seed1.nc), far below a misplaced body's tenths of d
DEFAULT_OVERLAP_TOLERANCE = 0.01


def _vec3(value, what: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (3,):
        raise SceneError(f"{what}: expected 3 components, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise SceneError(f"{what}: components must be finite, got {arr.tolist()}")
    return arr


def _check_friction(mu, what: str) -> float:
    mu = float(mu)
    if not math.isfinite(mu) or mu < 0.0:
        raise SceneError(f"{what}: friction coefficient must be >= 0 and finite, got {mu}")
    return mu


@dataclass
class Grains:
    """Spherical grains as flat arrays (structure of arrays)."""

    positions: np.ndarray
    radii: np.ndarray
    velocities: np.ndarray | None = None
    angular_velocities: np.ndarray | None = None
    density: float = units.RHO

    def __post_init__(self):
        self.positions = np.array(self.positions, dtype=float, ndmin=2)
        n = len(self.positions)
        if self.positions.shape != (n, 3):
            raise SceneError(f"grains: positions must have shape (N, 3), got {self.positions.shape}")
        radii = np.asarray(self.radii, dtype=float)
        self.radii = np.full(n, float(radii)) if radii.ndim == 0 else radii.copy()
        if self.radii.shape != (n,):
            raise SceneError(f"grains: {n} positions but {self.radii.shape[0]} radii")
        for name in ("velocities", "angular_velocities"):
            arr = getattr(self, name)
            arr = np.zeros((n, 3)) if arr is None else np.array(arr, dtype=float, ndmin=2)
            if arr.shape != (n, 3):
                raise SceneError(f"grains: {name} must have shape ({n}, 3), got {arr.shape}")
            setattr(self, name, arr)
        for name in ("positions", "velocities", "angular_velocities"):
            bad = np.flatnonzero(~np.all(np.isfinite(getattr(self, name)), axis=1))
            if bad.size:
                raise SceneError(f"grain {bad[0]}: {name} must be finite")
        bad = np.flatnonzero(~(self.radii > 0.0) | ~np.isfinite(self.radii))
        if bad.size:
            raise SceneError(f"grain {bad[0]}: radius must be > 0, got {self.radii[bad[0]]}")
        if not (self.density > 0.0 and math.isfinite(self.density)):
            raise SceneError(f"grains: density must be > 0, got {self.density}")

    def __len__(self):
        return len(self.positions)

    @property
    def masses(self) -> np.ndarray:
        return self.density * (4.0 / 3.0) * math.pi * self.radii**3


@dataclass
class Plane:
    """An infinite plane through ``point`` at t = 0; grains stay on the ``normal`` side.

    ``velocity`` is prescribed (default at rest), like a rigid wall's prescribed axes: a
    velocity in the plane is a conveyor belt (the plane stays where it is and drags the grains
    touching it), a normal component moves the plane (a piston). Planes do not rotate.

    ``wall``: the name of a :class:`RigidWall` the plane is a face of (default none). The plane
    then moves with that wall and its contacts act on it: a wall free along the plane's normal
    makes a lid that the grains push (the moving plane of docs/engine.md). Its velocity is the
    wall's (``velocity`` must be left at zero) and its friction must be the wall's.
    """

    point: np.ndarray
    normal: np.ndarray
    friction: float
    name: str = "plane"
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    wall: str | None = None

    def __post_init__(self):
        self.velocity = _vec3(self.velocity, f"plane {self.name!r} velocity")
        if self.wall is not None and np.any(self.velocity != 0.0):
            raise SceneError(f"plane {self.name!r}: a face of wall {self.wall!r} moves with it; "
                             "give the wall's motion, not the plane's velocity")
        self.point = _vec3(self.point, f"plane {self.name!r} point")
        normal = _vec3(self.normal, f"plane {self.name!r} normal")
        scale = float(np.abs(normal).max())
        if scale == 0.0:
            raise SceneError(f"plane {self.name!r}: normal must not be zero")
        normal = normal / scale  # first: the norm of a normal like [1e308, 1e308, 0] overflows
        self.normal = normal / float(np.linalg.norm(normal))
        self.friction = _check_friction(self.friction, f"plane {self.name!r}")


@dataclass
class AxisMotion:
    """Kinematics of a rigid wall along one axis: ``prescribed`` (velocity) or ``free``."""

    kind: str = "prescribed"
    velocity: float = 0.0

    def __post_init__(self):
        if self.kind == "fixed":
            self.kind, self.velocity = "prescribed", 0.0
        if self.kind not in ("prescribed", "free"):
            raise SceneError(f"axis motion must be 'prescribed', 'fixed' or 'free', got {self.kind!r}")
        self.velocity = float(self.velocity)
        if not math.isfinite(self.velocity):
            raise SceneError(f"axis motion velocity must be finite, got {self.velocity}")


@dataclass
class RigidWall:
    """A rigid body of glued spheres, translating only.

    ``sphere_positions`` are the sphere centres at t = 0. ``motion`` gives one
    :class:`AxisMotion` per axis; for a ``free`` axis the wall starts with ``velocity`` of that
    axis and moves under gravity (if ``gravity``) plus ``force``, with mass ``mass``.
    """

    name: str
    sphere_positions: np.ndarray
    sphere_radii: np.ndarray
    friction: float
    motion: tuple = (AxisMotion(), AxisMotion(), AxisMotion())
    mass: float | None = None
    force: np.ndarray = field(default_factory=lambda: np.zeros(3))
    gravity: bool = True

    def __post_init__(self):
        pos = np.array(self.sphere_positions, dtype=float, ndmin=2)
        if pos.ndim != 2 or pos.shape[1] != 3 or len(pos) == 0:
            raise SceneError(f"wall {self.name!r}: sphere_positions must have shape (K, 3), K >= 1")
        if not np.all(np.isfinite(pos)):
            raise SceneError(f"wall {self.name!r}: sphere positions must be finite")
        self.sphere_positions = pos
        radii = np.asarray(self.sphere_radii, dtype=float)
        self.sphere_radii = np.full(len(pos), float(radii)) if radii.ndim == 0 else radii.copy()
        if self.sphere_radii.shape != (len(pos),):
            raise SceneError(f"wall {self.name!r}: {len(pos)} spheres but {self.sphere_radii.size} radii")
        bad = np.flatnonzero(~(self.sphere_radii > 0.0))
        if bad.size:
            raise SceneError(f"wall {self.name!r}: sphere {bad[0]} radius must be > 0")
        self.friction = _check_friction(self.friction, f"wall {self.name!r}")
        motion = list(self.motion)
        if len(motion) != 3:
            raise SceneError(f"wall {self.name!r}: motion needs one entry per axis x, y, z")
        for k, m in enumerate(motion):
            if not isinstance(m, AxisMotion):
                try:
                    motion[k] = AxisMotion(**m) if isinstance(m, dict) else AxisMotion(m)
                except SceneError as err:
                    raise SceneError(f"wall {self.name!r} axis {AXES[k]}: {err}") from None
        self.motion = tuple(motion)
        self.force = _vec3(self.force, f"wall {self.name!r} force")
        if self.is_free:
            if self.mass is None or not (float(self.mass) > 0.0) or not math.isfinite(self.mass):
                raise SceneError(f"wall {self.name!r}: a wall free along an axis needs mass > 0")
            self.mass = float(self.mass)

    @property
    def is_free(self) -> bool:
        return any(m.kind == "free" for m in self.motion)

    @property
    def free_axes(self) -> np.ndarray:
        return np.array([m.kind == "free" for m in self.motion])

    @property
    def initial_velocity(self) -> np.ndarray:
        return np.array([m.velocity for m in self.motion])


@dataclass
class Scene:
    """Everything the engine simulates. ``periodic`` maps an axis name to the box length."""

    grains: Grains
    gravity: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, -units.G]))
    periodic: dict = field(default_factory=dict)
    planes: list = field(default_factory=list)
    walls: list = field(default_factory=list)
    grain_friction: float = 0.5
    # the deepest interpenetration a scene may start with, in d (None: any). Without the
    # position projection (opt-in) the engine never pushes an existing overlap out (restitution
    # 0, velocity-level contacts), so a body placed into another stays there for the whole run:
    # refuse it before any work starts
    overlap_tolerance: float | None = DEFAULT_OVERLAP_TOLERANCE

    def __post_init__(self):
        if not isinstance(self.grains, Grains):
            raise SceneError("scene: grains must be a Grains object")
        self.gravity = _vec3(self.gravity, "scene gravity")
        self.grain_friction = _check_friction(self.grain_friction, "grain-grain")
        lengths = np.zeros(3)
        for axis, length in dict(self.periodic).items():
            if axis not in AXES:
                raise SceneError(f"periodic: unknown axis {axis!r} (use x, y or z)")
            length = float(length)
            if not (length > 0.0 and math.isfinite(length)):
                raise SceneError(f"periodic axis {axis}: length must be > 0, got {length}")
            lengths[AXES.index(axis)] = length
        self.box_lengths = lengths  # 0 on a non-periodic axis
        names = [p.name for p in self.planes] + [w.name for w in self.walls]
        for name in names:
            if names.count(name) > 1:
                raise SceneError(f"name {name!r} is used by more than one plane or wall")
        walls = {w.name: w for w in self.walls}
        for plane in self.planes:
            if plane.wall is None:
                continue
            if plane.wall not in walls:
                raise SceneError(f"plane {plane.name!r}: no wall called {plane.wall!r}")
            if plane.friction != walls[plane.wall].friction:
                raise SceneError(f"plane {plane.name!r}: friction {plane.friction} differs from its wall "
                                 f"{plane.wall!r}'s ({walls[plane.wall].friction}); a face has the wall's")
        self._check_geometry()

    # -- checks -----------------------------------------------------------------------------
    def _check_geometry(self):
        pos = self.grains.positions
        cutoff = 2.0 * self.max_radius
        if len(pos) > 1:  # coincident centres have no contact normal (the step would make NaN)
            from scipy.spatial import cKDTree

            close = cKDTree(pos).query_pairs(1e-9 * float(self.grains.radii.min()), output_type="ndarray")
            if len(close):
                a, b = sorted(int(k) for k in close[0])
                raise SceneError(f"grains {a} and {b}: same centre {pos[a].tolist()} (coincident grains)")
        for a in range(3):
            length = self.box_lengths[a]
            if length == 0.0:
                continue
            bad = np.flatnonzero((pos[:, a] < 0.0) | (pos[:, a] >= length))
            if bad.size:
                raise SceneError(
                    f"grain {bad[0]}: {AXES[a]} = {pos[bad[0], a]:g} is outside the periodic box "
                    f"[0, {length:g})"
                )
            if length < 2.0 * cutoff:
                raise SceneError(
                    f"periodic axis {AXES[a]}: length {length:g} must be at least twice the "
                    f"largest contact distance ({cutoff:g}) for minimum-image contacts"
                )
        for plane in self.planes:
            dist = (pos - plane.point) @ plane.normal
            bad = np.flatnonzero(dist < 0.0)
            if bad.size:
                raise SceneError(f"grain {bad[0]}: centre is behind plane {plane.name!r}")
        for k, wall in enumerate(self.walls):
            for a in range(3):
                if self.box_lengths[a] > 0.0:
                    wall.sphere_positions[:, a] %= self.box_lengths[a]
            for other in self.walls[k + 1 :]:
                if self._spheres_overlap(
                    wall.sphere_positions, wall.sphere_radii,
                    other.sphere_positions, other.sphere_radii,
                ):
                    raise SceneError(f"walls {wall.name!r} and {other.name!r} overlap")
        if self.overlap_tolerance is not None:
            self._check_overlaps(float(self.overlap_tolerance))

    def _check_overlaps(self, tolerance: float):
        found = self.interpenetrations()
        beyond = [o for o in found if o[2] > tolerance]
        if beyond:
            a, b, depth = beyond[0]
            raise SceneError(
                f"{a} and {b} overlap by {depth:.3g} d, more than the scene's overlap_tolerance "
                f"{tolerance:g} d ({len(beyond)} pair(s) beyond it): the engine pushes no overlap "
                "out unless its position projection is on, so move the bodies apart (or raise "
                "overlap_tolerance to run as is)"
            )

    def interpenetrations(self) -> list[tuple[str, str, float]]:
        """Every pair of bodies that interpenetrate now, deepest first: (body, body, depth in d)
        for grain-grain (minimum image), grain-plane and grain-wall-sphere pairs."""
        from scipy.spatial import cKDTree

        pos, radii = self.grains.positions, self.grains.radii
        if len(pos) == 0:
            return []
        spheres = [(w, w.sphere_positions) for w in self.walls]
        # a tree over a box that is periodic where the scene is and wide enough elsewhere that
        # no pair meets across its far side
        every = np.vstack([pos] + [p for _, p in spheres])
        low = np.where(self.box_lengths > 0.0, 0.0, every.min(axis=0) - 1.0)
        reach = 2.0 * self.max_radius
        box = np.where(self.box_lengths > 0.0, self.box_lengths,
                       every.max(axis=0) - low + 2.0 * reach + 1.0)

        def tree(points):
            return cKDTree(np.clip(points - low, 0.0, np.nextafter(box, 0.0)), boxsize=box)

        grains = tree(pos)
        found = []
        pairs = grains.query_pairs(2.0 * float(radii.max()), output_type="ndarray")
        if len(pairs):
            d = self._minimum_image(pos[pairs[:, 0]] - pos[pairs[:, 1]])
            depth = radii[pairs[:, 0]] + radii[pairs[:, 1]] - np.linalg.norm(d, axis=1)
            found += [(f"grains {i}", f"{j}", x)
                      for (i, j), x in zip(pairs.tolist(), depth.tolist(), strict=True) if x > 0.0]
        for plane in self.planes:
            depth = radii - (pos - plane.point) @ plane.normal
            found += [(f"grain {i}", f"plane {plane.name!r}", float(depth[i]))
                      for i in np.flatnonzero(depth > 0.0)]
        for wall, points in spheres:
            near = tree(points).sparse_distance_matrix(
                grains, float(wall.sphere_radii.max() + radii.max()), output_type="ndarray")
            depth = wall.sphere_radii[near["i"]] + radii[near["j"]] - near["v"]
            found += [(f"grain {j}", f"wall {wall.name!r} sphere {i}", float(x))
                      for i, j, x in zip(near["i"].tolist(), near["j"].tolist(), depth.tolist(), strict=True)
                      if x > 0.0]
        return sorted(found, key=lambda o: -o[2])

    def _minimum_image(self, d: np.ndarray) -> np.ndarray:
        """Separations ``d`` (..., 3) in place, each periodic axis's to its nearest image."""
        for a in range(3):
            length = self.box_lengths[a]
            if length > 0.0:
                d[..., a] -= length * np.round(d[..., a] / length)
        return d

    def _spheres_overlap(self, pa, ra, pb, rb) -> bool:
        for start in range(0, len(pa), 512):
            d = self._minimum_image(pa[start : start + 512, None, :] - pb[None, :, :])
            dist = np.sqrt((d**2).sum(-1))
            if np.any(dist < ra[start : start + 512, None] + rb[None, :] - 1e-12):
                return True
        return False

    # -- derived ------------------------------------------------------------------------------
    @property
    def max_radius(self) -> float:
        r = [self.grains.radii.max()] if len(self.grains) else [0.0]
        r += [w.sphere_radii.max() for w in self.walls]
        return float(max(r))

    @property
    def uses_friction(self) -> bool:
        """Whether any contact can carry a tangential impulse (else no angular velocities)."""
        return (
            self.grain_friction > 0.0
            or any(p.friction > 0.0 for p in self.planes)
            or any(w.friction > 0.0 for w in self.walls)
        )
