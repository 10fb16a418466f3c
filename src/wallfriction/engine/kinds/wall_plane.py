"""Grain-wall-plane contacts: a grain against a plane that is a face of a rigid wall (a flat lid
or piston, ``Plane(wall=...)``), from the ``gp`` pairs. The geometry is the plane's (the gap
is the centre's distance to it less the radius, the normal the plane's); the other body is the
wall, so the contact takes the law of a grain against a wall that may be free along some axes
(kinds/free_wall.py): a lid free along z is pushed up by the grains and loads them with its
weight and force. The plane moves with its wall (engine/step.py keeps its displacement equal
to the wall's).
"""

from wallfriction.engine.jit import kernel
from wallfriction.engine.kinds.common import add_contact, normal_speed, plane_gap


@kernel
def gather(x, v, radius, pairs, obstacles, box, step, out, k):
    """Active contacts with the planes that are faces of walls, from index k; returns the next."""
    gp_g, gp_p = pairs.gp_g, pairs.gp_p
    pl_pt, pl_n, pl_wall, wall_v = obstacles.pl_pt, obstacles.pl_n, obstacles.pl_wall, obstacles.wall_v
    alert = step[0]
    for p in range(gp_g.shape[0]):
        q = gp_p[p]
        wl = pl_wall[q]
        if wl < 0:
            continue
        i = gp_g[p]
        gap, nx, ny, nz = plane_gap(x, radius, i, pl_pt, pl_n, q)
        if gap < alert:
            un0 = normal_speed(v, i, wall_v, wl, nx, ny, nz)
            add_contact(out, k, (i, wl, p), (nx, ny, nz), gap, un0, step)
            k += 1
    return k
