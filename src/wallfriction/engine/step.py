"""The Moreau-Jean time step as a fixed list of named stages.

    refresh_pairs   Verlet candidate lists, rebuilt only when a contact could be missed
    gather          active contacts (gap < alert), normals, gap terms
    free_velocity   v_free = v + h (g + F / m); prescribed walls take their velocity
    prepare         local Delassus blocks; warm start from the stored global impulses
    solve           nonlinear Gauss-Seidel until the Quad measure is below tol
    diagnose        Signorini-Coulomb residual, overlaps, work of the impulses
    store_impulses  impulses back onto the persistent pairs (global frame)
    project         (opt-in, projection_slop > 0) overlaps beyond the slop pushed back out,
                    positions only (engine/projection.py)
    integrate       x += h ((1 - theta) v_begin + theta v_end), periodic wrap

Restitution is 0, so there is no restitution stage. Without projection an existing overlap is
never pushed back (no energy is injected), and what unconverged solves leave accumulates;
projection moves positions, never velocities, so it injects no kinetic energy either.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field

import numba
import numpy as np
from numba import literal_unroll

from wallfriction.engine import cells, contacts, kinds, nlgs, projection, solver
from wallfriction.engine.jit import kernel, start_thread_pool
from wallfriction.engine.scene import AxisMotion, Scene
from wallfriction.engine.state import Bodies, Obstacles, Pairs
from wallfriction.engine.threads import ThreadChoice
from wallfriction.errors import SimulationError  # re-exported by wallfriction.engine
from wallfriction.settings import SolverSettings  # the table of options: settings.SOLVER_OPTIONS


@dataclass
class StepReport:
    """What a step reports on itself."""

    sweeps: int
    quad: float
    converged: bool
    residual: float
    max_overlap: float
    mean_overlap: float
    n_contacts: int
    n_loaded: int
    impulse_work: float  # kinetic energy change caused by the contact impulses (<= 0)
    rebuilt: bool
    seconds: dict = field(default_factory=dict)
    threads: int = 1  # numba threads of the solve
    projection_sweeps: int = 0  # sweeps of the position projection (0: off)
    projection_excess: float = 0.0  # largest overlap beyond the slop in its last sweep (d)


# The StepReport fields recorded per step in output files, with (units, long_name).
STEP_FIELDS = {
    "sweeps": ("1", "NLGS sweeps"),
    "quad": ("1", "Quad convergence measure at exit"),
    "converged": ("1", "1 if quad < tol"),
    "residual": ("1", "natural-map residual, relative"),
    "max_overlap": ("d", "largest overlap of any contact, loaded or not"),
    "mean_overlap": ("d", "mean overlap of loaded contacts"),
    "n_contacts": ("1", "active contacts"),
    "impulse_work": ("m g d", "kinetic energy change due to contact impulses"),
}


class Simulation:
    """A scene integrated in time. State arrays are public and may be read between steps.

    Parameters
    ----------
    scene : the :class:`Scene` to simulate (copied).
    settings : :class:`SolverSettings`.

    State, all in the global frame and reduced units, after the last step:

    - ``x``, ``v``, ``w`` (n_grains, 3): grain centres (wrapped into the periodic box),
      velocities, angular velocities; ``radius``, ``mass`` (n_grains,).
    - ``wall_disp``, ``wall_v`` (n_walls, 3): each rigid wall's displacement since t = 0 and
      its velocity, walls in the scene's order; ``plane_disp`` (n_planes, 3) likewise for the
      planes (their velocity is prescribed).
    - ``wall_force``, ``plane_force`` (n_walls or n_planes, 3): the mean force *of the grains
      on* each wall or plane over the last step, ``-sum P / h`` over its contacts (a grain
      resting on a floor plane gives ``plane_force[k, 2] = -m g``; the walls' own weight and
      applied force are not included).
    - :meth:`contact_arrays`: the last step's contacts, with the conventions of
      :mod:`wallfriction.engine.contacts`; :mod:`wallfriction.observe` turns them into
      forces, contact points and per-grain moments.
    """

    def __init__(self, scene: Scene, settings: SolverSettings | None = None):
        # before any cached solver runs a prange (engine/jit.py)
        self.thread_choice = ThreadChoice(start_thread_pool())
        self.scene = scene
        self.settings = settings or SolverSettings()
        g = scene.grains
        self.n_grains = len(g)
        self.x = g.positions.copy()
        self.v = g.velocities.copy()
        self.w = g.angular_velocities.copy()
        self.radius = g.radii.copy()
        self.mass = g.masses
        self.inv_m = 1.0 / self.mass
        inertia = 0.4 * self.mass * self.radius**2  # solid sphere
        self.rot = self.radius / inertia  # dw = -(r / I) n x dP
        self.rotation = scene.uses_friction
        if not self.rotation:
            self.w[:] = 0.0
        self.gravity = scene.gravity.copy()
        self.box = scene.box_lengths.copy()
        self.grain_friction = scene.grain_friction
        self.time = 0.0
        self.steps_done = 0

        walls = scene.walls
        self.n_walls = len(walls)
        self.wall_names = [w.name for w in walls]
        self.wall_disp = np.zeros((self.n_walls, 3))
        self.wall_v = np.array([w.initial_velocity for w in walls]).reshape(-1, 3)
        self.wall_invm = np.zeros((self.n_walls, 3))
        self.wall_ext_acc = np.zeros((self.n_walls, 3))
        self.wall_prescribed_v = self.wall_v.copy()
        self.wall_is_free = np.array([w.is_free for w in walls], dtype=np.bool_)
        for k, w in enumerate(walls):
            free = w.free_axes
            if free.any():
                self.wall_invm[k, free] = 1.0 / w.mass
                acc = w.force / w.mass + (self.gravity if w.gravity else 0.0)
                self.wall_ext_acc[k, free] = acc[free]
        self.wall_mass = np.array([w.mass if w.is_free else np.inf for w in walls])
        self.ws_pos0 = np.concatenate([w.sphere_positions for w in walls]) if walls else np.zeros((0, 3))
        self.ws_r = np.concatenate([w.sphere_radii for w in walls]) if walls else np.zeros(0)
        self.ws_wall = np.concatenate(
            [np.full(len(w.sphere_radii), k, np.int64) for k, w in enumerate(walls)]
        ) if walls else np.zeros(0, np.int64)
        self.n_planes = len(scene.planes)
        self.plane_names = [p.name for p in scene.planes]
        self.pl_pt0 = np.array([p.point for p in scene.planes]).reshape(-1, 3)
        self.pl_n = np.array([p.normal for p in scene.planes]).reshape(-1, 3)
        self.pl_v = np.array([p.velocity for p in scene.planes]).reshape(-1, 3)
        # the wall each plane is a face of (-1: none); such a plane moves with its wall
        self.pl_wall = np.array([self.wall_names.index(p.wall) if p.wall is not None else -1
                                 for p in scene.planes], np.int64)
        self.plane_disp = np.zeros((self.n_planes, 3))  # displacement of each plane since t = 0
        self.pl_pt = self.pl_pt0.copy()
        self._plane_disp_ref = np.zeros(self.n_planes)  # normal displacement at the last rebuild
        # friction and velocity of the static bodies: walls first, then planes
        self.static_mu = np.concatenate(
            [[w.friction for w in walls], [p.friction for p in scene.planes]]
        ).astype(float)
        self.static_v = np.zeros((self.n_walls + self.n_planes, 3))
        self.static_v[self.n_walls:] = self.pl_v

        n_all = self.n_grains + len(self.ws_r)
        self.sph_pos = np.zeros((n_all, 3))
        self.sph_r = np.concatenate([self.radius, self.ws_r])
        self._pairs_ref = None
        self._skin = float(self.settings.skin)
        e = np.empty(0, np.int64)
        self.gg_a, self.gg_b, self.gw_g, self.gw_s, self.gp_g, self.gp_p = e, e, e, e, e, e
        self.P_gg = np.zeros((0, 3))
        self.P_gw = np.zeros((0, 3))
        self.P_gp = np.zeros((0, 3))
        self.cs = contacts.ContactSet(1)
        self.wall_force = np.zeros((self.n_walls, 3))
        self.plane_force = np.zeros((self.n_planes, 3))
        self.history = np.zeros(0)
        self.n_rebuilds = 0
        self.last_dt = 0.0
        self.slab_bounds = contacts.slab_bounds(self.settings.slabs)

    # -- stages ---------------------------------------------------------------------------
    def _place_spheres(self):
        _place_spheres(self.x, self.ws_pos0, self.ws_wall, self.wall_disp, self.box, self.sph_pos)

    def refresh_pairs(self, alert: float) -> bool:
        """Rebuild the candidate lists if some sphere moved far enough to miss a contact."""
        self._place_spheres()
        if alert > 0.5 * self._skin:
            self._skin = 2.0 * alert
            self._pairs_ref = None
        if self._pairs_ref is not None:
            moved = cells.max_displacement(self.sph_pos, self._pairs_ref, self.box)
            if self.n_planes:  # a grain and a plane approach by at most twice the larger move
                moved = max(moved, float(np.abs(self._plane_normal_disp() - self._plane_disp_ref).max()))
            # two spheres approach by at most twice the largest displacement
            if 2.0 * moved < self._skin - alert:
                return False
        self._rebuild_pairs()
        return True

    def _rebuild_pairs(self):
        a, b = cells.build_pairs(self.sph_pos, self.sph_r, self.n_grains, self.box, self._skin)
        wall = b >= self.n_grains
        old = (self.gg_a, self.gg_b, self.P_gg, self.gw_g, self.gw_s, self.P_gw)
        self.gg_a, self.gg_b = a[~wall], b[~wall]
        self.gw_g, self.gw_s = a[wall], b[wall] - self.n_grains
        gp_old = (self.gp_g, self.gp_p, self.P_gp)
        self.gp_g, self.gp_p = cells.build_plane_pairs(
            self.x, self.radius, self.pl_pt, self.pl_n, self._skin
        )
        n_s = max(len(self.ws_r), 1)
        self.P_gg = _carry(old[0], old[1], old[2], self.gg_a, self.gg_b, self.n_grains)
        self.P_gw = _carry(old[3], old[4], old[5], self.gw_g, self.gw_s, n_s)
        self.P_gp = _carry(gp_old[0], gp_old[1], gp_old[2], self.gp_g, self.gp_p, max(self.n_planes, 1))
        cap = len(self.gg_a) + len(self.gw_g) + len(self.gp_g)
        if cap > self.cs.cap:
            self.cs = contacts.ContactSet(int(cap * 1.25) + 16)
        self._pairs_ref = self.sph_pos.copy()
        self._plane_disp_ref = self._plane_normal_disp()
        self.n_rebuilds += 1

    def _plane_normal_disp(self) -> np.ndarray:
        return (self.plane_disp * self.pl_n).sum(1)

    def alert_distance(self, h: float) -> float:
        """Alert distance for step h: at least 2 h v_max, walls included."""
        vmax = float(np.sqrt((self.v**2).sum(1).max())) if self.n_grains else 0.0
        if self.rotation and self.n_grains:
            vmax += float(np.sqrt((self.w**2).sum(1).max()) * self.radius.max())
        if self.n_walls:
            vmax = max(vmax, float(np.sqrt((self.wall_v**2).sum(1).max())))
        return max(self.settings.alert, 2.0 * h * vmax)

    # -- the step ---------------------------------------------------------------------------
    def step(self, h: float, record_history: bool = False, cold: bool = False) -> StepReport:
        """Advance by one time step ``h``; returns the step's :class:`StepReport`.

        ``record_history`` keeps the Quad measure after every sweep in ``self.history``;
        ``cold`` ignores the stored impulses for this step (for convergence studies).
        """
        ctx = self.prepare(h, cold=cold)
        st = self.settings
        self.history = np.zeros(st.max_sweeps) if record_history else np.zeros(0)
        choice = self.thread_choice if st.adaptive_threads and self.thread_choice.active else None
        threads = choice.next_threads() if choice else numba.get_num_threads()
        if choice:
            numba.set_num_threads(threads)
        t3 = time.perf_counter()
        try:
            sweeps, quad = self.solve(st.tol, st.max_sweeps, self.history)
        finally:
            if choice:
                numba.set_num_threads(choice.threads)
        ctx["seconds"]["solve"] = time.perf_counter() - t3
        if choice:
            choice.record(ctx["seconds"]["solve"], sweeps)
        if record_history:
            self.history = self.history[:sweeps]
        ctx["threads"] = threads
        return self.finish(ctx, sweeps, quad)

    def prepare(self, h: float, cold: bool = False) -> dict:
        """Stages up to the solve: pairs, gather, free velocities, Delassus, warm start."""
        if not (h > 0.0 and math.isfinite(h)):
            raise ValueError(f"time step must be > 0, got {h}")
        st = self.settings
        clock = time.perf_counter
        t0 = clock()
        alert = self.alert_distance(h)
        rebuilt = self.refresh_pairs(alert)
        t1 = clock()

        cs = self.cs
        pairs = Pairs(self.gg_a, self.gg_b, self.gw_g, self.gw_s, self.gp_g, self.gp_p)
        obstacles = Obstacles(self.sph_pos[self.n_grains:], self.ws_r, self.ws_wall, self.wall_v,
                              self.wall_is_free, self.n_walls, self.pl_pt, self.pl_n, self.pl_v,
                              self.pl_wall)
        step = (float(alert), float(h), float(st.theta))
        cs.n = contacts.gather(self.x, self.v, self.radius, pairs, obstacles, self.box, step,
                               cs.geometry(), cs.start)
        self._partition()
        t2 = clock()

        ctx = {"h": h, "rebuilt": rebuilt, "v_begin": self.v.copy(),
               "wall_v_begin": self.wall_v.copy()}
        self.v += h * self.gravity
        free_axes = self.wall_invm > 0.0
        self.wall_v = np.where(free_axes, self.wall_v + h * self.wall_ext_acc, self.wall_prescribed_v)
        self.static_v[: self.n_walls] = self.wall_v
        ctx["ke_free"] = self.kinetic_energy()

        C, B = cs.contacts(), self.bodies()
        contacts.delassus(C, B, self.grain_friction, self.static_mu)
        contacts.warm_start(C, cs.src, self.stored_impulses(), st.warm_start and not cold)
        nlgs.apply_impulses(C, cs.impulse, B)
        ctx["seconds"] = {"pairs": t1 - t0, "gather": t2 - t1, "prepare": clock() - t2}
        return ctx

    def _partition(self):
        """Order the gathered contacts by slab along x (SolverSettings.slabs), and number the
        grains slab by slab for the solve (``_slab_perm``), so that threads sweeping different
        slabs never write to the same cache line (with the grains' own numbering, false
        sharing held two threads to 1.2x of one)."""
        n_dom = self.settings.slabs
        self.slab_bounds = contacts.slab_bounds(n_dom)
        if n_dom <= 1 or self.n_grains == 0:
            return
        if self.box[0] > 0.0:
            origin, length = 0.0, float(self.box[0])
        else:
            lo, hi = float(self.x[:, 0].min()), float(self.x[:, 0].max())
            origin, length = lo, max(hi - lo, 1e-12) * (1.0 + 1e-12)
        cs = self.cs
        slab = np.clip(np.floor((self.x[:, 0] - origin) / length * n_dom), 0, n_dom - 1).astype(np.int64)
        # interface contacts of two boundaries share no grain when a slab spans 2 diameters
        split = length / n_dom > 4.0 * float(self.radius.max())
        contacts.partition_domains(cs.start, cs.geometry(), slab, self.x, self.radius,
                                   (float(origin), float(length), int(n_dom), bool(split)),
                                   self.slab_bounds)
        self._slab_perm = np.argsort(slab, kind="stable")
        self._slab_rank = np.empty_like(self._slab_perm)
        self._slab_rank[self._slab_perm] = np.arange(self.n_grains)

    def sweep_order(self) -> np.ndarray:
        """The order in which a sweep visits the prepared contacts."""
        cs = self.cs
        return nlgs.sweep_order(cs.start, self.slab_bounds, self.settings.slabs)

    def bodies(self, perm=None) -> Bodies:
        """The solve's view of the bodies (engine/state.py); ``perm``: the grains renumbered
        (copies, to be written back)."""
        v, w, radius, inv_m, rot = self.v, self.w, self.radius, self.inv_m, self.rot
        if perm is not None:
            v, w, radius, inv_m, rot = v[perm], w[perm], radius[perm], inv_m[perm], rot[perm]
        return Bodies(v, w, radius, inv_m, rot, self.static_v, self.wall_v, self.wall_invm, self.rotation)

    def stored_impulses(self) -> tuple:
        """The pair groups' stored impulses, in the order of kinds.GROUPS."""
        return self.P_gg, self.P_gw, self.P_gp

    def solve(self, tol: float, max_sweeps: int, history=None):
        """NLGS sweeps on the prepared contacts (engine/solver.py). Returns (sweeps, quad)."""
        cs = self.cs
        st = self.settings
        n = cs.n
        slabbed = st.slabs > 1
        if slabbed:  # the same arithmetic on the grains numbered slab by slab (see _partition)
            perm, rank = self._slab_perm, self._slab_rank
            cj = cs.cj[:n].copy()
            for q in np.flatnonzero(kinds.SPLIT == kinds.PAIR):  # the kinds whose j is a grain
                lo, hi = cs.start[q], cs.start[q + 1]
                cj[lo:hi] = rank[cj[lo:hi]]
            C, B = cs.contacts(rank[cs.ci[:n]], cj), self.bodies(perm)
        else:
            C, B = cs.contacts(), self.bodies()
        S = solver.schedule(tol, max_sweeps, st.slabs if slabbed else 1, st.momentum, st.active_every,
                            st.active_scale)
        out = solver.solve(C, B, S, self.slab_bounds, np.zeros(0) if history is None else history)
        if slabbed:
            self.v[perm] = B.v
            self.w[perm] = B.w
        return out

    def finish(self, ctx: dict, sweeps: int, quad: float) -> StepReport:
        """Stages after the solve: checks, diagnostics, impulse storage, positions."""
        clock = time.perf_counter
        t4 = clock()
        h = ctx["h"]
        theta = self.settings.theta
        cs = self.cs
        n = cs.n
        if not (math.isfinite(quad) and np.isfinite(self.v).all() and np.isfinite(self.wall_v).all()):
            raise SimulationError(
                f"step {self.steps_done} (t = {self.time:g}): non-finite velocities or solver "
                f"measure (quad = {quad}); the time step {h:g} may be too large for this scene"
            )
        C = cs.contacts()
        residual, max_ov, mean_ov, loaded = nlgs.diagnose(C, self.bodies(), cs.gap)
        impulse_work = self.kinetic_energy() - ctx["ke_free"]
        force = np.zeros((self.n_walls + self.n_planes, 3))
        _body_forces(C, 1.0 / h, force)
        self.wall_force[:] = force[: self.n_walls]
        self.plane_force[:] = force[self.n_walls:]
        contacts.store(C, cs.src, self.stored_impulses())
        t5 = clock()

        # theta-method positions; orientations are never integrated (spheres)
        dx = h * ((1.0 - theta) * ctx["v_begin"] + theta * self.v)
        dwall = h * ((1.0 - theta) * ctx["wall_v_begin"] + theta * self.wall_v)
        proj = (0, 0.0)
        if self.settings.projection_slop > 0.0:
            proj = self.project(dx, dwall, h)
        t6 = clock()
        self.x += dx
        self.wall_disp += dwall
        if self.n_planes:
            self.plane_disp += h * self.pl_v
            faces = self.pl_wall >= 0
            self.plane_disp[faces] = self.wall_disp[self.pl_wall[faces]]
            self.pl_pt = self.pl_pt0 + self.plane_disp
        _wrap(self.x, self.box)
        self.time += h
        self.steps_done += 1
        self.last_dt = h
        seconds = dict(ctx["seconds"], diagnose=t5 - t4, project=t6 - t5, integrate=clock() - t6)
        return StepReport(
            sweeps=int(sweeps), quad=float(quad), converged=bool(quad < self.settings.tol),
            residual=float(residual), max_overlap=float(max_ov), mean_overlap=float(mean_ov),
            n_contacts=int(n), n_loaded=int(loaded), impulse_work=float(impulse_work),
            rebuilt=bool(ctx["rebuilt"]), seconds=seconds, threads=int(ctx.get("threads", 1)),
            projection_sweeps=int(proj[0]), projection_excess=float(proj[1]),
        )

    def project(self, dx: np.ndarray, dwall: np.ndarray, h: float) -> tuple[int, float]:
        """The project stage: correct this step's displacements ``dx`` (grains) and ``dwall``
        (walls), in place, so that no gathered contact overlaps by more than the slop
        (engine/projection.py). Returns (sweeps, largest excess of the last sweep)."""
        st = self.settings
        cs = self.cs
        plane_d = h * self.pl_v
        faces = self.pl_wall >= 0
        plane_d[faces] = dwall[self.pl_wall[faces]]
        # the static table's displacements over the step: walls, then planes
        B = Bodies(dx, np.zeros_like(self.w), self.radius, self.inv_m, self.rot,
                   np.concatenate([dwall, plane_d]), dwall, self.wall_invm, False)
        return projection.project(cs.contacts(), B, cs.gap, float(st.projection_slop),
                                  float(st.projection_tol), int(st.projection_sweeps))

    # -- checkpoints ------------------------------------------------------------------------
    _STATE = ("x", "v", "w", "wall_disp", "wall_v", "plane_disp", "gg_a", "gg_b", "gw_g", "gw_s",
              "gp_g", "gp_p", "P_gg", "P_gw", "P_gp")

    def state_dict(self) -> dict:
        """Everything that determines the next steps: restoring it into a Simulation of the same
        scene continues bit for bit (same thread count), warm-start impulses and Verlet lists
        included."""
        d = {k: getattr(self, k).copy() for k in self._STATE}
        d["pairs_ref"] = self._pairs_ref.copy() if self._pairs_ref is not None else np.zeros((0, 3))
        d["plane_disp_ref"] = self._plane_disp_ref.copy()
        d["scalars"] = np.array([self._skin, self.time, self.steps_done, self._pairs_ref is not None])
        return d

    def load_state_dict(self, d) -> None:
        for k in self._STATE:
            if getattr(self, k).shape[1:] != d[k].shape[1:]:
                raise ValueError(f"checkpoint field {k} has shape {d[k].shape}, not this scene's")
            setattr(self, k, np.array(d[k]))
        if self.x.shape != (self.n_grains, 3):
            raise ValueError("checkpoint is for another number of grains")
        skin, t, steps, has_ref = d["scalars"]
        self._skin, self.time, self.steps_done = float(skin), float(t), int(steps)
        self._pairs_ref = np.array(d["pairs_ref"]) if has_ref else None
        self._plane_disp_ref = np.array(d["plane_disp_ref"])
        self.pl_pt = self.pl_pt0 + self.plane_disp
        cap = len(self.gg_a) + len(self.gw_g) + len(self.gp_g)
        if cap > self.cs.cap:
            self.cs = contacts.ContactSet(int(cap * 1.25) + 16)

    # -- observables --------------------------------------------------------------------------
    def kinetic_energy(self) -> float:
        """Translational plus rotational kinetic energy of grains and free walls."""
        ke = 0.5 * float(self.mass @ (self.v**2).sum(1))
        if self.rotation:
            ke += 0.5 * float((0.4 * self.mass * self.radius**2) @ (self.w**2).sum(1))
        for k in range(self.n_walls):
            if self.wall_is_free[k]:
                free = self.wall_invm[k] > 0.0
                ke += 0.5 * self.wall_mass[k] * float((self.wall_v[k, free] ** 2).sum())
        return ke

    def current_scene(self) -> Scene:
        """The scene as it stands after the last step, to restart from or to hold a state.

        Grains at their positions, velocities and angular velocities; each wall's spheres moved
        by its displacement, its free axes starting at their present velocity (prescribed axes
        keep their prescription); each plane moved by its displacement. A Simulation of it
        continues this one from the same state, except for the warm-start impulses (it starts
        cold) and the clock (it starts at t = 0).
        """
        sc = self.scene
        grains = dataclasses.replace(sc.grains, positions=self.x.copy(), velocities=self.v.copy(),
                                     angular_velocities=self.w.copy())
        walls = []
        for k, wall in enumerate(sc.walls):
            motion = tuple(AxisMotion("free", self.wall_v[k, a]) if m.kind == "free" else m
                           for a, m in enumerate(wall.motion))
            walls.append(dataclasses.replace(wall, sphere_positions=wall.sphere_positions + self.wall_disp[k],
                                             motion=motion))
        planes = [dataclasses.replace(p, point=self.pl_pt0[q] + self.plane_disp[q])
                  for q, p in enumerate(sc.planes)]
        # a running state holds the overlaps the run made: the start's check does not apply
        return Scene(grains, gravity=sc.gravity.copy(), periodic=dict(sc.periodic), planes=planes,
                     walls=walls, grain_friction=sc.grain_friction, overlap_tolerance=None)

    @property
    def wall_positions(self) -> np.ndarray:
        """Displacement of each wall since t = 0."""
        return self.wall_disp

    def contact_arrays(self) -> dict:
        """Views of the last step's active contacts (conventions of :mod:`contacts`).

        ``i`` (grain), ``j`` (the other body: a grain index for grain-grain contacts; for the
        other contacts an index into the table of static bodies, walls first then planes, so
        ``j < n_walls`` is wall ``j`` and ``j - n_walls`` is a plane), ``kind`` (the position
        in kinds.KINDS; ``kind_names`` names them), ``normal`` (unit, from ``j`` towards ``i``),
        ``gap`` (at the start of the step, negative when overlapping), ``impulse`` (on ``i``
        over the step, global frame: the mean force on ``i`` is ``impulse / h``), the kind
        ranges ``kind_start`` (kind q in ``[kind_start[q], kind_start[q + 1])``) and, by name,
        the ends ``n_gg`` (grain-grain before it), ``n_planes_end`` (planes in ``[n_gg,
        n_planes_end)``), ``n_static`` (prescribed walls in ``[n_planes_end, n_static)``, free
        walls after it). The arrays are views: copy them to keep them past the next step.
        """
        cs = self.cs
        n = cs.n
        start = cs.start.copy()
        kind = np.repeat(np.arange(kinds.N_KINDS, dtype=np.int8), np.diff(start))
        return {
            "i": cs.ci[:n], "j": cs.cj[:n], "kind": kind, "kind_names": kinds.NAMES,
            "kind_start": start, "normal": cs.normal[:n], "gap": cs.gap[:n],
            "impulse": cs.impulse[:n], "n_gg": cs.kind_range("grain-grain")[1],
            "n_planes_end": cs.kind_range("grain-plane")[1],
            "n_static": cs.kind_range("grain-wall")[1],
        }


