"""Grain-wall-plane contacts: a grain against a plane that is a face of a rigid wall (a flat lid
or piston, ``Plane(wall=...)``), from the ``gp`` pairs. The geometry is the plane's (the gap
is the centre's distance to it less the radius, the normal the plane's); the other body is the
wall, so the contact takes the law of a grain against a wall that may be free along some axes
(kinds/free_wall.py): a lid free along z is pushed up by the grains and loads them with its
weight and force. The plane moves with its wall (engine/step.py keeps its displacement equal
to the wall's).
"""

from wallfriction.engine.jit import kernel
from wallfriction.engine.kinds.common import add_contact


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
        nx, ny, nz = pl_n[q, 0], pl_n[q, 1], pl_n[q, 2]
        gap = (
            (x[i, 0] - pl_pt[q, 0]) * nx + (x[i, 1] - pl_pt[q, 1]) * ny + (x[i, 2] - pl_pt[q, 2]) * nz
        ) - radius[i]
        if gap < alert:
            un0 = (nx * (v[i, 0] - wall_v[wl, 0]) + ny * (v[i, 1] - wall_v[wl, 1])
                   + nz * (v[i, 2] - wall_v[wl, 2]))
            add_contact(out, k, (i, wl, p), (nx, ny, nz), gap, un0, step)
            k += 1
    return k
