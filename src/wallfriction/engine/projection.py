"""Position projection: push overlaps beyond a slop back out at the end of a step.

The velocity law never pushes an existing overlap back (engine/step.py), so what each step's
unconverged solve leaves accumulates where contacts last. In the resting part of a slowly
sheared bed this stores a volumetric strain that grows without bound (0.5 % over the
V~ = 0.1 bed after 300 d, phi up to 2.5 % high: docs/studies.md, "Slow shear in its steady
state, against LAMMPS"). Projection moves positions only, after the velocities are final, so
it adds no kinetic energy: the scheme of Siconos's Moreau-Jean with projection and of
Box2D's position solver, here at the normal of each contact only.

The step's contacts (gathered at its start, with their gap ``g0`` and normal) are reused:
the gap after a displacement ``dx`` is g0 + n . (dx_i - dx_j), linear in the step's
displacements, which are at most twice the alert distance. Each sweep visits the contacts in
the table's order (Gauss-Seidel) and, where that gap is below ``-slop``, applies the normal
"impulse" dp = (-slop - g) / W_nn (W_nn the law's normal Delassus term)
to the displacements as the kind's ``apply`` would to velocities: grains move by dp n / m,
a free wall along its free axes by its inverse masses, a prescribed body not at all. A normal
impulse has no moment about a sphere's centre, so nothing rotates. Sweeps stop when none found
an excess beyond ``slop`` times ``tol`` (SolverSettings.projection_tol), or at the cap.

Each kind's pass is one loop written out over its arrays, as its sweep is: built from the
kind's ``velocity`` and ``apply`` per contact it gave the same bits 50 times slower: numba
did not inline ``apply`` (a loop of its own), and each call took the contact and body tables
whole, with an atomic reference count up and down on every array in them (the LLVM IR: a call
and 55 increfs; written out, neither; docs/engine.md).
"""

from numba import literal_unroll

from wallfriction.engine.jit import kernel
from wallfriction.engine.kinds import PROJECT


@kernel
def _sweep(C, B, gap0, slop):
    """One pass over every kind's contacts, in table order. Returns the largest excess."""
    worst = 0.0
    q = 0
    for kind_project in literal_unroll(PROJECT):
        worst = max(worst, kind_project(C.start[q], C.start[q + 1], C, B, gap0, slop))
        q += 1
    return worst


@kernel
def project(C, B, gap0, slop, tol, max_sweeps):
    """Project the displacements held in ``B`` (``B.v`` the grains', ``B.static_v`` the static
    bodies', ``B.wall_v`` the free walls', all written in place) until every contact's gap is
    at least ``-slop`` within ``tol`` slop.
    Returns (sweeps, the largest excess of the last sweep)."""
    worst = 0.0
    sweeps = 0
    while sweeps < max_sweeps:
        worst = _sweep(C, B, gap0, slop)
        sweeps += 1
        if worst <= tol * slop:
            break
    return sweeps, worst