def _carry(old_a, old_b, old_P, new_a, new_b, base):
    """Impulses of the new pairs, taken from the old pairs with the same identity."""
    P = np.zeros((len(new_a), 3))
    if len(old_a) == 0 or len(new_a) == 0:
        return P
    old_key = old_a.astype(np.int64) * base + old_b
    new_key = new_a.astype(np.int64) * base + new_b
    order = np.argsort(old_key, kind="stable")
    pos = np.searchsorted(old_key[order], new_key)
    pos = np.minimum(pos, len(order) - 1)
    hit = old_key[order][pos] == new_key
    P[hit] = old_P[order[pos[hit]]]
    return P


@kernel
def _place_spheres(x, ws_pos0, ws_wall, wall_disp, box, out):
    n = x.shape[0]
    for i in range(n):
        out[i, 0] = x[i, 0]
        out[i, 1] = x[i, 1]
        out[i, 2] = x[i, 2]
    for s in range(ws_pos0.shape[0]):
        k = ws_wall[s]
        for a in range(3):
            p = ws_pos0[s, a] + wall_disp[k, a]
            if box[a] > 0.0:
                p -= box[a] * math.floor(p / box[a])
            out[n + s, a] = p


@kernel
def _wrap(x, box):
    for a in range(3):
        if box[a] > 0.0:
            for i in range(x.shape[0]):
                x[i, a] -= box[a] * math.floor(x[i, a] / box[a])
                if x[i, a] >= box[a]:  # round-off of floor for tiny negatives
                    x[i, a] -= box[a]


@kernel
def _body_forces(C, inv_h, F):
    """Force exerted by the grains on each wall and plane over the step (-sum P / h), into
    ``F`` (one row per body of the static table, walls then planes), kind by kind."""
    q = 0
    for kind_force in literal_unroll(kinds.FORCE):
        kind_force(C.start[q], C.start[q + 1], C, inv_h, F)
        q += 1
