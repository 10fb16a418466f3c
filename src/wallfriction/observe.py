"""What a sample records of a simulation state (the observation layer).

Everything here reads the last step's contacts (:meth:`Simulation.contact_arrays`, conventions
in :mod:`wallfriction.engine.contacts`): body ``i`` is a grain, the normal points from the
other body ``j`` towards ``i``, the impulse ``P`` over the step ``h`` acts on ``i`` (``-P`` on
``j``), so the mean force on grain ``i`` is ``P / h`` and the contact point is
``x_i - r_i n``.

Per-grain contact moment (the integral of a grain's stress over its volume, Love-Weber):

    m_g = sum over the contacts c of grain g of (x_c - x_g) (x) f_c,g

where ``f_c,g`` is the force *on grain g*. A grain-grain contact counts twice: for ``i`` the
lever is ``-r_i n`` and the force ``f``, for ``j`` the lever is ``+r_j n`` and the force
``-f``; both terms are ``-r n (x) f``, with the same sign. Summed over a region they give the
contact stress ``sigma = -sum m_g / volume`` (compression positive).
"""

from __future__ import annotations

import numpy as np

# (name, lever component, force component) of the recorded moment components
MOMENT_COMPONENTS = (("xx", 0, 0), ("yy", 1, 1), ("zz", 2, 2), ("xz", 0, 2))


def contact_forces(sim) -> dict:
    """The last step's active contacts with their mean force over the step.

    Returns ``i``, ``j``, ``normal`` (as in :meth:`Simulation.contact_arrays`), ``force`` (on
    grain ``i``, in the global frame, ``P / h``), ``point`` (``x_i - r_i n``, with ``x`` the
    positions after the step) and the kind boundaries ``n_gg``, ``n_planes_end``,
    ``n_static``.
    """
    c = sim.contact_arrays()
    h = sim.last_dt
    if not h > 0.0:
        raise ValueError("no step has been taken: the contacts and their forces are not defined yet")
    i, normal = c["i"], c["normal"]
    force = c["impulse"] / h
    point = sim.x[i] - sim.radius[i, None] * normal
    return dict(c, force=force, point=point)


def contact_moments(sim) -> np.ndarray:
    """Per-grain contact moments, shape (n_grains, 4), components of :data:`MOMENT_COMPONENTS`.

    Both grains of a grain-grain contact carry a term; a grain in contact with a plane or a
    wall carries one (the wall is not a grain: its stress is not part of the bed's).
    """
    c = contact_forces(sim)
    i, j, normal, force, n_gg = c["i"], c["j"], c["normal"], c["force"], c["n_gg"]
    lever_i = -sim.radius[i, None] * normal
    lever_j = sim.radius[j[:n_gg], None] * normal[:n_gg]
    moment = np.zeros((sim.n_grains, len(MOMENT_COMPONENTS)))
    for col, (_, a, b) in enumerate(MOMENT_COMPONENTS):
        np.add.at(moment[:, col], i, lever_i[:, a] * force[:, b])
        np.add.at(moment[:, col], j[:n_gg], lever_j[:, a] * -force[:n_gg, b])
    return moment


def plane_contacts(sim) -> dict:
    """Contacts with the planes: ``grain``, ``plane`` (index in the scene's planes), ``point``
    (contact point) and ``force`` (of the grain *on the plane*, global frame). Only those in
    contact: touching at the step's start (gap <= 0) or carrying a force (closed during it).
    The solver's list also holds open contacts within the alert distance, at zero force; their
    grains do not touch the plane (before 2026-12-22 the sampling kept them: about a third of
    the sidewall contacts in a sheared bed), and the reference counts only overlaps."""
    c = contact_forces(sim)
    sel = np.arange(c["n_gg"], c["n_planes_end"])
    sel = sel[(c["gap"][sel] <= 0.0) | np.any(c["force"][sel] != 0.0, axis=1)]
    return {"grain": c["i"][sel], "plane": c["j"][sel] - sim.n_walls, "point": c["point"][sel],
            "force": -c["force"][sel]}


def wall_slip(sim, wall: int, axis: int = 0) -> float:
    """1 - (mean velocity along ``axis`` of the grains with a loaded contact on ``wall``) /
    (the wall's velocity along ``axis``); NaN when no grain touches it or the wall is at rest
    along ``axis``."""
    c = sim.contact_arrays()
    sel = slice(c["n_planes_end"], len(c["i"]))  # the wall contacts follow the planes'
    loaded = np.abs(c["impulse"][sel]).sum(1) > 0.0
    touching = np.unique(c["i"][sel][(c["j"][sel] == wall) & loaded])
    if not len(touching) or sim.wall_v[wall, axis] == 0.0:
        return float("nan")
    return float(1.0 - sim.v[touching, axis].mean() / sim.wall_v[wall, axis])
